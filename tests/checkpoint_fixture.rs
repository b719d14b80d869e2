//! Checkpoints written by earlier builds (DESIGN.md §6 `checkpoint`). A checkpoint is
//! postcard, read by position: a field added, removed or retyped without bumping
//! `checkpoint::FORMAT` misreads every older checkpoint, and a test that writes and reads
//! with the same build cannot see it. So each format keeps one checkpoint, written once by
//! the build that introduced it (`tests/fixtures/checkpoint-format-N`, the run of
//! `tests/fixtures/checkpoint-fixture.toml` at the end of its filtration), and every later
//! build must read it back exactly and resume it — or, once the format is bumped, refuse
//! it by number.
//!
//! After a layout change: bump `FORMAT`, then write the new format's fixture with
//! `cargo test --release --test checkpoint_fixture -- --ignored` and commit it beside the
//! old ones.

use std::path::{Path, PathBuf};
use std::process::Output;

use foulsim::simulation::checkpoint::{self, Checkpoint};
use serde_json::{json, Value};

mod common;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

fn fixture_dir(format: u32) -> PathBuf {
    fixtures().join(format!("checkpoint-format-{format}"))
}

/// The files a resume needs: the checkpoint and the outputs cut at its lengths.
const FILES: [&str; 3] = ["timeseries.csv", "particles.csv", "scenario.toml"];

/// What a checkpoint says of the run, beyond its bytes: the readings that a misread
/// layout would turn into other numbers.
fn facts(c: &Checkpoint) -> Value {
    let particles = c.particles.as_ref().expect("the fixture has particles");
    let first = &particles.particles[0];
    let scenario: toml::Value = toml::from_str(&c.scenario).expect("the scenario's TOML");
    let j0 = c.run.j0.as_ref().expect("the fixture has J0");
    json!({
        "format": c.format,
        "name": scenario["name"],
        "seed": scenario["seed"],
        "time": c.time,
        "steps": c.steps,
        "stage": c.run.stage,
        "stage_step": c.run.stage_step,
        "volume": c.run.volume,
        "passed": c.passed,
        "washed_away": c.washed_away,
        "particles": particles.particles.len(),
        "contacts": particles.contacts(),
        "first_particle": { "id": first.id, "radius": first.radius, "position": first.position },
        "j0": j0.j0,
        "j0_source": j0.source,
        "born": c.run.feed.born,
        "noise_draws": c.fluid.noise_draws,
        "cells": c.fluid.pressure.len(),
        "existence_times": c.run.existence.times,
        "timeseries_len": c.run.timeseries_len,
        "particles_len": c.run.particles_len,
    })
}

fn read_facts(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("facts.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// The formats that have a fixture.
fn formats() -> Vec<u32> {
    let mut found: Vec<u32> = std::fs::read_dir(fixtures())
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().into_string().ok()?;
            name.strip_prefix("checkpoint-format-")?.parse().ok()
        })
        .collect();
    found.sort_unstable();
    found
}

#[test]
fn this_format_has_a_fixture() {
    let dir = fixture_dir(checkpoint::FORMAT);
    assert!(
        dir.join(checkpoint::FILE).exists(),
        "checkpoint::FORMAT is {} but {} holds no checkpoint: write it with \
         `cargo test --release --test checkpoint_fixture -- --ignored`",
        checkpoint::FORMAT,
        dir.display()
    );
}

/// This build reads its format's fixture as the build that wrote it did: the same facts,
/// and every byte accounted for (encoding what it read gives the file back).
#[test]
fn this_formats_fixture_reads_back_exactly() {
    let dir = fixture_dir(checkpoint::FORMAT);
    let c = Checkpoint::read(&dir)
        .unwrap_or_else(|e| panic!("{e:#}: did the layout change without a new FORMAT?"))
        .expect("the fixture's checkpoint");
    let bytes = std::fs::read(dir.join(checkpoint::FILE)).unwrap();
    assert!(
        c.to_bytes().unwrap() == bytes,
        "the fixture decodes, but not to what it holds: the layout changed without a new \
         checkpoint::FORMAT"
    );
    assert_eq!(facts(&c), read_facts(&dir));
    // It is the state the fixture was made to hold, so that the checks above read all of
    // a checkpoint's parts: particles in contact, the feed, the noise, J0, and the
    // filtration's 1250 steps done with the backwash to come.
    let f = facts(&c);
    assert!(f["contacts"].as_u64().unwrap() > 0, "{f}");
    assert!(f["born"].as_u64().unwrap() > 0, "{f}");
    assert!(f["noise_draws"].as_u64().unwrap() > 0, "{f}");
    assert_eq!(
        (&f["stage"], &f["stage_step"]),
        (&json!(0), &json!(1250)),
        "{f}"
    );
}

/// A copy of this format's fixture to resume (without `snapshots/`, which a resume makes
/// again), and `foulsim resume` on it.
fn resumed_copy(tag: &str, change: impl FnOnce(&Path)) -> (common::ScratchDir, Output) {
    let from = fixture_dir(checkpoint::FORMAT);
    let dir = common::fresh_dir(tag);
    std::fs::create_dir_all(&*dir).unwrap();
    for name in FILES.iter().chain([&checkpoint::FILE]) {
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

/// The fixture resumes and runs its backwash to the end, keeping the rows before the
/// checkpoint as they were.
#[test]
fn this_formats_fixture_resumes_to_its_end() {
    let from = fixture_dir(checkpoint::FORMAT);
    let (dir, out) = resumed_copy("checkpoint-fixture", |_| {});
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let before = std::fs::read_to_string(from.join("timeseries.csv")).unwrap();
    let after = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    assert!(
        after.starts_with(&before),
        "the rows up to the checkpoint changed"
    );
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let stages = summary["stages"].as_array().unwrap();
    assert_eq!(stages.len(), 2);
    assert_eq!(stages[1]["name"], "backwash");
    // 0.5 µs of filtration and 0.02 µs of backwash at dt = 0.4 ns.
    assert_eq!(summary["steps"], 1300);
    assert!(after.lines().count() > before.lines().count());
    assert!(dir.join("snapshots/membrane.vti").exists());
}

/// An output shorter than at the checkpoint (cut, or another run's) is refused by name
/// before the resume touches anything: padding it would put zero bytes in the rows.
#[test]
fn a_resume_refuses_an_output_shorter_than_at_its_checkpoint() {
    let (dir, out) = resumed_copy("checkpoint-fixture-cut", |dir| {
        let path = dir.join("timeseries.csv");
        let text = std::fs::read(&path).unwrap();
        std::fs::write(&path, &text[..text.len() / 2]).unwrap();
    });
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("timeseries.csv is") && err.contains("shorter than the"),
        "{err}"
    );
    let from = fixture_dir(checkpoint::FORMAT);
    for name in ["scenario.toml", "particles.csv", checkpoint::FILE] {
        assert!(
            std::fs::read(dir.join(name)).unwrap() == std::fs::read(from.join(name)).unwrap(),
            "{name} was changed"
        );
    }
}

/// A fixture of an older format is refused by its number, not misread.
#[test]
fn older_formats_fixtures_are_refused_by_number() {
    for format in formats().into_iter().filter(|&f| f != checkpoint::FORMAT) {
        let err = format!("{:#}", Checkpoint::read(&fixture_dir(format)).unwrap_err());
        assert!(
            err.contains(&format!(
                "has format {format}, this foulsim reads {}",
                checkpoint::FORMAT
            )),
            "{err}"
        );
    }
}

/// Writes this format's fixture, once: it refuses to replace one (a fixture rewritten by
/// the build it tests would test nothing).
#[test]
#[ignore = "writes tests/fixtures/checkpoint-format-N for a new checkpoint::FORMAT"]
fn write_this_formats_fixture() {
    let to = fixture_dir(checkpoint::FORMAT);
    assert!(
        !to.exists(),
        "{} exists: each format's fixture is written once, by the build that introduced \
         the format; if the layout changed, bump checkpoint::FORMAT",
        to.display()
    );
    let run = common::fresh_dir("checkpoint-fixture-run");
    let scenario = fixtures().join("checkpoint-fixture.toml");
    common::foulsim_ok(&["run", scenario.to_str().unwrap()], &run);
    let c = Checkpoint::read_file(&run.join(checkpoint::after_stage(0)))
        .unwrap()
        .expect("the filtration's end checkpoint");
    std::fs::create_dir_all(&to).unwrap();
    std::fs::copy(
        run.join(checkpoint::after_stage(0)),
        to.join(checkpoint::FILE),
    )
    .unwrap();
    // The outputs as they were at the checkpoint.
    for (name, len) in [
        ("timeseries.csv", c.run.timeseries_len),
        ("particles.csv", c.run.particles_len),
    ] {
        let text = std::fs::read(run.join(name)).unwrap();
        std::fs::write(to.join(name), &text[..len as usize]).unwrap();
    }
    std::fs::copy(run.join("scenario.toml"), to.join("scenario.toml")).unwrap();
    let facts = serde_json::to_string_pretty(&facts(&c)).unwrap();
    std::fs::write(to.join("facts.json"), facts + "\n").unwrap();
}
