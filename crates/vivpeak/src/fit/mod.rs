//! Points on the upper envelope of H1* from test data, and the fit of Eq. 12 (and of the
//! van der Pol polynomial) to them.
//!
//! Each steady amplitude A measured at Scruton number Sc gives one point
//! H1*(A) = Sc·B/(2πD) (Eq. 11); a peak amplitude over all Ur is a point on H1*max itself.
//!
//! The fit of Eq. 12 uses variable projection: for fixed decay scales c_i the P's are linear
//! and are solved exactly by least squares, so the search runs over the n scales alone, on a
//! log-spaced grid (every start is tried, so the answer does not depend on luck) followed by
//! a Levenberg–Marquardt polish. With at most three nonlinear parameters a hand-written LM
//! is shorter and faster than wrapping a general crate; the linear solves use nalgebra's SVD.

mod least_squares;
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
    boundary_points, not_falling, peak_points, steady_family, EnvelopePoint, NotFalling, Source,
    MAX_DATA_AMPLITUDE, MAX_NOT_FALLING,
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
    /// Exactly this many (1 to 3).
    Fixed(usize),
    /// The number with the smallest corrected Akaike information criterion (AICc), among those
    /// the data can support.
    Auto,
}

/// The result of fitting Eq. 12.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeFit {
    /// The fitted envelope, carrying the data's amplitude range.
    pub envelope: Envelope,
    /// RMS residual in H1*.
    pub rms_h1: f64,
    /// RMS error of the amplitudes the fit predicts at the points' damping levels.
    pub rms_amplitude: f64,
    /// Largest relative error of a predicted amplitude.
    pub max_relative_amplitude: f64,
    /// The amplitude range [min, max] of the data.
    pub amplitude_range: (f64, f64),
    /// AICc of every candidate number of terms tried, (n, AICc).
    pub criterion: Vec<(usize, f64)>,
    /// Largest amount by which the fit passes below a data point, with that point's amplitude
    /// (A, H1*data − H1*fit); `None` when the fit is on or above every point.
    pub undershoot: Option<(f64, f64)>,
    /// Amplitude predicted by the fit at each point's level, in the order of the points.
    pub predicted: Vec<f64>,
    /// Which fit this is.
    pub fit: Fit,
    /// Standard errors and conditioning of the parameters.
    pub uncertainty: Uncertainty,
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
        Terms::Fixed(n) if (1..=3).contains(&n) => {
            if m < 2 * n + 1 {
                return Err(Error::Fit(format!(
                    "{n} term(s) of Eq. 12 have {} parameters but there are only {m} points",
                    2 * n + 1
                )));
            }
            vec![n]
        }
        Terms::Fixed(n) => {
            return Err(Error::Fit(format!("number of terms {n} must be 1, 2 or 3")))
        }
        Terms::Auto => (1..=3).filter(|&n| m >= 2 * n + 3).collect(),
    };
    if candidates.is_empty() {
        return Err(Error::Fit(format!(
            "{m} points are too few to choose the number of terms (need 5)"
        )));
    }
    let floor = match fit {
        Fit::LeastSquares => Vec::new(),
        Fit::OneSided => floor_points(&a, &h, boundary, (amin, amax), 512),
    };
    let rules = Rules::new(&a, &h, floor);
    let mut criterion = Vec::new();
    let mut best: Option<(f64, Vec<f64>)> = None;
    for &n in &candidates {
        let (c, rss) = best_scales(&a, &h, n, (lo, hi), &rules)
            .ok_or_else(|| Error::Fit("no start converged".into()))?;
        let k = (2 * n + 1) as f64;
        let mf = m as f64;
        let rss_floor = rss.max(1e-300 * mf);
        // AICc needs m > k + 1; with fewer points a fixed n is taken without a criterion.
        let aicc = (mf - k - 1.0 > 0.0)
            .then(|| mf * (rss_floor / mf).ln() + 2.0 * k + 2.0 * k * (k + 1.0) / (mf - k - 1.0));
        if let Some(v) = aicc {
            criterion.push((n, v));
        }
        let value = aicc.unwrap_or(f64::INFINITY);
        if best.as_ref().is_none_or(|(b, _)| value < *b) {
            best = Some((value, c));
        }
    }
    let (_, c) = best.expect("at least one candidate");
    let mut envelope = envelope_from(&a, &h, &c, &rules)?;
    if fit == Fit::OneSided {
        // The floor was sampled on a grid; between its samples the curve may still dip below
        // the boundary: find the largest dip exactly and lift by what is left.
        let at_points = a
            .iter()
            .zip(&h)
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
    let rms_h1 = (a
        .iter()
        .zip(&h)
        .map(|(&x, &y)| (envelope.h1(x) - y).powi(2))
        .sum::<f64>()
        / m as f64)
        .sqrt();
    // A handful of levels: a coarse sub-grid (the sweep's refined one would cost more to
    // build than the whole fit).
    let solver = SteadySolver::with_sub_grid(
        &envelope,
        crate::aero::SubGrid {
            initial: 64,
            max: 64,
        },
    )?;
    let predicted: Vec<f64> = h.iter().map(|&y| solver.peak(y).amplitude).collect();
    let rms_amplitude = (predicted
        .iter()
        .zip(&a)
        .map(|(p, x)| (p - x).powi(2))
        .sum::<f64>()
        / m as f64)
        .sqrt();
    let max_relative_amplitude = predicted
        .iter()
        .zip(&a)
        .map(|(p, x)| ((p - x) / x).abs())
        .fold(0.0, f64::max);
    let undershoot = a
        .iter()
        .zip(&h)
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
    })
}
