//! The van der Pol-type model of Scanlan, the paper's comparison: its describing function is
//! H1*(A) = h0 (1 − ε A²/4), i.e. Scanlan's Y1 = K·h0 with the cubic damping term
//! Y1 ε y²/D² ẏ/U.

use super::AeroDamping;
use crate::error::{finite, Result};

/// H1*_vdP(A) = h0 (1 − ε A²/4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VanDerPol {
    /// h0 = H1*(0) = Y1/K: the linear aerodynamic damping parameter.
    pub h0: f64,
    /// ε: the nonlinear (cubic) damping parameter.
    pub epsilon: f64,
}

impl VanDerPol {
    /// A van der Pol model; both numbers must be finite.
    pub fn new(h0: f64, epsilon: f64) -> Result<Self> {
        Ok(Self {
            h0: finite("h0", h0)?,
            epsilon: finite("epsilon", epsilon)?,
        })
    }

    /// The model H1* = c0 + c2 A² written in van der Pol form: h0 = c0, ε = −4 c2 / c0.
    /// `c0 = 0` has no van der Pol form (ε = −4c2/c0 is undefined): refused with that reason.
    pub fn from_polynomial(c0: f64, c2: f64) -> Result<Self> {
        if c0 == 0.0 || !(c0.is_finite() && c2.is_finite()) {
            return Err(crate::error::Error::Fit(format!(
                "the van der Pol polynomial H1* = c0 + c2 A² has c0 = {c0}, c2 = {c2}: with c0 = 0 (no self-excitation at small amplitude) ε = −4c2/c0 is undefined"
            )));
        }
        // + 0.0: a c2 of 0 gives ε = 0, not −0.
        Self::new(c0, -4.0 * c2 / c0 + 0.0)
    }

    /// Steady amplitude of a rigid section at damping level `h` (Eq. 11):
    /// A = 2 √[(1 − h/h0)/ε]; `Some(0.0)` when there is no VIV (h ≥ h0), `None` when the
    /// model has no limit cycle (h < h0 but ε ≤ 0: unbounded growth).
    pub fn rigid_amplitude(&self, h: f64) -> Option<f64> {
        if h >= self.h0 {
            return Some(0.0);
        }
        if self.epsilon <= 0.0 {
            return None;
        }
        Some(2.0 * ((1.0 - h / self.h0) / self.epsilon).sqrt())
    }
}

impl AeroDamping for VanDerPol {
    #[inline]
    fn h1(&self, a: f64) -> f64 {
        self.h0 * (1.0 - 0.25 * self.epsilon * a * a)
    }
    #[inline]
    fn dh1(&self, a: f64) -> f64 {
        -0.5 * self.h0 * self.epsilon * a
    }
    fn domain(&self) -> (f64, f64) {
        (0.0, f64::INFINITY)
    }
    fn monotone_breaks(&self) -> Vec<f64> {
        vec![0.0]
    }
    fn data_range(&self) -> Option<(f64, f64)> {
        None
    }
}
