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

/// Fits the van der Pol describing function H1* = c0 + c2 A² (h0 = c0, ε = −4c2/c0) to the
/// same points, by linear least squares.
pub fn fit_van_der_pol(points: &[EnvelopePoint]) -> Result<VanDerPolFit> {
    let (a, h) = check_points(points)?;
    let x = DMatrix::from_fn(a.len(), 2, |i, j| if j == 0 { 1.0 } else { a[i] * a[i] });
    let y = DVector::from_column_slice(&h);
    let p = x
        .clone()
        .svd(true, true)
        .solve(&y, 1e-14)
        .map_err(|e| Error::Fit(e.to_string()))?;
    let model = VanDerPol::from_polynomial(p[0], p[1])?;
    let rms_h1 = ((&x * &p - &y).norm_squared() / a.len() as f64).sqrt();
    Ok(VanDerPolFit { model, rms_h1 })
}
