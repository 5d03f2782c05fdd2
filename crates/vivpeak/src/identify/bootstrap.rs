//! Bootstrap helpers for confidence bands: simulated envelope noise with the band-pass
//! output's correlation (for records), moving-block resampling (kept for series whose
//! correlation is not known), point resampling of steady amplitudes, and pointwise bands
//! over replicates.

use super::smooth::PSplineFit;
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
///
/// Drawn in the frequency domain: complex Gaussian coefficients shaped by the kernel's
/// transform exp(−2π²s²f²) and one inverse real FFT of a length at least 8s beyond the
/// draw (so that the periodic noise's wrap-around correlates its ends by e^{−16} at most).
/// The kernel's transform is below 10⁻⁸ of its peak beyond f = 0.97/s cycles a sample, so
/// only the bins below that are drawn: at s = 12.6 (the default band-pass on an envelope of
/// eight samples a cycle) 15 % of them. That is 2/15 of the Gaussian draws, and an FFT in
/// place of the s-wide convolution, of the direct convolution this replaced (its kernel cut
/// at ±4s, 3·10⁻⁴ of its peak); the noise is the same process.
#[derive(Clone)]
pub struct CorrelatedNoise {
    s: f64,
    /// The draw's length it is prepared for, and its FFT's.
    n: usize,
    len: usize,
    gains: Vec<f64>,
    plan: Option<std::sync::Arc<dyn realfft::ComplexToReal<f64>>>,
    spectrum: Vec<realfft::num_complex::Complex<f64>>,
    scratch: Vec<realfft::num_complex::Complex<f64>>,
    output: Vec<f64>,
}

impl std::fmt::Debug for CorrelatedNoise {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CorrelatedNoise")
            .field("s", &self.s)
            .field("len", &self.len)
            .finish_non_exhaustive()
    }
}

impl CorrelatedNoise {
    /// Noise correlated over `s` samples (s ≥ 0; 0 gives white noise).
    pub fn new(s: f64) -> Self {
        Self {
            s: s.max(0.0),
            n: 0,
            len: 0,
            gains: Vec::new(),
            plan: None,
            spectrum: Vec::new(),
            scratch: Vec::new(),
            output: Vec::new(),
        }
    }

    /// Plans the FFT and the bins' gains for draws of `n` samples (kept while `n` stays).
    pub fn prepare(&mut self, n: usize) {
        if self.plan.is_some() && self.n == n {
            return;
        }
        let mut len = super::signal::fast_len(n + self.pad());
        len += len % 2;
        let len = super::signal::fast_len(len);
        let plan = realfft::RealFftPlanner::<f64>::new().plan_fft_inverse(len);
        let half = len / 2;
        // Bins drawn: where the kernel's transform is above 1e-8 of its peak.
        let kmax = if self.s > 0.0 {
            ((0.97 / self.s * len as f64).ceil() as usize).min(half)
        } else {
            half
        };
        let gains: Vec<f64> = (0..=kmax)
            .map(|k| {
                let f = k as f64 / len as f64;
                (-2.0 * (std::f64::consts::PI * self.s * f).powi(2)).exp()
            })
            .collect();
        // Variance of an output sample: Σ over the two-sided spectrum of E|X_k|² = 2 per
        // interior bin's coefficient pair (re and im of unit variance each), 1 at DC and
        // at Nyquist (real).
        let var: f64 = gains
            .iter()
            .enumerate()
            .map(|(k, g)| {
                let pair = if k == 0 || 2 * k == len { 1.0 } else { 4.0 };
                pair * g * g
            })
            .sum();
        let norm = 1.0 / var.sqrt();
        self.gains = gains.into_iter().map(|g| g * norm).collect();
        self.scratch = vec![Default::default(); plan.get_scratch_len()];
        self.spectrum = vec![Default::default(); half + 1];
        self.output = vec![0.0; len];
        self.len = len;
        self.n = n;
        self.plan = Some(plan);
    }

    /// Samples beyond a draw that keep the periodic noise's ends apart.
    fn pad(&self) -> usize {
        (8.0 * self.s).ceil() as usize + 1
    }

    /// Fills `out` with a fresh draw.
    pub fn fill(&mut self, rng: &mut SplitMix64, out: &mut [f64]) {
        self.prepare(out.len());
        let plan = self.plan.clone().expect("prepared");
        for v in self.spectrum.iter_mut() {
            *v = Default::default();
        }
        let len = self.len;
        for (k, &g) in self.gains.iter().enumerate() {
            let (a, b) = gauss_pair(rng);
            self.spectrum[k] = if k == 0 || 2 * k == len {
                realfft::num_complex::Complex::new(g * a, 0.0)
            } else {
                realfft::num_complex::Complex::new(g * a, g * b)
            };
        }
        plan.process_with_scratch(&mut self.spectrum, &mut self.output, &mut self.scratch)
            .expect("buffer sizes come from the plan");
        out.copy_from_slice(&self.output[..out.len()]);
    }
}

/// Two independent standard normal numbers (Box–Muller, both of its outputs).
pub(super) fn gauss_pair(rng: &mut SplitMix64) -> (f64, f64) {
    let u1 = rng.uniform(f64::MIN_POSITIVE, 1.0);
    let u2 = rng.uniform(0.0, 1.0);
    let r = (-2.0 * u1.ln()).sqrt();
    let (s, c) = (2.0 * std::f64::consts::PI * u2).sin_cos();
    (r * c, r * s)
}

/// What the bootstrap of one record needs of its smoothed fit (see [`record_replicates`]).
pub(super) struct RecordFit<'a> {
    /// The fit of ln A(t) (A in the record's units).
    pub fit: &'a PSplineFit,
    /// The fitted ln A at the fit's samples.
    pub lnamp: &'a [f64],
    /// The fit's weights at its samples.
    pub weights: &'a [f64],
    /// The amplitudes A = y/D of the curve, increasing.
    pub grid: &'a [f64],
    /// ξ_tot of the estimate at `grid`.
    pub xi: &'a [f64],
    /// D, m.
    pub depth: f64,
    /// ω0, rad/s.
    pub omega: f64,
    /// The envelope noise's correlation, in samples (σt of the band-pass).
    pub correlation: f64,
    /// The steady point: its index in `grid` and the standard error of its amplitude.
    pub steady: Option<(usize, f64)>,
}

/// Replicates of ξ_tot at a record's grid: simulated envelope noise added to its fit and
/// refitted with λ chosen afresh.
///
/// The noise is simulated rather than resampled from the residuals by blocks: the
/// smoother absorbs the residuals' low-frequency part, which is what makes the slope wander,
/// so block-resampled residuals gave bands that covered the truth at only ~65 % of the
/// amplitudes. The simulated noise has the band-pass output's known correlation (white noise
/// through the Gaussian, autocorrelation exp(−τ²/4σt²), [`CorrelatedNoise`]) and the level at
/// which its residuals about the smoother match the record's residuals (six pilot draws
/// refitted at the fit's λ).
///
/// Replicate b draws from its own generator, seeded from `seed` and b, so that the
/// replicates are computed side by side on the rayon pool and come out the same whatever
/// the threads. Each costs one projection of its data on the fit's diagonalised basis, a
/// few dozen O(B-splines) GCV evaluations, one evaluation at the samples and the crossings
/// of the grid's levels (found in ln A, one exp per crossing); a 10⁶-sample record's 200
/// replicates took 124 ms in turn before, with the noise convolved directly, the data
/// passed over for every λ tried and every level looked for in every sample.
///
/// The steady point's replicates move along the curve's slope by its amplitude's standard
/// error: it is exact in H1* (ξ_tot = 0) but its amplitude is estimated.
pub(super) fn record_replicates(r: &RecordFit<'_>, count: usize, seed: u64) -> Vec<Vec<f64>> {
    use rayon::prelude::*;
    if count == 0 {
        return Vec::new();
    }
    let n = r.lnamp.len();
    let sw: Vec<f64> = r.weights.iter().map(|w| w.sqrt()).collect();
    let e2: f64 = r
        .fit
        .residuals
        .iter()
        .zip(&sw)
        .map(|(e, s)| (e * s).powi(2))
        .sum();
    let mut noise = CorrelatedNoise::new(r.correlation);
    noise.prepare(n);
    // Level: residual power of unit noise through the smoother, over a few pilot draws.
    let mut rng = SplitMix64(seed ^ 0x005E_ED0F_B007);
    let (mut draw, mut yb, mut v, mut sl) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut pilot = 0.0;
    let pilots = 6;
    for _ in 0..pilots {
        noise.fill(&mut rng, &mut draw);
        for i in 0..n {
            yb[i] = draw[i] / sw[i];
        }
        r.fit.refit_at_data(&yb, true, &mut v, &mut sl);
        pilot += (0..n)
            .map(|i| ((yb[i] - v[i]) * sw[i]).powi(2))
            .sum::<f64>();
    }
    let level = (e2 / (pilot / pilots as f64)).sqrt();
    let ln_levels: Vec<f64> = r.grid.iter().map(|a| (a * r.depth).ln()).collect();
    let base = rng.next_u64();
    let mut out: Vec<Vec<f64>> = (0..count)
        .into_par_iter()
        .map_init(
            || {
                (
                    noise.clone(),
                    vec![0.0; n],
                    vec![0.0; n],
                    vec![0.0; n],
                    vec![0.0; n],
                )
            },
            |(noise, draw, yb, v, sl), b| {
                let mut rng = SplitMix64(SplitMix64(base.wrapping_add(b as u64)).next_u64());
                noise.fill(&mut rng, draw);
                for i in 0..n {
                    yb[i] = r.lnamp[i] + level * draw[i] / sw[i];
                }
                r.fit.refit_at_data(yb, false, v, sl);
                for s in sl.iter_mut() {
                    *s = -*s / r.omega;
                }
                crossings(v, sl, r.grid, &ln_levels, r.depth)
            },
        )
        .collect();
    if let Some((k, error)) = r.steady {
        // dξ_tot/dA at the steady point, from its neighbour on the grid.
        let j = if k == 0 { 1 } else { k - 1 };
        let slope = r
            .grid
            .get(j)
            .map(|&a| a - r.grid[k])
            .filter(|d| *d != 0.0 && r.xi[j].is_finite())
            .map_or(0.0, |d| (r.xi[j] - r.xi[k]) / d);
        let mut rng = SplitMix64(seed ^ 0x0057_EAD7_0057);
        for rep in &mut out {
            rep[k] = slope * error * super::synthetic::gauss(&mut rng);
        }
    }
    out
}

/// The mean rate at the crossings of each level of `grid` (amplitudes A, increasing; NaN
/// where none) by a smoothed replicate given as ln(A·D) `lnv` with rate `rate` at its
/// samples: what [`super::transient`]'s crossings of the estimate compute, in one pass over
/// the samples. The levels a segment spans are found in ln A (`ln_levels`, the grid's
/// ln(A·D)) with a margin, and the original test in A decides each, so the sums are the same
/// numbers, added in the same order.
fn crossings(lnv: &[f64], rate: &[f64], grid: &[f64], ln_levels: &[f64], depth: f64) -> Vec<f64> {
    let m = grid.len();
    let mut sum = vec![0.0; m];
    let mut count = vec![0usize; m];
    let amp = |x: f64| x.exp() / depth;
    // The first level at or above the segment's low end, walked from the previous segment's
    // (consecutive samples move little: a step or none, where a search took ten).
    let mut k0 = 0usize;
    for j in 1..lnv.len() {
        let (lp, lq) = (lnv[j - 1], lnv[j]);
        let (lo, hi) = if lp <= lq { (lp, lq) } else { (lq, lp) };
        let margin = 1e-12 * (1.0 + lo.abs());
        while k0 > 0 && ln_levels[k0 - 1] >= lo - margin {
            k0 -= 1;
        }
        while k0 < m && ln_levels[k0] < lo - margin {
            k0 += 1;
        }
        if k0 == m || ln_levels[k0] > hi + margin {
            continue;
        }
        let mut k1 = k0 + 1;
        while k1 < m && ln_levels[k1] <= hi + margin {
            k1 += 1;
        }
        let (p, q) = (amp(lp), amp(lq));
        for k in k0..k1 {
            let a = grid[k];
            if (p - a) * (q - a) <= 0.0 && p != q {
                let s = (a - p) / (q - p);
                sum[k] += rate[j - 1] + s * (rate[j] - rate[j - 1]);
                count[k] += 1;
            } else if p == a && q == a {
                sum[k] += rate[j];
                count[k] += 1;
            }
        }
    }
    sum.iter()
        .zip(&count)
        .map(|(s, &c)| if c == 0 { f64::NAN } else { s / c as f64 })
        .collect()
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

    /// The spectral draws are the process they stand for: unit variance, autocorrelation
    /// exp(−τ²/(4s²)), and the same whatever the length drawn.
    #[test]
    fn correlated_noise_has_unit_variance_and_the_gaussian_autocorrelation() {
        let s = 12.6;
        let mut noise = CorrelatedNoise::new(s);
        let mut rng = SplitMix64(5);
        let n = 3000;
        let mut out = vec![0.0; n];
        let lags = [0usize, 6, 12, 25, 50];
        let mut acc = [0.0; 5];
        let mut count = 0.0;
        for _ in 0..400 {
            noise.fill(&mut rng, &mut out);
            for (a, &l) in acc.iter_mut().zip(&lags) {
                *a += (0..n - l).map(|i| out[i] * out[i + l]).sum::<f64>() / (n - l) as f64;
            }
            count += 1.0;
        }
        for (a, &l) in acc.iter().zip(&lags) {
            let want = (-(l as f64).powi(2) / (4.0 * s * s)).exp();
            assert!(
                (a / count - want).abs() < 0.02,
                "lag {l}: {} vs {want}",
                a / count
            );
        }
        // white noise when s = 0
        let mut white = CorrelatedNoise::new(0.0);
        let mut w = vec![0.0; 20_000];
        white.fill(&mut rng, &mut w);
        let var = w.iter().map(|x| x * x).sum::<f64>() / w.len() as f64;
        let lag1 = w.windows(2).map(|p| p[0] * p[1]).sum::<f64>() / w.len() as f64;
        assert!(
            (var - 1.0).abs() < 0.03 && lag1.abs() < 0.03,
            "{var} {lag1}"
        );
    }

    /// The replicates' crossings, found in ln A, are the estimate's crossings in A to the
    /// last bit, on a wandering envelope that crosses levels many times and touches one.
    #[test]
    fn crossings_in_ln_a_are_the_crossings_in_a() {
        let depth = 0.075;
        let mut rng = SplitMix64(3);
        let amp: Vec<f64> = (0..2000)
            .map(|i| {
                let t = i as f64 * 0.01;
                0.02 + 0.01 * (-0.2 * t).exp()
                    + 2e-4 * (3.0 * t).sin()
                    + 1e-5 * rng.uniform(-1.0, 1.0)
            })
            .collect();
        let rate: Vec<f64> = (0..2000).map(|i| (i as f64 * 0.37).sin()).collect();
        let mut grid: Vec<f64> = (0..25).map(|k| 0.0198 + 0.0004 * k as f64).collect();
        grid.push(amp[700]);
        grid.sort_by(f64::total_cmp);
        let ln: Vec<f64> = amp.iter().map(|a| (a * depth).ln()).collect();
        // the amplitudes as the replicates make them: exp of their ln, over D
        let back: Vec<f64> = ln.iter().map(|x| x.exp() / depth).collect();
        let ln_levels: Vec<f64> = grid.iter().map(|a| (a * depth).ln()).collect();
        let fast = crossings(&ln, &rate, &grid, &ln_levels, depth);
        for (k, &a) in grid.iter().enumerate() {
            let slow = super::super::transient::at_crossings(&back, &rate, a);
            assert!(
                slow.to_bits() == fast[k].to_bits() || (slow.is_nan() && fast[k].is_nan()),
                "level {a}: {slow} vs {}",
                fast[k]
            );
        }
        assert!(fast.iter().filter(|v| v.is_finite()).count() > 20);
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
