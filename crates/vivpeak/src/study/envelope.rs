//! What a report says about the envelope and van der Pol models: their parameters, how well
//! they fit the data, and the warnings a designer should read (an envelope that is not
//! monotone over its data, a fit below its data, ill-determined parameters).

use super::Models;
use crate::aero::{AeroDamping, EnvelopeModel, VanDerPol};
use crate::fit::{EnvelopeFit, EnvelopePoint, Terms};

/// One Eq. 12 term in the JSON.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct TermRow {
    /// P_i.
    pub p: f64,
    /// c_i.
    pub c: f64,
}

/// The envelope used, and how well it fits the data (`"envelope"`).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct EnvelopeSummary {
    /// P0 (null with `fit = "none"`: no Eq. 12).
    pub p0: Option<f64>,
    /// The exponential terms (empty with `fit = "none"`).
    pub terms: Vec<TermRow>,
    /// How the envelope was made: "least-squares", "one-sided", "none" (the data's upper
    /// boundary itself), or "case" (given in `[aero.envelope]`).
    pub fit: &'static str,
    /// Standard errors of the fitted parameters and the fit's conditioning (null unless
    /// fitted).
    pub uncertainty: Option<UncertaintyRow>,
    /// RMS residual in H1* at the envelope points (null when the envelope was given).
    pub rmse: Option<f64>,
    /// Amplitude range [min, max] of the data (null when given without data).
    pub amplitude_range: Option<[f64; 2]>,
    /// "fit" or "case".
    pub origin: &'static str,
    /// H1*max(0) = P0 + ΣP_i: no VIV above this damping level (with `fit = "none"`, H1*max
    /// at the data's smallest amplitude, where it is held).
    pub h1_at_zero: f64,
    /// RMS error of the amplitudes the fit predicts at the data's damping levels.
    pub rms_amplitude: Option<f64>,
    /// Largest relative error of a predicted amplitude.
    pub max_relative_amplitude: Option<f64>,
    /// How the number of terms was chosen: "fixed", or "AICc" (`terms = "auto"`: the
    /// corrected Akaike criterion of the relative amplitude errors at the envelope points,
    /// [`crate::fit::amplitude_criterion`]).
    pub criterion: Option<&'static str>,
    /// The criterion of each number of terms tried.
    pub aicc: Vec<AiccRow>,
    /// The number of terms asked for: a number, or "auto" (null when the envelope was given
    /// or is the measured boundary).
    pub terms_asked: Option<TermsAsked>,
    /// Where the fit passes furthest below a data point, if it does.
    pub undershoot: Option<Undershoot>,
}

/// Standard errors of the Eq. 12 parameters (`envelope.uncertainty`).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct UncertaintyRow {
    /// Standard error of P0 (null without spare points).
    pub p0: Option<f64>,
    /// Standard errors `{p, c}` of each term, in the order of `terms`.
    pub terms: Vec<TermErrorRow>,
    /// Condition number of the fit's Jacobian with unit-norm columns.
    pub condition: f64,
    /// Some P_i or c_i is not determined by the data (standard error above its size, or
    /// condition number above 1e8).
    pub ill_determined: bool,
}

/// Standard errors of one term.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct TermErrorRow {
    /// Of P_i.
    pub p: Option<f64>,
    /// Of c_i.
    pub c: Option<f64>,
}

/// `[aero] terms` as the case gave it (or its default): a number or "auto".
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(untagged))]
pub enum TermsAsked {
    /// A fixed number of terms.
    Number(usize),
    /// "auto".
    Word(&'static str),
}

impl From<Terms> for TermsAsked {
    fn from(t: Terms) -> Self {
        match t {
            Terms::Fixed(n) => TermsAsked::Number(n),
            Terms::Auto => TermsAsked::Word("auto"),
        }
    }
}

/// The criterion of one candidate number of terms.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct AiccRow {
    /// Number of exponential terms.
    pub n: usize,
    /// Corrected Akaike information criterion (smaller is better).
    pub value: f64,
}

/// The largest undershoot of the fit below its data.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Undershoot {
    /// Amplitude of the data point.
    pub amplitude: f64,
    /// H1*data − H1*fit there (> 0).
    pub h1: f64,
}

/// The van der Pol model used (`"vdp"`).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct VdpSummary {
    /// h0 = H1*(0).
    pub h0: f64,
    /// ε.
    pub epsilon: f64,
    /// RMS residual in H1* at the envelope points (null when given).
    pub rmse: Option<f64>,
    /// "fit" or "case".
    pub origin: &'static str,
}

/// The summary of the envelope `model` with its fit `f` to `points` (fitted with `terms`),
/// and the warnings it calls for.
pub fn summarize(
    model: &EnvelopeModel,
    f: Option<&EnvelopeFit>,
    points: &[EnvelopePoint],
    terms: Terms,
    warnings: &mut Vec<String>,
) -> EnvelopeSummary {
    let Some(e) = model.eq12() else {
        return EnvelopeSummary {
            p0: None,
            terms: Vec::new(),
            fit: "none",
            uncertainty: None,
            rmse: Some(0.0),
            amplitude_range: model.data_range().map(|(lo, hi)| [lo, hi]),
            origin: "fit",
            h1_at_zero: model.at_zero(),
            rms_amplitude: None,
            max_relative_amplitude: None,
            criterion: None,
            aicc: Vec::new(),
            terms_asked: None,
            undershoot: None,
        };
    };
    if let Some(note) = f.and_then(|f| f.terms_note.as_ref()) {
        warnings.push(format!("[aero] terms: {note}"));
    }
    if let Some(u) = f.map(|f| &f.uncertainty).filter(|u| u.ill_determined) {
        warnings.push(format!(
            "the Eq. 12 parameters are ill-determined by the data (condition number {:.3e}; a standard error exceeds its parameter): the curve is fixed by the data within their amplitude range, its P's and c's one by one are not (compare a fit with fewer terms, or fit = \"none\")",
            u.condition
        ));
    }
    if let Some(f) = f {
        if let Some((a, dh)) = f.undershoot {
            warnings.push(undershoot_warning(f, points, e, (a, dh)));
        }
    }
    // Eq. 12 describes an envelope that falls with amplitude; a fitted extremum inside the
    // data's range says the data (or the number of terms) do not suit it.
    if let Some((lo, hi)) = e.data_range() {
        // The breaks are 0, the zeros of dH1*/dA, and the end of the modelled range (where
        // every term has died away): only the zeros are turns.
        let breaks = e.monotone_breaks();
        let turns = breaks
            .get(1..breaks.len().saturating_sub(1))
            .unwrap_or_default();
        let interior: Vec<f64> = turns
            .iter()
            .copied()
            .filter(|&a| a > 0.0 && a < hi && a > 0.5 * lo)
            .collect();
        if let Some(a) = interior.first() {
            warnings.push(format!(
                "the Eq. 12 envelope is not monotone over the data: it turns at A = {a:.5}; check the data or the number of terms"
            ));
        }
        if e.h1(0.0) < e.h1(lo) {
            warnings.push(format!(
                "the Eq. 12 envelope falls below its value at the smallest data amplitude ({lo:.5}) as A → 0 (H1*max(0) = {:.4}): predictions below the data are unreliable",
                e.h1(0.0)
            ));
        }
    }
    EnvelopeSummary {
        p0: Some(e.p0()),
        fit: f.map_or("case", |f| f.fit.name()),
        uncertainty: f.map(|f| UncertaintyRow {
            p0: f.uncertainty.p0,
            terms: f
                .uncertainty
                .terms
                .iter()
                .map(|&(p, c)| TermErrorRow { p, c })
                .collect(),
            condition: f.uncertainty.condition,
            ill_determined: f.uncertainty.ill_determined,
        }),
        terms: e
            .terms()
            .iter()
            .map(|t| TermRow { p: t.p, c: t.c })
            .collect(),
        rmse: f.map(|f| f.rms_h1),
        amplitude_range: e.data_range().map(|(lo, hi)| [lo, hi]),
        origin: if f.is_some() { "fit" } else { "case" },
        h1_at_zero: e.at_zero(),
        rms_amplitude: f.map(|f| f.rms_amplitude),
        max_relative_amplitude: f.map(|f| f.max_relative_amplitude),
        criterion: f.map(|_| {
            if terms == Terms::Auto {
                "AICc"
            } else {
                "fixed"
            }
        }),
        aicc: f
            .map(|f| {
                f.criterion
                    .iter()
                    .map(|&(n, value)| AiccRow { n, value })
                    .collect()
            })
            .unwrap_or_default(),
        terms_asked: f.map(|_| terms.into()),
        undershoot: f
            .and_then(|f| f.undershoot)
            .map(|(amplitude, h1)| Undershoot { amplitude, h1 }),
    }
}

/// The warning of a fit that passes below some of its points `(a, dh)` the worst: how many
/// (the same test as [`EnvelopeFit::undershoot`]), and how much lower than the data its
/// predicted amplitude is at those of them where it is lower (the number a designer feels).
fn undershoot_warning(
    f: &EnvelopeFit,
    points: &[EnvelopePoint],
    e: &crate::aero::Envelope,
    (a, dh): (f64, f64),
) -> String {
    let under: Vec<usize> = (0..points.len())
        .filter(|&i| crate::fit::is_below(points[i].h1, e.h1(points[i].amplitude)))
        .collect();
    // A predicted amplitude that is unbounded or above the data is not below it.
    let (lower, worst) = under
        .iter()
        .filter_map(|&i| {
            let (p, q) = (f.predicted.get(i)?, points[i].amplitude);
            (p.is_finite() && *p < q).then_some((q - p) / q)
        })
        .fold((0usize, 0.0f64), |(n, w), d| (n + 1, w.max(d)));
    let amplitude = if lower == 0 {
        "its predicted amplitude is not below the data at any of them (it is unbounded or above them there)".to_string()
    } else {
        let at = if lower == under.len() {
            "there".to_string()
        } else {
            format!("at {lower} of them")
        };
        format!(
            "its predicted amplitude is up to {:.1} % below the data {at}, so the envelope model is not conservative at those points",
            100.0 * worst
        )
    };
    format!(
        "the Eq. 12 fit passes below {} of its {} points (at most ΔH1* = {dh:.4}, at A = {a:.5}); {amplitude}",
        under.len(),
        points.len()
    )
}

/// The warning on the gaps of a measured boundary ([`Models::boundary_gaps`]), if any.
pub fn gap_warning(gaps: &[(f64, f64)]) -> Option<String> {
    if gaps.is_empty() {
        return None;
    }
    let list: Vec<String> = gaps
        .iter()
        .map(|(x0, x1)| format!("A = {x0:.5} to {x1:.5}"))
        .collect();
    Some(format!(
        "the measured boundary (fit = \"none\") joins the end of the curve on top to a lower curve at {}: a peak there is that curve's, above its data, and is given as \"above the data\" at the gap's start (as the DF model gives it)",
        list.join(", ")
    ))
}

/// How far the Eq. 12 fit's predicted peak misses the data's own at some point's level
/// (`verdict.fit_miss`): only when by more than [`FIT_MISS`].
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct FitMiss {
    /// "least-squares" or "one-sided".
    pub fit: &'static str,
    /// The number of Eq. 12 terms.
    pub terms: usize,
    /// The signed relative error of the fit's peak (−1: no VIV where the data show some).
    pub relative: f64,
    /// The data's own peak amplitude at that level (A = y/D).
    pub amplitude: f64,
}

/// The relative miss of a data amplitude above which the verdict says so.
pub const FIT_MISS: f64 = 0.03;

impl FitMiss {
    /// The verdict's statement.
    pub fn words(&self) -> String {
        let by = if self.relative.is_finite() {
            format!("{:.1} %", 100.0 * self.relative.abs())
        } else {
            "an unbounded amount".to_string()
        };
        let how = if self.relative <= -1.0 {
            " (no VIV where the data show it)".to_string()
        } else if self.relative < 0.0 {
            " low".to_string()
        } else {
            " high".to_string()
        };
        format!(
            "the Eq. 12 fit ({}, n = {}) misses the data's own peak by {by}{how} at A = {:.4}: fit = \"none\" gives the data's own answer beside it",
            self.fit, self.terms, self.amplitude
        )
    }
}

impl Models {
    /// The Eq. 12 fit's largest miss of a data amplitude, when above [`FIT_MISS`].
    pub fn fit_miss(&self) -> Option<FitMiss> {
        let (_, Some(f)) = self.envelope.as_ref()? else {
            return None;
        };
        let (amplitude, relative) = f.worst_amplitude?;
        (relative.abs() > FIT_MISS || relative.is_nan()).then(|| FitMiss {
            fit: f.fit.name(),
            terms: f.envelope.terms().len(),
            relative,
            amplitude,
        })
    }

    /// The summary of the envelope model, with its warnings (`None` without an envelope).
    pub fn envelope_summary(&self, warnings: &mut Vec<String>) -> Option<EnvelopeSummary> {
        warnings.extend(gap_warning(&self.boundary_gaps()));
        self.envelope
            .as_ref()
            .map(|(e, f)| summarize(e, f.as_ref(), &self.points, self.terms, warnings))
    }

    /// The summary of the van der Pol model, with its warnings (`None` without one).
    pub fn vdp_summary(&self, warnings: &mut Vec<String>) -> Option<VdpSummary> {
        let (v, rms) = self.vdp.as_ref()?;
        if v.h0 > 0.0 && v.epsilon == 0.0 && rms.is_some() {
            warnings.push(format!(
                "the van der Pol fit has no amplitude-limiting term: its A² coefficient is zero within the fit's round-off (the data's H1* does not change with A), so ε = 0 and below its damping level h0 = {:.4} the model has no limit cycle: its amplitudes there are null (unbounded growth)",
                v.h0
            ));
        } else if v.h0 > 0.0 && v.epsilon <= 0.0 {
            warnings.push(format!(
                "the van der Pol model has ε = {:.4} ≤ 0: it has no limit cycle below its damping level h0 = {:.4}",
                v.epsilon, v.h0
            ));
        }
        Some(vdp_summary(v, *rms))
    }
}

/// The summary of a van der Pol model with its fit residual (`None` when given directly).
pub fn vdp_summary(v: &VanDerPol, rms: Option<f64>) -> VdpSummary {
    VdpSummary {
        h0: v.h0,
        epsilon: v.epsilon,
        rmse: rms,
        origin: if rms.is_some() { "fit" } else { "case" },
    }
}
