//! Where two flux curves cross (paper §3.2: "t = 6 µs is the time when the flux curve for
//! dm = 3d intersects with that for dm = 2.5d in Fig. 3, that is, the flux J is 0.16").
//!
//! A curve is a list of (x, J) points with x increasing: x is the time, or the permeate
//! volume per area V of the paper's Fig. 3. Runs are compared on one grid: each run's
//! interval-mean flux is smoothed by a centred moving mean, interpolated linearly onto
//! the grid, and averaged over a group of runs (seeds, or pores). A crossing is a sign
//! change of the difference of two curves on the grid, placed by linear interpolation
//! between the two grid points around it.

/// The value of the piecewise-linear curve `points` (x increasing) at `x`; `None`
/// outside its range.
pub fn interpolate(points: &[(f64, f64)], x: f64) -> Option<f64> {
    let (first, last) = (points.first()?, points.last()?);
    if !(first.0..=last.0).contains(&x) {
        return None;
    }
    // The first point at or beyond x: k = 0 only where x is the first point; otherwise
    // points[k - 1].0 < x ≤ points[k].0, so the division is by a positive width.
    let k = points.partition_point(|p| p.0 < x);
    if k == 0 {
        return Some(first.1);
    }
    let (a, b) = (points[k - 1], points[k]);
    Some(a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0))
}

/// The centred moving mean of `points` over a window of width `window` in x: each point
/// becomes the mean of the points within ±window/2 of it (itself included). With thermal
/// fluctuations a one-pore flux jitters by a few % from interval to interval; without the
/// smoothing that jitter makes crossings where two curves run close.
///
/// Points spaced by a whole fraction of the half-window (0.1 µs rows, a 0.2 µs window)
/// sit on its edges up to round-off; a relative margin of 1e-9 takes both in, so the
/// window stays centred.
pub fn moving_mean(points: &[(f64, f64)], window: f64) -> Vec<(f64, f64)> {
    assert!(window >= 0.0, "a window of {window}: expected 0 or more");
    let half = 0.5 * window * (1.0 + 1e-9);
    let (mut lo, mut hi, mut sum) = (0usize, 0usize, 0.0f64);
    points
        .iter()
        .map(|&(x, _)| {
            while hi < points.len() && points[hi].0 <= x + half {
                sum += points[hi].1;
                hi += 1;
            }
            while points[lo].0 < x - half {
                sum -= points[lo].1;
                lo += 1;
            }
            (x, sum / (hi - lo) as f64)
        })
        .collect()
}

/// `curve` at each x of `grid` (NaN where it does not reach).
pub fn on_grid(curve: &[(f64, f64)], grid: &[f64]) -> Vec<(f64, f64)> {
    grid.iter()
        .map(|&x| (x, interpolate(curve, x).unwrap_or(f64::NAN)))
        .collect()
}

/// The pointwise mean of curves already on one grid (`on_grid`).
pub fn pointwise_mean(on_one_grid: &[Vec<(f64, f64)>]) -> Vec<(f64, f64)> {
    let n = on_one_grid.len() as f64;
    (0..on_one_grid.first().map_or(0, Vec::len))
        .map(|i| {
            let sum: f64 = on_one_grid.iter().map(|c| c[i].1).sum();
            (on_one_grid[0][i].0, sum / n)
        })
        .collect()
}

/// `n` + 1 evenly spaced points from the largest first x to the smallest last x of
/// `curves`: the range every curve covers. `None` when they share no range.
pub fn common_grid<C: AsRef<[(f64, f64)]>>(curves: &[C], n: usize) -> Option<Vec<f64>> {
    let lo = curves
        .iter()
        .map(|c| c.as_ref().first().map_or(f64::INFINITY, |p| p.0))
        .fold(f64::NEG_INFINITY, f64::max);
    let hi = curves
        .iter()
        .map(|c| c.as_ref().last().map_or(f64::NEG_INFINITY, |p| p.0))
        .fold(f64::INFINITY, f64::min);
    if !(lo.is_finite() && hi.is_finite()) || lo >= hi || n == 0 {
        return None;
    }
    // The last point is hi itself: lo + (hi − lo)·n/n may round past it.
    Some(
        (0..=n)
            .map(|k| {
                if k == n {
                    hi
                } else {
                    lo + (hi - lo) * k as f64 / n as f64
                }
            })
            .collect(),
    )
}

/// One crossing of curve A with curve B.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Crossing {
    /// Where (time in s, or permeate volume per area in m).
    pub x: f64,
    /// The flux there (m/s).
    pub flux: f64,
    /// True where A goes from above B to below it.
    pub a_falls_below: bool,
}

/// The crossings of `a` and `b`, two curves sampled at the same x (the same grid).
/// A point where the two are equal counts once, as a crossing only if the sign of the
/// difference on its two sides differs (a touch is not a crossing). A point where either
/// is not finite breaks the curve: no crossing is placed across it.
pub fn crossings(a: &[(f64, f64)], b: &[(f64, f64)]) -> Vec<Crossing> {
    assert_eq!(a.len(), b.len(), "curves on one grid");
    let diff: Vec<(f64, f64)> = a.iter().zip(b).map(|(p, q)| (p.0, p.1 - q.1)).collect();
    let mut out = Vec::new();
    // The last nonzero difference and its point, since the last break.
    let mut prev: Option<(usize, f64)> = None;
    for (k, &(_, d)) in diff.iter().enumerate() {
        if !d.is_finite() {
            prev = None;
            continue;
        }
        if d == 0.0 {
            continue;
        }
        if let Some((j, dj)) = prev {
            if dj.signum() != d.signum() {
                let (xj, xk) = (diff[j].0, diff[k].0);
                // Linear in between; a run of exact zeros puts it at their middle.
                let x = if k == j + 1 {
                    xj + (xk - xj) * dj / (dj - d)
                } else {
                    0.5 * (diff[j + 1].0 + diff[k - 1].0)
                };
                out.push(Crossing {
                    x,
                    flux: interpolate(a, x).unwrap_or(f64::NAN),
                    a_falls_below: dj > 0.0,
                });
            }
        }
        prev = Some((k, d));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn interpolation_is_linear_between_points_and_none_outside() {
        let c = [(0.0, 1.0), (1.0, 3.0), (3.0, -1.0)];
        assert_eq!(interpolate(&c, 0.0), Some(1.0));
        assert_relative_eq!(interpolate(&c, 0.25).unwrap(), 1.5, epsilon = 1e-15);
        assert_relative_eq!(interpolate(&c, 2.0).unwrap(), 1.0, epsilon = 1e-15);
        assert_eq!(interpolate(&c, 3.0), Some(-1.0));
        assert_eq!(interpolate(&c, -0.1), None);
        assert_eq!(interpolate(&c, 3.1), None);
    }

    #[test]
    fn moving_mean_averages_the_window_and_keeps_a_line_a_line_inside() {
        let c: Vec<(f64, f64)> = (0..11).map(|k| (k as f64, 2.0 * k as f64)).collect();
        let m = moving_mean(&c, 2.0);
        // Inside, ±1 holds three points whose mean is the centre's value.
        for &(x, y) in &m[1..10] {
            assert_relative_eq!(y, 2.0 * x, epsilon = 1e-12);
        }
        // At the ends the window is cut: (0 + 2)/2 and (18 + 20)/2.
        assert_relative_eq!(m[0].1, 1.0, epsilon = 1e-12);
        assert_relative_eq!(m[10].1, 19.0, epsilon = 1e-12);
        // An alternating jitter ±1 about 5 averages to within 1/3 of 5 over 3 points.
        let j: Vec<(f64, f64)> = (0..9)
            .map(|k| (k as f64, 5.0 + if k % 2 == 0 { 1.0 } else { -1.0 }))
            .collect();
        for &(_, y) in &moving_mean(&j, 2.0)[1..8] {
            assert!((y - 5.0).abs() <= 1.0 / 3.0 + 1e-12, "{y}");
        }
    }

    #[test]
    fn moving_mean_stays_centred_when_the_window_edges_meet_rows() {
        // Rows at the middles of 0.1 µs intervals, written as a run writes them, and a
        // 0.2 µs window: every inner window must hold three points, so a line stays a line.
        let c: Vec<(f64, f64)> = (0..80)
            .map(|k| {
                let t: f64 = format!("{:.6e}", (k as f64 + 0.5) * 0.1e-6)
                    .parse()
                    .unwrap();
                (t, 1.0 - 1e5 * t)
            })
            .collect();
        for &(x, y) in &moving_mean(&c, 0.2e-6)[1..79] {
            assert_relative_eq!(y, 1.0 - 1e5 * x, epsilon = 1e-12);
        }
    }

    #[test]
    fn a_gap_breaks_a_curve_and_the_grid_ends_at_the_common_end() {
        let grid: Vec<f64> = (0..=4).map(|k| k as f64).collect();
        let mut a: Vec<(f64, f64)> = grid.iter().map(|&t| (t, 2.0 - t)).collect();
        a[2].1 = f64::NAN;
        let zero: Vec<(f64, f64)> = grid.iter().map(|&t| (t, 0.0)).collect();
        assert!(
            crossings(&a, &zero).is_empty(),
            "no crossing across the gap"
        );
        // Ends that lo + (hi − lo)·n/n would round past.
        let (lo, hi) = (0.123456789e-6, 7.987654321e-6);
        for n in [97, 320, 1001] {
            let g = common_grid(&[vec![(lo, 0.0), (hi, 0.0)]], n).unwrap();
            assert_eq!(*g.last().unwrap(), hi);
            assert_eq!(g.len(), n + 1);
        }
    }

    #[test]
    fn two_lines_cross_where_algebra_says() {
        // J_a = 1 − t, J_b = 0.2 + 0.2 t cross at t = 2/3, J = 1/3.
        let grid: Vec<f64> = (0..=10).map(|k| 0.1 * k as f64).collect();
        let a: Vec<(f64, f64)> = grid.iter().map(|&t| (t, 1.0 - t)).collect();
        let b: Vec<(f64, f64)> = grid.iter().map(|&t| (t, 0.2 + 0.2 * t)).collect();
        let c = crossings(&a, &b);
        assert_eq!(c.len(), 1);
        assert_relative_eq!(c[0].x, 2.0 / 3.0, epsilon = 1e-12);
        assert_relative_eq!(c[0].flux, 1.0 / 3.0, epsilon = 1e-12);
        assert!(c[0].a_falls_below);
        // And back: B against A rises above.
        assert!(!crossings(&b, &a)[0].a_falls_below);
    }

    #[test]
    fn a_touch_is_not_a_crossing_and_parallel_curves_never_cross() {
        let grid: Vec<f64> = (0..=4).map(|k| k as f64).collect();
        // |t − 2| touches zero at t = 2 without changing sign.
        let a: Vec<(f64, f64)> = grid.iter().map(|&t| (t, (t - 2.0).abs())).collect();
        let zero: Vec<(f64, f64)> = grid.iter().map(|&t| (t, 0.0)).collect();
        assert!(crossings(&a, &zero).is_empty());
        let up: Vec<(f64, f64)> = grid.iter().map(|&t| (t, t + 1.0)).collect();
        let line: Vec<(f64, f64)> = grid.iter().map(|&t| (t, t)).collect();
        assert!(crossings(&up, &line).is_empty());
        // A sign change through an exact zero is one crossing, at the zero.
        let s: Vec<(f64, f64)> = grid.iter().map(|&t| (t, 2.0 - t)).collect();
        let c = crossings(&s, &zero);
        assert_eq!(c.len(), 1);
        assert_relative_eq!(c[0].x, 2.0, epsilon = 1e-12);
    }

    #[test]
    fn the_mean_of_curves_on_their_common_grid() {
        let a = vec![(0.0, 0.0), (2.0, 2.0)];
        let b = vec![(0.5, 1.0), (3.0, 1.0)];
        let grid = common_grid(&[a.clone(), b.clone()], 3).unwrap();
        assert_eq!(grid, vec![0.5, 1.0, 1.5, 2.0]);
        let m = pointwise_mean(&[on_grid(&a, &grid), on_grid(&b, &grid)]);
        for &(x, y) in &m {
            assert_relative_eq!(y, 0.5 * (x + 1.0), epsilon = 1e-12);
        }
        assert!(common_grid(
            &[vec![(0.0, 0.0), (1.0, 0.0)], vec![(2.0, 0.0), (3.0, 0.0)]],
            4
        )
        .is_none());
    }
}
