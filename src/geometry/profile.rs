//! The smoothed profile of a rigid body: φ = (1 + tanh(s/ξ))/2 of the signed distance s
//! (positive inside the solid). φ = 1/2 exactly on the nominal surface; ξ is the interface
//! width (`numerics.interface_width` cells). Beyond |s| = 8ξ, φ is 0 or 1 to within
//! 1.1e-7 and is set exactly, which keeps the support of a particle's profile compact.

/// Half-width, in units of ξ, beyond which φ is taken as exactly 0 or 1.
pub const PROFILE_CUTOFF: f64 = 8.0;

/// φ(s) for interface width ξ.
#[inline]
pub fn smoothed_profile(s: f64, xi: f64) -> f64 {
    let r = s / xi;
    if r >= PROFILE_CUTOFF {
        1.0
    } else if r <= -PROFILE_CUTOFF {
        0.0
    } else {
        // (1 + tanh r)/2 written as 1/(1 + e^{−2r}): the same function, one exp instead
        // of a tanh (half the cost; the particles' profiles are rebuilt every step).
        1.0 / (1.0 + (-2.0 * r).exp())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_on_surface_and_monotone() {
        assert_eq!(smoothed_profile(0.0, 1e-8), 0.5);
        let xs: Vec<f64> = (-100..=100).map(|i| i as f64 * 1e-9).collect();
        for w in xs.windows(2) {
            assert!(smoothed_profile(w[1], 1e-8) >= smoothed_profile(w[0], 1e-8));
        }
        // tanh(1) = 0.76159…: φ(ξ) = 0.880797…
        assert!((smoothed_profile(1e-8, 1e-8) - 0.880_797_077_977_882_4).abs() < 1e-15);
    }
}
