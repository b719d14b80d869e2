//! `foulsim validate fluid-variance`: water at rest in a periodic box with the random
//! stress only. Equipartition on the grid (Balboa Usabiaga et al., Multiscale Model.
//! Simul. 10 (2012) 1369, §2–3): every Fourier mode k ≠ 0 of the discrete velocity has
//! two divergence-free polarisations, each with the energy kT/2, so
//!
//! - the variance of a velocity component in one cell is `(2/3)(1 − 1/N) kT/(ρ ΔV)`: of the
//!   3N degrees of freedom, incompressibility takes one per mode k ≠ 0 and momentum
//!   conservation the three of k = 0 (the MAC divergence has no other null modes), and in
//!   a cubic box the three components share alike;
//! - the static structure factor `S(k) = ρ ΔV Σ_c ⟨|v̂_c(k)|²⟩ / (2 N kT)` is 1 at every
//!   k ≠ 0 (flat), v̂ the discrete Fourier transform over the N cells.
//!
//! Crank–Nicolson viscosity with fresh noise every sub-step holds this exactly for the
//! Stokes equations; the case measures it with and without the (explicit) advection term.

use rustfft::{num_complex::Complex, FftPlanner};

use crate::config::{parse_scenario, setup::Setup, Scenario};
use crate::constants::BOLTZMANN;
use crate::diagnostics::statistics::{block_average, mean_and_error, Estimate};
use crate::fluid::{FluidSolver, RigidForcing};
use crate::grid::Grid;
use crate::operators::Velocity;

use super::{Options, Row};

const CASE: &str = "fluid-variance";
/// Blocks for the error bars.
const BLOCKS: usize = 20;
/// Tolerance on the variance and on S(k): the 3 %, well above the scheme's own
/// error (none for Stokes; advection's explicit step adds O(CFL²), CFL ≈ 0.05).
const TOLERANCE: f64 = 0.03;
pub const DEFAULT_RESOLUTION: u32 = 9;
pub const DEFAULT_BOX: f64 = 2.0;
pub const DEFAULT_STEPS: u64 = 4000;

/// One shell of wavenumbers |m| ≈ shell (m the integer wave vector, k = 2π m / L).
#[derive(Debug, Clone)]
pub struct Shell {
    pub shell: usize,
    pub modes: usize,
    pub structure_factor: Estimate,
}

/// What one run measured.
#[derive(Debug, Clone)]
pub struct VarianceRun {
    /// Per-cell variance of u, v, w over kT/(ρ ΔV).
    pub variance: [Estimate; 3],
    /// (2/3)(1 − 1/N).
    pub reference: f64,
    pub shells: Vec<Shell>,
    pub cells_per_side: usize,
    pub steps: u64,
    pub equilibration_steps: u64,
}

/// The squared modulus of the 3-D DFT of the distinct points of one component.
fn power_spectrum(n: usize, field: &[f64], fft: &dyn rustfft::Fft<f64>) -> Vec<f64> {
    let total = n * n * n;
    let mut data: Vec<Complex<f64>> = field[..total]
        .iter()
        .map(|&x| Complex::new(x, 0.0))
        .collect();
    // k fastest: rows along z are contiguous; transpose twice for y and x.
    let mut line = vec![Complex::new(0.0, 0.0); n];
    for axis in 0..3 {
        let stride = [n * n, n, 1][axis];
        for a in 0..n {
            for b in 0..n {
                let base = match axis {
                    0 => a * n + b,
                    1 => a * n * n + b,
                    _ => (a * n + b) * n,
                };
                for (t, l) in line.iter_mut().enumerate() {
                    *l = data[base + t * stride];
                }
                fft.process(&mut line);
                for (t, l) in line.iter().enumerate() {
                    data[base + t * stride] = *l;
                }
            }
        }
    }
    data.iter().map(|c| c.norm_sqr()).collect()
}

/// Shell of integer wave vector index `idx` (0 for k = 0).
fn shell_of(idx: usize, n: usize) -> usize {
    let m = |i: usize| {
        let i = i as i64;
        let n = n as i64;
        if i > n / 2 {
            i - n
        } else {
            i
        }
    };
    let (i, j, k) = (idx / (n * n), (idx / n) % n, idx % n);
    let m2 = m(i).pow(2) + m(j).pow(2) + m(k).pow(2);
    (m2 as f64).sqrt().round() as usize
}

/// Runs water at rest with the random stress in a periodic box of `box_diameters` at
/// d/`cpd` for `steps` steps after equilibration.
pub fn measure(
    cpd: u32,
    box_diameters: f64,
    steps: u64,
    advection: bool,
    seed: u64,
    sets: &[String],
) -> anyhow::Result<VarianceRun> {
    // The default scenario round-trips through TOML exactly, so no settings give it back.
    let mut s = parse_scenario(&Scenario::default().to_toml(), sets)?;
    s.numerics.cells_per_diameter = cpd;
    s.fluid.thermal_fluctuations = true;
    s.seed = seed;
    let setup = Setup::new(s.clone());
    let n = (box_diameters * f64::from(cpd)).round() as usize;
    anyhow::ensure!(
        n >= 4 && n.is_multiple_of(2),
        "--box {box_diameters} at --resolution {cpd} gives {n} cells per side: expected an even count of at least 4"
    );
    anyhow::ensure!(
        steps as usize >= 10 * BLOCKS,
        "--steps {steps}: expected at least {}",
        10 * BLOCKS
    );
    let h = setup.scales.h;
    let grid = Grid::periodic(n, n, n, h);
    let mut params = setup.fluid_params();
    params.advection = advection;
    let rho = params.density;
    let kt = BOLTZMANN * s.fluid.temperature;
    let unit = kt / (rho * h * h * h);
    let mut fluid = FluidSolver::new(grid.clone(), params);
    let forcing = RigidForcing::none(&grid);

    // Ten e-folds of the slowest mode, k = (2/h) sin(π/n).
    let k2 = (2.0 / h * (std::f64::consts::PI / n as f64).sin()).powi(2);
    let equilibration =
        ((10.0 / (params.kinematic_viscosity * k2 * params.dt)).ceil() as u64).max(20);
    for _ in 0..equilibration {
        fluid.step(0.0, &forcing);
    }

    let cells = n * n * n;
    let fft = FftPlanner::new().plan_fft_forward(n);
    let shells: Vec<usize> = (0..cells).map(|i| shell_of(i, n)).collect();
    let shell_count = shells.iter().max().copied().unwrap_or(0) + 1;
    let mut modes = vec![0usize; shell_count];
    for &s in &shells[1..] {
        modes[s] += 1;
    }
    let mut series: [Vec<f64>; 3] = Default::default();
    let block_len = steps as usize / BLOCKS;
    let mut block_power = vec![0.0; shell_count];
    let mut shell_blocks: Vec<Vec<f64>> = vec![Vec::new(); shell_count];
    let norm = 1.0 / (2.0 * cells as f64 * unit);
    for step in 0..block_len * BLOCKS {
        fluid.step(0.0, &forcing);
        let v: &Velocity = &fluid.velocity;
        let mut total = vec![0.0; cells];
        for (c, comp) in v.components().into_iter().enumerate() {
            let distinct = &comp[..cells];
            series[c].push(distinct.iter().map(|x| x * x).sum::<f64>() / (cells as f64 * unit));
            for (t, p) in total
                .iter_mut()
                .zip(power_spectrum(n, distinct, fft.as_ref()))
            {
                *t += p;
            }
        }
        for (idx, p) in total.iter().enumerate().skip(1) {
            block_power[shells[idx]] += p * norm;
        }
        if (step + 1) % block_len == 0 {
            for (s, b) in block_power.iter_mut().enumerate() {
                if modes[s] > 0 {
                    shell_blocks[s].push(*b / (modes[s] * block_len) as f64);
                }
                *b = 0.0;
            }
        }
    }
    let variance = [0, 1, 2].map(|c| block_average(&series[c], BLOCKS));
    let shells = (1..shell_count)
        .filter(|&s| modes[s] > 0)
        .map(|s| Shell {
            shell: s,
            modes: modes[s],
            structure_factor: mean_and_error(&shell_blocks[s]),
        })
        .collect();
    Ok(VarianceRun {
        variance,
        reference: 2.0 / 3.0 * (1.0 - 1.0 / cells as f64),
        shells,
        cells_per_side: n,
        steps: (block_len * BLOCKS) as u64,
        equilibration_steps: equilibration,
    })
}

pub fn run(options: &Options) -> anyhow::Result<Vec<Row>> {
    let cpd = options.resolution.unwrap_or(DEFAULT_RESOLUTION);
    let side = options.box_diameters.unwrap_or(DEFAULT_BOX);
    let steps = options.steps.unwrap_or(DEFAULT_STEPS);
    let seed = options.seed.unwrap_or(1);
    let mut rows = Vec::new();
    for advection in [true, false] {
        let r = measure(cpd, side, steps, advection, seed, &options.sets)?;
        let model = if advection {
            "Navier–Stokes"
        } else {
            "Stokes"
        };
        let at = format!("d/{cpd}, {}³, {} steps", r.cells_per_side, r.steps);
        let note = "equipartition: (2/3)(1 − 1/N) kT/(ρΔV) per component; 3 %";
        if advection {
            for (c, name) in ["u", "v", "w"].iter().enumerate() {
                rows.push(Row::statistical(
                    CASE,
                    format!("⟨{name}²⟩ρΔV/kT, {model}, {at}"),
                    r.variance[c],
                    r.reference,
                    TOLERANCE,
                    note,
                ));
            }
        } else {
            let all: Vec<f64> = r.variance.iter().map(|e| e.mean).collect();
            let mean = all.iter().sum::<f64>() / 3.0;
            let error = (r.variance.iter().map(|e| e.error.powi(2)).sum::<f64>()).sqrt() / 3.0;
            rows.push(Row::statistical(
                CASE,
                format!("⟨|v|²⟩ρΔV/3kT, {model}, {at}"),
                Estimate { mean, error },
                r.reference,
                TOLERANCE,
                note,
            ));
        }
        eprintln!("{CASE} ({model}, {at}): S(k) by shell |m| = |k| L / 2π");
        for s in &r.shells {
            eprintln!(
                "  |m| = {:>2}  modes {:>5}  S = {:.4} ± {:.4}",
                s.shell,
                s.modes,
                s.structure_factor.mean,
                2.0 * s.structure_factor.error
            );
        }
        let worst = r
            .shells
            .iter()
            .max_by(|a, b| {
                let dev = |s: &Shell| {
                    (s.structure_factor.mean - 1.0).abs() - 2.0 * s.structure_factor.error
                };
                dev(a).total_cmp(&dev(b))
            })
            .expect("shells");
        let (first, last) = (&r.shells[0], &r.shells[r.shells.len() - 1]);
        for (label, s) in [("lowest", first), ("highest", last), ("worst", worst)] {
            rows.push(Row::statistical(
                CASE,
                format!("S(k), {label} shell |m| = {}, {model}, d/{cpd}", s.shell),
                s.structure_factor,
                1.0,
                TOLERANCE,
                "flat static structure factor, 1 at every k ≠ 0; 3 %",
            ));
        }
    }
    Ok(rows)
}
