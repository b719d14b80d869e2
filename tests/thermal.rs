//! Thermal fluctuations: reproducibility of the random stream and equipartition of the
//! fluid (the full checks with error bars are `foulsim validate fluid-variance` and
//! `diffusion`).

use foulsim::config::{load_scenario, setup::Setup};
use foulsim::coupling::placement::initial_particles;
use foulsim::model::Model;
use foulsim::validation::fluid_variance;

/// A small filtration run with particles and noise: demo's membrane at d/4 with the feed
/// suspension, 15 steps of two viscous sub-steps (so that the projection after the
/// intermediate one runs too), on `threads` threads. Returns the velocity and the
/// particles.
fn noisy_run(threads: usize, seed: u64) -> (Vec<f64>, Vec<[f64; 3]>) {
    let s = load_scenario(
        "demo",
        &[
            "fluid.thermal_fluctuations=true".into(),
            "particles.concentration=0.05".into(),
            "numerics.viscous_substeps=2".into(),
            format!("seed={seed}"),
        ],
    )
    .unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let particles = initial_particles(&s).unwrap();
        assert!(particles.len() > 3);
        let mut model = Model::with_particles(Setup::new(s), particles);
        for _ in 0..15 {
            model.step(1.0);
        }
        let positions = model.particles().iter().map(|p| p.position).collect();
        (model.fluid.velocity.u.clone(), positions)
    })
}

/// Same seed: the same run bit for bit on one thread and on two; another seed differs.
#[test]
fn same_seed_same_run_whatever_the_thread_count() {
    let (u1, p1) = noisy_run(1, 7);
    let (u2, p2) = noisy_run(2, 7);
    assert!(u1 == u2, "the velocity differs between 1 and 2 threads");
    assert!(p1 == p2, "the particles differ between 1 and 2 threads");
    let (u3, p3) = noisy_run(2, 8);
    assert!(u1 != u3 && p1 != p3, "another seed gave the same run");
}

/// Fluid at rest with noise in a periodic 12³ box at d/6: each component's variance per
/// cell is (2/3)(1 − 1/N) kT/(ρΔV), and S(k) is 1 on every shell (600 steps: the error
/// bars are ~0.3 % on the variance, a few % on the outer shells).
#[test]
fn periodic_fluid_obeys_equipartition() {
    let r = fluid_variance::measure(6, 2.0, 600, true, 3, &[]).unwrap();
    for v in &r.variance {
        assert!(
            (v.mean / r.reference - 1.0).abs() < 0.03 + 2.0 * v.error / r.reference,
            "{} ± {} vs {}",
            v.mean,
            v.error,
            r.reference
        );
    }
    for s in &r.shells {
        let e = s.structure_factor;
        assert!(
            (e.mean - 1.0).abs() < 0.03 + 3.0 * e.error,
            "shell {}: S = {} ± {}",
            s.shell,
            e.mean,
            e.error
        );
    }
}

/// A box bounded in x (the feed and permeate faces of a run): the interior keeps the
/// periodic box's (2/3) kT/(ρΔV), and the end faces of u, each half a cell, twice that
/// (the discrete fluctuation–dissipation balance with the boundary rows; 14³ at d/9, noise
/// only, Stokes, 1000 steps after 100).
#[test]
fn bounded_box_has_half_cells_at_the_ends() {
    use foulsim::config::Scenario;
    use foulsim::constants::BOLTZMANN;
    use foulsim::fluid::{FluidSolver, RigidForcing};
    use foulsim::grid::Grid;
    let mut s = Scenario::default();
    s.numerics.cells_per_diameter = 9;
    s.fluid.thermal_fluctuations = true;
    let setup = Setup::new(s.clone());
    let h = setup.scales.h;
    let n = 14;
    let g = Grid::new(n, n, n, h);
    let mut params = setup.fluid_params();
    params.advection = false;
    let mut fluid = FluidSolver::new(g.clone(), params);
    let forcing = RigidForcing::none(&g);
    let unit = BOLTZMANN * s.fluid.temperature / (s.fluid.density * h.powi(3));
    for _ in 0..100 {
        fluid.step(0.0, &forcing);
    }
    let plane = g.plane_len();
    let steps = 1000;
    let mut u2 = vec![0.0; n + 1];
    for _ in 0..steps {
        fluid.step(0.0, &forcing);
        for (i, acc) in u2.iter_mut().enumerate() {
            let p = &fluid.velocity.u[i * plane..(i + 1) * plane];
            *acc += p.iter().map(|x| x * x).sum::<f64>() / (plane * steps) as f64 / unit;
        }
    }
    let interior = u2[4..=n - 4].iter().sum::<f64>() / (n - 7) as f64;
    assert!(
        (interior / (2.0 / 3.0) - 1.0).abs() < 0.02,
        "interior {interior}"
    );
    for end in [u2[0], u2[n]] {
        assert!((end / (4.0 / 3.0) - 1.0).abs() < 0.04, "end face {end}");
    }
}

/// One free sphere in a periodic 3d box at d/6, moved only by the fluid's noise: its
/// kinetic temperature and diffusion coefficient against the references of
/// `validate diffusion` (10 % and 15 % plus two standard errors; 7000 steps).
#[test]
fn free_sphere_is_brownian() {
    use foulsim::validation::diffusion;
    let r = diffusion::measure(6, 3.0, 7000, 2, &[]).unwrap();
    let t = r.velocity_variance;
    let t_ref = r.velocity_variance_reference;
    assert!(
        (t.mean / t_ref - 1.0).abs() < 0.10 + 2.0 * t.error / t_ref,
        "⟨V²⟩ = {} ± {} vs {t_ref}",
        t.mean,
        t.error
    );
    let d = r.diffusion;
    let d_ref = r.diffusion_reference;
    assert!(
        (d.mean / d_ref - 1.0).abs() < 0.15 + 2.0 * d.error / d_ref,
        "D = {} ± {} vs {d_ref}",
        d.mean,
        d.error
    );
}
