//! What a finished run reports, computed from its files so that `foulsim report DIR` and
//! the run itself give the same: `summary.json` (the stage analysis from
//! `timeseries.csv`, the counts from its last row), `rt_curvature.csv` (the smoothed Rt''
//! with its standard error, per row of each stage after the start-up),
//! `effective_area.csv` (the effective pore area at each `particles.csv` time) and the PNG
//! plots of `plots/` (J vs V, Rt vs t, J/J0 per stage, existence profiles, the effective
//! pore area, and a side view of the particles at each snapshot).

use std::path::Path;

use anyhow::Context;
use plotters::style::colors::colormaps::{ColorMap, ViridisRGB};
use plotters::style::RGBColor;
use serde::{Deserialize, Serialize};

use crate::config::setup::Setup;
use crate::config::{parse_named_scenario, read_unchecked, ConfigError, Scenario};
use crate::diagnostics::blocking_laws::{self, BlockingLaws};
use crate::diagnostics::deposit_bed::{deposit_bed, DepositBed, Retained};
use crate::diagnostics::detachment::{detachment, Detachment};
use crate::diagnostics::effective_area::{effective_area, EffectiveArea};
use crate::diagnostics::existence::{ExistenceReadings, ExistenceTable};
use crate::diagnostics::fouling::{
    classify, modes_at_earlier_ends, settled_start, smoothing_window, ModeAtEnd,
};
use crate::diagnostics::regions::{region_counts, RegionCounts};
use crate::diagnostics::statistics::mean_and_error;
use crate::geometry::MembraneGeometry;
use crate::output::plot::{line_plot, particle_picture, Series};
use crate::output::timeseries::{self, Row};
use crate::particles::Particle;
use crate::simulation::checkpoint::Checkpoint;
use crate::simulation::CleanFlux;

/// Per-stage figures of `summary.json`.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct StageSummary {
    pub name: String,
    pub pressure_factor: f64,
    /// Start of the stage (an output interval before its first row, or where the steps
    /// put it if that is later) and its last output row, s.
    pub t_start: f64,
    pub t_end: f64,
    /// The first output row the stage analysis reads, after the flow's start-up, s: most
    /// figures below (not `mode_at_earlier_ends`, which reads each shorter stage's own
    /// start-up, nor `effective_area_start`, at `t_start`) and the Rt plot are of the rows
    /// from it to `t_end`.
    pub t_settled: f64,
    /// Interval-mean flux at the stage's first output row after the flow's start-up (see
    /// `finish`) and at its last, and its largest after the start-up (the J0 of the
    /// paper's Fig. 15; in a backwash, the largest reverse flux: the most negative), m/s.
    pub j_start: f64,
    pub j_end: f64,
    pub j_max: f64,
    /// Total resistance ΔP/(μ J) at the end (interval-mean J), 1/m.
    pub rt_end: f64,
    /// Fouling mode by the rule of diagnostics::fouling.
    pub mode: String,
    /// Inflection time of Rt(t) (the + → − change of Rt''), s; null if none.
    pub inflection_time: Option<f64>,
    /// The mode the same rule gives on the stage cut short by one and by two smoothing
    /// windows (for a stage run to its end and sampled often enough, its last 10 % and
    /// 20 %), each read as a run configured that long would be (its start-up and window
    /// from the shorter duration): a verdict that differs from `mode` here turns on where
    /// the run stopped. Empty in a backwash or a stage without drive.
    pub mode_at_earlier_ends: Vec<ModeAtEnd>,
    /// Sign changes of the smoothed Rt'': (t, "+-" or "-+").
    pub sign_changes: Vec<(f64, String)>,
    /// The smoothing window of Rt'', s.
    pub smoothing_window: f64,
    /// The fits that decide the mode: the mean Rt'' of each half of the tested span and
    /// its standard error.
    pub halves: Option<crate::diagnostics::fouling::HalvesShape>,
    /// How the retained particles changed over the stage, by region.
    pub deposit_change: DepositChange,
    /// Where they grew most: "feed side", "pores", "permeate side (exit deposit)", or
    /// "none" (no region gained a particle). The mode reads Rt's shape only; this says
    /// whether a concave-down Rt ("cake") comes with a feed-side deposit.
    pub deposit_location: String,
    /// Hermia's blocking laws fitted to J(V) over the rows after the start-up
    /// (diagnostics::blocking_laws); null at a pressure factor ≤ 0 (a backwash, or a
    /// stage without drive) or with fewer than 5 rows of J > 0.
    pub blocking_laws: Option<BlockingLaws>,
    /// Effective pore area (diagnostics::effective_area) at the stage's start and end:
    /// the `particles.csv` rows at those times (none there: an empty box, a clean
    /// membrane); null for a run without particles.
    pub effective_area_start: Option<EffectiveArea>,
    pub effective_area_end: Option<EffectiveArea>,
    /// A backwash (pressure factor < 0): the particles touching each membrane surface at
    /// its start and where they are at its end (diagnostics::detachment), from the
    /// `particles.csv` rows at both times; null otherwise.
    pub detachment: Option<Detachment>,
    /// The deposit over the stage's last smoothing window read as a cake
    /// (diagnostics::deposit_bed, [`stage_deposit_bed`]): its resistance over the clean
    /// membrane's, Ruth's specific resistance and the solid fraction of a random bed of
    /// spheres that would resist as much; null at a pressure factor ≤ 0, without J0,
    /// without a retained particle, or where the window's mean flux is not positive.
    pub deposit_bed: Option<DepositBed>,
    /// The stage's rows of `timeseries.csv` (0-based indices of its data rows), as the
    /// analysis found them: the plots draw the same rows. Not written.
    #[serde(skip)]
    pub rows: std::ops::Range<usize>,
}

/// The change of the retained counts over a stage: the mean over its last smoothing
/// window less the mean over its first (both after the flow's start-up).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct DepositChange {
    pub feed_side: f64,
    pub in_pores: f64,
    pub exit: f64,
}

impl DepositChange {
    /// Over `rows` (one stage, time-ordered), with windows of length `window`.
    pub fn over(rows: &[Row], window: f64) -> Self {
        let Some(first) = rows.first() else {
            return DepositChange::default();
        };
        // Time-ordered rows: the first window is a prefix, the last a suffix, neither empty.
        let early = mean_retained(&rows[..rows.partition_point(|r| r.t <= first.t + window)]);
        let late = mean_retained(last_window(rows, window));
        DepositChange {
            feed_side: late.feed_side - early.feed_side,
            in_pores: late.in_pores - early.in_pores,
            exit: late.exit - early.exit,
        }
    }

    /// The region that gained most, if any gained a particle or more.
    pub fn location(&self) -> &'static str {
        let regions = [
            (self.feed_side, "feed side"),
            (self.in_pores, "pores"),
            (self.exit, "permeate side (exit deposit)"),
        ];
        let (gain, name) = regions
            .into_iter()
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .expect("three regions");
        if gain >= 1.0 {
            name
        } else {
            "none"
        }
    }
}

/// The rows of the last `window` of time-ordered `rows`: a suffix, not empty unless
/// `rows` is.
fn last_window(rows: &[Row], window: f64) -> &[Row] {
    let Some(last) = rows.last() else {
        return rows;
    };
    &rows[rows.partition_point(|r| r.t < last.t - window)..]
}

/// The mean retained counts by region over `rows` (not empty).
fn mean_retained(rows: &[Row]) -> Retained {
    let mean = |pick: fn(&RegionCounts) -> usize| {
        rows.iter().map(|r| pick(&r.counts) as f64).sum::<f64>() / rows.len() as f64
    };
    Retained {
        feed_side: mean(|c| c.deposit),
        in_pores: mean(|c| c.pore),
        exit: mean(|c| c.exit_deposit),
    }
}

fn unit_pressure_factor() -> f64 {
    1.0
}

/// `summary.json`.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Summary {
    pub scenario: String,
    /// The builds that stepped the run, oldest first: "started by foulsim 0.1.0 (commit)",
    /// then one "resumed at t = … µs by …" per resume (`scenario.toml`'s stamps; empty for
    /// a run written before they were).
    pub made_by: Vec<String>,
    /// Clean steady flux J0, m/s: a clean run's first stage at the last moment it was
    /// steady; with particles, a clean pre-run of the same membrane and grid.
    pub j0: f64,
    /// Simulated time at which J0 was taken, s.
    pub j0_time: f64,
    pub steady: bool,
    pub j0_source: String,
    /// The pressure factor J0 was taken at: 1 for the clean pre-run, a clean run's first
    /// stage's otherwise (the references below are at factor 1).
    #[serde(default = "unit_pressure_factor")]
    pub j0_pressure_factor: f64,
    /// The criterion for `steady`.
    pub steady_criterion: String,
    /// ΔP / (μ J0), 1/m.
    #[serde(deserialize_with = "nan_if_null")]
    pub membrane_resistance: f64,
    /// Dagan–Weinbaum–Pfeffer estimate for isolated pores, m/s.
    pub j_reference_dagan: f64,
    /// The same with the first-order pore–pore interaction of the array, m/s.
    pub j_reference_array: f64,
    /// Instantaneous flux of the last row, m/s.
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
    /// Particles at the start.
    pub particles: usize,
    /// Particles born by the feed.
    pub born: u64,
    /// Largest contact overlap seen at any particle sub-step, over the radius.
    pub max_particle_overlap: f64,
    /// Particles removed at the permeate end (passed) and at the feed end (washed away).
    pub passed: usize,
    pub washed_away: usize,
    /// Particles retained at the end: in the pores, the feed-side deposit and the exit
    /// deposit (attached on the permeate face).
    pub deposited: usize,
    pub in_pores: usize,
    pub feed_side_deposit: usize,
    pub exit_deposit: usize,
    /// Suspended on the feed side and on the permeate side at the end.
    pub in_feed: usize,
    pub on_permeate_side: usize,
    /// Rejection 1 − passed / (passed + deposited): of the particles that reached the
    /// membrane, the fraction it kept; null (NaN) while none has reached it.
    #[serde(deserialize_with = "nan_if_null")]
    pub rejection: f64,
    /// Effective pore area at the end (diagnostics::effective_area); null without
    /// `particles.csv` rows.
    pub effective_area: Option<EffectiveArea>,
    /// Fraction of the final mid-plane flow carried inside the solid (φ > 1/2).
    pub solid_leakage: f64,
    /// The clean flow's mean u_x through the solid feed face, more than two cells from a
    /// pore wall, over J0, when J0 was found (0 for an impermeable wall; null unmeasured).
    pub face_inflow: Option<f64>,
    /// Largest max|∇·v| h / max|v| after any step.
    pub max_relative_divergence: f64,
    pub threads: usize,
    /// Recomputed from `timeseries.csv` by every report: not read back.
    #[serde(skip_deserializing)]
    pub stages: Vec<StageSummary>,
    /// Each profile of `existence.csv` read at the entrance, the first particle layers,
    /// the pores' mid-length and the exit (diagnostics::existence::ExistenceReadings).
    /// Recomputed by every report: not read back.
    #[serde(skip_deserializing)]
    pub existence_readings: Vec<ExistenceReadings>,
}

/// A number that may have been NaN or infinite when written: serde_json writes those as
/// null, and a summary read back must take null again (as NaN).
fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

impl Summary {
    /// The figures a run's setup fixes (grid, step, sub-steps, the clean-flux references)
    /// and, when known, J0 with the membrane resistance ΔP/(μ J0): shared by a finished
    /// run and the report of an unfinished one.
    pub fn of_setup(setup: &Setup, j0: Option<&CleanFlux>) -> Summary {
        let (scenario, grid) = (&setup.scenario, &setup.grid);
        let mut summary = Summary {
            scenario: scenario.name.clone(),
            j_reference_dagan: setup.scales.flux_estimate,
            j_reference_array: setup.scales.flux_array_estimate,
            cells: grid.cells(),
            grid: [grid.nx, grid.ny, grid.nz],
            cell_size: grid.h,
            dt: scenario.numerics.dt,
            viscous_substeps: setup.substeps.count,
            porosity_nominal: setup.scales.porosity_nominal,
            j0_pressure_factor: 1.0,
            ..Summary::default()
        };
        if let Some(j0) = j0 {
            summary.j0 = j0.j0;
            summary.j0_time = j0.time;
            summary.steady = j0.steady;
            summary.j0_source = j0.source.clone();
            summary.j0_pressure_factor = j0.pressure_factor(scenario);
            summary.face_inflow = j0.face_inflow;
            // On the ΔP J0 was measured at (a clean run's first stage may drive harder).
            summary.membrane_resistance = setup.scales.transmembrane_pressure
                * summary.j0_pressure_factor
                / (scenario.fluid.viscosity * j0.j0);
        }
        summary
    }
}

/// Fills `summary`'s stage analysis and counts from `dir`'s files, writes `summary.json`
/// and draws the plots.
pub fn finish(dir: &Path, mut summary: Summary) -> anyhow::Result<Summary> {
    let (scenario, text) = read_scenario_and_text(dir)?;
    summary.made_by = crate::output::provenance::stamps(&text);
    let rows = timeseries::read(&dir.join("timeseries.csv"))?;
    let tmp0 = scenario.transmembrane_pressure();
    let mu = scenario.fluid.viscosity;
    let settle = settle_time(&summary);
    // Rm on the pressure J0 was found at; 0 without J0, which leaves no deposit reading.
    let rm = summary.membrane_resistance;
    let (stages, curvature) = stage_summaries(&scenario, &rows, tmp0, mu, settle, rm);
    summary.stages = stages;
    let mut w = csv::Writer::from_path(dir.join("rt_curvature.csv"))?;
    w.write_record([
        "t",
        "stage",
        "resistance_mean",
        "rt_second_derivative",
        "error",
    ])?;
    for (t, stage, rt, d2, e) in &curvature {
        w.write_record([
            format!("{t:.6e}"),
            stage.clone(),
            format!("{rt:.9e}"),
            format!("{d2:.6e}"),
            format!("{e:.6e}"),
        ])?;
    }
    w.flush()?;
    let frames = crate::output::particles::read_frames(
        &dir.join("particles.csv"),
        0.5 * scenario.particles.diameter,
        scenario.particles.density,
    )?;
    let membrane = MembraneGeometry::from_scenario(&scenario);
    let areas: Vec<(f64, EffectiveArea)> = frames
        .iter()
        .map(|(t, ps)| (*t, effective_area(ps, &membrane)))
        .collect();
    let mut w = csv::Writer::from_path(dir.join("effective_area.csv"))?;
    w.write_record(["t", "feed_side", "permeate_side", "through"])?;
    for (t, e) in &areas {
        w.write_record([
            format!("{t:.6e}"),
            format!("{:.6}", e.feed_side),
            format!("{:.6}", e.permeate_side),
            format!("{:.6}", e.through),
        ])?;
    }
    w.flush()?;
    // The rows' interval as the run steps it.
    let every = crate::simulation::stepped(scenario.output.every, scenario.numerics.dt);
    // The particles at a row's time: its frame of `particles.csv` (a run with particles
    // writes one with every row, none when the box holds no particle); none at all for a
    // run without particles.
    let frame_at = |t: f64| -> Option<&[Particle]> {
        if frames.is_empty() {
            return None;
        }
        Some(
            frames
                .iter()
                .find(|f| (f.0 - t).abs() <= 0.5 * every)
                .map_or(&[][..], |f| f.1.as_slice()),
        )
    };
    for st in &mut summary.stages {
        st.effective_area_start = frame_at(st.t_start).map(|ps| effective_area(ps, &membrane));
        st.effective_area_end = frame_at(st.t_end).map(|ps| effective_area(ps, &membrane));
        if st.pressure_factor < 0.0 {
            st.detachment = frame_at(st.t_start)
                .zip(frame_at(st.t_end))
                .map(|(a, b)| detachment(a, b, &membrane));
        }
    }
    summary.effective_area = rows
        .last()
        .and_then(|r| frame_at(r.t))
        .map(|ps| effective_area(ps, &membrane));
    let ex = dir.join("existence.csv");
    let existence = if crate::output::is_present(&ex)? {
        Some(ExistenceTable::read(&ex)?)
    } else {
        None
    };
    summary.existence_readings = existence.as_ref().map_or_else(Vec::new, |table| {
        table.readings(membrane.x0, membrane.x1, 0.5 * scenario.particles.diameter)
    });
    if let Some(last) = rows.last() {
        // The end counts from the particles themselves where their rows are at hand (the
        // same rule as the run's; older runs' time series lack `exit_deposit`).
        let counts = frames
            .last()
            .map_or(last.counts, |(_, ps)| region_counts(ps, &membrane));
        summary.flux_final = last.flux;
        summary.passed = last.passed;
        summary.washed_away = last.washed_away;
        summary.born = last.born;
        summary.in_pores = counts.pore;
        summary.feed_side_deposit = counts.deposit;
        summary.exit_deposit = counts.exit_deposit;
        summary.deposited = counts.pore + counts.deposit + counts.exit_deposit;
        summary.in_feed = counts.feed;
        summary.on_permeate_side = counts.permeate;
        let reached = summary.passed + summary.deposited;
        summary.rejection = if reached > 0 {
            1.0 - summary.passed as f64 / reached as f64
        } else {
            f64::NAN
        };
    }
    if summary.steps > 0 {
        summary.ms_per_step = 1e3 * summary.wall_seconds / summary.steps as f64;
    }
    let mut text = serde_json::to_string_pretty(&summary)?;
    text.push('\n');
    // NaN is not JSON: serde_json writes null for it.
    std::fs::write(dir.join("summary.json"), text)?;
    // A plot that cannot be drawn must not cost the run its summary.
    let drawn = draw(
        dir,
        &scenario,
        &rows,
        &frames,
        &areas,
        existence.as_ref(),
        &summary,
    );
    if let Err(e) = drawn {
        eprintln!(
            "warning: the plots in {}: {e:#}",
            dir.join("plots").display()
        );
    }
    Ok(summary)
}

/// `foulsim report DIR`: summary and plots again from the files.
///
/// The run's own figures come from its `summary.json` unless the checkpoint is further
/// on: a run not finished yet, or one resumed after an earlier `report` wrote its
/// figures then.
pub fn report(dir: &Path) -> anyhow::Result<Summary> {
    let path = dir.join("summary.json");
    let written: Option<Summary> = match std::fs::read_to_string(&path) {
        Ok(text) => Some(
            serde_json::from_str(&text).with_context(|| format!("reading {}", path.display()))?,
        ),
        Err(_) => None,
    };
    // With a summary at hand, a checkpoint that cannot be read (an older format, a
    // damaged file) is passed over, not fatal.
    let checkpoint = match (&written, Checkpoint::read(dir)) {
        (Some(_), Err(e)) => {
            eprintln!("warning: {e:#}; using {} alone", path.display());
            None
        }
        (_, c) => c?,
    };
    let summary = match (written, checkpoint) {
        (Some(s), Some(c)) if c.steps <= s.steps => s,
        (Some(s), None) => s,
        (written, Some(c)) => {
            let why = written.map_or_else(
                || "has no summary.json (the run has not finished)".to_string(),
                |s| format!("has a summary.json of an earlier point (step {})", s.steps),
            );
            eprintln!(
                "note: {} {why}: J0, steps and wall time are its last checkpoint's, at step {}, t = {:.4} µs",
                dir.display(),
                c.steps,
                c.time * 1e6
            );
            unfinished_summary(dir, &c)?
        }
        (None, None) => {
            eprintln!(
                "warning: {} has neither summary.json nor a checkpoint: the run's own figures (wall time, J0, …) are left at zero",
                dir.display()
            );
            Summary::default()
        }
    };
    finish(dir, summary)
}

/// The run's own figures of an unfinished run, from its checkpoint (J0 from the clean
/// pre-run, the steps and wall time so far, the peak Re_p and divergence) and its
/// scenario (grid, references). The built porosity and the health figures of the end
/// need the model and stay at zero.
fn unfinished_summary(dir: &Path, c: &Checkpoint) -> anyhow::Result<Summary> {
    let setup = Setup::new(read_scenario(dir)?);
    Ok(Summary {
        steps: c.steps,
        wall_seconds: c.run.wall_before,
        re_p_max: c.run.re_p_max,
        max_relative_divergence: c.run.max_div,
        particles: c.run.initial_particles,
        ..Summary::of_setup(&setup, c.run.j0.as_ref())
    })
}

/// The run's scenario.toml. One that a later version's checks refuse is reported as it
/// was written, with a note: the run it describes exists.
fn read_scenario(dir: &Path) -> anyhow::Result<Scenario> {
    Ok(read_scenario_and_text(dir)?.0)
}

/// The same, with the file's text (its build stamps).
fn read_scenario_and_text(dir: &Path) -> anyhow::Result<(Scenario, String)> {
    let path = dir.join("scenario.toml");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("{}: not a run's output directory", path.display()))?;
    let name = path.display().to_string();
    let scenario = match parse_named_scenario(&name, &text, &[]) {
        Err(e @ ConfigError::Value { .. }) => {
            eprintln!("note: {e}; reporting the run as it was written");
            read_unchecked(&name, &text)?
        }
        other => other?,
    };
    Ok((scenario, text))
}

/// (t, stage, Rt, smoothed Rt'', its standard error): a row of `rt_curvature.csv`.
type CurvatureRow = (f64, String, f64, f64, f64);

/// The flow's own start-up (from rest, and after each change of pressure), left out of
/// the stage analysis: as long as the clean flow took to become steady.
fn settle_time(summary: &Summary) -> f64 {
    if summary.j0_time > 0.0 {
        summary.j0_time
    } else {
        0.2e-6
    }
}

/// One stage's Rt = ΔP/(μ J̄) against t (µs) from the end of its start-up on: the rows
/// the stage analysis reads, from `t_settled`. Over the flow's turn after a backwash J̄
/// passes near zero, and ΔP/(μ J̄) there is no resistance: drawn, it would set the plot's
/// scale.
fn settled_resistance(rows: &[Row], st: &StageSummary) -> Vec<(f64, f64)> {
    rows[st.rows.clone()]
        .iter()
        .filter(|r| r.t >= st.t_settled)
        .map(|r| (r.t * 1e6, r.resistance_mean))
        .collect()
}

/// The stage analysis of diagnostics::fouling on Rt = ΔP/(μ J̄), J̄ the interval mean.
fn stage_summaries(
    s: &Scenario,
    rows: &[Row],
    tmp0: f64,
    mu: f64,
    settle: f64,
    rm: f64,
) -> (Vec<StageSummary>, Vec<CurvatureRow>) {
    let mut out = Vec::new();
    let mut curvature = Vec::new();
    let mut start = 0;
    let mut stage_end = 0.0;
    // The rows' interval as the run steps it (`output.every` where that is whole steps).
    let every = crate::simulation::stepped(s.output.every, s.numerics.dt);
    for (k, stage) in s.stage.iter().enumerate() {
        let stage_begin = stage_end;
        // A stage's rows by its name and, but for the last (which `resume --until` may
        // carry on), by its end as well: two stages in a row may share a name. The end
        // as the run steps it, a whole number of steps per stage.
        stage_end +=
            crate::simulation::steps_of(stage.duration, s.numerics.dt) as f64 * s.numerics.dt;
        let until = if k + 1 < s.stage.len() {
            stage_end + 0.5 * s.numerics.dt
        } else {
            f64::INFINITY
        };
        let n = rows[start..]
            .iter()
            .take_while(|r| r.stage == stage.name && r.t <= until)
            .count();
        let span = start..start + n;
        let all = &rows[span.clone()];
        // V since the stage began, at each row's interval's middle (as flux_mean).
        let v_mid =
            timeseries::interval_midpoints(start.checked_sub(1).map(|k| &rows[k]), all, |r| {
                r.volume
            });
        start += n;
        let Some(first) = all.first() else {
            continue;
        };
        // The stage began an output interval before its first row, unless that row came
        // sooner (a stage boundary off the output grid: rows are written every
        // `steps_of(output.every, dt)` steps from the run's start, and at each stage's
        // last step): then where the steps' sum puts it. Never before the run's start: a
        // stepped interval can put it a rounding below.
        let t_begin = if first.t - every < stage_begin - 0.5 * s.numerics.dt {
            stage_begin
        } else {
            (first.t - every).max(0.0)
        };
        let tmp = tmp0 * stage.pressure_factor;
        let t_all: Vec<f64> = all.iter().map(|r| r.t).collect();
        let rt_all: Vec<f64> = all.iter().map(|r| tmp / (mu * r.flux_mean)).collect();
        let duration = crate::simulation::stepped(stage.duration, s.numerics.dt);
        let skip = settled_start(&t_all, t_begin, duration, settle);
        let part = &all[skip..];
        let (t, rt) = (&t_all[skip..], &rt_all[skip..]);
        let window = smoothing_window(duration, every);
        let shape = classify(t, rt, window, stage.pressure_factor);
        let last = part.last().expect("non-empty");
        let mode_at_earlier_ends = if stage.pressure_factor > 0.0 {
            let ends = [1.0, 2.0].map(|k| last.t - k * window);
            let pf = stage.pressure_factor;
            modes_at_earlier_ends(&t_all, &rt_all, t_begin, every, settle, pf, &ends)
        } else {
            Vec::new()
        };
        let deposit_change = DepositChange::over(part, window);
        let deposit_bed = if stage.pressure_factor > 0.0 {
            stage_deposit_bed(s, part, window, tmp / mu, rm)
        } else {
            None
        };
        out.push(StageSummary {
            name: stage.name.clone(),
            pressure_factor: stage.pressure_factor,
            t_start: t_begin,
            t_end: last.t,
            t_settled: part[0].t,
            j_start: part[0].flux_mean,
            j_end: last.flux_mean,
            j_max: {
                // The largest flux in the drive's direction (−0.0 is no drive, not reversed).
                let sign = if stage.pressure_factor < 0.0 {
                    -1.0
                } else {
                    1.0
                };
                part.iter()
                    .map(|r| r.flux_mean * sign)
                    .fold(f64::NEG_INFINITY, f64::max)
                    * sign
            },
            rt_end: tmp / (mu * last.flux_mean),
            mode: shape.mode,
            inflection_time: shape.inflection_time,
            mode_at_earlier_ends,
            sign_changes: shape.sign_changes,
            smoothing_window: window,
            halves: shape.halves,
            deposit_location: deposit_change.location().to_string(),
            deposit_change,
            blocking_laws: if stage.pressure_factor > 0.0 {
                let j: Vec<f64> = part.iter().map(|r| r.flux_mean).collect();
                blocking_laws::analyse(&v_mid[skip..], &j)
            } else {
                None
            },
            // Filled by `finish` from the particles' rows.
            effective_area_start: None,
            effective_area_end: None,
            detachment: None,
            deposit_bed,
            rows: span,
        });
        for ((ti, ri), c) in t.iter().zip(rt).zip(&shape.second_derivative) {
            curvature.push((*ti, stage.name.clone(), *ri, c.value, c.error));
        }
    }
    (out, curvature)
}

/// The deposit of a stage's rows `part` (after the start-up) over their last `window`,
/// read as a cake (diagnostics::deposit_bed): Rt = (ΔP/μ)/J̄ with J̄ the window's mean
/// interval-mean flux and its standard error from the rows' scatter (each row's interval
/// taken as independent), the counts the window's means, Rm `rm`.
fn stage_deposit_bed(
    s: &Scenario,
    part: &[Row],
    window: f64,
    pressure_over_viscosity: f64,
    rm: f64,
) -> Option<DepositBed> {
    let late = last_window(part, window);
    if late.is_empty() {
        return None;
    }
    let j: Vec<f64> = late.iter().map(|r| r.flux_mean).collect();
    let j = mean_and_error(&j);
    if j.mean.is_nan() || j.mean <= 0.0 {
        return None;
    }
    let retained = mean_retained(late);
    let rt = pressure_over_viscosity / j.mean;
    deposit_bed(
        rt,
        rt * j.error / j.mean,
        rm,
        retained,
        s.particles.diameter,
        s.particles.density,
        s.domain.length[1] * s.domain.length[2],
    )
}

/// Named curves: (label, points).
type Curves = Vec<(String, Vec<(f64, f64)>)>;
/// The particles at one time of `particles.csv`.
type Frame = (f64, Vec<Particle>);

/// Ten distinct colours (matplotlib's "tab10", reordered), so that a backwash sequence's
/// two filtrations (Hermia's four curves each) or ten existence times do not repeat one.
const COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
];

/// The colour of curve `k` of `n`: up to ten curves, `COLORS` in order; more than ten (an
/// existence plot of twelve times, say), every curve on an even walk along viridis in the
/// curves' order, stopping short of its pale yellow end, so that no two share a colour.
fn curve_color(k: usize, n: usize) -> RGBColor {
    if n <= COLORS.len() {
        COLORS[k]
    } else {
        ViridisRGB.get_color(0.9 * k as f32 / (n - 1) as f32)
    }
}

fn draw(
    dir: &Path,
    s: &Scenario,
    rows: &[Row],
    frames: &[Frame],
    areas: &[(f64, EffectiveArea)],
    existence: Option<&ExistenceTable>,
    summary: &Summary,
) -> anyhow::Result<()> {
    let plots = dir.join("plots");
    std::fs::create_dir_all(&plots)?;
    if rows.len() < 2 {
        return Ok(());
    }
    let per_stage =
        |f: &dyn Fn(&Row, &StageSummary) -> (f64, f64)| -> Vec<(String, Vec<(f64, f64)>)> {
            summary
                .stages
                .iter()
                .map(|st| {
                    let pts = rows[st.rows.clone()].iter().map(|r| f(r, st)).collect();
                    (st.name.clone(), pts)
                })
                .collect()
        };
    let plot = |name: &str, title: &str, xl: &str, yl: &str, v: Curves| {
        let ser: Vec<Series> = v
            .iter()
            .enumerate()
            .map(|(k, (n, p))| Series {
                label: n,
                points: p.clone(),
                color: curve_color(k, v.len()),
            })
            .collect();
        line_plot(&plots.join(name), title, xl, yl, &ser, false)
    };
    plot(
        "flux_vs_volume.png",
        "Permeate flux against permeate volume (paper Fig. 3)",
        "permeate volume per area V (µm)",
        "J (m/s, mean over each output interval)",
        per_stage(&|r, _| (r.volume * 1e6, r.flux_mean)),
    )?;
    plot(
        "resistance_vs_time.png",
        "Total resistance Rt = ΔP/(μJ) (paper Fig. 4)",
        "t (µs)",
        "Rt (1/m)",
        summary
            .stages
            .iter()
            .map(|st| (st.name.clone(), settled_resistance(rows, st)))
            .collect(),
    )?;
    plot(
        "normalized_flux.png",
        "J/J0 per stage, J0 the stage's largest flux (paper Fig. 15)",
        "time since the stage began (µs)",
        "J/J0",
        per_stage(&|r, st| ((r.t - st.t_start) * 1e6, r.flux_mean / st.j_max)),
    )?;
    // Hermia's laws: each filtration stage's J(V) with the best named law over the stage
    // and the best exponent of each half, over the rows they were fitted to.
    let mut laws: Curves = Vec::new();
    for st in &summary.stages {
        let Some(b) = &st.blocking_laws else {
            continue;
        };
        let stage_rows = &rows[st.rows.clone()];
        let v = timeseries::interval_midpoints(
            st.rows.start.checked_sub(1).map(|k| &rows[k]),
            stage_rows,
            |r| r.volume,
        );
        let on = |span: [f64; 2], f: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> {
            v.iter()
                .filter(|x| **x >= span[0] && **x <= span[1])
                .map(|&x| (x * 1e6, f(x)))
                .collect()
        };
        laws.push((
            format!("{}: J", st.name),
            v.iter()
                .zip(stage_rows)
                .map(|(x, r)| (x * 1e6, r.flux_mean))
                .collect(),
        ));
        if let Some(l) = b.laws.iter().find(|l| l.law == b.best_law) {
            // The legend says what the report says: a law the noise cannot tell from the
            // others is drawn, but not named the best.
            let label = if b.laws_told_apart() {
                format!("{}: best named law over the stage, {}", st.name, l.law)
            } else {
                format!(
                    "{}: closest named law, {} (none told apart)",
                    st.name, l.law
                )
            };
            laws.push((label, on(b.volume_span, &|x| l.flux_at(x))));
        }
        for (half, e) in [("first", &b.first_half), ("second", &b.second_half)] {
            if let Some(e) = e {
                laws.push((
                    half_label(&st.name, half, e),
                    on(e.volume_span, &|x| e.fit.flux_at(x)),
                ));
            }
        }
    }
    if !laws.is_empty() {
        plot(
            "blocking_laws.png",
            "Hermia's blocking laws fitted to J(V): d²t/dV² = k (dt/dV)ⁿ",
            "permeate volume per area since the stage began (µm)",
            "J (m/s, mean over each output interval)",
            laws,
        )?;
    }
    // Existence profiles around the membrane.
    if let Some(table) = existence {
        let (x0, x1) = (
            s.membrane.center_x - 0.5 * s.membrane.thickness - 3.0 * s.particles.diameter,
            s.membrane.center_x + 0.5 * s.membrane.thickness + 2.0 * s.particles.diameter,
        );
        let shown = table.x.iter().filter(|&&x| x >= x0 && x <= x1).count();
        if !table.profiles.is_empty() && shown > 1 {
            let v = table
                .profiles
                .iter()
                .map(|(t, p)| {
                    let c = table
                        .x
                        .iter()
                        .zip(p)
                        .filter(|(&x, _)| x >= x0 && x <= x1)
                        .map(|(&x, &v)| (x * 1e6, v))
                        .collect();
                    (format!("t = {:.2} µs", t * 1e6), c)
                })
                .collect();
            plot(
                "existence.png",
                "Probability of particle existence in the pores' cross-section (paper Figs. 6, 9, 10)",
                &format!(
                    "x (µm); the membrane's faces at {:.2} and {:.2} µm",
                    (s.membrane.center_x - 0.5 * s.membrane.thickness) * 1e6,
                    (s.membrane.center_x + 0.5 * s.membrane.thickness) * 1e6
                ),
                "P(x)",
                v,
            )?;
        }
    }
    if areas.len() > 1 {
        let curve = |pick: fn(&EffectiveArea) -> f64| -> Vec<(f64, f64)> {
            areas.iter().map(|(t, e)| (t * 1e6, pick(e))).collect()
        };
        plot(
            "effective_area.png",
            &format!(
                "Effective pore area, open fraction of the membrane (paper Fig. 16; clean {:.3})",
                MembraneGeometry::from_scenario(s).nominal_porosity()
            ),
            "t (µs)",
            "open area / membrane area",
            vec![
                ("seen from the feed side".into(), curve(|e| e.feed_side)),
                (
                    "seen from the permeate side".into(),
                    curve(|e| e.permeate_side),
                ),
                (
                    "through (no retained particle)".into(),
                    curve(|e| e.through),
                ),
            ],
        )?;
    }
    draw_particle_pictures(dir, s, frames, &plots)?;
    Ok(())
}

/// A half's curve in the legend: its n with the range, or "undetermined" where the
/// range spans the whole scan (as `report` prints it).
fn half_label(stage: &str, half: &str, e: &blocking_laws::HermiaExponent) -> String {
    match e.with_range() {
        Some(n) => format!("{stage}: {half} half, n = {n}"),
        None => format!("{stage}: {half} half, n undetermined"),
    }
}

/// One side view per VTK snapshot time, from the nearest `particles.csv` rows.
fn draw_particle_pictures(
    dir: &Path,
    s: &Scenario,
    frames: &[Frame],
    plots: &Path,
) -> anyhow::Result<()> {
    let Ok(text) = std::fs::read_to_string(dir.join("fields.pvd")) else {
        return Ok(());
    };
    let times: Vec<f64> = text
        .split("timestep=\"")
        .skip(1)
        .filter_map(|r| r.split('"').next()?.parse().ok())
        .collect();
    let m = MembraneGeometry::from_scenario(s);
    let [py, _] = m.pitch();
    let bands: Vec<(f64, f64)> = (0..m.pores[0])
        .map(|j| {
            let c = (j as f64 + 0.5) * py;
            (c - m.radius, c + m.radius)
        })
        .collect();
    for (k, &t) in times.iter().enumerate() {
        let frame = frames
            .iter()
            .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()));
        let particles: Vec<(f64, f64, f64)> = frame.map_or(Vec::new(), |f| {
            f.1.iter()
                .map(|p| (p.position[0], p.position[1], p.radius))
                .collect()
        });
        particle_picture(
            &plots.join(format!("particles_{k:06}.png")),
            &format!(
                "{}: t = {:.3} µs, {} particles (side view, projected along z)",
                s.name,
                t * 1e6,
                particles.len()
            ),
            [s.domain.length[0], s.domain.length[1]],
            (m.x0, m.x1),
            &bands,
            &particles,
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Up to ten curves keep the ten listed colours in order; twelve existence times (the
    /// paper-length runs' list) get twelve different colours, not the first two again.
    #[test]
    fn more_curves_than_listed_colours_share_none() {
        assert_eq!(curve_color(0, 10), COLORS[0]);
        assert_eq!(curve_color(9, 10), COLORS[9]);
        let twelve: Vec<RGBColor> = (0..12).map(|k| curve_color(k, 12)).collect();
        for i in 0..12 {
            for j in 0..i {
                assert_ne!(
                    twelve[i], twelve[j],
                    "curves {j} and {i} of 12 share a colour"
                );
            }
        }
    }

    /// A scenario writing rows every `every` s, stepped at `dt`, with the stages (name,
    /// duration, pressure factor) in order, each fed while the drive is forward.
    fn staged(every: f64, dt: f64, stages: &[(&str, f64, f64)]) -> Scenario {
        let mut s = Scenario::default();
        s.output.every = every;
        s.numerics.dt = dt;
        s.stage = stages
            .iter()
            .map(|&(name, duration, pressure_factor)| crate::config::Stage {
                name: name.into(),
                duration,
                pressure_factor,
                feed: pressure_factor > 0.0,
            })
            .collect();
        s
    }

    /// Rows of a stage named "filtration" at the times `t`, each with J and Rt = t.
    fn filtration_rows(t: impl IntoIterator<Item = f64>) -> Vec<Row> {
        t.into_iter()
            .map(|t| Row {
                t,
                stage: "filtration".into(),
                flux_mean: t,
                resistance_mean: t,
                ..Row::default()
            })
            .collect()
    }

    /// A clean run whose first stage drives at twice the pressure finds J0 there: Rm is
    /// that ΔP over μ J0, not the filtration pressure's (it was half the true value).
    #[test]
    fn the_membrane_resistance_is_on_the_pressure_j0_was_found_at() {
        use crate::simulation::{CleanFlux, J0_FROM_FIRST_STAGE};
        let mut scenario = Scenario::default();
        scenario.stage[0].pressure_factor = 2.0;
        let setup = Setup::new(scenario);
        let clean = |source: &str| CleanFlux {
            j0: 0.5,
            time: 0.0,
            steady: true,
            source: source.into(),
            face_inflow: None,
        };
        let (tmp, mu) = (
            setup.scales.transmembrane_pressure,
            setup.scenario.fluid.viscosity,
        );
        // The clean pre-run steps at the filtration pressure whatever the stages.
        let pre_run = Summary::of_setup(&setup, Some(&clean("clean pre-run")));
        assert_relative_eq!(
            pre_run.membrane_resistance,
            tmp / (mu * 0.5),
            max_relative = 1e-12
        );
        assert_eq!(pre_run.j0_pressure_factor, 1.0);
        let first_stage = Summary::of_setup(&setup, Some(&clean(J0_FROM_FIRST_STAGE)));
        assert_relative_eq!(
            first_stage.membrane_resistance,
            2.0 * tmp / (mu * 0.5),
            max_relative = 1e-12
        );
        assert_eq!(first_stage.j0_pressure_factor, 2.0);
        // A summary.json written before the factor was kept reads back at factor 1.
        let old: Summary = serde_json::from_str(r#"{"j0": 0.5}"#).unwrap();
        assert_eq!(old.j0_pressure_factor, 1.0);
    }

    /// The deposit reading of a filtration at twice the pressure is made over its last
    /// smoothing window (7 rows' time: the rows from t = 13), Rt from the window's mean
    /// flux at the stage's pressure; a backwash and a stage without drive have none, nor
    /// has a run without J0.
    #[test]
    fn the_deposit_is_read_over_a_filtrations_last_window() {
        let s = staged(
            1.0,
            0.5,
            &[
                ("filtration", 20.0, 2.0),
                ("backwash", 2.0, -8.0),
                ("rest", 2.0, 0.0),
            ],
        );
        let row = |t: f64, stage: &str, flux_mean: f64, pore: usize| Row {
            t,
            stage: stage.into(),
            flux_mean,
            counts: RegionCounts {
                deposit: 10,
                pore,
                exit_deposit: 1,
                ..Default::default()
            },
            ..Default::default()
        };
        let mut rows: Vec<Row> = (1..=20)
            .map(|k| {
                let t = f64::from(k);
                // J alternates 1 and 3 over the last window (mean 2), 5 before it.
                let j = if k < 13 {
                    5.0
                } else {
                    [1.0, 3.0][k as usize % 2]
                };
                row(t, "filtration", j, if k >= 17 { 4 } else { 0 })
            })
            .collect();
        rows.extend([21.0, 22.0].map(|t| row(t, "backwash", -1.0, 0)));
        rows.extend([23.0, 24.0].map(|t| row(t, "rest", 0.1, 0)));
        let (tmp0, mu, rm) = (3.0, 0.5, 1.0);
        let (st, _) = stage_summaries(&s, &rows, tmp0, mu, 0.0, rm);
        let bed = st[0].deposit_bed.expect("a filtration's deposit");
        // Rt = 2 ΔP/(μ J̄) = 2·3/(0.5·2) = 6; J's standard error over the 8 rows is
        // √(8/7)/√8 = 1/√7, so Rt's is 6/(2√7).
        assert_relative_eq!(bed.total_resistance, 6.0, max_relative = 1e-12);
        assert_relative_eq!(bed.resistance, 5.0, max_relative = 1e-12);
        assert_relative_eq!(
            bed.resistance_error,
            3.0 / 7f64.sqrt(),
            max_relative = 1e-12
        );
        // 10 on the feed side, 4 in the pores in half the window's rows, 1 at the exit.
        assert_relative_eq!(bed.retained.feed_side, 10.0);
        assert_relative_eq!(bed.retained.in_pores, 2.0);
        assert_relative_eq!(bed.retained.exit, 1.0);
        let d = s.particles.diameter;
        let area = s.domain.length[1] * s.domain.length[2];
        let solid = 13.0 * std::f64::consts::PI / 6.0 * d.powi(3) / area;
        assert_relative_eq!(bed.solid_depth, solid, max_relative = 1e-12);
        assert_relative_eq!(
            bed.drag_per_sphere.unwrap(),
            5.0 * d * d / (18.0 * solid),
            max_relative = 1e-12
        );
        assert!(st[1].deposit_bed.is_none() && st[2].deposit_bed.is_none());
        let (st, _) = stage_summaries(&s, &rows, tmp0, mu, 0.0, f64::NAN);
        assert!(st[0].deposit_bed.is_none());
    }

    /// Two stages of one name (a filtration before and after a backwash) each get their
    /// own rows, by their time spans; the volumes restart at each stage's start.
    #[test]
    fn stages_sharing_a_name_keep_their_own_rows() {
        let row = |t: f64, stage: &str, volume: f64| Row {
            t,
            stage: stage.into(),
            volume,
            ..Default::default()
        };
        let rows = vec![
            row(1.0, "filtration", 1.0),
            row(2.0, "filtration", 3.0),
            row(3.0, "backwash", 2.0),
            row(4.0, "filtration", 4.0),
            row(5.0, "filtration", 7.0),
        ];
        let s = staged(
            1.0,
            1.0,
            &[
                ("filtration", 2.0, 1.0),
                ("backwash", 1.0, -8.0),
                ("filtration", 2.0, 1.0),
            ],
        );
        let (st, _) = stage_summaries(&s, &rows, 1.0, 1.0, 0.0, f64::NAN);
        let spans: Vec<_> = st.iter().map(|x| (x.rows.clone(), x.t_start)).collect();
        assert_eq!(spans, [(0..2, 0.0), (2..3, 2.0), (3..5, 3.0)]);
        let volume = |r: &Row| r.volume;
        assert_eq!(
            timeseries::interval_midpoints(None, &rows[..2], volume),
            vec![0.5, 2.0]
        );
        assert_eq!(
            timeseries::interval_midpoints(Some(&rows[2]), &rows[3..], volume),
            vec![1.0, 3.5]
        );
    }

    /// Two stages of one name whose boundary (t = 2.5) is off the output grid: the first
    /// ends with a row at 2.5, the second's first row is at 3, whose interval began at 2.
    /// The second stage starts at 2.5, where the steps put it, and its rows (the
    /// plots' as well as the analysis's) leave out the first stage's last row, which
    /// the plots of J against V, J/J0 and Hermia's laws took before.
    #[test]
    fn a_stage_boundary_off_the_output_grid_starts_where_the_steps_put_it() {
        let s = staged(1.0, 0.5, &[("filtration", 2.5, 1.0); 2]);
        let rows = filtration_rows([1.0, 2.0, 2.5, 3.0, 4.0, 5.0]);
        let (st, _) = stage_summaries(&s, &rows, 1.0, 1.0, 0.0, f64::NAN);
        assert_eq!((st[0].rows.clone(), st[0].t_start), (0..3, 0.0));
        assert_eq!((st[1].rows.clone(), st[1].t_start), (3..6, 2.5));
    }

    /// An output interval between two steps is run as the nearest whole number of steps,
    /// and a stage's start is read back with that interval: here 1.1 s of 0.5 s steps,
    /// rows every 1.0 s, so the second stage's first row at 4.0 s puts its start at 3.0 s
    /// (with the interval as given, 2.9 s, before the stage).
    #[test]
    fn a_stage_starts_one_stepped_output_interval_before_its_first_row() {
        let s = staged(1.1, 0.5, &[("filtration", 3.0, 1.0); 2]);
        let rows = filtration_rows([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let (st, _) = stage_summaries(&s, &rows, 1.0, 1.0, 0.0, f64::NAN);
        assert_eq!((st[0].rows.clone(), st[0].t_start), (0..3, 0.0));
        assert_eq!((st[1].rows.clone(), st[1].t_start), (3..6, 3.0));
        // 0.0501 µs of 0.4 ns steps runs as 125 steps, whose product lies a rounding above
        // the first row's time as timeseries.csv writes it: the start is still 0.
        let s = staged(0.0501e-6, 0.4e-9, &[("filtration", 0.3e-6, 1.0)]);
        let rows = filtration_rows(
            (1..=6).map(|k| format!("{:.6e}", f64::from(k) * 0.05e-6).parse().unwrap()),
        );
        let (st, _) = stage_summaries(&s, &rows, 1.0, 1.0, 0.0, f64::NAN);
        assert_eq!(st[0].t_start, 0.0);
    }

    /// A half whose rows fix n is labelled with it; one whose flux hardly falls is not
    /// given an n that any other would fit as well.
    #[test]
    fn a_half_is_labelled_with_its_n_only_where_determined() {
        let v: Vec<f64> = (0..60).map(|i| f64::from(i) * 1e-8).collect();
        let falling: Vec<f64> = v.iter().map(|x| 1.5 - 2e5 * x).collect();
        let a = blocking_laws::analyse(&v, &falling).unwrap();
        let first = a.first_half.unwrap();
        assert_eq!(
            half_label("filtration", "first", &first),
            format!(
                "filtration: first half, n = 2.00 [{:.2}, {:.2}]",
                first.range[0], first.range[1]
            )
        );
        let steady = blocking_laws::analyse(&v, &[0.5; 60]).unwrap();
        assert_eq!(
            half_label("filtration", "second", &steady.second_half.unwrap()),
            "filtration: second half, n undetermined"
        );
    }

    #[test]
    fn a_summary_with_no_rejection_yet_reads_back() {
        let s = Summary {
            rejection: f64::NAN,
            membrane_resistance: f64::INFINITY,
            steps: 7,
            ..Default::default()
        };
        let text = serde_json::to_string_pretty(&s).unwrap();
        assert!(text.contains("\"rejection\": null"), "{text}");
        let back: Summary = serde_json::from_str(&text).unwrap();
        assert!(back.rejection.is_nan() && back.membrane_resistance.is_nan());
        assert_eq!(back.steps, 7);
    }

    /// `report` keeps the run's figures to the last bit: serde_json's default float
    /// parser is off by an ulp for some values (this J0 of a d/9 run came back as
    /// 0.3708867772312012), so the crate is built with `float_roundtrip`.
    #[test]
    fn a_summary_reads_back_bit_for_bit() {
        let s = Summary {
            j0: 0.370_886_777_231_201_17,
            ..Default::default()
        };
        let text = serde_json::to_string_pretty(&s).unwrap();
        let back: Summary = serde_json::from_str(&text).unwrap();
        assert_eq!(back.j0.to_bits(), s.j0.to_bits(), "{}", back.j0);
    }

    fn row(t: f64, deposit: usize, pore: usize, exit_deposit: usize) -> Row {
        Row {
            t,
            counts: RegionCounts {
                deposit,
                pore,
                exit_deposit,
                ..RegionCounts::default()
            },
            ..Row::default()
        }
    }

    #[test]
    fn deposit_location_names_the_region_that_grew() {
        // The exit deposit grows from 2 to 9 while the feed face gains one and loses it.
        let rows: Vec<Row> = (0..20)
            .map(|i| {
                row(
                    f64::from(i),
                    usize::from(i == 10),
                    1,
                    2 + (i as usize * 7) / 19,
                )
            })
            .collect();
        let c = DepositChange::over(&rows, 2.0);
        assert_eq!(c.feed_side, 0.0);
        assert_eq!(c.in_pores, 0.0);
        // Means over t ≤ 2 (2, 2, 2) and t ≥ 17 (8, 8, 9).
        assert!((c.exit - (25.0 / 3.0 - 2.0)).abs() < 1e-12, "{c:?}");
        assert_eq!(c.location(), "permeate side (exit deposit)");

        let cake: Vec<Row> = (0..20)
            .map(|i| row(f64::from(i), i as usize, 2, 3))
            .collect();
        assert_eq!(DepositChange::over(&cake, 2.0).location(), "feed side");

        // Fluctuations below one particle name no region.
        let still: Vec<Row> = (0..20)
            .map(|i| row(f64::from(i), 0, (i % 2) as usize, 1))
            .collect();
        assert_eq!(DepositChange::over(&still, 2.0).location(), "none");
    }

    #[test]
    fn a_backwash_stage_takes_its_largest_reverse_flux_as_its_j0() {
        let dt = Scenario::default().numerics.dt;
        let s = staged(
            1.0,
            dt,
            &[("filtration", 20.0, 1.0), ("backwash", 20.0, -8.0)],
        );
        // The filtration's flux falls from 1 to 0.62, the backwash's rises from −4 to
        // −5.9 (in size).
        let rows: Vec<Row> = (0..40)
            .map(|i| {
                let (stage, j) = if i < 20 {
                    ("filtration", 1.0 - 0.02 * f64::from(i))
                } else {
                    ("backwash", -4.0 - 0.1 * f64::from(i - 20))
                };
                Row {
                    t: f64::from(i + 1),
                    stage: stage.into(),
                    flux_mean: j,
                    ..Row::default()
                }
            })
            .collect();
        let (st, _) = stage_summaries(&s, &rows, 1.0, 1.0, 0.0, f64::NAN);
        assert_eq!(st[0].j_max, 1.0);
        assert!((st[1].j_max + 5.9).abs() < 1e-12, "{}", st[1].j_max);
    }

    #[test]
    fn two_stages_in_a_row_with_one_name_stay_two() {
        let s = staged(
            1.0,
            0.1,
            &[("filtration", 20.0, 1.0), ("filtration", 20.0, 2.0)],
        );
        let rows: Vec<Row> = (0..40)
            .map(|i| Row {
                t: f64::from(i + 1),
                stage: "filtration".into(),
                flux_mean: if i < 20 { 1.0 } else { 3.0 },
                ..Row::default()
            })
            .collect();
        let (st, _) = stage_summaries(&s, &rows, 1.0, 1.0, 0.0, f64::NAN);
        assert_eq!(st.len(), 2);
        assert_eq!(
            (st[0].t_end, st[1].t_start, st[1].t_end),
            (20.0, 20.0, 40.0)
        );
        assert_eq!((st[0].j_max, st[1].j_max), (1.0, 3.0));
    }

    /// The Rt plot leaves out each stage's start-up, as the stage analysis does: after a
    /// backwash the first interval's mean flux is near zero while the flow turns.
    #[test]
    fn the_rt_plot_leaves_out_the_flows_turn_after_a_backwash() {
        let s = staged(
            1.0,
            1.0,
            &[("backwash", 10.0, -8.0), ("filtration", 10.0, 1.0)],
        );
        let rows: Vec<Row> = (0..20)
            .map(|i| {
                let (stage, j) = match i {
                    0..10 => ("backwash", -8.0),
                    10 => ("filtration", 1e-3),
                    _ => ("filtration", 1.0),
                };
                Row {
                    t: f64::from(i + 1),
                    stage: stage.into(),
                    flux_mean: j,
                    resistance_mean: 1.0 / j,
                    ..Row::default()
                }
            })
            .collect();
        let (st, _) = stage_summaries(&s, &rows, 1.0, 1.0, 1.5, f64::NAN);
        let curve = settled_resistance(&rows, &st[1]);
        // The stage begins at t = 10; its first row (t = 11) is within the start-up.
        assert_eq!(curve.len(), 9, "{curve:?}");
        assert!((curve[0].0 - 12e6).abs() < 1e-3, "{curve:?}");
        assert!(curve.iter().all(|p| p.1 == 1.0), "{curve:?}");
        // With no start-up to leave out, the turn's row is drawn.
        let (st, _) = stage_summaries(&s, &rows, 1.0, 1.0, 0.0, f64::NAN);
        assert_eq!(settled_resistance(&rows, &st[1]).len(), 10);
    }

    /// A run stopped 4 µs into a 10 µs stage: the start-up the analysis leaves out is
    /// bounded by the stage's duration (2.5 of its 4 rows' span), not by the rows it has
    /// (which would bound it at 2), and the Rt plot starts where the analysis does.
    #[test]
    fn the_rt_plot_starts_where_a_cut_short_stages_analysis_does() {
        let s = staged(1.0, 1.0, &[("filtration", 10.0, 1.0)]);
        let rows: Vec<Row> = (1..=4)
            .map(|i| Row {
                t: f64::from(i),
                stage: "filtration".into(),
                flux_mean: 1.0 / f64::from(i),
                resistance_mean: f64::from(i),
                ..Row::default()
            })
            .collect();
        let (st, _) = stage_summaries(&s, &rows, 1.0, 1.0, 2.5, f64::NAN);
        assert_eq!(st[0].t_settled, 3.0);
        assert!((st[0].j_start - 1.0 / 3.0).abs() < 1e-12);
        let curve = settled_resistance(&rows, &st[0]);
        assert_eq!(curve, vec![(3e6, 3.0), (4e6, 4.0)]);
    }

    /// A stage runs a whole number of steps (10.4 at dt = 1: ten), so the stages' ends
    /// are the steps' sums, not the durations' (which drift by 0.4 a stage and would
    /// hand the third stage's first row to the second).
    #[test]
    fn stage_ends_follow_the_steps_a_run_takes() {
        let s = staged(1.0, 1.0, &[("f", 10.4, 1.0); 3]);
        let rows: Vec<Row> = (0..30)
            .map(|i| Row {
                t: f64::from(i + 1),
                stage: "f".into(),
                flux_mean: f64::from(1 + i / 10),
                ..Row::default()
            })
            .collect();
        let (st, _) = stage_summaries(&s, &rows, 1.0, 1.0, 0.0, f64::NAN);
        let ends: Vec<f64> = st.iter().map(|x| x.t_end).collect();
        assert_eq!(ends, [10.0, 20.0, 30.0]);
        assert_eq!(st[2].j_max, 3.0);
    }
}
