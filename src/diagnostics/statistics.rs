//! Error bars for time series by block averaging (Flyvbjerg & Petersen, J. Chem. Phys. 91
//! (1989) 461): the series is cut into blocks longer than its correlation time, and the
//! scatter of the block means gives the standard error of the mean.

/// A mean with its standard error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    pub mean: f64,
    /// Standard error of the mean (one standard deviation).
    pub error: f64,
}

/// Mean and standard error of independent values.
pub fn mean_and_error(values: &[f64]) -> Estimate {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    Estimate {
        mean,
        error: (var / n).sqrt(),
    }
}

/// The means of `blocks` equal consecutive blocks of `series` (a remainder at the end is
/// dropped).
pub fn block_means(series: &[f64], blocks: usize) -> Vec<f64> {
    let len = series.len() / blocks;
    assert!(len > 0, "{} values for {blocks} blocks", series.len());
    series
        .chunks_exact(len)
        .take(blocks)
        .map(|b| b.iter().sum::<f64>() / len as f64)
        .collect()
}

/// Mean of `series` with the standard error from `blocks` block means.
pub fn block_average(series: &[f64], blocks: usize) -> Estimate {
    mean_and_error(&block_means(series, blocks))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// For an AR(1) series of correlation ρ the standard error of the mean is
    /// σ/√n · √((1 + ρ)/(1 − ρ)); block averaging recovers it, the naive formula does not.
    #[test]
    fn block_error_matches_the_correlated_series() {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(4);
        let (rho, n) = (0.9f64, 400_000);
        let mut x = 0.0;
        let mut series = Vec::with_capacity(n);
        let kick = (1.0 - rho * rho).sqrt();
        for _ in 0..n {
            let g: f64 = rng.sample(rand_distr::StandardNormal);
            x = rho * x + kick * g;
            series.push(x);
        }
        let expected = ((1.0 + rho) / (1.0 - rho) / n as f64).sqrt();
        let e = block_average(&series, 40);
        // 40 blocks: the error of the error is 1/√80 ≈ 11 %.
        assert!(
            (e.error / expected - 1.0).abs() < 0.35,
            "{} vs {expected}",
            e.error
        );
        assert!(e.mean.abs() < 4.0 * expected);
        let naive = mean_and_error(&series).error;
        assert!(naive < 0.3 * expected);
    }
}
