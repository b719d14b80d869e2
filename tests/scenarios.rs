//! Every built-in scenario parses, validates and steps (at reduced resolution), and the
//! projection leaves max|∇·v| h / max|v| ≤ 1e-10 after every step.

use foulsim::config::{builtin::BUILTINS, load_scenario, setup::Setup};
use foulsim::grid::Location;
use foulsim::model::Model;
use foulsim::operators::relative_divergence;

#[test]
fn builtins_step_and_stay_divergence_free() {
    for (name, _, _) in BUILTINS {
        // Without the noise: the pores' fluxes are then equal by symmetry. A CFL bound of
        // 1, which every grid allows: paper-backwash's 1.5 is above d/4's stability limit.
        let s = load_scenario(
            name,
            &[
                "numerics.cells_per_diameter=4".into(),
                "fluid.thermal_fluctuations=false".into(),
                "numerics.max_cfl=1.0".into(),
            ],
        )
        .unwrap();
        let mut model = Model::new(Setup::new(s));
        let mut scratch = model.fluid.grid.zeros(Location::Center);
        for _ in 0..5 {
            model.step(1.0);
            let div = relative_divergence(&model.fluid.grid, &model.fluid.velocity, &mut scratch);
            // Direct solves: round-off of a few ulps times the grid size.
            assert!(div <= 1e-10, "{name}: relative divergence {div:e}");
        }
        let (j, per_pore) = model.flux();
        assert!(j > 0.0 && j.is_finite(), "{name}: flux {j}");
        // The 2 × 2 pores are equivalent by symmetry: equal fluxes to round-off.
        for p in &per_pore {
            assert!((p - j).abs() <= 1e-9 * j, "{name}: {per_pore:?}");
        }
    }
}

#[test]
fn flow_is_the_same_through_every_plane() {
    let s = load_scenario("clean-dm3", &["numerics.cells_per_diameter=4".into()]).unwrap();
    let mut model = Model::new(Setup::new(s));
    for _ in 0..20 {
        model.step(1.0);
    }
    let q0 = model.fluid.plane_flow(0);
    for i in 1..=model.fluid.grid.nx {
        let q = model.fluid.plane_flow(i);
        assert!((q - q0).abs() <= 1e-10 * q0.abs(), "plane {i}: {q} vs {q0}");
    }
}

#[test]
fn reversed_drive_reverses_the_flow() {
    // Stokes flow is linear and the clean membrane symmetric under x → Lx − x: at this low
    // Re (0.3) the flux under −1× pressure is the negative of the flux under +1× to within
    // the advective nonlinearity (well under 1 %).
    let flux_at = |factor: f64| {
        let s = load_scenario("clean-dm3", &["numerics.cells_per_diameter=4".into()]).unwrap();
        let mut model = Model::new(Setup::new(s));
        for _ in 0..100 {
            model.step(factor);
        }
        model.flux().0
    };
    let (fwd, back) = (flux_at(1.0), flux_at(-1.0));
    assert!(fwd > 0.0 && back < 0.0);
    assert!(((fwd + back) / fwd).abs() < 0.01, "{fwd} vs {back}");
}
