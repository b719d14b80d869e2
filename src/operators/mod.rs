//! Discrete operators of the staggered grid. Each is a pure stencil function; the name says
//! where the result lives. x boundary treatment (DESIGN.md §2): at the feed and permeate
//! faces ∂u/∂x = 0 (mirror ghost), v = w = 0 (antisymmetric ghost), pressure perturbation 0
//! (antisymmetric ghost). With these, divergence ∘ gradient is exactly the Laplacian the
//! Poisson solver inverts, so a projection leaves ∇·v at round-off. On a periodic grid
//! the x ends wrap instead (the x-face plane nx is plane 0 again).

use rayon::prelude::*;

use crate::grid::{wrap_next, wrap_prev, Grid};

/// A velocity field on the staggered grid: u on x-faces (nx+1 planes), v on y-faces, w on
/// z-faces (nx planes each), m/s.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Velocity {
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub w: Vec<f64>,
}

impl Velocity {
    pub fn zeros(g: &Grid) -> Self {
        use crate::grid::Location::*;
        Velocity {
            u: g.zeros(FaceX),
            v: g.zeros(FaceY),
            w: g.zeros(FaceZ),
        }
    }

    /// The three components as mutable slices.
    pub fn components_mut(&mut self) -> [&mut Vec<f64>; 3] {
        [&mut self.u, &mut self.v, &mut self.w]
    }

    pub fn components(&self) -> [&Vec<f64>; 3] {
        [&self.u, &self.v, &self.w]
    }

    /// Sets every component to zero.
    pub fn set_zero(&mut self) {
        for c in self.components_mut() {
            c.par_iter_mut().for_each(|x| *x = 0.0);
        }
    }

    /// `self += scale · other`, component by component.
    pub fn add_scaled(&mut self, scale: f64, other: &Velocity) {
        for (a, b) in self.components_mut().into_iter().zip(other.components()) {
            a.par_iter_mut()
                .zip(b.par_iter())
                .for_each(|(a, b)| *a += scale * b);
        }
    }

    /// Largest component magnitude, m/s.
    pub fn max_abs(&self) -> f64 {
        self.components()
            .iter()
            .map(|c| {
                c.par_iter()
                    .fold(|| 0.0f64, |m, x| m.max(x.abs()))
                    .reduce(|| 0.0, f64::max)
            })
            .fold(0.0, f64::max)
    }
}

/// Divergence at cell centres, 1/s.
pub fn divergence_center(g: &Grid, vel: &Velocity, out: &mut [f64]) {
    let (ny, nz) = (g.ny, g.nz);
    let inv_h = 1.0 / g.h;
    out.par_chunks_mut(g.plane_len())
        .enumerate()
        .for_each(|(i, plane)| {
            for j in 0..ny {
                let jp = wrap_next(j, ny);
                for k in 0..nz {
                    let kp = wrap_next(k, nz);
                    let c = g.index(i, j, k);
                    plane[j * nz + k] = (vel.u[g.index(i + 1, j, k)] - vel.u[c]
                        + vel.v[g.index(i, jp, k)]
                        - vel.v[c]
                        + vel.w[g.index(i, j, kp)]
                        - vel.w[c])
                        * inv_h;
                }
            }
        });
}

/// `vel += scale · ∇p` on the faces (p at cell centres, zero on the x end faces, or
/// periodic).
pub fn add_gradient(g: &Grid, p: &[f64], scale: f64, vel: &mut Velocity) {
    let (nx, ny, nz) = (g.nx, g.ny, g.nz);
    let periodic = g.periodic_x;
    let s = scale / g.h;
    vel.u
        .par_chunks_mut(g.plane_len())
        .enumerate()
        .for_each(|(i, plane)| {
            for j in 0..ny {
                for k in 0..nz {
                    let right = if i < nx { p[g.index(i, j, k)] } else { 0.0 };
                    let left = if i > 0 { p[g.index(i - 1, j, k)] } else { 0.0 };
                    // Ghost = −value: the face value is zero, the gradient twice the half-cell.
                    let grad = match (i == 0 || i == nx, periodic) {
                        (true, true) => p[g.index(0, j, k)] - p[g.index(nx - 1, j, k)],
                        (true, false) if i == 0 => 2.0 * right,
                        (true, false) => -2.0 * left,
                        _ => right - left,
                    };
                    plane[j * nz + k] += s * grad;
                }
            }
        });
    vel.v
        .par_chunks_mut(g.plane_len())
        .enumerate()
        .for_each(|(i, plane)| {
            for j in 0..ny {
                let jm = wrap_prev(j, ny);
                for k in 0..nz {
                    plane[j * nz + k] += s * (p[g.index(i, j, k)] - p[g.index(i, jm, k)]);
                }
            }
        });
    vel.w
        .par_chunks_mut(g.plane_len())
        .enumerate()
        .for_each(|(i, plane)| {
            for j in 0..ny {
                for k in 0..nz {
                    let km = wrap_prev(k, nz);
                    plane[j * nz + k] += s * (p[g.index(i, j, k)] - p[g.index(i, j, km)]);
                }
            }
        });
}

/// Largest |∇·v| h / max|v| over the grid: the projection's round-off measure.
pub fn relative_divergence(g: &Grid, vel: &Velocity, scratch: &mut [f64]) -> f64 {
    divergence_center(g, vel, scratch);
    let max_div = scratch
        .par_iter()
        .fold(|| 0.0f64, |m, x| m.max(x.abs()))
        .reduce(|| 0.0, f64::max);
    let vmax = vel.max_abs();
    if vmax > 0.0 {
        max_div * g.h / vmax
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::{SpectralSolver, XBoundary};

    #[test]
    fn divergence_of_gradient_is_the_solver_laplacian() {
        let g = Grid::new(6, 4, 8, 0.3);
        let p: Vec<f64> = (0..g.cells())
            .map(|n| ((n * 37 % 11) as f64).sin())
            .collect();
        let mut vel = Velocity::zeros(&g);
        add_gradient(&g, &p, 1.0, &mut vel);
        let mut div = vec![0.0; g.cells()];
        divergence_center(&g, &vel, &mut div);
        let lap = SpectralSolver::new(6, 4, 8, 0.3, XBoundary::DirichletAtFace, 0.0, 1.0);
        let mut reference = vec![0.0; g.cells()];
        lap.apply(&p, &mut reference);
        for (a, b) in div.iter().zip(&reference) {
            assert!((a - b).abs() < 1e-12 * (1.0 + b.abs()));
        }
    }

    #[test]
    fn periodic_divergence_of_gradient_is_the_periodic_laplacian() {
        let g = Grid::periodic(6, 4, 8, 0.3);
        let p: Vec<f64> = (0..g.cells())
            .map(|n| ((n * 37 % 11) as f64).sin())
            .collect();
        let mut vel = Velocity::zeros(&g);
        add_gradient(&g, &p, 1.0, &mut vel);
        let nx_plane = g.nx * g.plane_len();
        assert_eq!(vel.u[..g.plane_len()], vel.u[nx_plane..]);
        let mut div = vec![0.0; g.cells()];
        divergence_center(&g, &vel, &mut div);
        let lap = SpectralSolver::new(6, 4, 8, 0.3, XBoundary::Periodic, 0.0, 1.0);
        let mut reference = vec![0.0; g.cells()];
        lap.apply(&p, &mut reference);
        for (a, b) in div.iter().zip(&reference) {
            assert!((a - b).abs() < 1e-12 * (1.0 + b.abs()));
        }
    }
}
