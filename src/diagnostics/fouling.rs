//! The fouling mode from the shape of Rt(t) (paper §3, Figs. 4 and 15; DESIGN.md §5).
//!
//! Within a stage, Rt'' is the second derivative of a local quadratic least-squares fit of
//! Rt(t) over a centred window of [`smoothing_window`] (a Savitzky–Golay filter that also
//! takes unequal spacing and the stage's ends). The rule:
//! - Rt'' > 0 first (resistance accelerating: pores filling, the open area closing), then a
//!   sign change to Rt'' < 0 (the cake's resistance growing ever slower as the flux falls):
//!   **"pore filling then cake"**, and the inflection time is that first + → − change;
//! - Rt'' < 0 from the start (a cake from the start): **"cake"**; no inflection;
//! - Rt'' > 0 throughout: **"pore filling"** (the cake has not begun);
//! - a stage at pressure factor ≤ 0 (a backwash): **"backwash"**.
//!
//! The first and last half-windows of a stage are left out of the sign test: there the fit
//! is one-sided and follows the start-up transient.

use serde::{Deserialize, Serialize};

/// The smoothing window of a stage of `duration` sampled every `every`: a tenth of the
/// stage, and at least 7 samples.
pub fn smoothing_window(duration: f64, every: f64) -> f64 {
    (0.1 * duration).max(7.0 * every)
}

/// Second derivative at each sample of a local quadratic fit over ±window/2.
pub fn smoothed_second_derivative(t: &[f64], y: &[f64], window: f64) -> Vec<f64> {
    let n = t.len();
    (0..n)
        .map(|i| {
            // Normal equations of y ≈ c0 + c1 s + c2 s², s = (t − t_i)/window.
            let mut m = [[0.0f64; 3]; 3];
            let mut b = [0.0f64; 3];
            let mut count = 0;
            for k in 0..n {
                let s = (t[k] - t[i]) / window;
                if s.abs() > 0.5 {
                    continue;
                }
                count += 1;
                let pow = [1.0, s, s * s];
                for r in 0..3 {
                    for c in 0..3 {
                        m[r][c] += pow[r] * pow[c];
                    }
                    b[r] += pow[r] * y[k];
                }
            }
            if count < 4 {
                return f64::NAN;
            }
            solve3(m, b).map_or(f64::NAN, |c| 2.0 * c[2] / (window * window))
        })
        .collect()
}

fn solve3(mut m: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    for col in 0..3 {
        let piv = (col..3).max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))?;
        if m[piv][col].abs() < 1e-300 {
            return None;
        }
        m.swap(col, piv);
        b.swap(col, piv);
        let pivot_row = m[col];
        for r in 0..3 {
            if r != col {
                let f = m[r][col] / pivot_row[col];
                for (x, p) in m[r].iter_mut().zip(pivot_row) {
                    *x -= f * p;
                }
                b[r] -= f * b[col];
            }
        }
    }
    Some([b[0] / m[0][0], b[1] / m[1][1], b[2] / m[2][2]])
}

/// What the shape of one stage's Rt(t) says.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageShape {
    pub mode: String,
    /// Time of the first + → − change of Rt'' (s), if any.
    pub inflection_time: Option<f64>,
    /// Every sign change of Rt'' inside the tested span: (time, "+-" or "-+").
    pub sign_changes: Vec<(f64, String)>,
    /// Rt'' at each sample, 1/(m s²) (NaN where the window holds too few samples).
    pub second_derivative: Vec<f64>,
}

/// Classifies one stage from its samples (t, Rt).
pub fn classify(t: &[f64], rt: &[f64], window: f64, pressure_factor: f64) -> StageShape {
    let d2 = smoothed_second_derivative(t, rt, window);
    let (Some(&t0), Some(&t1)) = (t.first(), t.last()) else {
        return StageShape {
            mode: "none".into(),
            inflection_time: None,
            sign_changes: Vec::new(),
            second_derivative: d2,
        };
    };
    let tested: Vec<(f64, f64)> = t
        .iter()
        .zip(&d2)
        .filter(|(&ti, v)| v.is_finite() && ti >= t0 + 0.5 * window && ti <= t1 - 0.5 * window)
        .map(|(&ti, &v)| (ti, v))
        .collect();
    let mut sign_changes = Vec::new();
    for w in tested.windows(2) {
        let (a, b) = (w[0].1, w[1].1);
        if a > 0.0 && b <= 0.0 {
            sign_changes.push((w[1].0, "+-".to_string()));
        } else if a <= 0.0 && b > 0.0 {
            sign_changes.push((w[1].0, "-+".to_string()));
        }
    }
    let inflection_time = sign_changes
        .iter()
        .find(|(_, s)| s == "+-")
        .map(|(t, _)| *t);
    let mode = if pressure_factor <= 0.0 {
        "backwash"
    } else if tested.is_empty() {
        "undetermined (stage shorter than the smoothing window)"
    } else if tested[0].1 > 0.0 {
        if inflection_time.is_some() {
            "pore filling then cake"
        } else {
            "pore filling"
        }
    } else {
        "cake"
    };
    StageShape {
        mode: mode.into(),
        inflection_time: if mode == "pore filling then cake" {
            inflection_time
        } else {
            None
        },
        sign_changes,
        second_derivative: d2,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn second_derivative_of_a_parabola_is_exact() {
        let t: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = t.iter().map(|t| 3.0 * t * t - t + 2.0).collect();
        for v in smoothed_second_derivative(&t, &y, 1.0) {
            assert_relative_eq!(v, 6.0, max_relative = 1e-9);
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
    }
}
