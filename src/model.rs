//! The model: fluid, rigid bodies (the membrane and the particles) and their coupling; it
//! knows how to take one step. `step()` cannot fail: the simulation's checks stop a run
//! that went unstable.

use crate::config::setup::Setup;
use crate::coupling::Coupling;
use crate::diagnostics::FluxProbe;
use crate::fluid::{FluidSolver, RigidForcing};
use crate::geometry::MembraneGeometry;
use crate::particles::{Particle, ParticleSystem};

pub struct Model {
    pub setup: Setup,
    pub membrane: MembraneGeometry,
    pub fluid: FluidSolver,
    /// The membrane's forcing (φ, at rest).
    pub forcing: RigidForcing,
    /// The particles, if the scenario has any.
    pub coupling: Option<Coupling>,
    pub probe: FluxProbe,
    /// Simulated time, s.
    pub time: f64,
    pub steps: u64,
}

impl Model {
    /// The scenario's membrane.
    pub fn new(setup: Setup) -> Self {
        let membrane = setup.membrane.clone();
        Model::with_membrane(setup, membrane)
    }

    /// Another membrane geometry on the scenario's grid (validation: an endless pore).
    pub fn with_membrane(setup: Setup, membrane: MembraneGeometry) -> Self {
        let grid = setup.grid.clone();
        let params = setup.fluid_params();
        let forcing = RigidForcing::membrane(&grid, &membrane, setup.interface_width());
        let probe = FluxProbe::new(&grid, &membrane);
        Model {
            fluid: FluidSolver::new(grid, params),
            forcing,
            coupling: None,
            probe,
            membrane,
            setup,
            time: 0.0,
            steps: 0,
        }
    }

    /// The scenario's membrane with `particles` in it; without any, and without a feed
    /// (a stage with `feed = true` at a positive concentration), the clean model.
    pub fn with_particles(setup: Setup, particles: Vec<Particle>) -> Self {
        let mut model = Model::new(setup);
        let s = &model.setup.scenario;
        let fed = s.particles.concentration > 0.0 && s.stage.iter().any(|st| st.feed);
        if !particles.is_empty() || (fed && !model.fluid.grid.periodic_x) {
            let system = ParticleSystem::from_scenario(&model.setup.scenario, particles);
            let xi = model.setup.interface_width();
            model.coupling = Some(Coupling::new(&model.fluid.grid, system, &model.forcing, xi));
        }
        model
    }

    /// The particles (empty when there are none).
    pub fn particles(&self) -> &[Particle] {
        self.coupling
            .as_ref()
            .map_or(&[], |c| c.system.particles.as_slice())
    }

    /// Body acceleration −D/ρ along x at a stage's pressure factor, m/s².
    pub fn drive_acceleration(&self, pressure_factor: f64) -> f64 {
        -self.setup.scenario.drive.pressure_gradient * pressure_factor
            / self.setup.scenario.fluid.density
    }

    /// One fluid step at the given pressure factor.
    pub fn step(&mut self, pressure_factor: f64) {
        let accel = self.drive_acceleration(pressure_factor);
        match &mut self.coupling {
            None => self.fluid.step(accel, &self.forcing),
            Some(c) => c.step(&mut self.fluid, &self.forcing, accel),
        }
        self.time += self.setup.scenario.numerics.dt;
        self.steps += 1;
    }

    /// (J, J per pore), m/s.
    pub fn flux(&self) -> (f64, Vec<f64>) {
        self.probe.measure(&self.fluid.grid, &self.fluid.velocity.u)
    }

    /// Fraction of the mid-plane flow that passes inside the solid (φ > 1/2).
    pub fn solid_leakage(&self) -> f64 {
        self.probe.solid_leakage(
            &self.fluid.grid,
            &self.fluid.velocity.u,
            &self.forcing.phi[0],
        )
    }

    /// Mean u_x through the solid feed face away from the pores, over J (0 for an
    /// impermeable wall; `FluxProbe::face_inflow`); NaN where there is no such face.
    pub fn face_inflow(&self) -> f64 {
        self.probe
            .face_inflow(&self.fluid.grid, &self.fluid.velocity.u)
    }

    /// Open fraction of the membrane's mid-plane as built on the grid.
    pub fn porosity(&self) -> f64 {
        self.probe.porosity(&self.fluid.grid, &self.forcing.phi[0])
    }
}
