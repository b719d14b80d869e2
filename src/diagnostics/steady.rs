//! When is a flux steady? Criterion (stated in docs/numerics.md): the relative change of J
//! over the last `window` of simulated time is below `tolerance`. Defaults: 10 ns window,
//! 1e-4 — the clean membrane relaxes with a time constant of ~10 ns (viscous diffusion over
//! the pore pitch), so this is met after ~0.15 µs, and J is then within ~1e-4 of its limit.

use std::collections::VecDeque;

pub struct SteadyDetector {
    pub window: f64,
    pub tolerance: f64,
    history: VecDeque<(f64, f64)>,
}

/// Default window, s.
pub const STEADY_WINDOW: f64 = 10e-9;
/// Default relative tolerance over the window.
pub const STEADY_TOLERANCE: f64 = 1e-4;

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
            history: VecDeque::new(),
        }
    }

    /// Records J at time t; true when J is steady by the criterion.
    pub fn push(&mut self, t: f64, j: f64) -> bool {
        self.history.push_back((t, j));
        while self.history.len() > 2 && self.history[1].0 <= t - self.window {
            self.history.pop_front();
        }
        let (t0, j0) = self.history[0];
        t - t0 >= self.window * (1.0 - 1e-9)
            && (j - j0).abs() <= self.tolerance * j.abs()
            && j != 0.0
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
}
