//! The transient method's core: the total damping ξ_tot(A) = −(dA/dt)/(ω0 A) of one record
//! (Sec. 4), from its analytic-signal amplitude and a smooth fit of ln A(t).

use super::bootstrap;
use super::error::{IdentifyError, Result};
use super::record::{Kind, Options, Record, Setup};
use super::settle;
use super::signal::SignalProcessor;
use super::smooth::PSplineFit;
use std::f64::consts::PI;

/// Fewest cycles in the usable part of a record.
const MIN_CYCLES: f64 = 8.0;
/// Largest RMS deviation of the instantaneous frequency, fraction of f0, before the record is
/// refused as beating.
const BEAT_LIMIT: f64 = 0.005;
/// Signal-to-noise ratio (A over the band-passed noise) below which samples are not used.
const SNR: f64 = 5.0;
/// Correlation length, in σt of the band-pass, of the band-passed noise in the envelope:
/// ∫ρ(τ)dτ = 2√π σt for the Gaussian filter's output, whose autocorrelation is
/// exp(−τ²/(4σt²)). GCV counts that many envelope samples as one observation.
const CORR_SIGMAS: f64 = 3.5449077018110318;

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
    /// Amplitude intervals the record does not determine: its smoothed envelope crosses them
    /// against its direction (noise about a settled amplitude, the smoother's ringing), so
    /// the grid has no points inside them (but the steady point). Increasing.
    pub undetermined: Vec<(f64, f64)>,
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
    pub(super) fn interp(&self, values: &[f64], a: f64) -> f64 {
        interp(&self.amplitudes, values, a)
    }

    /// ξ_tot at `a`, NaN outside the record's amplitudes.
    pub fn at(&self, a: f64) -> f64 {
        self.interp(&self.xi, a)
    }
}

/// The smooth fit of ln A over a run of envelope samples.
struct Smoothed {
    tt: Vec<f64>,
    wv: Vec<f64>,
    fit: PSplineFit,
    lnamp: Vec<f64>,
    amp: Vec<f64>,
    rate: Vec<f64>,
}

/// Warnings for the amplitudes the record does not determine: the cut at its end (with the
/// steady point kept, when the record settled at `steady`) and the gaps before it.
fn undetermined_warnings(
    und: &settle::Undetermined,
    steady: Option<f64>,
    kind: Kind,
) -> Vec<String> {
    let why = "its smoothed envelope turns back there (the amplitude of a record can only move one way), so the rate it gives is the noise's, not the section's";
    let mut out = Vec::new();
    if let Some((a, b)) = und.end {
        let cut = if kind == Kind::Decay { b } else { a };
        match steady {
            // The envelope wandered only beyond the steady point, or within 0.05 % of it
            // (less than the noise of the settled amplitude itself with 1 % noise): nothing
            // of the curve worth saying is cut.
            Some(s) if (cut - s).abs() <= 5e-4 * s => {}
            Some(s) => out.push(format!(
                "H1* is not identified between the settled amplitude A = {s:.5} and A = {cut:.5} ({:.2} % from it): {why}; the curve is cut at A = {cut:.5} and keeps the settled amplitude as its steady point (ξ_tot = 0 there: H1* = 2mξ0/(ρD²), Eq. 11)",
                100.0 * (cut - s).abs() / s
            )),
            None => out.push(format!(
                "H1* is not identified between A = {a:.5} and {b:.5}, where the record ends: {why}; the curve is cut at A = {cut:.5}"
            )),
        }
    }
    // Gaps narrower than 0.1 % of their amplitude lose nothing a grid of the curve would
    // show: they leave no point there, unsaid.
    let gaps: Vec<&(f64, f64)> = und.gaps.iter().filter(|(a, b)| b - a > 1e-3 * b).collect();
    if !gaps.is_empty() {
        let list: Vec<String> = gaps
            .iter()
            .take(3)
            .map(|(a, b)| format!("{a:.5}–{b:.5}"))
            .collect();
        let more = gaps.len().saturating_sub(3);
        out.push(format!(
            "H1* is not identified at A = {}{}: {why}; the curve has no points there",
            list.join(", "),
            if more > 0 {
                format!(" and {more} more intervals")
            } else {
                String::new()
            }
        ));
    }
    out
}

/// Linear interpolation of (x, v) at `a`, NaN outside [x0, xn].
pub(crate) fn interp(x: &[f64], v: &[f64], a: f64) -> f64 {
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
pub(super) fn at_crossings(amp: &[f64], rate: &[f64], a: f64) -> f64 {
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
    record.check_depth(setup.depth)?;
    record.check_clipped(f0)?;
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
    let sigma_t = 1.0 / (2.0 * PI * env.sigma_f);
    let corr = CORR_SIGMAS * sigma_t / step;
    let smooth = |run: &[usize]| -> Result<Smoothed> {
        let tt: Vec<f64> = run.iter().map(|&j| env.t[j]).collect();
        let ly: Vec<f64> = run.iter().map(|&j| env.amplitude[j].ln()).collect();
        let wv: Vec<f64> = run
            .iter()
            .map(|&j| (env.amplitude[j] / amax).powi(2))
            .collect();
        let run_cycles = cycles(run.len() as f64 * step);
        let intervals = ((run_cycles / 1.5).round() as usize).clamp(6, settle::MAX_INTERVALS);
        let fit = PSplineFit::fit(&tt, &ly, &wv, intervals, corr).ok_or_else(|| {
            IdentifyError::TooShort {
                what: format!("{} envelope samples cannot be smoothed", tt.len()),
            }
        })?;
        let lnamp: Vec<f64> = tt.iter().map(|&x| fit.spline.value(x)).collect();
        let amp: Vec<f64> = lnamp.iter().map(|v| v.exp() / setup.depth).collect();
        let rate: Vec<f64> = tt
            .iter()
            .map(|&x| -fit.spline.slope(x) / setup.omega)
            .collect();
        Ok(Smoothed {
            tt,
            wv,
            fit,
            lnamp,
            amp,
            rate,
        })
    };
    let mut sm = smooth(&run)?;
    let (a_start, a_end) = (sm.amp[0], sm.amp[sm.amp.len() - 1]);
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
    // Steady state reached: the rate near the end small against its largest value.
    let (end_rate, max_rate) = {
        let rate = &sm.rate;
        let tail = (rate.len() / 20).max(1);
        let end_rate = rate[rate.len() - tail..]
            .iter()
            .map(|r| r.abs())
            .sum::<f64>()
            / tail as f64;
        (end_rate, rate.iter().map(|r| r.abs()).fold(0.0, f64::max))
    };
    let raw: Vec<f64> = run[..sm.amp.len()]
        .iter()
        .map(|&j| env.amplitude[j] / setup.depth)
        .collect();
    let (settling, tail_change) = settle::settling(
        &settle::Smoothed {
            t: &sm.tt,
            raw: &raw,
            amp: &sm.amp,
            rate: &sm.rate,
            omega: setup.omega,
            corr,
        },
        detected,
        end_rate < 0.1 * max_rate,
    );
    if let Some(s) = settling {
        // Smooth the approach and a margin of the settled part only: the knots then go
        // where the amplitude changes (see `settle`).
        let margin = (20.0 / (f0 * step)).ceil() as usize;
        if let Some(keep) = s.keep(sm.amp.len(), margin) {
            sm = smooth(&run[..keep])?;
        }
    }
    let Smoothed {
        tt,
        wv,
        fit,
        lnamp,
        amp,
        rate,
    } = sm;
    let lo = amp.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = amp.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let und = settle::undetermined(&amp, detected, settling.as_ref());
    let undetermined = und.all();
    let steady_amplitude = settling.map(|s| s.amplitude);
    let (grid, steady_at) = settle::grid(
        lo,
        hi,
        &undetermined,
        steady_amplitude,
        detected,
        options.points,
    );
    let xi: Vec<f64> = grid
        .iter()
        .enumerate()
        .map(|(k, &a)| {
            if Some(k) == steady_at {
                0.0
            } else {
                at_crossings(&amp, &rate, a)
            }
        })
        .collect();
    warnings.extend(undetermined_warnings(&und, steady_amplitude, detected));
    let a_end = amp[amp.len() - 1];
    let unsettled = settling.is_none().then(|| {
        format!(
            "the record ends before reaching a steady state (ξ_tot still {:.2e} at its end, {:.0} % of its largest value; its amplitude still {} by {:.2} % over its last tenth): H1* is known up to A = {:.5} only and the steady amplitude of this Sc is not seen",
            rate[rate.len() - 1],
            100.0 * end_rate / max_rate,
            if tail_change < 0.0 { "falls" } else { "rises" },
            100.0 * tail_change.abs(),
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
    // afresh (see `bootstrap::record_replicates`).
    let replicates = bootstrap::record_replicates(
        &bootstrap::RecordFit {
            fit: &fit,
            lnamp: &lnamp,
            weights: &wv,
            grid: &grid,
            xi: &xi,
            depth: setup.depth,
            omega: setup.omega,
            correlation: sigma_t / step,
            steady: steady_at.zip(settling.map(|s| s.error)),
        },
        options.bootstrap,
        options.seed,
    );
    Ok(DampingCurve {
        kind: detected,
        amplitudes: grid,
        xi,
        replicates,
        steady_amplitude,
        unsettled,
        undetermined,
        frequency: fmed,
        peak_mismatch,
        noise_ratio: env.noise / (amax.max(f64::MIN_POSITIVE)),
        warnings,
    })
}
