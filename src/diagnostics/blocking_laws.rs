//! Hermia's blocking laws fitted to a stage's flux against its permeate volume: the
//! membrane scientist's reading of the fouling mode from J(V), beside the paper's reading
//! from the curvature of Rt(t) (diagnostics::fouling).
//!
//! At constant pressure Hermia's law (J. Hermia, Trans. IChemE 60 (1982) 183–187) is
//! d²t/dV² = k (dt/dV)ⁿ, V the permeate volume per area, with n = 2 complete blocking
//! (each particle seals a pore), 1.5 standard blocking (the pores narrow from inside),
//! 1 intermediate blocking (a particle seals a pore or lands on another) and 0 cake
//! filtration. With dt/dV = 1/J it integrates to
//!
//! - J^(n−1) = J0^(n−1) + (1 − n) k V for n ≠ 1: J linear in V (n = 2), √J linear in V
//!   (1.5), 1/J linear in V (0);
//! - ln J = ln J0 − k V for n = 1.
//!
//! Each form is fitted by least squares **in ln J** (a Gauss–Newton refinement from the
//! linear fit of the transformed J), so that the four laws are judged by the same
//! residual, and a relative one: the same whether the flux or the resistance Rt ∝ 1/J
//! is read, and as strict at 0.1 J0 as at J0. So is the exponent: n is scanned over [`EXPONENT_RANGE`] in steps of
//! 0.05, J0 and k fitted at each, and the n of least residual reported with the range of
//! n whose residual sum lies within one σ² of it (Δχ² = 1 with
//! σ² = RSS_min/(N − 3)). That takes the residuals as independent; a one-pore run's flux
//! falls by steps, so its residuals are correlated and the range is a lower bound.
//!
//! The link to the paper's rule: in time, Rt ∝ 1/J obeys dRt/dt ∝ Rt^(n−1), so
//! Rt'' = (n − 1) k² Rt^(2n−3) (in units that absorb ΔP/μ): concave-up where n > 1 (the
//! blocking laws, "pore filling"), straight at n = 1, concave-down where n < 1 (the cake,
//! "cake"). The exponent of each half of the stage is therefore the quantitative form of
//! the sign that fouling::classify tests.

use serde::{Deserialize, Serialize};

/// The scanned exponents: Hermia's 0 … 2 and beyond on either side, where a stage's flux
/// falls slower than a cake's (n < 0) or faster than complete blocking (n > 2: the last
/// gaps of a pore closing at once).
pub const EXPONENT_RANGE: [f64; 2] = [-2.0, 5.0];
/// The scan's steps per unit of n (a step of 0.05; each named law lies on the scan).
pub const EXPONENT_STEPS_PER_UNIT: f64 = 20.0;

/// Hermia's four named laws, by exponent.
pub const CLASSIC_LAWS: [(f64, &str); 4] = [
    (2.0, "complete blocking"),
    (1.5, "standard blocking"),
    (1.0, "intermediate blocking"),
    (0.0, "cake filtration"),
];

/// One law fitted to J(V).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LawFit {
    pub law: String,
    pub n: f64,
    /// The fitted flux at V = 0, m/s.
    pub j0: f64,
    /// Hermia's k, in s^(1−n) m^(n−2) (1/s for complete blocking, s/m² for the cake).
    pub k: f64,
    /// Root-mean-square residual of ln J: the relative error of the fitted flux.
    pub relative_rms: f64,
}

/// Hermia's flux at permeate volume `v` (m) for exponent n, J0 and k: the integrated law
/// of the module's head (0 past the volume that closes every pore, for n > 1).
pub fn hermia_flux(n: f64, j0: f64, k: f64, v: f64) -> f64 {
    if (n - 1.0).abs() < 1e-9 {
        return j0 * (-k * v).exp();
    }
    let u = j0.powf(n - 1.0) + (1.0 - n) * k * v;
    if u > 0.0 {
        u.powf(1.0 / (n - 1.0))
    } else if n > 1.0 {
        0.0
    } else {
        f64::NAN
    }
}

impl LawFit {
    pub fn flux_at(&self, v: f64) -> f64 {
        hermia_flux(self.n, self.j0, self.k, v)
    }
}

impl HermiaExponent {
    pub fn flux_at(&self, v: f64) -> f64 {
        hermia_flux(self.n, self.j0, self.k, v)
    }
}

/// The exponent of least residual, and the range of n within Δχ² = 1 of it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HermiaExponent {
    pub n: f64,
    /// The fit at n: J at V = 0 (m/s) and Hermia's k.
    pub j0: f64,
    pub k: f64,
    /// Where the residual sum crosses the bound, found between the scanned exponents;
    /// clipped to [`EXPONENT_RANGE`], so a range that reaches an end of it may extend past.
    pub range: [f64; 2],
    pub relative_rms: f64,
    pub points: usize,
    /// The first and last fitted V, m.
    pub volume_span: [f64; 2],
}

/// The blocking-law analysis of one stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BlockingLaws {
    /// The permeate volume per area since the stage began, first and last fitted points, m.
    pub volume_span: [f64; 2],
    /// The four named laws over the whole span.
    pub laws: Vec<LawFit>,
    /// The named law of least residual.
    pub best_law: String,
    pub exponent: Option<HermiaExponent>,
    /// The exponent over each half of the points (None with fewer than 5 in a half).
    pub first_half: Option<HermiaExponent>,
    pub second_half: Option<HermiaExponent>,
}

/// ln J at u = A + B v in the scaled variables, and d ln J/du; None where the law has no
/// positive finite flux (u ≤ 0: an infinite flux for n < 1, every pore closed for n > 1).
fn law_log(n: f64, u: f64) -> Option<(f64, f64)> {
    if (n - 1.0).abs() < 1e-9 {
        return Some((u, 1.0));
    }
    let p = 1.0 / (n - 1.0);
    (u > 0.0).then(|| (p * u.ln(), p / u))
}

fn transform(n: f64, j: f64) -> f64 {
    if (n - 1.0).abs() < 1e-9 {
        j.ln()
    } else {
        j.powf(n - 1.0)
    }
}

/// Σ (ln J_law − ln J)² over the points (ln_j holds ln J).
fn residual_sum(n: f64, a: f64, b: f64, v: &[f64], ln_j: &[f64]) -> Option<f64> {
    v.iter().zip(ln_j).try_fold(0.0, |s, (&vi, &lj)| {
        law_log(n, a + b * vi).map(|(m, _)| s + (m - lj).powi(2))
    })
}

/// Straight-line least squares y = a + b x.
fn line_fit(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|xi| (xi - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = x.iter().zip(y).map(|(xi, yi)| (xi - mx) * (yi - my)).sum();
    let b = sxy / sxx;
    Some((my - b * mx, b))
}

/// Least squares of ln j(v) = ln g_n(A + B v) in scaled variables: (A, B, RSS).
fn scaled_fit(n: f64, v: &[f64], j: &[f64]) -> Option<(f64, f64, f64)> {
    let y: Vec<f64> = j.iter().map(|&ji| transform(n, ji)).collect();
    let ln_j: Vec<f64> = j.iter().map(|ji| ji.ln()).collect();
    let (mut a, mut b) = line_fit(v, &y)?;
    let mut rss = match residual_sum(n, a, b, v, &ln_j) {
        Some(r) => r,
        None => {
            // The straight line left the law's domain: start from its mean instead.
            a = y.iter().sum::<f64>() / y.len() as f64;
            b = 0.0;
            residual_sum(n, a, b, v, &ln_j)?
        }
    };
    for _ in 0..200 {
        // Gauss–Newton normal equations in (A, B).
        let (mut m00, mut m01, mut m11, mut r0, mut r1) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (&vi, &lj) in v.iter().zip(&ln_j) {
            let (g, dg) = law_log(n, a + b * vi)?;
            let res = lj - g;
            m00 += dg * dg;
            m01 += dg * dg * vi;
            m11 += dg * dg * vi * vi;
            r0 += dg * res;
            r1 += dg * vi * res;
        }
        let det = m00 * m11 - m01 * m01;
        if det.abs() <= 1e-300 {
            break;
        }
        let (da, db) = ((m11 * r0 - m01 * r1) / det, (m00 * r1 - m01 * r0) / det);
        let mut step = 1.0;
        let mut improved = None;
        for _ in 0..40 {
            if let Some(r) = residual_sum(n, a + step * da, b + step * db, v, &ln_j) {
                if r < rss {
                    improved = Some(r);
                    break;
                }
            }
            step *= 0.5;
        }
        let Some(r) = improved else {
            break;
        };
        a += step * da;
        b += step * db;
        let done = rss - r <= 1e-15 * rss;
        rss = r;
        if done {
            break;
        }
    }
    Some((a, b, rss))
}

/// Scales for the fit: J over its mean, V over its largest magnitude.
fn scales(v: &[f64], j: &[f64]) -> Option<(f64, f64)> {
    let jr = j.iter().sum::<f64>() / j.len() as f64;
    let vr = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    (jr > 0.0 && vr > 0.0).then_some((jr, vr))
}

fn usable(v: &[f64], j: &[f64]) -> bool {
    v.len() == j.len()
        && v.len() >= 3
        && v.iter().all(|x| x.is_finite())
        && j.iter().all(|x| x.is_finite() && *x > 0.0)
}

/// Law n fitted to (V, J), V in m and J in m/s; None with fewer than 3 points, a
/// non-positive J, or no spread in V.
pub fn fit_law(v: &[f64], j: &[f64], n: f64, law: &str) -> Option<LawFit> {
    if !usable(v, j) {
        return None;
    }
    let (jr, vr) = scales(v, j)?;
    let (vs, js): (Vec<f64>, Vec<f64>) = v.iter().zip(j).map(|(x, y)| (x / vr, y / jr)).unzip();
    let (a, b, rss) = scaled_fit(n, &vs, &js)?;
    // Back to SI: J^(n−1) = Jr^(n−1) (A + B V/Vr), so J0 = Jr A^(1/(n−1)) and
    // (1 − n) k = Jr^(n−1) B / Vr; for n = 1, ln J = ln Jr + A + B V/Vr.
    let (j0, k) = if (n - 1.0).abs() < 1e-9 {
        (jr * a.exp(), -b / vr)
    } else {
        (
            jr * law_log(n, a).map_or(f64::NAN, |(g, _)| g.exp()),
            jr.powf(n - 1.0) * b / (vr * (1.0 - n)),
        )
    };
    Some(LawFit {
        law: law.to_string(),
        n,
        j0,
        k,
        relative_rms: (rss / v.len() as f64).sqrt(),
    })
}

/// The exponent scan; None with fewer than 5 usable points.
pub fn fit_exponent(v: &[f64], j: &[f64]) -> Option<HermiaExponent> {
    if !usable(v, j) || v.len() < 5 {
        return None;
    }
    let (jr, vr) = scales(v, j)?;
    let (vs, js): (Vec<f64>, Vec<f64>) = v.iter().zip(j).map(|(x, y)| (x / vr, y / jr)).unzip();
    let steps = ((EXPONENT_RANGE[1] - EXPONENT_RANGE[0]) * EXPONENT_STEPS_PER_UNIT).round() as i64;
    let scan: Vec<(f64, f64)> = (0..=steps)
        .filter_map(|i| {
            let n = EXPONENT_RANGE[0] + i as f64 / EXPONENT_STEPS_PER_UNIT;
            scaled_fit(n, &vs, &js).map(|(_, _, r)| (n, r))
        })
        .collect();
    let best = (0..scan.len()).min_by(|&a, &b| scan[a].1.total_cmp(&scan[b].1))?;
    let (n_best, rss_min) = scan[best];
    let points = v.len();
    // Δχ² = 1 with σ² = RSS_min/(N − 3): three parameters (J0, k, n). The floor is
    // round-off in the scaled J (of order 1), for a fit that is exact at several n.
    let bound = rss_min * (1.0 + 1.0 / (points as f64 - 3.0)) + 1e-24 * points as f64;
    let within = |i: &usize| scan[*i].1 <= bound;
    let lo = (0..best).rev().take_while(within).last().unwrap_or(best);
    let hi = (best + 1..scan.len())
        .take_while(within)
        .last()
        .unwrap_or(best);
    // Where the residual crosses the bound between the last scanned n within it and the
    // next one out (by bisection, fitting at each n), or the scan's end.
    let edge = |inside: usize, outside: Option<usize>| match outside {
        Some(o) if o < scan.len() => {
            let (mut a, mut b) = (scan[inside].0, scan[o].0);
            for _ in 0..30 {
                let m = 0.5 * (a + b);
                match scaled_fit(m, &vs, &js) {
                    Some((_, _, r)) if r <= bound => a = m,
                    _ => b = m,
                }
            }
            0.5 * (a + b)
        }
        _ => scan[inside].0,
    };
    let at_best = fit_law(v, j, n_best, "")?;
    Some(HermiaExponent {
        n: n_best,
        j0: at_best.j0,
        k: at_best.k,
        range: [edge(lo, lo.checked_sub(1)), edge(hi, Some(hi + 1))],
        relative_rms: (rss_min / points as f64).sqrt(),
        points,
        volume_span: [v[0], v[points - 1]],
    })
}

/// The analysis of one stage from its points (V since the stage began, interval-mean J),
/// in time order; None when fewer than 5 points are usable.
pub fn analyse(v: &[f64], j: &[f64]) -> Option<BlockingLaws> {
    let exponent = fit_exponent(v, j)?;
    let laws: Vec<LawFit> = CLASSIC_LAWS
        .iter()
        .filter_map(|&(n, name)| fit_law(v, j, n, name))
        .collect();
    let best_law = laws
        .iter()
        .min_by(|a, b| a.relative_rms.total_cmp(&b.relative_rms))
        .map_or_else(String::new, |l| l.law.clone());
    let half = v.len() / 2;
    Some(BlockingLaws {
        volume_span: [v[0], v[v.len() - 1]],
        laws,
        best_law,
        exponent: Some(exponent),
        first_half: fit_exponent(&v[..half], &j[..half]),
        second_half: fit_exponent(&v[half..], &j[half..]),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::fouling::classify;
    use approx::assert_relative_eq;

    const J0: f64 = 0.7;

    /// Each law's J(t) and V(t) in closed form, from d(1/J)/dV = k (1/J)ⁿ with J = dV/dt:
    /// complete blocking J = J0 e^(−kt), V = (J0/k)(1 − e^(−kt)); standard blocking
    /// J = J0 (1 + c t)^(−2) with c = k√J0/2, V = (J0/c) ct/(1 + ct); intermediate
    /// J = J0/(1 + k J0 t), V = ln(1 + k J0 t)/k; cake J = J0 (1 + 2k J0² t)^(−1/2),
    /// V = (√(1 + 2k J0² t) − 1)/(k J0).
    fn law_in_time(n: f64, k: f64, t: f64) -> (f64, f64) {
        match n {
            2.0 => (J0 / k * (1.0 - (-k * t).exp()), J0 * (-k * t).exp()),
            1.5 => {
                let c = 0.5 * k * J0.sqrt();
                (J0 / c * c * t / (1.0 + c * t), J0 / (1.0 + c * t).powi(2))
            }
            1.0 => ((1.0 + k * J0 * t).ln() / k, J0 / (1.0 + k * J0 * t)),
            0.0 => {
                let s = (1.0 + 2.0 * k * J0 * J0 * t).sqrt();
                ((s - 1.0) / (k * J0), J0 / s)
            }
            _ => unreachable!(),
        }
    }

    /// k for each law such that J falls to a third of J0 over 8 µs.
    fn k_for(n: f64) -> f64 {
        let t = 8e-6;
        match n {
            2.0 => 3f64.ln() / t,
            1.5 => 2.0 * (3f64.sqrt() - 1.0) / (t * J0.sqrt()),
            1.0 => 2.0 / (J0 * t),
            0.0 => 8.0 / (2.0 * J0 * J0 * t),
            _ => unreachable!(),
        }
    }

    fn sampled(n: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let k = k_for(n);
        let t: Vec<f64> = (1..=160).map(|i| i as f64 * 0.05e-6).collect();
        let (v, j) = t.iter().map(|&ti| law_in_time(n, k, ti)).unzip();
        (t, v, j)
    }

    #[test]
    fn each_law_is_recovered_with_its_constants() {
        for (n, name) in CLASSIC_LAWS {
            let (_, v, j) = sampled(n);
            assert_relative_eq!(j[j.len() - 1], J0 / 3.0, max_relative = 0.02);
            let fit = fit_law(&v, &j, n, name).unwrap();
            assert_relative_eq!(fit.j0, J0, max_relative = 1e-8);
            assert_relative_eq!(fit.k, k_for(n), max_relative = 1e-7);
            assert!(fit.relative_rms < 1e-9, "{fit:?}");
            for (&vi, &ji) in v.iter().zip(&j) {
                assert_relative_eq!(fit.flux_at(vi), ji, max_relative = 1e-7);
            }
            let a = analyse(&v, &j).unwrap();
            assert_eq!(a.best_law, name, "{a:?}");
            let e = a.exponent.unwrap();
            assert!((e.n - n).abs() < 1e-9, "{name}: {e:?}");
            for h in [a.first_half.unwrap(), a.second_half.unwrap()] {
                assert!((h.n - n).abs() < 1e-9, "{name}: half {h:?}");
            }
        }
    }

    /// The sign of Rt'' in time that fouling::classify reads follows n − 1.
    #[test]
    fn curvature_of_rt_in_time_has_the_sign_of_n_minus_one() {
        for (n, mode) in [(2.0, "pore filling"), (1.5, "pore filling"), (0.0, "cake")] {
            let (t, _, j) = sampled(n);
            let rt: Vec<f64> = j.iter().map(|x| 1.0 / x).collect();
            assert_eq!(classify(&t, &rt, 0.8e-6, 1.0).mode, mode, "n = {n}");
        }
    }

    /// ±1 % of reproducible noise: the laws are told apart, and the range of n holds the
    /// true exponent.
    #[test]
    fn noisy_laws_are_told_apart() {
        let mut state: u64 = 12345;
        let mut noise = || {
            // A linear congruential stream: uniform in [−1, 1].
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for (n, name) in [(2.0, "complete blocking"), (0.0, "cake filtration")] {
            let (_, v, j) = sampled(n);
            let j: Vec<f64> = j.iter().map(|x| x * (1.0 + 0.01 * noise())).collect();
            let a = analyse(&v, &j).unwrap();
            assert_eq!(a.best_law, name);
            let e = a.exponent.unwrap();
            assert!(e.range[0] <= n && n <= e.range[1], "{name}: {e:?}");
            assert!(e.range[1] - e.range[0] < 0.2, "{name}: {e:?}");
        }
    }

    /// Complete blocking until half the points, then a cake: the halves say so.
    #[test]
    fn blocking_then_cake_shows_in_the_halves() {
        let (kb, kc) = (2e5, 1e6);
        let v_switch = 1e-6;
        let j_switch = J0 - kb * v_switch;
        let v: Vec<f64> = (0..100).map(|i| i as f64 * 2e-8).collect();
        let j: Vec<f64> = v
            .iter()
            .enumerate()
            .map(|(i, &x)| {
                if i < 50 {
                    J0 - kb * x
                } else {
                    1.0 / (1.0 / j_switch + kc * (x - v_switch))
                }
            })
            .collect();
        let a = analyse(&v, &j).unwrap();
        assert!((a.first_half.unwrap().n - 2.0).abs() < 1e-9, "{a:?}");
        assert!(a.second_half.unwrap().n.abs() < 1e-9, "{a:?}");
    }

    /// A flux that does not fall fits every law alike: the range is the whole scan.
    #[test]
    fn a_steady_flux_determines_no_exponent() {
        let v: Vec<f64> = (0..50).map(|i| i as f64 * 1e-8).collect();
        let j = vec![0.5; 50];
        let e = fit_exponent(&v, &j).unwrap();
        assert_eq!(e.range, EXPONENT_RANGE);
        assert!(fit_exponent(&v[..4], &j[..4]).is_none());
        assert!(fit_law(&v, &[-1.0; 50], 0.0, "cake filtration").is_none());
    }
}
