//! Everything derived from a validated scenario, computed in one place and printed at the
//! start of a run: grid, sub-steps, dimensionless numbers, closed-form references.

use super::Scenario;
use crate::constants::{
    AVOGADRO, BOLTZMANN, ELEMENTARY_CHARGE, LITRES_PER_CUBIC_METRE, VACUUM_PERMITTIVITY,
};
use crate::fluid::wall_offset::{choose_substeps, SubstepChoice};
use crate::geometry::MembraneGeometry;
use crate::grid::Grid;
use crate::references;

/// Derived numbers of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Scales {
    /// Cell size h, m.
    pub h: f64,
    /// Kinematic viscosity ν, m²/s.
    pub nu: f64,
    /// Viscous CFL number ν dt / h² of the full step.
    pub viscous_cfl: f64,
    /// Transmembrane pressure |D| Lx at pressure factor 1, Pa.
    pub transmembrane_pressure: f64,
    /// Debye length κ⁻¹, m.
    pub debye_length: f64,
    /// κ a for the particles.
    pub kappa_a: f64,
    /// Dagan–Weinbaum–Pfeffer estimate of the clean flux for isolated pores, m/s.
    pub flux_estimate: f64,
    /// The same with the first-order pore–pore interaction of the periodic array
    /// (`references::interacting_array_flux`): the clean-membrane reference, m/s.
    pub flux_array_estimate: f64,
    /// Particle Reynolds number d u_max / ν with u_max = 2 × the mean pore velocity of
    /// the estimate (Poiseuille centre-line).
    pub re_p: f64,
    /// Advective CFL u_max dt / h of that estimate.
    pub advective_cfl: f64,
    /// Nominal porosity N π a² / (Ly Lz).
    pub porosity_nominal: f64,
}

/// A validated scenario with its grid, sub-step choice and scales.
#[derive(Debug, Clone)]
pub struct Setup {
    pub scenario: Scenario,
    pub grid: Grid,
    pub membrane: MembraneGeometry,
    pub substeps: SubstepChoice,
    pub scales: Scales,
}

/// Debye length κ⁻¹ = √(ε0 εr kT / (2 N_A e² z² I)), I in mol/m³.
pub fn debye_length(f: &super::Fluid) -> f64 {
    let ionic = f.ionic_strength * LITRES_PER_CUBIC_METRE;
    let z = f64::from(f.valence);
    (VACUUM_PERMITTIVITY * f.relative_permittivity * BOLTZMANN * f.temperature
        / (2.0 * AVOGADRO * ELEMENTARY_CHARGE * ELEMENTARY_CHARGE * z * z * ionic))
        .sqrt()
}

impl Setup {
    /// Derives the setup of a scenario that passed `validate()`.
    pub fn new(scenario: Scenario) -> Self {
        let n = &scenario.numerics;
        let h = scenario.cell_size();
        let cells = |l: f64| (l / h).round() as usize;
        let [lx, ly, lz] = scenario.domain.length;
        let grid = Grid::new(cells(lx), cells(ly), cells(lz), h);
        let membrane = MembraneGeometry::from_scenario(&scenario);
        let nu = scenario.fluid.viscosity / scenario.fluid.density;
        let substeps = choose_substeps(nu, n.dt, h, n.interface_width, n.viscous_substeps);
        let tmp = scenario.transmembrane_pressure();
        let debye = debye_length(&scenario.fluid);
        let flux = references::dagan_membrane_flux(
            tmp,
            scenario.fluid.viscosity,
            membrane.radius,
            membrane.x1 - membrane.x0,
            membrane.pore_count(),
            ly * lz,
        );
        let flux_array = references::interacting_array_flux(
            tmp,
            scenario.fluid.viscosity,
            membrane.radius,
            membrane.x1 - membrane.x0,
            membrane.pores,
            membrane.section,
        );
        let pore_area = std::f64::consts::PI * membrane.radius * membrane.radius;
        let mean_pore_velocity = flux * ly * lz / (membrane.pore_count() as f64 * pore_area);
        let u_max = 2.0 * mean_pore_velocity;
        let scales = Scales {
            h,
            nu,
            viscous_cfl: scenario.viscous_cfl(),
            transmembrane_pressure: tmp,
            debye_length: debye,
            kappa_a: 0.5 * scenario.particles.diameter / debye,
            flux_estimate: flux,
            flux_array_estimate: flux_array,
            re_p: scenario.particles.diameter * u_max / nu,
            advective_cfl: u_max * n.dt / h,
            porosity_nominal: membrane.nominal_porosity(),
        };
        Setup {
            scenario,
            grid,
            membrane,
            substeps,
            scales,
        }
    }

    /// The fluid solver's parameters at this scenario's fluid and numerics.
    pub fn fluid_params(&self) -> crate::fluid::FluidParams {
        let (s, n) = (&self.scenario, &self.scenario.numerics);
        crate::fluid::FluidParams {
            density: s.fluid.density,
            kinematic_viscosity: self.scales.nu,
            dt: n.dt,
            substeps: self.substeps.count,
            project_substeps: n.project_substeps,
            solid_iterations: n.solid_iterations,
            pressure_scheme: n.pressure_scheme,
            thermal_energy: if s.fluid.thermal_fluctuations {
                BOLTZMANN * s.fluid.temperature
            } else {
                0.0
            },
            seed: s.seed,
            advection: true,
        }
    }

    /// Interface width ξ, m.
    pub fn interface_width(&self) -> f64 {
        self.scenario.numerics.interface_width * self.scales.h
    }

    /// The derived numbers, one per line, for the start of a run.
    pub fn describe(&self, porosity_built: f64) -> String {
        let g = &self.grid;
        let s = &self.scales;
        let sc = &self.scenario;
        let k = &self.substeps;
        let mut lines = vec![
            format!("scenario         {}", sc.name),
            format!(
                "cells            {} × {} × {} = {} (h = d/{} = {:.3} nm)",
                g.nx,
                g.ny,
                g.nz,
                g.cells(),
                sc.numerics.cells_per_diameter,
                s.h * 1e9
            ),
            format!(
                "time step        {:.3} ns; {} viscous sub-step(s), ν τ/h² = {:.3} (flat-wall offset {:+.3} cells)",
                sc.numerics.dt * 1e9,
                k.count,
                k.c,
                k.offset_cells
            ),
            format!(
                "interface        ξ = {} cells; lubrication ε = {:.3} cells ({}), h_c = {} cells{}",
                sc.numerics.interface_width,
                sc.numerics.lubrication_offset_cells(),
                if sc.numerics.lubrication_offset > 0.0 {
                    "as set"
                } else {
                    "the fit for ξ"
                },
                sc.numerics.lubrication_cutoff,
                match sc.numerics.tangential_offset_cells() {
                    Some(eps) if sc.numerics.tangential_lubrication => format!(
                        "; tangential ε_t = {eps:.3} cells ({})",
                        if sc.numerics.tangential_lubrication_offset > 0.0 {
                            "as set"
                        } else {
                            "the wall-slide fit"
                        }
                    ),
                    _ => String::new(),
                }
            ),
            format!("viscous CFL      ν dt/h² = {:.3}", s.viscous_cfl),
            format!(
                "Re_p (estimate)  {:.3} (advective CFL {:.3})",
                s.re_p, s.advective_cfl
            ),
            format!(
                "pressure         ΔP = |D| Lx = {:.1} kPa",
                s.transmembrane_pressure * 1e-3
            ),
            format!(
                "Debye length     {:.2} nm (κa = {:.2})",
                s.debye_length * 1e9,
                s.kappa_a
            ),
            format!(
                "porosity         {:.4} as built (nominal {:.4})",
                porosity_built, s.porosity_nominal
            ),
            format!(
                "flux reference   {:.4} m/s (Dagan–Weinbaum–Pfeffer with pore–pore \
                 interaction; isolated pores {:.4})",
                s.flux_array_estimate, s.flux_estimate
            ),
        ];
        let end = sc.total_duration();
        let late: Vec<String> = sc
            .output
            .existence_times
            .iter()
            .filter(|&&t| t > end + 0.5 * sc.numerics.dt)
            .map(|t| format!("{:.4}", t * 1e6))
            .collect();
        if !late.is_empty() && sc.has_particles() {
            lines.push(format!(
                "existence        note: output.existence_times {} µs come after the run's end at \
                 {:.4} µs; they are written only if `foulsim resume DIR --until T` carries it on",
                late.join(", "),
                end * 1e6
            ));
        }
        // As the run steps them.
        let dt = sc.numerics.dt;
        let every = crate::simulation::stepped(sc.output.every, dt);
        if every > end + 0.5 * dt {
            lines.push(format!(
                "timeseries       note: output.every = {:.4} µs is longer than the run ({:.4} µs): \
                 timeseries.csv holds a row per stage end only, too few for the plots and the \
                 stage analysis",
                sc.output.every * 1e6,
                end * 1e6
            ));
        } else {
            let short: Vec<String> = sc
                .stage
                .iter()
                .filter(|st| every > crate::simulation::stepped(st.duration, dt) + 0.5 * dt)
                .map(|st| format!("`{}` ({:.4} µs)", st.name, st.duration * 1e6))
                .collect();
            if !short.is_empty() {
                lines.push(format!(
                    "timeseries       note: stage {} shorter than output.every = {:.4} µs: \
                     a row at its end only, too few for its stage analysis",
                    short.join(", "),
                    sc.output.every * 1e6
                ));
            }
        }
        let rounded = rounded_to_steps(sc);
        if !rounded.is_empty() {
            lines.push(format!(
                "steps            note: given between two time steps, so run at the nearest: {}",
                rounded.join("; ")
            ));
        }
        lines.join("\n")
    }
}

/// The times the run counts in whole steps (`simulation::steps_of`) that are not a whole
/// number of `numerics.dt`, each as `key = given µs → steps, stepped µs`: a stage then
/// lasts, and rows, snapshots and checkpoints then come, at the stepped times.
fn rounded_to_steps(sc: &Scenario) -> Vec<String> {
    let dt = sc.numerics.dt;
    let o = &sc.output;
    let stages = sc
        .stage
        .iter()
        .enumerate()
        .map(|(k, st)| (format!("stage[{k}].duration"), st.duration));
    [
        ("output.every".to_string(), o.every),
        ("output.snapshot_every".to_string(), o.snapshot_every),
        ("output.checkpoint_every".to_string(), o.checkpoint_every),
    ]
    .into_iter()
    .chain(stages)
    .filter_map(|(key, t)| {
        let stepped = crate::simulation::stepped(t, dt);
        (stepped != t).then(|| {
            format!(
                "{key} = {:.6} µs → {} steps ({:.6} µs)",
                t * 1e6,
                crate::simulation::steps_of(t, dt),
                stepped * 1e6
            )
        })
    })
    .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_debye_length_is_30_nm() {
        // DESIGN.md §2: ≈ 30.5 nm for Table 1 (1e-4 mol/L, 1:1, εr = 80, 293.15 K).
        let d = debye_length(&crate::config::Fluid::default());
        assert!((d - 30.45e-9).abs() < 0.1e-9, "{d}");
    }

    #[test]
    fn paper_grid_is_144_72_72() {
        let s = Setup::new(Scenario::default());
        assert_eq!((s.grid.nx, s.grid.ny, s.grid.nz), (144, 72, 72));
        assert!((s.scales.viscous_cfl - 3.24).abs() < 0.01);
        assert!((s.scales.porosity_nominal - 0.441).abs() < 0.001);
    }

    /// A row interval longer than the run, or than one of its stages, is taken (a smoke
    /// run), with a note saying what the time series will lack; the demo gets none.
    #[test]
    fn a_row_interval_longer_than_the_run_is_noted() {
        let at = |sets: &[&str]| {
            let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            Setup::new(crate::config::load_scenario("demo", &sets).unwrap()).describe(0.44)
        };
        assert!(!at(&[]).contains("output.every"));
        let short = at(&["stage.0.duration=2e-8"]);
        assert!(
            short.contains("output.every = 0.0500 µs is longer than the run (0.0200 µs)"),
            "{short}"
        );
        // One short stage among longer ones is named.
        let staged = at(&[
            "stage=[{name=\"f\",duration=1e-6},{name=\"rest\",duration=2e-8,pressure_factor=0.0}]",
        ]);
        assert!(
            staged.contains("stage `rest` (0.0200 µs) shorter than output.every")
                && !staged.contains("`f`"),
            "{staged}"
        );
    }

    /// A time the run counts in steps but given between two steps is named with the
    /// steps it gets; the built-in scenarios' times are whole steps and get no note.
    #[test]
    fn a_time_between_two_steps_is_noted_with_the_steps_it_gets() {
        let at = |name: &str, sets: &[&str]| {
            let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            Setup::new(crate::config::load_scenario(name, &sets).unwrap()).describe(0.44)
        };
        for name in ["demo", "paper-dm3", "paper-backwash"] {
            assert!(!at(name, &[]).contains("between two time steps"), "{name}");
        }
        // The demo's dt is 0.4 ns: 0.0501 µs is 125.25 steps, run as 125.
        let off = at(
            "demo",
            &["output.every=0.0501e-6", "stage.0.duration=1.0003e-6"],
        );
        assert!(
            off.contains("output.every = 0.050100 µs → 125 steps (0.050000 µs)")
                && off.contains("stage[0].duration = 1.000300 µs → 2501 steps (1.000400 µs)")
                && !off.contains("output.snapshot_every"),
            "{off}"
        );
    }
}
