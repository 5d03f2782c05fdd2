//! Envelope points from test data: each steady amplitude A measured at Scruton number Sc
//! is a point H1*(A) = Sc·B/(2πD) of the curve of its Ur (Eq. 11); a peak amplitude over all
//! Ur is a point on H1*max itself.

use crate::aero::{Curve, Family};
use crate::error::{Error, Result};
use crate::section::Section;

/// Where an envelope point came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Source {
    /// The upper boundary of a tabulated family, at the Ur of the maximising curve.
    Family {
        /// Reduced speed of the curve that is highest at this amplitude.
        ur: f64,
    },
    /// The upper boundary of the curves built from steady amplitudes (Eq. 11).
    Steady {
        /// Reduced speed of the curve that is highest at this amplitude.
        ur: f64,
    },
    /// A peak amplitude measured at a Scruton number.
    Peak {
        /// The Scruton number of the test.
        scruton: f64,
    },
}

/// A point (A, H1*max(A)) of the envelope.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvelopePoint {
    /// Amplitude A = y/D.
    pub amplitude: f64,
    /// H1*max at that amplitude.
    pub h1: f64,
    /// Its origin.
    pub source: Source,
}

/// Builds the H1*(A, K) curves of steady amplitudes measured at several Scruton numbers,
/// one curve per Ur: each (Ur, Sc, A) is the point (A, Sc·B/(2πD)) of curve Ur (Eq. 11).
pub fn steady_family(section: &Section, rows: &[(f64, f64, f64)]) -> Result<Family> {
    let mut rows: Vec<(f64, f64, f64)> = rows.to_vec();
    rows.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.2.total_cmp(&y.2)));
    let mut curves = Vec::new();
    for group in rows.chunk_by(|x, y| x.0 == y.0) {
        let a = group.iter().map(|r| r.2).collect();
        let h = group.iter().map(|r| section.damping_level(r.1)).collect();
        curves.push(Curve::new(group[0].0, a, h)?);
    }
    Family::new(curves)
}

/// Envelope points from peak amplitudes measured at several Scruton numbers.
pub fn peak_points(section: &Section, rows: &[(f64, f64)]) -> Vec<EnvelopePoint> {
    rows.iter()
        .map(|&(sc, a)| EnvelopePoint {
            amplitude: a,
            h1: section.damping_level(sc),
            source: Source::Peak { scruton: sc },
        })
        .collect()
}

/// Envelope points on the upper boundary of a family (max over Ur on the union of the
/// amplitude grids); `steady` marks a family made from steady amplitudes.
pub fn boundary_points(family: &Family, steady: bool) -> Vec<EnvelopePoint> {
    family
        .upper_boundary_points()
        .into_iter()
        .map(|(amplitude, h1, ur)| EnvelopePoint {
            amplitude,
            h1,
            source: if steady {
                Source::Steady { ur }
            } else {
                Source::Family { ur }
            },
        })
        .collect()
}

pub(super) fn check_points(points: &[EnvelopePoint]) -> Result<(Vec<f64>, Vec<f64>)> {
    let a: Vec<f64> = points.iter().map(|p| p.amplitude).collect();
    let h: Vec<f64> = points.iter().map(|p| p.h1).collect();
    if a.iter().chain(&h).any(|v| !v.is_finite()) {
        return Err(Error::Fit("an envelope point is not finite".into()));
    }
    let lo = a.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = a.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if a.len() < 2 || hi <= lo {
        return Err(Error::Fit(format!(
            "need points at two or more different amplitudes, got {}",
            a.len()
        )));
    }
    if h.iter().all(|&v| v == 0.0) {
        return Err(Error::Fit(
            "all H1* values are zero (no aerodynamic excitation at any amplitude): there is no envelope to fit"
                .into(),
        ));
    }
    Ok((a, h))
}
