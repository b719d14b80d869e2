//! The validation cases of `foulsim validate`, at sizes that keep the suite fast.

use foulsim::validation::{clean_membrane, poiseuille, solvers};

#[test]
fn solvers_invert_and_converge() {
    for row in solvers::run() {
        assert!(row.pass, "{row:?}");
    }
}

/// Endless pore at the paper's resolution: Hagen–Poiseuille within the stated tolerance.
#[test]
fn pipe_flux_at_d9_matches_hagen_poiseuille() {
    let (j, reference, steady) = poiseuille::pipe_flux(9);
    assert!(steady);
    let err = (j - reference) / reference;
    assert!(err.abs() < poiseuille::FLUX_TOLERANCE, "error {err:+.4}");
}

/// The plain scheme (1 viscous sub-step, the paper's) puts the wall inside the solid: the
/// pipe flux is far too high, as DESIGN.md §3 measured (+33 % at d/9 with 0.4 ns).
/// Guards the sub-stepping against silently turning off.
#[test]
fn plain_scheme_overestimates_the_pipe_flux() {
    let mut s = poiseuille::pipe_scenario(9);
    s.numerics.viscous_substeps = 1;
    let setup = foulsim::config::setup::Setup::new(s);
    let lx = setup.grid.lengths()[0];
    let endless = foulsim::geometry::MembraneGeometry::new(
        -lx,
        2.0 * lx,
        setup.membrane.radius,
        [1, 1],
        setup.membrane.section,
    );
    let mut model = foulsim::model::Model::with_membrane(setup, endless);
    let (j, _, _) = foulsim::validation::settle(&mut model, 3000);
    let reference = poiseuille::pipe_flux(9).1;
    let err = j / reference - 1.0;
    assert!(err > 0.25 && err < 0.45, "plain-scheme error {err:+.3}");
}

/// The paper's standard membrane at the paper's resolution against Dagan–Weinbaum–
/// Pfeffer with the array's pore interaction: measured +3.9 % (docs/validation.md); the
/// 10 % bound is the issue's.
#[test]
fn clean_membrane_flux_at_d9_within_tolerance_of_dagan() {
    let m = clean_membrane::membrane_flux("clean-dm3", 9, &[]).unwrap();
    assert!(
        m.steady && m.divergence <= 1e-10,
        "steady {}, divergence {:e}",
        m.steady,
        m.divergence
    );
    let err = (m.j0 - m.reference) / m.reference;
    assert!(
        err.abs() < clean_membrane::FLUX_TOLERANCE,
        "error {err:+.3}"
    );
    // The interaction correction must not be what brings it inside: the isolated-pore
    // formula lies below the array one, and J0 sits above both.
    assert!(m.reference > m.isolated && m.j0 > m.reference);
}

/// d/6 is coarse (+9 % against the array reference, +12.6 % against isolated pores):
/// kept to show it, not run by default.
#[test]
#[ignore]
fn clean_membrane_flux_at_d6_within_tolerance_of_dagan() {
    let m = clean_membrane::membrane_flux("clean-dm3", 6, &[]).unwrap();
    let err = (m.j0 - m.reference) / m.reference;
    assert!(
        err.abs() < clean_membrane::FLUX_TOLERANCE,
        "error {err:+.3}"
    );
}
