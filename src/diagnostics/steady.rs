//! When is a flux steady? Criterion (stated in docs/numerics.md): the relative change of J
//! over the last `window` of simulated time is below `tolerance`. Defaults: 10 ns window,
//! 1e-4 — the clean membrane relaxes with a time constant of ~10 ns (viscous diffusion over
//! the pore pitch), so this is met after ~0.15 µs, and J is then within ~1e-4 of its limit.
//!
//! With thermal fluctuations J is noisy (a plane mean of velocities of ~1 m/s rms per
//! face) and two instants say nothing: [`SteadyDetector::noisy`] compares the means of J
//! over two consecutive windows of [`NOISY_WINDOW`] instead, steady when they differ by
//! less than [`NOISY_TOLERANCE`] of J plus twice the standard error of their difference
//! (from five block means per window), and the steady value is the newer window's mean.

use std::collections::VecDeque;

use crate::diagnostics::statistics::{block_means, mean_and_error};

#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct SteadyDetector {
    pub window: f64,
    pub tolerance: f64,
    /// Compare window means (a run with thermal fluctuations), not instants.
    pub noisy: bool,
    history: VecDeque<(f64, f64)>,
    /// The newer window's mean at the last push (noisy mode).
    mean: f64,
}

/// Default window, s.
pub const STEADY_WINDOW: f64 = 10e-9;
/// Default relative tolerance over the window.
pub const STEADY_TOLERANCE: f64 = 1e-4;
/// Window of the noisy criterion, s: 50 ns, five relaxation times of the clean flow, 125
/// steps at the paper's step (the window mean of J then carries ~0.2 % of noise at d/9).
pub const NOISY_WINDOW: f64 = 50e-9;
/// Relative tolerance of the noisy criterion on the change of the window mean.
pub const NOISY_TOLERANCE: f64 = 2e-3;

impl Default for SteadyDetector {
    fn default() -> Self {
        SteadyDetector::new(STEADY_WINDOW, STEADY_TOLERANCE)
    }
}

impl SteadyDetector {
    pub fn new(window: f64, tolerance: f64) -> Self {
        SteadyDetector {
            window,
            tolerance,
            noisy: false,
            history: VecDeque::new(),
            mean: f64::NAN,
        }
    }

    /// The window-mean criterion for a noisy flux.
    pub fn noisy() -> Self {
        SteadyDetector {
            noisy: true,
            ..SteadyDetector::new(NOISY_WINDOW, NOISY_TOLERANCE)
        }
    }

    /// The detector a run uses: noisy with thermal fluctuations.
    pub fn for_run(thermal_fluctuations: bool) -> Self {
        if thermal_fluctuations {
            SteadyDetector::noisy()
        } else {
            SteadyDetector::default()
        }
    }

    /// Records J at time t; true when J is steady by the criterion.
    pub fn push(&mut self, t: f64, j: f64) -> bool {
        if self.noisy {
            return self.push_noisy(t, j);
        }
        self.history.push_back((t, j));
        while self.history.len() > 2 && self.history[1].0 <= t - self.window {
            self.history.pop_front();
        }
        let (t0, j0) = self.history[0];
        t - t0 >= self.window * (1.0 - 1e-9)
            && (j - j0).abs() <= self.tolerance * j.abs()
            && j != 0.0
    }

    fn push_noisy(&mut self, t: f64, j: f64) -> bool {
        self.history.push_back((t, j));
        while self.history.len() > 2 && self.history[1].0 <= t - 2.0 * self.window {
            self.history.pop_front();
        }
        let t0 = self.history[0].0;
        if t - t0 < 2.0 * self.window * (1.0 - 1e-9) || self.history.len() < 20 {
            return false;
        }
        let split = self.history.partition_point(|&(s, _)| s <= t - self.window);
        let values: Vec<f64> = self.history.iter().map(|&(_, j)| j).collect();
        let (older, newer) = values.split_at(split);
        let (a, b) = (
            mean_and_error(&block_means(older, 5)),
            mean_and_error(&block_means(newer, 5)),
        );
        self.mean = b.mean;
        let bar = 2.0 * (a.error.powi(2) + b.error.powi(2)).sqrt();
        (b.mean - a.mean).abs() <= self.tolerance * b.mean.abs() + bar && b.mean != 0.0
    }

    /// The steady value to report for the last pushed J: J itself, or in noisy mode the
    /// newer window's mean.
    pub fn value(&self, j: f64) -> f64 {
        if self.noisy {
            self.mean
        } else {
            j
        }
    }

    /// The criterion in words.
    pub fn describe(&self) -> String {
        if self.noisy {
            format!(
                "means of J over two consecutive {:.0} ns windows differ by ≤ {:.0e} |J| + 2 standard errors",
                self.window * 1e9,
                self.tolerance
            )
        } else {
            format!(
                "|J(t) − J(t − {:.0} ns)| ≤ {:.0e} |J(t)|",
                self.window * 1e9,
                self.tolerance
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn detects_exponential_settling() {
        // J = 1 − e^{−t/τ}, τ = 10 ns: the change over the 10 ns window is
        // e^{−t/τ}(e − 1) — below 1e-4 once t > τ ln((e − 1)/1e-4) = 97.5 ns.
        let mut d = SteadyDetector::default();
        let tau = 10e-9;
        let mut first = None;
        for n in 0..1000 {
            let t = n as f64 * 0.4e-9;
            if d.push(t, 1.0 - (-t / tau).exp()) && first.is_none() {
                first = Some(t);
            }
        }
        let t = first.expect("settles");
        assert!((t - 97.5e-9).abs() < 1e-9, "{t}");
    }

    /// A noisy exponential settling: steady only once the drift of the window means is
    /// within the tolerance plus the noise, and the steady value is a mean near the limit.
    #[test]
    fn noisy_detector_waits_for_the_drift_to_end() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(2);
        let mut d = SteadyDetector::noisy();
        let tau = 10e-9;
        let mut first = None;
        for n in 0..2000 {
            let t = n as f64 * 0.4e-9;
            let noise: f64 = rng.sample(rand_distr::StandardNormal);
            let j = 1.0 - (-t / tau).exp() + 0.02 * noise;
            if d.push(t, j) && first.is_none() {
                first = Some((t, d.value(j)));
            }
        }
        let (t, value) = first.expect("settles");
        // The drift between window means, e^{−t/τ}(1 − e^{−5}), falls below 2e-3 + noise
        // by t ≈ 6τ = 62 ns past the two first windows.
        assert!(t > 100e-9 && t < 200e-9, "{t}");
        assert!((value - 1.0).abs() < 0.01, "{value}");
        // The instantaneous criterion says nothing on noise: on a constant J it fires by
        // chance (two instants within 1e-4 happen every few hundred steps).
        let mut plain = SteadyDetector::default();
        let fired = (0..2000).any(|n| {
            let t = n as f64 * 0.4e-9;
            let noise: f64 = rng.sample(rand_distr::StandardNormal);
            plain.push(t, 1.0 + 0.02 * noise)
        });
        assert!(fired);
    }
}
