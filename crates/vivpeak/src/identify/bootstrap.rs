//! Bootstrap helpers for confidence bands: simulated envelope noise with the band-pass
//! output's correlation (for records), moving-block resampling (kept for series whose
//! correlation is not known), point resampling of steady amplitudes, and pointwise bands
//! over replicates.

use crate::rng::SplitMix64;

/// Default confidence level of the bands.
pub const LEVEL: f64 = 0.90;

/// Fewest finite replicates at an amplitude for a band to be given there.
pub const MIN_REPLICATES: usize = 10;

/// Moving-block bootstrap: fills `out` with `e.len()` values made of blocks of `block`
/// consecutive values of `e` starting at random positions (Künsch 1989).
pub fn block_resample(e: &[f64], block: usize, rng: &mut SplitMix64, out: &mut Vec<f64>) {
    out.clear();
    let n = e.len();
    if n == 0 {
        return;
    }
    let block = block.clamp(1, n);
    let starts = n - block + 1;
    while out.len() < n {
        let s = (rng.next_u64() % starts as u64) as usize;
        let take = block.min(n - out.len());
        out.extend_from_slice(&e[s..s + take]);
    }
}

/// Gaussian noise of unit variance with autocorrelation exp(−τ²/(4s²)) (τ, s in samples):
/// white noise convolved with a Gaussian kernel of standard deviation s, as the envelope
/// noise after the Gaussian band-pass of [`super::signal`].
#[derive(Debug, Clone)]
pub struct CorrelatedNoise {
    kernel: Vec<f64>,
    white: Vec<f64>,
}

impl CorrelatedNoise {
    /// Noise correlated over `s` samples (s ≥ 0; 0 gives white noise).
    pub fn new(s: f64) -> Self {
        let half = (4.0 * s).ceil() as usize;
        let mut kernel: Vec<f64> = (0..=2 * half)
            .map(|j| {
                let x = j as f64 - half as f64;
                if s > 0.0 {
                    (-0.5 * (x / s).powi(2)).exp()
                } else if j == half {
                    1.0
                } else {
                    0.0
                }
            })
            .collect();
        let norm = kernel.iter().map(|k| k * k).sum::<f64>().sqrt();
        kernel.iter_mut().for_each(|k| *k /= norm);
        Self {
            kernel,
            white: Vec::new(),
        }
    }

    /// Fills `out` with a fresh draw.
    pub fn fill(&mut self, rng: &mut SplitMix64, out: &mut [f64]) {
        let m = self.kernel.len();
        self.white.clear();
        self.white
            .extend((0..out.len() + m).map(|_| super::synthetic::gauss(rng)));
        for (i, o) in out.iter_mut().enumerate() {
            *o = self
                .kernel
                .iter()
                .zip(&self.white[i..i + m])
                .map(|(k, w)| k * w)
                .sum();
        }
    }
}

/// `k` indices drawn with replacement from 0..n.
pub fn resample_indices(n: usize, rng: &mut SplitMix64) -> Vec<usize> {
    (0..n)
        .map(|_| (rng.next_u64() % n as u64) as usize)
        .collect()
}

/// The `q`-quantile (0..1) of `v` by linear interpolation between order statistics; sorts `v`.
pub fn quantile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        return f64::NAN;
    }
    let x = q.clamp(0.0, 1.0) * (n - 1) as f64;
    let i = x.floor() as usize;
    let j = (i + 1).min(n - 1);
    v[i] + (x - i as f64) * (v[j] - v[i])
}

/// Pointwise two-sided percentile band at `level` over `replicates` (each as long as the
/// grid; NaN where a replicate has no value). NaN where fewer than [`MIN_REPLICATES`] values.
pub fn percentile_band(replicates: &[Vec<f64>], len: usize, level: f64) -> (Vec<f64>, Vec<f64>) {
    let alpha = 0.5 * (1.0 - level);
    let mut lo = vec![f64::NAN; len];
    let mut hi = vec![f64::NAN; len];
    let mut col = Vec::with_capacity(replicates.len());
    for k in 0..len {
        col.clear();
        col.extend(
            replicates
                .iter()
                .filter_map(|r| r.get(k).copied())
                .filter(|v| v.is_finite()),
        );
        if col.len() >= MIN_REPLICATES {
            lo[k] = quantile(&mut col, alpha);
            hi[k] = quantile(&mut col, 1.0 - alpha);
        }
    }
    (lo, hi)
}

/// Widening of the bootstrap spread in [`corrected_band`]. Refitting simulated noise misses
/// part of the estimator's variance (the level of the noise is itself estimated, and λ and
/// the amplitude grid move with the data); on records integrated from a known H1* with 1 %
/// white noise the replicates' 5–95 % spread covered the truth at 73 % of the amplitudes,
/// widened by 1.5 at 92 % (12 records, decay and grow). The tests check the coverage.
pub const WIDEN: f64 = 1.5;

/// The band [min(c, ĥ) − w, max(c, ĥ) + w] at each point: c = 2ĥ − median(ĥ*) (basic
/// bootstrap centre, correcting the bias that the replicates show), w = [`WIDEN`] × half
/// the replicates' central `level` spread. It holds the estimate ĥ as well as its corrected
/// value: where the replicates' bias exceeded their spread (a clean record, whose spread is
/// tiny), [c − w, c + w] alone lay beside the estimate printed with it, the band not holding
/// its own answer. NaN where there are too few finite replicates.
pub fn corrected_band(
    estimate: &[f64],
    replicates: &[Vec<f64>],
    level: f64,
) -> (Vec<f64>, Vec<f64>) {
    let len = estimate.len();
    let (q_lo, q_hi) = percentile_band(replicates, len, level);
    let (med, _) = percentile_band(replicates, len, 0.0);
    let mut lo = vec![f64::NAN; len];
    let mut hi = vec![f64::NAN; len];
    for k in 0..len {
        let c = 2.0 * estimate[k] - med[k];
        let w = WIDEN * 0.5 * (q_hi[k] - q_lo[k]);
        lo[k] = c.min(estimate[k]) - w;
        hi[k] = c.max(estimate[k]) + w;
    }
    (lo, hi)
}

/// Sample variance of the finite values of replicate column `k`, if there are enough.
pub fn variance_at(replicates: &[Vec<f64>], k: usize) -> Option<f64> {
    let v: Vec<f64> = replicates
        .iter()
        .filter_map(|r| r.get(k).copied())
        .filter(|v| v.is_finite())
        .collect();
    if v.len() < MIN_REPLICATES {
        return None;
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    Some(v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Replicates shifted from the estimate by more than their spread: the band holds the
    /// estimate and its corrected value, each with the widened half-spread around it.
    #[test]
    fn a_band_holds_its_estimate_when_the_bias_exceeds_the_spread() {
        // Replicates 1.010 ± 0.001 (uniform) about an estimate of 1: bias +0.010, spread
        // 0.002, corrected centre 0.990.
        let reps: Vec<Vec<f64>> = (0..=1000)
            .map(|i| vec![1.009 + 0.002 * i as f64 / 1000.0])
            .collect();
        let (lo, hi) = corrected_band(&[1.0], &reps, 0.9);
        let w = WIDEN * 0.5 * (0.002 * 0.9);
        assert!((lo[0] - (0.990 - w)).abs() < 1e-9, "{}", lo[0]);
        assert!((hi[0] - (1.0 + w)).abs() < 1e-9, "{}", hi[0]);
        assert!(lo[0] < 1.0 && 1.0 < hi[0]);
        // Without a bias the band is c ± w, as before.
        let reps: Vec<Vec<f64>> = (0..=1000)
            .map(|i| vec![0.999 + 0.002 * i as f64 / 1000.0])
            .collect();
        let (lo, hi) = corrected_band(&[1.0], &reps, 0.9);
        assert!((lo[0] - (1.0 - w)).abs() < 1e-9 && (hi[0] - (1.0 + w)).abs() < 1e-9);
    }

    #[test]
    fn quantiles_of_a_known_set() {
        let mut v: Vec<f64> = (0..=100).map(f64::from).rev().collect();
        assert_eq!(quantile(&mut v, 0.05), 5.0);
        assert_eq!(quantile(&mut v, 0.95), 95.0);
        assert_eq!(quantile(&mut v, 0.5), 50.0);
    }

    #[test]
    fn blocks_are_contiguous_runs_of_the_input() {
        let e: Vec<f64> = (0..50).map(f64::from).collect();
        let mut rng = SplitMix64(1);
        let mut out = Vec::new();
        block_resample(&e, 7, &mut rng, &mut out);
        assert_eq!(out.len(), 50);
        for chunk in out.chunks(7) {
            for w in chunk.windows(2) {
                assert_eq!(w[1], w[0] + 1.0);
            }
        }
    }

    #[test]
    fn a_band_of_normal_replicates_has_the_normal_quantiles() {
        let mut rng = SplitMix64(9);
        let reps: Vec<Vec<f64>> = (0..4000)
            .map(|_| vec![super::super::synthetic::gauss(&mut rng)])
            .collect();
        let (lo, hi) = percentile_band(&reps, 1, 0.90);
        assert!((lo[0] + 1.645).abs() < 0.08, "{}", lo[0]);
        assert!((hi[0] - 1.645).abs() < 0.08, "{}", hi[0]);
    }
}
