//! `foulsim validate diffusion`: one free sphere (the paper's alumina particle) in a fully
//! periodic box of water at rest, moved only by the fluid's random stress through the
//! coupling — the paper's Brownian motion, not added by hand. Two references
//! ([`PeriodicSuspension`]):
//!
//! - kinetic temperature: ⟨V_c²⟩ against kT (1/(M + m_f/2) − 1/M_tot) per component;
//! - translational diffusion: D from the mean-square displacement against
//!   kT/(6πμaK(c)(1 − c)) (M_f/M_tot)², that is D0 (1 − 2.837 a/L + …) with the zero total
//!   momentum of the box taken into account.
//!
//! D is the slope of the MSD between two lags, t1 = 5 t_r and t2 = 2 t1, where
//! t_r = max(M*/(6πμa), L²/(4π²ν)) is the longest of the sphere's momentum relaxation and
//! the box's slowest viscous mode: by t1 the velocity correlation has decayed (the box cuts
//! off the hydrodynamic long-time tail; e^{−5} of the slowest mode is left), so the slope is
//! the long-time D, free of the ballistic offset that MSD(t)/6t keeps (≈ D t_r/t). Longer
//! lags only add noise: the error of a slope grows as √(t2/T) for a run of T. Error bars: the run is cut into blocks, each
//! gives its own temperature and D, and the scatter of the blocks gives the standard error.

use super::drag::PeriodicBox;
use super::{Options, Row};
use crate::constants::BOLTZMANN;
use crate::diagnostics::statistics::{block_average, mean_and_error, Estimate};
use crate::particles::Motion;
use crate::references::{stokes_einstein, PeriodicSuspension};
use crate::vec3::{dot, V3};

const CASE: &str = "diffusion";
/// Blocks for the error bars.
const BLOCKS: usize = 10;
/// The tolerances: kinetic temperature 10 %, diffusion 15 % (the sphere's
/// hydrodynamic radius on the grid: the array drag at d/6 is 6 % low, see `drag`).
const TEMPERATURE_TOLERANCE: f64 = 0.10;
const DIFFUSION_TOLERANCE: f64 = 0.15;
pub const DEFAULT_RESOLUTION: u32 = 6;
pub const DEFAULT_BOX: f64 = 4.0;
pub const DEFAULT_STEPS: u64 = 60_000;

/// What one run measured.
#[derive(Debug, Clone)]
pub struct DiffusionRun {
    /// ⟨V_c²⟩, mean of the three components, m²/s².
    pub velocity_variance: Estimate,
    pub velocity_variance_reference: f64,
    /// kT/(M + m_f/2), the isolated sphere's, m²/s².
    pub velocity_variance_isolated: f64,
    /// D, m²/s.
    pub diffusion: Estimate,
    pub diffusion_reference: f64,
    /// D0 = kT/(6πμa), m²/s.
    pub stokes_einstein: f64,
    /// Lags t1, t2 of the slope, steps.
    pub lags: (usize, usize),
    /// MSD(t)/(6t) over the whole run at a few lags (steps, m²/s).
    pub running: Vec<(usize, f64)>,
    pub steps: u64,
    pub equilibration_steps: u64,
    pub side: f64,
    pub cells_per_side: usize,
}

/// Mean-square displacement at `lag` over all origins of `path`, m².
fn msd(path: &[V3], lag: usize) -> f64 {
    let n = path.len() - lag;
    let sum: f64 = (0..n)
        .map(|o| {
            let (a, b) = (path[o], path[o + lag]);
            (0..3).map(|c| (b[c] - a[c]).powi(2)).sum::<f64>()
        })
        .sum();
    sum / n as f64
}

pub fn measure(
    cpd: u32,
    box_diameters: f64,
    steps: u64,
    seed: u64,
    sets: &[String],
) -> anyhow::Result<DiffusionRun> {
    let own = [
        "fluid.thermal_fluctuations=true".to_string(),
        format!("seed={seed}"),
    ];
    let mut b = PeriodicBox::with_sets(cpd, box_diameters, &super::with_settings(sets, &own))?;
    b.sphere_mut().motion = Motion::Free;
    let s = b.scenario.clone();
    let (a, dt) = (b.sphere().radius, s.numerics.dt);
    let (rho, mu) = (s.fluid.density, s.fluid.viscosity);
    let kt = BOLTZMANN * s.fluid.temperature;
    let side = b.side;
    let suspension = PeriodicSuspension::new(s.particles.density, rho, a, side);
    let effective_mass = suspension.particle_mass + 0.5 * suspension.displaced_mass;
    let momentum_time = effective_mass / (6.0 * std::f64::consts::PI * mu * a);
    let box_time = side * side / (4.0 * std::f64::consts::PI.powi(2) * mu / rho);
    let relax_steps = (momentum_time.max(box_time) / dt).ceil() as usize;
    let t1 = 5 * relax_steps;
    let t2 = 2 * t1;
    let block_len = steps as usize / BLOCKS;
    anyhow::ensure!(
        block_len >= 10 * t2,
        "--steps {steps}: the {BLOCKS} blocks must each be at least 10 × {t2} steps (the longer lag); expected at least {}",
        10 * t2 * BLOCKS
    );
    // The fluid fills with noise in a few viscous times of the box; the sphere follows.
    let equilibration = (20 * relax_steps) as u64;
    for _ in 0..equilibration {
        b.step(0.0);
    }

    let mut variance = Vec::with_capacity(block_len * BLOCKS);
    let mut path: Vec<V3> = Vec::with_capacity(block_len * BLOCKS);
    let mut unwrapped = b.sphere().position;
    let mut last = unwrapped;
    path.push(unwrapped);
    for _ in 0..block_len * BLOCKS - 1 {
        b.step(0.0);
        let p = b.sphere();
        let v = p.velocity;
        variance.push(dot(v, v) / 3.0);
        // The step's displacement by minimum image: the box wraps the position.
        for c in 0..3 {
            let mut d = p.position[c] - last[c];
            d -= side * (d / side).round();
            unwrapped[c] += d;
        }
        last = p.position;
        path.push(unwrapped);
    }
    let slope = |path: &[V3]| (msd(path, t2) - msd(path, t1)) / (6.0 * (t2 - t1) as f64 * dt);
    let per_block: Vec<f64> = path.chunks_exact(block_len).map(slope).collect();
    let running = [t1 / 5, t1 / 2, t1, t2, 4 * t2]
        .into_iter()
        .filter(|&l| l > 0 && l < path.len() / 2)
        .map(|l| (l, msd(&path, l) / (6.0 * l as f64 * dt)))
        .collect();
    Ok(DiffusionRun {
        velocity_variance: block_average(&variance, BLOCKS),
        velocity_variance_reference: suspension.velocity_variance(kt),
        velocity_variance_isolated: kt / effective_mass,
        diffusion: mean_and_error(&per_block),
        diffusion_reference: suspension.diffusion(kt, mu, a),
        stokes_einstein: stokes_einstein(kt, mu, a),
        lags: (t1, t2),
        running,
        steps: (block_len * BLOCKS) as u64,
        equilibration_steps: equilibration,
        side,
        cells_per_side: b.fluid.grid.nx,
    })
}

pub fn run(options: &Options) -> anyhow::Result<Vec<Row>> {
    let cpd = options.resolution.unwrap_or(DEFAULT_RESOLUTION);
    let side = options.box_diameters.unwrap_or(DEFAULT_BOX);
    let steps = options.steps.unwrap_or(DEFAULT_STEPS);
    let r = measure(cpd, side, steps, options.seed.unwrap_or(1), &options.sets)?;
    let at = format!("L = {side}d, d/{cpd}, {} steps", r.steps);
    eprintln!(
        "{CASE} ({at}): D0 = {:.4e} m²/s; kT/(M + m_f/2) = {:.4e} m²/s²; lags {} and {} steps",
        r.stokes_einstein, r.velocity_variance_isolated, r.lags.0, r.lags.1
    );
    for (lag, d) in &r.running {
        eprintln!(
            "  MSD/(6t) at {lag:>6} steps: {d:.4e} m²/s ({:.4} D_ref)",
            d / r.diffusion_reference
        );
    }
    Ok(vec![
        Row::statistical(
            CASE,
            format!("⟨V²⟩ per component, {at}"),
            r.velocity_variance,
            r.velocity_variance_reference,
            TEMPERATURE_TOLERANCE,
            "kT(1/(M + m_f/2) − 1/M_tot), Zwanzig–Bixon; 10 %",
        ),
        Row::statistical(
            CASE,
            format!("D (MSD slope {}–{} steps), {at}", r.lags.0, r.lags.1),
            r.diffusion,
            r.diffusion_reference,
            DIFFUSION_TOLERANCE,
            "D0/K(c)/(1 − c)·(M_f/M_tot)², Hasimoto; 15 %",
        ),
    ])
}
