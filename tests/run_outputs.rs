//! `foulsim run` writes the files of DESIGN.md §6 with the columns and keys users rely on.

use std::process::Command;

mod common;

#[test]
fn run_writes_scenario_timeseries_summary_and_vtk() {
    let dir = common::fresh_dir("run");
    let out = common::foulsim_ok(
        &[
            "run",
            "clean-dm3",
            "--set",
            "numerics.cells_per_diameter=4",
            "--set",
            "stage.0.duration=4e-8",
        ],
        &dir,
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    for derived in [
        "cells",
        "interface",
        "Re_p",
        "viscous CFL",
        "Debye length",
        "porosity",
    ] {
        assert!(stdout.contains(derived), "missing `{derived}` in {stdout}");
    }

    let resolved = std::fs::read_to_string(dir.join("scenario.toml")).unwrap();
    let again = foulsim::config::parse_scenario(&resolved, &[]).unwrap();
    assert_eq!(again.stage[0].duration, 4e-8);

    let ts = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let header: Vec<&str> = ts.lines().next().unwrap().split(',').collect();
    for col in [
        "t",
        "stage",
        "flux",
        "flux_pore_0",
        "flux_pore_3",
        "permeate_volume",
        "resistance",
    ] {
        assert!(header.contains(&col), "missing column {col}: {header:?}");
    }
    assert!(ts.lines().count() >= 3);

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for key in [
        "j0",
        "membrane_resistance",
        "steps",
        "wall_seconds",
        "cells",
        "porosity",
    ] {
        assert!(summary.get(key).is_some(), "summary lacks {key}");
    }
    assert_eq!(summary["steps"], 100);
    assert_eq!(summary["cells"], 64 * 32 * 32);
    let j0 = summary["j0"].as_f64().unwrap();
    let r = summary["membrane_resistance"].as_f64().unwrap();
    // R = ΔP / (μ J0) with ΔP = 320 kPa, μ = 1 mPa s.
    assert!((r * 1e-3 * j0 / 320e3 - 1.0).abs() < 1e-9);

    let pvd = std::fs::read_to_string(dir.join("fields.pvd")).unwrap();
    assert!(pvd.contains("snapshots/fields_000000.vti"));
    let vti = std::fs::read(dir.join("snapshots/fields_000000.vti")).unwrap();
    let head = String::from_utf8_lossy(&vti[..600]);
    assert!(head.contains("ImageData") && head.contains("WholeExtent=\"0 64 0 32 0 32\""));
    for name in ["velocity", "pressure", "phi"] {
        assert!(String::from_utf8_lossy(&vti).contains(&format!("Name=\"{name}\"")));
    }
    // 4 arrays, each with an 8-byte size header: velocity (3 floats per cell) and three
    // scalars (1 float each), Float32; plus under 2 kB of XML.
    let cells = 64 * 32 * 32;
    let data_bytes = 4 * 8 + (3 + 3) * 4 * cells;
    assert!(
        vti.len() > data_bytes && vti.len() < data_bytes + 2000,
        "{} bytes",
        vti.len()
    );
}

#[test]
fn validate_json_has_the_contract_fields_and_lists_scenarios() {
    let out = Command::new(env!("CARGO_BIN_EXE_foulsim"))
        .args(["validate", "solvers", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for line in text.lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        for key in [
            "case",
            "measured",
            "reference",
            "rel_error",
            "tolerance",
            "pass",
        ] {
            assert!(v.get(key).is_some(), "{line}");
        }
    }
    let list = Command::new(env!("CARGO_BIN_EXE_foulsim"))
        .arg("scenarios")
        .output()
        .unwrap();
    let list = String::from_utf8_lossy(&list.stdout);
    for name in ["demo", "clean-dm2.5", "clean-dm3", "clean-dm3.6"] {
        assert!(list.contains(name));
    }
}

/// With particles a run also writes `particles.csv` and `.vtp` point files in
/// `particles.pvd`.
#[test]
fn run_with_particles_writes_their_outputs() {
    let dir = common::fresh_dir("run-p");
    common::foulsim_ok(common::TWO_PARTICLE_RUN, &dir);
    let csv = std::fs::read_to_string(dir.join("particles.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz,tx,ty,tz"
    );
    assert!(lines.count() >= 2);
    let pvd = std::fs::read_to_string(dir.join("particles.pvd")).unwrap();
    assert!(pvd.contains("particles_000000.vtp"));
    let vtp = std::fs::read_to_string(dir.join("snapshots/particles_000000.vtp")).unwrap();
    assert!(vtp.contains("NumberOfPoints=\"2\"") && vtp.contains("Name=\"radius\""));
}

/// The clean pre-run measures the flow into the solid feed face: next to nothing with the
/// default pressure scheme, a quarter of J0 with the paper's, whose corrector carries the
/// pore pressure through the solid (docs/numerics.md; 0.0018 and 0.240 at d/4, dm = 3d),
/// and only the second is printed as a note.
#[test]
fn the_papers_pressure_scheme_makes_the_feed_face_draw_fluid() {
    // Each run's directory is kept to the test's end, and after it if the test fails.
    let inflow = |scheme: &str| -> (f64, bool, common::ScratchDir) {
        let dir = common::fresh_dir(&format!("face-{scheme}"));
        let set = format!("numerics.pressure_scheme={scheme}");
        let mut args = common::TWO_PARTICLE_RUN.to_vec();
        args.extend(["--set", &set]);
        let out = common::foulsim_ok(&args, &dir);
        let noted =
            String::from_utf8_lossy(&out.stdout).contains("enters the membrane's solid feed face");
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap())
                .unwrap();
        (
            summary["face_inflow"]
                .as_f64()
                .expect("face_inflow measured"),
            noted,
            dir,
        )
    };
    let (default, noted, _kept) = inflow("incremental");
    assert!(default.abs() < 0.01 && !noted, "default scheme: {default}");
    let (paper, noted, _kept) = inflow("paper");
    assert!(paper > 0.1 && noted, "paper's scheme: {paper}");
}

/// With thermal fluctuations the run takes J0 as a window mean once two consecutive
/// window means agree: the clean dm = 3d membrane at d/4 (0.3 µs) becomes steady, at the noiseless J0 within 1 %,
/// and its Re_p (of the interval-mean velocity) is within 10 % of the noiseless one.
#[test]
fn noisy_run_takes_j0_as_a_mean() {
    let summary = |sets: &[&str], name: &str| -> (serde_json::Value, common::ScratchDir) {
        let dir = common::fresh_dir(name);
        let mut args = vec![
            "run",
            "clean-dm3",
            "--set",
            "numerics.cells_per_diameter=4",
            "--set",
            "stage.0.duration=0.3e-6",
        ];
        for s in sets {
            args.extend(["--set", s]);
        }
        common::foulsim_ok(&args, &dir);
        let json =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap());
        (json.unwrap(), dir)
    };
    let (plain, _kept_plain) = summary(&[], "run_plain");
    let (noisy, _kept_noisy) = summary(&["fluid.thermal_fluctuations=true"], "run_noisy");
    assert_eq!(noisy["steady"], true, "{noisy}");
    assert!(noisy["steady_criterion"]
        .as_str()
        .unwrap()
        .contains("window"));
    let (j, j_plain) = (noisy["j0"].as_f64().unwrap(), plain["j0"].as_f64().unwrap());
    assert!((j / j_plain - 1.0).abs() < 0.01, "{j} vs {j_plain}");
    let (r, r_plain) = (
        noisy["re_p_max"].as_f64().unwrap(),
        plain["re_p_max"].as_f64().unwrap(),
    );
    assert!((r / r_plain - 1.0).abs() < 0.10, "{r} vs {r_plain}");
}

/// The run leaves the plots and the stage analysis; `foulsim report DIR` draws and writes
/// them again from the files alone.
#[test]
fn report_redraws_plots_and_summary_from_the_files() {
    let dir = common::fresh_dir("report");
    let mut args = common::TWO_PARTICLE_RUN.to_vec();
    // Long and finely sampled enough for the rule to read the stage cut short by two
    // smoothing windows (7 rows, 7 ns, each): 46 ns, its start-up (at most half) left out.
    args.extend([
        "--set",
        "output.every=1e-9",
        "--set",
        "stage.0.duration=6e-8",
        "--set",
        "output.existence_times=[2e-8,5e-8]",
        "--set",
        "output.existence_window=1e-8",
    ]);
    common::foulsim_ok(&args, &dir);
    let plots = [
        "flux_vs_volume.png",
        "resistance_vs_time.png",
        "normalized_flux.png",
        "effective_area.png",
        "blocking_laws.png",
        "particles_000000.png",
    ];
    for p in plots {
        assert!(dir.join("plots").join(p).exists(), "{p}");
    }
    let before = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    std::fs::remove_dir_all(dir.join("plots")).unwrap();
    std::fs::remove_file(dir.join("summary.json")).unwrap();
    common::foulsim_succeeds(&["report".as_ref(), dir.as_os_str()]);
    for p in plots {
        assert!(dir.join("plots").join(p).exists(), "{p} not redrawn");
    }
    let again: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let before: serde_json::Value = serde_json::from_str(&before).unwrap();
    // The analysis of the files is the run's own.
    assert_eq!(again["stages"], before["stages"]);
    assert_eq!(again["stages"][0]["name"], "clean");
    // Hermia's four named laws are fitted to the stage (diagnostics::blocking_laws).
    let laws = again["stages"][0]["blocking_laws"]["laws"]
        .as_array()
        .unwrap();
    assert_eq!(laws.len(), 4, "{laws:?}");
    // The mode is read again on the stage cut short by one and two smoothing windows.
    let stage = &again["stages"][0];
    let earlier = stage["mode_at_earlier_ends"].as_array().unwrap();
    assert_eq!(earlier.len(), 2, "{earlier:?}");
    let t_end = stage["t_end"].as_f64().unwrap();
    let window = stage["smoothing_window"].as_f64().unwrap();
    for (k, m) in earlier.iter().enumerate() {
        let end = m["t_end"].as_f64().unwrap();
        let cut = t_end - (k + 1) as f64 * window;
        assert!(end <= cut && end > cut - window, "{m} against {cut}");
        // Long enough for the rule to read it: not too short for a window or the fits.
        let mode = m["mode"].as_str().unwrap();
        assert!(
            !mode.contains("shorter than the smoothing window") && !mode.contains("too few"),
            "{m}"
        );
    }
    for key in [
        "passed",
        "washed_away",
        "deposited",
        "rejection",
        "effective_area",
        "existence_readings",
    ] {
        assert_eq!(again[key], before[key], "{key}");
    }
    // A reading of each existence profile, at its time (diagnostics::existence).
    let readings = again["existence_readings"].as_array().unwrap();
    let at: Vec<f64> = readings.iter().map(|r| r["t"].as_f64().unwrap()).collect();
    assert_eq!(at, [2e-8, 5e-8], "{readings:?}");
    for r in readings {
        for key in [
            "entrance",
            "feed_layer_middle",
            "feed_layer_mean",
            "pore_centre",
            "exit",
        ] {
            let v = r[key].as_f64().unwrap();
            assert!((0.0..=1.0).contains(&v), "{key} {v}");
        }
    }
    // The effective pore area of a membrane with no particle on it is its porosity, to
    // the pixels along the pores' edges (diagnostics::effective_area: 2πa × √2 s over
    // πa², s = a / PIXELS_PER_RADIUS), and it has a row per particles.csv time.
    let porosity = again["porosity_nominal"].as_f64().unwrap();
    let open = again["stages"][0]["effective_area_start"]["through"]
        .as_f64()
        .unwrap();
    let bound = 2.0 * 2f64.sqrt() / foulsim::diagnostics::effective_area::PIXELS_PER_RADIUS;
    assert!(
        (open / porosity - 1.0).abs() < bound,
        "{open} vs {porosity}"
    );
    let areas = std::fs::read_to_string(dir.join("effective_area.csv")).unwrap();
    assert!(
        areas.starts_with("t,feed_side,permeate_side,through\n"),
        "{areas}"
    );
    let times = |text: &str| {
        text.lines()
            .skip(1)
            .map(|l| l.split(',').next().unwrap().to_string())
            .collect::<std::collections::BTreeSet<_>>()
    };
    let frames = std::fs::read_to_string(dir.join("particles.csv")).unwrap();
    assert_eq!(times(&areas), times(&frames));
}

/// `validate` refuses, before any work, what it could not run: an unknown case, `--set` on
/// a case that builds without a scenario, a key a case sets from its own option, and a key
/// the scenario does not have; each error names what it refuses, and the exit code is 2.
#[test]
fn validate_refuses_bad_cases_and_settings_before_any_work() {
    let refusals: [(&[&str], &str); 4] = [
        (
            &["validate", "drag", "dreg"],
            "unknown validation case `dreg`",
        ),
        (
            &["validate", "hertz", "--set", "numerics.interface_width=0.5"],
            "the case `hertz`",
        ),
        (
            &["validate", "drag", "--set", "numerics.cells_per_diameter=6"],
            "expected --resolution",
        ),
        (
            &["validate", "drag", "--set", "numerics.interface_wdth=0.5"],
            "interface_wdth",
        ),
    ];
    for (args, says) in refusals {
        let out = Command::new(env!("CARGO_BIN_EXE_foulsim"))
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        // Exit 2, as for any other bad input refused before work (1: a check failed, or a
        // case could not run).
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        // Refused before the first case ran: nothing was printed of any case.
        assert!(!err.contains(": done"), "{args:?} ran a case: {err}");
    }
}
