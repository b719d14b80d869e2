//! Where the smoothed-profile scheme puts its no-slip wall, and the sub-step that puts it
//! on the nominal surface.
//!
//! One step of the scheme near a rigid wall at rest is: Crank–Nicolson viscosity over τ,
//! then the forcing `v ← (1 − φ) v`. Viscosity carries momentum a distance ~√(ν τ) into the
//! body before the forcing removes it, so the effective wall sits inside the solid for
//! large τ (flux too high: +25 % for a 150 nm channel at the paper's 0.4 ns) and, for small τ,
//! in the fluid-side tail of φ (flux too low). For a flat wall the offset δ (in cells)
//! depends only on `c = ν τ / h²` and on ξ/h. This module computes δ(c) from the exact steady
//! state of the discrete scheme in a plane channel (1-D, flat walls: a closed-form problem
//! that none of the validation checks — pipe, membrane, sphere drag — uses), and picks the
//! number of viscous sub-steps K per fluid step whose `c = ν dt /(K h²)` makes |δ| smallest.
//!
//! Steady state of the 1-D step with u = Φ y (Φ = diag(1−φ)), y the viscous result:
//! `(I − αL) y = (I + αL) Φ y + τ g (1 − φ)`, i.e. `[diag(φ) − α L diag(2 − φ)] y = τ g (1−φ)`
//! with α = c/2 (h = ν = 1): one small dense solve.

use crate::geometry::smoothed_profile;
use crate::solver::dense::gauss_solve;

/// Half-width of the calibration channel, cells: wide enough that curvature-free
/// flat-wall behaviour is measured (δ changes by < 0.002 cells from 20 to 40).
const CHANNEL_HALF_WIDTH: f64 = 40.0;
/// Solid on each side of the channel, cells (φ has decayed to 0 or 1 well within it).
const SOLID_CELLS: usize = 12;
/// Positions of the channel relative to the grid that are averaged over.
const OFFSETS: usize = 4;

/// Effective-wall offset δ/h of the scheme for a flat wall, positive into the solid (flux
/// too high), for one sub-step `c = ν τ / h²` and interface width ξ/h.
pub fn plane_wall_offset(c: f64, xi_cells: f64) -> f64 {
    let b = CHANNEL_HALF_WIDTH;
    let n = (2.0 * b) as usize + 2 * SOLID_CELLS;
    let alpha = 0.5 * c;
    let mut delta_sum = 0.0;
    for o in 0..OFFSETS {
        let centre = 0.5 * n as f64 + o as f64 / OFFSETS as f64;
        let phi: Vec<f64> = (0..n)
            .map(|j| smoothed_profile(((j as f64 + 0.5) - centre).abs() - b, xi_cells))
            .collect();
        // Dense periodic system: diag(φ) − α L diag(2 − φ); L = (1, −2, 1).
        let mut a = vec![vec![0.0; n + 1]; n];
        for j in 0..n {
            let jm = (j + n - 1) % n;
            let jp = (j + 1) % n;
            a[j][j] += phi[j] + 2.0 * alpha * (2.0 - phi[j]);
            a[j][jm] -= alpha * (2.0 - phi[jm]);
            a[j][jp] -= alpha * (2.0 - phi[jp]);
            a[j][n] = c * (1.0 - phi[j]); // τ g (1 − φ) with g = 1
        }
        let y = gauss_solve(a);
        let flux: f64 = y.iter().zip(&phi).map(|(y, p)| y * (1.0 - p)).sum();
        // Exact: per step the drive adds τ g, so the steady flux is that of g = 1 per unit
        // time with ν = 1: Q = 2 b³ / 3 in cells. Q ∝ (b + δ)³.
        let exact = 2.0 * b * b * b / 3.0;
        delta_sum += b * ((flux / exact).cbrt() - 1.0);
    }
    delta_sum / OFFSETS as f64
}

/// The sub-step number c₀ = ν τ / h² at which the flat-wall offset vanishes (bisection;
/// δ(c) increases with c).
pub fn zero_offset_substep(xi_cells: f64) -> f64 {
    let (mut lo, mut hi) = (1e-3f64, 100.0f64);
    if plane_wall_offset(lo, xi_cells) > 0.0 {
        return lo;
    }
    if plane_wall_offset(hi, xi_cells) < 0.0 {
        return hi;
    }
    for _ in 0..40 {
        let mid = (lo * hi).sqrt();
        if plane_wall_offset(mid, xi_cells) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    (lo * hi).sqrt()
}

/// The viscous sub-step choice of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SubstepChoice {
    /// Sub-steps per fluid step.
    pub count: u32,
    /// ν τ / h² of one sub-step.
    pub c: f64,
    /// Flat-wall offset at that c, cells.
    pub offset_cells: f64,
}

/// Picks K for fluid step dt: the integer near ν dt /(c₀ h²) with the smaller |δ|.
/// `requested` > 0 forces K (1 = the paper's plain scheme).
pub fn choose_substeps(nu: f64, dt: f64, h: f64, xi_cells: f64, requested: u32) -> SubstepChoice {
    let c_total = nu * dt / (h * h);
    let evaluate = |k: u32| {
        let c = c_total / f64::from(k);
        SubstepChoice {
            count: k,
            c,
            offset_cells: plane_wall_offset(c, xi_cells),
        }
    };
    if requested > 0 {
        return evaluate(requested);
    }
    let ideal = c_total / zero_offset_substep(xi_cells);
    let below = evaluate((ideal.floor() as u32).max(1));
    let above = evaluate((ideal.ceil() as u32).max(1));
    if below.offset_cells.abs() <= above.offset_cells.abs() {
        below
    } else {
        above
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The DESIGN.md table (plane channel, half-width 150 nm, ξ = h = d/9): +25 % at 0.4 ns,
    /// +4 % at 0.1 ns, −12 % at 0.025 ns. Flux error ≈ 3δ/b for b = 13.5 cells; the
    /// flat-wall δ here omits no curvature (plane walls), so only the finite-b and grid-offset
    /// averaging differ: agree within 2 % of flux.
    #[test]
    fn reproduces_the_design_channel_table() {
        let h2_over_nu = (100e-9f64 / 9.0).powi(2) / 1e-6;
        for &(dt, flux_error) in &[(0.4e-9, 0.25), (0.1e-9, 0.04), (0.025e-9, -0.12)] {
            let delta = plane_wall_offset(dt / h2_over_nu, 1.0);
            let b = 13.5;
            let predicted = ((b + delta) / b).powi(3) - 1.0;
            assert!(
                (predicted - flux_error).abs() < 0.02,
                "dt {dt}: predicted {predicted}, table {flux_error}"
            );
        }
    }

    #[test]
    fn zero_offset_substep_is_a_root() {
        let c0 = zero_offset_substep(1.0);
        assert!(c0 > 0.4 && c0 < 0.9, "{c0}");
        assert!(plane_wall_offset(c0, 1.0).abs() < 1e-6);
    }

    #[test]
    fn paper_step_at_d9_takes_about_five_substeps() {
        let choice = choose_substeps(1e-6, 0.4e-9, 100e-9 / 9.0, 1.0, 0);
        assert!((4..=6).contains(&choice.count), "{choice:?}");
        assert!(choice.offset_cells.abs() < 0.1);
        assert_eq!(choose_substeps(1e-6, 0.4e-9, 100e-9 / 9.0, 1.0, 1).count, 1);
    }
}
