//! The Landau–Lifshitz random stress S of fluctuating hydrodynamics (paper §2.1, DESIGN.md
//! §2), `⟨S_ij(r, t) S_kl(r', t')⟩ = 2 kT μ (δ_ik δ_jl + δ_il δ_jk − ⅔ δ_ij δ_kl) δ(r − r') δ(t − t')`,
//! on the staggered grid, and its divergence ∇·S/ρ on the faces (Balboa Usabiaga et al.,
//! Multiscale Model. Simul. 10 (2012) 1369, §3).
//!
//! - Where it lives: the diagonal S_xx, S_yy, S_zz at cell centres, the off-diagonal
//!   S_xy = S_yx on the x–y edges (i h, j h, (k+½) h), S_xz on the x–z edges, S_yz on the
//!   y–z edges — the places the advective fluxes live, so that each face's divergence is a
//!   two-point difference in each direction.
//! - Its size over a time τ and a cell ΔV = h³: σ = √(2 kT μ / (ΔV τ)).
//!   Off-diagonal: σ W̃ with W̃ ~ N(0, 1) (the symmetric (W + Wᵀ)/√2 of two independent
//!   normals is one normal). Diagonal: σ √2 (W_ii − tr W / 3), trace-free, variance
//!   (4/3) σ², covariance −(2/3) σ² between two diagonal parts, as the form above.
//! - Why it is drawn for each viscous sub-step τ = dt/K, not once per step: with
//!   Crank–Nicolson viscosity and fresh noise every sub-step, a Stokes mode of eigenvalue
//!   λ has the stationary variance kT/(ρΔV) exactly, whatever ν τ λ; noise held over K
//!   sub-steps gives kT/(ρΔV) · 2 tanh(x/2)/x with x = ν|λ| dt (5 % of it at the grid's
//!   highest wavenumbers at the paper's step).
//! - At a bounded x end (feed and permeate faces): the edge stresses on the end planes
//!   carry twice the variance (the v, w Laplacian's antisymmetric ghost, −3/h² on the
//!   diagonal, and the end faces of u, each half a cell), and the u faces on the ends see
//!   the ghost S_xx = −S_xx of the first cell: then the noise covariance is the CN
//!   Laplacian with its boundary rows (times the faces' volume weights), the condition of
//!   the fluctuation–dissipation balance.
//!
//! Random numbers: one PCG stream per (seed, draw, x-plane), keyed by a
//! SplitMix64 hash, so a run is the same bit for bit whatever the thread count.

use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;
use rand_pcg::Pcg64Mcg;
use rayon::prelude::*;

use crate::grid::{wrap_next, wrap_prev, Grid};
use crate::operators::Velocity;

/// SplitMix64's finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mix.
pub(crate) fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The random stream of one x-plane of one draw.
fn plane_stream(seed: u64, draw: u64, plane: usize) -> Pcg64Mcg {
    let key = splitmix(splitmix(splitmix(seed) ^ draw) ^ plane as u64);
    Pcg64Mcg::seed_from_u64(key)
}

/// The random stress arrays and the draw counter.
pub struct RandomStress {
    seed: u64,
    /// kT μ, J Pa s.
    kt_mu: f64,
    /// Draws made so far (one per viscous sub-step): the stream's counter.
    draws: u64,
    /// S_xx, S_yy, S_zz at cell centres, Pa.
    diagonal: [Vec<f64>; 3],
    /// S_xy and S_xz on the x-plane edges, nx + 1 planes (on a periodic grid the last is
    /// the first), Pa.
    xy: Vec<f64>,
    xz: Vec<f64>,
    /// S_yz on the y–z edges, nx planes, Pa.
    yz: Vec<f64>,
}

impl RandomStress {
    /// Draws made so far: with the seed, all a checkpoint needs of the noise.
    pub fn draws(&self) -> u64 {
        self.draws
    }

    /// Continues the streams after `draws` draws (resume from a checkpoint).
    pub fn set_draws(&mut self, draws: u64) {
        self.draws = draws;
    }

    /// `kt` = k_B T (J), `viscosity` μ (Pa s).
    pub fn new(g: &Grid, kt: f64, viscosity: f64, seed: u64) -> Self {
        let cells = g.cells();
        let edges = (g.nx + 1) * g.plane_len();
        RandomStress {
            seed,
            kt_mu: kt * viscosity,
            draws: 0,
            diagonal: [vec![0.0; cells], vec![0.0; cells], vec![0.0; cells]],
            xy: vec![0.0; edges],
            xz: vec![0.0; edges],
            yz: vec![0.0; cells],
        }
    }

    /// σ = √(2 kT μ / (ΔV τ)), Pa.
    pub fn amplitude(&self, g: &Grid, tau: f64) -> f64 {
        (2.0 * self.kt_mu / (g.h * g.h * g.h * tau)).sqrt()
    }

    /// Draws a fresh stress for an interval τ (advancing the counter).
    pub fn draw(&mut self, g: &Grid, tau: f64) {
        let sigma = self.amplitude(g, tau);
        let (seed, draw) = (self.seed, self.draws);
        self.draws += 1;
        let plane = g.plane_len();
        let sqrt2 = std::f64::consts::SQRT_2;
        let [sxx, syy, szz] = &mut self.diagonal;
        let (xy_cells, xy_end) = self.xy.split_at_mut(g.nx * plane);
        let (xz_cells, xz_end) = self.xz.split_at_mut(g.nx * plane);
        // End planes of a bounded box carry √2 the amplitude (see the module notes).
        let edge_scale = |i: usize| {
            if !g.periodic_x && i == 0 {
                sigma * sqrt2
            } else {
                sigma
            }
        };
        sxx.par_chunks_mut(plane)
            .zip(syy.par_chunks_mut(plane))
            .zip(szz.par_chunks_mut(plane))
            .zip(self.yz.par_chunks_mut(plane))
            .zip(xy_cells.par_chunks_mut(plane))
            .zip(xz_cells.par_chunks_mut(plane))
            .enumerate()
            .for_each(|(i, (((((xx, yy), zz), yz), xy), xz))| {
                let mut rng = plane_stream(seed, draw, i);
                let diagonal = sigma * sqrt2;
                let edge = edge_scale(i);
                for n in 0..plane {
                    let a: f64 = rng.sample(StandardNormal);
                    let b: f64 = rng.sample(StandardNormal);
                    let c: f64 = rng.sample(StandardNormal);
                    let mean = (a + b + c) / 3.0;
                    xx[n] = diagonal * (a - mean);
                    yy[n] = diagonal * (b - mean);
                    zz[n] = diagonal * (c - mean);
                    yz[n] = sigma * rng.sample::<f64, _>(StandardNormal);
                    xy[n] = edge * rng.sample::<f64, _>(StandardNormal);
                    xz[n] = edge * rng.sample::<f64, _>(StandardNormal);
                }
            });
        if g.periodic_x {
            xy_end.copy_from_slice(&xy_cells[..plane]);
            xz_end.copy_from_slice(&xz_cells[..plane]);
        } else {
            let mut rng = plane_stream(seed, draw, g.nx);
            let edge = sigma * sqrt2;
            for (xy, xz) in xy_end.iter_mut().zip(xz_end.iter_mut()) {
                *xy = edge * rng.sample::<f64, _>(StandardNormal);
                *xz = edge * rng.sample::<f64, _>(StandardNormal);
            }
        }
    }

    /// Writes ∇·S / ρ of the current draw on the faces into `out`, m/s².
    pub fn divergence(&self, g: &Grid, density: f64, out: &mut Velocity) {
        let (nx, ny, nz) = (g.nx, g.ny, g.nz);
        let plane = g.plane_len();
        let s = 1.0 / (density * g.h);
        let [sxx, syy, szz] = &self.diagonal;
        let (xy, xz, yz) = (&self.xy, &self.xz, &self.yz);
        let periodic = g.periodic_x;
        out.u
            .par_chunks_mut(plane)
            .enumerate()
            .for_each(|(i, row)| {
                for j in 0..ny {
                    let jp = wrap_next(j, ny);
                    for k in 0..nz {
                        let kp = wrap_next(k, nz);
                        // S_xx across the face; at a bounded end the ghost is −S_xx.
                        let dxx = match (i, periodic) {
                            (0, true) => sxx[g.index(0, j, k)] - sxx[g.index(nx - 1, j, k)],
                            (0, false) => 2.0 * sxx[g.index(0, j, k)],
                            (i, true) if i == nx => {
                                sxx[g.index(0, j, k)] - sxx[g.index(nx - 1, j, k)]
                            }
                            (i, false) if i == nx => -2.0 * sxx[g.index(nx - 1, j, k)],
                            (i, _) => sxx[g.index(i, j, k)] - sxx[g.index(i - 1, j, k)],
                        };
                        let dxy = xy[g.index(i, jp, k)] - xy[g.index(i, j, k)];
                        let dxz = xz[g.index(i, j, kp)] - xz[g.index(i, j, k)];
                        row[j * nz + k] = s * (dxx + dxy + dxz);
                    }
                }
            });
        let tangential = |comp: &mut [f64], x_edges: &[f64], diagonal: &[f64], along_y: bool| {
            comp.par_chunks_mut(plane).enumerate().for_each(|(i, row)| {
                for j in 0..ny {
                    for k in 0..nz {
                        let here = g.index(i, j, k);
                        // The component's own direction (backward, to the cell centre) and
                        // the other transverse one (forward, to the y–z edge).
                        let (own_prev, other_next) = if along_y {
                            (
                                g.index(i, wrap_prev(j, ny), k),
                                g.index(i, j, wrap_next(k, nz)),
                            )
                        } else {
                            (
                                g.index(i, j, wrap_prev(k, nz)),
                                g.index(i, wrap_next(j, ny), k),
                            )
                        };
                        let dx = x_edges[g.index(i + 1, j, k)] - x_edges[here];
                        let d_own = diagonal[here] - diagonal[own_prev];
                        let d_other = yz[other_next] - yz[here];
                        // Summed in y, z order.
                        let (dy, dz) = if along_y {
                            (d_own, d_other)
                        } else {
                            (d_other, d_own)
                        };
                        row[j * nz + k] = s * (dx + dy + dz);
                    }
                }
            });
        };
        tangential(&mut out.v, xy, syy, true);
        tangential(&mut out.w, xz, szz, false);
    }

    /// The current draw's stress at cell `n` (diagonal) and edge `n` (off-diagonal):
    /// [S_xx, S_yy, S_zz, S_xy, S_xz, S_yz], Pa.
    pub fn sample(&self, n: usize) -> [f64; 6] {
        [
            self.diagonal[0][n],
            self.diagonal[1][n],
            self.diagonal[2][n],
            self.xy[n],
            self.xz[n],
            self.yz[n],
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stress has the Landau–Lifshitz covariances: diagonal (4/3) σ², diagonal pairs
    /// −(2/3) σ², off-diagonal σ², trace zero, off-diagonal pairs uncorrelated.
    #[test]
    fn stress_has_the_landau_lifshitz_covariance() {
        let g = Grid::periodic(16, 16, 16, 1e-8);
        let mut s = RandomStress::new(&g, 4e-21, 1e-3, 3);
        let tau = 1e-10;
        let sigma2 = s.amplitude(&g, tau).powi(2);
        let mut m = [[0.0f64; 6]; 6];
        let mut trace = 0.0f64;
        let draws = 20;
        for _ in 0..draws {
            s.draw(&g, tau);
            for n in 0..g.cells() {
                let x = s.sample(n);
                trace = trace.max((x[0] + x[1] + x[2]).abs());
                for (row, xa) in m.iter_mut().zip(x) {
                    for (cell, xb) in row.iter_mut().zip(x) {
                        *cell += xa * xb;
                    }
                }
            }
        }
        let count = (draws * g.cells()) as f64;
        let expect = |a: usize, b: usize| match (a < 3, b < 3) {
            (true, true) if a == b => 4.0 / 3.0,
            (true, true) => -2.0 / 3.0,
            (false, false) if a == b => 1.0,
            _ => 0.0,
        };
        // 81 920 samples: the standard error of a covariance is ≈ 1.4/√n ≈ 0.005 (σ² units).
        for (a, row) in m.iter().enumerate() {
            for (b, cell) in row.iter().enumerate() {
                let c = cell / count / sigma2;
                assert!(
                    (c - expect(a, b)).abs() < 0.03,
                    "cov[{a}][{b}] = {c}, expected {}",
                    expect(a, b)
                );
            }
        }
        assert!(trace < 1e-9 * sigma2.sqrt(), "trace {trace}");
    }

    /// The same counter gives the same stress; the next draw and another seed differ.
    #[test]
    fn draws_are_reproducible_and_fresh() {
        let g = Grid::new(6, 4, 5, 1e-8);
        let mut a = RandomStress::new(&g, 4e-21, 1e-3, 1);
        let mut b = RandomStress::new(&g, 4e-21, 1e-3, 1);
        let mut c = RandomStress::new(&g, 4e-21, 1e-3, 2);
        a.draw(&g, 1e-10);
        b.draw(&g, 1e-10);
        c.draw(&g, 1e-10);
        assert_eq!(a.xy, b.xy);
        assert_eq!(a.diagonal, b.diagonal);
        assert_ne!(a.xy, c.xy);
        let first = a.yz.clone();
        a.draw(&g, 1e-10);
        assert_ne!(a.yz, first);
    }

    /// On a periodic box the divergence of any stress field sums to zero over each
    /// component: the noise adds no net momentum.
    #[test]
    fn periodic_divergence_adds_no_momentum() {
        let g = Grid::periodic(8, 6, 10, 1e-8);
        let mut s = RandomStress::new(&g, 4e-21, 1e-3, 5);
        s.draw(&g, 1e-10);
        let mut out = Velocity::zeros(&g);
        s.divergence(&g, 1000.0, &mut out);
        let distinct = g.nx * g.plane_len();
        for c in out.components() {
            let sum: f64 = c[..distinct].iter().sum();
            let scale = c.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            assert!(
                sum.abs() < 1e-12 * scale * distinct as f64,
                "{sum} vs {scale}"
            );
        }
    }
}
