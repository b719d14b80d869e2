//! `foulsim deposit-resistance DIR`: a run's deposit held still, and the steady flow
//! through it measured on other grids.
//!
//! A run's Rt carries the coupling's resolution error: a dense packing's gaps are a few
//! cells wide, and at d/6 a simple-cubic array at c = 0.22 drags 26 % too little
//! (docs/validation.md, `drag`). This puts the deposited particles of the run's last
//! checkpoint (the feed-side deposit, the pores and the exit deposit, as
//! `diagnostics::regions` counts them; the suspended ones too on request), at the same
//! places, on a grid of each resolution asked for, holds them (velocity and spin zero),
//! turns the noise off and steps the flow at the filtration pressure until J is steady.
//! With the clean membrane's J0 on the same grid:
//!
//! ```text
//! Rt = ΔP/(μ J),   Rm = ΔP/(μ J0),   Rd = Rt − Rm
//! ```
//!
//! Rd is the deposit's resistance, 1/m. Three resolutions give its extrapolation with the
//! observed order (`validation::drag::extrapolate`), as the dense-array check does. The
//! held deposit is a frozen picture: the particles do not settle or rearrange under the
//! finer grid's drag.

use std::path::Path;

use anyhow::{bail, Context};
use serde::Serialize;

use crate::config::parse_named_scenario;
use crate::config::setup::Setup;
use crate::diagnostics::regions::{regions, Region};
use crate::model::Model;
use crate::output::{provenance, timeseries};
use crate::particles::system::Motion;
use crate::particles::Particle;
use crate::simulation::checkpoint::Checkpoint;
use crate::simulation::{clean_flux, steady_flux, STEADY_MAX_TIME};
use crate::validation::drag::extrapolate;
use crate::vec3::ZERO;

/// One grid's measurement.
#[derive(Debug, Clone, Serialize)]
pub struct Resolved {
    pub cells_per_diameter: u32,
    pub cells: [usize; 3],
    /// The clean membrane's steady flux on this grid, m/s.
    pub j0: f64,
    /// The steady flux through membrane and held deposit, m/s.
    pub j: f64,
    /// ΔP/(μ J0), ΔP/(μ J) and their difference, the deposit's resistance, 1/m.
    pub membrane_resistance: f64,
    pub total_resistance: f64,
    pub deposit_resistance: f64,
    /// Whether each flow met the steadiness criterion within `STEADY_MAX_TIME`.
    pub clean_steady: bool,
    pub deposit_steady: bool,
    /// Fraction of the held-deposit flow's mid-plane flux that passes inside the
    /// membrane's solid (`Model::solid_leakage`; the paper's pressure scheme lets some
    /// through, more once the deposit closes the pores).
    pub solid_leakage: f64,
    /// Simulated time the held-deposit flow took to be steady, s.
    pub settle_time: f64,
    pub wall_seconds: f64,
}

impl Resolved {
    /// Both flows, clean and with the deposit, steady.
    pub fn steady(&self) -> bool {
        self.clean_steady && self.deposit_steady
    }
}

/// An extrapolation to h → 0 through three grids: the value and the observed order.
#[derive(Debug, Clone, Serialize)]
pub struct Extrapolated {
    pub value: f64,
    pub order: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct DepositResistance {
    /// The build that made this measurement.
    pub build: String,
    pub run: String,
    /// The builds that made the run (its `scenario.toml`'s stamps, as its `summary.json`'s
    /// `made_by`).
    pub run_made_by: Vec<String>,
    /// The checkpoint's time, s, and the particles held.
    pub time: f64,
    pub particles: usize,
    /// Suspended particles (in the feed, or on the permeate side) left out.
    pub suspended_left_out: usize,
    /// The run's own interval-mean flux at the checkpoint (particles free, noise as run).
    pub run_flux_mean: Option<f64>,
    /// `--set` overrides applied on top of the run's scenario.
    pub sets: Vec<String>,
    pub resolutions: Vec<Resolved>,
    /// Over the three grids when exactly three were given and they converge monotonically.
    pub deposit_resistance_extrapolated: Option<Extrapolated>,
    pub membrane_resistance_extrapolated: Option<Extrapolated>,
}

/// Measures the deposit of the run in `dir` at each of `resolutions` (cells per
/// diameter), with `sets` applied to the run's scenario; with `with_suspended` the
/// suspended particles are held as well.
pub fn measure(
    dir: &Path,
    resolutions: &[u32],
    sets: &[String],
    with_suspended: bool,
) -> anyhow::Result<DepositResistance> {
    let increasing = resolutions.windows(2).all(|w| w[0] < w[1]);
    if resolutions.is_empty() || resolutions.iter().any(|&r| r < 2) || !increasing {
        bail!(
            "--cells-per-diameter {}: expected one or more resolutions (cells per particle diameter, each ≥ 2, as numerics.cells_per_diameter), coarsest first, none repeated",
            resolutions.iter().map(u32::to_string).collect::<Vec<_>>().join(",")
        );
    }
    let Some(c) = Checkpoint::read(dir)? else {
        bail!(
            "{} holds no checkpoint: the deposit is read from a run's checkpoint (written every output.checkpoint_every and at the run's end)",
            dir.display()
        );
    };
    let particles: Vec<Particle> = c
        .particles
        .as_ref()
        .map_or_else(Vec::new, |p| p.particles.clone());
    // Every scenario is built, and so checked, before any work starts.
    let source = format!("in {}'s checkpoint", dir.display());
    let setups = resolutions
        .iter()
        .map(|&cpd| {
            let mut all = sets.to_vec();
            all.push(format!("numerics.cells_per_diameter={cpd}"));
            all.push("fluid.thermal_fluctuations=false".into());
            parse_named_scenario(&source, &c.scenario, &all).map(|s| (cpd, Setup::new(s)))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let membrane = &setups[0].1.membrane;
    let total = particles.len();
    let where_ = regions(&particles, membrane);
    let held: Vec<Particle> = particles
        .into_iter()
        .zip(where_)
        .filter(|(_, r)| with_suspended || !matches!(r, Region::Feed | Region::Permeate))
        .map(|(p, _)| held(p))
        .collect();
    if held.is_empty() {
        bail!(
            "{}: its checkpoint at t = {:.4} µs holds no deposited particles ({total} in all{}), so there is no deposit to measure",
            dir.display(),
            c.time * 1e6,
            if with_suspended { "" } else { ", all suspended: --with-suspended holds those" }
        );
    }
    let mut rows = Vec::new();
    for (cpd, setup) in setups {
        let start = std::time::Instant::now();
        let clean = clean_flux(&setup.scenario)?;
        let tmp = setup.scales.transmembrane_pressure;
        let mu = setup.scenario.fluid.viscosity;
        let g = &setup.grid;
        let cells = [g.nx, g.ny, g.nz];
        eprintln!(
            "d/{cpd} ({} × {} × {} cells): the held deposit's flow …",
            cells[0], cells[1], cells[2]
        );
        let mut model = Model::with_particles(setup, held.clone());
        let (j, deposit_steady) = steady_flux(&mut model, "the held deposit's flow")?;
        let (rm, rt) = (tmp / (mu * clean.j0), tmp / (mu * j));
        rows.push(Resolved {
            cells_per_diameter: cpd,
            cells,
            j0: clean.j0,
            j,
            membrane_resistance: rm,
            total_resistance: rt,
            deposit_resistance: rt - rm,
            clean_steady: clean.steady,
            deposit_steady,
            solid_leakage: model.solid_leakage(),
            settle_time: model.time,
            wall_seconds: start.elapsed().as_secs_f64(),
        });
    }
    let through = |value: fn(&Resolved) -> f64| -> Option<Extrapolated> {
        if rows.len() != 3 || !rows.iter().all(Resolved::steady) {
            return None;
        }
        let h = [0, 1, 2].map(|i| 1.0 / f64::from(rows[i].cells_per_diameter));
        extrapolate(h, [0, 1, 2].map(|i| value(&rows[i])))
            .map(|(value, order)| Extrapolated { value, order })
    };
    Ok(DepositResistance {
        build: provenance::BUILD.to_string(),
        run: dir.display().to_string(),
        run_made_by: provenance::stamps_of_run(dir),
        time: c.time,
        particles: held.len(),
        suspended_left_out: total - held.len(),
        run_flux_mean: run_flux_mean(dir, c.time),
        sets: sets.to_vec(),
        deposit_resistance_extrapolated: through(|r| r.deposit_resistance),
        membrane_resistance_extrapolated: through(|r| r.membrane_resistance),
        resolutions: rows,
    })
}

/// The particle at rest where it is.
fn held(mut p: Particle) -> Particle {
    p.motion = Motion::Held;
    p.velocity = ZERO;
    p.angular_velocity = ZERO;
    p
}

/// The run's `flux_mean` in the `timeseries.csv` row at time `t` (within a thousandth of
/// it), if there is one.
fn run_flux_mean(dir: &Path, t: f64) -> Option<f64> {
    let rows = timeseries::read(&dir.join("timeseries.csv")).ok()?;
    rows.iter()
        .find(|r| (r.t - t).abs() <= 1e-3 * t.abs().max(1e-12))
        .map(|r| r.flux_mean)
}

/// The table `foulsim deposit-resistance` prints.
pub fn describe(d: &DepositResistance) -> String {
    let mut s = format!(
        "{}: {} particles held as at t = {:.4} µs ({} suspended left out){}\n",
        d.run,
        d.particles,
        d.time * 1e6,
        d.suspended_left_out,
        d.run_flux_mean.map_or(String::new(), |j| format!(
            " (the run's J there: {j:.4} m/s)"
        ))
    );
    if !d.sets.is_empty() {
        s += &format!("with {}\n", d.sets.join(", "));
    }
    s += "  grid         J0 (m/s)   J (m/s)   Rm (1/m)    Rt (1/m)    Rd = Rt − Rm   through the solid   wall\n";
    for r in &d.resolutions {
        let flag = |steady: bool| if steady { "" } else { " (not steady)" };
        s += &format!(
            "  d/{:<3} {:>11.5}{} {:>9.5}{} {:>11.4e} {:>11.4e} {:>12.4e}   {:>10.4} J   {:>6.1} s\n",
            r.cells_per_diameter,
            r.j0,
            flag(r.clean_steady),
            r.j,
            flag(r.deposit_steady),
            r.membrane_resistance,
            r.total_resistance,
            r.deposit_resistance,
            r.solid_leakage,
            r.wall_seconds
        );
    }
    let coarse = d.resolutions.first();
    for (name, e, coarse) in [
        (
            "Rd",
            &d.deposit_resistance_extrapolated,
            coarse.map(|r| r.deposit_resistance),
        ),
        (
            "Rm",
            &d.membrane_resistance_extrapolated,
            coarse.map(|r| r.membrane_resistance),
        ),
    ] {
        if let (Some(e), Some(coarse)) = (e, coarse) {
            s += &format!(
                "  {name} extrapolated (h → 0, order {:.2}): {:.4e} 1/m; the coarsest grid's is {:+.1} % of it\n",
                e.order,
                e.value,
                100.0 * (coarse / e.value - 1.0)
            );
        } else if d.resolutions.len() == 3 {
            let why = if d.resolutions.iter().all(Resolved::steady) {
                "the three grids do not converge monotonically".to_string()
            } else {
                format!(
                    "a flow was not steady within {:.0} µs",
                    STEADY_MAX_TIME * 1e6
                )
            };
            s += &format!("  {name}: no extrapolation ({why})\n");
        }
    }
    s
}

/// Writes `deposit_resistance.json` and `deposit_resistance.csv` into `out`.
pub fn write(out: &Path, d: &DepositResistance) -> anyhow::Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    std::fs::write(
        out.join("deposit_resistance.json"),
        serde_json::to_string_pretty(d)?,
    )?;
    let mut w = csv::Writer::from_path(out.join("deposit_resistance.csv"))?;
    w.write_record([
        "cells_per_diameter",
        "j0",
        "j",
        "membrane_resistance",
        "total_resistance",
        "deposit_resistance",
        "solid_leakage",
        "steady",
    ])?;
    for r in &d.resolutions {
        w.write_record([
            r.cells_per_diameter.to_string(),
            format!("{:.9e}", r.j0),
            format!("{:.9e}", r.j),
            format!("{:.9e}", r.membrane_resistance),
            format!("{:.9e}", r.total_resistance),
            format!("{:.9e}", r.deposit_resistance),
            format!("{:.6e}", r.solid_leakage),
            r.steady().to_string(),
        ])?;
    }
    w.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_particle_keeps_its_place_and_stops() {
        let mut p = Particle::new(7, 5e-8, 3970.0, [1e-7, 2e-7, 3e-7], [0.1, 0.0, 0.0]);
        p.angular_velocity = [0.0, 1e3, 0.0];
        let h = held(p.clone());
        assert_eq!(h.motion, Motion::Held);
        assert_eq!(h.position, p.position);
        assert_eq!((h.velocity, h.angular_velocity), (ZERO, ZERO));
    }
}
