//! Resume (DESIGN.md §6 `checkpoint`): a run stopped by Ctrl-C or `kill -9` and resumed
//! writes the same `timeseries.csv`, bit for bit, as one that ran through — with
//! particles, the feed and thermal fluctuations on, so every piece of state counts.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

mod common;

/// A small membrane (one pore, 48 × 16 × 16 cells at d/4) fed a 20 % suspension with the
/// noise on, then a backwash: 540 steps, rows every 20, checkpoints every 40 steps.
const SCENARIO: &str = r#"
name = "resume-check"
seed = 3
[domain]
length = [1.2e-6, 0.4e-6, 0.4e-6]
[numerics]
cells_per_diameter = 4
[particles]
concentration = 0.2
[membrane]
pores = [1, 1]
center_x = 0.6e-6
[[stage]]
name = "filtration"
duration = 0.2e-6
pressure_factor = 1.0
feed = true
[[stage]]
name = "backwash"
duration = 0.016e-6
pressure_factor = -8.0
feed = false
[output]
every = 8e-9
snapshot_every = 0.032e-6
existence_times = [0.03e-6, 0.1e-6, 0.21e-6]
existence_window = 0.01e-6
checkpoint_every = 0.016e-6
"#;

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_foulsim"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits until `dir` holds a checkpoint and the time series has grown past it.
fn wait_for_checkpoint(dir: &Path, child: &mut Child) {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before it could be stopped");
        }
        let rows =
            std::fs::read_to_string(dir.join("timeseries.csv")).map_or(0, |t| t.lines().count());
        if dir.join("checkpoint").exists() && rows > 6 {
            return;
        }
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "no checkpoint after 300 s"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn timeseries(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("timeseries.csv")).unwrap()
}

/// `foulsim report DIR`, then the `summary.json` it wrote.
fn report(dir: &Path) -> serde_json::Value {
    let r = Command::new(env!("CARGO_BIN_EXE_foulsim"))
        .arg("report")
        .arg(dir)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn stopped_and_resumed_runs_repeat_the_uninterrupted_one() {
    let scenario = common::fresh_dir("resume-scenario");
    std::fs::create_dir_all(&scenario).unwrap();
    let file = scenario.join("resume.toml");
    std::fs::write(&file, SCENARIO).unwrap();
    let file = file.to_str().unwrap();

    let whole = common::fresh_dir("resume-whole");
    common::foulsim_ok(&["run", file], &whole);
    let reference = timeseries(&whole);
    assert_eq!(reference.lines().count(), 1 + 27, "{reference}");
    // The feed and the noise did something.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(whole.join("summary.json")).unwrap())
            .unwrap();
    assert!(summary["born"].as_u64().unwrap() > 0, "{summary}");

    // kill -9 after a checkpoint: resume cuts the rows written after it and redoes them.
    let killed = common::fresh_dir("resume-kill");
    let out = killed.to_str().unwrap();
    let mut child = spawn(&["--threads", "2", "run", file, "--out", out]);
    wait_for_checkpoint(&killed, &mut child);
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert!(
        !killed.join("summary.json").exists(),
        "the run finished before the kill"
    );
    let stopped_at = timeseries(&killed).lines().count();
    assert!(stopped_at < reference.lines().count());
    // The stopped run's existence.csv holds the profiles finished by its last checkpoint
    // (at least the one at 32 ns, which holds the 30 ns window: the kill comes after the
    // row at 48 ns), none later.
    let last_row = timeseries(&killed)
        .lines()
        .last()
        .and_then(|l| l.split(',').next()?.parse::<f64>().ok())
        .unwrap();
    let existence = std::fs::read_to_string(killed.join("existence.csv")).unwrap();
    let header = existence.lines().next().unwrap();
    assert!(header.starts_with("x,t=3e-8"), "{header}");
    for column in header.split(',').skip(1) {
        let t: f64 = column.trim_start_matches("t=").parse().unwrap();
        assert!(
            t <= last_row,
            "existence at {t} s before the run reached it"
        );
    }
    // `foulsim report` on the stopped run takes J0, the steps and the wall time from the
    // checkpoint, and leaves the resume undisturbed.
    let partial = report(&killed);
    assert_eq!(partial["j0"], summary["j0"], "{partial}");
    let steps = partial["steps"].as_u64().unwrap();
    assert!(
        steps > 0 && steps < summary["steps"].as_u64().unwrap(),
        "{partial}"
    );
    assert!(partial["wall_seconds"].as_f64().unwrap() > 0.0, "{partial}");
    // A summary.json from an earlier point of the run (as a `report` before a resume
    // leaves it) gives way to the checkpoint that is further on.
    let mut older = partial.clone();
    older["steps"] = serde_json::json!(steps - 1);
    older["wall_seconds"] = serde_json::json!(0.5);
    std::fs::write(killed.join("summary.json"), older.to_string()).unwrap();
    let again = report(&killed);
    assert_eq!(again["steps"], partial["steps"], "{again}");
    assert_eq!(again["wall_seconds"], partial["wall_seconds"], "{again}");
    let r = Command::new(env!("CARGO_BIN_EXE_foulsim"))
        .args(["--threads", "1", "resume", out])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(timeseries(&killed), reference, "after kill -9 and resume");

    // Ctrl-C: the run checkpoints where it is, exits with 130, and resumes.
    let interrupted = common::fresh_dir("resume-int");
    let out = interrupted.to_str().unwrap();
    let mut child = spawn(&["run", file, "--out", out]);
    wait_for_checkpoint(&interrupted, &mut child);
    let pid = child.id().to_string();
    assert!(Command::new("kill")
        .args(["-INT", &pid])
        .status()
        .unwrap()
        .success());
    let status = child.wait().unwrap();
    if !interrupted.join("summary.json").exists() {
        assert_eq!(status.code(), Some(130), "exit status after Ctrl-C");
        let r = Command::new(env!("CARGO_BIN_EXE_foulsim"))
            .args(["resume", out])
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
    assert_eq!(
        timeseries(&interrupted),
        reference,
        "after Ctrl-C and resume"
    );
    for name in ["existence.csv", "particles.csv"] {
        assert_eq!(
            std::fs::read(interrupted.join(name)).unwrap(),
            std::fs::read(whole.join(name)).unwrap(),
            "{name}"
        );
    }
}

#[test]
fn resume_without_a_checkpoint_starts_again() {
    let dir = common::fresh_dir("resume-none");
    std::fs::create_dir_all(&dir).unwrap();
    let scenario =
        foulsim::config::load_scenario("demo", &["stage.0.duration=8e-9".into()]).unwrap();
    std::fs::write(dir.join("scenario.toml"), scenario.to_toml()).unwrap();
    let r = Command::new(env!("CARGO_BIN_EXE_foulsim"))
        .args(["resume", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(String::from_utf8_lossy(&r.stderr).contains("no checkpoint"));
    assert_eq!(timeseries(&dir).lines().count(), 2);
}

/// `resume --until`: a finished run goes on from the checkpoint at its end (here 13 rows,
/// off the checkpoint schedule) and writes what a run started with the longer stage
/// writes, bit for bit; a time before its end is refused, naming the option.
#[test]
fn a_finished_run_carried_on_with_until_repeats_the_longer_run() {
    let (head, rest) = SCENARIO
        .split_once("[[stage]]\nname = \"backwash\"")
        .unwrap();
    let one_stage = |duration: &str| {
        let output = &rest[rest.find("[output]").unwrap()..];
        format!("{head}{output}").replace("duration = 0.2e-6", &format!("duration = {duration}"))
    };
    let scenarios = common::fresh_dir("until-scenario");
    std::fs::create_dir_all(&scenarios).unwrap();
    let [short, long] = ["0.104e-6", "0.16e-6"].map(|d| {
        let file = scenarios.join(format!("until-{d}.toml"));
        std::fs::write(&file, one_stage(d)).unwrap();
        file.to_str().unwrap().to_string()
    });
    let whole = common::fresh_dir("until-whole");
    common::foulsim_ok(&["run", &long], &whole);
    let carried = common::fresh_dir("until-carried");
    common::foulsim_ok(&["run", &short], &carried);
    assert_eq!(timeseries(&carried).lines().count(), 1 + 13);
    let resume = |until: &str| {
        Command::new(env!("CARGO_BIN_EXE_foulsim"))
            .args(["resume", carried.to_str().unwrap(), "--until", until])
            .output()
            .unwrap()
    };
    let early = resume("0.05e-6");
    assert!(!early.status.success());
    let why = String::from_utf8_lossy(&early.stderr);
    assert!(
        why.contains("--until 5e-8") && why.contains("checkpoint at 0.1040 µs"),
        "{why}"
    );
    let r = resume("0.16e-6");
    let log = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{log}");
    assert!(log.contains("at t = 0.1040 µs"), "not from the end: {log}");
    // None of its existence times (0.03, 0.1, 0.21 µs) falls in the added time: said, with
    // the option that adds one.
    assert!(
        log.contains(
            "no existence profile falls between the checkpoint at 0.1040 µs and the end at 0.1600 µs"
        ) && log.contains("--existence-times 1.6e-7"),
        "{log}"
    );
    for name in ["timeseries.csv", "particles.csv", "existence.csv"] {
        assert_eq!(
            std::fs::read(carried.join(name)).unwrap(),
            std::fs::read(whole.join(name)).unwrap(),
            "{name}"
        );
    }
    // The run's scenario.toml says how long it now is (for `report` and a later resume).
    let toml = std::fs::read_to_string(carried.join("scenario.toml")).unwrap();
    let scenario = foulsim::config::parse_scenario(&toml, &[]).unwrap();
    assert!(
        (scenario.stage[0].duration - 0.16e-6).abs() < 1e-15,
        "{toml}"
    );
    // It names the build that started the run and the one that resumed it, as
    // summary.json's `made_by` does; one build, so no note of a change of build.
    let build = foulsim::output::provenance::BUILD;
    let made = [
        format!("started by {build}"),
        format!("resumed at t = 0.1040 µs by {build}"),
    ];
    assert_eq!(foulsim::output::provenance::stamps(&toml), made, "{toml}");
    assert_eq!(report(&carried)["made_by"], serde_json::json!(made));
    assert!(!log.contains("written by"), "{log}");
    // A checkpoint written by another build is noted, and the resume stamped after it.
    let other = "resumed at t = 0.1040 µs by foulsim 0.0.1 (elsewhere)";
    let body: String = toml.lines().skip(2).map(|l| format!("{l}\n")).collect();
    let restamped = foulsim::output::provenance::stamped(&[made[0].clone(), other.into()], &body);
    std::fs::write(carried.join("scenario.toml"), restamped).unwrap();
    let r = resume("0.17e-6");
    let log = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{log}");
    assert!(
        log.contains("written by foulsim 0.0.1 (elsewhere)"),
        "{log}"
    );
    let toml = std::fs::read_to_string(carried.join("scenario.toml")).unwrap();
    let stamps = foulsim::output::provenance::stamps(&toml);
    assert_eq!(stamps.len(), 3, "{toml}");
    assert!(stamps[2].starts_with("resumed at t = 0.1600 µs"), "{toml}");
}

/// `resume --existence-times`: a profile added on resume is the one a run started with
/// that time records, bit for bit; a time whose window began before the checkpoint is
/// refused, naming the option, the value and the checkpoint, before any work.
#[test]
fn existence_times_added_on_resume_repeat_a_run_started_with_them() {
    let (head, rest) = SCENARIO
        .split_once("[[stage]]\nname = \"backwash\"")
        .unwrap();
    let output = &rest[rest.find("[output]").unwrap()..];
    let scenarios = common::fresh_dir("existence-scenario");
    std::fs::create_dir_all(&scenarios).unwrap();
    let file = |name: &str, duration: &str, times: &str| {
        let text = format!("{head}{output}")
            .replace("duration = 0.2e-6", &format!("duration = {duration}"))
            .replace(
                "existence_times = [0.03e-6, 0.1e-6, 0.21e-6]",
                &format!("existence_times = {times}"),
            );
        let path = scenarios.join(name);
        std::fs::write(&path, text).unwrap();
        path.to_str().unwrap().to_string()
    };
    let short = file("short.toml", "0.104e-6", "[0.03e-6]");
    let long = file(
        "long.toml",
        "0.16e-6",
        "[0.03e-6, 0.1143e-6, 0.12e-6, 0.15e-6]",
    );
    let whole = common::fresh_dir("existence-whole");
    common::foulsim_ok(&["run", &long], &whole);
    let carried = common::fresh_dir("existence-carried");
    common::foulsim_ok(&["run", &short], &carried);
    let resume = |times: &str| {
        Command::new(env!("CARGO_BIN_EXE_foulsim"))
            .args(["resume", carried.to_str().unwrap(), "--until", "0.16e-6"])
            .args(["--existence-times", times])
            .output()
            .unwrap()
    };
    // The checkpoint is at the end, 0.104 µs (step 260 of dt = 0.4 ns): a window of
    // 0.01 µs takes the steps after t − 0.01 µs + dt/2, so it must end half a step before
    // 0.114 µs or later; the message names the step 0.114 µs, whose window is the 25
    // steps after the checkpoint. 0.11375 µs would hold the checkpoint's step. A time
    // past the run's end is refused too.
    for (times, value, why_not) in [
        (
            "0.15e-6,0.11375e-6",
            "1.1375e-7",
            "checkpoint at 0.1040 µs, so at 0.1140 µs or later",
        ),
        ("0.2e-6", "2e-7", "by the run's end at 0.1600 µs"),
    ] {
        let refused = resume(times);
        assert!(!refused.status.success());
        let why = String::from_utf8_lossy(&refused.stderr);
        assert!(
            why.contains(&format!("--existence-times {value}")) && why.contains(why_not),
            "{why}"
        );
        assert!(!why.contains("resuming"), "work began: {why}");
    }
    let r = resume("0.15e-6,0.12e-6,0.03e-6,0.1143e-6");
    let log = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{log}");
    assert!(!log.contains("no existence profile"), "{log}");
    for name in ["timeseries.csv", "existence.csv"] {
        assert_eq!(
            std::fs::read_to_string(carried.join(name)).unwrap(),
            std::fs::read_to_string(whole.join(name)).unwrap(),
            "{name}"
        );
    }
    let columns = std::fs::read_to_string(carried.join("existence.csv")).unwrap();
    assert!(
        columns.starts_with("x,t=3e-8,t=1.143e-7,t=1.2e-7,t=1.5e-7\n"),
        "{}",
        columns.lines().next().unwrap()
    );
    // scenario.toml lists them, for `report` and a later resume.
    let toml = std::fs::read_to_string(carried.join("scenario.toml")).unwrap();
    let scenario = foulsim::config::parse_scenario(&toml, &[]).unwrap();
    assert_eq!(
        scenario.output.existence_times,
        vec![0.03e-6, 0.1143e-6, 0.12e-6, 0.15e-6]
    );
}

/// A run that goes unstable stops with what, where, when and in which stage, and keeps
/// the last checkpoint from before: here a backwash at −40 × pressure breaks the
/// advective CFL bound after a clean filtration stage that checkpointed.
#[test]
fn unstable_run_says_what_where_when_and_keeps_its_checkpoint() {
    let dir = common::fresh_dir("unstable");
    let err = common::foulsim_fails(
        &[
            "run",
            "clean-dm3",
            "--set",
            "numerics.cells_per_diameter=4",
            "--set",
            "stage=[{name=\"filtration\",duration=2e-8,pressure_factor=1.0,feed=false},{name=\"backwash\",duration=2e-8,pressure_factor=-40.0,feed=false}]",
            "--set",
            "output.checkpoint_every=1e-8",
        ],
        &dir,
    );
    for word in [
        "unstable at t =",
        "stage `backwash`",
        "advective CFL",
        " nm",
        "checkpoint",
    ] {
        assert!(err.contains(word), "missing `{word}` in: {err}");
    }
    assert!(dir.join("checkpoint").exists());
    assert!(!dir.join("summary.json").exists());
}

/// `foulsim branch`: a new run from a run's checkpoint. From the end of the filtration
/// (`--after-stage 0`) with the backwash at −4× instead of −8×, it writes what a run
/// started with the −4× backwash writes, bit for bit; from the run's end with `--until`
/// alone, what a run with the longer backwash writes. A law changed from the filtration's
/// end leaves the rows before it as they were. Keys the state is built on, finished
/// stages and the checkpoint's own stage's pressure are refused before anything is
/// written. The parent is left as it was.
#[test]
fn a_branch_repeats_the_parent_until_its_checkpoint_and_changes_what_follows() {
    let scenarios = common::fresh_dir("branch-scenario");
    std::fs::create_dir_all(&scenarios).unwrap();
    let file = |name: &str, text: String| {
        let file = scenarios.join(name);
        std::fs::write(&file, text).unwrap();
        file.to_str().unwrap().to_string()
    };
    let parent_file = file("branch-parent.toml", SCENARIO.to_string());
    let longer = file(
        "branch-longer.toml",
        SCENARIO.replace("duration = 0.016e-6", "duration = 0.032e-6"),
    );
    let weaker_file = file(
        "branch-weaker.toml",
        SCENARIO.replace("pressure_factor = -8.0", "pressure_factor = -4.0"),
    );
    let parent = common::fresh_dir("branch-parent");
    common::foulsim_ok(&["--threads", "1", "run", &parent_file], &parent);
    let listing = |dir: &Path| -> Vec<(String, Vec<u8>)> {
        let mut files: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.is_file())
            .map(|p| {
                let name = p.file_name().unwrap().to_string_lossy().to_string();
                (name, std::fs::read(&p).unwrap())
            })
            .collect();
        files.sort();
        files
    };
    let before = listing(&parent);
    assert!(
        before.iter().any(|(n, _)| n == "checkpoint.after-stage-0"),
        "the filtration's end is kept"
    );
    let branch = |out: &Path, args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_foulsim"))
            .args(["--threads", "1", "branch", parent.to_str().unwrap()])
            .arg(out)
            .args(args)
            .output()
            .unwrap()
    };
    let same_files = |a: &Path, b: &Path| {
        for name in ["timeseries.csv", "particles.csv", "existence.csv"] {
            assert_eq!(
                std::fs::read(a.join(name)).unwrap(),
                std::fs::read(b.join(name)).unwrap(),
                "{name} of {} and {}",
                a.display(),
                b.display()
            );
        }
    };

    // The backwash at −4× from the filtration's end: the run that had it from the start.
    let weaker_run = common::fresh_dir("branch-weaker-run");
    common::foulsim_ok(&["--threads", "1", "run", &weaker_file], &weaker_run);
    let weaker = common::fresh_dir("branch-weaker");
    let r = branch(
        &weaker,
        &["--after-stage", "0", "--set", "stage.1.pressure_factor=-4"],
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    same_files(&weaker, &weaker_run);
    let summary = report(&weaker);
    let factors: Vec<f64> = summary["stages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|st| st["pressure_factor"].as_f64().unwrap())
        .collect();
    assert_eq!(factors, [1.0, -4.0], "{summary}");
    let toml = std::fs::read_to_string(weaker.join("scenario.toml")).unwrap();
    let stamps = foulsim::output::provenance::stamps(&toml);
    assert_eq!(stamps.len(), 2, "{toml}");
    let parent_path = std::fs::canonicalize(&parent).unwrap();
    assert!(
        stamps[1].starts_with(&format!(
            "branched from {} (the end of stage[0]) at t = 0.2000 µs with --set stage.1.pressure_factor=-4 by ",
            parent_path.display()
        )),
        "{toml}"
    );

    // From the run's end, --until alone: the run with the longer backwash.
    let longer_run = common::fresh_dir("branch-longer-run");
    common::foulsim_ok(&["--threads", "1", "run", &longer], &longer_run);
    let same = common::fresh_dir("branch-same");
    let r = branch(&same, &["--until", "0.232e-6"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    same_files(&same, &longer_run);

    // Another friction from the filtration's end: the rows before it are the parent's.
    let rubbing = common::fresh_dir("branch-friction");
    let r = branch(
        &rubbing,
        &["--after-stage", "0", "--set", "membrane.friction=0.5"],
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let head = |dir: &Path, n: usize| {
        timeseries(dir)
            .lines()
            .take(n)
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(head(&rubbing, 26), head(&parent, 26));
    assert_eq!(
        timeseries(&rubbing).lines().count(),
        timeseries(&parent).lines().count()
    );

    // Refused, naming the key, its value and the parent's, before anything is written.
    let refused = common::fresh_dir("branch-refused");
    let staging = refused.with_file_name(format!(
        ".{}.branching",
        refused.file_name().unwrap().to_string_lossy()
    ));
    for (args, says) in [
        (
            &["--set", "numerics.cells_per_diameter=6"][..],
            "`numerics.cells_per_diameter` = 6: expected 4, the parent run's",
        ),
        (&["--set", "fluid.viscosity=2e-3"][..], "`fluid.viscosity`"),
        (&["--set", "stage.0.duration=0.1e-6"][..], "`stage[0]`"),
        (
            &["--set", "stage.1.pressure_factor=-4"][..],
            "`stage[1].pressure_factor` = -4: expected -8, the parent run's: the checkpoint at 0.2160 µs is 40 steps into the stage",
        ),
        (
            &["--after-stage", "0", "--set", "stage.0.duration=0.1e-6"][..],
            "`stage[0].duration` = 1e-7: expected at least 0.2000 µs (500 steps)",
        ),
    ] {
        let r = branch(&refused, args);
        let why = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {why}");
        assert!(why.contains(says), "{args:?}: {why}");
        assert!(!refused.exists() && !staging.exists(), "{args:?} wrote a directory");
    }
    let r = branch(&weaker, &[]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("expected a new or empty directory"));
    let inside = parent.join("branch");
    let r = branch(&inside, &[]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("outside the parent run's"));

    assert!(listing(&parent) == before, "the parent's files changed");
    assert!(!inside.exists());
}
