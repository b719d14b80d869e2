//! `foulsim compare` on runs whose flux is known in closed form, so that where the means
//! cross, in time and against the permeate volume, is known exactly.

mod common;

use std::path::Path;

use common::{foulsim_fails, foulsim_ok, fresh_dir};

/// A run in one stage "filtration" (`filtration_run` without a warm-up): J(t) =
/// j0 − slope·t, rows every 0.05 µs to 8 µs.
fn linear_run(dir: &Path, j0: f64, slope: f64) {
    filtration_run(dir, 0.0, 0.05e-6, j0, slope);
}

/// Runs a1, a2 (group A) and b1, b2 (group B) in `root`, written by `make(dir, k)`, through
/// `foulsim compare a1 a2 --vs b1 b2 extra…`: its printout and compare.json (and each of
/// its other files must be there).
fn compare_four(
    root: &Path,
    make: impl Fn(&Path, usize),
    extra: &[&str],
) -> (String, serde_json::Value) {
    let dirs: Vec<_> = ["a1", "a2", "b1", "b2"]
        .iter()
        .map(|n| root.join(n))
        .collect();
    for (k, d) in dirs.iter().enumerate() {
        make(d, k);
    }
    let d: Vec<&str> = dirs.iter().map(|p| p.to_str().unwrap()).collect();
    let mut args = vec!["compare", d[0], d[1], "--vs", d[2], d[3]];
    args.extend_from_slice(extra);
    let out = root.join("cmp");
    let o = foulsim_ok(&args, &out);
    for f in [
        "compare_time.csv",
        "compare_volume.csv",
        "compare_flux_time.png",
        "compare_flux_volume.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let json =
        serde_json::from_str(&std::fs::read_to_string(out.join("compare.json")).unwrap()).unwrap();
    (String::from_utf8_lossy(&o.stdout).into_owned(), json)
}

#[test]
fn the_means_cross_where_the_closed_form_says() {
    // A: J = 0.9 − 1e5 t and 1.1 − 1e5 t (mean 1 − 1e5 t); B: 0.5 and 0.7 (mean 0.6).
    let root = fresh_dir("compare");
    let (text, json) = compare_four(
        &root,
        |dir, k| {
            let (j0, slope) = [(0.9, 1e5), (1.1, 1e5), (0.5, 0.0), (0.7, 0.0)][k];
            linear_run(dir, j0, slope)
        },
        &["--labels", "3d", "2.5d"],
    );
    // In time: 1 − 1e5 t = 0.6 at t = 4 µs. The grid is linear between points and the
    // smoothing keeps a line a line away from the ends, so only round-off remains.
    let means = json["time"]["means"].as_array().unwrap();
    assert_eq!(means.len(), 1, "{text}");
    let t = means[0]["x"].as_f64().unwrap();
    assert!((t - 4e-6).abs() < 1e-12, "t = {t}\n{text}");
    assert!((means[0]["flux"].as_f64().unwrap() - 0.6).abs() < 1e-9);
    assert_eq!(means[0]["a_falls_below"], true);
    // Against V: a run's J(V) = √(j0² − 2e5 V), so the mean of A is 0.6 where
    // √(0.81 − u) + √(1.21 − u) = 1.2, u = 2e5 V: u = 0.81 − (13/30)², V = 3.1111 µm.
    // The curves are concave in V and sampled on a grid of ~0.01 µm: linear
    // interpolation across the grid's spacing leaves ~2e-5 relative.
    let v_exact = (0.81 - (13.0f64 / 30.0).powi(2)) / 2e5;
    let vm = json["volume"]["means"].as_array().unwrap();
    assert_eq!(vm.len(), 1, "{text}");
    let v = vm[0]["x"].as_f64().unwrap();
    assert!((v / v_exact - 1.0).abs() < 1e-4, "V = {v}, exact {v_exact}");
    // Single pairs: a1 crosses b1 (0.5) at 4 µs and b2 (0.7) at 2 µs; a2 crosses b1 at
    // 6 µs and b2 at 4 µs.
    let pairs = json["time"]["pairs"].as_array().unwrap();
    let at: Vec<f64> = pairs
        .iter()
        .map(|p| p["crossings"][0]["x"].as_f64().unwrap())
        .collect();
    for (got, want) in at.iter().zip([4e-6, 2e-6, 6e-6, 4e-6]) {
        assert!((got - want).abs() < 1e-12, "{at:?}");
    }
    assert!(
        text.contains("crossings of the means in time: at 4.000 µs"),
        "{text}"
    );
}

/// A run of two stages: "warm-up" of `t_warm` at J = 0.3 (rows every 0.1 µs; none for 0), then
/// "filtration" with J = j0 − slope·τ, τ the time since its start, for 8 µs, rows every
/// `every`.
fn filtration_run(dir: &Path, t_warm: f64, every: f64, j0: f64, slope: f64) {
    std::fs::create_dir_all(dir).unwrap();
    let mut s = String::from("t,stage,flux,permeate_volume,flux_mean\n");
    let rows = (t_warm / 0.1e-6).round() as usize;
    for k in 1..=rows {
        let t = k as f64 * 0.1e-6;
        s += &format!("{t:e},warm-up,0.3,{:e},0.3\n", 0.3 * t);
    }
    let v0 = 0.3 * t_warm;
    for k in 1..=(8e-6 / every).round() as usize {
        let tau = k as f64 * every;
        let mid = j0 - slope * (tau - 0.5 * every);
        let v = v0 + j0 * tau - 0.5 * slope * tau * tau;
        s += &format!("{:e},filtration,{mid:e},{v:e},{mid:e}\n", t_warm + tau);
    }
    std::fs::write(dir.join("timeseries.csv"), s).unwrap();
}

#[test]
fn a_later_stage_of_runs_written_differently_lines_up_from_its_start() {
    // A: 0.9 and 1.1 − 1e5 τ after 1 µs of warm-up, rows every 0.05 µs; B: 0.51 and 0.71
    // after 0.5 µs, rows every 0.04 µs. The means cross at τ = 3.9 µs, between the grid's
    // points (the grid starts at 0.025 µs with a spacing of 0.019875 µs).
    let root = fresh_dir("compare-stage");
    let (text, json) = compare_four(
        &root,
        |dir, k| {
            let (t_warm, every) = if k < 2 {
                (1e-6, 0.05e-6)
            } else {
                (0.5e-6, 0.04e-6)
            };
            let (j0, slope) = [(0.9, 1e5), (1.1, 1e5), (0.51, 0.0), (0.71, 0.0)][k];
            filtration_run(dir, t_warm, every, j0, slope)
        },
        &["--stage", "filtration"],
    );
    let means = json["time"]["means"].as_array().unwrap();
    assert_eq!(means.len(), 1, "{text}");
    let t = means[0]["x"].as_f64().unwrap();
    assert!((t - 3.9e-6).abs() < 1e-12, "τ = {t}\n{text}");
    // Against the stage's own V: the mean of √(0.81 − u) and √(1.21 − u) is 0.61 where
    // their sum s = 1.22 and difference 0.4/s, u = 2e5 V. Tolerance: the grid's linear
    // interpolation of the concave J(V) leaves ~2e-5 relative (a V counted from the run's
    // start instead would be off by the warm-up's 0.15–0.3 µm, 5–10 %).
    let p = 0.5 * (1.22 - 0.4 / 1.22);
    let v_exact = (0.81 - p * p) / 2e5;
    let vm = json["volume"]["means"].as_array().unwrap();
    assert_eq!(vm.len(), 1, "{text}");
    let v = vm[0]["x"].as_f64().unwrap();
    assert!((v / v_exact - 1.0).abs() < 1e-4, "V = {v}, exact {v_exact}");
    // Each pair crosses once: a1 with b1 at 3.9, with b2 at 1.9; a2 at 5.9 and 3.9 µs.
    let pairs = json["time"]["pairs"].as_array().unwrap();
    for (p, want) in pairs.iter().zip([3.9e-6, 1.9e-6, 5.9e-6, 3.9e-6]) {
        let c = p["crossings"].as_array().unwrap();
        assert_eq!(c.len(), 1, "{p}");
        let got = c[0]["x"].as_f64().unwrap();
        assert!((got - want).abs() < 1e-12, "{got} against {want}");
    }
}

#[test]
fn a_directory_without_a_run_is_named_in_the_error() {
    let root = fresh_dir("compare-bad");
    let good = root.join("good");
    linear_run(&good, 0.5, 0.0);
    let missing = root.join("nothing-here");
    let err = foulsim_fails(
        &[
            "compare",
            good.to_str().unwrap(),
            "--vs",
            missing.to_str().unwrap(),
        ],
        &root.join("cmp"),
    );
    assert!(
        err.contains("nothing-here") && err.contains("timeseries.csv"),
        "{err}"
    );
    let err = foulsim_fails(
        &[
            "compare",
            good.to_str().unwrap(),
            "--vs",
            good.to_str().unwrap(),
            "--stage",
            "backwash",
        ],
        &root.join("cmp"),
    );
    assert!(
        err.contains("no stage `backwash`") && err.contains("filtration"),
        "{err}"
    );
}

/// The stamp of a run started by a build of commit `c`.
fn stamp(c: &str) -> String {
    format!("started by foulsim 0.1.0 ({c})")
}

/// Gives the run in `dir` a scenario.toml stamped "started by" a build of commit `c`.
fn stamp_run(dir: &Path, c: &str) {
    let toml = format!("# made: {}\nname = \"x\"\n", stamp(c));
    std::fs::write(dir.join("scenario.toml"), toml).unwrap();
}

#[test]
fn compare_json_names_the_builds_of_its_runs_and_the_printout_notes_several() {
    let root = fresh_dir("compare-builds");
    let (text, json) = compare_four(
        &root,
        |dir, k| {
            linear_run(dir, [0.9, 1.1, 0.5, 0.7][k], [1e5, 1e5, 0.0, 0.0][k]);
            // a1 and a2 by builds of one code (a2's commit apart by docs only), b1 by a
            // build of another, b2 written before stamps were.
            let made = [Some("aaa"), Some("ddd; code from aaa"), Some("bbb"), None][k];
            if let Some(c) = made {
                stamp_run(dir, c);
            }
        },
        &[],
    );
    assert!(
        json["build"].as_str().unwrap().starts_with("foulsim "),
        "{json}"
    );
    let made = &json["runs_made_by"];
    assert_eq!(made[0][0], serde_json::json!([stamp("aaa")]));
    assert_eq!(made[0][1], serde_json::json!([stamp("ddd; code from aaa")]));
    assert_eq!(made[1][0], serde_json::json!([stamp("bbb")]));
    assert_eq!(made[1][1], serde_json::json!([]));
    assert!(
        text.contains(
            "note: the runs were made from 2 versions of the code, by foulsim 0.1.0 (aaa), foulsim 0.1.0 (bbb)\n"
        ),
        "{text}"
    );
    assert!(text.contains("note: 1 run(s) name no build"), "{text}");
}

/// Edited builds: those with the same hash of their code's files are one version, from
/// whichever commit they were edited, and a build whose code cannot be told (edited with
/// no hash, as stamps were before they had one) is counted apart, not merged into a
/// version.
#[test]
fn compare_counts_edited_builds_by_their_edits() {
    let root = fresh_dir("compare-edited");
    let (text, _) = compare_four(
        &root,
        |dir, k| {
            linear_run(dir, [0.9, 1.1, 0.5, 0.7][k], [1e5, 1e5, 0.0, 0.0][k]);
            stamp_run(
                dir,
                ["aaa+changes", "aaa+changes 111", "bbb+changes 111", "aaa"][k],
            );
        },
        &[],
    );
    assert!(
        text.contains(
            "note: the runs were made from 2 versions of the code, by foulsim 0.1.0 (aaa+changes 111), foulsim 0.1.0 (aaa)\n"
        ),
        "{text}"
    );
    assert!(
        text.contains("note: 1 run(s) were made by a build whose code cannot be told"),
        "{text}"
    );
    assert!(!text.contains("name no build"), "{text}");
}
