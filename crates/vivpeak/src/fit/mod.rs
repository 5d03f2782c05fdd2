//! Points on the upper envelope of H1* from test data, and the fit of Eq. 12 (and of the
//! van der Pol polynomial) to them.
//!
//! Each steady amplitude A measured at Scruton number Sc gives one point
//! H1*(A) = Sc·B/(2πD) (Eq. 11) of its own curve, a lower bound of H1*max; a peak amplitude
//! over all Ur (the largest steady amplitude at one Sc) is a point on H1*max itself
//! ([`PointKind`]).
//!
//! The fit of Eq. 12 uses variable projection: for fixed decay scales c_i the P's are linear
//! and are solved exactly by least squares under the fit's rules as linear inequality
//! constraints (`lsi`: Lawson–Hanson, an exact active set), so the search runs over the n
//! scales alone, on a log-spaced grid (every start is tried, so the answer does not depend on
//! luck) followed by a Levenberg–Marquardt polish. With at most four nonlinear parameters a
//! hand-written LM is shorter and faster than wrapping a general crate. The number of terms
//! is chosen by the amplitude error ([`amplitude_criterion`]).

mod least_squares;
mod lsi;
mod one_sided;
mod points;
mod rules;
mod uncertainty;
mod van_der_pol;

#[cfg(test)]
mod marra;
#[cfg(test)]
mod tests;

pub use points::{
    boundary_points, not_falling, peak_points, steady_family, steady_points, EnvelopePoint,
    NotFalling, PointKind, Source, MAX_DATA_AMPLITUDE, MAX_NOT_FALLING,
};
pub use uncertainty::Uncertainty;
pub use van_der_pol::{fit_van_der_pol, VanDerPolFit};

use crate::aero::{AeroDamping, Envelope, UpperEnvelope};
use crate::error::{Error, Result};
use crate::response::SteadySolver;
use least_squares::{best_scales, envelope_from};
use one_sided::{floor_points, largest_deficit};
use points::check_points;
use rules::Rules;
use uncertainty::uncertainty;

/// How many exponential terms of Eq. 12 to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Terms {
    /// Exactly this many (1 to [`MAX_TERMS`]), or fewer with a note when no fit of that many
    /// keeps the rules ([`EnvelopeFit::terms_note`]).
    Fixed(usize),
    /// The number (1 to [`MAX_TERMS`]) whose fit predicts the data's amplitudes best: the
    /// smallest corrected Akaike criterion of the relative amplitude errors
    /// ([`amplitude_criterion`]), among those the data can support.
    Auto,
}

impl Terms {
    /// The number asked for (`None` for [`Terms::Auto`]): JSON `envelope.terms_asked`.
    pub fn asked(self) -> Option<usize> {
        match self {
            Terms::Fixed(n) => Some(n),
            Terms::Auto => None,
        }
    }
}

/// Most exponential terms of Eq. 12 fitted.
pub const MAX_TERMS: usize = 4;

/// Largest relative amplitude error counted by [`amplitude_criterion`]: a fit that grows
/// without bound at a point's level (or gives no VIV there) misses it by this much.
const MAX_COUNTED_ERROR: f64 = 10.0;

/// Levels at which [`amplitude_criterion`] compares a fit's peaks with the data's.
const CRITERION_LEVELS: usize = 64;

/// The criterion `terms = "auto"` minimises: the corrected Akaike criterion (AICc) of the
/// relative errors e_j = (A_fit − A_data)/A_data of the peaks a fit of `k` parameters
/// predicts at levels spread evenly over the data's H1* ([`level_peaks`]), for `m` envelope
/// points: m ln(mean e²) + 2k + 2k(k + 1)/(m − k − 1) (`None` when m ≤ k + 1). Each e_j is
/// counted up to 10 (1000 %: a fit without a steady state at a level misses it by
/// that much).
///
/// The amplitude, not H1*, because the answers a design depends on are amplitudes: an H1*
/// residual is dominated by the small amplitudes, where H1* is large and steep, and says
/// little of the fit near the data's largest amplitudes. Averaged over levels, not over
/// points, because the answers are asked at Scruton numbers (levels): a plateau of many
/// points spans few levels, where any peak is uncertain (a point's horizontal distance
/// there is its noise divided by a slope near 0), and the steep fall to the data's largest
/// amplitudes spans most of them.
pub fn amplitude_criterion(errors: &[f64], m: usize, k: usize) -> Option<f64> {
    let m = m as f64;
    let k = k as f64;
    if m - k - 1.0 <= 0.0 || errors.is_empty() {
        return None;
    }
    let sum: f64 = errors
        .iter()
        .map(|e| {
            let e = if e.is_finite() {
                e.abs().min(MAX_COUNTED_ERROR)
            } else {
                MAX_COUNTED_ERROR
            };
            e * e
        })
        .sum();
    // An exact fit: the criterion of a relative error of 1e-12 everywhere.
    let mean = (sum / errors.len() as f64).max(1e-24);
    Some(m * mean.ln() + 2.0 * k + 2.0 * k * (k + 1.0) / (m - k - 1.0))
}

/// `n` levels spread evenly over the H1* of the points (A, H), strictly inside their range,
/// each with the data's own peak there: the largest amplitude at which the points, joined
/// by straight lines in amplitude order, are at or above the level.
pub fn level_peaks(a: &[f64], h: &[f64], n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut pts: Vec<(f64, f64)> = a.iter().copied().zip(h.iter().copied()).collect();
    pts.sort_by(|x, y| x.0.total_cmp(&y.0).then(y.1.total_cmp(&x.1)));
    pts.dedup_by(|later, first| later.0 == first.0);
    let hmin = h.iter().copied().fold(f64::INFINITY, f64::min);
    let hmax = h.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if hmax.is_nan() || hmin.is_nan() || hmax <= hmin || pts.len() < 2 {
        return (Vec::new(), Vec::new());
    }
    let levels: Vec<f64> = (0..n)
        .map(|j| hmin + (hmax - hmin) * (j as f64 + 0.5) / n as f64)
        .collect();
    let peaks = levels
        .iter()
        .map(|&l| {
            // From the largest amplitude down, the first segment that reaches the level.
            let last = pts[pts.len() - 1];
            if last.1 >= l {
                return last.0;
            }
            for w in pts.windows(2).rev() {
                let ((x0, y0), (x1, y1)) = (w[0], w[1]);
                if y0 >= l {
                    // y1 < l ≤ y0: the crossing.
                    return x0 + (x1 - x0) * (y0 - l) / (y0 - y1);
                }
            }
            pts[0].0
        })
        .collect();
    (levels, peaks)
}

/// The result of fitting Eq. 12.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeFit {
    /// The fitted envelope, carrying the data's amplitude range.
    pub envelope: Envelope,
    /// RMS residual in H1* at the envelope points.
    pub rms_h1: f64,
    /// RMS error of the amplitudes the fit predicts at the envelope points' damping levels.
    pub rms_amplitude: f64,
    /// Largest relative error of a predicted amplitude (the envelope points, within the
    /// data's amplitude range).
    pub max_relative_amplitude: f64,
    /// The amplitude range [min, max] of the envelope points.
    pub amplitude_range: (f64, f64),
    /// The criterion of every candidate number of terms tried, (n, [`amplitude_criterion`]).
    pub criterion: Vec<(usize, f64)>,
    /// Largest amount by which the fit passes below a data point (envelope points and lower
    /// bounds), with that point's amplitude (A, H1*data − H1*fit); `None` when the fit is on
    /// or above every point.
    pub undershoot: Option<(f64, f64)>,
    /// Amplitude predicted by the fit at each point's level, in the order of the points
    /// given (lower bounds included: their amplitude is a lower bound of the peak there).
    pub predicted: Vec<f64>,
    /// Which fit this is.
    pub fit: Fit,
    /// Standard errors and conditioning of the parameters.
    pub uncertainty: Uncertainty,
    /// The number of terms asked for.
    pub terms_asked: Terms,
    /// Why the number of terms asked for was not met, when it was not.
    pub terms_note: Option<String>,
    /// Where the fit's predicted peak misses the data's own most: (the data's peak amplitude
    /// at that point's level, the signed relative error of the fit's); `None` without an
    /// envelope point.
    pub worst_amplitude: Option<(f64, f64)>,
}

/// Which Eq. 12 fit (the case file's `[aero] fit`, a contract key).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Fit {
    /// Least squares in H1* at the envelope points, under the rules (`Rules`) (the default).
    #[default]
    LeastSquares,
    /// The fit closest to the data that is nowhere below the upper boundary of the curves
    /// nor below any peak or steady point within the data's amplitude range (checked on a
    /// fine grid): the envelope model is then conservative against the DF model.
    OneSided,
}

impl Fit {
    /// The name used in the case file and the JSON.
    pub fn name(self) -> &'static str {
        match self {
            Fit::LeastSquares => "least-squares",
            Fit::OneSided => "one-sided",
        }
    }
}

/// Whether a data point's H1* `data` lies above the fit's `fit` at its amplitude by more
/// than round-off: the fit passes below it ([`EnvelopeFit::undershoot`], and the count a
/// warning states, are this one test).
pub fn is_below(data: f64, fit: f64) -> bool {
    let d = data - fit;
    d > 1e-9 * (1.0 + d.abs())
}

/// Fits Eq. 12 to envelope points by least squares (see [`fit_envelope_with`]).
///
/// The Marra et al. (2015) peaks of a B/D = 4 rectangle, each a point of H1*max (Eq. 11),
/// fitted with two terms; every measured peak comes back within 3 %:
///
/// ```
/// use vivpeak::fit::{fit_envelope, peak_points, Terms};
/// use vivpeak::section::Section;
///
/// let section = Section::new(0.3, 0.075)?; // B, D in m
/// let peaks = [(1.9, 0.06545), (3.3, 0.06079), (6.0, 0.05083), (8.7, 0.04642), (13.0, 0.03862),
///              (21.7, 0.0295), (38.7, 0.01975), (54.4, 0.01415), (78.1, 0.011)]; // (Sc, A)
/// let fit = fit_envelope(&peak_points(&section, &peaks), Terms::Fixed(2))?;
/// assert!(fit.max_relative_amplitude < 0.03);
/// assert_eq!(fit.envelope.terms().len(), 2);
/// # Ok::<(), vivpeak::Error>(())
/// ```
pub fn fit_envelope(points: &[EnvelopePoint], terms: Terms) -> Result<EnvelopeFit> {
    fit_envelope_with(points, terms, Fit::LeastSquares, None)
}

/// Fits Eq. 12 to envelope points: the kind of fit `fit`; for [`Fit::OneSided`], `boundary`
/// is the upper boundary of the family the points came from (if any), which the curve must
/// not pass below anywhere within the data's amplitude range.
pub fn fit_envelope_with(
    points: &[EnvelopePoint],
    terms: Terms,
    fit: Fit,
    boundary: Option<&UpperEnvelope>,
) -> Result<EnvelopeFit> {
    let (a, h) = check_points(points)?;
    let m = a.len();
    let amin = a.iter().copied().fold(f64::INFINITY, f64::min);
    let amax = a.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    // Decay scales much below the data's spacing or far above its range are indistinguishable
    // from a step or from the constant P0.
    let lo = ((amax - amin) / 200.0).max(amax * 1e-4).ln();
    let hi = (20.0 * amax).ln();
    let candidates: Vec<usize> = match terms {
        Terms::Fixed(n) if (1..=MAX_TERMS).contains(&n) => {
            if m < 2 * n + 1 {
                return Err(Error::Fit(format!(
                    "{n} term(s) of Eq. 12 have {} parameters but there are only {m} envelope points",
                    2 * n + 1
                )));
            }
            vec![n]
        }
        Terms::Fixed(n) => {
            return Err(Error::Fit(format!(
                "number of terms {n} must be 1 to {MAX_TERMS}"
            )))
        }
        // Too few points to choose (fewer than 5): one term, if they have its 3 parameters.
        Terms::Auto if (3..5).contains(&m) => vec![1],
        Terms::Auto => (1..=MAX_TERMS).filter(|&n| m >= 2 * n + 3).collect(),
    };
    if candidates.is_empty() {
        return Err(Error::Fit(format!(
            "{m} envelope points are too few for Eq. 12 (one term has 3 parameters)"
        )));
    }
    // Lower bounds of H1*max: a floor of a one-sided fit, never a target of least squares.
    let lower: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.kind == PointKind::LowerBound)
        .map(|p| (p.amplitude, p.h1))
        .collect();
    let floor = match fit {
        Fit::LeastSquares => Vec::new(),
        Fit::OneSided => {
            let mut f = floor_points(&a, &h, boundary, (amin, amax), 512);
            f.extend(&lower);
            f
        }
    };
    let rules = Rules::new(&a, &h, floor);
    let target = data_peaks(&a, &h);
    let levels = level_peaks(&a, &h, CRITERION_LEVELS);
    // Each candidate n fitted in H1*, then judged by the amplitudes it predicts.
    let mut criterion = Vec::new();
    let mut best: Option<(f64, Envelope, Vec<f64>)> = None;
    let mut terms_note = None;
    // Data whose H1* is one value at every amplitude: no term can be felt (every rule is
    // relative to a spread of 0), and the envelope is the constant P0 itself.
    let flat = h.iter().all(|&v| v == h[0]);
    for &n in &candidates {
        // A fixed n that no scales can meet under the rules: the most terms that can.
        let fitted = if flat {
            Some((0, Vec::new()))
        } else {
            (1..=n)
                .rev()
                .find_map(|k| best_scales(&a, &h, k, (lo, hi), &rules).map(|(c, _)| (k, c)))
        };
        let Some((got, c)) = fitted else { continue };
        if flat {
            terms_note = Some(format!(
                "the data's H1* is {} at every amplitude: Eq. 12 is the constant P0, with no term",
                h[0]
            ));
        } else if got < n && matches!(terms, Terms::Fixed(_)) {
            terms_note = Some(format!(
                "no fit of {n} terms keeps the rules of a sensible Eq. 12 on these {m} points (each term felt at two data amplitudes, none larger than {} × the data's spread, non-increasing over the data: docs/fitting.md): fitted with {got}",
                rules::MAX_TERM_SPREAD
            ));
        }
        if !flat && got < n && matches!(terms, Terms::Auto) {
            continue;
        }
        let mut envelope = if flat {
            Envelope::new(h[0], Vec::new())?
        } else {
            envelope_from(&a, &h, &c, &rules)?
        };
        if fit == Fit::OneSided {
            // The floor was sampled on a grid; between its samples the curve may still dip
            // below the boundary: find the largest dip exactly and lift by what is left.
            let at_points = a
                .iter()
                .zip(&h)
                .chain(lower.iter().map(|(x, y)| (x, y)))
                .map(|(&x, &y)| y - envelope.h1(x))
                .fold(0.0f64, f64::max);
            let deficit = boundary
                .map_or(0.0, |b| largest_deficit(&envelope, b, (amin, amax)))
                .max(at_points);
            if deficit > 0.0 {
                envelope = Envelope::new(envelope.p0() + deficit, envelope.terms().to_vec())?;
            }
        }
        let envelope = envelope.with_data_range(amin, amax);
        let predicted = predicted_amplitudes(&envelope, &h)?;
        let errors: Vec<f64> = predicted_amplitudes(&envelope, &levels.0)?
            .iter()
            .zip(&levels.1)
            .map(|(p, x)| (p - x) / x)
            .collect();
        let value = amplitude_criterion(&errors, m, 2 * got + 1);
        if let Some(v) = value {
            criterion.push((got, v));
        }
        let value = value.unwrap_or(f64::INFINITY);
        if best.as_ref().is_none_or(|(b, _, _)| value < *b) {
            best = Some((value, envelope, predicted));
        }
    }
    let (_, envelope, predicted_envelope) =
        best.ok_or_else(|| Error::Fit("no scales keep the rules of Eq. 12".into()))?;
    let rms_h1 = (a
        .iter()
        .zip(&h)
        .map(|(&x, &y)| (envelope.h1(x) - y).powi(2))
        .sum::<f64>()
        / m as f64)
        .sqrt();
    // The predictions at every point given, lower bounds too (in the points' order).
    let all_h: Vec<f64> = points.iter().map(|p| p.h1).collect();
    let predicted = if lower.is_empty() {
        predicted_envelope.clone()
    } else {
        predicted_amplitudes(&envelope, &all_h)?
    };
    let rms_amplitude = (predicted_envelope
        .iter()
        .zip(&target)
        .map(|(p, x)| (p - x).powi(2))
        .sum::<f64>()
        / m as f64)
        .sqrt();
    let worst_amplitude = predicted_envelope
        .iter()
        .zip(&target)
        .map(|(p, x)| (*x, (p - x) / x))
        .max_by(|u, v| u.1.abs().total_cmp(&v.1.abs()));
    let max_relative_amplitude = worst_amplitude.map_or(0.0, |w| w.1.abs());
    let undershoot = a
        .iter()
        .zip(&h)
        .chain(lower.iter().map(|(x, y)| (x, y)))
        .filter(|(&x, &y)| is_below(y, envelope.h1(x)))
        .map(|(&x, &y)| (x, y - envelope.h1(x)))
        .max_by(|x, y| x.1.total_cmp(&y.1));
    let uncertainty = uncertainty(&a, &h, &envelope);
    Ok(EnvelopeFit {
        envelope,
        rms_h1,
        rms_amplitude,
        max_relative_amplitude,
        amplitude_range: (amin, amax),
        criterion,
        undershoot,
        predicted,
        fit,
        uncertainty,
        terms_asked: terms,
        terms_note,
        worst_amplitude,
    })
}

/// The data's own peak at the level of each envelope point (A_i, H_i): the largest data
/// amplitude whose H1* is at or above H_i (the point itself where the data fall with A).
/// What a fit's predicted amplitude at H_i is measured against: on a plateau, where noise
/// puts a point's H1* a little below a point at larger A, the peak at that level is the
/// larger amplitude, in the data as in any fit.
pub fn data_peaks(a: &[f64], h: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..a.len()).collect();
    // By H1* falling, the largest amplitude first among equal H1*.
    order.sort_by(|&i, &j| h[j].total_cmp(&h[i]).then(a[j].total_cmp(&a[i])));
    let mut out = vec![0.0; a.len()];
    let mut reach = f64::NEG_INFINITY;
    let mut k = 0;
    while k < order.len() {
        // Points of one H1* share one answer.
        let mut e = k;
        while e < order.len() && h[order[e]] == h[order[k]] {
            reach = reach.max(a[order[e]]);
            e += 1;
        }
        for &i in &order[k..e] {
            out[i] = reach;
        }
        k = e;
    }
    out
}

/// The amplitudes `envelope` predicts at the levels `h` (its largest stable steady state at
/// each, Eq. 10a).
fn predicted_amplitudes(envelope: &Envelope, h: &[f64]) -> Result<Vec<f64>> {
    // A handful of levels: a coarse sub-grid (the sweep's refined one would cost more to
    // build than the whole fit).
    let solver = SteadySolver::with_sub_grid(
        envelope,
        crate::aero::SubGrid {
            initial: 64,
            max: 64,
        },
    )?;
    Ok(h.iter().map(|&y| solver.peak(y).amplitude).collect())
}
