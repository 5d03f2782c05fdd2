//! Identification of H1*(A, K) from wind-tunnel records (paper Sec. 4; "Identification" in
//! `docs/model.md`).
//!
//! - **Transient method**: a decay-to-resonance or grow-to-resonance record at one Sc and one
//!   Ur gives the instantaneous amplitude A(t) (analytic signal of the band-passed record,
//!   [`signal`]), a smooth fit of ln A(t) ([`smooth`]) and from its slope the total damping
//!   ξ_tot(A) = −(dA/dt)/(ω0 A), hence H1*(A) = 2m[ξ0(A) − ξ_tot(A)]/(ρD²). ω0 is the
//!   still-air natural frequency, the coefficient of Eq. 8: averaging Eq. 8 over a cycle
//!   gives dA/dt = −ω0[ξ0 − ρD²H1*/(2m)]A whatever the oscillation frequency.
//! - **Still-air damping** ξ0(A): a constant, or identified from a wind-off decay record by
//!   the same steps ([`damping_curve`]).
//! - **Steady method** (Eq. 11): steady amplitudes at several Sc give points H1*(A_j) =
//!   Sc_j·B/(2πD) ([`crate::fit::steady_family`]); [`combine_with_steady`] joins them with a
//!   transient curve of the same Ur, as the paper recommends: the steady points fix the
//!   level, the record gives the shape between and beyond them.
//! - **Bands** ([`bootstrap`]): a moving-block bootstrap of each record's residuals about
//!   the smooth fit, point resampling for the steady method; every replicate is carried
//!   through merging and combination so that bands on H1*, on the envelope and on the peaks
//!   predicted from it all come from the same replicates.

pub mod bootstrap;
pub mod signal;
pub mod smooth;
pub mod synthetic;

use crate::aero::{AeroDamping, Curve};
use crate::rng::SplitMix64;
use signal::SignalProcessor;
use smooth::PSplineFit;
use std::f64::consts::PI;

/// Decay-to-resonance (amplitude falls to its steady value) or grow-to-resonance (rises).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Decay-to-resonance, from a large initial amplitude.
    Decay,
    /// Grow-to-resonance, from a small one.
    Grow,
}

impl Kind {
    /// "decay" or "grow".
    pub fn name(self) -> &'static str {
        match self {
            Kind::Decay => "decay",
            Kind::Grow => "grow",
        }
    }
}

/// What can go wrong with a record. `sample` is a 0-based sample index (the caller maps it
/// to a file line).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IdentifyError {
    /// Too few samples or too few cycles.
    #[error("the record is too short: {what}")]
    TooShort {
        /// What was short, with the numbers.
        what: String,
    },
    /// A value is NaN or infinite.
    #[error("sample {sample}: {what} is not a finite number")]
    NotFinite {
        /// Index of the sample.
        sample: usize,
        /// "t" or "y".
        what: &'static str,
    },
    /// Time does not increase.
    #[error("sample {sample}: time {t} does not increase (previous {previous})")]
    TimeNotIncreasing {
        /// Index of the sample.
        sample: usize,
        /// Its time.
        t: f64,
        /// The previous time.
        previous: f64,
    },
    /// Uneven sampling.
    #[error("sample {sample}: time step {dt} s differs from the record's mean step {expected} s by more than 5 %: resample the record uniformly")]
    UnevenSampling {
        /// Index of the sample.
        sample: usize,
        /// The step that ends there.
        dt: f64,
        /// The mean step of the record.
        expected: f64,
    },
    /// Sampling too slow for the frequency.
    #[error("sampling at {fs} Hz is too slow for f0 = {f0} Hz and band {band}: it needs more than {needed} Hz")]
    Undersampled {
        /// Sampling rate, Hz.
        fs: f64,
        /// Natural frequency, Hz.
        f0: f64,
        /// Relative band width.
        band: f64,
        /// The smallest rate accepted, Hz.
        needed: f64,
    },
    /// A parameter is out of range.
    #[error("{name} = {value}: {requirement}")]
    Parameter {
        /// Its name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// The amplitude barely changes: a steady record, not a transient.
    #[error("the amplitude changes by only {change_percent:.1} % over the record (A = {a_start:.5} to {a_end:.5}): it is a steady amplitude, not a decay or grow record; use it as one point of the steady method (Eq. 11)")]
    Steady {
        /// Relative change, %.
        change_percent: f64,
        /// A at the start.
        a_start: f64,
        /// A at the end.
        a_end: f64,
    },
    /// The record does not do what `kind` says.
    #[error("kind = \"{given}\" but the amplitude {how} from A = {a_start:.5} to {a_end:.5}")]
    KindMismatch {
        /// The kind given.
        given: &'static str,
        /// "rises" or "falls".
        how: &'static str,
        /// A at the start.
        a_start: f64,
        /// A at the end.
        a_end: f64,
    },
    /// Two modes (or strong narrow-band noise) inside the pass band make the amplitude beat.
    #[error("the instantaneous frequency fluctuates by {spread_percent:.2} % of f0 (more than {limit_percent} %): a second mode or strong noise inside the pass band {lo:.3} to {hi:.3} Hz makes the amplitude beat; narrow the band (`bandwidth`) or filter the record")]
    Beating {
        /// RMS deviation of the instantaneous frequency, % of f0.
        spread_percent: f64,
        /// The limit, %.
        limit_percent: f64,
        /// Pass band ±2σf, Hz.
        lo: f64,
        /// Upper end, Hz.
        hi: f64,
    },
    /// The record does not oscillate near f0.
    #[error("the record's oscillation at {found:.4} Hz is not near f0 = {f0:.4} Hz; check omega/frequency")]
    WrongFrequency {
        /// Frequency found, Hz.
        found: f64,
        /// f0 given, Hz.
        f0: f64,
    },
    /// Noise hides the signal.
    #[error("the signal stands above the noise (A > {snr}·noise) for only {cycles:.1} cycles; at least {needed} are needed")]
    LowSignal {
        /// Cycles above the noise.
        cycles: f64,
        /// Cycles needed.
        needed: f64,
        /// The signal-to-noise ratio demanded.
        snr: f64,
    },
    /// The still-air record does not cover the record's amplitudes.
    #[error("the still-air damping is known for A = {lo:.5} to {hi:.5} only, which leaves fewer than 3 of the record's amplitudes ({a_lo:.5} to {a_hi:.5})")]
    StillAirRange {
        /// Still-air range.
        lo: f64,
        /// Upper end.
        hi: f64,
        /// The record's range.
        a_lo: f64,
        /// Upper end.
        a_hi: f64,
    },
    /// The still-air record grows: it is not a wind-off decay.
    #[error(
        "the still-air record grows (A = {a_start:.5} to {a_end:.5}); a wind-off record must decay"
    )]
    StillAirGrows {
        /// A at the start.
        a_start: f64,
        /// A at the end.
        a_end: f64,
    },
}

/// Result alias.
pub type Result<T> = std::result::Result<T, IdentifyError>;

/// Most samples accepted in one record.
pub const MAX_SAMPLES: usize = 20_000_000;
/// Fewest cycles in the usable part of a record.
pub const MIN_CYCLES: f64 = 8.0;
/// Largest RMS deviation of the instantaneous frequency, fraction of f0, before the record is
/// refused as beating.
pub const BEAT_LIMIT: f64 = 0.005;
/// Signal-to-noise ratio (A over the band-passed noise) below which samples are not used.
pub const SNR: f64 = 5.0;
/// Correlation length, in σt of the band-pass, of the band-passed noise in the envelope:
/// ∫ρ(τ)dτ = 2√π σt for the Gaussian filter's output, whose autocorrelation is
/// exp(−τ²/(4σt²)). GCV counts that many envelope samples as one observation.
pub const CORR_SIGMAS: f64 = 3.5449077018110318;

/// A uniformly sampled record y(t), validated.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// First time, s.
    pub t0: f64,
    /// Sampling rate, Hz.
    pub fs: f64,
    /// Displacements, m.
    pub y: Vec<f64>,
}

impl Record {
    /// Validates a record: finite values, strictly increasing and uniform time (steps within
    /// 5 % of the mean step), at least 64 samples.
    pub fn new(t: &[f64], y: &[f64]) -> Result<Self> {
        if t.len() != y.len() {
            return Err(IdentifyError::TooShort {
                what: format!("{} times but {} displacements", t.len(), y.len()),
            });
        }
        if t.len() < 64 {
            return Err(IdentifyError::TooShort {
                what: format!("{} samples, at least 64 are needed", t.len()),
            });
        }
        if t.len() > MAX_SAMPLES {
            return Err(IdentifyError::TooShort {
                what: format!(
                    "{} samples is more than the {MAX_SAMPLES} accepted; decimate it",
                    t.len()
                ),
            });
        }
        // One pass: finite, increasing, and steps within 5 % of the mean step (a gap or a
        // jitter shows up as one step far from it).
        let n = t.len();
        let mean = (t[n - 1] - t[0]) / (n - 1) as f64;
        for i in 0..n {
            if !t[i].is_finite() {
                return Err(IdentifyError::NotFinite {
                    sample: i,
                    what: "t",
                });
            }
            if !y[i].is_finite() {
                return Err(IdentifyError::NotFinite {
                    sample: i,
                    what: "y",
                });
            }
            if i > 0 {
                let dt = t[i] - t[i - 1];
                if dt <= 0.0 {
                    return Err(IdentifyError::TimeNotIncreasing {
                        sample: i,
                        t: t[i],
                        previous: t[i - 1],
                    });
                }
                if (dt - mean).abs() > 0.05 * mean {
                    return Err(IdentifyError::UnevenSampling {
                        sample: i,
                        dt,
                        expected: mean,
                    });
                }
            }
        }
        let fs = (t.len() - 1) as f64 / (t[t.len() - 1] - t[0]);
        Ok(Self {
            t0: t[0],
            fs,
            y: y.to_vec(),
        })
    }

    /// Duration, s.
    pub fn duration(&self) -> f64 {
        (self.y.len() - 1) as f64 / self.fs
    }
}

/// The physical set-up of a record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setup {
    /// Mass per unit span m, kg/m.
    pub mass: f64,
    /// Still-air natural circular frequency ω0, rad/s.
    pub omega: f64,
    /// Air density ρ, kg/m³.
    pub density: f64,
    /// Depth D, m (A = y/D).
    pub depth: f64,
}

impl Setup {
    /// 2m/(ρD²): H1* per unit damping ratio (Eq. 11's factor).
    pub fn h1_per_damping(&self) -> f64 {
        2.0 * self.mass / (self.density * self.depth * self.depth)
    }
}

/// Options of the analysis of one record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Relative width σf/f0 of the Gaussian band-pass (default 0.1).
    pub band: f64,
    /// Number of amplitudes at which H1* is reported (default 25).
    pub points: usize,
    /// Bootstrap replicates (0: no bands; default 200).
    pub bootstrap: usize,
    /// Seed of the bootstrap.
    pub seed: u64,
    /// The kind if known; detected otherwise.
    pub kind: Option<Kind>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            band: 0.1,
            points: 25,
            bootstrap: 200,
            seed: 1,
            kind: None,
        }
    }
}

/// The total damping ratio ξ_tot(A) = −(dA/dt)/(ω0 A) of one record on a grid of amplitudes,
/// with bootstrap replicates.
#[derive(Debug, Clone)]
pub struct DampingCurve {
    /// Decay or grow.
    pub kind: Kind,
    /// Amplitudes A = y/D, increasing.
    pub amplitudes: Vec<f64>,
    /// ξ_tot at each amplitude.
    pub xi: Vec<f64>,
    /// Bootstrap replicates of `xi` (NaN where a replicate does not reach an amplitude).
    pub replicates: Vec<Vec<f64>>,
    /// The amplitude the record settles at, when it reaches a steady state.
    pub steady_amplitude: Option<f64>,
    /// Why not, when it does not (a warning for a wind-on record; a wind-off decay is
    /// expected to end so).
    pub unsettled: Option<String>,
    /// Median instantaneous frequency, Hz.
    pub frequency: f64,
    /// RMS relative difference between the per-cycle peaks and the analytic amplitude.
    pub peak_mismatch: f64,
    /// Band-passed noise over the largest amplitude of the record.
    pub noise_ratio: f64,
    /// Things the user should know.
    pub warnings: Vec<String>,
}

impl DampingCurve {
    /// ξ at amplitude `a` (linear interpolation) from `values` on this curve's grid; NaN
    /// outside the grid.
    fn interp(&self, values: &[f64], a: f64) -> f64 {
        interp(&self.amplitudes, values, a)
    }

    /// ξ_tot at `a`, NaN outside the record's amplitudes.
    pub fn at(&self, a: f64) -> f64 {
        self.interp(&self.xi, a)
    }
}

/// Linear interpolation of (x, v) at `a`, NaN outside [x0, xn].
pub fn interp(x: &[f64], v: &[f64], a: f64) -> f64 {
    let n = x.len();
    if n == 0 || a < x[0] || a > x[n - 1] || !a.is_finite() {
        return f64::NAN;
    }
    if n == 1 {
        return v[0];
    }
    let k = x.partition_point(|&p| p <= a).clamp(1, n - 1);
    let (x0, x1) = (x[k - 1], x[k]);
    let s = if x1 > x0 { (a - x0) / (x1 - x0) } else { 0.0 };
    v[k - 1] + s * (v[k] - v[k - 1])
}

/// Mean of the values `rate` where the curve `amp(t)` crosses level `a`, interpolated between
/// samples; NaN when it never does.
fn at_crossings(amp: &[f64], rate: &[f64], a: f64) -> f64 {
    let (mut sum, mut count) = (0.0, 0usize);
    for j in 1..amp.len() {
        let (p, q) = (amp[j - 1], amp[j]);
        if (p - a) * (q - a) <= 0.0 && p != q {
            let s = (a - p) / (q - p);
            sum += rate[j - 1] + s * (rate[j] - rate[j - 1]);
            count += 1;
        } else if p == a && q == a {
            sum += rate[j];
            count += 1;
        }
    }
    if count == 0 {
        f64::NAN
    } else {
        sum / count as f64
    }
}

/// The total damping ξ_tot(A) of one record (the transient method's core, used for wind-on
/// and still-air records alike).
pub fn damping_curve(
    processor: &mut SignalProcessor,
    record: &Record,
    setup: &Setup,
    options: &Options,
) -> Result<DampingCurve> {
    let f0 = setup.omega / (2.0 * PI);
    let band = options.band;
    if !(band.is_finite() && (0.005..=0.3).contains(&band)) {
        return Err(IdentifyError::Parameter {
            name: "bandwidth",
            value: band,
            requirement: "must be between 0.005 and 0.3 (σf/f0 of the Gaussian band-pass)",
        });
    }
    if !(2..=10_000).contains(&options.points) {
        return Err(IdentifyError::Parameter {
            name: "points",
            value: options.points as f64,
            requirement: "must be from 2 to 10000",
        });
    }
    let needed = 2.0 * f0 * (1.0 + 8.0 * band);
    if record.fs <= needed {
        return Err(IdentifyError::Undersampled {
            fs: record.fs,
            f0,
            band,
            needed,
        });
    }
    let env = processor.analyse(&record.y, record.fs, f0, band);
    if (env.centre - f0).abs() > 2.0 * env.sigma_f {
        return Err(IdentifyError::WrongFrequency {
            found: env.centre,
            f0,
        });
    }
    let duration = record.duration();
    let cycles = |span: f64| span * f0;
    let (w0, w1) = (env.trim, duration - env.trim);
    if cycles(w1 - w0) < MIN_CYCLES {
        return Err(IdentifyError::TooShort {
            what: format!(
                "{:.1} cycles of f0 = {f0:.4} Hz, of which {:.1} at each end are lost to the band-pass filter (bandwidth {band}); at least {MIN_CYCLES} must remain",
                cycles(duration),
                cycles(env.trim)
            ),
        });
    }
    let window: Vec<usize> = (0..env.t.len())
        .filter(|&j| env.t[j] >= w0 && env.t[j] <= w1)
        .collect();
    let amax = window.iter().map(|&j| env.amplitude[j]).fold(0.0, f64::max);
    // Usable samples: the longest run above the noise.
    let floor = SNR * env.noise;
    let (mut best, mut cur) = ((0usize, 0usize), None::<usize>);
    for (k, &j) in window.iter().enumerate() {
        if env.amplitude[j] > floor && env.amplitude[j] > 0.0 {
            let s = *cur.get_or_insert(k);
            if k + 1 - s > best.1 - best.0 {
                best = (s, k + 1);
            }
        } else {
            cur = None;
        }
    }
    let run: Vec<usize> = window[best.0..best.1].to_vec();
    let step = env.t[1] - env.t[0];
    let run_cycles = cycles(run.len() as f64 * step);
    if run_cycles < MIN_CYCLES {
        return Err(IdentifyError::LowSignal {
            cycles: run_cycles,
            needed: MIN_CYCLES,
            snr: SNR,
        });
    }
    let mut warnings = Vec::new();
    // Beating: RMS deviation of the instantaneous frequency, weighted by A² (noise makes the
    // phase of small amplitudes wander; a second mode makes it swing at every amplitude).
    let mut fr: Vec<f64> = run.iter().map(|&j| env.frequency[j]).collect();
    let fmed = bootstrap::quantile(&mut fr, 0.5);
    let (mut sw, mut sd) = (0.0, 0.0);
    for &j in &run {
        let w = env.amplitude[j].powi(2);
        sw += w;
        sd += w * (env.frequency[j] - fmed).powi(2);
    }
    let spread = (sd / sw).sqrt() / f0;
    if spread > BEAT_LIMIT {
        return Err(IdentifyError::Beating {
            spread_percent: 100.0 * spread,
            limit_percent: 100.0 * BEAT_LIMIT,
            lo: env.centre - 2.0 * env.sigma_f,
            hi: env.centre + 2.0 * env.sigma_f,
        });
    }
    if (fmed - f0).abs() > 0.03 * f0 {
        warnings.push(format!(
            "the record oscillates at {fmed:.4} Hz, {:.1} % from f0 = {f0:.4} Hz",
            100.0 * (fmed - f0) / f0
        ));
    }
    // Smooth fit of ln A(t), weights A² (the variance of ln A is σ²/A²).
    let tt: Vec<f64> = run.iter().map(|&j| env.t[j]).collect();
    let ly: Vec<f64> = run.iter().map(|&j| env.amplitude[j].ln()).collect();
    let wv: Vec<f64> = run
        .iter()
        .map(|&j| (env.amplitude[j] / amax).powi(2))
        .collect();
    let sigma_t = 1.0 / (2.0 * PI * env.sigma_f);
    let corr = CORR_SIGMAS * sigma_t / step;
    let intervals = ((run_cycles / 1.5).round() as usize).clamp(6, 80);
    let fit =
        PSplineFit::fit(&tt, &ly, &wv, intervals, corr).ok_or_else(|| IdentifyError::TooShort {
            what: format!("{} envelope samples cannot be smoothed", tt.len()),
        })?;
    let lnamp: Vec<f64> = tt.iter().map(|&x| fit.spline.value(x)).collect();
    let amp: Vec<f64> = lnamp.iter().map(|v| v.exp() / setup.depth).collect();
    let rate: Vec<f64> = tt
        .iter()
        .map(|&x| -fit.spline.slope(x) / setup.omega)
        .collect();
    let (a_start, a_end) = (amp[0], amp[amp.len() - 1]);
    let change = a_end / a_start - 1.0;
    let detected = if change.abs() < 0.05 {
        return Err(IdentifyError::Steady {
            change_percent: 100.0 * change.abs(),
            a_start,
            a_end,
        });
    } else if change < 0.0 {
        Kind::Decay
    } else {
        Kind::Grow
    };
    if let Some(k) = options.kind {
        if k != detected {
            return Err(IdentifyError::KindMismatch {
                given: k.name(),
                how: if change < 0.0 { "falls" } else { "rises" },
                a_start,
                a_end,
            });
        }
    }
    let lo = amp.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = amp.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let m = options.points;
    let grid: Vec<f64> = (0..m)
        .map(|k| lo + (hi - lo) * (k as f64 / (m - 1) as f64).clamp(1e-9, 1.0 - 1e-9))
        .collect();
    let xi: Vec<f64> = grid.iter().map(|&a| at_crossings(&amp, &rate, a)).collect();
    // Steady state reached: the rate near the end small against its largest value.
    let tail = (rate.len() / 20).max(1);
    let end_rate = rate[rate.len() - tail..]
        .iter()
        .map(|r| r.abs())
        .sum::<f64>()
        / tail as f64;
    let max_rate = rate.iter().map(|r| r.abs()).fold(0.0, f64::max);
    let steady_amplitude = (end_rate < 0.1 * max_rate).then_some(a_end);
    let unsettled = steady_amplitude.is_none().then(|| {
        format!(
            "the record ends before reaching a steady state (ξ_tot still {:.2e} at its end, {:.0} % of its largest value): H1* is known up to A = {:.5} only and the steady amplitude of this Sc is not seen",
            rate[rate.len() - 1],
            100.0 * end_rate / max_rate,
            a_end
        )
    });
    // Cross-check against the per-cycle peaks of the band-passed signal.
    let (mut s2, mut np) = (0.0, 0usize);
    for &(tp, pk) in &env.peaks {
        if tp < tt[0] || tp > tt[tt.len() - 1] {
            continue;
        }
        let z = interp(&env.t, &env.amplitude, tp);
        if z > 0.0 {
            s2 += (pk / z - 1.0).powi(2);
            np += 1;
        }
    }
    let peak_mismatch = if np > 0 {
        (s2 / np as f64).sqrt()
    } else {
        f64::NAN
    };
    if peak_mismatch > 0.02 {
        warnings.push(format!(
            "the per-cycle peaks differ from the analytic-signal amplitude by {:.1} % RMS: the record is noisy or not narrow-band",
            100.0 * peak_mismatch
        ));
    }
    // Bootstrap: replicates of the envelope noise added to the fit, refitted with λ chosen
    // afresh. The noise is simulated rather than resampled from the residuals by blocks: the
    // smoother absorbs the residuals' low-frequency part, which is what makes the slope
    // wander, so block-resampled residuals gave bands that covered the truth at only ~65 %
    // of the amplitudes. The simulated noise has the band-pass output's known correlation
    // (white noise through the Gaussian, autocorrelation exp(−τ²/4σt²)) and the level at
    // which its residuals about the smoother match the record's residuals.
    let mut replicates = Vec::with_capacity(options.bootstrap);
    if options.bootstrap > 0 {
        let sw: Vec<f64> = wv.iter().map(|w| w.sqrt()).collect();
        let e2: f64 = fit
            .residuals
            .iter()
            .zip(&sw)
            .map(|(r, s)| (r * s).powi(2))
            .sum();
        let mut rng = SplitMix64(options.seed ^ 0x005E_ED0F_B007);
        let mut noise = bootstrap::CorrelatedNoise::new(sigma_t / step);
        let n = tt.len();
        let mut draw = vec![0.0; n];
        let mut yb = vec![0.0; n];
        // Level: residual power of unit noise through the smoother, over a few pilot draws.
        let mut pilot = 0.0;
        let pilots = 6;
        for _ in 0..pilots {
            noise.fill(&mut rng, &mut draw);
            for i in 0..n {
                yb[i] = draw[i] / sw[i];
            }
            let s = fit.refit_fixed(&yb);
            pilot += tt
                .iter()
                .enumerate()
                .map(|(i, &x)| ((yb[i] - s.value(x)) * sw[i]).powi(2))
                .sum::<f64>();
        }
        let level = (e2 / (pilot / pilots as f64)).sqrt();
        let mut ab = vec![0.0; n];
        let mut rb = vec![0.0; n];
        for _ in 0..options.bootstrap {
            noise.fill(&mut rng, &mut draw);
            for i in 0..n {
                yb[i] = lnamp[i] + level * draw[i] / sw[i];
            }
            let s = fit.refit(&yb);
            for (i, &x) in tt.iter().enumerate() {
                ab[i] = s.value(x).exp() / setup.depth;
                rb[i] = -s.slope(x) / setup.omega;
            }
            replicates.push(grid.iter().map(|&a| at_crossings(&ab, &rb, a)).collect());
        }
    }
    Ok(DampingCurve {
        kind: detected,
        amplitudes: grid,
        xi,
        replicates,
        steady_amplitude,
        unsettled,
        frequency: fmed,
        peak_mismatch,
        noise_ratio: env.noise / (amax.max(f64::MIN_POSITIVE)),
        warnings,
    })
}

/// The still-air damping ξ0(A): a constant, or a curve identified from a wind-off decay.
#[derive(Debug, Clone)]
pub enum StillAir {
    /// The same ξ0 at every amplitude.
    Constant(f64),
    /// ξ0(A) = ξ_tot(A) of a wind-off decay record.
    Measured(DampingCurve),
}

impl StillAir {
    /// ξ0 at `a` (replicate `b` of a measured curve when `b` is given); NaN outside a measured
    /// curve's amplitudes.
    pub fn at(&self, a: f64, b: Option<usize>) -> f64 {
        match self {
            StillAir::Constant(x) => *x,
            StillAir::Measured(c) => match b {
                Some(b) if !c.replicates.is_empty() => {
                    c.interp(&c.replicates[b % c.replicates.len()], a)
                }
                _ => c.at(a),
            },
        }
    }
}

/// H1*(A) at one Ur on a grid of amplitudes, with bootstrap replicates, and where it came
/// from.
#[derive(Debug, Clone)]
pub struct H1Curve {
    /// Amplitudes A = y/D, strictly increasing.
    pub amplitudes: Vec<f64>,
    /// H1* at each.
    pub h1: Vec<f64>,
    /// Bootstrap replicates of `h1` (NaN where a replicate has no value).
    pub replicates: Vec<Vec<f64>>,
    /// Methods that went into it: "decay", "grow", "steady".
    pub methods: Vec<&'static str>,
    /// The amplitude a transient record settled at, if any.
    pub steady_amplitudes: Vec<f64>,
    /// Things the user should know.
    pub warnings: Vec<String>,
}

impl H1Curve {
    /// The pointwise 90 % band, when there are replicates: centred on the bias-corrected
    /// estimate 2ĥ − median(ĥ*) (the replicates' shift from the estimate shows the smoothing
    /// bias), with the replicates' 5–95 % spread times [`bootstrap::WIDEN`].
    pub fn band(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        (!self.replicates.is_empty())
            .then(|| bootstrap::corrected_band(&self.h1, &self.replicates, bootstrap::LEVEL))
    }

    /// "decay", "grow+decay", "decay+steady", …
    pub fn source(&self) -> String {
        self.methods.join("+")
    }

    /// The PCHIP curve of Ur `ur` through the points.
    pub fn curve(&self, ur: f64) -> crate::Result<Curve> {
        Curve::new(ur, self.amplitudes.clone(), self.h1.clone())
    }

    /// The PCHIP curve through replicate `b` (its finite values), if it has two or more.
    pub fn replicate_curve(&self, ur: f64, b: usize) -> Option<Curve> {
        let r = self.replicates.get(b)?;
        let (a, h): (Vec<f64>, Vec<f64>) = self
            .amplitudes
            .iter()
            .zip(r)
            .filter(|(_, v)| v.is_finite())
            .map(|(&a, &v)| (a, v))
            .unzip();
        Curve::new(ur, a, h).ok()
    }
}

/// The H1* curve of one wind-on record (transient method, Sec. 4):
/// H1*(A) = 2m[ξ0(A) − ξ_tot(A)]/(ρD²). Amplitudes outside a measured still-air curve are
/// dropped, with a warning.
///
/// A decay-to-resonance record made from a known H1*(A) (Eq. 8 integrated in time) gives
/// that H1* back:
///
/// ```
/// use vivpeak::aero::{AeroDamping, Envelope, Term};
/// use vivpeak::identify::{identify, synthetic::Eq8, Options, Record, Setup, StillAir};
/// use vivpeak::identify::signal::SignalProcessor;
///
/// let truth = Envelope::new(-4.0, vec![Term { p: 30.0, c: 0.015 }, Term { p: 10.0, c: 0.05 }])
///     .unwrap();
/// let (mass, omega, density, depth, xi0) = (7.3, 49.5, 1.22, 0.075, 0.005);
/// let eq8 = Eq8 { mass, omega, damping: xi0, density, depth };
/// let (t, y) = eq8.simulate(|a| truth.h1(a), None, 0.045, 25.0, 100.0); // from A = 0.045
/// let setup = Setup { mass, omega, density, depth };
/// let options = Options { bootstrap: 0, ..Options::default() };
/// let h = identify(
///     &mut SignalProcessor::new(),
///     &Record::new(&t, &y)?,
///     &setup,
///     &StillAir::Constant(xi0),
///     &options,
/// )?;
/// for (a, h1) in h.amplitudes.iter().zip(&h.h1) {
///     assert!((h1 - truth.h1(*a)).abs() < 0.03 * truth.h1(*a).abs() + 0.1, "A = {a}");
/// }
/// # Ok::<(), vivpeak::identify::IdentifyError>(())
/// ```
pub fn identify(
    processor: &mut SignalProcessor,
    record: &Record,
    setup: &Setup,
    still_air: &StillAir,
    options: &Options,
) -> Result<H1Curve> {
    let d = damping_curve(processor, record, setup, options)?;
    let k = setup.h1_per_damping();
    let mut warnings = d.warnings.clone();
    warnings.extend(d.unsettled.clone());
    let keep: Vec<usize> = (0..d.amplitudes.len())
        .filter(|&i| still_air.at(d.amplitudes[i], None).is_finite())
        .collect();
    if let StillAir::Measured(c) = still_air {
        if keep.len() < 3 {
            return Err(IdentifyError::StillAirRange {
                lo: c.amplitudes[0],
                hi: c.amplitudes[c.amplitudes.len() - 1],
                a_lo: d.amplitudes[0],
                a_hi: d.amplitudes[d.amplitudes.len() - 1],
            });
        }
        if keep.len() < d.amplitudes.len() {
            warnings.push(format!(
                "the still-air damping is known for A = {:.5} to {:.5} only: {} of {} amplitudes of the record are dropped",
                c.amplitudes[0],
                c.amplitudes[c.amplitudes.len() - 1],
                d.amplitudes.len() - keep.len(),
                d.amplitudes.len()
            ));
        }
    }
    let amplitudes: Vec<f64> = keep.iter().map(|&i| d.amplitudes[i]).collect();
    let h1 = keep
        .iter()
        .map(|&i| k * (still_air.at(d.amplitudes[i], None) - d.xi[i]))
        .collect();
    let replicates = d
        .replicates
        .iter()
        .enumerate()
        .map(|(b, r)| {
            keep.iter()
                .map(|&i| k * (still_air.at(d.amplitudes[i], Some(b)) - r[i]))
                .collect()
        })
        .collect();
    Ok(H1Curve {
        amplitudes,
        h1,
        replicates,
        methods: vec![d.kind.name()],
        steady_amplitudes: d.steady_amplitude.into_iter().collect(),
        warnings,
    })
}

/// Merges the H1* curves of several records of one Ur (decay and grow records, say) into
/// one: on the union of their grids, the inverse-variance weighted mean of the curves that
/// cover each amplitude (equal weights without replicates); replicates are merged alike.
pub fn merge(curves: &[H1Curve]) -> H1Curve {
    if curves.len() == 1 {
        return curves[0].clone();
    }
    let mut grid: Vec<f64> = curves
        .iter()
        .flat_map(|c| c.amplitudes.iter().copied())
        .collect();
    grid.sort_by(f64::total_cmp);
    let span = grid[grid.len() - 1] - grid[0];
    grid.dedup_by(|x, y| (*x - *y).abs() <= 1e-9 * span.max(f64::MIN_POSITIVE));
    let nrep = curves.iter().map(|c| c.replicates.len()).min().unwrap_or(0);
    // Weight of curve c at amplitude a: 1/variance of its replicates there (interpolated).
    let weights: Vec<Vec<f64>> = curves
        .iter()
        .map(|c| {
            let var: Vec<f64> = (0..c.amplitudes.len())
                .map(|k| bootstrap::variance_at(&c.replicates, k).unwrap_or(f64::NAN))
                .collect();
            grid.iter()
                .map(|&a| {
                    let v = interp(&c.amplitudes, &var, a);
                    if nrep > 0 && v.is_finite() && v > 0.0 {
                        1.0 / v
                    } else {
                        1.0
                    }
                })
                .collect()
        })
        .collect();
    let mix = |values: &dyn Fn(&H1Curve) -> &[f64]| -> Vec<f64> {
        grid.iter()
            .enumerate()
            .map(|(k, &a)| {
                let (mut s, mut w) = (0.0, 0.0);
                for (c, wc) in curves.iter().zip(&weights) {
                    let v = interp(&c.amplitudes, values(c), a);
                    if v.is_finite() {
                        s += wc[k] * v;
                        w += wc[k];
                    }
                }
                if w > 0.0 {
                    s / w
                } else {
                    f64::NAN
                }
            })
            .collect()
    };
    let h1 = mix(&|c| &c.h1);
    let replicates = (0..nrep).map(|b| mix(&|c| &c.replicates[b])).collect();
    let mut methods: Vec<&'static str> = curves.iter().flat_map(|c| c.methods.clone()).collect();
    methods.sort();
    methods.dedup();
    H1Curve {
        amplitudes: grid,
        h1,
        replicates,
        methods,
        steady_amplitudes: curves
            .iter()
            .flat_map(|c| c.steady_amplitudes.clone())
            .collect(),
        warnings: curves.iter().flat_map(|c| c.warnings.clone()).collect(),
    }
}

/// The offset δ(A) that makes a transient curve pass through steady points (A_j, h_j):
/// linear between the steady amplitudes inside the curve's range, constant beyond them (an
/// error in ξ0 shifts the transient H1* by a constant, which this removes). `None` when no
/// steady point falls in the range.
fn offset(curve_a: &[f64], curve_h: &[f64], steady: &[(f64, f64)]) -> Option<(Vec<f64>, Vec<f64>)> {
    let mut pts: Vec<(f64, f64)> = steady
        .iter()
        .filter_map(|&(a, h)| {
            let t = interp(curve_a, curve_h, a);
            t.is_finite().then_some((a, h - t))
        })
        .collect();
    if pts.is_empty() {
        return None;
    }
    pts.sort_by(|x, y| x.0.total_cmp(&y.0));
    pts.dedup_by(|x, y| {
        if x.0 == y.0 {
            y.1 = 0.5 * (x.1 + y.1);
            true
        } else {
            false
        }
    });
    Some(pts.into_iter().unzip())
}

fn apply_offset(a: f64, off: &(Vec<f64>, Vec<f64>)) -> f64 {
    let (x, v) = off;
    if a <= x[0] {
        v[0]
    } else if a >= x[x.len() - 1] {
        v[v.len() - 1]
    } else {
        interp(x, v, a)
    }
}

/// Joins a transient curve with steady points (A_j, H1*_j = Sc_j·B/(2πD), Eq. 11) of the same
/// Ur, as the paper recommends (Sec. 4): the steady points, which the paper finds the more
/// reliable, fix the level (the transient curve is shifted through them by [`offset`]), and
/// the record gives the shape between and beyond them; steady points outside the record's
/// range are added as they are. Replicate b shifts transient replicate b through a point
/// resample of the steady points (`bootstrap` resamples when the transient has none).
pub fn combine_with_steady(
    transient: &H1Curve,
    steady: &[(f64, f64)],
    bootstrap_count: usize,
    seed: u64,
) -> H1Curve {
    let mut out = transient.clone();
    if steady.is_empty() {
        return out;
    }
    let (ta, th) = (&transient.amplitudes, &transient.h1);
    let (lo, hi) = (ta[0], ta[ta.len() - 1]);
    let mut grid: Vec<f64> = ta.clone();
    grid.extend(steady.iter().map(|p| p.0).filter(|&a| a < lo || a > hi));
    grid.extend(steady.iter().map(|p| p.0).filter(|&a| a >= lo && a <= hi));
    grid.sort_by(f64::total_cmp);
    grid.dedup_by(|x, y| (*x - *y).abs() <= 1e-12 * hi);
    // Steady-only values outside the record's range: PCHIP through the steady points.
    let steady_curve = |pts: &[(f64, f64)]| -> Option<Curve> {
        let mut p = pts.to_vec();
        p.sort_by(|x, y| x.0.total_cmp(&y.0));
        p.dedup_by(|x, y| x.0 == y.0);
        let (a, h): (Vec<f64>, Vec<f64>) = p.into_iter().unzip();
        Curve::new(1.0, a, h).ok()
    };
    let build = |a_t: &[f64], h_t: &[f64], pts: &[(f64, f64)]| -> Vec<f64> {
        let off = offset(a_t, h_t, pts);
        let sc = steady_curve(pts);
        grid.iter()
            .map(|&a| {
                let t = interp(a_t, h_t, a);
                if t.is_finite() {
                    off.as_ref().map_or(t, |o| t + apply_offset(a, o))
                } else if let Some(&(_, h)) = pts.iter().find(|p| p.0 == a) {
                    h
                } else {
                    sc.as_ref()
                        .map(|c| c.h1(a))
                        .filter(|v| v.is_finite())
                        .unwrap_or(f64::NAN)
                }
            })
            .collect()
    };
    out.h1 = build(ta, th, steady);
    let nrep = if transient.replicates.is_empty() {
        bootstrap_count
    } else {
        transient.replicates.len()
    };
    let mut rng = SplitMix64(seed ^ 0x0057_EAD1);
    out.replicates = (0..nrep)
        .map(|b| {
            let idx = bootstrap::resample_indices(steady.len(), &mut rng);
            let pts: Vec<(f64, f64)> = idx.iter().map(|&i| steady[i]).collect();
            match transient.replicates.get(b) {
                Some(r) => build(ta, r, &pts),
                None => build(ta, th, &pts),
            }
        })
        .collect();
    out.amplitudes = grid;
    out.methods.push("steady");
    let worst = steady
        .iter()
        .filter_map(|&(a, h)| {
            let t = interp(ta, th, a);
            t.is_finite().then(|| ((t - h) / h.abs().max(1e-12), a))
        })
        .max_by(|x, y| x.0.abs().total_cmp(&y.0.abs()));
    if let Some((rel, a)) = worst {
        if rel.abs() > 0.1 {
            out.warnings.push(format!(
                "the transient H1* differs from the steady point at A = {a:.5} by {:.0} %: check ξ0 and the records",
                100.0 * rel
            ));
        }
    }
    out
}

/// The H1* curve of steady points alone (Eq. 11), with point-resampling replicates evaluated
/// at the points' amplitudes.
pub fn steady_curve(steady: &[(f64, f64)], bootstrap_count: usize, seed: u64) -> H1Curve {
    let mut p = steady.to_vec();
    p.sort_by(|x, y| x.0.total_cmp(&y.0));
    let (a, h): (Vec<f64>, Vec<f64>) = p.iter().copied().unzip();
    let mut rng = SplitMix64(seed ^ 0x0057_EAD2);
    let replicates = (0..bootstrap_count)
        .map(|_| {
            let idx = bootstrap::resample_indices(p.len(), &mut rng);
            let mut q: Vec<(f64, f64)> = idx.iter().map(|&i| p[i]).collect();
            q.sort_by(|x, y| x.0.total_cmp(&y.0));
            q.dedup_by(|x, y| x.0 == y.0);
            let (qa, qh): (Vec<f64>, Vec<f64>) = q.into_iter().unzip();
            match Curve::new(1.0, qa, qh) {
                Ok(c) => a
                    .iter()
                    .map(|&x| {
                        let v = c.h1(x);
                        if v.is_finite() {
                            v
                        } else {
                            f64::NAN
                        }
                    })
                    .collect(),
                Err(_) => vec![f64::NAN; a.len()],
            }
        })
        .collect();
    H1Curve {
        amplitudes: a,
        h1: h,
        replicates,
        methods: vec!["steady"],
        steady_amplitudes: Vec::new(),
        warnings: Vec::new(),
    }
}

#[cfg(test)]
mod tests;
