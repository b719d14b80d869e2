//! `torque`: a sphere held spinning at Ω about z at the centre of a fully periodic box of
//! side L (the unit cell of a simple-cubic array of spinning spheres), the fluid at rest
//! far from it. The torque the coupling gives the sphere is compared with 8πμa³Ω times the
//! array's periodic correction ([`crate::references::periodic_rotation_torque_factor`]).
//! The flow is steady within a few viscous times L²/(4π²ν); the run ends when the torque
//! changes by less than [`drag::SETTLED`] over [`drag::REBALANCE_STEPS`] steps.

use super::drag::{box_sides, PeriodicBox, MAX_STEPS, MEAN_VELOCITY, REBALANCE_STEPS, SETTLED};
use super::{Options, Row};
use crate::particles::system::sphere_volume;
use crate::references::periodic_rotation_torque_factor;

/// (T / (8πμa³Ω), solid fraction, settled).
pub fn spun_sphere(
    cpd: u32,
    box_diameters: f64,
    sets: &[String],
) -> anyhow::Result<(f64, f64, bool)> {
    let mut b = PeriodicBox::with_sets(cpd, box_diameters, sets)?;
    let a = b.sphere().radius;
    // Surface speed Ωa as the drag case's stream: Stokes flow.
    let omega = MEAN_VELOCITY / a;
    b.sphere_mut().angular_velocity = [0.0, 0.0, omega];
    let isolated = 8.0 * std::f64::consts::PI * b.viscosity() * a.powi(3) * omega;
    let mut last = f64::NAN;
    let mut steps = 0;
    while steps < MAX_STEPS {
        for _ in 0..REBALANCE_STEPS {
            b.step(0.0);
        }
        steps += REBALANCE_STEPS;
        // The fluid's torque opposes the spin.
        let t = -b.sphere().external_torque[2] / isolated;
        if ((t - last) / t).abs() < SETTLED {
            return Ok((t, sphere_volume(a) / b.side.powi(3), true));
        }
        last = t;
    }
    Ok((last, sphere_volume(a) / b.side.powi(3), false))
}

/// The 5 %: the torque goes as a³, so a hydrodynamic radius off by 1.5 % of a
/// (a sixth of a cell at d/9) already costs 4.5 %.
const TORQUE_TOLERANCE: f64 = 0.05;

pub fn run(options: &Options) -> anyhow::Result<Vec<Row>> {
    let cpd = options.resolution.unwrap_or(9);
    let boxes = box_sides(options);
    let mut rows = Vec::new();
    for &l in &boxes {
        let (t, c, settled) = spun_sphere(cpd, l, &options.sets)?;
        rows.push(Row::new(
            "torque",
            format!(
                "T/(8πμa³Ω), L = {l}d (c = {c:.2e}), d/{cpd}{}",
                if settled { "" } else { " NOT SETTLED" }
            ),
            if settled { t } else { f64::NAN },
            periodic_rotation_torque_factor(c),
            TORQUE_TOLERANCE,
            "Hofmann et al. 1999 1/(1 − c …); interface of one cell",
        ));
    }
    Ok(rows)
}
