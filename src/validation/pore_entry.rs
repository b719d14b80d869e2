//! `pore-entry`: a free sphere released in the feed of the clean paper membrane (dm = 3d,
//! ΔP = 320 kPa), 3d in front of the feed face and 0.3d/0.1d off the axis of pore 0,
//! flows with the fluid and enters that pore. The checks (a smoke test of the whole
//! coupled step, not a precision one): it reaches the pore within 0.5 µs, it touches
//! nothing on the way (no contact, the pore is 3× its diameter), and it comes closer to
//! the pore's axis as the streamlines converge into the pore.

use super::{Options, Row};
use crate::config::{load_scenario, setup::Setup};
use crate::coupling::placement::initial_particles;
use crate::model::Model;

/// Time allowed to reach the pore, s (the feed moves at J0 ≈ 0.7 m/s: 300 nm in ~0.4 µs).
const TIME_LIMIT: f64 = 0.5e-6;

/// (time of entry or NaN, largest contact count seen, off-axis distance at entry over
/// that at release).
pub fn release(cpd: u32, sets: &[String]) -> anyhow::Result<(f64, usize, f64)> {
    let own = [
        format!("numerics.cells_per_diameter={cpd}"),
        "particles.initial=[{position=[3e-7, 2.3e-7, 2.1e-7]}]".into(),
    ];
    let s = load_scenario("clean-dm3", &super::with_settings(sets, &own))?;
    let particles = initial_particles(&s)?;
    let mut model = Model::with_particles(Setup::new(s), particles);
    let membrane = model.membrane.clone();
    let offset = |m: &Model| {
        let p = &m.particles()[0];
        membrane.pore_offset(p.position[1], p.position[2]).r
    };
    let r0 = offset(&model);
    let mut contacts = 0usize;
    while model.time < TIME_LIMIT {
        model.step(1.0);
        let c = model.coupling.as_ref().expect("one particle").system.stats;
        contacts = contacts.max(c.contacts);
        if membrane.pore_containing(model.particles()[0].position) == Some(0) {
            return Ok((model.time, contacts, offset(&model) / r0));
        }
    }
    Ok((f64::NAN, contacts, offset(&model) / r0))
}

pub fn run(options: &Options) -> anyhow::Result<Vec<Row>> {
    let cpd = options.resolution.unwrap_or(9);
    let (t, contacts, ratio) = release(cpd, &options.sets)?;
    Ok(vec![
        Row::new(
            "pore-entry",
            format!(
                "entered pore 0 within 0.5 µs (1 = yes), d/{cpd}; at {:.3} µs",
                t * 1e6
            ),
            if t.is_finite() { 1.0 } else { 0.0 },
            1.0,
            0.0,
            "follows the flow into the pore",
        ),
        Row::new(
            "pore-entry",
            format!("contacts on the way, d/{cpd}"),
            contacts as f64,
            0.0,
            0.0,
            "the pore is 3 diameters wide",
        ),
        Row::new(
            "pore-entry",
            format!("off-axis distance at entry / at release, d/{cpd}"),
            ratio,
            0.0,
            1.0 - 1e-9,
            "converging streamlines: below 1",
        ),
    ])
}
