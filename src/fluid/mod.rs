//! The incompressible fluid step with rigid bodies forced through their smoothed profile
//! (paper §2.1, DESIGN.md §2 "Coupling"). One step of length dt:
//!
//! 1. explicit terms `f = (1 − φ)(−∇·(v v) − D/ρ)` on the faces (paper Eq. 6: they act on
//!    the fluid, not inside the bodies);
//! 2. predictor pressure: `∇²p* = ρ ∇·f`, `f̃ = f − ∇p*/ρ` (divergence-free drive);
//! 3. K sub-steps of τ = dt/K: Crank–Nicolson viscosity on the whole field,
//!    `(1 − ν τ/2 ∇²) v' = (1 + ν τ/2 ∇²) v + τ (f̃ + (1 − φ) ∇·S/ρ)`, the random stress S
//!    drawn fresh for each sub-step ([`random_stress`]), each but the last followed by the rigid
//!    forcing `v ← v + φ (v_p − v)`; the last one's result is the predictor v*
//!    (K = 1 is the paper's scheme; K > 1 moves the effective wall onto the nominal surface,
//!    see [`wall_offset`]);
//! 4. corrector: `v** = v* + φ (v_p − v*)`, `∇²p' = (ρ/dt) ∇·v**`,
//!    `v^{n+1} = v** − (dt/ρ) ∇p'`, and `p = p* + p'`.
//!
//! Every linear solve is direct (FFT in y, z; tridiagonal in x). Crank–Nicolson and the
//! projections commute with the divergence under the boundary conditions used (see
//! `operators`), so ∇·v^{n+1} is zero to round-off.

pub mod advection;
pub mod forcing;
pub mod random_stress;
pub mod wall_offset;

use rayon::prelude::*;

use crate::grid::{Grid, Location};
use crate::operators::{add_gradient, divergence_center, Velocity};
use crate::solver::{SpectralSolver, XBoundary};

pub use forcing::RigidForcing;

/// What the coupling learns from a predictor: the explicit acceleration the bodies'
/// interiors were spared, and the velocity before each forcing.
pub trait Exchange {
    /// The unweighted explicit terms: the advection ∇·(v v) and, with the incremental
    /// scheme, −∇p*/ρ (m/s²); the predictor applies them weighted by (1 − φ).
    fn explicit(&mut self, advection: &Velocity, pressure_gradient: Option<&Velocity>);
    /// The velocity about to be forced (and v* at the end of the predictor).
    fn forcing(&mut self, velocity: &Velocity);
    /// The random stress's acceleration ∇·S/ρ of one sub-step of length τ (unweighted; the
    /// predictor applies it weighted by (1 − φ), so the interiors' share goes to the bodies).
    fn noise(&mut self, acceleration: &Velocity, tau: f64);
}

/// Fluid properties and step parameters the solver needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FluidParams {
    /// Density ρ, kg/m³.
    pub density: f64,
    /// Kinematic viscosity ν = μ/ρ, m²/s.
    pub kinematic_viscosity: f64,
    /// Fluid step dt, s.
    pub dt: f64,
    /// Viscous + forcing sub-steps per step.
    pub substeps: u32,
    /// Project (with its own p') after the forcing of every sub-step, not only at the end.
    pub project_substeps: bool,
    /// Extra (zero-interior, project) iterations after the corrector.
    pub solid_iterations: u32,
    /// How the predictor pressure p* is obtained.
    pub pressure_scheme: PressureScheme,
    /// Thermal energy k_B T of the random stress, J (0: no thermal fluctuations).
    pub thermal_energy: f64,
    /// Seed of the random stress's streams.
    pub seed: u64,
    /// Advance the advection term (false: the Stokes equations; validation only).
    pub advection: bool,
}

pub use crate::config::PressureScheme;

/// State and work arrays of the fluid.
pub struct FluidSolver {
    pub grid: Grid,
    pub params: FluidParams,
    /// Velocity, m/s.
    pub velocity: Velocity,
    /// Pressure perturbation p = p* + p' (the drive's linear part D·x excluded), Pa.
    pub pressure: Vec<f64>,
    /// Predictor pressure p* of the last step, Pa.
    pub pressure_predictor: Vec<f64>,
    poisson: SpectralSolver,
    helmholtz_normal: SpectralSolver,
    helmholtz_tangential: SpectralSolver,
    advection: advection::Advection,
    explicit: Velocity,
    gradient: Velocity,
    cell_scratch: Vec<f64>,
    pressure_corrector: Vec<f64>,
    /// The random stress (None: no thermal fluctuations) and its acceleration ∇·S/ρ of the
    /// current sub-step (unweighted: the Crank–Nicolson pass applies 1 − φ).
    random_stress: Option<random_stress::RandomStress>,
    noise: Velocity,
}

/// What a checkpoint keeps of a fluid solver: everything a step reads that the scenario
/// does not give (the solvers and scratch arrays are rebuilt).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct FluidState {
    pub velocity: Velocity,
    pub pressure: Vec<f64>,
    pub pressure_predictor: Vec<f64>,
    /// Random-stress draws made (0 without thermal fluctuations).
    pub noise_draws: u64,
}

impl FluidSolver {
    /// The state a checkpoint keeps.
    pub fn state(&self) -> FluidState {
        FluidState {
            velocity: self.velocity.clone(),
            pressure: self.pressure.clone(),
            pressure_predictor: self.pressure_predictor.clone(),
            noise_draws: self.random_stress.as_ref().map_or(0, |r| r.draws()),
        }
    }

    /// Restores a checkpoint's state onto a solver built from the same scenario.
    pub fn restore(&mut self, state: FluidState) {
        assert_eq!(
            state.velocity.u.len(),
            self.velocity.u.len(),
            "checkpoint grid"
        );
        assert_eq!(state.pressure.len(), self.pressure.len(), "checkpoint grid");
        self.velocity = state.velocity;
        self.pressure = state.pressure;
        self.pressure_predictor = state.pressure_predictor;
        if let Some(r) = self.random_stress.as_mut() {
            r.set_draws(state.noise_draws);
        }
    }

    pub fn new(grid: Grid, params: FluidParams) -> Self {
        let (nx, ny, nz, h) = (grid.nx, grid.ny, grid.nz, grid.h);
        let alpha = 0.5 * params.kinematic_viscosity * params.dt / f64::from(params.substeps);
        // Bounded x: p and v, w vanish on the end faces, ∂u/∂x = 0 there. Periodic x: the
        // x-face array's distinct planes are nx, like the others'.
        let (cells_bc, normal_bc, normal_planes) = if grid.periodic_x {
            (XBoundary::Periodic, XBoundary::Periodic, nx)
        } else {
            (XBoundary::DirichletAtFace, XBoundary::NeumannAtNode, nx + 1)
        };
        FluidSolver {
            velocity: Velocity::zeros(&grid),
            pressure: grid.zeros(Location::Center),
            pressure_predictor: grid.zeros(Location::Center),
            poisson: SpectralSolver::new(nx, ny, nz, h, cells_bc, 0.0, 1.0),
            helmholtz_normal: SpectralSolver::new(normal_planes, ny, nz, h, normal_bc, 1.0, -alpha),
            helmholtz_tangential: SpectralSolver::new(nx, ny, nz, h, cells_bc, 1.0, -alpha),
            advection: advection::Advection::new(&grid),
            explicit: Velocity::zeros(&grid),
            gradient: Velocity::zeros(&grid),
            cell_scratch: grid.zeros(Location::Center),
            pressure_corrector: grid.zeros(Location::Center),
            random_stress: (params.thermal_energy > 0.0).then(|| {
                let viscosity = params.kinematic_viscosity * params.density;
                random_stress::RandomStress::new(
                    &grid,
                    params.thermal_energy,
                    viscosity,
                    params.seed,
                )
            }),
            noise: Velocity::zeros(&grid),
            grid,
            params,
        }
    }

    /// One fluid step under body acceleration `accel_x` (= −D_x/ρ, m/s²) with the rigid
    /// bodies of `forcing` at rest or moving as given. Infallible: instability is detected
    /// by the caller's checks.
    pub fn step(&mut self, accel_x: f64, forcing: &RigidForcing) {
        self.predict(accel_x, forcing, None);
        self.correct(forcing);
    }

    /// Steps 1–3: the predictor v*. With `exchange` (the coupling), the explicit momentum
    /// withheld from the bodies is reported first, the forcing between the viscous
    /// sub-steps is applied on its own (not fused into the solves), and `exchange` sees the
    /// velocity before each forcing and once more at the end (v*).
    pub fn predict(
        &mut self,
        accel_x: f64,
        forcing: &RigidForcing,
        mut exchange: Option<&mut dyn Exchange>,
    ) {
        let g = self.grid.clone();
        let FluidParams {
            density: rho,
            dt,
            substeps,
            ..
        } = self.params;

        // 1. Explicit terms, weighted by (1 − φ).
        if self.params.advection {
            self.advection
                .compute(&g, &self.velocity, &mut self.explicit);
        } else {
            self.explicit.set_zero();
        }
        let incremental = self.params.pressure_scheme == PressureScheme::Incremental;
        if incremental {
            // p* = p^n, its gradient acting on the fluid only, like the body force; the
            // corrector's p' is then only the increment, which vanishes in steady flow.
            self.pressure_predictor.copy_from_slice(&self.pressure);
            self.gradient.set_zero();
            add_gradient(&g, &self.pressure_predictor, -1.0 / rho, &mut self.gradient);
        }
        if let Some(exchange) = exchange.as_mut() {
            exchange.explicit(&self.explicit, incremental.then_some(&self.gradient));
        }
        let body = [accel_x, 0.0, 0.0];
        for (c, f) in self.explicit.components_mut().into_iter().enumerate() {
            let phi = &forcing.phi[c];
            let b = body[c];
            f.par_iter_mut().zip(phi.par_iter()).for_each(|(f, &p)| {
                *f = (1.0 - p) * (b - *f);
            });
        }

        // 2. Predictor pressure.
        if incremental {
            for (c, (f, grad)) in self
                .explicit
                .components_mut()
                .into_iter()
                .zip(self.gradient.components())
                .enumerate()
            {
                f.par_iter_mut()
                    .zip(grad.par_iter().zip(forcing.phi[c].par_iter()))
                    .for_each(|(f, (gr, p))| *f += (1.0 - p) * gr);
            }
        } else {
            // p* makes the explicit drive divergence-free (paper Eq. 10); its gradient acts
            // everywhere, bodies included (the forcing exchange then carries it to them).
            divergence_center(&g, &self.explicit, &mut self.cell_scratch);
            self.cell_scratch.par_iter_mut().for_each(|d| *d *= rho);
            self.poisson
                .solve(&self.cell_scratch, &mut self.pressure_predictor);
            add_gradient(&g, &self.pressure_predictor, -1.0 / rho, &mut self.explicit);
        }

        // 3. Viscous sub-steps with the rigid forcing between them.
        let tau = dt / f64::from(substeps);
        self.pressure.copy_from_slice(&self.pressure_predictor);
        for s in 0..substeps {
            let last = s + 1 == substeps;
            let noise = self
                .draw_noise(tau, exchange.as_deref_mut())
                .then_some(&forcing.phi);
            match exchange.as_mut() {
                None => self.crank_nicolson(tau, (!last).then_some(forcing), noise),
                Some(exchange) => {
                    self.crank_nicolson(tau, None, noise);
                    exchange.forcing(&self.velocity);
                    if !last {
                        forcing.apply(&mut self.velocity);
                        self.grid.sync_periodic_faces(&mut self.velocity.u);
                    }
                }
            }
            if !last && self.params.project_substeps {
                self.project(tau);
            }
        }
    }

    /// With thermal fluctuations, draws the sub-step's random stress, writes its
    /// acceleration ∇·S/ρ into `noise` and reports it to `exchange` (the Crank–Nicolson
    /// step applies it weighted by (1 − φ)). Returns whether there is noise.
    fn draw_noise<'e>(&mut self, tau: f64, exchange: Option<&mut (dyn Exchange + 'e)>) -> bool {
        let Some(stress) = self.random_stress.as_mut() else {
            return false;
        };
        stress.draw(&self.grid, tau);
        stress.divergence(&self.grid, self.params.density, &mut self.noise);
        if let Some(exchange) = exchange {
            exchange.noise(&self.noise, tau);
        }
        true
    }

    /// Step 4: the corrector with the bodies' new rigid velocity in `forcing`.
    pub fn correct(&mut self, forcing: &RigidForcing) {
        let dt = self.params.dt;
        // 4. Corrector: force the bodies, project with p'.
        forcing.apply(&mut self.velocity);
        self.grid.sync_periodic_faces(&mut self.velocity.u);
        self.project(dt);
        // 5. Hold the bodies' interiors: the projection put back a potential flow through
        //    them; zero it where φ ≥ SOLID_INTERIOR and project again (alternating projections).
        for _ in 0..self.params.solid_iterations {
            forcing.clear_interior(&mut self.velocity);
            self.grid.sync_periodic_faces(&mut self.velocity.u);
            self.project(dt);
        }
    }

    /// `∇²p' = (ρ/τ) ∇·v`, `v ← v − (τ/ρ) ∇p'`; p' is added to the pressure (as an
    /// impulse over the step when τ is a sub-step).
    fn project(&mut self, tau: f64) {
        let g = &self.grid;
        let rho = self.params.density;
        divergence_center(g, &self.velocity, &mut self.cell_scratch);
        let scale = rho / tau;
        self.cell_scratch.par_iter_mut().for_each(|d| *d *= scale);
        self.poisson
            .solve(&self.cell_scratch, &mut self.pressure_corrector);
        add_gradient(g, &self.pressure_corrector, -tau / rho, &mut self.velocity);
        let weight = tau / self.params.dt;
        self.pressure
            .par_iter_mut()
            .zip(self.pressure_corrector.par_iter())
            .for_each(|(p, b)| *p += weight * b);
    }

    /// v ← CN step of τ with drive f̃ (plus the sub-step's noise weighted by 1 − φ, with
    /// `noise_phi` = φ): v' = 2 (1 − ατ∇²)⁻¹ (v + τ f̃/2) − v, then, with `forcing`, the rigid forcing
    /// v' + φ (v_p − v'). The right-hand side is built and the result combined row by row
    /// inside the solver's transforms: no sweeps of their own.
    fn crank_nicolson(
        &mut self,
        tau: f64,
        forcing: Option<&RigidForcing>,
        noise_phi: Option<&[Vec<f64>; 3]>,
    ) {
        let half_tau = 0.5 * tau;
        let (ny, nz) = (self.grid.ny, self.grid.nz);
        let normal_len = self.grid.distinct_planes(Location::FaceX) * self.grid.plane_len();
        type Row<'a> = (&'a mut Vec<f64>, &'a Vec<f64>, &'a Vec<f64>, bool);
        let comps: [Row; 3] = [
            (&mut self.velocity.u, &self.explicit.u, &self.noise.u, true),
            (&mut self.velocity.v, &self.explicit.v, &self.noise.v, false),
            (&mut self.velocity.w, &self.explicit.w, &self.noise.w, false),
        ];
        for (c, (vel, drive, noise, normal)) in comps.into_iter().enumerate() {
            let solver = if normal {
                &mut self.helmholtz_normal
            } else {
                &mut self.helmholtz_tangential
            };
            let row = |i: usize, j: usize| (i * ny + j) * nz;
            {
                let v: &[f64] = vel;
                solver.forward(|i, j, out| {
                    let at = row(i, j);
                    let rows = out.iter_mut().zip(&v[at..at + nz]).zip(&drive[at..at + nz]);
                    if let Some(phi) = noise_phi {
                        let weighted = noise[at..at + nz].iter().zip(&phi[c][at..at + nz]);
                        for (((o, v), f), (n, p)) in rows.zip(weighted) {
                            *o = v + half_tau * (f + (1.0 - p) * n);
                        }
                    } else {
                        for ((o, v), f) in rows {
                            *o = v + half_tau * f;
                        }
                    }
                });
            }
            let phi = forcing.map(|f| &f.phi[c][..]);
            let rigid = forcing
                .and_then(|f| f.rigid_velocity.as_ref())
                .map(|r| &r.components()[c][..]);
            let len = if normal { normal_len } else { vel.len() };
            solver.inverse(&mut vel[..len], |i, j, y, out| {
                let at = row(i, j);
                for (k, (o, y)) in out.iter_mut().zip(y).enumerate() {
                    let next = 2.0 * y - *o;
                    *o = match (phi, rigid) {
                        (None, _) => next,
                        (Some(p), None) => next * (1.0 - p[at + k]),
                        (Some(p), Some(r)) => next + p[at + k] * (r[at + k] - next),
                    };
                }
            });
        }
        self.grid.sync_periodic_faces(&mut self.velocity.u);
    }

    /// Flow rate through x-face plane i, m³/s.
    pub fn plane_flow(&self, i: usize) -> f64 {
        let g = &self.grid;
        let plane = &self.velocity.u[i * g.plane_len()..(i + 1) * g.plane_len()];
        plane.iter().sum::<f64>() * g.h * g.h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(substeps: u32) -> FluidParams {
        FluidParams {
            density: 1000.0,
            kinematic_viscosity: 1e-6,
            dt: 4e-10,
            substeps,
            project_substeps: false,
            solid_iterations: 0,
            pressure_scheme: PressureScheme::Incremental,
            thermal_energy: 0.0,
            seed: 1,
            advection: true,
        }
    }

    /// In a fully periodic box a shear wave v = sin(2πx/L) decays by the Crank–Nicolson
    /// factor of its discrete wavenumber each sub-step, and stays divergence-free.
    #[test]
    fn periodic_shear_wave_decays_at_the_discrete_rate() {
        let (n, h) = (16, 1e-8);
        let g = Grid::periodic(n, 8, 8, h);
        let mut fluid = FluidSolver::new(g.clone(), params(3));
        let lx = g.lengths()[0];
        let tau = 2.0 * std::f64::consts::PI;
        fluid.velocity.v = g.sample(Location::FaceY, |p| (tau * p[0] / lx).sin());
        let forcing = RigidForcing::none(&g);
        let steps = 10;
        for _ in 0..steps {
            fluid.step(0.0, &forcing);
        }
        let lam = 4.0 / (h * h) * (std::f64::consts::PI / n as f64).sin().powi(2);
        let alpha = 0.5 * 1e-6 * 4e-10 / 3.0;
        let factor = ((1.0 - alpha * lam) / (1.0 + alpha * lam)).powi(3 * steps);
        let expected = g.sample(Location::FaceY, |p| factor * (tau * p[0] / lx).sin());
        let err = fluid
            .velocity
            .v
            .iter()
            .zip(&expected)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(err < 1e-12, "max error {err}");
        let other = fluid
            .velocity
            .u
            .iter()
            .chain(&fluid.velocity.w)
            .fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(other < 1e-12, "u, w reach {other}");
        assert!(
            fluid.velocity.max_abs().is_finite() && fluid.pressure.iter().all(|p| p.is_finite())
        );
    }

    /// A uniform stream through a periodic box is a steady solution: it stays, exactly.
    #[test]
    fn periodic_uniform_stream_is_steady() {
        let g = Grid::periodic(8, 6, 4, 1e-8);
        let mut fluid = FluidSolver::new(g.clone(), params(5));
        fluid.velocity.u.iter_mut().for_each(|u| *u = 1e-3);
        let forcing = RigidForcing::none(&g);
        for _ in 0..5 {
            fluid.step(0.0, &forcing);
        }
        let dev = fluid
            .velocity
            .u
            .iter()
            .fold(0.0f64, |m, u| m.max((u - 1e-3).abs()));
        assert!(dev < 1e-15, "u deviates by {dev}");
        assert!(fluid
            .velocity
            .u
            .iter()
            .chain(&fluid.pressure)
            .all(|x| x.is_finite()));
    }
}
