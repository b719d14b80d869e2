//! The particles and their dynamics without the fluid: Newton–Euler for each sphere,
//!
//! ```text
//! m dV/dt = F_contact + F_edl + F_vdw + F_lub + F_ext,    I dΩ/dt = T_contact + T_ext
//! ```
//!
//! sub-cycled inside a fluid step with the external (hydrodynamic) force and torque held.
//! Pair forces come from a cell list; the membrane's from its exact signed distance (one
//! nearest surface point per particle: a face, a pore wall or a rim).

use std::collections::HashMap;

use super::contact::{contact_force, rolling_torque, ContactPair};
use super::materials::{
    effective_mass, effective_modulus, effective_radius, effective_shear_modulus, Material,
};
use super::neighbours::CellList;
use super::surface_lubrication::SurfaceLaw;
use super::{double_layer, lubrication, van_der_waals};
use crate::config::{ParticleIntegrator, Scenario};
use crate::geometry::membrane::MembraneGeometry;
use crate::vec3::{add, axpy, cross, dot, norm, scale, sub, V3, ZERO};

/// The key of the membrane in the contact-history map.
const MEMBRANE: u64 = u64::MAX;

/// A contact's rolling spring shares the map of the tangential springs under its key
/// reversed, (id2, id1) or (MEMBRANE, id), which no tangential key can be: the
/// checkpoint's layout stays as it was.
fn rolling_key(key: (u64, u64)) -> (u64, u64) {
    (key.1, key.0)
}

/// The impact speed whose Hertz contact time sets the sub-step, m/s: about five times the
/// paper's pore velocity, and the −8× backwash.
pub const REFERENCE_IMPACT_SPEED: f64 = 10.0;
/// DLVO forces are cut off beyond this many Debye lengths (the double layer keeps 1.3 % of
/// its contact force there, 1.0 % of its energy: docs/physics.md).
pub const DLVO_RANGE_DEBYE_LENGTHS: f64 = 5.0;

/// (4/3) π a³, m³.
pub fn sphere_volume(radius: f64) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * radius.powi(3)
}

/// How a particle moves. Runs use `Free`; the validation cases hold one to measure the
/// fluid's force on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Motion {
    /// Newton's laws under every force.
    #[default]
    Free,
    /// Position fixed, velocity and angular velocity held at their values (a sphere held
    /// still, or spun at a set rate, in the flow).
    Held,
    /// Position fixed, velocities free: the quasi-steady velocity at one configuration
    /// (a sphere driven at constant force, at a fixed gap from a wall).
    Pinned,
}

/// A rigid sphere.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Particle {
    pub id: u64,
    pub radius: f64,
    pub mass: f64,
    /// Moment of inertia 2/5 m a², kg m².
    pub inertia: f64,
    pub position: V3,
    pub velocity: V3,
    pub angular_velocity: V3,
    /// External force and torque, held over the sub-steps (the hydrodynamic ones, later).
    pub external_force: V3,
    pub external_torque: V3,
    /// A constant applied force (a drive; zero in runs), added to the hydrodynamic one.
    pub applied_force: V3,
    pub motion: Motion,
    /// Interparticle and membrane force and torque of the last evaluation (external and
    /// drag are added at each kick).
    pub force: V3,
    pub torque: V3,
}

impl Particle {
    pub fn new(id: u64, radius: f64, density: f64, position: V3, velocity: V3) -> Self {
        let mass = density * sphere_volume(radius);
        Particle {
            id,
            radius,
            mass,
            inertia: 0.4 * mass * radius * radius,
            position,
            velocity,
            angular_velocity: ZERO,
            external_force: ZERO,
            external_torque: ZERO,
            applied_force: ZERO,
            motion: Motion::Free,
            force: ZERO,
            torque: ZERO,
        }
    }

    /// Translational plus rotational kinetic energy, J.
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self.mass * dot(self.velocity, self.velocity)
            + 0.5 * self.inertia * dot(self.angular_velocity, self.angular_velocity)
    }
}

/// The force and torque a kick applies: interactions, the held external ones and, for
/// particle-only runs, the Stokes drag at the current velocity.
fn total_force(p: &Particle, stokes_drag: bool, viscosity: f64) -> (V3, V3) {
    let mut f = add(add(p.force, p.external_force), p.applied_force);
    let mut t = add(p.torque, p.external_torque);
    if stokes_drag {
        let z = 6.0 * std::f64::consts::PI * viscosity * p.radius;
        f = axpy(f, -z, p.velocity);
        t = axpy(t, -z * 4.0 / 3.0 * p.radius * p.radius, p.angular_velocity);
    }
    (f, t)
}

/// Which force terms act (all, in a run; the validation cases isolate them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Terms {
    pub contact: bool,
    pub double_layer: bool,
    pub van_der_waals: bool,
    pub lubrication: bool,
    /// Stokes drag of a fluid at rest, −6πμa V and −8πμa³ Ω: for particle-only runs (the
    /// deposit bench), never with the resolved fluid, which gives the drag itself.
    pub stokes_drag: bool,
}

impl Terms {
    pub const ALL: Terms = Terms {
        contact: true,
        double_layer: true,
        van_der_waals: true,
        lubrication: true,
        stokes_drag: false,
    };
    pub const CONTACT_ONLY: Terms = Terms {
        contact: true,
        double_layer: false,
        van_der_waals: false,
        lubrication: false,
        stokes_drag: false,
    };
}

/// Material and interaction parameters, from the scenario.
#[derive(Debug, Clone)]
pub struct Interactions {
    pub particle: Material,
    pub membrane: Material,
    pub particle_density: f64,
    pub friction_particles: f64,
    pub friction_membrane: f64,
    /// Rolling friction coefficients μ_r (0: no rolling resistance, the paper's model).
    pub rolling_friction_particles: f64,
    pub rolling_friction_membrane: f64,
    pub zeta_particle: f64,
    pub zeta_membrane: f64,
    /// Hamaker constant, J (the one of Table 1 for both pairs).
    pub hamaker: f64,
    /// ε0 εr, F/m.
    pub permittivity: f64,
    /// Inverse Debye length κ, 1/m.
    pub kappa: f64,
    pub viscosity: f64,
    /// DLVO is evaluated at max(gap, this), m.
    pub min_separation: f64,
    /// Lubrication cutoff h_c, m.
    pub lubrication_cutoff: f64,
    /// Lubrication minimum gap as a fraction of the (smaller) radius.
    pub lubrication_min_gap: f64,
    /// Gap the smoothed profiles add, ε, m (see `lubrication`).
    pub lubrication_offset: f64,
    /// Dimensionless contact damping from the restitution.
    pub damping: f64,
    /// With lubrication, also its tangential (sliding) component.
    pub tangential_lubrication: bool,
    /// The tangential part's gap offset ε_t, m (see `lubrication`).
    pub tangential_offset: f64,
    /// The tangential part with rotation and coupling (see `surface_lubrication`).
    pub tangential_rotation: bool,
    pub terms: Terms,
}

impl Interactions {
    pub fn from_scenario(s: &Scenario) -> Self {
        let p = &s.particles;
        let m = &s.membrane;
        let h = s.cell_size();
        Interactions {
            particle: Material {
                youngs_modulus: p.youngs_modulus,
                poisson_ratio: p.poisson_ratio,
            },
            membrane: Material {
                youngs_modulus: m.youngs_modulus,
                poisson_ratio: m.poisson_ratio,
            },
            particle_density: p.density,
            friction_particles: p.friction,
            friction_membrane: m.friction,
            rolling_friction_particles: p.rolling_friction,
            rolling_friction_membrane: m.rolling_friction,
            zeta_particle: p.zeta_potential,
            zeta_membrane: m.zeta_potential,
            hamaker: p.hamaker,
            permittivity: crate::constants::VACUUM_PERMITTIVITY * s.fluid.relative_permittivity,
            kappa: 1.0 / crate::config::setup::debye_length(&s.fluid),
            viscosity: s.fluid.viscosity,
            min_separation: p.min_separation,
            lubrication_cutoff: s.numerics.lubrication_cutoff * h,
            lubrication_min_gap: s.numerics.lubrication_min_gap,
            lubrication_offset: s.numerics.lubrication_offset_cells() * h,
            damping: super::contact::damping_for_restitution(p.restitution),
            tangential_lubrication: s.numerics.tangential_lubrication,
            // Only read with the tangential part on, where `validate` requires a value.
            tangential_offset: s.numerics.tangential_offset_cells().unwrap_or(f64::NAN) * h,
            tangential_rotation: s.numerics.tangential_lubrication_rotation,
            terms: Terms::ALL,
        }
    }

    /// Gap beyond which DLVO is not evaluated, m.
    pub fn dlvo_range(&self) -> f64 {
        DLVO_RANGE_DEBYE_LENGTHS / self.kappa
    }

    /// The contact law of two particles (or, with `b` = None, a particle and the membrane).
    pub fn pair(&self, a: &Particle, b: Option<&Particle>) -> ContactPair {
        let (other, friction, rolling_friction) = match b {
            Some(_) => (
                &self.particle,
                self.friction_particles,
                self.rolling_friction_particles,
            ),
            None => (
                &self.membrane,
                self.friction_membrane,
                self.rolling_friction_membrane,
            ),
        };
        ContactPair {
            modulus: effective_modulus(&self.particle, other),
            shear_modulus: effective_shear_modulus(&self.particle, other),
            radius: effective_radius(a.radius, b.map(|b| b.radius)),
            mass: effective_mass(a.mass, b.map(|b| b.mass)),
            friction,
            rolling_friction,
            damping: self.damping,
        }
    }

    /// DLVO force along the normal (positive: repulsive) at gap h, sphere–sphere
    /// (`a2` = Some) or sphere–plate.
    pub fn dlvo_force(&self, a1: f64, a2: Option<f64>, h: f64) -> f64 {
        let h = h.max(self.min_separation);
        let (r_eff, psi2) = self.double_layer_pair(a1, a2);
        let mut f = 0.0;
        if self.terms.double_layer {
            f += double_layer::force(
                self.permittivity,
                self.kappa,
                r_eff,
                self.zeta_particle,
                psi2,
                h,
            );
        }
        if self.terms.van_der_waals {
            f += match a2 {
                Some(a2) => van_der_waals::sphere_sphere_force(self.hamaker, a1, a2, h),
                None => van_der_waals::sphere_plate_force(self.hamaker, a1, h),
            };
        }
        f
    }

    /// The DLVO energies (double layer, van der Waals) at gap h, J, clamped like the force;
    /// both terms whatever `terms` says (the profiles of `foulsim dlvo`).
    pub fn dlvo_energy(&self, a1: f64, a2: Option<f64>, h: f64) -> (f64, f64) {
        let h = h.max(self.min_separation);
        let (r_eff, psi2) = self.double_layer_pair(a1, a2);
        let edl = double_layer::energy(
            self.permittivity,
            self.kappa,
            r_eff,
            self.zeta_particle,
            psi2,
            h,
        );
        let vdw = match a2 {
            Some(a2) => van_der_waals::sphere_sphere_energy(self.hamaker, a1, a2, h),
            None => van_der_waals::sphere_plate_energy(self.hamaker, a1, h),
        };
        (edl, vdw)
    }

    /// R_eff and the other surface's potential: a particle (`a2` = Some) or the membrane.
    fn double_layer_pair(&self, a1: f64, a2: Option<f64>) -> (f64, f64) {
        let psi2 = if a2.is_some() {
            self.zeta_particle
        } else {
            self.zeta_membrane
        };
        (effective_radius(a1, a2), psi2)
    }

    /// Lubrication resistance ζ at gap h (F = −ζ dh/dt along the normal).
    pub fn lubrication_resistance(&self, a1: f64, a2: Option<f64>, h: f64) -> f64 {
        lubrication::resistance(
            self.viscosity,
            effective_radius(a1, a2),
            h,
            self.lubrication_cutoff,
            self.min_gap_for(a1, a2),
            self.lubrication_offset,
        )
    }

    /// The lubrication's regularising gap, a fraction of the smaller radius, m.
    fn min_gap_for(&self, a1: f64, a2: Option<f64>) -> f64 {
        self.lubrication_min_gap * a2.map_or(a1, |a2| a1.min(a2))
    }

    /// The regularised logarithm G of the tangential part at gap h (see
    /// `lubrication::tangential_log`); zero unless enabled.
    pub fn tangential_log(&self, a1: f64, a2: Option<f64>, h: f64) -> f64 {
        if !self.tangential_lubrication {
            return 0.0;
        }
        lubrication::tangential_log(
            h,
            self.lubrication_cutoff,
            self.min_gap_for(a1, a2),
            self.tangential_offset,
        )
    }

    /// Tangential lubrication resistance on sphere a1 at gap h (F = −ζ v_t, v_t the
    /// tangential velocity of a1 relative to a2 or the wall); zero unless enabled.
    pub fn tangential_resistance(&self, a1: f64, a2: Option<f64>, h: f64) -> f64 {
        if !self.tangential_lubrication {
            return 0.0;
        }
        lubrication::tangential_resistance(
            self.viscosity,
            a1,
            a2,
            h,
            self.lubrication_cutoff,
            self.min_gap_for(a1, a2),
            self.tangential_offset,
        )
    }
}

/// What the last force evaluation saw.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ContactStats {
    /// Largest overlap over the smaller radius, particle pairs and the membrane.
    pub max_overlap: f64,
    /// Particles whose centre is inside the membrane's solid.
    pub inside_solid: usize,
    /// Active contacts.
    pub contacts: usize,
}

/// Sub-step limits of a particle system, s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SubstepLimits {
    /// Hertz contact time at `REFERENCE_IMPACT_SPEED`, the shortest over pair kinds.
    pub hertz_time: f64,
    /// Shortest lubrication relaxation time m*/ζ(h_min).
    pub lubrication_time: f64,
    /// The sub-step chosen from both with the safety factors.
    pub substep: f64,
}

/// What a checkpoint keeps of a particle system: the particles and every history a
/// sub-step reads (tangential springs, the Verlet list and the positions it was built at,
/// whether the last forces are current), so that a resumed run repeats the original bit
/// for bit. Interactions and geometry come from the scenario.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct ParticleState {
    pub particles: Vec<Particle>,
    /// Springs sorted by key (a map's order is not reproducible).
    springs: Vec<((u64, u64), V3)>,
    candidates: Vec<(usize, usize)>,
    built_at: Vec<V3>,
    forces_current: bool,
    stats: ContactStats,
    peak_overlap: f64,
}

impl ParticleState {
    /// The contacts whose tangential springs are kept.
    pub fn contacts(&self) -> usize {
        self.springs.len()
    }
}

/// The particles, their interactions, the contact history and the integrator.
#[derive(Debug, Clone)]
pub struct ParticleSystem {
    pub particles: Vec<Particle>,
    pub interactions: Interactions,
    pub membrane: Option<MembraneGeometry>,
    /// Box (Lx, Ly, Lz): periodic in y and z.
    pub length: V3,
    pub integrator: ParticleIntegrator,
    /// Safety factors on the Hertz time and the lubrication time.
    pub safety: [f64; 2],
    /// Tangential springs per contact (id, id) with id order, or (id, MEMBRANE); the
    /// rolling springs (rad) under the same key reversed ([`rolling_key`]).
    springs: HashMap<(u64, u64), V3>,
    cells: CellList,
    /// Verlet list: pairs within range + skin at the last rebuild, and the positions then.
    candidates: Vec<(usize, usize)>,
    built_at: Vec<V3>,
    /// Interaction range (centre distance) and the skin, m.
    range: f64,
    skin: f64,
    forces_current: bool,
    pub stats: ContactStats,
    /// Largest overlap over the radius at any force evaluation since it was last reset.
    pub peak_overlap: f64,
}

impl ParticleSystem {
    pub fn new(
        particles: Vec<Particle>,
        interactions: Interactions,
        membrane: Option<MembraneGeometry>,
        length: V3,
        integrator: ParticleIntegrator,
        safety: [f64; 2],
    ) -> Self {
        let a_max = particles.iter().map(|p| p.radius).fold(0.0, f64::max);
        let t = interactions.terms;
        let dlvo = if t.double_layer || t.van_der_waals {
            interactions.dlvo_range()
        } else {
            0.0
        };
        let lub = if t.lubrication {
            interactions.lubrication_cutoff
        } else {
            0.0
        };
        let reach = dlvo.max(lub);
        let half = 0.499 * length[1].min(length[2]);
        let range = (2.0 * a_max + reach).min(half);
        // A skin of a tenth of a radius: at ~1 m/s and ~10 ps sub-steps the list lasts
        // hundreds of sub-steps.
        let skin = (0.1 * a_max).min(half - range).max(0.0);
        ParticleSystem {
            particles,
            interactions,
            membrane,
            length,
            integrator,
            safety,
            springs: HashMap::new(),
            cells: CellList::new(length, range + skin),
            candidates: Vec::new(),
            built_at: Vec::new(),
            range,
            skin,
            forces_current: false,
            stats: ContactStats::default(),
            peak_overlap: 0.0,
        }
    }

    /// From a scenario: its interactions, membrane, box and numerics; `particles` given.
    pub fn from_scenario(s: &Scenario, particles: Vec<Particle>) -> Self {
        ParticleSystem::with_terms(s, particles, Terms::ALL)
    }

    /// As [`Self::from_scenario`] with only `terms` acting (validation, particle-only runs).
    pub fn with_terms(s: &Scenario, particles: Vec<Particle>, terms: Terms) -> Self {
        let mut interactions = Interactions::from_scenario(s);
        interactions.terms = terms;
        ParticleSystem::new(
            particles,
            interactions,
            Some(MembraneGeometry::from_scenario(s)),
            s.domain.length,
            s.numerics.particle_integrator,
            s.numerics.particle_safety(),
        )
    }

    /// The sub-step from the Hertz contact time and the lubrication relaxation time.
    pub fn substep_limits(&self) -> SubstepLimits {
        let mut hertz = f64::INFINITY;
        let mut lub = f64::INFINITY;
        let it = &self.interactions;
        // Equal spheres bound the pair kinds; the smallest particle is the fastest.
        if let Some(p) = self
            .particles
            .iter()
            .min_by(|a, b| a.radius.total_cmp(&b.radius))
        {
            for other in [Some(p), None] {
                let pair = it.pair(p, other);
                hertz = hertz.min(pair.hertz_duration(REFERENCE_IMPACT_SPEED));
                if it.terms.lubrication {
                    let zeta = it.lubrication_resistance(p.radius, other.map(|o| o.radius), 0.0);
                    if zeta > 0.0 {
                        lub = lub.min(pair.mass / zeta);
                    }
                }
            }
        }
        SubstepLimits {
            hertz_time: hertz,
            lubrication_time: lub,
            substep: (self.safety[0] * hertz).min(self.safety[1] * lub),
        }
    }

    /// Advances by `dt` in equal sub-steps no longer than the chosen one; returns their
    /// number. External forces and torques are held.
    pub fn advance(&mut self, dt: f64) -> usize {
        let limit = self.substep_limits().substep;
        let n = if limit.is_finite() {
            (dt / limit).ceil().max(1.0) as usize
        } else {
            1
        };
        let h = dt / n as f64;
        for _ in 0..n {
            self.substep(h);
        }
        n
    }

    /// One sub-step of length `h`.
    pub fn substep(&mut self, h: f64) {
        match self.integrator {
            ParticleIntegrator::Verlet => {
                if !self.forces_current {
                    self.compute_forces(h);
                }
                self.kick(0.5 * h);
                self.drift(h);
                self.compute_forces(h);
                self.kick(0.5 * h);
            }
            ParticleIntegrator::Paper => {
                self.compute_forces(h);
                let (drag_on, mu) = (
                    self.interactions.terms.stokes_drag,
                    self.interactions.viscosity,
                );
                for p in &mut self.particles {
                    if p.motion == Motion::Held {
                        continue;
                    }
                    let v_old = p.velocity;
                    let (f, t) = total_force(p, drag_on, mu);
                    p.velocity = axpy(p.velocity, h / p.mass, f);
                    p.angular_velocity = axpy(p.angular_velocity, h / p.inertia, t);
                    if p.motion == Motion::Free {
                        p.position = axpy(p.position, 0.5 * h, add(v_old, p.velocity));
                    }
                }
                self.wrap();
                self.forces_current = false;
            }
        }
    }

    fn kick(&mut self, h: f64) {
        let (drag_on, mu) = (
            self.interactions.terms.stokes_drag,
            self.interactions.viscosity,
        );
        for p in self
            .particles
            .iter_mut()
            .filter(|p| p.motion != Motion::Held)
        {
            let (f, t) = total_force(p, drag_on, mu);
            p.velocity = axpy(p.velocity, h / p.mass, f);
            p.angular_velocity = axpy(p.angular_velocity, h / p.inertia, t);
        }
    }

    fn drift(&mut self, h: f64) {
        for p in self
            .particles
            .iter_mut()
            .filter(|p| p.motion == Motion::Free)
        {
            p.position = axpy(p.position, h, p.velocity);
        }
        self.wrap();
    }

    /// Periodic images in y and z back into [0, L).
    fn wrap(&mut self) {
        let [_, ly, lz] = self.length;
        for p in &mut self.particles {
            p.position[1] = p.position[1].rem_euclid(ly);
            p.position[2] = p.position[2].rem_euclid(lz);
        }
    }

    /// Evaluates every force and torque at the current state; `h` is the sub-step over
    /// which the tangential springs accumulate slip.
    pub fn compute_forces(&mut self, h: f64) {
        let it = self.interactions.clone();
        let terms = it.terms;
        let mut stats = ContactStats::default();
        let n = self.particles.len();
        let mut force = vec![ZERO; n];
        let mut torque = vec![ZERO; n];
        let mut touched: Vec<(u64, u64)> = Vec::new();

        self.refresh_candidates();
        let period = [self.length[1], self.length[2]];
        for &(i, j) in &self.candidates {
            let (pi, pj) = (&self.particles[i], &self.particles[j]);
            let separation = super::neighbours::separation(pi.position, pj.position, period);
            let d = norm(separation);
            if d >= self.range {
                continue;
            }
            let normal = scale(separation, 1.0 / d);
            let gap = d - pi.radius - pj.radius;
            let mut f_n = 0.0;
            let mut f_t = ZERO;
            let mut roll = ZERO;
            if (terms.double_layer || terms.van_der_waals) && gap < it.dlvo_range() {
                f_n += it.dlvo_force(pi.radius, Some(pj.radius), gap);
            }
            let mut f_lt = ZERO;
            let mut lub_torque = [ZERO; 2];
            if terms.lubrication {
                let v = sub(pi.velocity, pj.velocity);
                let rate = dot(v, normal);
                f_n -= it.lubrication_resistance(pi.radius, Some(pj.radius), gap) * rate;
                if it.tangential_rotation {
                    let g = it.tangential_log(pi.radius, Some(pj.radius), gap);
                    if g > 0.0 {
                        // One size of particle: the equal-sphere law at the pair's mean.
                        let a = 0.5 * (pi.radius + pj.radius);
                        (f_lt, lub_torque) = SurfaceLaw::pair(it.viscosity, a).forces(
                            g,
                            normal,
                            [pi.velocity, pj.velocity],
                            [pi.angular_velocity, pj.angular_velocity],
                        );
                    }
                } else {
                    let zeta_t = it.tangential_resistance(pi.radius, Some(pj.radius), gap);
                    if zeta_t > 0.0 {
                        f_lt = scale(axpy(v, -rate, normal), -zeta_t);
                    }
                }
            }
            if terms.contact && gap < 0.0 {
                let v_rel = sub(
                    add(
                        pi.velocity,
                        cross(pi.angular_velocity, scale(normal, -pi.radius)),
                    ),
                    add(
                        pj.velocity,
                        cross(pj.angular_velocity, scale(normal, pj.radius)),
                    ),
                );
                let (key, sign) = if pi.id < pj.id {
                    ((pi.id, pj.id), 1.0)
                } else {
                    ((pj.id, pi.id), -1.0)
                };
                let mut spring = scale(*self.springs.get(&key).unwrap_or(&ZERO), sign);
                let pair = it.pair(pi, Some(pj));
                let c = contact_force(&pair, -gap, normal, v_rel, &mut spring, h);
                self.springs.insert(key, scale(spring, sign));
                if pair.rolling_friction > 0.0 {
                    let inertia = pi.inertia * pj.inertia / (pi.inertia + pj.inertia);
                    let omega = sub(pi.angular_velocity, pj.angular_velocity);
                    let rkey = rolling_key(key);
                    let mut theta = scale(*self.springs.get(&rkey).unwrap_or(&ZERO), sign);
                    roll = rolling_torque(
                        &pair, -gap, c.normal, normal, omega, inertia, &mut theta, h,
                    );
                    self.springs.insert(rkey, scale(theta, sign));
                    touched.push(rkey);
                }
                touched.push(key);
                f_n += c.normal;
                f_t = c.tangential;
                stats.contacts += 1;
                stats.max_overlap = stats.max_overlap.max(-gap / pi.radius.min(pj.radius));
            }
            let f = add(axpy(f_t, f_n, normal), f_lt);
            force[i] = add(force[i], f);
            force[j] = sub(force[j], f);
            let spin = cross(normal, f_t);
            torque[i] = add(add(axpy(torque[i], -pi.radius, spin), roll), lub_torque[0]);
            torque[j] = add(sub(axpy(torque[j], -pj.radius, spin), roll), lub_torque[1]);
        }

        if let Some(m) = &self.membrane {
            for (idx, p) in self.particles.iter().enumerate() {
                let (s, normal) = m.distance_and_normal(p.position);
                // s < 0 in the fluid: the centre is |s| from the nearest solid point.
                let gap = -s - p.radius;
                if s > 0.0 {
                    stats.inside_solid += 1;
                }
                let mut f_n = 0.0;
                let mut f_t = ZERO;
                let mut roll = ZERO;
                if (terms.double_layer || terms.van_der_waals) && gap < it.dlvo_range() {
                    f_n += it.dlvo_force(p.radius, None, gap);
                }
                let mut f_lt = ZERO;
                let mut lub_torque = ZERO;
                if terms.lubrication {
                    let rate = dot(p.velocity, normal);
                    f_n -= it.lubrication_resistance(p.radius, None, gap) * rate;
                    if it.tangential_rotation {
                        let g = it.tangential_log(p.radius, None, gap);
                        if g > 0.0 {
                            let (f, t) = SurfaceLaw::wall(it.viscosity, p.radius).forces(
                                g,
                                normal,
                                [p.velocity, ZERO],
                                [p.angular_velocity, ZERO],
                            );
                            (f_lt, lub_torque) = (f, t[0]);
                        }
                    } else {
                        let zeta_t = it.tangential_resistance(p.radius, None, gap);
                        if zeta_t > 0.0 {
                            f_lt = scale(axpy(p.velocity, -rate, normal), -zeta_t);
                        }
                    }
                }
                if terms.contact && gap < 0.0 {
                    let v_rel = add(
                        p.velocity,
                        cross(p.angular_velocity, scale(normal, -p.radius)),
                    );
                    let key = (p.id, MEMBRANE);
                    let mut spring = *self.springs.get(&key).unwrap_or(&ZERO);
                    let pair = it.pair(p, None);
                    let c = contact_force(&pair, -gap, normal, v_rel, &mut spring, h);
                    self.springs.insert(key, spring);
                    if pair.rolling_friction > 0.0 {
                        let omega = p.angular_velocity;
                        let rkey = rolling_key(key);
                        let mut theta = *self.springs.get(&rkey).unwrap_or(&ZERO);
                        roll = rolling_torque(
                            &pair, -gap, c.normal, normal, omega, p.inertia, &mut theta, h,
                        );
                        self.springs.insert(rkey, theta);
                        touched.push(rkey);
                    }
                    touched.push(key);
                    f_n += c.normal;
                    f_t = c.tangential;
                    stats.contacts += 1;
                    stats.max_overlap = stats.max_overlap.max(-gap / p.radius);
                }
                force[idx] = add(force[idx], add(axpy(f_t, f_n, normal), f_lt));
                torque[idx] = add(
                    add(axpy(torque[idx], -p.radius, cross(normal, f_t)), roll),
                    lub_torque,
                );
            }
        }

        // Contacts that ended drop their spring.
        if self.springs.len() != touched.len() {
            let keep: std::collections::HashSet<(u64, u64)> = touched.into_iter().collect();
            self.springs.retain(|k, _| keep.contains(k));
        }

        for (idx, p) in self.particles.iter_mut().enumerate() {
            p.force = force[idx];
            p.torque = torque[idx];
        }
        self.peak_overlap = self.peak_overlap.max(stats.max_overlap);
        self.stats = stats;
        self.forces_current = true;
    }

    /// Rebuilds the Verlet list when a particle has moved more than half the skin since
    /// the last build (then no pair can have come within range unseen), or the particles
    /// changed.
    fn refresh_candidates(&mut self) {
        let period = [self.length[1], self.length[2]];
        let stale = self.built_at.len() != self.particles.len()
            || self.particles.iter().zip(&self.built_at).any(|(p, b)| {
                let s = super::neighbours::separation(p.position, *b, period);
                dot(s, s) > 0.25 * self.skin * self.skin
            });
        if stale {
            self.built_at = self.particles.iter().map(|p| p.position).collect();
            self.candidates = self
                .cells
                .pairs(&self.built_at)
                .into_iter()
                .map(|p| (p.i, p.j))
                .collect();
        }
    }

    /// Moves particle `index` to `position` (a validation's next configuration): the forces
    /// are evaluated afresh there before the next kick.
    pub fn place(&mut self, index: usize, position: V3) {
        self.particles[index].position = position;
        self.forces_current = false;
    }

    /// Drops the forces and the neighbour list kept from the last evaluation (a branch's
    /// laws may differ from those that made them): both are made afresh before the next
    /// kick.
    pub fn forget_forces(&mut self) {
        self.built_at.clear();
        self.forces_current = false;
    }

    /// Removes the particles for which `leaves` is true and returns them (their springs go
    /// at the next force evaluation, the neighbour list is rebuilt).
    pub fn remove_where(&mut self, leaves: impl Fn(&Particle) -> bool) -> Vec<Particle> {
        let (gone, kept): (Vec<Particle>, Vec<Particle>) = std::mem::take(&mut self.particles)
            .into_iter()
            .partition(|p| leaves(p));
        self.particles = kept;
        if !gone.is_empty() {
            self.built_at.clear();
            self.forces_current = false;
        }
        gone
    }

    /// Adds a particle (the feed); the Verlet list is rebuilt at the next force evaluation.
    pub fn add(&mut self, particle: Particle) {
        self.particles.push(particle);
        self.built_at.clear();
        self.forces_current = false;
    }

    /// The state a checkpoint keeps.
    pub fn state(&self) -> ParticleState {
        let mut springs: Vec<_> = self.springs.iter().map(|(k, v)| (*k, *v)).collect();
        springs.sort_by_key(|(k, _)| *k);
        ParticleState {
            particles: self.particles.clone(),
            springs,
            candidates: self.candidates.clone(),
            built_at: self.built_at.clone(),
            forces_current: self.forces_current,
            stats: self.stats,
            peak_overlap: self.peak_overlap,
        }
    }

    /// Restores a checkpoint's state onto a system built from the same scenario.
    pub fn restore(&mut self, state: ParticleState) {
        self.particles = state.particles;
        self.springs = state.springs.into_iter().collect();
        self.candidates = state.candidates;
        self.built_at = state.built_at;
        self.forces_current = state.forces_current;
        self.stats = state.stats;
        self.peak_overlap = state.peak_overlap;
    }

    /// Total kinetic energy, J.
    pub fn kinetic_energy(&self) -> f64 {
        self.particles.iter().map(Particle::kinetic_energy).sum()
    }
}
