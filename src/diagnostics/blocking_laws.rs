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
//! residual, a relative one: the same whether the flux or the resistance Rt ∝ 1/J is
//! read. (Thermal noise in J is additive, so rows near a pore's closure weigh more than
//! their noise warrants.) So is the exponent: n is scanned over [`EXPONENT_RANGE`] in
//! steps of 0.05 with J0 and k fitted at each, refined by golden section between the
//! scanned neighbours of the least residual, and reported with the range of n whose
//! residual sum lies within one σ² of the least (Δχ² = 1 with σ² = RSS_min/(N − 3)),
//! found by bisection. That takes the residuals as independent; a one-pore run's flux
//! falls by steps, so its residuals are correlated and the range is a lower bound.
//!
//! The link to the paper's rule: in time, Rt ∝ 1/J obeys dRt/dt ∝ Rt^(n−1), so
//! Rt'' = (n − 1) k² Rt^(2n−3) (in units that absorb ΔP/μ): concave-up where n > 1
//! (complete and standard blocking: "pore filling"), straight at n = 1 (intermediate
//! blocking), concave-down where n < 1 (the cake: "cake"). The exponent of each half of
//! the stage is therefore a quantitative form of the sign that fouling::classify tests;
//! the two differ in their weights (least squares in Rt over t there, in ln J over V
//! here) and in their halves (there the span trimmed by half a smoothing window at each
//! end, here all the rows after the start-up), and so can disagree where the local
//! exponent crosses 1 within a half. (In V rather than t the curvature of Rt has the
//! sign of n.)

use serde::{Deserialize, Serialize};

/// The scanned exponents: Hermia's 0 … 2 and beyond on either side, where a stage's flux
/// falls slower than a cake's (n < 0) or faster than complete blocking (n > 2: the last
/// gaps of a pore closing at once).
pub const EXPONENT_RANGE: [f64; 2] = [-2.0, 5.0];
/// The scan's steps per unit of n (a step of 0.05; each named law lies on the scan).
pub const EXPONENT_STEPS_PER_UNIT: f64 = 20.0;

/// The smallest exponent of Hermia's laws, the cake's.
pub const CAKE_EXPONENT: f64 = 0.0;
/// The largest, complete blocking's.
pub const COMPLETE_BLOCKING_EXPONENT: f64 = 2.0;

/// Hermia's four named laws, by exponent.
pub const CLASSIC_LAWS: [(f64, &str); 4] = [
    (COMPLETE_BLOCKING_EXPONENT, "complete blocking"),
    (1.5, "standard blocking"),
    (1.0, "intermediate blocking"),
    (CAKE_EXPONENT, "cake filtration"),
];

/// One law fitted to J(V).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LawFit {
    pub law: String,
    pub n: f64,
    /// Hermia's k, in s^(1−n) m^(n−2) (1/s for complete blocking, s/m² for the cake).
    pub k: f64,
    /// The fitted flux at V = 0, m/s; null where the law, run back to V = 0, has no
    /// finite flux (a cake fitted to a stage's later half may not).
    pub j0: Option<f64>,
    /// The law's anchor: the first fitted V (m) and the fitted flux there (m/s).
    pub v_anchor: f64,
    pub j_anchor: f64,
    /// Root-mean-square residual of ln J: the relative error of the fitted flux.
    pub relative_rms: f64,
}

impl LawFit {
    /// The fitted flux at V (m/s): the integrated law through the anchor.
    pub fn flux_at(&self, v: f64) -> f64 {
        hermia_flux(self.n, self.k, self.v_anchor, self.j_anchor, v)
    }
}

/// Whether n is the intermediate law's 1, where the power forms become exponentials.
fn is_one(n: f64) -> bool {
    (n - 1.0).abs() < 1e-9
}

/// Hermia's flux at permeate volume `v` (m) for exponent n and k, through J = `j_a` at
/// V = `v_a`: J^(n−1) = J_a^(n−1) + (1 − n) k (V − V_a), or J_a e^(−k (V − V_a)) at
/// n = 1. 0 past the volume that closes every pore (n > 1); NaN where the flux would be
/// infinite (n < 1).
pub fn hermia_flux(n: f64, k: f64, v_a: f64, j_a: f64, v: f64) -> f64 {
    if is_one(n) {
        return j_a * (-k * (v - v_a)).exp();
    }
    let u = j_a.powf(n - 1.0) + (1.0 - n) * k * (v - v_a);
    if u > 0.0 {
        u.powf(1.0 / (n - 1.0))
    } else if n > 1.0 {
        0.0
    } else {
        f64::NAN
    }
}

/// The exponent of least residual, and the range of n within Δχ² = 1 of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HermiaExponent {
    /// Refined between the scanned exponents next to the scan's least residual.
    pub n: f64,
    /// Where the residual sum crosses the bound, found by bisection; clipped to
    /// [`EXPONENT_RANGE`], so a range that reaches an end of it may extend past.
    pub range: [f64; 2],
    pub points: usize,
    /// The first and last fitted V, m.
    pub volume_span: [f64; 2],
    /// The law at n (its name is "n = …").
    pub fit: LawFit,
}

impl HermiaExponent {
    /// Whether the rows determine n at all: a range that spans the whole scan means every
    /// scanned n fits within Δχ² = 1 (a flux that hardly falls).
    pub fn is_determined(&self) -> bool {
        self.range[0] > EXPONENT_RANGE[0] || self.range[1] < EXPONENT_RANGE[1]
    }

    /// The end of [`EXPONENT_RANGE`] the least residual lies at, if any: the residual
    /// still falls there, so the best n lies at or beyond it and `n` is a bound, not an
    /// estimate (a flux that is nearly flat in V, or that closes at once).
    pub fn scan_end(&self) -> Option<f64> {
        EXPONENT_RANGE
            .into_iter()
            .find(|&end| (self.n - end).abs() < 1e-6)
    }

    /// Where the whole range of n lies outside Hermia's laws (0 … 2) and the flux falls
    /// (k > 0), what that means, so that such an n is not read as a law. From dJ/dV =
    /// −k J^(2−n): below 0 the fall of J in V slows as J falls, more so than under a
    /// growing cake (|dJ/dV| ∝ J²), as where fouling levels off; above 2 it steepens as J
    /// falls, where complete blocking's is steady in V, as where a pore's last gaps close
    /// at once. None where the range reaches the laws, n is undetermined (its range is
    /// the whole scan) or the flux rises. The range takes the residuals as independent
    /// (a lower bound for a flux that falls by steps), and so does the flag.
    pub fn beyond_laws(&self) -> Option<&'static str> {
        if !self.is_determined() || self.fit.k <= 0.0 {
            None
        } else if self.range[1] < CAKE_EXPONENT {
            Some("below the cake's 0: J's fall in V slows as it falls, more so than under a growing cake, as where fouling levels off")
        } else if self.range[0] > COMPLETE_BLOCKING_EXPONENT {
            Some("above complete blocking's 2: J's fall in V steepens as it falls, as where a pore's last gaps close at once")
        } else {
            None
        }
    }

    /// "n [low, high]" to two decimals, as `run`/`report` print it and the plots label
    /// it, or "≤ -2.00 (the scan's end)" where n lies at an end of the scan; None where n
    /// is undetermined.
    pub fn with_range(&self) -> Option<String> {
        if !self.is_determined() {
            return None;
        }
        Some(match self.scan_end() {
            Some(end) if end == EXPONENT_RANGE[0] => format!("≤ {end:.2} (the scan's end)"),
            Some(end) => format!("≥ {end:.2} (the scan's end)"),
            None => format!("{:.2} [{:.2}, {:.2}]", self.n, self.range[0], self.range[1]),
        })
    }
}

/// The blocking-law analysis of one stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BlockingLaws {
    /// The permeate volume per area since the stage began, first and last fitted points, m.
    pub volume_span: [f64; 2],
    /// Rows left out for a flux ≤ 0 (a closed pore's thermal noise), which ln J cannot
    /// take.
    pub left_out: usize,
    /// The four named laws over the whole span.
    pub laws: Vec<LawFit>,
    /// The named law of least residual.
    pub best_law: String,
    pub exponent: HermiaExponent,
    /// The exponent over each half of the points (None with fewer than 5 in a half).
    pub first_half: Option<HermiaExponent>,
    pub second_half: Option<HermiaExponent>,
}

impl BlockingLaws {
    /// Whether the stage's range of n leaves out at least one named law, so that the
    /// best of them is told apart from another.
    pub fn laws_told_apart(&self) -> bool {
        let r = self.exponent.range;
        CLASSIC_LAWS.iter().any(|(n, _)| *n < r[0] || *n > r[1])
    }
}

/// ln J at u = A + B x in the scaled variables, and d ln J/du; None where the law has no
/// positive finite flux (u ≤ 0: an infinite flux for n < 1, every pore closed for n > 1).
fn law_log(n: f64, u: f64) -> Option<(f64, f64)> {
    if is_one(n) {
        return Some((u, 1.0));
    }
    let p = 1.0 / (n - 1.0);
    (u > 0.0).then(|| (p * u.ln(), p / u))
}

fn transform(n: f64, j: f64) -> f64 {
    if is_one(n) {
        j.ln()
    } else {
        j.powf(n - 1.0)
    }
}

/// Σ (ln J_law − ln J)² over the points (ln_j holds ln J).
fn residual_sum(n: f64, a: f64, b: f64, x: &[f64], ln_j: &[f64]) -> Option<f64> {
    x.iter().zip(ln_j).try_fold(0.0, |s, (&xi, &lj)| {
        law_log(n, a + b * xi).map(|(m, _)| s + (m - lj).powi(2))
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

/// The points in scaled variables: x = (V − V_first)/V_r with V_r the largest |V − V_first|,
/// and J over its mean J_r. So the fit's intercept is the law at the first point.
struct Scaled {
    x: Vec<f64>,
    j: Vec<f64>,
    /// ln j, the fits' target, the same at every n.
    ln_j: Vec<f64>,
    v_first: f64,
    vr: f64,
    jr: f64,
}

impl Scaled {
    /// None with fewer than 3 points, a non-finite value or J ≤ 0, or no spread in V.
    fn new(v: &[f64], j: &[f64]) -> Option<Self> {
        let ok = v.len() == j.len()
            && v.len() >= 3
            && v.iter().all(|x| x.is_finite())
            && j.iter().all(|x| x.is_finite() && *x > 0.0);
        if !ok {
            return None;
        }
        let v_first = v[0];
        let vr = v.iter().fold(0.0f64, |m, x| m.max((x - v_first).abs()));
        let jr = j.iter().sum::<f64>() / j.len() as f64;
        (vr > 0.0).then(|| Scaled {
            x: v.iter().map(|x| (x - v_first) / vr).collect(),
            j: j.iter().map(|y| y / jr).collect(),
            ln_j: j.iter().map(|y| (y / jr).ln()).collect(),
            v_first,
            vr,
            jr,
        })
    }

    /// Least squares of ln j(x) = ln g_n(A + B x): (A, B, RSS).
    fn fit(&self, n: f64) -> Option<(f64, f64, f64)> {
        let (x, ln_j) = (&self.x, &self.ln_j);
        let y: Vec<f64> = self.j.iter().map(|&ji| transform(n, ji)).collect();
        let (mut a, mut b) = line_fit(x, &y)?;
        let mut rss = match residual_sum(n, a, b, x, ln_j) {
            Some(r) => r,
            None => {
                // The straight line left the law's domain: start from its mean instead.
                a = y.iter().sum::<f64>() / y.len() as f64;
                b = 0.0;
                residual_sum(n, a, b, x, ln_j)?
            }
        };
        for _ in 0..200 {
            // Gauss–Newton normal equations in (A, B).
            let (mut m00, mut m01, mut m11, mut r0, mut r1) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for (&xi, &lj) in x.iter().zip(ln_j) {
                let (g, dg) = law_log(n, a + b * xi)?;
                let res = lj - g;
                m00 += dg * dg;
                m01 += dg * dg * xi;
                m11 += dg * dg * xi * xi;
                r0 += dg * res;
                r1 += dg * xi * res;
            }
            let det = m00 * m11 - m01 * m01;
            if det.abs() <= 1e-300 {
                break;
            }
            let (da, db) = ((m11 * r0 - m01 * r1) / det, (m00 * r1 - m01 * r0) / det);
            let mut step = 1.0;
            let mut improved = None;
            for _ in 0..40 {
                if let Some(r) = residual_sum(n, a + step * da, b + step * db, x, ln_j) {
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
            // Converged: a full Gauss–Newton step that no longer lowers the sum.
            let done = step == 1.0 && rss - r <= 1e-15 * rss;
            rss = r;
            if done {
                break;
            }
        }
        Some((a, b, rss))
    }

    fn rss(&self, n: f64) -> f64 {
        self.fit(n).map_or(f64::INFINITY, |f| f.2)
    }

    /// The law at n in SI units.
    fn law(&self, n: f64, name: &str) -> Option<LawFit> {
        let (a, b, rss) = self.fit(n)?;
        let (jr, vr) = (self.jr, self.vr);
        // Back to SI: J^(n−1) = Jr^(n−1) (A + B (V − V_first)/Vr), so the anchor's flux is
        // Jr A^(1/(n−1)) and (1 − n) k = Jr^(n−1) B / Vr; for n = 1, ln J = ln Jr + A + B x.
        let (j_anchor, k) = if is_one(n) {
            (jr * a.exp(), -b / vr)
        } else {
            (
                jr * law_log(n, a)?.0.exp(),
                jr.powf(n - 1.0) * b / (vr * (1.0 - n)),
            )
        };
        let j0 = hermia_flux(n, k, self.v_first, j_anchor, 0.0);
        Some(LawFit {
            law: name.to_string(),
            n,
            k,
            j0: (j0.is_finite() && j0 > 0.0).then_some(j0),
            v_anchor: self.v_first,
            j_anchor,
            relative_rms: (rss / self.x.len() as f64).sqrt(),
        })
    }
}

/// Law n fitted to (V, J), V in m and J in m/s; None with fewer than 3 points, a
/// non-positive J, or no spread in V.
pub fn fit_law(v: &[f64], j: &[f64], n: f64, law: &str) -> Option<LawFit> {
    Scaled::new(v, j)?.law(n, law)
}

/// The exponent scan; None with fewer than 5 usable points.
pub fn fit_exponent(v: &[f64], j: &[f64]) -> Option<HermiaExponent> {
    if v.len() < 5 {
        return None;
    }
    let sc = Scaled::new(v, j)?;
    let steps = ((EXPONENT_RANGE[1] - EXPONENT_RANGE[0]) * EXPONENT_STEPS_PER_UNIT).round() as i64;
    let scan: Vec<(f64, f64)> = (0..=steps)
        .map(|i| {
            let n = EXPONENT_RANGE[0] + i as f64 / EXPONENT_STEPS_PER_UNIT;
            (n, sc.rss(n))
        })
        .collect();
    let best = (0..scan.len()).min_by(|&a, &b| scan[a].1.total_cmp(&scan[b].1))?;
    if !scan[best].1.is_finite() {
        return None;
    }
    // The least residual between the scanned neighbours, by golden section.
    let (mut lo, mut hi) = (
        scan[best.saturating_sub(1)].0,
        scan[(best + 1).min(scan.len() - 1)].0,
    );
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut fc, mut fd) = (sc.rss(c), sc.rss(d));
    for _ in 0..60 {
        if fc < fd {
            (hi, d, fd) = (d, c, fc);
            c = hi - g * (hi - lo);
            fc = sc.rss(c);
        } else {
            (lo, c, fc) = (c, d, fd);
            d = lo + g * (hi - lo);
            fd = sc.rss(d);
        }
    }
    let (mut n_best, mut rss_min) = scan[best];
    let mid = 0.5 * (lo + hi);
    let r_mid = sc.rss(mid);
    if r_mid < rss_min {
        (n_best, rss_min) = (mid, r_mid);
    }
    let points = v.len();
    // Δχ² = 1 with σ² = RSS_min/(N − 3): three parameters (J0, k, n). The floor is a
    // tolerance of the fits' convergence, for data that several n fit exactly.
    let bound = rss_min * (1.0 + 1.0 / (points as f64 - 3.0)) + 1e-24 * points as f64;
    // From n_best outwards along the scan to the first n beyond the bound, then bisection
    // between it and the last n within.
    let edge = |outward: &mut dyn Iterator<Item = &(f64, f64)>| {
        let mut inside = n_best;
        for &(n, r) in outward {
            if r > bound {
                let (mut a, mut b) = (inside, n);
                for _ in 0..40 {
                    let m = 0.5 * (a + b);
                    if sc.rss(m) <= bound {
                        a = m;
                    } else {
                        b = m;
                    }
                }
                return 0.5 * (a + b);
            }
            inside = n;
        }
        inside
    };
    let lower = edge(&mut scan.iter().rev().filter(|(n, _)| *n < n_best));
    let upper = edge(&mut scan.iter().filter(|(n, _)| *n > n_best));
    Some(HermiaExponent {
        n: n_best,
        range: [lower, upper],
        points,
        volume_span: [v[0], v[points - 1]],
        fit: sc.law(n_best, &format!("n = {n_best:.2}"))?,
    })
}

/// The analysis of one stage from its points (V since the stage began, interval-mean J),
/// in time order; rows with J ≤ 0 (or NaN) are left out. None when fewer than 5 points remain.
pub fn analyse(volume: &[f64], flux: &[f64]) -> Option<BlockingLaws> {
    let (v, j): (Vec<f64>, Vec<f64>) = volume
        .iter()
        .zip(flux)
        .filter(|(_, &ji)| ji > 0.0)
        .map(|(&a, &b)| (a, b))
        .unzip();
    let left_out = volume.len().min(flux.len()) - v.len();
    let exponent = fit_exponent(&v, &j)?;
    let laws: Vec<LawFit> = CLASSIC_LAWS
        .iter()
        .filter_map(|&(n, name)| fit_law(&v, &j, n, name))
        .collect();
    let best_law = laws
        .iter()
        .min_by(|a, b| a.relative_rms.total_cmp(&b.relative_rms))
        .map_or_else(String::new, |l| l.law.clone());
    let half = v.len() / 2;
    Some(BlockingLaws {
        volume_span: [v[0], v[v.len() - 1]],
        left_out,
        laws,
        best_law,
        exponent,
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
            assert_relative_eq!(fit.j0.unwrap(), J0, max_relative = 1e-8);
            assert_relative_eq!(fit.k, k_for(n), max_relative = 1e-7);
            assert!(fit.relative_rms < 1e-9, "{fit:?}");
            for (&vi, &ji) in v.iter().zip(&j) {
                assert_relative_eq!(fit.flux_at(vi), ji, max_relative = 1e-7);
            }
            let a = analyse(&v, &j).unwrap();
            assert_eq!(a.best_law, name, "{a:?}");
            assert_eq!(a.left_out, 0);
            // The refinement between scanned exponents stops at its bracket's width.
            assert!((a.exponent.n - n).abs() < 1e-6, "{name}: {:?}", a.exponent);
            for h in [a.first_half.unwrap(), a.second_half.unwrap()] {
                assert!((h.n - n).abs() < 1e-6, "{name}: half {h:?}");
                assert!(h.range[0] <= h.n && h.n <= h.range[1], "{h:?}");
            }
        }
    }

    /// An exponent between the scanned ones is found, not rounded to the scan: the law
    /// through J0 with n = 0.73 and k such that J falls to a third over the points.
    #[test]
    fn an_exponent_off_the_scan_is_refined() {
        let n = 0.73;
        let v: Vec<f64> = (0..120).map(|i| i as f64 * 2e-8).collect();
        let k = (3f64.powf(1.0 - n) - 1.0) * J0.powf(n - 1.0) / ((1.0 - n) * v[119]);
        let j: Vec<f64> = v.iter().map(|&x| hermia_flux(n, k, 0.0, J0, x)).collect();
        assert_relative_eq!(j[119], J0 / 3.0, max_relative = 1e-9);
        let e = fit_exponent(&v, &j).unwrap();
        assert!((e.n - n).abs() < 1e-6, "{e:?}");
        assert_relative_eq!(e.fit.k, k, max_relative = 1e-5);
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

    /// ±1 % of reproducible, independent noise, 20 streams for each of two laws: the
    /// laws are told apart every time, and the Δχ² = 1 range holds the true exponent
    /// about as often as a 1σ interval should (0.68: 27 of 40, binomial σ 3; the bounds are
    /// ±3σ).
    #[test]
    fn noisy_laws_are_told_apart_and_the_range_is_calibrated() {
        let mut held = 0;
        for seed in 0..20u64 {
            let mut state: u64 = 12345 + 7919 * seed;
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
                assert_eq!(a.best_law, name, "seed {seed}");
                assert!(a.laws_told_apart() && a.exponent.is_determined());
                let e = a.exponent;
                assert!(e.range[0] <= e.n && e.n <= e.range[1], "{e:?}");
                assert!(e.range[1] - e.range[0] < 0.2, "{name}: {e:?}");
                held += (e.range[0] <= n && n <= e.range[1]) as usize;
            }
        }
        assert!(
            (18..=36).contains(&held),
            "{held} of 40 ranges hold the true n"
        );
    }

    /// Complete blocking until half the points, then a cake: the halves say so. The cake
    /// run back to V = 0 has no finite flux there (1/J0 − k_c V_switch < 0), so its j0 is
    /// null while the fit through its anchor holds.
    #[test]
    fn blocking_then_cake_shows_in_the_halves() {
        let (kb, kc) = (2e5, 3e6);
        let v_switch = 1e-6;
        let j_switch = J0 - kb * v_switch;
        assert!(1.0 / j_switch - kc * v_switch < 0.0);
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
        let (first, second) = (a.first_half.unwrap(), a.second_half.unwrap());
        assert!((first.n - 2.0).abs() < 1e-6, "{first:?}");
        assert!(second.n.abs() < 1e-6, "{second:?}");
        assert_eq!(second.fit.j0, None);
        assert_relative_eq!(second.fit.k, kc, max_relative = 1e-5);
        for (&vi, &ji) in v[50..].iter().zip(&j[50..]) {
            assert_relative_eq!(second.fit.flux_at(vi), ji, max_relative = 1e-6);
        }
    }

    /// A law whose exponent lies past an end of the scan is read as a bound at that end,
    /// and one inside it as an estimate with its range.
    #[test]
    fn an_exponent_past_the_scan_is_a_bound() {
        let v: Vec<f64> = (0..60).map(|i| i as f64 * 2e-8).collect();
        let law = |n: f64| falling_law(&v, n);
        for (n, end, text) in [
            (-3.0, -2.0, "≤ -2.00 (the scan's end)"),
            (6.0, 5.0, "≥ 5.00 (the scan's end)"),
        ] {
            let e = fit_exponent(&v, &law(n)).unwrap();
            assert_eq!(e.scan_end(), Some(end), "{e:?}");
            assert_eq!(e.with_range().unwrap(), text);
        }
        let e = fit_exponent(&v, &law(1.5)).unwrap();
        assert_eq!(e.scan_end(), None);
        assert!(e.with_range().unwrap().starts_with("1.50 ["), "{e:?}");
    }

    /// Hermia's law of exponent n through J = 0.8 m/s at V = 0 at each of `v`, with k
    /// chosen so that J falls to 0.2 m/s at the last (n ≠ 1).
    fn falling_law(v: &[f64], n: f64) -> Vec<f64> {
        let last = *v.last().expect("points");
        let k = (0.2f64.powf(n - 1.0) - 0.8f64.powf(n - 1.0)) / ((1.0 - n) * last);
        v.iter()
            .map(|&vi| hermia_flux(n, k, 0.0, 0.8, vi))
            .collect()
    }

    /// An exponent whose whole range lies below 0 or above 2 is flagged as beyond
    /// Hermia's laws, also where the range is clipped at the scan's end; one inside them,
    /// at their bounds, with a range that reaches them, undetermined, or of a rising flux
    /// is not.
    #[test]
    fn an_exponent_outside_zero_to_two_is_flagged() {
        let v: Vec<f64> = (0..60).map(|i| i as f64 * 2e-8).collect();
        let flag = |j: &[f64]| fit_exponent(&v, j).unwrap().beyond_laws();
        for n in [-1.0, -3.0] {
            assert!(flag(&falling_law(&v, n))
                .unwrap()
                .starts_with("below the cake's 0"));
        }
        for n in [3.0, 6.0] {
            assert!(flag(&falling_law(&v, n))
                .unwrap()
                .starts_with("above complete blocking's 2"));
        }
        for n in [0.0, 0.5, 1.5, 2.0] {
            assert_eq!(flag(&falling_law(&v, n)), None, "n = {n}");
        }
        // n = 2.15 under a ±15 % ripple (a fixed pattern, not a random one): the best n
        // lies above 2 but its range reaches 2, so it is not flagged.
        let rippled: Vec<f64> = falling_law(&v, 2.15)
            .iter()
            .enumerate()
            .map(|(i, j)| j * (1.0 + 0.15 * (2.7 * i as f64).sin()))
            .collect();
        let e = fit_exponent(&v, &rippled).unwrap();
        assert!(e.n > 2.0 && e.range[0] < 2.0, "{e:?}");
        assert_eq!(e.beyond_laws(), None);
        // A flux that rises along a law's form (k < 0) is not said to fall.
        let mut rising = falling_law(&v, 3.0);
        rising.reverse();
        let e = fit_exponent(&v, &rising).unwrap();
        assert!(e.fit.k < 0.0, "{e:?}");
        assert_eq!(e.beyond_laws(), None);
        // A flux that does not fall: every n fits, none is flagged.
        assert_eq!(flag(&[0.5; 60]), None);
    }

    /// A flux that does not fall fits every law alike: the range is the whole scan. Too
    /// few points, or a negative flux, give no fit; rows with J ≤ 0 are left out.
    #[test]
    fn a_steady_flux_determines_no_exponent() {
        let v: Vec<f64> = (0..50).map(|i| i as f64 * 1e-8).collect();
        let j = vec![0.5; 50];
        let e = fit_exponent(&v, &j).unwrap();
        assert_eq!(e.range, EXPONENT_RANGE);
        assert!(!e.is_determined());
        assert!(!analyse(&v, &j).unwrap().laws_told_apart());
        assert!(fit_exponent(&v[..4], &j[..4]).is_none());
        assert!(fit_law(&v, &[-1.0; 50], 0.0, "cake filtration").is_none());
        let mut with_zeros = j.clone();
        with_zeros[10] = 0.0;
        with_zeros[20] = -0.01;
        assert_eq!(analyse(&v, &with_zeros).unwrap().left_out, 2);
    }
}
