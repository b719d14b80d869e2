//! A branch: a new run that starts from another run's checkpoint with some scenario keys
//! changed, e.g. the same fouled membrane backwashed at another pressure, under other
//! contact laws, or with another seed's noise and feed from there on. The state (fluid,
//! particles with their contact springs, the feed, the counters and the diagnostics'
//! accumulators) is the checkpoint's, and the outputs up to it are copied, so the new
//! directory reads as one run: its rows up to the checkpoint are the parent's, the rows
//! after it the branch's. A branch that changes nothing repeats the parent's own
//! continuation bit for bit. The parent's directory is only read.

use std::path::Path;
use std::time::Instant;

use anyhow::{bail, Context};

use super::checkpoint::Checkpoint;
use super::{
    describe, drive, ending_at, note_no_existence_after, steps_of, with_existence_times,
    write_checkpoint, write_collections, Summary, Writers,
};
use crate::config::setup::Setup;
use crate::config::{parse_named_scenario, ConfigError, Scenario, Stage};
use crate::model::Model;
use crate::output::provenance;

/// The keys the checkpoint's state is built on, which a branch keeps, and why.
const KEPT: [(&str, &str); 12] = [
    ("domain", "the box the fluid's state fills"),
    (
        "numerics.cells_per_diameter",
        "the grid the fluid's state lies on",
    ),
    (
        "numerics.dt",
        "the step the stages and intervals are counted in",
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

/// Starts the run `out` from the checkpoint of the run in `dir` with `sets` applied to its
/// scenario, then as `resume`: `until` lengthens the last stage, `existence_times` adds
/// profiles whose windows open after the checkpoint.
pub fn branch(
    dir: &Path,
    out: &Path,
    sets: &[String],
    until: Option<f64>,
    existence_times: &[f64],
) -> anyhow::Result<Summary> {
    let Some(c) = Checkpoint::read(dir)? else {
        bail!(
            "{} holds no checkpoint: a branch starts from a run's checkpoint (written every output.checkpoint_every and at the run's end)",
            dir.display()
        );
    };
    if out.exists()
        && std::fs::read_dir(out)
            .with_context(|| format!("reading {}", out.display()))?
            .next()
            .is_some()
    {
        return Err(ConfigError::Argument {
            what: "the branch's output directory".into(),
            value: out.display().to_string(),
            expected: "a new or empty directory (it holds files: a branch writes a new run)".into(),
        }
        .into());
    }
    // Every check comes before anything is written.
    let source = format!("in {}'s checkpoint", dir.display());
    let parent = parse_named_scenario(&source, &c.scenario, &[])?;
    let mut s = parse_named_scenario(&source, &c.scenario, sets)?;
    s.output.dir = out.display().to_string();
    kept_as_in_the_parent(&parent, &s, &c)?;
    // Whether the laws may differ from the parent's (a longer last stage alone is not a
    // change: the branch then repeats `resume --until`).
    let changed = {
        let mut p = parent.clone();
        p.output.dir.clone_from(&s.output.dir);
        p != s
    };
    let mut s = ending_at(s, until, c.time)?;
    let added = with_existence_times(&mut s, existence_times, Some(c.time))?;
    note_no_existence_after(&s, c.time);
    s.check_memory()?;

    // The branch is made in a staging directory beside `out` and renamed to it once it
    // holds its own checkpoint: a branch stopped before then leaves no `out` that a
    // `resume` would start again from t = 0 under the branch's scenario.
    let staging = staging_dir(out)?;
    copy_outputs(dir, &staging, &c)?;
    let with = if sets.is_empty() {
        String::new()
    } else {
        format!(" with --set {}", sets.join(" --set "))
    };
    let how = format!(
        "branched from {} at t = {:.4} µs{with}",
        dir.display(),
        c.time * 1e6
    );
    let (stamps, note) = provenance::on_continue(
        provenance::stamps_of_run(dir),
        c.time,
        provenance::BUILD,
        &how,
    );
    if let (Some(note), false) = (note, changed) {
        eprintln!("note: {note}");
    }
    std::fs::write(
        staging.join("scenario.toml"),
        provenance::stamped(&stamps, &s.to_toml()),
    )?;

    let setup = Setup::new(s);
    let particles = c
        .particles
        .as_ref()
        .map_or_else(Vec::new, |p| p.particles.clone());
    let mut model = Model::with_particles(setup, particles);
    model.fluid.restore(c.fluid);
    if let (Some(coupling), Some(p)) = (model.coupling.as_mut(), c.particles) {
        coupling.system.restore(p);
        if changed {
            // The forces kept are the parent's laws': evaluate them afresh.
            coupling.system.forget_forces();
        }
        coupling.passed = c.passed;
        coupling.washed_away = c.washed_away;
    }
    model.time = c.time;
    model.steps = c.steps;
    let mut state = c.run;
    for &t in &added {
        state.existence.add_time(t, model.fluid.grid.nx);
    }
    describe(&model);
    eprintln!(
        "branching {} from {} at t = {:.4} µs (step {}){with}",
        out.display(),
        dir.display(),
        c.time * 1e6,
        c.steps
    );
    let appending = |dir: &Path| -> anyhow::Result<Writers> {
        let open = |name: &str| -> anyhow::Result<csv::Writer<std::fs::File>> {
            let f = std::fs::OpenOptions::new()
                .append(true)
                .open(dir.join(name))?;
            Ok(csv::WriterBuilder::new().from_writer(f))
        };
        Ok(Writers {
            timeseries: open("timeseries.csv")?,
            particles: open("particles.csv")?,
        })
    };
    // The branch's own first checkpoint: its scenario, the state as restored.
    let mut writers = appending(&staging)?;
    write_checkpoint(&model, &mut state, &mut writers, Instant::now(), &staging)?;
    drop(writers);
    write_collections(&state, &staging)?;
    let (h, dt) = (model.fluid.grid.h, model.setup.scenario.numerics.dt);
    state
        .existence
        .write_csv(&staging.join("existence.csv"), h, c.time + 0.5 * dt)?;
    if out.exists() {
        // Checked empty above; rename does not replace a directory on every system.
        std::fs::remove_dir(out).with_context(|| format!("removing {}", out.display()))?;
    }
    std::fs::rename(&staging, out)
        .with_context(|| format!("renaming {} to {}", staging.display(), out.display()))?;
    let writers = appending(out)?;
    drive(model, state, writers, out)
}

/// Refuses a change to a key the checkpoint's state is built on, or to a stage the run
/// has begun or finished beyond what it has done.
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
    let (was, is) = (&parent.stage[k], &s.stage[k]);
    let dt = s.numerics.dt;
    if was.name != is.name {
        return Err(ConfigError::Value {
            key: format!("stage[{k}].name"),
            value: is.name.clone(),
            expected: format!(
                "`{}`, the parent run's: the checkpoint at {:.4} µs is in that stage",
                was.name,
                c.time * 1e6
            ),
        });
    }
    if steps_of(is.duration, dt) < c.run.stage_step {
        return Err(ConfigError::Value {
            key: format!("stage[{k}].duration"),
            value: format!("{:e}", is.duration),
            expected: format!(
                "at least {:e} s: the checkpoint at {:.4} µs is that far into the stage",
                c.run.stage_step as f64 * dt,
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
fn staging_dir(out: &Path) -> anyhow::Result<std::path::PathBuf> {
    let name = out
        .file_name()
        .with_context(|| format!("{}: expected a directory name", out.display()))?;
    let staging = out.with_file_name(format!(".{}.branching", name.to_string_lossy()));
    if staging.exists() {
        std::fs::remove_dir_all(&staging)
            .with_context(|| format!("clearing {}", staging.display()))?;
    }
    Ok(staging)
}

/// Copies the parent's outputs up to the checkpoint into `out`: the CSV files cut at the
/// checkpoint's lengths, and the snapshots the checkpoint lists with the membrane's.
fn copy_outputs(dir: &Path, out: &Path, c: &Checkpoint) -> anyhow::Result<()> {
    std::fs::create_dir_all(out.join("snapshots"))
        .with_context(|| format!("creating output directory {}", out.display()))?;
    for (name, len) in [
        ("timeseries.csv", c.run.timeseries_len),
        ("particles.csv", c.run.particles_len),
    ] {
        let from = dir.join(name);
        let bytes = std::fs::read(&from).with_context(|| format!("reading {}", from.display()))?;
        let Some(head) = bytes.get(..len as usize) else {
            bail!(
                "{} is {} bytes, shorter than the {len} its checkpoint counts: it was cut or rewritten after the checkpoint",
                from.display(),
                bytes.len()
            );
        };
        std::fs::write(out.join(name), head)?;
    }
    let snapshots = c
        .run
        .field_snapshots
        .iter()
        .chain(&c.run.particle_snapshots);
    let membrane = "snapshots/membrane.vti".to_string();
    for name in snapshots.map(|(_, n)| n).chain([&membrane]) {
        let from = dir.join(name);
        if name == &membrane && !from.exists() {
            continue;
        }
        std::fs::copy(&from, out.join(name)).with_context(|| {
            format!(
                "copying {} (a snapshot the checkpoint lists)",
                from.display()
            )
        })?;
    }
    Ok(())
}
