//! Particle dynamics on its own: the `foulsim validate` particle cases at their defaults,
//! the 1000-particle deposit, and `foulsim dlvo`'s outputs.

use foulsim::config::ParticleIntegrator;
use foulsim::particles::deposit::{deposit_system, run_deposit, LOAD};
use foulsim::validation::{hertz, run_case, Options};

mod common;

fn assert_case_passes(name: &str) {
    let rows = run_case(name, &Options::default()).unwrap();
    assert!(!rows.is_empty());
    for r in rows {
        assert!(
            r.pass,
            "{}: {} = {:e}, reference {:e}, error {:e} > {:e}",
            r.case, r.quantity, r.measured, r.reference, r.rel_error, r.tolerance
        );
    }
}

#[test]
fn hertz_collisions_match_contact_time_energy_and_restitution() {
    assert_case_passes("hertz");
}

#[test]
fn dlvo_forces_are_the_derivatives_of_the_energies() {
    assert_case_passes("dlvo");
}

#[test]
fn friction_decelerates_then_the_sphere_rolls() {
    assert_case_passes("friction");
}

#[test]
fn rolling_resistance_stops_a_rolling_sphere_and_holds_it() {
    assert_case_passes("rolling");
}

#[test]
fn rim_bounces_along_its_normal_and_distance_is_exact() {
    assert_case_passes("rim");
}

/// The paper's scheme (Euler velocities, Crank–Nicolson positions) is first order: it
/// gains energy in an elastic Hertz collision, Verlet does not (docs/physics.md).
#[test]
fn paper_integrator_drifts_where_verlet_conserves() {
    let verlet = hertz::collide(1.0, 1.0, ParticleIntegrator::Verlet);
    let paper = hertz::collide(1.0, 1.0, ParticleIntegrator::Paper);
    let (ev, ep) = (
        (verlet.energy_ratio - 1.0).abs(),
        (paper.energy_ratio - 1.0).abs(),
    );
    assert!(ev < 1e-3, "Verlet energy error {ev:e}");
    assert!(ep > 3.0 * ev, "paper {ep:e} against Verlet {ev:e}");
}

/// DESIGN/issue: 1000 particles pressed on the membrane by 1 nN each settle over 10 000
/// sub-steps with no overlap beyond 1 % of the radius and none through the solid.
#[test]
fn thousand_particles_settle_into_a_deposit() {
    let mut sys = deposit_system(1000);
    let r = run_deposit(&mut sys, 10_000);
    assert!(
        r.max_overlap < 0.01,
        "overlap {:.4} of the radius",
        r.max_overlap
    );
    assert_eq!(r.max_inside_solid, 0);
    assert_eq!(r.past_feed_face, 0);
    // Supported: free particles would move at the terminal LOAD / (6πμa) ≈ 1.06 m/s.
    let terminal = LOAD / (6.0 * std::f64::consts::PI * 1e-3 * 50e-9);
    assert!(
        r.max_speed_end < 0.2 * terminal,
        "still moving at {} m/s",
        r.max_speed_end
    );
    assert!(r.contacts_end >= 1000, "{} contacts", r.contacts_end);
}

#[test]
fn dlvo_command_writes_csv_png_and_json() {
    let dir = common::fresh_dir("dlvo");
    let out = common::foulsim_ok(&["dlvo", "--json"], &dir);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let debye = v["debye_length"].as_f64().unwrap();
    assert!((debye - 30.5e-9).abs() < 0.2e-9, "{debye}");
    for key in ["barrier_pp_kT", "barrier_pm_kT"] {
        assert!(v[key].as_f64().unwrap() > 0.0, "{key}: {v}");
    }
    for key in ["barrier_pp_gap", "barrier_pm_gap"] {
        let h = v[key].as_f64().unwrap();
        assert!(h > 0.4e-9 && h < 5.0 * debye, "{key}: {h}");
    }
    let csv = std::fs::read_to_string(dir.join("dlvo.csv")).unwrap();
    assert!(csv.starts_with("gap_m,pp_edl_kT,pp_vdw_kT,pp_total_kT,pm_edl_kT"));
    assert_eq!(
        csv.lines().count(),
        1 + foulsim::particles::dlvo_profile::POINTS
    );
    let png = std::fs::read(dir.join("dlvo.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
}

/// `numerics.tangential_lubrication`: a sphere sliding along the feed face at a 2 nm gap
/// feels −ζ_t v_t along the face (and the same normal force as without); off, none.
#[test]
fn tangential_lubrication_resists_sliding_along_the_face_only_when_enabled() {
    use foulsim::config::Scenario;
    use foulsim::particles::system::{ParticleSystem, Terms};
    use foulsim::particles::Particle;
    let mut s = Scenario::default();
    let a = 0.5 * s.particles.diameter;
    let face = s.membrane.center_x - 0.5 * s.membrane.thickness;
    // Over solid: between the pores (the corner of the pore lattice's cell).
    let position = [face - a - 2e-9, 1e-9, 1e-9];
    let velocity = [0.0, 1.0, 0.0];
    let terms = Terms {
        lubrication: true,
        ..Terms::CONTACT_ONLY
    };
    let force = |on: bool, s: &mut Scenario| {
        s.numerics.tangential_lubrication = on;
        let p = Particle::new(0, a, s.particles.density, position, velocity);
        let mut sys = ParticleSystem::with_terms(s, vec![p], terms);
        sys.compute_forces(1e-12);
        (
            sys.particles[0].force,
            sys.interactions.tangential_resistance(a, None, 2e-9),
        )
    };
    let (off, _) = force(false, &mut s);
    let (on, zeta) = force(true, &mut s);
    assert_eq!(off[1], 0.0);
    assert!(zeta > 0.0);
    assert!(
        (on[1] / (-zeta * velocity[1]) - 1.0).abs() < 1e-12,
        "{on:?}"
    );
    assert_eq!(on[0], off[0]);
    assert_eq!(on[2], 0.0);
}

/// The particle–particle branch of the rolling spring: two touching spheres, one spun
/// about an axis in the contact plane. Each sphere's tangential torque is −a (n × F_t)
/// for both (equal radii), so the difference of their torques is twice the rolling
/// torque on the first: it opposes the relative rolling, and it is zero when both spin
/// alike (no relative rolling) or with the rolling resistance off.
#[test]
fn rolling_spring_between_particles_opposes_their_relative_rolling() {
    use foulsim::config::Scenario;
    use foulsim::particles::{Particle, ParticleSystem, Terms};
    let torque_difference = |mu_r: f64, spin2: f64| {
        let mut s = Scenario::default();
        s.particles.rolling_friction = mu_r;
        let a = 0.5 * s.particles.diameter;
        let overlap = 0.2e-9;
        // In the feed region, far from the membrane (its feed face is at 0.6 µm).
        let c = [0.2e-6, 0.4e-6, 0.4e-6];
        let mut p1 = Particle::new(0, a, s.particles.density, c, [0.0; 3]);
        let mut p2 = Particle::new(1, a, s.particles.density, c, [0.0; 3]);
        p2.position[0] += 2.0 * a - overlap;
        p1.angular_velocity = [0.0, 0.0, 1e6];
        p2.angular_velocity = [0.0, 0.0, spin2];
        let mut sys = ParticleSystem::with_terms(&s, vec![p1, p2], Terms::CONTACT_ONLY);
        sys.compute_forces(1e-11);
        let (t1, t2) = (sys.particles[0].torque, sys.particles[1].torque);
        [t1[0] - t2[0], t1[1] - t2[1], t1[2] - t2[2]]
    };
    let rolling = torque_difference(0.1, 0.0);
    assert!(rolling[2] < 0.0, "{rolling:?}");
    assert!(rolling[0] == 0.0 && rolling[1] == 0.0, "{rolling:?}");
    // Both spinning alike: the contact points slip, nothing rolls.
    assert_eq!(torque_difference(0.1, 1e6), [0.0; 3]);
    // Off: the torques are the tangential spring's alone, the same on both.
    assert_eq!(torque_difference(0.0, 0.0), [0.0; 3]);
}

/// `numerics.tangential_lubrication_rotation`, as the force assembly applies it: two
/// spheres 2 nm apart sliding the opposite ways across their line of centres. Held from
/// spinning, sphere 1 feels −6πμa(1/6)G on the relative 2U, as the translation-only part,
/// and both feel the same torque −a n × F; spinning like gears (aω = −U) they feel
/// nothing. A sphere sliding along the face feels the wall's torque only with rotation on.
#[test]
fn rotation_law_is_applied_with_the_normal_and_torques_of_each_side() {
    use foulsim::config::Scenario;
    use foulsim::particles::{Particle, ParticleSystem, Terms};
    let terms = Terms {
        lubrication: true,
        ..Terms::CONTACT_ONLY
    };
    let mut s = Scenario::default();
    s.numerics.tangential_lubrication = true;
    let a = 0.5 * s.particles.diameter;
    let (u, gap) = (1e-3, 2e-9);
    let pair = |s: &Scenario, spin: f64| {
        let c = [0.2e-6, 0.4e-6, 0.4e-6];
        let mut p1 = Particle::new(0, a, s.particles.density, c, [0.0, u, 0.0]);
        let mut p2 = Particle::new(1, a, s.particles.density, c, [0.0, -u, 0.0]);
        p2.position[0] += 2.0 * a + gap;
        p1.angular_velocity = [0.0, 0.0, spin];
        p2.angular_velocity = [0.0, 0.0, spin];
        let mut sys = ParticleSystem::with_terms(s, vec![p1, p2], terms);
        sys.compute_forces(1e-12);
        let g = sys.interactions.tangential_log(a, Some(a), gap);
        (sys.particles[0].clone(), sys.particles[1].clone(), g)
    };
    let (plain, _, _) = pair(&s, 0.0);
    s.numerics.tangential_lubrication_rotation = true;
    let (held1, held2, g) = pair(&s, 0.0);
    let slip = std::f64::consts::PI * s.fluid.viscosity * a * g * 2.0 * u;
    assert!(g > 0.0);
    assert!(
        (held1.force[1] / -slip - 1.0).abs() < 1e-9,
        "{:?}",
        held1.force
    );
    assert!((plain.force[1] / held1.force[1] - 1.0).abs() < 1e-9);
    // n from 2 to 1 is −x: −a n × F = a x̂ × F_y ŷ = a F_y ẑ on both.
    for t in [held1.torque, held2.torque] {
        assert!((t[2] / (a * held1.force[1]) - 1.0).abs() < 1e-9, "{t:?}");
    }
    assert_eq!(plain.torque, [0.0; 3]);
    let (gear1, gear2, _) = pair(&s, -u / a);
    assert!(gear1.force[1].abs() < 1e-9 * slip, "{:?}", gear1.force);
    assert!(
        gear2.torque[2].abs() < 1e-9 * slip * a,
        "{:?}",
        gear2.torque
    );

    let face = s.membrane.center_x - 0.5 * s.membrane.thickness;
    let at_face = |s: &Scenario| {
        let p = Particle::new(
            0,
            a,
            s.particles.density,
            [face - a - gap, 1e-9, 1e-9],
            [0.0, u, 0.0],
        );
        let mut sys = ParticleSystem::with_terms(s, vec![p], terms);
        sys.compute_forces(1e-12);
        sys.particles[0].clone()
    };
    let rolling = at_face(&s);
    s.numerics.tangential_lubrication_rotation = false;
    let sliding = at_face(&s);
    // Not turning, the force is the same 8/15 law; the torque −(a/4) n × F, n = −x.
    assert!((rolling.force[1] / sliding.force[1] - 1.0).abs() < 1e-9);
    assert_eq!(sliding.torque, [0.0; 3]);
    assert!((rolling.torque[2] / (0.25 * a * rolling.force[1]) - 1.0).abs() < 1e-9);
}
