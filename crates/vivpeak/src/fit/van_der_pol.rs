//! The fit of the van der Pol polynomial H1* = c0 + c2 A² to envelope points.

use super::points::{check_points, EnvelopePoint};
use crate::aero::VanDerPol;
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// The result of fitting the van der Pol polynomial H1* = c0 + c2 A² to the same points.
#[derive(Debug, Clone, PartialEq)]
pub struct VanDerPolFit {
    /// The fitted model.
    pub model: VanDerPol,
    /// RMS residual in H1*.
    pub rms_h1: f64,
}

/// The relative size, against the data's largest |H1*|, below which the fitted A² term's
/// effect over the data is round-off of the least-squares solve (which is good to about
/// 1e-15 of the data's scale times the conditioning of the columns 1 and A²).
pub const ROUND_OFF: f64 = 1e-9;

/// Fits the van der Pol describing function H1* = c0 + c2 A² (h0 = c0, ε = −4c2/c0) to the
/// same points, by linear least squares. An A² term whose effect over the data is within
/// 1e-9 of their largest |H1*| (`ROUND_OFF`) is taken as none: ε = 0, no amplitude-limiting
/// term.
pub fn fit_van_der_pol(points: &[EnvelopePoint]) -> Result<VanDerPolFit> {
    let (a, h) = check_points(points)?;
    let x = DMatrix::from_fn(a.len(), 2, |i, j| if j == 0 { 1.0 } else { a[i] * a[i] });
    let y = DVector::from_column_slice(&h);
    let p = x
        .clone()
        .svd(true, true)
        .solve(&y, 1e-14)
        .map_err(|e| Error::Fit(e.to_string()))?;
    // An A² term that changes H1* over the data by no more than the solve's round-off
    // (judged against the data's scale of H1*) is no term: an ε of 1e-13 would otherwise
    // give "limit cycles" at millions of deck depths. ε = 0 says what the data say: nothing
    // limits the amplitude.
    let scale = h.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let amax = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let c2 = if (p[1] * amax * amax).abs() <= ROUND_OFF * scale {
        0.0
    } else {
        p[1]
    };
    let model = VanDerPol::from_polynomial(p[0], c2)?;
    let rms_h1 = ((&x * &p - &y).norm_squared() / a.len() as f64).sqrt();
    Ok(VanDerPolFit { model, rms_h1 })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::Source;

    fn points(h: impl Fn(f64) -> f64) -> Vec<EnvelopePoint> {
        (1..=20)
            .map(|i| {
                let a = 0.005 * i as f64;
                EnvelopePoint {
                    amplitude: a,
                    h1: h(a),
                    source: Source::Family { ur: 8.0 },
                    kind: crate::fit::PointKind::Envelope,
                }
            })
            .collect()
    }

    #[test]
    fn a_flat_curve_has_no_amplitude_limiting_term() {
        // H1* = 20 at every A: the A² coefficient is round-off, ε exactly 0, and the model
        // has no limit cycle (no amplitude) below h0.
        let f = fit_van_der_pol(&points(|_| 20.0)).unwrap();
        assert_eq!(f.model.epsilon, 0.0);
        assert!(f.model.epsilon.is_sign_positive());
        assert!((f.model.h0 - 20.0).abs() < 1e-12);
        assert_eq!(f.model.rigid_amplitude(10.0), None);
        // A true cubic term, however small against h0, is kept: h0 (1 − ε A²/4) with
        // ε = 1e-3 changes H1* by 2.5e-6 of h0 over the data.
        let f = fit_van_der_pol(&points(|a| 20.0 * (1.0 - 1e-3 * a * a / 4.0))).unwrap();
        assert!((f.model.epsilon - 1e-3).abs() < 1e-9, "{}", f.model.epsilon);
    }
}
