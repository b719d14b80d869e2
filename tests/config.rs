//! Bad scenarios stop before any work with an error that names the key, the value and what
//! was expected (exit code 2 from the CLI); `--set` overrides are read as TOML.

use std::process::Command;

mod common;

use foulsim::config::{load_scenario, parse_scenario, ConfigError};

fn error_of(toml: &str) -> String {
    parse_scenario(toml, &[])
        .expect_err("must be rejected")
        .to_string()
}

#[test]
fn defaults_are_the_paper() {
    let s = parse_scenario("", &[]).unwrap();
    assert_eq!(s.domain.length, [1.6e-6, 0.8e-6, 0.8e-6]);
    assert_eq!(s.numerics.cells_per_diameter, 9);
    assert_eq!(s.numerics.dt, 0.4e-9);
    assert_eq!(s.membrane.pores, [2, 2]);
    assert_eq!(s.drive.pressure_gradient, -2.0e11);
    assert_eq!(s.particles.hamaker, 4.7e-20);
    assert_eq!(s.stage.len(), 1);
}

#[test]
fn unknown_key_is_named() {
    let e = error_of("[membrane]\npore_diam = 3e-7\n");
    assert!(
        e.contains("pore_diam") && e.contains("pore_diameter"),
        "{e}"
    );
}

#[test]
fn wrong_type_is_named() {
    let e = error_of("[numerics]\ncells_per_diameter = \"nine\"\n");
    assert!(e.contains("cells_per_diameter"), "{e}");
}

#[test]
fn negative_size_names_key_and_value() {
    let e = error_of("[membrane]\nthickness = -4e-7\n");
    assert!(
        e.contains("membrane.thickness") && e.contains("-0.0000004"),
        "{e}"
    );
}

#[test]
fn rolling_friction_is_off_by_default_and_bounded() {
    let s = parse_scenario("", &[]).unwrap();
    assert_eq!(
        (s.particles.rolling_friction, s.membrane.rolling_friction),
        (0.0, 0.0)
    );
    let e = error_of("[membrane]\nrolling_friction = 1.5\n");
    assert!(
        e.contains("membrane.rolling_friction") && e.contains("1.5") && e.contains("[0, 1]"),
        "{e}"
    );
}

#[test]
fn pore_wider_than_its_lattice_cell() {
    let e = error_of("[membrane]\npore_diameter = 450e-9\n");
    assert!(
        e.contains("membrane.pore_diameter") && e.contains("lattice cell"),
        "{e}"
    );
}

#[test]
fn length_not_whole_cells() {
    let e = error_of("[domain]\nlength = [1.6e-6, 0.805e-6, 0.8e-6]\n");
    assert!(
        e.contains("domain.length[1]") && e.contains("whole number"),
        "{e}"
    );
}

#[test]
fn membrane_outside_domain() {
    let e = error_of("[membrane]\ncenter_x = 1.5e-6\n");
    assert!(
        e.contains("membrane.center_x") && e.contains("inside the domain"),
        "{e}"
    );
}

#[test]
fn empty_stage_list() {
    let e = error_of("stage = []\n");
    assert!(e.contains("`stage`") && e.contains("at least one"), "{e}");
}

#[test]
fn impossible_restitution_and_initial_keyword() {
    assert!(error_of("[particles]\nrestitution = 1.5\n").contains("particles.restitution"));
    assert!(error_of("[particles]\ninitial = \"lattice\"\n").contains("particles.initial"));
}

#[test]
fn set_overrides_are_toml() {
    let s = load_scenario(
        "clean-dm3",
        &[
            "numerics.cells_per_diameter=6".into(),
            "membrane.pores=[1,1]".into(),
            "stage.0.duration=1e-7".into(),
        ],
    )
    .unwrap();
    assert_eq!(s.numerics.cells_per_diameter, 6);
    assert_eq!(s.membrane.pores, [1, 1]);
    assert_eq!(s.stage[0].duration, 1e-7);
    let e = load_scenario("clean-dm3", &["numerics.cells_per_diameter=1".into()]).unwrap_err();
    assert!(matches!(e, ConfigError::Value { .. }), "{e}");
}

#[test]
fn cli_exits_2_on_bad_scenario_before_work() {
    let dir = common::fresh_dir("cfg");
    let out = common::foulsim(
        &["run", "clean-dm3", "--set", "membrane.thickness=-1"],
        &dir,
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("membrane.thickness"), "{stderr}");
    assert!(!dir.exists(), "no output before validation");
    let out = Command::new(env!("CARGO_BIN_EXE_foulsim"))
        .args(["run", "no-such-scenario.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn particle_numerics_keys_are_checked() {
    let e = error_of("[numerics]\nparticle_integrator = \"leapfrog\"\n");
    assert!(
        e.contains("particle_integrator") && e.contains("leapfrog"),
        "{e}"
    );
    let e = error_of("[numerics]\nlubrication_substep_safety = 3.0\n");
    assert!(
        e.contains("numerics.lubrication_substep_safety") && e.contains('3'),
        "{e}"
    );
    let s = parse_scenario("[numerics]\nparticle_integrator = \"paper\"\n", &[]).unwrap();
    assert_eq!(
        s.numerics.particle_integrator,
        foulsim::config::ParticleIntegrator::Paper
    );
}

#[test]
fn listed_particles_must_be_in_the_fluid_and_apart() {
    let e = error_of("[particles]\ninitial = [{ position = [8e-7, 4e-7, 4e-7] }]\n");
    assert!(
        e.contains("particles.initial[0].position") && e.contains("membrane"),
        "{e}"
    );
    let e = error_of(
        "[particles]\ninitial = [{ position = [3e-7, 4e-7, 4e-7] }, { position = [3.5e-7, 4e-7, 4e-7] }]\n",
    );
    assert!(
        e.contains("particles.initial[1].position") && e.contains("overlap"),
        "{e}"
    );
    let e = error_of("[particles]\ninitial = [{ position = [1e-8, 4e-7, 4e-7] }]\n");
    assert!(e.contains("particles.initial[0].position"), "{e}");
}

/// The lubrication offset follows the interface width by default (the wall-approach fits:
/// 0.55 cells at ξ = h, 0.19 at h/2); a set value is kept; a width no fit covers needs
/// the offset set, and says so.
#[test]
fn lubrication_offset_follows_the_interface_width() {
    let at = |toml: &str| parse_scenario(toml, &[]).unwrap().numerics;
    assert_eq!(at("").lubrication_offset_cells(), 0.55);
    let thin = at("[numerics]\ninterface_width = 0.5\n");
    assert_eq!(thin.lubrication_offset_cells(), 0.19);
    let set = at("[numerics]\ninterface_width = 0.5\nlubrication_offset = 0.3\n");
    assert_eq!(set.lubrication_offset_cells(), 0.3);
    let e = error_of("[numerics]\ninterface_width = 2.0\n");
    assert!(
        e.contains("numerics.lubrication_offset") && e.contains("interface_width = 2"),
        "{e}"
    );
    let e = error_of("[numerics]\nlubrication_offset = -1.0\n");
    assert!(
        e.contains("numerics.lubrication_offset") && e.contains("-1"),
        "{e}"
    );
}

/// The tangential lubrication's ε_t: the `wall-slide` fit at ξ = h, a set value kept,
/// and a width without a fit refused only when the tangential part is on.
#[test]
fn tangential_offset_is_the_slide_fit_or_set() {
    let at = |toml: &str| parse_scenario(toml, &[]).unwrap().numerics;
    assert_eq!(at("").tangential_offset_cells(), Some(1.95));
    let thin = "[numerics]\ninterface_width = 0.5\n";
    assert_eq!(at(thin).tangential_offset_cells(), None);
    let set = at("[numerics]\ninterface_width = 0.5\ntangential_lubrication = true\ntangential_lubrication_offset = 0.8\n");
    assert_eq!(set.tangential_offset_cells(), Some(0.8));
    let e = error_of("[numerics]\ninterface_width = 0.5\ntangential_lubrication = true\n");
    assert!(
        e.contains("numerics.tangential_lubrication_offset") && e.contains("interface_width = 0.5"),
        "{e}"
    );
    let e = error_of("[numerics]\ntangential_lubrication_offset = -2.0\n");
    assert!(
        e.contains("numerics.tangential_lubrication_offset") && e.contains("-2"),
        "{e}"
    );
    // Rotation adds to the tangential part; alone it is refused, by name.
    let e = error_of("[numerics]\ntangential_lubrication_rotation = true\n");
    assert!(
        e.contains("numerics.tangential_lubrication_rotation")
            && e.contains("numerics.tangential_lubrication = true"),
        "{e}"
    );
    let both =
        at("[numerics]\ntangential_lubrication = true\ntangential_lubrication_rotation = true\n");
    assert!(both.tangential_lubrication_rotation);
}

/// Values that would run but not mean what was asked: each refused by name, with the
/// expectation (found by a battery of bad inputs against the CLI).
#[test]
fn values_that_cannot_mean_what_was_asked_are_refused() {
    for (toml, key, expected) in [
        // A stage or an output interval shorter than one step holds no step.
        (
            "[[stage]]\nname = \"f\"\nduration = 1e-15\n",
            "stage[0].duration",
            "one time step",
        ),
        (
            "[output]\nsnapshot_every = 1e-15\n",
            "output.snapshot_every",
            "one time step",
        ),
        (
            "[numerics]\ndt = 1e-6\n",
            "output.every",
            "numerics.dt = 1e-6",
        ),
        // Profile times in order, each at least its window after the start.
        (
            "[output]\nexistence_times = [3e-6, 1e-6]\n",
            "output.existence_times[1]",
            "increasing",
        ),
        (
            "[output]\nexistence_times = [2e-6, 2e-6]\n",
            "output.existence_times[1]",
            "increasing",
        ),
        (
            "[output]\nexistence_window = 5e-6\nexistence_times = [1e-6]\n",
            "output.existence_times[0]",
            "existence_window",
        ),
        // No drive, no flow: J0 and Rt = ΔP/(μJ) would be 0/0.
        (
            "[drive]\npressure_gradient = 0.0\n",
            "drive.pressure_gradient",
            "nonzero",
        ),
        // The stability bound itself bounded: above 1 by the advection's von Neumann
        // limit √(2 ν dt/h²), 2.546 at d/9 and 0.4 ns in water, 1.131 at d/4.
        (
            "[numerics]\nmax_cfl = 1e6\n",
            "numerics.max_cfl",
            "(0, 2.546]",
        ),
        (
            "[numerics]\nmax_cfl = 1.5\ncells_per_diameter = 4\n",
            "numerics.max_cfl",
            "(0, 1.131]: above 1 the explicit advection is stable only while CFL² ≤ 2 ν dt/h²",
        ),
        // On a grid whose limit is below 1, 1 is still allowed, as before.
        (
            "[numerics]\nmax_cfl = 1.01\ncells_per_diameter = 2\n",
            "numerics.max_cfl",
            "(0, 1.000]",
        ),
        // Beyond random sequential addition's jamming, placement cannot succeed.
        (
            "[particles]\nconcentration = 0.45\n",
            "particles.concentration",
            "jams",
        ),
        // A particle as wide as the periodic section meets its own image.
        (
            "[particles]\ndiameter = 0.8e-6\n[numerics]\ncells_per_diameter = 2\n",
            "particles.diameter",
            "own image",
        ),
        // A membrane thicker than the domain: the thickness is named, not the centre.
        (
            "[membrane]\nthickness = 2e-6\n",
            "membrane.thickness",
            "no thicker than the domain",
        ),
        // A grid no machine holds: refused before any allocation.
        (
            "[numerics]\ncells_per_diameter = 100000\n",
            "numerics.cells_per_diameter",
            "cells",
        ),
    ] {
        let e = error_of(toml);
        assert!(
            e.contains(&format!("`{key}`")) && e.contains(expected),
            "{toml}: {e}"
        );
    }
}

/// The feed region in front of the membrane must hold a particle.
#[test]
fn a_particle_that_does_not_fit_the_feed_region_is_named() {
    let e = error_of(
        "[domain]\nlength = [1.6e-6, 1.6e-6, 1.6e-6]\n[particles]\ndiameter = 0.8e-6\n[numerics]\ncells_per_diameter = 2\n",
    );
    assert!(
        e.contains("`particles.diameter`") && e.contains("feed region"),
        "{e}"
    );
}

/// An empty scenario file is refused (its defaults would be the paper's hours-long run);
/// an override's bad value is blamed on `--set`, a file's on the file; a list's index
/// hint keeps the key that follows.
#[test]
fn empty_files_and_override_errors_name_their_source() {
    let dir = common::fresh_dir("cfg-empty");
    std::fs::create_dir_all(&dir).unwrap();
    let empty = dir.join("empty.toml");
    std::fs::write(&empty, "").unwrap();
    let e = load_scenario(empty.to_str().unwrap(), &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("empty.toml") && e.contains("no keys"), "{e}");
    let e = load_scenario("demo", &["membrane.pores=[1, 1, 1]".into()])
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("scenario --set:"), "{e}");
    assert!(e.contains("`membrane.pores` takes 2 whole numbers"), "{e}");
    let e = load_scenario("demo", &["stage.x.duration=1e-6".into()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("`stage.0.duration`"), "{e}");
}

/// CLI counts are bounded before anything starts.
#[test]
fn cli_counts_are_bounded() {
    for args in [
        &["--threads", "0", "scenarios"][..],
        &["--threads", "100000", "scenarios"],
        &["bench", "--steps", "0", "demo"],
        &["validate", "poiseuille", "--resolution", "1"],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_foulsim"))
            .args(args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("invalid value"), "{args:?}: {stderr}");
    }
}

/// A listed particle's error is its own: a position of two numbers says that three are
/// expected (an untagged enum said only that no variant matched).
#[test]
fn a_listed_particle_with_a_short_position_says_three_numbers() {
    let e = error_of("[particles]\ninitial = [{ position = [0.3e-6, 2e-7] }]\n");
    assert!(
        e.contains("expected an array of length 3") && e.contains("particles.initial"),
        "{e}"
    );
    let s = parse_scenario(
        "[particles]\ninitial = [{ position = [0.3e-6, 2e-7, 2e-7] }]\n",
        &[],
    )
    .unwrap();
    let back = parse_scenario(&s.to_toml(), &[]).unwrap();
    assert_eq!(back.particles.initial, s.particles.initial);
}

/// `report` reads a run whose scenario.toml this version's checks refuse (here an
/// existence time before its window, accepted by earlier versions) as it was written.
#[test]
fn report_reads_a_run_whose_scenario_later_checks_refuse() {
    let dir = common::fresh_dir("cfg-report-old");
    common::foulsim_ok(common::TWO_PARTICLE_RUN, &dir);
    let path = dir.join("scenario.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let old: String = text
        .lines()
        .map(|l| {
            if l.starts_with("existence_window") {
                "existence_window = 2e-6".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert_ne!(
        old, text,
        "the run's scenario sets the window this test changes"
    );
    std::fs::write(&path, old).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_foulsim"))
        .args(["report", dir.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("reporting the run as it was written"),
        "{stderr}"
    );
}
