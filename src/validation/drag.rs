//! `drag`: Stokes flow through a simple-cubic array of fixed spheres. One sphere is held
//! at the centre of a fully periodic box of side L (the array's unit cell), the fluid is
//! driven along x by a uniform body force, and the dimensionless drag
//! `K = F / (6π μ a U)` is compared with Hasimoto (1959) as extended by Sangani & Acrivos
//! (1982) ([`crate::references::simple_cubic_drag`]), which Zick & Homsy (1982) confirm.
//! F is the force the coupling gives the sphere (the momentum the forcing took from the
//! fluid plus the drive's share on the sphere's volume, the analogue of the mean pressure
//! gradient's); U is the superficial velocity, the mean of u over the whole box, sphere
//! included (where u is held at 0).
//!
//! The mean flow settles on the Darcy time ρk/μ (k = L³/(6πaK), ~1200 steps at L = 8d),
//! far slower than the flow around the sphere (L²/(4π²ν), ~40 steps). So every
//! [`REBALANCE_STEPS`] the drive is reset to the drag just measured (the force balance of
//! the steady state): the mean flow then stops drifting within a few resets. The run ends
//! when K changes by less than [`SETTLED`] over a reset and the drive balances the drag.

use super::{Options, Row};
use crate::config::{load_scenario, setup::Setup, Scenario};
use crate::coupling::Coupling;
use crate::fluid::{FluidSolver, RigidForcing};
use crate::grid::{Grid, Location};
use crate::particles::{Interactions, Motion, Particle, ParticleSystem, Terms};
use crate::references::simple_cubic_drag;

/// Steps between drive resets (and between the convergence checks).
pub const REBALANCE_STEPS: u64 = 20;
/// Relative change of the measured quantity over one check that counts as settled.
pub const SETTLED: f64 = 1e-5;
/// Steps allowed before giving up.
pub const MAX_STEPS: u64 = 4000;
/// Superficial velocity of the runs, m/s (particle Reynolds number 1e-4: Stokes flow).
pub const MEAN_VELOCITY: f64 = 1e-3;

/// A fully periodic cube with one held sphere at its centre, at the paper's fluid,
/// particle and numerics (`clean-dm3`), resolution `cpd` cells per diameter.
pub struct PeriodicBox {
    pub scenario: Scenario,
    pub fluid: FluidSolver,
    pub coupling: Coupling,
    pub bodies: RigidForcing,
    /// Side L, m.
    pub side: f64,
}

impl PeriodicBox {
    pub fn new(cpd: u32, box_diameters: f64) -> anyhow::Result<Self> {
        PeriodicBox::with_sets(cpd, box_diameters, &[])
    }

    /// As [`PeriodicBox::new`] with more scenario settings (`key=value`).
    pub fn with_sets(cpd: u32, box_diameters: f64, sets: &[String]) -> anyhow::Result<Self> {
        let mut all = vec![format!("numerics.cells_per_diameter={cpd}")];
        all.extend_from_slice(sets);
        let s = load_scenario("clean-dm3", &all)?;
        let setup = Setup::new(s.clone());
        let d = s.particles.diameter;
        let n = (box_diameters * f64::from(cpd)).round() as usize;
        anyhow::ensure!(
            n >= 4 && n.is_multiple_of(2),
            "--box {box_diameters} at --resolution {cpd} gives {n} cells per side: \
             expected an even count of at least 4"
        );
        let h = setup.scales.h;
        let side = n as f64 * h;
        let grid = Grid::periodic(n, n, n, h);
        let params = setup.fluid_params();
        let centre = [0.5 * side; 3];
        let mut sphere = Particle::new(0, 0.5 * d, s.particles.density, centre, [0.0; 3]);
        sphere.motion = Motion::Held;
        let mut interactions = Interactions::from_scenario(&s);
        interactions.terms = Terms::CONTACT_ONLY;
        let system = ParticleSystem::new(
            vec![sphere],
            interactions,
            None,
            [side; 3],
            s.numerics.particle_integrator,
            s.numerics.particle_safety(),
        );
        let bodies = RigidForcing::none(&grid);
        let coupling = Coupling::new(&grid, system, &bodies, setup.interface_width());
        Ok(PeriodicBox {
            fluid: FluidSolver::new(grid, params),
            coupling,
            bodies,
            side,
            scenario: s,
        })
    }

    pub fn step(&mut self, accel_x: f64) {
        self.coupling.step(&mut self.fluid, &self.bodies, accel_x);
    }

    pub fn sphere(&self) -> &Particle {
        &self.coupling.system.particles[0]
    }

    pub fn sphere_mut(&mut self) -> &mut Particle {
        &mut self.coupling.system.particles[0]
    }

    /// Mean of u over the box (the distinct x-faces), m/s.
    pub fn mean_u(&self) -> f64 {
        let g = &self.fluid.grid;
        let len = g.distinct_planes(Location::FaceX) * g.plane_len();
        self.fluid.velocity.u[..len].iter().sum::<f64>() / len as f64
    }

    /// Σ (1 − φ) h³ over the distinct x-faces plus the sphere's volume, m³: what a unit
    /// body acceleration drives, per unit density.
    pub fn driven_volume(&self) -> f64 {
        let g = &self.fluid.grid;
        let len = g.distinct_planes(Location::FaceX) * g.plane_len();
        let fluid: f64 = self.coupling.forcing.phi[0][..len]
            .iter()
            .map(|p| 1.0 - p)
            .sum();
        fluid * g.h.powi(3) + crate::particles::system::sphere_volume(self.sphere().radius)
    }

    pub fn viscosity(&self) -> f64 {
        self.scenario.fluid.viscosity
    }
}

/// The measured array drag.
#[derive(Debug, Clone, Copy)]
pub struct ArrayDrag {
    /// K = F / (6πμaU).
    pub k: f64,
    /// Solid fraction (4/3)πa³/L³.
    pub concentration: f64,
    pub steps: u64,
    pub settled: bool,
}

/// Runs the array at `cpd` cells per diameter, box side `box_diameters` diameters.
pub fn array_drag(cpd: u32, box_diameters: f64) -> anyhow::Result<ArrayDrag> {
    let mut b = PeriodicBox::new(cpd, box_diameters)?;
    let a = b.sphere().radius;
    let rho = b.scenario.fluid.density;
    let stokes = 6.0 * std::f64::consts::PI * b.viscosity() * a;
    let volume = b.side.powi(3);
    // Start from the uniform stream and the drive of an isolated sphere (K = 1): the
    // resets then find the array's balance.
    b.fluid
        .velocity
        .u
        .iter_mut()
        .for_each(|u| *u = MEAN_VELOCITY);
    // The drive acts on the fluid weighted by 1 − φ and on the sphere's volume V_p: the
    // momentum it puts in per unit acceleration is ρ (Σ (1 − φ) h³ + V_p), not ρ L³ (the
    // grid's ∫φ differs from V_p by a few % of V_p).
    b.step(0.0);
    let driven = rho * b.driven_volume();
    let mut accel = stokes * MEAN_VELOCITY / driven;
    let mut last_k = f64::NAN;
    let mut steps = 0;
    let mut settled = false;
    while steps < MAX_STEPS {
        for _ in 0..REBALANCE_STEPS {
            b.step(accel);
        }
        steps += REBALANCE_STEPS;
        let force = b.sphere().external_force[0];
        let k = force / (stokes * b.mean_u());
        let balance = force / (driven * accel) - 1.0;
        if ((k - last_k) / k).abs() < SETTLED && balance.abs() < 10.0 * SETTLED {
            settled = true;
            last_k = k;
            break;
        }
        last_k = k;
        accel = force / driven;
    }
    Ok(ArrayDrag {
        k: last_k,
        concentration: crate::particles::system::sphere_volume(a) / volume,
        steps,
        settled,
    })
}

/// The box sides (diameters) of `drag` and `torque`: `--box L`, else 4d and 8d.
pub fn box_sides(options: &Options) -> Vec<f64> {
    match options.box_diameters {
        Some(l) => vec![l],
        None => vec![4.0, 8.0],
    }
}

/// Tolerance on K at 9 cells per diameter (the 5 %: the smoothed profile's
/// interface of one cell leaves the sphere's hydrodynamic radius uncertain by a few % of a).
const DRAG_TOLERANCE: f64 = 0.05;

pub fn run(options: &Options) -> anyhow::Result<Vec<Row>> {
    let cpd = options.resolution.unwrap_or(9);
    let boxes = box_sides(options);
    let mut rows = Vec::new();
    for &l in &boxes {
        let r = array_drag(cpd, l)?;
        rows.push(Row::new(
            "drag",
            format!(
                "K, SC array L = {l}d (c = {:.2e}), d/{cpd}{}",
                r.concentration,
                if r.settled { "" } else { " NOT SETTLED" }
            ),
            if r.settled { r.k } else { f64::NAN },
            simple_cubic_drag(r.concentration),
            DRAG_TOLERANCE,
            "Hasimoto/Sangani–Acrivos; interface of one cell",
        ));
    }
    if options.box_diameters.is_none() {
        // Convergence at L = 4d: the error at d/12 against the one at d/6.
        let coarse = array_drag(6, 4.0)?;
        let fine = array_drag(12, 4.0)?;
        let reference = simple_cubic_drag(coarse.concentration);
        let (e6, e12) = (coarse.k / reference - 1.0, fine.k / reference - 1.0);
        rows.push(Row::new(
            "drag",
            format!(
                "|K error| d/12 over d/6, L = 4d ({:+.2} % / {:+.2} %)",
                100.0 * e12,
                100.0 * e6
            ),
            (e12 / e6).abs(),
            0.0,
            1.0 - 1e-9,
            "converges with resolution: below 1",
        ));
    }
    Ok(rows)
}
