//! `foulsim validate thermal-flux`: the clean membrane (dm = 3d) with thermal fluctuations
//! on and off. The random stress has zero mean and the flow is nearly Stokes, so the mean
//! permeate flux and the particle Reynolds number of the mean flow must not change (the
//! paper: Re_p ≈ 0.42 at both S = 0 and S ≠ 0). The flux with noise is a mean over the
//! run with its block-averaged error bar; Re_p is d max|ū|/ν of the time-mean velocity ū.

use super::{Options, Row};
use crate::config::{load_scenario, setup::Setup};
use crate::diagnostics::statistics::{block_average, Estimate};
use crate::model::Model;

const CASE: &str = "thermal-flux";
const BLOCKS: usize = 20;
/// The mean flux may move by the Reynolds stress of the fluctuations, ⟨u'u'⟩ against the
/// mean flow's u², of order (kT/ρΔV)/u² × Re — far below this; the tolerance is the
/// resolution of the check.
const FLUX_TOLERANCE: f64 = 0.005;
/// Re_p from the maximum of a time-mean field keeps a bias of about three standard errors
/// of the mean at one face (≈ 2 % at the default length).
const RE_P_TOLERANCE: f64 = 0.05;
pub const DEFAULT_RESOLUTION: u32 = 6;
pub const DEFAULT_STEPS: u64 = 1500;
/// Steps before measuring: 0.2 µs, twenty relaxation times of the clean membrane's flow.
const SETTLE_STEPS: u64 = 500;

/// (mean flux with its error, Re_p of the mean field).
pub fn clean_flux(
    cpd: u32,
    steps: u64,
    thermal: bool,
    seed: u64,
    sets: &[String],
) -> anyhow::Result<(Estimate, f64)> {
    let own = [
        format!("numerics.cells_per_diameter={cpd}"),
        format!("fluid.thermal_fluctuations={thermal}"),
        format!("seed={seed}"),
    ];
    let s = load_scenario("clean-dm3", &super::with_settings(sets, &own))?;
    let d = s.particles.diameter;
    let nu = s.fluid.viscosity / s.fluid.density;
    let mut model = Model::new(Setup::new(s));
    for _ in 0..SETTLE_STEPS {
        model.step(1.0);
    }
    let mut flux = Vec::with_capacity(steps as usize);
    // Σ v over the steps; Re_p of the mean is d max|Σ v| / (steps ν).
    let mut sum = crate::operators::Velocity::zeros(&model.fluid.grid);
    for _ in 0..steps {
        model.step(1.0);
        flux.push(model.flux().0);
        sum.add_scaled(1.0, &model.fluid.velocity);
    }
    Ok((
        block_average(&flux, BLOCKS),
        d * sum.max_abs() / (steps as f64 * nu),
    ))
}

pub fn run(options: &Options) -> anyhow::Result<Vec<Row>> {
    let cpd = options.resolution.unwrap_or(DEFAULT_RESOLUTION);
    let steps = options.steps.unwrap_or(DEFAULT_STEPS);
    anyhow::ensure!(
        steps as usize >= 10 * BLOCKS,
        "--steps {steps}: expected at least {}",
        10 * BLOCKS
    );
    let seed = options.seed.unwrap_or(1);
    let (off, re_off) = clean_flux(cpd, steps, false, seed, &options.sets)?;
    let (on, re_on) = clean_flux(cpd, steps, true, seed, &options.sets)?;
    let at = format!("dm = 3d, d/{cpd}, {steps} steps");
    Ok(vec![
        Row::statistical(
            CASE,
            format!("J with noise / m s⁻¹ (without: ref), {at}"),
            on,
            off.mean,
            FLUX_TOLERANCE,
            "zero-mean stress, Stokes flow: same mean flux; 0.5 %",
        ),
        Row::new(
            CASE,
            format!("Re_p of the mean flow with noise, {at}"),
            re_on,
            re_off,
            RE_P_TOLERANCE,
            "paper: 0.42 with and without S; 5 % (max of a noisy mean)",
        ),
    ])
}
