//! A simulation: the model with the clock, the stages of the protocol, the feed, the
//! diagnostics and the output writers on their schedules, progress, checkpoints and
//! resume, and the health checks.
//!
//! Order within a step: the coupled fluid–particle step; the feed's births (stages with
//! `feed = true`); the flux and the health checks; the diagnostics' accumulators; output
//! rows, snapshots and checkpoints when due. A checkpoint is taken after all of that, so a
//! resumed run continues with the next step exactly as the original would have.

pub mod branch;
pub mod checkpoint;
pub mod progress;

use std::fs::OpenOptions;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{bail, Context};
use serde::{Deserialize, Serialize};

use crate::config::setup::Setup;
use crate::config::{parse_named_scenario, Scenario};
use crate::coupling::feed::Feed;
use crate::diagnostics::existence::{existence_profile, window_opens, ExistenceRecorder};
use crate::diagnostics::regions::region_counts;
use crate::diagnostics::SteadyDetector;
use crate::grid::{Grid, Location};
use crate::model::Model;
use crate::operators::{relative_divergence, Velocity};
use crate::output::timeseries::{self, Row};
use crate::output::{fields, particles as particle_out, provenance, vtk};
use checkpoint::Checkpoint;
use progress::Progress;

pub use crate::report::{StageSummary, Summary};

/// A run stops as unstable when two bodies overlap by more than this fraction of a radius.
pub const MAX_OVERLAP: f64 = 0.05;

/// Set by Ctrl-C (see [`install_interrupt_handler`]): the run checkpoints and stops.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Makes Ctrl-C (SIGINT, and SIGTERM) stop a run at the end of its current step with a
/// checkpoint; a second Ctrl-C exits at once (status 130; the last checkpoint stays).
/// Call once, from the binary.
pub fn install_interrupt_handler() -> anyhow::Result<()> {
    ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, Ordering::SeqCst) {
            eprintln!("interrupted twice: exiting without a new checkpoint");
            std::process::exit(130);
        }
        eprintln!("interrupted: checkpointing at the end of this step (Ctrl-C again to quit now)");
    })
    .context("installing the Ctrl-C handler")
}

/// What stopped a run early on purpose: Ctrl-C, with a checkpoint written.
#[derive(Debug, thiserror::Error)]
#[error("interrupted at t = {time:.4e} s (step {step}); checkpoint written: `foulsim resume {dir}` continues")]
pub struct Interrupted {
    pub time: f64,
    pub step: u64,
    pub dir: String,
}

/// The clean membrane's steady flux J0 and how it was found.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CleanFlux {
    pub j0: f64,
    pub time: f64,
    pub steady: bool,
    pub source: String,
    /// The clean flow's inflow through the solid feed face over J0, at `time`
    /// (`Model::face_inflow`); None where it was not measured (no such face, no J0).
    pub face_inflow: Option<f64>,
}

/// `CleanFlux::source` of a run without particles whose J0 is its first stage's flux.
pub const J0_FROM_FIRST_STAGE: &str = "this run's first stage";
/// `CleanFlux::source` of a run without particles whose flux was never steady.
pub const J0_FROM_LAST_FLUX: &str = "never steady: the run's last flux";

impl CleanFlux {
    /// The pressure factor of `scenario` at which J0 was found: the first stage's for a
    /// run without particles (its last stage's where the flux was never steady), 1 for
    /// the clean pre-run, which steps at the filtration pressure ([`steady_flux`]). Read
    /// from `source`, so that checkpoints keep their layout (postcard stores fields by
    /// position).
    pub fn pressure_factor(&self, scenario: &Scenario) -> f64 {
        let factor =
            |stage: Option<&crate::config::Stage>| stage.map_or(1.0, |s| s.pressure_factor);
        match self.source.as_str() {
            J0_FROM_FIRST_STAGE => factor(scenario.stage.first()),
            J0_FROM_LAST_FLUX => factor(scenario.stage.last()),
            _ => 1.0,
        }
    }
}

/// Everything of a run's progress that is not the model: kept in checkpoints.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunState {
    /// Current stage and the steps done in it.
    pub stage: usize,
    pub stage_step: u64,
    pub volume: f64,
    pub re_p_max: f64,
    pub max_div: f64,
    pub j0: Option<CleanFlux>,
    pub steady: SteadyDetector,
    /// Σ J and the steps so far of the current output interval.
    pub flux_sum: f64,
    pub flux_count: u64,
    /// Σ v over the current output interval (thermal fluctuations: Re_p of the mean flow).
    pub mean_velocity: Option<Velocity>,
    pub feed: Feed,
    pub existence: ExistenceRecorder,
    pub field_snapshots: Vec<(f64, String)>,
    pub particle_snapshots: Vec<(f64, String)>,
    /// Wall seconds spent before the current process took over.
    pub wall_before: f64,
    /// Byte lengths of the CSV outputs at the checkpoint.
    pub timeseries_len: u64,
    pub particles_len: u64,
    /// Particles at the start.
    pub initial_particles: usize,
}

/// The open outputs of a run.
struct Writers {
    timeseries: csv::Writer<std::fs::File>,
    particles: csv::Writer<std::fs::File>,
}

impl Writers {
    /// The run's CSV outputs in `dir`, opened to append, each cut first to its length in
    /// `cut` (timeseries, particles) where given: a resume drops what came after its
    /// checkpoint.
    /// The lengths must have passed [`Writers::check_cut`].
    fn append_to(dir: &Path, cut: Option<(u64, u64)>) -> anyhow::Result<Self> {
        let open = |name: &str, len: Option<u64>| -> anyhow::Result<csv::Writer<std::fs::File>> {
            let path = dir.join(name);
            if let Some(len) = len {
                OpenOptions::new()
                    .write(true)
                    .open(&path)
                    .with_context(|| format!("reopening {}", path.display()))?
                    .set_len(len)?;
            }
            let f = OpenOptions::new()
                .append(true)
                .open(&path)
                .with_context(|| format!("opening {} to append", path.display()))?;
            Ok(csv::WriterBuilder::new().from_writer(f))
        };
        Ok(Writers {
            timeseries: open("timeseries.csv", cut.map(|c| c.0))?,
            particles: open("particles.csv", cut.map(|c| c.1))?,
        })
    }

    /// Refuses outputs in `dir` shorter than their lengths `cut` (timeseries, particles).
    fn check_cut(dir: &Path, (timeseries, particles): (u64, u64)) -> anyhow::Result<()> {
        holds_checkpoint_rows(&dir.join("timeseries.csv"), timeseries)?;
        holds_checkpoint_rows(&dir.join("particles.csv"), particles)
    }

    fn lengths(&mut self) -> anyhow::Result<(u64, u64)> {
        self.timeseries.flush()?;
        self.particles.flush()?;
        Ok((
            self.timeseries.get_ref().metadata()?.len(),
            self.particles.get_ref().metadata()?.len(),
        ))
    }
}

/// Refuses an output shorter than its length at the checkpoint (`set_len` would pad it
/// with zero bytes): a file cut short, or another run's, does not hold the rows up to
/// the checkpoint.
pub(super) fn holds_checkpoint_rows(path: &Path, len: u64) -> anyhow::Result<()> {
    let found = std::fs::metadata(path)
        .with_context(|| format!("reading {}", path.display()))?
        .len();
    anyhow::ensure!(
        found >= len,
        "{} is {found} bytes, shorter than the {len} it had at the checkpoint: it was cut or \
         rewritten after the checkpoint, or is another run's",
        path.display()
    );
    Ok(())
}

pub(crate) fn steps_of(duration: f64, dt: f64) -> u64 {
    ((duration / dt).round() as u64).max(1)
}

/// The time the run gives `duration`: itself where it is a whole number of steps (up to
/// the rounding of steps · dt, kept so that such times stay exactly as given), else the
/// nearest whole number of steps, `steps_of` · dt.
pub(crate) fn stepped(duration: f64, dt: f64) -> f64 {
    let t = steps_of(duration, dt) as f64 * dt;
    // Far above the rounding of steps · dt, far below a step.
    if (t - duration).abs() > 1e-6 * dt {
        t
    } else {
        duration
    }
}

/// Longest a flow is stepped towards a steady flux (the clean pre-run, a held deposit), s.
pub const STEADY_MAX_TIME: f64 = 2e-6;

/// Steps `model` at the filtration pressure until J is steady by the default criterion,
/// for at most [`STEADY_MAX_TIME`]: (J, steady). J is the steady value, or the last one
/// when it did not settle; `flow` names the flow in the error if J stops being finite.
pub fn steady_flux(model: &mut Model, flow: &str) -> anyhow::Result<(f64, bool)> {
    let mut steady = SteadyDetector::default();
    let max_steps = steps_of(STEADY_MAX_TIME, model.setup.scenario.numerics.dt);
    for _ in 0..max_steps {
        model.step(1.0);
        let (j, _) = model.flux();
        if !j.is_finite() {
            bail!("{flow} went unstable at t = {:.4e} s", model.time);
        }
        if steady.push(model.time, j) {
            return Ok((steady.value(j), true));
        }
    }
    Ok((model.flux().0, false))
}

/// The clean membrane's J0 for a run with particles: the same membrane and grid without
/// particles and without thermal fluctuations (their mean flux is the same:
/// `validate thermal-flux`), stepped until the flux is steady ([`steady_flux`]).
pub fn clean_flux(scenario: &Scenario) -> anyhow::Result<CleanFlux> {
    let mut s = scenario.clone();
    s.fluid.thermal_fluctuations = false;
    // `Model::new` builds the membrane alone: no particles.
    let mut model = Model::new(Setup::new(s));
    eprintln!("clean membrane: stepping the flow without particles to its steady flux J0 …");
    let (j0, steady) = steady_flux(&mut model, "the clean-membrane flow")?;
    let source = if steady {
        "clean pre-run (same membrane and grid, no particles)".to_string()
    } else {
        format!(
            "clean pre-run, not steady after {:.0} µs",
            STEADY_MAX_TIME * 1e6
        )
    };
    Ok(CleanFlux {
        j0,
        time: model.time,
        steady,
        source,
        face_inflow: measured(model.face_inflow()),
    })
}

fn measured(value: f64) -> Option<f64> {
    value.is_finite().then_some(value)
}

/// Runs a setup to the end of its stages, writing into `out`. Prints the derived numbers
/// first (to stdout) and progress (to stderr).
pub fn run(setup: Setup, out: &Path) -> anyhow::Result<Summary> {
    // What can still refuse the run does so before anything is written.
    setup.scenario.check_memory()?;
    let particles = crate::coupling::placement::initial_particles(&setup.scenario)?;
    std::fs::create_dir_all(out.join("snapshots"))
        .with_context(|| format!("creating output directory {}", out.display()))?;
    // A fresh run replaces an old one's checkpoint and outputs.
    for stale in [checkpoint::FILE, "summary.json", "existence.csv"] {
        let _ = std::fs::remove_file(out.join(stale));
    }
    for k in 0..setup.scenario.stage.len() {
        let _ = std::fs::remove_file(out.join(checkpoint::after_stage(k)));
    }
    std::fs::write(
        out.join("scenario.toml"),
        provenance::stamped(&[provenance::started()], &setup.scenario.to_toml()),
    )?;
    let initial = particles.len();
    let model = Model::with_particles(setup, particles);
    describe(&model);
    let sc = model.setup.scenario.clone();
    let j0 = if model.coupling.is_some() {
        let c = clean_flux(&sc)?;
        println!(
            "clean flux J0      {:.5} m/s ({}, t = {:.3} µs)",
            c.j0,
            c.source,
            c.time * 1e6
        );
        if let Some(f) = c.face_inflow {
            println!("face inflow        {f:.4} J0 (the clean flow's u_x through the solid feed face, away from the pores; 0 for an impermeable wall)");
        }
        Some(c)
    } else {
        None
    };
    let grid = model.fluid.grid.clone();
    let mut ts = csv::Writer::from_path(out.join("timeseries.csv"))?;
    ts.write_record(timeseries::header(model.membrane.pore_count()))?;
    let mut pw = csv::Writer::from_path(out.join("particles.csv"))?;
    pw.write_record(particle_out::HEADER)?;
    let mut writers = Writers {
        timeseries: ts,
        particles: pw,
    };
    let (timeseries_len, particles_len) = writers.lengths()?;
    let membrane = out.join("snapshots").join("membrane.vti");
    fields::write_membrane(&model, &membrane)
        .with_context(|| format!("writing {}", membrane.display()))?;
    let state = RunState {
        stage: 0,
        stage_step: 0,
        volume: 0.0,
        re_p_max: 0.0,
        max_div: 0.0,
        j0,
        steady: SteadyDetector::for_run(sc.fluid.thermal_fluctuations),
        flux_sum: 0.0,
        flux_count: 0,
        mean_velocity: sc
            .fluid
            .thermal_fluctuations
            .then(|| Velocity::zeros(&grid)),
        feed: Feed::new(initial as u64),
        existence: ExistenceRecorder::new(
            &sc.output.existence_times,
            sc.output.existence_window,
            grid.nx,
        ),
        field_snapshots: Vec::new(),
        particle_snapshots: Vec::new(),
        wall_before: 0.0,
        timeseries_len,
        particles_len,
        initial_particles: initial,
    };
    drive(model, state, writers, out)
}

/// The model and run state that checkpoint `c` holds, on `setup` (its scenario, perhaps
/// lengthened or changed), with existence profiles begun at the `added` times. Where
/// `laws_changed`, the forces kept are those of the checkpoint's laws and are evaluated
/// afresh at the first step. Shared by `resume` and `branch`.
fn restored(setup: Setup, c: Checkpoint, added: &[f64], laws_changed: bool) -> (Model, RunState) {
    let particles = c
        .particles
        .as_ref()
        .map_or_else(Vec::new, |p| p.particles.clone());
    let mut model = Model::with_particles(setup, particles);
    model.fluid.restore(c.fluid);
    if let (Some(coupling), Some(p)) = (model.coupling.as_mut(), c.particles) {
        coupling.system.restore(p);
        if laws_changed {
            coupling.system.forget_forces();
        }
        coupling.passed = c.passed;
        coupling.washed_away = c.washed_away;
    }
    model.time = c.time;
    model.steps = c.steps;
    let mut state = c.run;
    for &t in added {
        state.existence.add_time(t, model.fluid.grid.nx);
    }
    (model, state)
}

/// Continues the run in `dir` from its checkpoint (or from the start, with its
/// `scenario.toml`, when it wrote none), cutting `timeseries.csv` and `particles.csv` back
/// to the checkpoint and rewriting what came after. With `until` (s) the last stage is
/// lengthened so that the run ends then: a finished run goes on from its end checkpoint,
/// as if it had been started with that duration. `existence_times` (s) are added to
/// `output.existence_times`; each one's window must come after the checkpoint, since the
/// steps before it were not sampled.
pub fn resume(dir: &Path, until: Option<f64>, existence_times: &[f64]) -> anyhow::Result<Summary> {
    let Some(c) = Checkpoint::read(dir)? else {
        let path = dir.join("scenario.toml");
        let text = std::fs::read_to_string(&path).with_context(|| {
            format!(
                "{} holds no checkpoint and no scenario.toml: is it a run's output directory?",
                dir.display()
            )
        })?;
        eprintln!(
            "no checkpoint in {}: starting the run again from t = 0",
            dir.display()
        );
        let name = path.display().to_string();
        let mut s = ending_at(parse_named_scenario(&name, &text, &[])?, until, 0.0)?;
        with_existence_times(&mut s, existence_times, None)?;
        return run(Setup::new(s), dir);
    };
    let name = format!("in {}'s checkpoint", dir.display());
    let mut s = ending_at(
        parse_named_scenario(&name, &c.scenario, &[])?,
        until,
        c.time,
    )?;
    let added = with_existence_times(&mut s, existence_times, Some(c.time))?;
    if until.is_some() {
        note_no_existence_after(&s, c.time);
    }
    s.check_memory()?;
    // scenario.toml: the run as it now is (lengthened, more profile times), its stamps
    // with this resume's added; written once the outputs have been checked and cut.
    let made = provenance::stamps_of_run(dir);
    let (made, note) = provenance::on_resume(made, c.time, provenance::BUILD);
    if let Some(note) = note {
        eprintln!("note: {note}");
    }
    let toml = provenance::stamped(&made, &s.to_toml());
    let (model, state) = restored(Setup::new(s), c, &added, false);
    let cut = (state.timeseries_len, state.particles_len);
    // Both checked before either is cut: a refusal leaves the directory as it was.
    Writers::check_cut(dir, cut)?;
    ensure_snapshot_dir(&model, dir)?;
    let writers = Writers::append_to(dir, Some(cut))?;
    // An I/O error from here on leaves the outputs cut at the checkpoint, which a second
    // resume repeats.
    std::fs::write(dir.join("scenario.toml"), toml)?;
    // The run goes back to its checkpoint: a summary.json of a later point (a finished
    // run's, or a `report`'s) no longer describes it.
    let _ = std::fs::remove_file(dir.join("summary.json"));
    // The collections as the directory now is, before any new snapshot.
    write_collections(&state, dir)?;
    describe(&model);
    eprintln!(
        "resuming {} at t = {:.4} µs (step {})",
        dir.display(),
        model.time * 1e6,
        model.steps
    );
    drive(model, state, writers, dir)
}

/// A run's `snapshots/` with its membrane, made again where it is missing (a run copied
/// without it, a branch of one): the snapshots still to come go there, and `run.pvd`
/// names the membrane.
pub(super) fn ensure_snapshot_dir(model: &Model, dir: &Path) -> anyhow::Result<()> {
    let snapshots = dir.join("snapshots");
    std::fs::create_dir_all(&snapshots)
        .with_context(|| format!("creating {}", snapshots.display()))?;
    let membrane = snapshots.join("membrane.vti");
    if !crate::output::is_present(&membrane)? {
        fields::write_membrane(model, &membrane)
            .with_context(|| format!("writing {}", membrane.display()))?;
    }
    Ok(())
}

/// A run carried on with `--until` records no existence profile in the added time unless
/// one of its times falls there: say so, and how to ask for one, since the profiles
/// cannot be had afterwards (the recorder samples every step of each window).
fn note_no_existence_after(s: &Scenario, from: f64) {
    let (dt, end) = (s.numerics.dt, s.total_duration());
    let times = &s.output.existence_times;
    if !s.has_particles() || times.iter().any(|&t| t > from && t <= end + 0.5 * dt) {
        return;
    }
    let listed = times
        .iter()
        .map(|t| format!("{:.4}", t * 1e6))
        .collect::<Vec<_>>()
        .join(", ");
    let how = if window_opens(end, s.output.existence_window, dt) >= from {
        format!("add --existence-times T1,T2,… (s) to record some, e.g. --existence-times {end:e}")
    } else {
        "the added time is shorter than output.existence_window, so none can be".to_string()
    };
    eprintln!(
        "note: no existence profile falls between the checkpoint at {:.4} µs and the end at \
         {:.4} µs (output.existence_times: [{listed}] µs); {how}",
        from * 1e6,
        end * 1e6,
    );
}

/// Adds `times` (s) to the scenario's `output.existence_times`, each before the first
/// later one (as `ExistenceRecorder::add_time` does, so the two lists stay alike),
/// leaving out those it has already; returns the ones added, in the order given. Each
/// must come by the run's end; resuming from a checkpoint at `from`, each one's window
/// must open after it: the steps before were not sampled, and a window missing them
/// would not be the one a run started with that time records.
fn with_existence_times(
    s: &mut Scenario,
    times: &[f64],
    from: Option<f64>,
) -> anyhow::Result<Vec<f64>> {
    let (dt, window) = (s.numerics.dt, s.output.existence_window);
    let end = s.total_duration();
    let mut added = Vec::new();
    for &t in times {
        if !(t.is_finite() && t >= window) {
            bail!(
                "--existence-times {t:e}: expected a time in s no earlier than output.existence_window = {window:e} s, the window its profile is the mean of"
            );
        }
        let have = &s.output.existence_times;
        if have.iter().any(|&tk| (tk - t).abs() < 0.5 * dt) {
            continue;
        }
        if t > end + 0.5 * dt {
            bail!(
                "--existence-times {t:e}: expected a time (s) by the run's end at {:.4} µs (--until carries the run further)",
                end * 1e6
            );
        }
        if let Some(from) = from {
            // The same bound as the recorder's: the step at `from` is the checkpoint's.
            if from > window_opens(t, window, dt) {
                bail!(
                    "--existence-times {t:e}: expected a time (s) whose window of output.existence_window = {window:e} s opens after the run's checkpoint at {:.4} µs, so at {:.4} µs or later",
                    from * 1e6,
                    (from + window) * 1e6
                );
            }
        }
        let k = have.partition_point(|&tk| tk < t);
        s.output.existence_times.insert(k, t);
        added.push(t);
    }
    // Each time is checked above as `validate` checks output.existence_times, but named
    // by the option: the scenario needs no second validation.
    if !added.is_empty() {
        eprintln!(
            "existence profiles added at {} µs",
            added
                .iter()
                .map(|t| format!("{:.4}", t * 1e6))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(added)
}

/// The scenario with its last stage lengthened (or shortened) to end at `until`, which
/// must come after `from` (the checkpoint's time) and after the last stage's start.
fn ending_at(mut s: Scenario, until: Option<f64>, from: f64) -> anyhow::Result<Scenario> {
    let Some(until) = until else { return Ok(s) };
    let last = s.stage.len() - 1;
    let dt = s.numerics.dt;
    let start = s.stage_start(last);
    if !(until.is_finite() && until >= start.max(from) + dt) {
        bail!(
            "--until {until:e}: expected a time (s) after the run's checkpoint at {:.4} µs and after the start of its last stage `{}` at {:.4} µs",
            from * 1e6,
            s.stage[last].name,
            start * 1e6
        );
    }
    let duration = until - start;
    // Where the run ends: the stage runs a whole number of steps, the nearest to
    // `until − start`.
    let end = start + stepped(duration, dt);
    // A repeated `--until` (after an interrupted one) finds the stage already this long.
    if (duration - s.stage[last].duration).abs() < 0.5 * dt {
        eprintln!(
            "stage `{}` already ends at {:.4} µs",
            s.stage[last].name,
            end * 1e6
        );
    } else {
        eprintln!(
            "stage `{}`: its duration {:.4} µs becomes {:.4} µs, so the run ends at {:.4} µs",
            s.stage[last].name,
            s.stage[last].duration * 1e6,
            duration * 1e6,
            end * 1e6
        );
    }
    s.stage[last].duration = duration;
    s.validate()?;
    Ok(s)
}

fn describe(model: &Model) {
    println!("build            {}", provenance::BUILD);
    println!("{}", model.setup.describe(model.porosity()));
    if let Some(c) = &model.coupling {
        if c.system.particles.is_empty() {
            // No particle, no sub-step yet: it is set from the first one the feed brings.
            println!("particles        0 at the start (the feed brings them)");
            return;
        }
        let limits = c.system.substep_limits();
        println!(
            "particles        {} (sub-step {:.2} ps: Hertz time {:.3} ns at 10 m/s, lubrication time {:.1} ps)",
            c.system.particles.len(),
            limits.substep * 1e12,
            limits.hertz_time * 1e9,
            limits.lubrication_time * 1e12
        );
    }
}

/// Where the largest |v| sits: (x, y, z) of its face, m, and the value.
fn largest_velocity(g: &Grid, v: &Velocity) -> ([f64; 3], f64) {
    let mut best = ([0.0; 3], -1.0f64);
    for (loc, f) in [
        (Location::FaceX, &v.u),
        (Location::FaceY, &v.v),
        (Location::FaceZ, &v.w),
    ] {
        let planes = f.len() / (g.ny * g.nz);
        for i in 0..planes {
            for j in 0..g.ny {
                for k in 0..g.nz {
                    let x = f[(i * g.ny + j) * g.nz + k];
                    let a = if x.is_finite() {
                        x.abs()
                    } else {
                        f64::INFINITY
                    };
                    if a > best.1 {
                        best = (g.position(loc, i, j, k), a);
                    }
                    if !x.is_finite() {
                        return best;
                    }
                }
            }
        }
    }
    best
}

fn fmt_point(p: [f64; 3]) -> String {
    format!(
        "({:.1}, {:.1}, {:.1}) nm",
        p[0] * 1e9,
        p[1] * 1e9,
        p[2] * 1e9
    )
}

/// The stage loop, from `state`'s stage and step to the end.
fn drive(
    mut model: Model,
    mut st: RunState,
    mut writers: Writers,
    out: &Path,
) -> anyhow::Result<Summary> {
    let sc = model.setup.scenario.clone();
    let grid = model.fluid.grid.clone();
    let dt = sc.numerics.dt;
    let mu = sc.fluid.viscosity;
    let tmp0 = model.setup.scales.transmembrane_pressure;
    let nu = model.setup.scales.nu;
    let xi = model.setup.interface_width();
    let total_steps: u64 = sc.stage.iter().map(|s| steps_of(s.duration, dt)).sum();
    let mut progress = Progress::new(total_steps, sc.total_duration(), model.steps);
    let output_every = steps_of(sc.output.every, dt);
    let snapshot_every = steps_of(sc.output.snapshot_every, dt);
    let checkpoint_every = steps_of(sc.output.checkpoint_every, dt);
    let mut scratch = grid.zeros(Location::Center);
    let started = Instant::now();
    let mut last_flux = 0.0;

    while st.stage < sc.stage.len() {
        let stage = &sc.stage[st.stage];
        let steps = steps_of(stage.duration, dt);
        let tmp = tmp0 * stage.pressure_factor;
        while st.stage_step < steps {
            model.step(stage.pressure_factor);
            st.stage_step += 1;
            let (j, per_pore) = model.flux();
            if stage.feed {
                if let Some(c) = model.coupling.as_mut() {
                    st.feed.step(&sc, &mut c.system, j, dt, model.steps, xi);
                }
            }
            st.volume += j * dt;
            last_flux = j;

            let vmax = model.fluid.velocity.max_abs();
            if !vmax.is_finite() || !j.is_finite() {
                let (at, _) = largest_velocity(&grid, &model.fluid.velocity);
                bail!(
                    "unstable at t = {:.4e} s (step {}, stage `{}`): the velocity is not finite, first at {}; the last good checkpoint is kept",
                    model.time, model.steps, stage.name, fmt_point(at)
                );
            }
            let cfl = vmax * dt / grid.h;
            if cfl > sc.numerics.max_cfl {
                let (at, _) = largest_velocity(&grid, &model.fluid.velocity);
                bail!(
                    "unstable at t = {:.4e} s (step {}, stage `{}`): advective CFL {:.3} > numerics.max_cfl = {} (max |v| = {:.3e} m/s at {}); the last good checkpoint is kept",
                    model.time, model.steps, stage.name, cfl, sc.numerics.max_cfl, vmax, fmt_point(at)
                );
            }
            if let Some(c) = &model.coupling {
                // The peak over every particle sub-step so far, not only the last one.
                if c.system.peak_overlap > MAX_OVERLAP || c.system.stats.inside_solid > 0 {
                    let inside: Vec<String> = c
                        .system
                        .particles
                        .iter()
                        .filter(|p| model.membrane.signed_distance(p.position) > 0.0)
                        .map(|p| format!("{} at {}", p.id, fmt_point(p.position)))
                        .collect();
                    bail!(
                        "unstable at t = {:.4e} s (step {}, stage `{}`): particle overlap {:.2} % of the radius (bound {:.0} %), {} centres inside the membrane{}; the last good checkpoint is kept",
                        model.time, model.steps, stage.name, 100.0 * c.system.peak_overlap, 100.0 * MAX_OVERLAP,
                        c.system.stats.inside_solid,
                        if inside.is_empty() { String::new() } else { format!(" ({})", inside.join(", ")) }
                    );
                }
            }
            let div = relative_divergence(&grid, &model.fluid.velocity, &mut scratch);
            st.max_div = st.max_div.max(div);
            st.flux_sum += j;
            st.flux_count += 1;
            match st.mean_velocity.as_mut() {
                None => st.re_p_max = st.re_p_max.max(sc.particles.diameter * vmax / nu),
                Some(mean) => mean.add_scaled(1.0, &model.fluid.velocity),
            }
            // A clean run: J0 is the first stage's flux at the last moment it was steady
            // (with particles it came from the clean pre-run).
            if st.stage == 0 && model.coupling.is_none() && st.steady.push(model.time, j) {
                st.j0 = Some(CleanFlux {
                    j0: st.steady.value(j),
                    time: model.time,
                    steady: true,
                    source: J0_FROM_FIRST_STAGE.into(),
                    face_inflow: measured(model.face_inflow()),
                });
            }
            if st.existence.wants(model.time, dt) {
                let profile =
                    existence_profile(model.particles(), &model.membrane, grid.h, grid.nx);
                st.existence.record(model.time, dt, &profile);
            }
            let last = st.stage_step == steps;
            if model.steps.is_multiple_of(output_every) || last {
                let re_p = match st.mean_velocity.as_mut() {
                    None => sc.particles.diameter * vmax / nu,
                    Some(mean) => {
                        let re_p =
                            sc.particles.diameter * mean.max_abs() / (st.flux_count as f64 * nu);
                        st.re_p_max = st.re_p_max.max(re_p);
                        mean.set_zero();
                        re_p
                    }
                };
                let flux_mean = st.flux_sum / st.flux_count.max(1) as f64;
                st.flux_sum = 0.0;
                st.flux_count = 0;
                let j0 = st.j0.as_ref().map_or(f64::NAN, |c| c.j0);
                let (passed, washed_away) = model
                    .coupling
                    .as_ref()
                    .map_or((0, 0), |c| (c.passed, c.washed_away));
                let row = Row {
                    t: model.time,
                    stage: stage.name.clone(),
                    flux: j,
                    per_pore,
                    volume: st.volume,
                    resistance: tmp / (mu * j),
                    p_over_j: tmp / j,
                    j_over_j0: j / j0,
                    re_p,
                    divergence: div,
                    flux_mean,
                    resistance_mean: tmp / (mu * flux_mean),
                    counts: region_counts(model.particles(), &model.membrane),
                    passed,
                    washed_away,
                    born: st.feed.born,
                };
                timeseries::write_row(&mut writers.timeseries, &row)?;
                writers.timeseries.flush()?;
                if model.coupling.is_some() {
                    particle_out::write_rows(
                        &mut writers.particles,
                        model.time,
                        model.particles(),
                    )?;
                    writers.particles.flush()?;
                }
            }
            let end_of_run = last && st.stage + 1 == sc.stage.len();
            if model.steps.is_multiple_of(snapshot_every) || end_of_run {
                write_snapshot(&model, stage.pressure_factor, &mut st, out)?;
            }
            progress.update(model.steps, model.time, j);
            let interrupted = INTERRUPTED.load(Ordering::SeqCst);
            if model.steps.is_multiple_of(checkpoint_every) || interrupted || last {
                // At a stage's last step the checkpoint holds stage_step = steps: a
                // resumed run skips the finished stage's loop and begins the next. The
                // run's end has one too, from which `resume --until` carries it on. Every
                // stage's end has one, kept beside the running one for `branch
                // --after-stage`.
                write_checkpoint(&model, &mut st, &mut writers, started, out)?;
                if last && !end_of_run {
                    Checkpoint::keep_as(out, &checkpoint::after_stage(st.stage))?;
                }
                // The profiles finished so far, readable while the run goes on or after
                // it was stopped (the checkpoint holds them for the resumed run); the
                // run's end writes them once, after the loop.
                if !end_of_run || interrupted {
                    st.existence.write_csv(
                        &out.join("existence.csv"),
                        grid.h,
                        model.time + 0.5 * dt,
                    )?;
                }
                if interrupted {
                    progress.finish(model.time, j);
                    return Err(Interrupted {
                        time: model.time,
                        step: model.steps,
                        dir: out.display().to_string(),
                    }
                    .into());
                }
            }
        }
        st.stage += 1;
        st.stage_step = 0;
    }
    progress.finish(model.time, last_flux);
    st.existence
        .write_csv(&out.join("existence.csv"), grid.h, model.time + 0.5 * dt)?;
    let wall = st.wall_before + started.elapsed().as_secs_f64();
    let j0 = st.j0.clone().unwrap_or(CleanFlux {
        j0: last_flux,
        time: model.time,
        steady: false,
        source: J0_FROM_LAST_FLUX.into(),
        face_inflow: None,
    });
    if !j0.steady {
        eprintln!(
            "warning: the clean flux did not become steady (criterion: {}); j0 = {:.5} m/s is its last value",
            st.steady.describe(),
            j0.j0
        );
    }
    let info = Summary {
        steady_criterion: if model.coupling.is_some() {
            SteadyDetector::default().describe()
        } else {
            st.steady.describe()
        },
        re_p_max: st.re_p_max,
        steps: model.steps,
        wall_seconds: wall,
        porosity: model.porosity(),
        particles: st.initial_particles,
        max_particle_overlap: model
            .coupling
            .as_ref()
            .map_or(0.0, |c| c.system.peak_overlap),
        solid_leakage: model.solid_leakage(),
        max_relative_divergence: st.max_div,
        threads: rayon::current_num_threads(),
        ..Summary::of_setup(&model.setup, Some(&j0))
    };
    let summary = crate::report::finish(out, info)?;
    Ok(summary)
}

fn write_snapshot(
    model: &Model,
    pressure_factor: f64,
    st: &mut RunState,
    out: &Path,
) -> anyhow::Result<()> {
    let name = format!("fields_{:06}.vti", st.field_snapshots.len());
    let path = out.join("snapshots").join(&name);
    fields::write_fields(model, pressure_factor, &path)
        .with_context(|| format!("writing {}", path.display()))?;
    st.field_snapshots
        .push((model.time, format!("snapshots/{name}")));
    if model.coupling.is_some() {
        let name = format!("particles_{:06}.vtp", st.particle_snapshots.len());
        let path = out.join("snapshots").join(&name);
        particle_out::write_points(&path, model.particles())
            .with_context(|| format!("writing {}", path.display()))?;
        st.particle_snapshots
            .push((model.time, format!("snapshots/{name}")));
    }
    write_collections(st, out)
}

/// The ParaView collections of the snapshots so far: `fields.pvd`, `particles.pvd` (a run
/// with particles), and all of it as one time series of parts in `run.pvd`.
/// Only the snapshots still in `out` are listed, so that a collection never names a file
/// that is not there: a run copied or resumed without its earlier snapshots (removed to
/// save space) lists the rest.
fn write_collections(st: &RunState, out: &Path) -> anyhow::Result<()> {
    let present = |list: &[(f64, String)]| -> anyhow::Result<Vec<(f64, String)>> {
        let mut kept = Vec::new();
        for (t, f) in list {
            if crate::output::is_present(&out.join(f))? {
                kept.push((*t, f.clone()));
            }
        }
        Ok(kept)
    };
    let (fields, particles) = (
        present(&st.field_snapshots)?,
        present(&st.particle_snapshots)?,
    );
    vtk::write_collection(&out.join("fields.pvd"), &fields)?;
    if !st.particle_snapshots.is_empty() {
        vtk::write_collection(&out.join("particles.pvd"), &particles)?;
    }
    // Fields, particles and the membrane at each time either kind was written at (one
    // write_snapshot pushes both with the same time).
    let membrane = "snapshots/membrane.vti";
    let has_membrane = crate::output::is_present(&out.join(membrane))?;
    let mut times: Vec<f64> = fields.iter().chain(&particles).map(|(t, _)| *t).collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let mut parts = Vec::new();
    for t in times {
        for (part, list) in [(0, &fields), (1, &particles)] {
            if let Some((_, f)) = list.iter().find(|(tf, _)| *tf == t) {
                parts.push((t, part, f.clone()));
            }
        }
        if has_membrane {
            parts.push((t, 2, membrane.to_string()));
        }
    }
    vtk::write_parts(&out.join("run.pvd"), &parts)?;
    Ok(())
}

fn write_checkpoint(
    model: &Model,
    st: &mut RunState,
    writers: &mut Writers,
    started: Instant,
    out: &Path,
) -> anyhow::Result<()> {
    let (ts, ps) = writers.lengths()?;
    st.timeseries_len = ts;
    st.particles_len = ps;
    let mut run = st.clone();
    run.wall_before += started.elapsed().as_secs_f64();
    let c = Checkpoint {
        format: checkpoint::FORMAT,
        scenario: model.setup.scenario.to_toml(),
        time: model.time,
        steps: model.steps,
        fluid: model.fluid.state(),
        particles: model.coupling.as_ref().map(|c| c.system.state()),
        passed: model.coupling.as_ref().map_or(0, |c| c.passed),
        washed_away: model.coupling.as_ref().map_or(0, |c| c.washed_away),
        run,
    };
    c.write(out)
}

/// The output directory of a run: `--out`, else the scenario's.
pub fn output_dir(setup: &Setup, out: Option<PathBuf>) -> PathBuf {
    out.unwrap_or_else(|| setup.scenario.output_dir())
}
