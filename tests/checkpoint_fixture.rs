//! Checkpoints written by earlier builds (DESIGN.md §6 `checkpoint`). A checkpoint is
//! postcard, read by position: a field added, removed, reordered or retyped, or an enum's
//! variants reordered, without bumping `checkpoint::FORMAT` misreads every older
//! checkpoint, and a test that writes and reads with one build cannot see it. So each
//! format keeps its checkpoints, `tests/fixtures/checkpoint-format-N-CASE`, one per run of
//! `tests/fixtures/checkpoint-CASE.toml`, each at the end of that run's first stage, with
//! `checkpoint.json`: what the writing build read in it, every field by name (long number
//! arrays abridged to their length, ends and sum). Every later build must read the same
//! by name, encode it back to the file's bytes and resume it to the end — or, once the
//! format is bumped, refuse it by number.
//!
//! After a layout change: bump `FORMAT`, then write the new format's fixtures with
//! `cargo test --release --test checkpoint_fixture -- --ignored` and commit them beside
//! the old ones. Format 3's were written by a later build of the same layout: the build
//! that introduced it (5ccdcda) writes checkpoints of these runs that this one reads and
//! encodes back to their bytes.

use std::path::{Path, PathBuf};
use std::process::Output;

use foulsim::simulation::checkpoint::{self, Checkpoint};
use serde_json::Value;

mod common;

/// The runs kept: a fed suspension with a backwash to come (particles in contact, the
/// feed, the noise, snapshots, an output interval part done), and a run without
/// particles (no particle state, the steady detector's history, J0 from its first stage).
const CASES: [&str; 2] = ["suspension", "clean"];

/// The files a resume needs besides the checkpoint: the outputs cut at its lengths.
const OUTPUTS: [&str; 3] = ["timeseries.csv", "particles.csv", "scenario.toml"];

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

fn fixture_dir(format: u32, case: &str) -> PathBuf {
    fixtures().join(format!("checkpoint-format-{format}-{case}"))
}

/// Number arrays longer than this are kept as their length, ends and sum.
const WHOLE_ARRAY: usize = 12;

/// The checkpoint by name, as JSON: a swap of two fields of one type, or of two enum
/// variants, encodes to the same bytes but reads here under other names.
fn by_name(c: &Checkpoint) -> Value {
    abridged(serde_json::to_value(c).unwrap())
}

fn abridged(v: Value) -> Value {
    match v {
        Value::Array(a) if a.len() > WHOLE_ARRAY && a.iter().all(Value::is_number) => {
            let x: Vec<f64> = a.iter().map(|v| v.as_f64().unwrap()).collect();
            serde_json::json!({
                "len": x.len(),
                "first": x[..4],
                "last": x[x.len() - 4..],
                "sum": x.iter().sum::<f64>(),
            })
        }
        Value::Array(a) => Value::Array(a.into_iter().map(abridged).collect()),
        Value::Object(o) => Value::Object(o.into_iter().map(|(k, v)| (k, abridged(v))).collect()),
        v => v,
    }
}

/// The paths at which `a` and `b` differ.
fn differences(a: &Value, b: &Value, at: &str, found: &mut Vec<String>) {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for k in x.keys().chain(y.keys().filter(|k| !x.contains_key(*k))) {
                let (p, q) = (x.get(k), y.get(k));
                match (p, q) {
                    (Some(p), Some(q)) => differences(p, q, &format!("{at}.{k}"), found),
                    _ => found.push(format!("{at}.{k}: {p:?} / {q:?}")),
                }
            }
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            for (i, (p, q)) in x.iter().zip(y).enumerate() {
                differences(p, q, &format!("{at}[{i}]"), found);
            }
        }
        _ if a != b => found.push(format!("{at}: {a} / {b}")),
        _ => {}
    }
}

fn read(case: &str) -> (PathBuf, Checkpoint) {
    let dir = fixture_dir(checkpoint::FORMAT, case);
    let c = Checkpoint::read(&dir)
        .unwrap_or_else(|e| panic!("{e:#}: did the layout change without a new FORMAT?"))
        .unwrap_or_else(|| panic!("{} holds no checkpoint", dir.display()));
    (dir, c)
}

/// The formats that have fixtures.
fn formats() -> Vec<u32> {
    let mut found: Vec<u32> = std::fs::read_dir(fixtures())
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().into_string().ok()?;
            let rest = name.strip_prefix("checkpoint-format-")?;
            rest.split('-').next()?.parse().ok()
        })
        .collect();
    found.sort_unstable();
    found.dedup();
    found
}

#[test]
fn this_format_has_its_fixtures() {
    for case in CASES {
        let dir = fixture_dir(checkpoint::FORMAT, case);
        assert!(
            dir.join(checkpoint::FILE).exists(),
            "checkpoint::FORMAT is {} but {} holds no checkpoint: write it with \
             `cargo test --release --test checkpoint_fixture -- --ignored`",
            checkpoint::FORMAT,
            dir.display()
        );
    }
}

/// This build reads its format's fixtures as the build that wrote them did, field by
/// field, and every byte is accounted for (encoding what it read gives the file back).
#[test]
fn this_formats_fixtures_read_back_exactly() {
    for case in CASES {
        let (dir, c) = read(case);
        let bytes = std::fs::read(dir.join(checkpoint::FILE)).unwrap();
        assert!(
            c.to_bytes().unwrap() == bytes,
            "{case}: the fixture decodes, but not to what it holds: the layout changed \
             without a new checkpoint::FORMAT"
        );
        let kept: Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("checkpoint.json")).unwrap())
                .unwrap();
        let mut found = Vec::new();
        differences(&by_name(&c), &kept, "", &mut found);
        // The first difference of each field (not of each particle, cell, …), and how many.
        let mut fields: Vec<&String> = Vec::new();
        let field = |d: &String| d.split(':').next().unwrap().replace(char::is_numeric, "");
        for d in &found {
            if !fields.iter().any(|f| field(f) == field(d)) {
                fields.push(d);
            }
        }
        assert!(
            found.is_empty(),
            "{case}: read now / read by the writing build ({} differences):\n{}\nthe layout \
             changed without a new checkpoint::FORMAT (or a field was renamed)",
            found.len(),
            fields
                .iter()
                .map(|d| d.as_str())
                .collect::<Vec<_>>()
                .join("\n")
        );
    }
}

/// The fixtures hold the state they were made to hold, so that the checks above read
/// every part of a checkpoint.
#[test]
fn the_fixtures_fill_the_checkpoint() {
    let (_, c) = read("suspension");
    let p = c.particles.as_ref().expect("particles");
    assert!(p.contacts() > 0 && c.run.feed.born > 0 && c.fluid.noise_draws > 0);
    // (An output interval closes with its stage, so flux_sum and flux_count are 0 at a
    // stage's end.)
    assert!(c.run.j0.is_some() && c.run.mean_velocity.is_some());
    assert!(!c.run.field_snapshots.is_empty() && !c.run.particle_snapshots.is_empty());
    // The filtration's 1250 steps done, the backwash to come.
    assert_eq!((c.run.stage, c.run.stage_step), (0, 1250));
    let (_, c) = read("clean");
    assert!(c.particles.is_none() && c.run.feed.born == 0);
    let j0 = c.run.j0.as_ref().expect("J0 from the first stage");
    assert_eq!(j0.source, foulsim::simulation::J0_FROM_FIRST_STAGE);
    let steady = &by_name(&c)["run"]["steady"]["history"];
    assert!(steady.as_array().is_some_and(|h| !h.is_empty()), "{steady}");
    assert!(!c.run.field_snapshots.is_empty());
    assert_eq!((c.run.stage, c.run.stage_step), (0, 250));
}

/// A copy of this format's fixture in a scratch directory named by `tag` (without
/// `snapshots/`, which a resume makes again), changed by `change`, and `foulsim resume`
/// on it.
fn resumed_copy(case: &str, tag: &str, change: impl FnOnce(&Path)) -> (common::ScratchDir, Output) {
    let from = fixture_dir(checkpoint::FORMAT, case);
    let dir = common::fresh_dir(&format!("checkpoint-{case}-{tag}"));
    std::fs::create_dir_all(&*dir).unwrap();
    for name in OUTPUTS.iter().chain([&checkpoint::FILE]) {
        std::fs::copy(from.join(name), dir.join(name)).unwrap();
    }
    change(&dir);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_foulsim"))
        .arg("resume")
        .arg(&*dir)
        .output()
        .unwrap();
    (dir, out)
}

/// Each fixture resumes and runs its second stage to the end, keeping the rows before
/// the checkpoint as they were.
#[test]
fn this_formats_fixtures_resume_to_their_end() {
    // The second stage's name, and the run's steps at dt = 0.4 ns: 0.5 µs of filtration
    // and 0.02 µs of backwash; 0.1 µs clean and 0.02 µs at twice the pressure.
    for (case, second, steps) in [("suspension", "backwash", 1300), ("clean", "twice", 300)] {
        let from = fixture_dir(checkpoint::FORMAT, case);
        let (dir, out) = resumed_copy(case, "resumed", |_| {});
        assert!(
            out.status.success(),
            "{case}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let before = std::fs::read_to_string(from.join("timeseries.csv")).unwrap();
        let after = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
        assert!(
            after.starts_with(&before),
            "{case}: the rows up to the checkpoint changed"
        );
        assert!(after.lines().count() > before.lines().count(), "{case}");
        let summary: Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap())
                .unwrap();
        let stages = summary["stages"].as_array().unwrap();
        assert_eq!(stages.len(), 2, "{case}");
        assert_eq!(stages[1]["name"], second, "{case}");
        assert_eq!(summary["steps"], steps, "{case}");
        assert!(dir.join("snapshots/membrane.vti").exists(), "{case}");
        collections_name_only_files_there(&dir);
    }
}

/// Every file the run's ParaView collections name is there, and `run.pvd` names at
/// least one.
fn collections_name_only_files_there(dir: &Path) {
    for pvd in ["run.pvd", "fields.pvd", "particles.pvd"] {
        let Ok(text) = std::fs::read_to_string(dir.join(pvd)) else {
            assert_ne!(pvd, "run.pvd", "{} has no run.pvd", dir.display());
            continue;
        };
        let files: Vec<&str> = text
            .split("file=\"")
            .skip(1)
            .map(|rest| rest.split('"').next().unwrap())
            .collect();
        assert!(pvd != "run.pvd" || !files.is_empty(), "{text}");
        for f in files {
            assert!(dir.join(f).exists(), "{pvd} names {f}, which is not there");
        }
    }
}

/// A run copied without its snapshots (the fixture lists two it does not hold) resumes,
/// and a branch of it runs, each with collections that name only the files they hold;
/// so does a finished run resumed after its last field snapshot was removed.
#[test]
fn a_run_without_its_snapshots_resumes_and_branches() {
    let (dir, out) = resumed_copy("suspension", "no-snapshots", |_| {});
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    collections_name_only_files_there(&dir);
    // The run is finished now, with one snapshot at its end: with its field file removed,
    // a resume (which steps no further) rewrites the collections, keeping the particles'.
    let ended = "snapshots/fields_000002.vti";
    std::fs::remove_file(dir.join(ended)).unwrap();
    common::foulsim_succeeds(&["resume".as_ref(), dir.as_os_str()]);
    collections_name_only_files_there(&dir);
    let run = std::fs::read_to_string(dir.join("run.pvd")).unwrap();
    assert!(
        run.contains("snapshots/particles_000002.vtp") && !run.contains(ended),
        "{run}"
    );
    let branch = common::fresh_dir("checkpoint-suspension-branch");
    let made = common::foulsim_succeeds(&[
        "branch".as_ref(),
        dir.as_os_str(),
        branch.as_os_str(),
        "--until".as_ref(),
        "0.54e-6".as_ref(),
    ]);
    collections_name_only_files_there(&branch);
    // The snapshots left behind are named, not skipped without a word.
    let said = String::from_utf8_lossy(&made.stderr);
    assert!(
        said.contains("are not copied") && said.contains(ended),
        "{said}"
    );
}

/// An output shorter than at the checkpoint (cut, or another run's) is refused by name
/// before the resume touches anything: padding it would put zero bytes in the rows.
#[test]
fn a_resume_refuses_an_output_shorter_than_at_its_checkpoint() {
    let (dir, out) = resumed_copy("suspension", "cut", |dir| {
        let path = dir.join("particles.csv");
        let text = std::fs::read(&path).unwrap();
        std::fs::write(&path, &text[..text.len() / 2]).unwrap();
    });
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("particles.csv is") && err.contains("shorter than the"),
        "{err}"
    );
    // timeseries.csv, checked and cut first in the order of the outputs, is whole too.
    let from = fixture_dir(checkpoint::FORMAT, "suspension");
    for name in ["scenario.toml", "timeseries.csv", checkpoint::FILE] {
        assert!(
            std::fs::read(dir.join(name)).unwrap() == std::fs::read(from.join(name)).unwrap(),
            "{name} was changed"
        );
    }
    assert!(!dir.join("snapshots").exists());
}

/// A fixture of an older format is refused by its number, not misread.
#[test]
fn older_formats_fixtures_are_refused_by_number() {
    for format in formats().into_iter().filter(|&f| f != checkpoint::FORMAT) {
        for case in CASES {
            let dir = fixture_dir(format, case);
            if !dir.exists() {
                continue;
            }
            let err = format!("{:#}", Checkpoint::read(&dir).unwrap_err());
            assert!(
                err.contains(&format!(
                    "has format {format}, this foulsim reads {}",
                    checkpoint::FORMAT
                )),
                "{err}"
            );
        }
    }
}

/// Writes this format's fixtures, once: it refuses to replace one (a fixture rewritten by
/// the build it tests would test nothing). Each is made in a scratch directory and moved
/// into place whole.
#[test]
#[ignore = "writes tests/fixtures/checkpoint-format-N-* for a new checkpoint::FORMAT"]
fn write_this_formats_fixtures() {
    for case in CASES {
        let to = fixture_dir(checkpoint::FORMAT, case);
        assert!(
            !to.exists(),
            "{} exists: each format's fixtures are written once; if the layout changed, \
             bump checkpoint::FORMAT",
            to.display()
        );
        let run = common::fresh_dir(&format!("checkpoint-{case}-run"));
        let scenario = fixtures().join(format!("checkpoint-{case}.toml"));
        common::foulsim_ok(&["run", scenario.to_str().unwrap()], &run);
        let first_stage = run.join(checkpoint::after_stage(0));
        let c = Checkpoint::read_file(&first_stage)
            .unwrap()
            .expect("the first stage's end checkpoint");
        let staging = fixtures().join(format!(".checkpoint-{case}.writing"));
        let _ = std::fs::remove_dir_all(&staging);
        std::fs::create_dir_all(&staging).unwrap();
        std::fs::copy(&first_stage, staging.join(checkpoint::FILE)).unwrap();
        // The outputs as they were at the checkpoint.
        for (name, len) in [
            ("timeseries.csv", c.run.timeseries_len),
            ("particles.csv", c.run.particles_len),
        ] {
            let text = std::fs::read(run.join(name)).unwrap();
            std::fs::write(staging.join(name), &text[..len as usize]).unwrap();
        }
        std::fs::copy(run.join("scenario.toml"), staging.join("scenario.toml")).unwrap();
        let json = serde_json::to_string_pretty(&by_name(&c)).unwrap();
        std::fs::write(staging.join("checkpoint.json"), json + "\n").unwrap();
        std::fs::rename(&staging, &to).unwrap();
    }
}
