//! `foulsim deposit-resistance`: a held block of spheres measured as a deposit, against
//! Darcy's law with the same array's drag from the periodic-box check.

use std::fmt::Write;

mod common;

use foulsim::validation::drag::lattice_drag;

/// The dense array's spacing, diameters (c = 0.221; docs/validation.md, `drag`).
const SPACING: f64 = 4.0 / 3.0;
const CPD: u32 = 6;

/// A 3 × 3 × `layers` simple-cubic block of spheres (spacing 4d/3, the periodic
/// cross-section 4d × 4d holding three per side), centred on cell corners as the
/// periodic box's spheres are, from 3.3d off the inlet; the membrane (pores 3d) from 16d
/// to 20d. No feed: one step, to write the checkpoint the command reads.
fn scenario(layers: usize) -> String {
    let d = 100e-9;
    let s = SPACING * d;
    let mut initial = String::new();
    for k in 0..layers {
        for i in 0..3 {
            for j in 0..3 {
                let x = 20.0 * d / 6.0 + s * k as f64;
                let (y, z) = (0.5 * s + s * i as f64, 0.5 * s + s * j as f64);
                write!(initial, "{{position=[{x:e},{y:e},{z:e}]}},").unwrap();
            }
        }
    }
    format!(
        r#"
name = "held-block"
[domain]
length = [2.4e-6, 0.4e-6, 0.4e-6]
[numerics]
cells_per_diameter = {CPD}
[fluid]
thermal_fluctuations = false
[particles]
concentration = 0.0
initial = [{initial}]
[membrane]
pores = [1, 1]
center_x = 1.8e-6
[[stage]]
name = "filtration"
duration = 0.4e-9
pressure_factor = 1.0
feed = false
[output]
every = 0.4e-9
existence_times = []
"#
    )
}

/// The held block's deposit resistance Rd, 1/m, by `foulsim deposit-resistance`, and the
/// scratch directory, kept to the test's end (and after it, if the test fails).
fn block_resistance(layers: usize) -> (f64, common::ScratchDir) {
    let dir = common::fresh_dir(&format!("held-block-{layers}"));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("held-block.toml");
    std::fs::write(&file, scenario(layers)).unwrap();
    let run = dir.join("run");
    common::foulsim_ok(&["run", file.to_str().unwrap()], &run);
    let out = dir.join("measured");
    common::foulsim_ok(
        &[
            "deposit-resistance",
            run.to_str().unwrap(),
            "--cells-per-diameter",
            &CPD.to_string(),
            // Held in the open feed, the block is suspended by the regions' rule.
            "--with-suspended",
        ],
        &out,
    );
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("deposit_resistance.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(json["particles"], 9 * layers);
    // The measurement names its build and the run's (the run's scenario.toml's stamps).
    let build = json["build"].as_str().unwrap();
    assert!(build.starts_with("foulsim "), "{build}");
    assert_eq!(
        json["run_made_by"],
        serde_json::json!([format!("started by {build}")])
    );
    // Without --with-suspended only deposited particles are held: the block in the open
    // feed is none, and the command says so before any work.
    let err = common::foulsim_fails(
        &["deposit-resistance", run.to_str().unwrap()],
        &dir.join("refused"),
    );
    assert!(err.contains("no deposited particles"), "{err}");
    let row = &json["resolutions"][0];
    assert_eq!(row["deposit_steady"], true);
    (row["deposit_resistance"].as_f64().unwrap(), dir)
}

/// A held block's resistance grows as its thickness (Darcy), and three layers added to a
/// block of three add the resistance of three layers of the periodic array, its K measured
/// in the periodic box on the same grid: the command measures a deposit's resistance as
/// the validated drag gives it.
#[test]
fn three_held_layers_resist_as_darcy_and_the_periodic_array_say() {
    let ((r3, _kept3), (r6, _kept6)) = (block_resistance(3), block_resistance(6));
    // The same array in the periodic box: K = F/(6πμaU).
    let k = lattice_drag(CPD, SPACING, 3, &[]).unwrap();
    assert!(k.settled);
    // Darcy: ΔP over a layer = s · n · F with n = 1/s³ and F = 6πμaK J, so one layer's
    // Rd = ΔP/(μJ) = 6πaK / s².
    let (a, s) = (50e-9, SPACING * 100e-9);
    let layer = 6.0 * std::f64::consts::PI * a * k.k / (s * s);
    let err = (r6 - r3) / (3.0 * layer) - 1.0;
    eprintln!(
        "held blocks: Rd 3 layers {r3:.4e}, 6 layers {r6:.4e} 1/m; a layer of the periodic array (K = {:.4}) {layer:.4e}; the added three {:+.2} %; the ends of the 3-layer block add {:.2} layers",
        k.k,
        100.0 * err,
        r3 / layer - 3.0
    );
    // Darcy: Rd grows as the block's thickness. The ends add a fraction of a layer
    // (0.04 layers at d/6), so doubling the layers doubles Rd within 2 %.
    assert!(
        (r6 / r3 / 2.0 - 1.0).abs() < 0.02,
        "Rd of 6 layers over 3: {:.4} (Darcy: 2)",
        r6 / r3
    );
    // 10 %: the channel's layers resist more than the periodic box's K says, by a
    // difference between the two discretizations that goes as h²: +6.4 % at d/6, +2.7 %
    // at d/9 (ratio 0.42; (6/9)² = 0.44), both converging on the series
    // (docs/validation.md, `deposit-resistance`).
    assert!(
        err.abs() < 0.10,
        "three added layers: {:.4e} 1/m against Darcy with the periodic K: {:.4e} ({:+.1} %)",
        r6 - r3,
        3.0 * layer,
        100.0 * err
    );
}

#[test]
fn a_run_without_a_checkpoint_is_refused_by_name() {
    let dir = common::fresh_dir("no-checkpoint");
    std::fs::create_dir_all(&dir).unwrap();
    let err = common::foulsim_fails(
        &["deposit-resistance", dir.to_str().unwrap()],
        &dir.join("o"),
    );
    assert!(err.contains("holds no checkpoint"), "{err}");
}
