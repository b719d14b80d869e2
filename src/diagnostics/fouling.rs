//! The fouling mode from the shape of Rt(t) (paper §3, Figs. 4 and 15; DESIGN.md §5).
//!
//! Within a stage two fits of Rt(t) are made, after the flow's start-up and without the
//! first and last half-windows:
//!
//! - the **smoothed second derivative**: a local quadratic least-squares fit over a centred
//!   window of [`smoothing_window`] (a Savitzky–Golay filter that also takes unequal
//!   spacing), with its standard error from the residuals. Its sign changes between
//!   samples significant at [`SIGNIFICANCE`] standard errors are listed (`sign_changes`),
//!   dated where Rt'' crosses zero. They show the local structure, noise included: a
//!   particle entering or leaving a pore moves Rt by a few % within one window.
//! - the **mode**, from one quadratic least-squares fit over each half of the tested span
//!   (the mean curvature of each half), each sign counted only when beyond
//!   [`SIGNIFICANCE`] standard errors (from the fit's residuals and covariance):
//!   - positive, then negative: **"pore filling then cake"** (resistance first
//!     accelerating as pores close, then growing ever slower as the cake's flux falls:
//!     the S shape of the paper's Fig. 4); the inflection time is the local curve's first
//!     change from positive to negative between the halves' centres (else where the two
//!     halves' curvatures interpolate to zero);
//!   - negative in the first half, and not positive in the second: **"cake"**,
//!     concave-down from the start, no inflection;
//!   - positive in the first half, and not negative in the second: **"pore filling"**;
//!   - the first half insignificant: **"undetermined (Rt'' at the start within its
//!     noise)"** (the mode is how fouling begins); negative then positive:
//!     "undetermined (concave-down, then concave-up)";
//!   - Rt falling (a deposit breaking up): over a half, its fit's slope at the centre
//!     below −3σ; or over the stage, Rt at its end (the mean of the last window) below
//!     its highest window mean by more than 3σ of their difference: "undetermined (Rt
//!     falls within the stage)";
//!   - a stage at pressure factor < 0 (a backwash): **"backwash"**; at 0 (the suspension
//!     at rest, Rt = 0): **"no drive"**.
//!
//! Each half's fit uses all its samples, so noise that flips a local fit's sign leaves it
//! alone: a white-noise Rt is "undetermined" (test), a logistic S "pore filling then cake"
//! at its midpoint, the cake law Rt ∝ √(1 + t/τ) "cake". (A single cubic over the span,
//! tried first, calls the cake law concave-up at the end: its linear Rt'' cannot follow
//! the curvature's t^(−3/2) decay.)

use serde::{Deserialize, Serialize};

use super::statistics::{mean_and_error, Estimate};

/// The smoothing window of a stage of `duration` sampled every `every`: a tenth of the
/// stage, and at least 7 samples.
pub fn smoothing_window(duration: f64, every: f64) -> f64 {
    (0.1 * duration).max(7.0 * every)
}

/// Rt'' at one sample and its standard error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Curvature {
    pub value: f64,
    /// From the fit's residuals, σ² (M⁻¹)₂₂ with σ² = RSS/(n − 3): it takes the residuals
    /// as independent, which neighbouring rows are not quite, so it is a lower bound.
    pub error: f64,
}

/// Second derivative, with its standard error, at each sample of a local quadratic fit
/// over ±window/2 (NaN where the window holds fewer than 5 samples or is degenerate).
pub fn smoothed_second_derivative(t: &[f64], y: &[f64], window: f64) -> Vec<Curvature> {
    let nan = Curvature {
        value: f64::NAN,
        error: f64::NAN,
    };
    (0..t.len())
        .map(|i| {
            // A quadratic's second derivative does not depend on where it is centred, so
            // the fit over the window's samples is the one centred on t_i.
            let (tw, yw): (Vec<f64>, Vec<f64>) = t
                .iter()
                .zip(y)
                .filter(|(&tk, _)| ((tk - t[i]) / window).abs() <= 0.5)
                .map(|(&a, &b)| (a, b))
                .unzip();
            quadratic_fit(&tw, &yw).map_or(nan, |(_, c)| c)
        })
        .collect()
}

/// Gaussian elimination with partial pivoting.
fn solve(mut m: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    for col in 0..n {
        let piv = (col..n).max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))?;
        if m[piv][col].abs() < 1e-300 {
            return None;
        }
        m.swap(col, piv);
        b.swap(col, piv);
        let pivot_row = m[col].clone();
        for r in 0..n {
            if r != col {
                let f = m[r][col] / pivot_row[col];
                for (x, p) in m[r].iter_mut().zip(&pivot_row) {
                    *x -= f * p;
                }
                b[r] -= f * b[col];
            }
        }
    }
    Some((0..n).map(|i| b[i] / m[i][i]).collect())
}

/// The mean curvature of each half of the tested span: a quadratic least-squares fit
/// over each half, Rt'' = 2 c2 with its standard error from the fit's residuals and
/// covariance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HalvesShape {
    pub first: Curvature,
    pub second: Curvature,
    /// dRt/dt at each half's centre, 1/(m s), with its standard error.
    pub first_slope: Curvature,
    pub second_slope: Curvature,
}

/// The slope at the span's centre and the second derivative of a quadratic
/// least-squares fit, each with its standard error (`Curvature` holds both kinds).
pub fn quadratic_fit(t: &[f64], y: &[f64]) -> Option<(Curvature, Curvature)> {
    let n = t.len();
    if n < 5 {
        return None;
    }
    let (t0, t1) = (t[0], t[n - 1]);
    let (mid, half) = (0.5 * (t0 + t1), 0.5 * (t1 - t0));
    let mut m = vec![vec![0.0; 3]; 3];
    let mut b = vec![0.0; 3];
    for (&ti, &yi) in t.iter().zip(y) {
        let s = (ti - mid) / half;
        let pow = [1.0, s, s * s];
        for r in 0..3 {
            for c in 0..3 {
                m[r][c] += pow[r] * pow[c];
            }
            b[r] += pow[r] * yi;
        }
    }
    let c = solve(m.clone(), b)?;
    let inv1 = solve(m.clone(), vec![0.0, 1.0, 0.0])?;
    let inv2 = solve(m, vec![0.0, 0.0, 1.0])?;
    let rss: f64 = t
        .iter()
        .zip(y)
        .map(|(&ti, &yi)| {
            let s = (ti - mid) / half;
            let r = yi - (c[0] + c[1] * s + c[2] * s * s);
            r * r
        })
        .sum();
    let sigma2 = rss / (n - 3) as f64;
    let scale = 2.0 / (half * half);
    Some((
        Curvature {
            value: c[1] / half,
            error: (sigma2 * inv1[1]).max(0.0).sqrt() / half,
        },
        Curvature {
            value: scale * c[2],
            error: scale * (sigma2 * inv2[2]).max(0.0).sqrt(),
        },
    ))
}

/// The two halves' curvatures of the samples (None with fewer than 10).
pub fn halves_shape(t: &[f64], y: &[f64]) -> Option<HalvesShape> {
    let n = t.len() / 2;
    let (first_slope, first) = quadratic_fit(&t[..n], &y[..n])?;
    let (second_slope, second) = quadratic_fit(&t[n..], &y[n..])?;
    Some(HalvesShape {
        first,
        second,
        first_slope,
        second_slope,
    })
}

/// Whether the mean of the samples' last window lies below the highest of the earlier
/// windows' means (consecutive, non-overlapping) by more than [`SIGNIFICANCE`] standard
/// errors of the difference: a resistance that peaked and has not come back. Each mean's
/// error is the window's scatter over √n (a lower bound, as for the fits).
pub fn ends_below_peak(t: &[f64], y: &[f64], window: f64) -> bool {
    let Some(&t_end) = t.last() else {
        return false;
    };
    // Windows counted back from the end, so that the last one is whole.
    // A window of one sample says nothing of its scatter: its error is unbounded.
    let mut means: Vec<Estimate> = Vec::new();
    let mut end = t.len();
    while end > 0 {
        let k = means.len() as f64 + 1.0;
        let start = t.partition_point(|&ti| ti <= t_end - window * k);
        let w = &y[start.min(end - 1)..end];
        end = start.min(end - 1);
        let mut m = mean_and_error(w);
        if w.len() < 2 {
            m.error = f64::INFINITY;
        }
        means.push(m);
    }
    let Some((last, earlier)) = means.split_first() else {
        return false;
    };
    earlier
        .iter()
        .any(|m| last.mean < m.mean - SIGNIFICANCE * (m.error.powi(2) + last.error.powi(2)).sqrt())
}

/// What the shape of one stage's Rt(t) says.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageShape {
    pub mode: String,
    /// Time of the first + → − change of Rt'' (s), if any.
    pub inflection_time: Option<f64>,
    /// Every change between significant signs of Rt'' inside the tested span: (time,
    /// "+-" or "-+"), the time where Rt'' crosses zero between the two.
    pub sign_changes: Vec<(f64, String)>,
    /// Rt'' and its standard error at each sample, 1/(m s²).
    pub second_derivative: Vec<Curvature>,
    /// The two halves' curvatures that decide the mode.
    pub halves: Option<HalvesShape>,
}

/// A sign of Rt'' counts where it lies more than this many standard errors from zero (3: the
/// errors take the residuals as independent, a lower bound for correlated noise).
pub const SIGNIFICANCE: f64 = 3.0;

/// Classifies one stage from its samples (t, Rt).
pub fn classify(t: &[f64], rt: &[f64], window: f64, pressure_factor: f64) -> StageShape {
    let d2 = smoothed_second_derivative(t, rt, window);
    let mut shape = StageShape {
        mode: String::new(),
        inflection_time: None,
        sign_changes: Vec::new(),
        second_derivative: d2.clone(),
        halves: None,
    };
    let (Some(&t0), Some(&t1)) = (t.first(), t.last()) else {
        shape.mode = "none".into();
        return shape;
    };
    // Without a forward drive Rt is not a filtration's resistance: ΔP/(μJ) of a reversed
    // flow (a backwash), or 0 over the noise's flux at rest.
    if pressure_factor < 0.0 {
        shape.mode = "backwash".into();
        return shape;
    }
    if pressure_factor == 0.0 {
        shape.mode = "no drive".into();
        return shape;
    }
    // (t, Rt'') inside the tested span, and the significant signs among them.
    let tested: Vec<(f64, f64, f64)> = t
        .iter()
        .zip(&d2)
        .filter(|(&ti, c)| {
            c.value.is_finite() && ti >= t0 + 0.5 * window && ti <= t1 - 0.5 * window
        })
        .map(|(&ti, c)| (ti, c.value, c.error))
        .collect();
    if tested.is_empty() {
        shape.mode = "undetermined (stage shorter than the smoothing window)".into();
        return shape;
    }
    // Sign changes of the local Rt'' between samples significant at SIGNIFICANCE σ.
    let significant: Vec<(usize, bool)> = tested
        .iter()
        .enumerate()
        .filter(|(_, (_, v, e))| v.abs() > SIGNIFICANCE * e)
        .map(|(k, (_, v, _))| (k, *v > 0.0))
        .collect();
    for w in significant.windows(2) {
        let ((ka, pa), (kb, pb)) = (w[0], w[1]);
        if pa == pb {
            continue;
        }
        let crossing = (ka..kb)
            .find(|&k| (tested[k].1 > 0.0) != (tested[k + 1].1 > 0.0))
            .unwrap_or(ka);
        let (ta, va) = (tested[crossing].0, tested[crossing].1);
        let (tb, vb) = (tested[crossing + 1].0, tested[crossing + 1].1);
        let tz = if va != vb {
            ta + (tb - ta) * va / (va - vb)
        } else {
            ta
        };
        shape
            .sign_changes
            .push((tz, if pa { "+-" } else { "-+" }.to_string()));
    }
    // The mode from the two halves of the tested span.
    let (ts, ys): (Vec<f64>, Vec<f64>) = t
        .iter()
        .zip(rt)
        .filter(|(&ti, _)| ti >= t0 + 0.5 * window && ti <= t1 - 0.5 * window)
        .map(|(&a, &b)| (a, b))
        .unzip();
    let Some(halves) = halves_shape(&ts, &ys) else {
        shape.mode = "undetermined (too few samples)".into();
        return shape;
    };
    let sign = |c: Curvature| -> i32 {
        if c.value > SIGNIFICANCE * c.error {
            1
        } else if c.value < -SIGNIFICANCE * c.error {
            -1
        } else {
            0
        }
    };
    shape.halves = Some(halves);
    let (a, b) = (sign(halves.first), sign(halves.second));
    // The rule reads a resistance that rises: one that falls over a half (a deposit
    // breaking up) has no fouling mode of this kind.
    if sign(halves.first_slope) < 0
        || sign(halves.second_slope) < 0
        || ends_below_peak(&ts, &ys, window)
    {
        shape.mode = "undetermined (Rt falls within the stage)".into();
        return shape;
    }
    shape.mode = match (a, b) {
        (1, -1) => "pore filling then cake",
        (1, _) => "pore filling",
        (-1, 1) => "undetermined (concave-down, then concave-up)",
        (-1, _) => "cake",
        _ => "undetermined (Rt'' at the start within its noise)",
    }
    .into();
    if (a, b) == (1, -1) {
        // The local curve's first + → − change, else where the halves' mean curvatures
        // interpolate to zero between the halves' centres.
        let n = ts.len() / 2;
        let (c1, c2) = (0.5 * (ts[0] + ts[n - 1]), 0.5 * (ts[n] + ts[ts.len() - 1]));
        let (v1, v2) = (halves.first.value, halves.second.value);
        let interpolated = c1 + (c2 - c1) * v1 / (v1 - v2);
        shape.inflection_time = Some(
            shape
                .sign_changes
                .iter()
                .find(|(t, s)| s == "+-" && *t >= c1 && *t <= c2)
                .map_or(interpolated, |(t, _)| *t),
        );
    }
    shape
}

/// The rule's verdict on a stage that had stopped earlier.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeAtEnd {
    /// The last sample of the shortened stage, s.
    pub t_end: f64,
    pub mode: String,
}

/// The first sample after the flow's start-up in a stage that began at `t_begin` and
/// lasts `duration`: the first whose time since `t_begin` reaches `settle` (the clean
/// flow's time to steady), or half the stage if that is shorter; 0 where fewer than two
/// samples would be left. `t` is time-ordered.
pub fn settled_start(t: &[f64], t_begin: f64, duration: f64, settle: f64) -> usize {
    let skip = t.partition_point(|&ti| ti - t_begin < settle.min(0.5 * duration));
    if t.len() - skip >= 2 {
        skip
    } else {
        0
    }
}

/// The mode [`classify`] gives on the stage's samples (`t`, `rt`: all of them, the
/// start-up's included) up to each of `ends` (s), each read as the stage of a run
/// configured to end at that sample: its start-up ([`settled_start`]) and its
/// smoothing window from that shorter duration. Rt of one pore rises by steps, and a
/// half's mean curvature can turn on which steps fall near the half's ends: where these
/// differ from the whole stage's mode, the verdict depends on where the run stopped.
pub fn modes_at_earlier_ends(
    t: &[f64],
    rt: &[f64],
    t_begin: f64,
    every: f64,
    settle: f64,
    pressure_factor: f64,
    ends: &[f64],
) -> Vec<ModeAtEnd> {
    ends.iter()
        .filter_map(|&end| {
            let n = t.partition_point(|&ti| ti <= end);
            let t_end = *t[..n].last()?;
            let duration = t_end - t_begin;
            let skip = settled_start(&t[..n], t_begin, duration, settle);
            let window = smoothing_window(duration, every);
            Some(ModeAtEnd {
                t_end,
                mode: classify(&t[skip..n], &rt[skip..n], window, pressure_factor).mode,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn second_derivative_of_a_parabola_is_exact() {
        let t: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = t.iter().map(|t| 3.0 * t * t - t + 2.0).collect();
        for c in smoothed_second_derivative(&t, &y, 1.0) {
            assert_relative_eq!(c.value, 6.0, max_relative = 1e-9);
            assert!(c.error < 1e-6, "{c:?}");
        }
    }

    #[test]
    fn s_shape_is_pore_filling_then_cake_and_sqrt_is_cake() {
        let t: Vec<f64> = (0..200).map(|i| i as f64 * 0.1e-6).collect();
        // A logistic rise: concave up before its midpoint 10 µs, down after.
        let s: Vec<f64> = t
            .iter()
            .map(|t| 1.0 / (1.0 + (-(t - 10e-6) / 2e-6).exp()))
            .collect();
        let r = classify(&t, &s, 2e-6, 1.0);
        assert_eq!(r.mode, "pore filling then cake");
        let ti = r.inflection_time.unwrap();
        assert!((ti - 10e-6).abs() < 0.3e-6, "inflection at {ti}");
        // Cake filtration at constant pressure: Rt ∝ √(1 + t/τ), concave down throughout.
        let c: Vec<f64> = t.iter().map(|t| (1.0 + t / 1e-6).sqrt()).collect();
        let r = classify(&t, &c, 2e-6, 1.0);
        assert_eq!(r.mode, "cake");
        assert_eq!(r.inflection_time, None);
        assert_eq!(classify(&t, &c, 2e-6, -8.0).mode, "backwash");
        assert_eq!(classify(&t, &c, 2e-6, 0.0).mode, "no drive");
    }

    #[test]
    fn a_verdict_is_checked_against_earlier_ends() {
        let t: Vec<f64> = (1..=200).map(|i| i as f64 * 0.05e-6).collect();
        let ends = [9e-6, 8e-6];
        // The cake law keeps its verdict when the stage is cut short.
        let cake: Vec<f64> = t.iter().map(|t| (1.0 + t / 1e-6).sqrt()).collect();
        let cut = modes_at_earlier_ends(&t, &cake, 0.0, 0.05e-6, 0.0, 1.0, &ends);
        assert_eq!(cut.len(), 2);
        assert_relative_eq!(cut[0].t_end, 9e-6, max_relative = 1e-9);
        assert_relative_eq!(cut[1].t_end, 8e-6, max_relative = 1e-9);
        assert!(cut.iter().all(|m| m.mode == "cake"), "{cut:?}");
        // A logistic S whose turn lies late in the stage: the whole stage reads "pore
        // filling then cake", but stopped before the turn had been seen, it reads
        // "pore filling".
        let s: Vec<f64> = t
            .iter()
            .map(|t| 1.0 + 1.0 / (1.0 + (-(t - 7e-6) / 0.8e-6).exp()))
            .collect();
        let window = smoothing_window(10e-6, 0.05e-6);
        assert_eq!(classify(&t, &s, window, 1.0).mode, "pore filling then cake");
        let cut = modes_at_earlier_ends(&t, &s, 0.0, 0.05e-6, 0.0, 1.0, &[7e-6]);
        assert_eq!(cut[0].mode, "pore filling", "{cut:?}");
        // No sample before the end: no verdict.
        assert!(modes_at_earlier_ends(&t, &s, 0.0, 0.05e-6, 0.0, 1.0, &[0.01e-6]).is_empty());
    }

    #[test]
    fn noise_alone_is_undetermined_not_an_inflection() {
        // A flat Rt with ±1 % pseudo-random scatter: no significant curvature.
        let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.05e-6).collect();
        let mut x = 12345u64;
        let y: Vec<f64> = t
            .iter()
            .map(|_| {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                1.0 + 0.02 * ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
            })
            .collect();
        let r = classify(&t, &y, 0.5e-6, 1.0);
        assert!(r.mode.starts_with("undetermined"), "{r:?}");
        assert_ne!(r.mode, "undetermined (Rt falls within the stage)");
        assert_eq!(r.inflection_time, None);
        assert!(!ends_below_peak(&t, &y, 0.5e-6));
    }

    #[test]
    fn a_resistance_that_rises_then_falls_has_no_mode() {
        // A hump, concave-down in both halves: not a cake.
        let t: Vec<f64> = (0..160).map(|i| i as f64 * 0.05e-6).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|t| 1.0 + (-((t - 4e-6) / 2e-6).powi(2)).exp())
            .collect();
        let r = classify(&t, &y, 0.8e-6, 1.0);
        assert_eq!(r.mode, "undetermined (Rt falls within the stage)", "{r:?}");
    }

    #[test]
    fn a_resistance_that_peaks_late_and_falls_has_no_mode() {
        // Rt rising ever faster to a peak at three quarters of the stage, then falling
        // (an exit deposit that closes and then sheds): the fall sits off the second
        // half's centre, where the centre slope alone does not see it.
        let t: Vec<f64> = (0..160).map(|i| i as f64 * 0.05e-6).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|t| 1.0 + 0.5 * (-((t - 6e-6) / 1.2e-6).powi(2)).exp())
            .collect();
        let r = classify(&t, &y, 0.8e-6, 1.0);
        assert_eq!(r.mode, "undetermined (Rt falls within the stage)", "{r:?}");
        assert!(!ends_below_peak(&t[..100], &y[..100], 0.8e-6));
    }
}
