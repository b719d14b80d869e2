//! The coupling of particles and fluid: profiles on the grid, momentum bookkeeping, and a
//! free particle carried by the membrane flow.

use foulsim::config::{ParticleIntegrator, Scenario};
use foulsim::coupling::{Coupling, ParticleProfiles};
use foulsim::fluid::{FluidParams, FluidSolver, PressureScheme, RigidForcing};
use foulsim::grid::{Grid, Location};
use foulsim::particles::{Interactions, Particle, ParticleSystem, Terms};
use foulsim::vec3::{sub, V3};

mod common;

/// A box 16d long in x (walls far from the particle), 4d × 4d periodic, at d/6.
fn setup(velocity: V3, omega: V3) -> (FluidSolver, Coupling, RigidForcing) {
    setup_projecting(velocity, omega, false)
}

/// The same, with or without a projection after the intermediate forcing.
fn setup_projecting(
    velocity: V3,
    omega: V3,
    project_substeps: bool,
) -> (FluidSolver, Coupling, RigidForcing) {
    let d = Scenario::default().particles.diameter;
    let h = d / 6.0;
    // Off the grid's symmetry points, so the first moments do not vanish by accident.
    let centre = [8.03 * d, 2.01 * d, 1.97 * d];
    let g = Grid::new(96, 24, 24, h);
    setup_on(
        g,
        [16.0 * d, 4.0 * d, 4.0 * d],
        centre,
        velocity,
        omega,
        project_substeps,
    )
}

/// One free sphere (contact forces only) centred at `centre` in the fluid at rest on
/// grid `g` of side lengths `box_len`, at the paper's fluid and time step, no noise.
fn setup_on(
    g: Grid,
    box_len: [f64; 3],
    centre: V3,
    velocity: V3,
    omega: V3,
    project_substeps: bool,
) -> (FluidSolver, Coupling, RigidForcing) {
    let s = Scenario::default();
    let d = s.particles.diameter;
    let params = FluidParams {
        density: 1000.0,
        kinematic_viscosity: 1e-6,
        dt: 0.4e-9,
        substeps: 2,
        project_substeps,
        solid_iterations: 0,
        pressure_scheme: PressureScheme::Incremental,
        thermal_energy: 0.0,
        seed: 1,
        advection: true,
    };
    let fluid = FluidSolver::new(g.clone(), params);
    let membrane = RigidForcing::none(&g);
    let mut it = Interactions::from_scenario(&s);
    it.terms = Terms::CONTACT_ONLY;
    let mut p = Particle::new(0, 0.5 * d, s.particles.density, centre, velocity);
    p.angular_velocity = omega;
    let system = ParticleSystem::new(
        vec![p],
        it,
        None,
        box_len,
        ParticleIntegrator::Verlet,
        s.numerics.particle_safety(),
    );
    let coupling = Coupling::new(&g, system, &membrane, g.h);
    (fluid, coupling, membrane)
}

fn fluid_momentum(f: &FluidSolver) -> V3 {
    let h3 = f.grid.h.powi(3) * f.params.density;
    [
        f.velocity.u.iter().sum::<f64>() * h3,
        f.velocity.v.iter().sum::<f64>() * h3,
        f.velocity.w.iter().sum::<f64>() * h3,
    ]
}

/// Along the periodic directions y and z nothing but the coupling moves momentum (the no-slip
/// walls at the x ends are 37 cells beyond the profile's edge; the implicit viscous solve
/// reaches them with e^{−37 h/√(ντ/2)} ≈ 1e-27): per step,
/// Δ(ρ∫v) + M ΔV = ρ Σ w (ΔV + ΔΩ × arm), to round-off. (At 8d the walls took 1e-9.)
#[test]
fn coupled_step_conserves_momentum() {
    for project_substeps in [false, true] {
        conserves_momentum(project_substeps);
    }
}

fn conserves_momentum(project_substeps: bool) {
    let (mut fluid, mut coupling, membrane) =
        setup_projecting([0.0, 0.3, -0.2], [2e6, -1e6, 3e6], project_substeps);
    for _ in 0..3 {
        let p0 = fluid_momentum(&fluid);
        let (v0, w0) = {
            let p = &coupling.system.particles[0];
            (p.velocity, p.angular_velocity)
        };
        coupling.step(&mut fluid, &membrane, 0.0);
        let p1 = fluid_momentum(&fluid);
        let p = &coupling.system.particles[0];
        let (dv, dw) = (sub(p.velocity, v0), sub(p.angular_velocity, w0));
        let inner = coupling.profiles.rigid_momentum(0, dv, dw);
        let rho_h3 = 1000.0 * fluid.grid.h.powi(3);
        for c in 1..3 {
            let imbalance = (p1[c] - p0[c]) + p.mass * dv[c] - rho_h3 * inner[c];
            let scale = (p.mass * dv[c]).abs();
            assert!(scale > 0.0);
            assert!(
                imbalance.abs() < 1e-12 * scale,
                "project_substeps {project_substeps}, component {c}: imbalance {imbalance:e} of {scale:e}"
            );
        }
    }
}

/// In a box periodic in x as well (no ends, no membrane) the drive is the only source of
/// x momentum, and it puts in ρ b L³ per unit time whatever the sphere does: the fluid
/// takes b on 1 − φ of each face, the sphere its share of the rest. Per step, to
/// round-off: Δ(ρ∫u) + M ΔV_x − ρ Σ w ΔV_x = ρ b Δt L³. (With the drive on the sphere's
/// own volume V_p instead of its share, the input fell short by ρ b Δt (V_grid − V_p),
/// 0.22 % of it here.)
#[test]
fn the_drive_puts_in_its_whole_momentum() {
    let d = Scenario::default().particles.diameter;
    let h = d / 6.0;
    let side = 4.0 * d;
    let (mut fluid, mut coupling, membrane) = setup_on(
        Grid::periodic(24, 24, 24, h),
        [side; 3],
        [2.03 * d, 2.01 * d, 1.97 * d],
        [0.1, 0.02, 0.0],
        [1e6, 0.0, -2e6],
        true,
    );
    let (g, dt) = (fluid.grid.clone(), fluid.params.dt);
    // The paper's drive, 320 kPa over 1.6 µm, per unit density.
    let b = 2e11 / 1000.0;
    let rho_h3 = 1000.0 * h.powi(3);
    let faces = g.distinct_planes(Location::FaceX) * g.plane_len();
    let momentum = |f: &FluidSolver| f.velocity.u[..faces].iter().sum::<f64>() * rho_h3;
    let input = 1000.0 * b * dt * side.powi(3);
    for _ in 0..3 {
        let p0 = momentum(&fluid);
        let (v0, w0) = {
            let p = &coupling.system.particles[0];
            (p.velocity, p.angular_velocity)
        };
        coupling.step(&mut fluid, &membrane, b);
        let p = &coupling.system.particles[0];
        let (dv, dw) = (sub(p.velocity, v0), sub(p.angular_velocity, w0));
        let inner = coupling.profiles.rigid_momentum(0, dv, dw);
        let gained = momentum(&fluid) - p0 + p.mass * dv[0] - rho_h3 * inner[0];
        assert!(
            (gained / input - 1.0).abs() < 1e-9,
            "gained {gained:e} of the drive's {input:e}"
        );
    }
}

/// ∫ φ dV of the tanh profile of a sphere is (4π/3) a³ (1 + π² ξ² / (4 a²)) (Sommerfeld's
/// expansion of the Fermi-like step; the grid's sampling error is far below 1 %).
#[test]
fn profile_volume_is_the_smoothed_sphere() {
    let (fluid, coupling, membrane) = setup([0.0; 3], [0.0; 3]);
    let g = fluid.grid.clone();
    let mut profiles = ParticleProfiles::new(&g);
    let mut forcing = coupling.forcing.clone();
    profiles.build(&g, &coupling.system.particles, g.h, &membrane, &mut forcing);
    let a = coupling.system.particles[0].radius;
    let xi = g.h;
    let expected = 4.0 / 3.0
        * std::f64::consts::PI
        * a.powi(3)
        * (1.0 + std::f64::consts::PI.powi(2) * xi * xi / (4.0 * a * a));
    for c in 0..3 {
        let v = profiles.volume(&g, 0, c);
        assert!(
            (v / expected - 1.0).abs() < 0.01,
            "component {c}: {v:e} vs {expected:e}"
        );
    }
    // Cost follows the particle's volume: faces within a + 5ξ only.
    let reach = a + foulsim::coupling::profile::PARTICLE_PROFILE_REACH * xi;
    let ball = 4.0 / 3.0 * std::f64::consts::PI * reach.powi(3) / g.h.powi(3);
    assert!((profiles.len(0) as f64) < 3.0 * ball * 1.1);
}

/// The `pore-entry` case at d/6 (the default d/9 runs in `foulsim validate`).
#[test]
fn released_sphere_enters_the_pore() {
    let (t, contacts, ratio) = foulsim::validation::pore_entry::release(6, &[]).unwrap();
    assert!(t.is_finite() && t < 0.5e-6, "entry time {t}");
    assert_eq!(contacts, 0);
    assert!(ratio < 1.0, "off-axis ratio {ratio}");
}

/// A free sphere in the open feed moves with the fluid. There the pressure is level (its
/// drop is across the membrane), so the drive's push on the sphere and the force of ∇p'
/// on it cancel, as they do on the fluid it displaces, when both act on the same volume:
/// the profile's. With the drive on the sphere's own volume V_p instead, it lagged the
/// flow by (V_grid − V_p) D over its drag, 5.6 % of it at d/4 (V_grid/V_p = 1 +
/// π²ξ²/(4a²) = 1.62), 2.4 % at d/6. No noise; one sphere 3.5d before the feed face, off the pore's
/// axis, where the approach flow's unevenness (e^{−2π x/L_y}) is below 1 %; its mean
/// drift over 0.5–1 µs against the mean flux: within 1 % (measured −0.3 % at d/4).
#[test]
fn free_sphere_in_the_feed_moves_with_the_flow() {
    let dir = common::fresh_dir("feed-drift");
    std::fs::create_dir_all(&*dir).unwrap();
    let scenario = dir.join("drift.toml");
    std::fs::write(
        &scenario,
        r#"name = "feed-drift"
[domain]
length = [1.6e-6, 0.4e-6, 0.4e-6]
[numerics]
cells_per_diameter = 4
[fluid]
thermal_fluctuations = false
[particles]
initial = [{ position = [2.5e-7, 1.0e-7, 1.0e-7], velocity = [0.0, 0.0, 0.0] }]
[membrane]
pore_diameter = 300e-9
pores = [1, 1]
[[stage]]
name = "filtration"
duration = 1.0e-6
pressure_factor = 0.1
feed = false
[output]
every = 0.05e-6
"#,
    )
    .unwrap();
    let out = dir.join("out");
    common::foulsim_ok(&["run", scenario.to_str().unwrap()], &out);
    let column = |file: &str, name: &str| -> Vec<(f64, f64)> {
        let mut rd = csv::Reader::from_path(out.join(file)).unwrap();
        let at = rd
            .headers()
            .unwrap()
            .iter()
            .position(|h| h == name)
            .unwrap();
        rd.records()
            .map(|r| {
                let r = r.unwrap();
                (r[0].parse().unwrap(), r[at].parse().unwrap())
            })
            .filter(|&(t, _): &(f64, f64)| t > 0.5e-6 - 1e-12)
            .collect()
    };
    let flux = column("timeseries.csv", "flux_mean");
    let x = column("particles.csv", "x");
    // flux_mean is the mean over each row's interval: the rows after 0.5 µs cover it.
    let rows = &flux[1..];
    let j = rows.iter().map(|r| r.1).sum::<f64>() / rows.len() as f64;
    let (first, last) = (x[0], x[x.len() - 1]);
    let drift = (last.1 - first.1) / (last.0 - first.0);
    let lag = 1.0 - drift / j;
    assert!(
        lag.abs() < 0.01,
        "drift {drift} m/s against J {j} m/s: lag {lag}"
    );
}

/// `"random"` fills the feed region at the set concentration without overlap, the same
/// way for the same seed.
#[test]
fn random_initial_suspension() {
    use foulsim::coupling::placement::initial_particles;
    let s = foulsim::config::load_scenario("clean-dm3", &["particles.concentration=0.05".into()])
        .unwrap();
    let a = 0.5 * s.particles.diameter;
    let ps = initial_particles(&s).unwrap();
    let feed = s.membrane.center_x - 0.5 * s.membrane.thickness;
    let volume = feed * s.domain.length[1] * s.domain.length[2];
    let fraction = ps.len() as f64 * 4.0 / 3.0 * std::f64::consts::PI * a.powi(3) / volume;
    assert!((fraction - 0.05).abs() < 0.003, "{fraction}");
    for (i, p) in ps.iter().enumerate() {
        assert!(p.position[0] >= a && p.position[0] <= feed - a);
        for q in &ps[..i] {
            let s = foulsim::particles::neighbours::separation(
                p.position,
                q.position,
                [s.domain.length[1], s.domain.length[2]],
            );
            assert!(foulsim::vec3::norm(s) >= 2.0 * a);
        }
    }
    assert_eq!(ps, initial_particles(&s).unwrap());
}

/// The simple-cubic array at d/6 in the smallest box (L = 4d, 24³ cells): K against
/// Hasimoto/Sangani–Acrivos. `foulsim validate drag` measures −6.0 % at d/6 (−1.85 % at
/// d/9): a coarse interface makes the sphere look smaller. 10 %: the d/6 check guards
/// the sign and size of that error, not the d/9 accuracy (which validate checks at 5 %).
#[test]
fn array_drag_at_coarse_resolution() {
    use foulsim::references::simple_cubic_drag;
    let r = foulsim::validation::drag::array_drag(6, 4.0, &[]).unwrap();
    assert!(r.settled);
    let err = r.k / simple_cubic_drag(r.concentration) - 1.0;
    assert!(err.abs() < 0.10, "K error {err}");
}

/// The same array with a half-cell interface (`--set numerics.interface_width=0.5`, its
/// own sub-steps following): docs/numerics.md measures +0.27 % at d/6 against −6.2 % at
/// ξ = h (with the drive on the sphere's own volume; its share adds 0.06 % and 0.2 %).
/// 2 %: what the thinner interface claims, the size of d/9's error at ξ = h.
#[test]
fn array_drag_with_a_half_cell_interface() {
    use foulsim::references::simple_cubic_drag;
    let sets = ["numerics.interface_width=0.5".to_string()];
    let r = foulsim::validation::drag::array_drag(6, 4.0, &sets).unwrap();
    assert!(r.settled);
    let err = r.k / simple_cubic_drag(r.concentration) - 1.0;
    assert!(err.abs() < 0.02, "K error {err}");
}

/// A sphere's drag does not depend on where it sits in its cell: the SC array (L = 4d,
/// d/6) at six sub-cell positions of its centre, with the half-cell interface, whose
/// ripple is the larger (measured: 0.37 % of K at d/6, 0.18 % at d/9; at ξ = h 0.02 % and
/// below 0.01 %). 1 %: `drag`'s tolerance on this spread.
#[test]
fn array_drag_does_not_depend_on_the_subcell_position() {
    use foulsim::validation::drag::{spread, subcell_drags, SUBCELL_SPREAD_TOLERANCE};
    let sets = ["numerics.interface_width=0.5".to_string()];
    let drags = subcell_drags(6, 4.0, &sets).unwrap();
    let s = spread(&drags);
    assert!(s < SUBCELL_SPREAD_TOLERANCE, "spread {s}: {drags:?}");
}

/// Where a sphere's profile does not reach its own image (d/4, L = 4d), a lattice of 2³
/// spheres is the same array as one sphere in its unit cell: the same K to the runs'
/// convergence (1e-5 per check).
#[test]
fn lattice_of_eight_is_the_same_array_as_one_sphere() {
    use foulsim::validation::drag::lattice_drag;
    let one = lattice_drag(4, 4.0, 1, &[]).unwrap();
    let eight = lattice_drag(4, 4.0, 2, &[]).unwrap();
    assert!(one.settled && eight.settled);
    assert!((eight.concentration / one.concentration - 1.0).abs() < 1e-12);
    let diff = eight.k / one.k - 1.0;
    assert!(diff.abs() < 1e-4, "K {} against {}", eight.k, one.k);
}

/// The simple-cubic array at a deposit-like density (L = 4d/3, c = 0.221; 3³, 2³, 2³
/// spheres, so that neighbours are distinct particles) at d/6, d/9 and d/12 (24³, 24³, 32³
/// cells): K is far low at these resolutions (`foulsim validate drag`: −21.6, −10.1,
/// −6.0 %), but converges at about second order on Hasimoto/Sangani–Acrivos (within 1 %
/// of Zick & Homsy here): the extrapolated K within 3 %, the order within 1.5 … 2.5, and
/// each finer grid closer.
#[test]
fn dense_array_drag_converges_on_the_series() {
    use foulsim::references::simple_cubic_drag;
    use foulsim::validation::drag::{
        dense_array_drags, extrapolate_runs, DENSE_BOX, EXTRAPOLATED_TOLERANCE,
    };
    let runs = dense_array_drags(&[]).unwrap();
    assert!(runs.iter().all(|(_, r)| r.settled));
    let reference = simple_cubic_drag(runs[0].1.concentration);
    let errors: Vec<f64> = runs.iter().map(|(_, r)| r.k / reference - 1.0).collect();
    assert!(
        errors[0] < errors[1] && errors[1] < errors[2] && errors[2] < 0.0,
        "errors {errors:?}"
    );
    let (k_inf, order) = extrapolate_runs(&runs).unwrap();
    assert!((1.5..2.5).contains(&order), "order {order}");
    let err = k_inf / reference - 1.0;
    assert!(
        err.abs() < EXTRAPOLATED_TOLERANCE,
        "extrapolated K error {err}"
    );
    // Why the lattice: one sphere in the 8³ cell at d/6 meets its own image, keeps only
    // the nearest image's φ in the gaps, and comes out lower still.
    let one = foulsim::validation::drag::lattice_drag(6, DENSE_BOX, 1, &[]).unwrap();
    assert!(one.settled);
    assert!(
        one.k < 0.98 * runs[0].1.k,
        "one sphere {} against the lattice {}",
        one.k,
        runs[0].1.k
    );
}

/// A random array of held spheres (an equilibrium hard-sphere arrangement, seed 1,
/// c = 0.303, 37 spheres in a 4d cube) at d/6, d/9 and d/12 (24³, 36³, 48³ cells): each
/// finer grid closer to the random-array drag of van der Hoef et al. (2005), from below,
/// and the extrapolation on it. `foulsim validate random-array` measures −28, −16 and
/// −10.5 % for this arrangement and an extrapolated −0.4 %; seeds 1–3 give extrapolated
/// K 10.16, 10.14 and 10.83, a standard deviation of 3.9 % for one arrangement. So the
/// tolerance is the fits' spread (6 %) plus two such deviations: 14 %.
#[test]
fn random_array_drag_converges_on_the_fit() {
    use foulsim::references::{random_array_drag, RANDOM_ARRAY_FIT_SPREAD};
    use foulsim::validation::random_array::{seeded, RESOLUTIONS};
    let s = seeded(0.3, 1, &RESOLUTIONS, &[]).unwrap();
    assert!(s.runs.iter().all(|(_, r)| r.settled));
    let reference = random_array_drag(s.runs[0].1.concentration);
    let errors: Vec<f64> = s.runs.iter().map(|(_, r)| r.k / reference - 1.0).collect();
    assert!(
        errors[0] < errors[1] && errors[1] < errors[2] && errors[2] < 0.0,
        "errors {errors:?}"
    );
    let (k_inf, order) = s.extrapolated.unwrap();
    assert!((1.0..2.5).contains(&order), "order {order}");
    let err = k_inf / reference - 1.0;
    let one_arrangement = 0.039;
    assert!(
        err.abs() < RANDOM_ARRAY_FIT_SPREAD + 2.0 * one_arrangement,
        "extrapolated K error {err}"
    );
}

/// A sphere spun in the periodic box at d/6: the torque against 8πμa³Ω/(1 − c), 5 %
/// (validate measures +0.7 % at d/6, +1.7 % at d/9).
#[test]
fn spun_sphere_torque_at_coarse_resolution() {
    use foulsim::references::periodic_rotation_torque_factor;
    let (t, c, settled) = foulsim::validation::torque::spun_sphere(6, 4.0, &[]).unwrap();
    assert!(settled);
    let err = t / periodic_rotation_torque_factor(c) - 1.0;
    assert!(err.abs() < 0.05, "torque error {err}");
}

/// A sphere pinned 0.3a from a solid wall under constant force, d/6 (36³ cells), with
/// the lubrication correction at the scenario's defaults: λ = F/(6πμaU) against Brenner.
/// The grid alone is 32 % low here; `validate wall-approach` measures the corrected λ at
/// d/9 within 4 % at every gap. 15 %: d/6 is coarser than the defaults were fitted at.
#[test]
fn pinned_sphere_near_a_wall_with_lubrication() {
    use foulsim::references::brenner_wall_drag;
    use foulsim::validation::wall_approach::approach_at;
    let r = approach_at(6, true, &[0.3], &[]).unwrap();
    let err = r.lambda[0] / brenner_wall_drag(0.3) - 1.0;
    assert!(err.abs() < 0.15, "λ error {err}");
}

/// The same at a half-cell interface (`numerics.interface_width = 0.5`), 0.2a from the
/// wall: the offset ε follows the interface (0.19 cells, fitted at d/9). Measured at d/6:
/// the grid alone −20.4 %, with ε = 0.19 −2.0 %, with ξ = h's 0.55 +15.9 %. 10 %: the
/// issue's tolerance for the approach, which ξ = h's offset would fail here.
#[test]
fn pinned_sphere_near_a_wall_with_a_half_cell_interface() {
    use foulsim::references::brenner_wall_drag;
    use foulsim::validation::wall_approach::approach_at;
    let sets = ["numerics.interface_width=0.5".to_string()];
    let r = approach_at(6, true, &[0.2], &sets).unwrap();
    assert!(r.settled[0]);
    let err = r.lambda[0] / brenner_wall_drag(0.2) - 1.0;
    assert!(err.abs() < 0.10, "λ error {err}");
}
