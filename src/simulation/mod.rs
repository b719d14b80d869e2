//! A simulation: the model with the clock, the stages of the protocol, the diagnostics and
//! the output writers on their schedules, progress, and the health checks.

pub mod progress;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context};
use serde::Serialize;

use crate::config::setup::Setup;
use crate::diagnostics::SteadyDetector;
use crate::model::Model;
use crate::operators::relative_divergence;
use crate::output::{fields::write_fields, vtk::write_collection};
use progress::Progress;

/// Per-stage figures of `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct StageSummary {
    pub name: String,
    /// Flux at the stage's first step and its last, m/s.
    pub j_start: f64,
    pub j_end: f64,
    /// Total resistance ΔP/(μ J) at the end, 1/m.
    pub rt_end: f64,
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub scenario: String,
    /// Clean steady flux J0, m/s: J at the last moment of the first stage at which the flux
    /// was steady by the stated criterion (or its last flux if never; then `steady` is false).
    pub j0: f64,
    /// Simulated time at which J0 was taken, s.
    pub j0_time: f64,
    pub steady: bool,
    /// The criterion for `steady`.
    pub steady_criterion: String,
    /// ΔP / (μ J0), 1/m.
    pub membrane_resistance: f64,
    /// Dagan–Weinbaum–Pfeffer estimate for isolated pores, m/s.
    pub j_reference_dagan: f64,
    /// The same with the first-order pore–pore interaction of the array, m/s: the
    /// reference `foulsim validate clean-membrane` checks J0 against.
    pub j_reference_array: f64,
    pub flux_final: f64,
    /// Largest particle Reynolds number d max|u| / ν seen (with thermal fluctuations, of
    /// the velocity averaged over each output interval).
    pub re_p_max: f64,
    pub steps: u64,
    pub wall_seconds: f64,
    pub ms_per_step: f64,
    pub cells: usize,
    pub grid: [usize; 3],
    pub cell_size: f64,
    pub dt: f64,
    pub viscous_substeps: u32,
    /// Open area fraction of the membrane's mid-plane as built (mean of 1 − φ).
    pub porosity: f64,
    pub porosity_nominal: f64,
    /// Particles at the start (0: a clean run).
    pub particles: usize,
    /// Largest contact overlap seen at any particle sub-step, over the radius.
    pub max_particle_overlap: f64,
    /// Particles removed at the permeate end and at the feed end.
    pub passed: usize,
    pub washed_away: usize,
    /// Fraction of the final mid-plane flow carried inside the solid (φ > 1/2).
    pub solid_leakage: f64,
    /// Largest max|∇·v| h / max|v| after any step.
    pub max_relative_divergence: f64,
    pub threads: usize,
    pub stages: Vec<StageSummary>,
}

struct TimeseriesRow {
    t: f64,
    stage: String,
    flux: f64,
    per_pore: Vec<f64>,
    volume: f64,
    resistance: f64,
    p_over_j: f64,
    j_over_j0: f64,
    re_p: f64,
    divergence: f64,
}

fn write_row(w: &mut csv::Writer<std::fs::File>, r: &TimeseriesRow) -> csv::Result<()> {
    let mut rec = vec![
        format!("{:.6e}", r.t),
        r.stage.clone(),
        format!("{:.9e}", r.flux),
    ];
    rec.extend(r.per_pore.iter().map(|j| format!("{j:.9e}")));
    rec.extend([
        format!("{:.9e}", r.volume),
        format!("{:.9e}", r.resistance),
        format!("{:.9e}", r.p_over_j),
        format!("{:.6}", r.j_over_j0),
        format!("{:.6}", r.re_p),
        format!("{:.3e}", r.divergence),
    ]);
    w.write_record(rec)
}

/// A run stops as unstable when two bodies overlap by more than this fraction of a radius.
pub const MAX_OVERLAP: f64 = 0.05;

/// Runs a setup to the end of its stages, writing into `out`. Prints the derived numbers
/// first (to stdout) and progress (to stderr).
pub fn run(setup: Setup, out: &Path) -> anyhow::Result<Summary> {
    std::fs::create_dir_all(out.join("snapshots"))
        .with_context(|| format!("creating output directory {}", out.display()))?;
    std::fs::write(out.join("scenario.toml"), setup.scenario.to_toml())?;
    let particles = crate::coupling::placement::initial_particles(&setup.scenario)?;
    let mut model = Model::with_particles(setup, particles);
    let porosity = model.porosity();
    println!("{}", model.setup.describe(porosity));
    let with_particles = model.coupling.is_some();
    if let Some(c) = &model.coupling {
        let limits = c.system.substep_limits();
        println!(
            "particles        {} (sub-step {:.2} ps: Hertz time {:.3} ns at 10 m/s, lubrication time {:.1} ps)",
            c.system.particles.len(),
            limits.substep * 1e12,
            limits.hertz_time * 1e9,
            limits.lubrication_time * 1e12
        );
    }
    let mut particle_rows = if with_particles {
        let mut w = csv::Writer::from_path(out.join("particles.csv"))?;
        w.write_record(crate::output::particles::HEADER)?;
        Some(w)
    } else {
        None
    };
    let mut particle_snapshots: Vec<(f64, String)> = Vec::new();
    let particle_count = model.particles().len();

    let sc = model.setup.scenario.clone();
    let grid = model.fluid.grid.clone();
    let dt = sc.numerics.dt;
    let mu = sc.fluid.viscosity;
    let tmp0 = model.setup.scales.transmembrane_pressure;
    let nu = model.setup.scales.nu;
    let pores = model.membrane.pore_count();

    let mut ts = csv::Writer::from_path(out.join("timeseries.csv"))?;
    let mut header = vec!["t".to_string(), "stage".into(), "flux".into()];
    header.extend((0..pores).map(|p| format!("flux_pore_{p}")));
    header.extend(
        [
            "permeate_volume",
            "resistance",
            "p_over_j",
            "j_over_j0",
            "re_p",
            "divergence",
        ]
        .map(String::from),
    );
    ts.write_record(&header)?;

    let total_steps: u64 = sc
        .stage
        .iter()
        .map(|s| ((s.duration / dt).round() as u64).max(1))
        .sum();
    let mut progress = Progress::new(total_steps, sc.total_duration());
    let output_every = ((sc.output.every / dt).round() as u64).max(1);
    let snapshot_every = ((sc.output.snapshot_every / dt).round() as u64).max(1);
    let mut snapshots: Vec<(f64, String)> = Vec::new();
    let mut steady = SteadyDetector::for_run(sc.fluid.thermal_fluctuations);
    let mut mean_velocity = sc
        .fluid
        .thermal_fluctuations
        .then(|| (crate::operators::Velocity::zeros(&grid), 0u64));
    let mut j0: Option<(f64, f64)> = None;
    let mut volume = 0.0;
    let mut re_p_max = 0.0f64;
    let mut max_div = 0.0f64;
    let mut scratch = grid.zeros(crate::grid::Location::Center);
    let mut stages = Vec::new();
    let mut last_flux = 0.0;
    let started = Instant::now();

    for (si, stage) in sc.stage.iter().enumerate() {
        let steps = ((stage.duration / dt).round() as u64).max(1);
        let tmp = tmp0 * stage.pressure_factor;
        let mut j_start = None;
        let mut j_max = 0.0f64;
        for n in 0..steps {
            model.step(stage.pressure_factor);
            let (j, per_pore) = model.flux();
            volume += j * dt;
            j_start.get_or_insert(j);
            j_max = j_max.max(j.abs());
            last_flux = j;

            let vmax = model.fluid.velocity.max_abs();
            let div = relative_divergence(&grid, &model.fluid.velocity, &mut scratch);
            max_div = max_div.max(div);
            // Re_p of the flow: with thermal fluctuations, of its mean over the output
            // interval (the instantaneous max|v| is a thermal peak of ~5 rms per face).
            match mean_velocity.as_mut() {
                None => re_p_max = re_p_max.max(sc.particles.diameter * vmax / nu),
                Some((mean, count)) => {
                    mean.add_scaled(1.0, &model.fluid.velocity);
                    *count += 1;
                }
            }
            if !vmax.is_finite() || !j.is_finite() {
                bail!(
                    "unstable at t = {:.4e} s (step {}): the velocity is not finite",
                    model.time,
                    model.steps
                );
            }
            let cfl = vmax * dt / grid.h;
            if cfl > sc.numerics.max_cfl {
                bail!(
                    "unstable at t = {:.4e} s (step {}): advective CFL {:.3} > numerics.max_cfl = {} (max |v| = {:.3e} m/s)",
                    model.time, model.steps, cfl, sc.numerics.max_cfl, vmax
                );
            }
            if let Some(c) = &model.coupling {
                let stats = c.system.stats;
                // The peak over every particle sub-step so far, not only the last one.
                if c.system.peak_overlap > MAX_OVERLAP || stats.inside_solid > 0 {
                    bail!(
                        "unstable at t = {:.4e} s (step {}): particle overlap {:.2} % of the radius (bound {:.0} %), {} centres inside the membrane",
                        model.time, model.steps, 100.0 * c.system.peak_overlap, 100.0 * MAX_OVERLAP, stats.inside_solid
                    );
                }
            }
            if si == 0 && steady.push(model.time, j) {
                j0 = Some((steady.value(j), model.time));
            }
            let last = n + 1 == steps;
            if model.steps.is_multiple_of(output_every) || last {
                let re_p = match mean_velocity.as_mut() {
                    None => sc.particles.diameter * vmax / nu,
                    Some((mean, count)) => {
                        let re_p = sc.particles.diameter * mean.max_abs() / (*count as f64 * nu);
                        re_p_max = re_p_max.max(re_p);
                        mean.set_zero();
                        *count = 0;
                        re_p
                    }
                };
                let row = TimeseriesRow {
                    t: model.time,
                    stage: stage.name.clone(),
                    flux: j,
                    per_pore,
                    volume,
                    resistance: tmp / (mu * j),
                    p_over_j: tmp / j,
                    j_over_j0: j / j_max,
                    re_p,
                    divergence: div,
                };
                write_row(&mut ts, &row)?;
                ts.flush()?;
                if let Some(w) = particle_rows.as_mut() {
                    crate::output::particles::write_rows(w, model.time, model.particles())?;
                    w.flush()?;
                }
            }
            if model.steps.is_multiple_of(snapshot_every) || (last && si + 1 == sc.stage.len()) {
                let name = format!("fields_{:06}.vti", snapshots.len());
                write_fields(
                    &model,
                    stage.pressure_factor,
                    &out.join("snapshots").join(&name),
                )?;
                snapshots.push((model.time, format!("snapshots/{name}")));
                write_collection(&out.join("fields.pvd"), &snapshots)?;
                if with_particles {
                    let name = format!("particles_{:06}.vtp", particle_snapshots.len());
                    crate::output::particles::write_points(
                        &out.join("snapshots").join(&name),
                        model.particles(),
                    )?;
                    particle_snapshots.push((model.time, format!("snapshots/{name}")));
                    write_collection(&out.join("particles.pvd"), &particle_snapshots)?;
                }
            }
            progress.update(model.steps, model.time, j);
        }
        stages.push(StageSummary {
            name: stage.name.clone(),
            j_start: j_start.unwrap_or(0.0),
            j_end: last_flux,
            rt_end: tmp / (mu * last_flux),
        });
        if si == 0 && j0.is_none() {
            eprintln!(
                "warning: the flux of stage `{}` did not become steady (criterion: {}); j0 is its last value",
                stage.name,
                steady.describe()
            );
        }
    }
    progress.finish(model.time, last_flux);
    let wall = started.elapsed().as_secs_f64();
    let (j0_value, j0_time, is_steady) = match j0 {
        Some((j, t)) => (j, t, true),
        None => (stages[0].j_end, sc.stage[0].duration, false),
    };
    let summary = Summary {
        scenario: sc.name.clone(),
        j0: j0_value,
        j0_time,
        steady: is_steady,
        steady_criterion: steady.describe(),
        membrane_resistance: tmp0 / (mu * j0_value),
        j_reference_dagan: model.setup.scales.flux_estimate,
        j_reference_array: model.setup.scales.flux_array_estimate,
        flux_final: last_flux,
        re_p_max,
        steps: model.steps,
        wall_seconds: wall,
        ms_per_step: 1e3 * wall / model.steps as f64,
        cells: grid.cells(),
        grid: [grid.nx, grid.ny, grid.nz],
        cell_size: grid.h,
        dt,
        viscous_substeps: model.setup.substeps.count,
        porosity,
        porosity_nominal: model.setup.scales.porosity_nominal,
        particles: particle_count,
        max_particle_overlap: model
            .coupling
            .as_ref()
            .map_or(0.0, |c| c.system.peak_overlap),
        passed: model.coupling.as_ref().map_or(0, |c| c.passed),
        washed_away: model.coupling.as_ref().map_or(0, |c| c.washed_away),
        solid_leakage: model.solid_leakage(),
        max_relative_divergence: max_div,
        threads: rayon::current_num_threads(),
        stages,
    };
    let mut f = std::fs::File::create(out.join("summary.json"))?;
    f.write_all(serde_json::to_string_pretty(&summary)?.as_bytes())?;
    f.write_all(b"\n")?;
    Ok(summary)
}

/// The output directory of a run: `--out`, else the scenario's.
pub fn output_dir(setup: &Setup, out: Option<PathBuf>) -> PathBuf {
    out.unwrap_or_else(|| setup.scenario.output_dir())
}
