//! A branch: a new run that starts from another run's checkpoint with some scenario keys
//! changed, e.g. the same fouled membrane backwashed at another pressure, under other
//! contact laws, or with another seed's noise and feed from there on. The state (fluid,
//! particles with their contact springs, the feed, the counters and the diagnostics'
//! accumulators) is the checkpoint's, and the outputs up to it are the parent's, so the
//! new directory reads as one run: its rows up to the checkpoint are the parent's, the
//! rows after it the branch's. The parent's directory is only read.
//!
//! A branch starts from the parent's running `checkpoint` (its last), or with
//! `after_stage` from the one kept at a stage's end: a finished backwash sequence's
//! end of filtration-1, say. A branch that changes no law the particles or the fluid
//! obey (only later stages, the seed, the output intervals) writes what the parent run
//! with those keys would have written, bit for bit.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use std::time::Instant;

use anyhow::{bail, Context};

use super::checkpoint::{self, Checkpoint};
use super::{
    describe, drive, ending_at, note_no_existence_after, restored, steps_of, with_existence_times,
    write_checkpoint, write_collections, Summary, Writers, INTERRUPTED,
};
use crate::config::setup::Setup;
use crate::config::{parse_named_scenario, ConfigError, Scenario, Stage};
use crate::output::provenance;

/// The keys the checkpoint's state, its clean flux J0 and its rows' resistances are
/// built on, which a branch keeps, and why.
const KEPT: [(&str, &str); 21] = [
    ("domain", "the box the fluid's state fills"),
    (
        "drive",
        "the pressure J0 and every row's Rt were measured at",
    ),
    (
        "fluid.viscosity",
        "the viscosity J0 and every row's Rt were measured at",
    ),
    ("fluid.density", "the fluid J0 was measured in"),
    (
        "fluid.thermal_fluctuations",
        "the noise the checkpoint's accumulators were made with",
    ),
    (
        "numerics.cells_per_diameter",
        "the grid the fluid's state lies on",
    ),
    (
        "numerics.dt",
        "the step the stages and intervals are counted in",
    ),
    (
        "numerics.interface_width",
        "the membrane's profile J0 was measured through",
    ),
    (
        "numerics.pressure_scheme",
        "the scheme J0 was measured with",
    ),
    (
        "numerics.viscous_substeps",
        "the scheme J0 was measured with",
    ),
    (
        "numerics.project_substeps",
        "the scheme J0 was measured with",
    ),
    (
        "numerics.solid_iterations",
        "the scheme J0 was measured with",
    ),
    ("particles.diameter", "the size each particle carries"),
    ("particles.density", "the mass each particle carries"),
    (
        "membrane.thickness",
        "the membrane the particles lie in and on",
    ),
    (
        "membrane.pore_diameter",
        "the membrane the particles lie in and on",
    ),
    ("membrane.pores", "the membrane the particles lie in and on"),
    (
        "membrane.center_x",
        "the membrane the particles lie in and on",
    ),
    (
        "output.every",
        "the interval whose flux the checkpoint has begun to sum",
    ),
    (
        "output.existence_times",
        "the profiles being recorded; --existence-times adds later ones",
    ),
    ("output.existence_window", "the profiles being recorded"),
];

/// Where a branch starts.
pub struct BranchFrom<'a> {
    /// The parent run's directory.
    pub dir: &'a Path,
    /// The end of this stage (0-based) rather than the parent's last checkpoint.
    pub after_stage: Option<usize>,
}

/// Starts the run `out` from a checkpoint of the run `from` with `sets` applied to its
/// scenario, then as `resume`: `until` lengthens the last stage, `existence_times` adds
/// profiles whose windows open after the checkpoint.
pub fn branch(
    from: BranchFrom,
    out: &Path,
    sets: &[String],
    until: Option<f64>,
    existence_times: &[f64],
) -> anyhow::Result<Summary> {
    let dir = from.dir;
    let file = from
        .after_stage
        .map_or(checkpoint::FILE.to_string(), checkpoint::after_stage);
    let Some(c) = Checkpoint::read_file(&dir.join(&file))? else {
        bail!(
            "{} holds no {file}: a branch starts from a run's checkpoint (written every output.checkpoint_every, at each stage's end and at the run's end{})",
            dir.display(),
            if from.after_stage.is_some() {
                "; a stage's end is kept from the run's next stage on, by foulsim builds that keep it"
            } else {
                ""
            }
        );
    };
    let out = new_directory(dir, out)?;
    let out = out.as_path();
    // Every check comes before anything is written.
    let source = format!("in {}'s {file}", dir.display());
    let parent = parse_named_scenario(&source, &c.scenario, &[])?;
    let mut s = parse_named_scenario(&source, &c.scenario, sets)?;
    s.output.dir = out.display().to_string();
    kept_as_in_the_parent(&parent, &s, &c)?;
    // Whether a law the particles or the fluid obey differs from the parent's; later
    // stages, the seed and the output intervals are not such laws.
    let changed = parent.particles != s.particles
        || parent.membrane != s.membrane
        || parent.fluid != s.fluid
        || parent.numerics != s.numerics;
    let mut s = ending_at(s, until, c.time)?;
    let added = with_existence_times(&mut s, existence_times, Some(c.time))?;
    note_no_existence_after(&s, c.time);
    s.check_memory()?;

    let parent_has_particles = c.particles.is_some();
    let (model, mut state) = restored(Setup::new(s), c, &added, changed);
    if parent_has_particles && model.coupling.is_none() {
        return Err(ConfigError::Value {
            key: "particles.concentration".into(),
            value: model.setup.scenario.particles.concentration.to_string(),
            expected: "a feed that goes on (a concentration above 0 and a stage with feed = true): the parent run has particles, and without them or a feed the branch would drop its particle state".into(),
        }
        .into());
    }

    // The branch is made in a staging directory beside `out` and renamed to it once it
    // holds its own checkpoint: a branch stopped before then leaves no `out` that a
    // `resume` would start again from t = 0 under the branch's scenario.
    let staging = staging_dir(out)?;
    copy_outputs(dir, &staging, &state)?;
    let with = if sets.is_empty() {
        String::new()
    } else {
        format!(" with --set {}", sets.join(" --set "))
    };
    let parent_name = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
    let how = format!(
        "branched from {}{} at t = {:.4} µs{with}",
        parent_name.display(),
        from.after_stage
            .map_or(String::new(), |k| format!(" (the end of stage[{k}])")),
        model.time * 1e6
    );
    let (stamps, note) = provenance::on_continue(
        provenance::stamps_of_run(dir),
        model.time,
        provenance::BUILD,
        &how,
    );
    if let (Some(note), false) = (note, changed) {
        eprintln!("note: {note}");
    }
    std::fs::write(
        staging.join("scenario.toml"),
        provenance::stamped(&stamps, &model.setup.scenario.to_toml()),
    )?;
    describe(&model);
    eprintln!(
        "branching {} from {} at t = {:.4} µs (step {}){with}",
        out.display(),
        dir.display(),
        model.time * 1e6,
        model.steps
    );
    // The branch's own first checkpoint: its scenario, the state as restored.
    let mut writers = Writers::append_to(&staging, None)?;
    write_checkpoint(&model, &mut state, &mut writers, Instant::now(), &staging)?;
    drop(writers);
    super::ensure_snapshot_dir(&model, &staging)?;
    write_collections(&state, &staging)?;
    let (h, dt) = (model.fluid.grid.h, model.setup.scenario.numerics.dt);
    state
        .existence
        .write_csv(&staging.join("existence.csv"), h, model.time + 0.5 * dt)?;
    if INTERRUPTED.load(Ordering::SeqCst) {
        let _ = std::fs::remove_dir_all(&staging);
        bail!(
            "interrupted while the branch was being made: {} was not written",
            out.display()
        );
    }
    if out.exists() {
        // Checked empty above; rename does not replace a directory on every system.
        std::fs::remove_dir(out).with_context(|| format!("removing {}", out.display()))?;
    }
    std::fs::rename(&staging, out)
        .with_context(|| format!("renaming {} to {}", staging.display(), out.display()))?;
    let writers = Writers::append_to(out, None)?;
    drive(model, state, writers, out)
}

/// `out` as given, checked to be new or empty and outside the parent's directory (which a
/// branch only reads).
fn new_directory(dir: &Path, out: &Path) -> anyhow::Result<PathBuf> {
    let bad = |expected: &str| -> anyhow::Error {
        ConfigError::Argument {
            what: "the branch's output directory".into(),
            value: out.display().to_string(),
            expected: expected.into(),
        }
        .into()
    };
    if out.file_name().is_none() {
        return Err(bad("a directory name (not `.` or `..`)"));
    }
    if out.exists() && std::fs::read_dir(out)?.next().is_some() {
        return Err(bad(
            "a new or empty directory (it holds files: a branch writes a new run)",
        ));
    }
    // Where `out` would be: its nearest existing ancestor, resolved, then the rest.
    let resolved = |p: &Path| -> PathBuf {
        let mut rest = Vec::new();
        let mut base = p.to_path_buf();
        loop {
            if let Ok(real) = std::fs::canonicalize(&base) {
                return rest.iter().rev().fold(real, |acc, part| acc.join(part));
            }
            match (base.file_name().map(|n| n.to_os_string()), base.parent()) {
                (Some(name), Some(up)) => {
                    rest.push(name);
                    base = if up.as_os_str().is_empty() {
                        PathBuf::from(".")
                    } else {
                        up.to_path_buf()
                    };
                }
                _ => return p.to_path_buf(),
            }
        }
    };
    if resolved(out).starts_with(resolved(dir)) {
        return Err(bad(&format!(
            "a directory outside the parent run's {} (a branch only reads the parent)",
            dir.display()
        )));
    }
    Ok(out.to_path_buf())
}

/// Refuses a change to a key the checkpoint's state is built on, to a stage that ended
/// before the checkpoint, or to the checkpoint's own stage beyond lengthening it.
fn kept_as_in_the_parent(
    parent: &Scenario,
    s: &Scenario,
    c: &Checkpoint,
) -> Result<(), ConfigError> {
    let table = |s: &Scenario| -> toml::Table {
        toml::from_str(&s.to_toml()).expect("a scenario's TOML reads back")
    };
    let (a, b) = (table(parent), table(s));
    let at = |t: &toml::Table, key: &str| -> Option<toml::Value> {
        let mut parts = key.split('.');
        let mut v = t.get(parts.next()?)?;
        for p in parts {
            v = v.get(p)?;
        }
        Some(v.clone())
    };
    let shown = |v: Option<toml::Value>| v.map_or("(none)".to_string(), |v| v.to_string());
    for (key, why) in KEPT {
        let (was, is) = (at(&a, key), at(&b, key));
        if was != is {
            return Err(ConfigError::Value {
                key: key.to_string(),
                value: shown(is),
                expected: format!("{}, the parent run's: a branch keeps {why}", shown(was)),
            });
        }
    }
    let k = c.run.stage;
    if s.stage.len() <= k {
        return Err(ConfigError::Value {
            key: "stage".into(),
            value: format!("{} stages", s.stage.len()),
            expected: format!(
                "at least {}: the checkpoint at {:.4} µs is in stage[{k}] `{}`",
                k + 1,
                c.time * 1e6,
                parent.stage[k].name
            ),
        });
    }
    for (j, (was, is)) in parent.stage.iter().zip(&s.stage).enumerate().take(k) {
        if was != is {
            return Err(ConfigError::Value {
                key: format!("stage[{j}]"),
                value: stage_text(is),
                expected: format!(
                    "{}, the parent run's: the stage ended before the checkpoint at {:.4} µs",
                    stage_text(was),
                    c.time * 1e6
                ),
            });
        }
    }
    // The checkpoint's own stage has run c.run.stage_step steps as the parent set it: it
    // may go on longer, but as it began.
    let (was, is) = (&parent.stage[k], &s.stage[k]);
    let dt = s.numerics.dt;
    let begun = |key: &str, value: String, parents: String| {
        ConfigError::Value {
        key: format!("stage[{k}].{key}"),
        value,
        expected: format!(
            "{parents}, the parent run's: the checkpoint at {:.4} µs is {} steps into the stage (branch from a stage's end with --after-stage to change the next)",
            c.time * 1e6,
            c.run.stage_step
        ),
    }
    };
    if was.name != is.name {
        return Err(begun("name", is.name.clone(), format!("`{}`", was.name)));
    }
    if was.pressure_factor != is.pressure_factor {
        return Err(begun(
            "pressure_factor",
            is.pressure_factor.to_string(),
            was.pressure_factor.to_string(),
        ));
    }
    if was.feed != is.feed {
        return Err(begun("feed", is.feed.to_string(), was.feed.to_string()));
    }
    if steps_of(is.duration, dt) < c.run.stage_step {
        return Err(ConfigError::Value {
            key: format!("stage[{k}].duration"),
            value: format!("{:e}", is.duration),
            expected: format!(
                "at least {:.4} µs ({} steps): the checkpoint at {:.4} µs is that far into the stage",
                c.run.stage_step as f64 * dt * 1e6,
                c.run.stage_step,
                c.time * 1e6
            ),
        });
    }
    Ok(())
}

fn stage_text(s: &Stage) -> String {
    format!(
        "`{}`, {:e} s, pressure factor {}, feed {}",
        s.name, s.duration, s.pressure_factor, s.feed
    )
}

/// A new, empty directory beside `out` to build the branch in (one left by a branch
/// stopped while it was being made is cleared first).
fn staging_dir(out: &Path) -> anyhow::Result<PathBuf> {
    let name = out
        .file_name()
        .with_context(|| format!("{}: expected a directory name", out.display()))?;
    let staging = out.with_file_name(format!(".{}.branching", name.to_string_lossy()));
    if staging.exists() {
        std::fs::remove_dir_all(&staging)
            .with_context(|| format!("clearing {}", staging.display()))?;
    }
    std::fs::create_dir_all(staging.join("snapshots"))
        .with_context(|| format!("creating {}", staging.display()))?;
    Ok(staging)
}

/// Copies the parent's outputs up to the checkpoint whose run state is `st` into `to`:
/// the CSV files cut at the checkpoint's lengths, and the snapshots it lists with the
/// membrane's (`existence.csv` is written from the state).
fn copy_outputs(dir: &Path, to: &Path, st: &super::RunState) -> anyhow::Result<()> {
    for (name, len) in [
        ("timeseries.csv", st.timeseries_len),
        ("particles.csv", st.particles_len),
    ] {
        let from = dir.join(name);
        super::holds_checkpoint_rows(&from, len)?;
        let src =
            std::fs::File::open(&from).with_context(|| format!("reading {}", from.display()))?;
        let mut dst = std::fs::File::create(to.join(name))?;
        std::io::copy(&mut std::io::Read::take(src, len), &mut dst)?;
        dst.flush()?;
        dst.sync_all()?;
    }
    // A snapshot the parent no longer has (removed to save space) is not copied, and the
    // branch's collections leave it out, as the parent's do.
    let snapshots = st.field_snapshots.iter().chain(&st.particle_snapshots);
    let membrane = "snapshots/membrane.vti".to_string();
    let mut missing = Vec::new();
    for name in snapshots.map(|(_, n)| n).chain([&membrane]) {
        let from = dir.join(name);
        if !crate::output::is_present(&from)? {
            // The membrane's file is written again as the branch starts.
            if *name != membrane {
                missing.push(name.as_str());
            }
            continue;
        }
        std::fs::copy(&from, to.join(name))
            .with_context(|| format!("copying {}", from.display()))?;
    }
    if !missing.is_empty() {
        eprintln!(
            "note: {} of the parent's snapshots are not in {} and are not copied: {}",
            missing.len(),
            dir.display(),
            missing.join(", ")
        );
    }
    Ok(())
}
