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
    if x < first.0 || x > last.0 {
        return None;
    }
    // The first point at or beyond x; x ≥ first.0, so k ≥ 1 unless x is the first point.
    let k = points.partition_point(|p| p.0 < x);
    if k == 0 {
        return Some(first.1);
    }
    let (a, b) = (points[k - 1], points[k]);
    if b.0 == a.0 {
        return Some(b.1);
    }
    Some(a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0))
}

/// The centred moving mean of `points` over a window of width `window` in x: each point
/// becomes the mean of the points within ±window/2 of it (itself included). With thermal
/// fluctuations a one-pore flux jitters by a few % from interval to interval; without the
/// smoothing that jitter makes crossings where two curves run close.
pub fn moving_mean(points: &[(f64, f64)], window: f64) -> Vec<(f64, f64)> {
    let half = 0.5 * window;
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

/// The mean of `curves` at each x of `grid` (every curve must cover the grid).
pub fn mean_on(curves: &[Vec<(f64, f64)>], grid: &[f64]) -> Vec<(f64, f64)> {
    grid.iter()
        .map(|&x| {
            let sum: f64 = curves
                .iter()
                .map(|c| interpolate(c, x).unwrap_or(f64::NAN))
                .sum();
            (x, sum / curves.len() as f64)
        })
        .collect()
}

/// `n` + 1 evenly spaced points from the largest first x to the smallest last x of
/// `curves`: the range every curve covers. `None` when they share no range.
pub fn common_grid(curves: &[Vec<(f64, f64)>], n: usize) -> Option<Vec<f64>> {
    let lo = curves
        .iter()
        .map(|c| c.first().map_or(f64::INFINITY, |p| p.0))
        .fold(f64::NEG_INFINITY, f64::max);
    let hi = curves
        .iter()
        .map(|c| c.last().map_or(f64::NEG_INFINITY, |p| p.0))
        .fold(f64::INFINITY, f64::min);
    if !(lo.is_finite() && hi.is_finite()) || lo >= hi || n == 0 {
        return None;
    }
    Some(
        (0..=n)
            .map(|k| lo + (hi - lo) * k as f64 / n as f64)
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
/// difference on its two sides differs (a touch is not a crossing).
pub fn crossings(a: &[(f64, f64)], b: &[(f64, f64)]) -> Vec<Crossing> {
    assert_eq!(a.len(), b.len(), "curves on one grid");
    let diff: Vec<(f64, f64)> = a
        .iter()
        .zip(b)
        .filter(|(p, q)| p.1.is_finite() && q.1.is_finite())
        .map(|(p, q)| (p.0, p.1 - q.1))
        .collect();
    let mut out = Vec::new();
    // The last nonzero difference and its point.
    let mut prev: Option<(usize, f64)> = None;
    for (k, &(_, d)) in diff.iter().enumerate() {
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
        let m = mean_on(&[a.clone(), b.clone()], &grid);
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
