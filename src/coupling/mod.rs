//! Two-way coupling of fluid and particles by the smoothed-profile method with the
//! two-step pressure (paper §2.1, DESIGN.md §2 "Coupling"). One step:
//!
//! 1. profiles φ_l and the rigid field v_p^n at the particles' positions ([`profile`]);
//! 2. predictor v* of the fluid ([`FluidSolver::predict`]), the forcing between its viscous
//!    sub-steps holding the particles' interiors to v_p^n;
//! 3. hydrodynamic force and torque from the momentum the forcing exchanged,
//!    `F_l = (ρ/Δt) Σ_events ∫ w_l (v − v_p) dV` (paper Eqs. 5, 14, 15; the last event is
//!    v* itself), plus what the (1 − φ) weighting of the explicit terms kept from the
//!    interior (`ρ ∫ w_l (−∇·(vv) − ∇p*/ρ) dV`: the advected momentum and the force of
//!    p*; `ρ Σ_sub-steps (τ/Δt) ∫ w_l ∇·S/ρ dV`, the random stress's traction; and
//!    `ρ ∫ w_l b dV`, the drive's, b = |D|/ρ along x: the paper's ∫ φ_l D dV, on the
//!    volume the grid gives the particle, as the pressure's force is);
//! 4. the particles advance over Δt with F_l, T_l held, every particle force sub-cycled
//!    ([`ParticleSystem::advance`]);
//! 5. corrector ([`FluidSolver::correct`]) with v_p^{n+1} (new V, Ω on the same profiles):
//!    divergence-free, rigid inside every particle;
//! 6. particles within a radius of the permeate end (passed) or the feed end (washed
//!    away) are counted and removed.
//!
//! With the same profiles in 3 and 5 the momentum taken from the fluid is exactly what the
//! particles receive, less the momentum of the fluid inside them: per step,
//! Δ(ρ ∫ v dV) + Σ M ΔV = ρ Σ ∫ w (ΔV + ΔΩ × (r − X)) dV + the drive and the membrane's
//! reaction (test `coupled_step_conserves_momentum`).

pub mod feed;
pub mod placement;
pub mod profile;

pub use profile::ParticleProfiles;

use crate::fluid::{Exchange, FluidSolver, RigidForcing};
use crate::grid::Grid;
use crate::operators::Velocity;
use crate::particles::{Motion, ParticleSystem};
use crate::vec3::{scale, V3, ZERO};

/// Collects, per particle, the momentum (per unit ρ h³) the fluid step exchanges with it.
struct StepExchange<'a> {
    profiles: &'a ParticleProfiles,
    forcing: &'a RigidForcing,
    acc: &'a mut [(V3, V3)],
    dt: f64,
}

impl Exchange for StepExchange<'_> {
    /// What the (1 − φ) weighting withheld from the interior goes to the body: the momentum
    /// advected into it and, with the incremental scheme, the force of p* on it
    /// (−∫ φ ∇p* dV, the pressure drop across a particle).
    fn explicit(&mut self, advection: &Velocity, pressure_gradient: Option<&Velocity>) {
        self.profiles
            .accumulate_field(advection, -self.dt, self.acc);
        if let Some(g) = pressure_gradient {
            self.profiles.accumulate_field(g, self.dt, self.acc);
        }
    }

    fn forcing(&mut self, velocity: &Velocity) {
        self.profiles
            .accumulate_exchange(velocity, self.forcing, self.acc);
    }

    /// The random stress's share inside a particle (the traction of S on its smoothed
    /// surface) goes to the body.
    fn noise(&mut self, acceleration: &Velocity, tau: f64) {
        self.profiles.accumulate_field(acceleration, tau, self.acc);
    }
}

/// The particles in the fluid.
pub struct Coupling {
    pub system: ParticleSystem,
    pub profiles: ParticleProfiles,
    /// The membrane's and the particles' φ and v_p together.
    pub forcing: RigidForcing,
    /// Interface width ξ, m.
    pub xi: f64,
    /// Particles removed at the permeate end (passed) and at the feed end (washed away).
    pub passed: usize,
    pub washed_away: usize,
}

impl Coupling {
    /// `membrane` is the membrane's own forcing (φ only); it is copied as the base. On an
    /// x-periodic grid (the validation boxes) the particle system holds one particle, or
    /// only held ones (a fixed array): its neighbour search is periodic in y and z only.
    pub fn new(grid: &Grid, system: ParticleSystem, membrane: &RigidForcing, xi: f64) -> Self {
        assert!(
            !grid.periodic_x
                || system.particles.len() <= 1
                || system.particles.iter().all(|p| p.motion == Motion::Held),
            "an x-periodic box takes one particle, or held ones only"
        );
        let forcing = RigidForcing {
            phi: membrane.phi.clone(),
            rigid_velocity: Some(Velocity::zeros(grid)),
        };
        Coupling {
            system,
            profiles: ParticleProfiles::new(grid),
            forcing,
            xi,
            passed: 0,
            washed_away: 0,
        }
    }

    /// On an x-periodic grid the profiles live on the distinct planes: the copied last
    /// x-face plane of φ and v_p follows the first (the explicit terms' (1 − φ) weighting
    /// reads it).
    fn sync_periodic(&mut self, g: &Grid) {
        g.sync_periodic_faces(&mut self.forcing.phi[0]);
        if let Some(vp) = self.forcing.rigid_velocity.as_mut() {
            g.sync_periodic_faces(&mut vp.u);
        }
    }

    /// One coupled step of the fluid and the particles at body acceleration `accel_x`.
    pub fn step(&mut self, fluid: &mut FluidSolver, membrane: &RigidForcing, accel_x: f64) {
        let g = fluid.grid.clone();
        let (rho, dt) = (fluid.params.density, fluid.params.dt);
        self.profiles.build(
            &g,
            &self.system.particles,
            self.xi,
            membrane,
            &mut self.forcing,
        );
        self.sync_periodic(&g);
        let mut acc = vec![(ZERO, ZERO); self.system.particles.len()];
        {
            let mut hook = StepExchange {
                profiles: &self.profiles,
                forcing: &self.forcing,
                acc: &mut acc,
                dt,
            };
            fluid.predict(accel_x, &self.forcing, Some(&mut hook));
        }
        // The drive's share: the body acceleration the (1 − φ) weighting kept from each
        // interior, ρ ∫ w_l b dV (the paper's ∫ φ_l D dV in Eq. 14). On the profile's
        // volume, not the sphere's: the pressure's force acts on that volume too, so that
        // where the true pressure is level (the open feed, where p rises at |D| to offset
        // the drive) the two cancel and a particle moves with the fluid. With V_p instead
        // it lagged by (V_grid − V_p)|D| over its drag, V_grid/V_p = 1 + π²ξ²/(4a²): 5.6 %
        // of the clean flow at d/4.
        self.profiles
            .accumulate_uniform([accel_x, 0.0, 0.0], dt, &mut acc);
        let per_impulse = rho * g.h * g.h * g.h / dt;
        // The hydrodynamic force and torque, held by the particle update (and written to
        // particles.csv from there).
        for (p, (m, l)) in self.system.particles.iter_mut().zip(&acc) {
            p.external_force = scale(*m, per_impulse);
            p.external_torque = scale(*l, per_impulse);
        }
        self.system.advance(dt);
        self.profiles
            .set_rigid_velocity(&self.system.particles, &mut self.forcing);
        self.sync_periodic(&g);
        fluid.correct(&self.forcing);
        let lx = self.system.length[0];
        if g.periodic_x {
            for p in &mut self.system.particles {
                p.position[0] = p.position[0].rem_euclid(lx);
            }
            return;
        }
        // A centre within a radius of an x end has left the domain: counted and removed
        // (its profile goes with the next build).
        let gone = self
            .system
            .remove_where(|p| p.position[0] > lx - p.radius || p.position[0] < p.radius);
        for p in gone {
            if p.position[0] > 0.5 * lx {
                self.passed += 1;
            } else {
                self.washed_away += 1;
            }
        }
    }
}
