//! The upper envelope of H1*, fitted with a constant plus a sum of exponentials (Eq. 12).

use super::{zeros_on_monotone_pieces, AeroDamping, SubGrid};
use crate::error::{finite, positive, Result};

/// One term `P_i exp(−A / c_i)` of Eq. 12.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Term {
    /// Amplitude P_i of the term (dimensionless, like H1*).
    pub p: f64,
    /// Decay scale c_i of the term, in units of A = y/D.
    pub c: f64,
}

/// The envelope H1*max(A) = P0 + Σ P_i exp(−A / c_i) (Eq. 12), any number of terms.
#[derive(Debug, Clone, PartialEq)]
pub struct Envelope {
    p0: f64,
    terms: Vec<Term>,
    data_range: Option<(f64, f64)>,
    breaks: Vec<f64>,
}

/// Beyond this many decay lengths every exponential is below 1e-17 of its amplitude.
const FAR: f64 = 40.0;

impl Envelope {
    /// The envelope with constant `p0` and `terms`; every `c_i` must be positive and every
    /// number finite.
    pub fn new(p0: f64, terms: Vec<Term>) -> Result<Self> {
        finite("P0", p0)?;
        for t in &terms {
            finite("P_i", t.p)?;
            positive("c_i", t.c)?;
        }
        // H1*max(0) = P0 + ΣP and every evaluation add the P's: the sum of their sizes must
        // stay a number (P0 = −1e308 with P = 1e308 twice would give H1*max(0) = inf).
        let size = p0.abs() + terms.iter().map(|t| t.p.abs()).sum::<f64>();
        if !size.is_finite() {
            return Err(crate::error::Error::InvalidInput(format!(
                "Eq. 12 with P0 = {p0:e} and P = {}: |P0| + Σ|P_i| overflows",
                terms
                    .iter()
                    .map(|t| format!("{:e}", t.p))
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        // The slope −Σ P_i/c_i exp(−A/c_i) (and the curvature, over c_i²) too: P = 1e308
        // with c = 1e-308 gave ∞·0 = NaN at every amplitude.
        if let Some(t) = terms.iter().find(|t| !(t.p.abs() / t.c / t.c).is_finite()) {
            return Err(crate::error::Error::InvalidInput(format!(
                "Eq. 12 with P = {:e} and c = {:e}: the slope P/c and curvature P/c² overflow",
                t.p, t.c
            )));
        }
        let mut env = Self {
            p0,
            terms,
            data_range: None,
            breaks: Vec::new(),
        };
        env.breaks = env.find_breaks();
        Ok(env)
    }

    /// The same envelope, remembering the amplitude range `[lo, hi]` of the data it was
    /// fitted to, so that answers outside it are flagged as extrapolations.
    pub fn with_data_range(mut self, lo: f64, hi: f64) -> Self {
        self.data_range = Some((lo.min(hi), lo.max(hi)));
        self
    }

    /// The constant P0 = H1*max(A → ∞).
    pub fn p0(&self) -> f64 {
        self.p0
    }

    /// The exponential terms.
    pub fn terms(&self) -> &[Term] {
        &self.terms
    }

    /// H1*max(0) = P0 + Σ P_i: above this damping level there is no VIV.
    pub fn at_zero(&self) -> f64 {
        self.p0 + self.terms.iter().map(|t| t.p).sum::<f64>()
    }

    /// For a single term, the closed-form steady amplitude A = −c1 ln[(h − P0)/P1] at damping
    /// level `h` = Sc·B/(2πD), or `None` when the logarithm has no positive answer.
    pub fn closed_form_amplitude(&self, h: f64) -> Option<f64> {
        match self.terms.as_slice() {
            [t] => {
                let ratio = (h - self.p0) / t.p;
                let a = -t.c * ratio.ln();
                (ratio > 0.0 && a.is_finite() && a >= 0.0).then_some(a)
            }
            _ => None,
        }
    }

    /// Amplitudes where dH1*/dA changes sign, plus 0 and a point beyond which the
    /// exponentials no longer matter: between them H1*max is monotone.
    fn find_breaks(&self) -> Vec<f64> {
        let far = FAR * self.terms.iter().map(|t| t.c).fold(0.0, f64::max);
        let mut breaks = vec![0.0];
        if far > 0.0 {
            // A sum of n exponentials has at most n − 1 critical points; a grid finer than
            // the smallest decay scale separates them.
            let cmin = self.terms.iter().map(|t| t.c).fold(f64::INFINITY, f64::min);
            let n = ((far / cmin) * 8.0).clamp(64.0, 20_000.0) as usize;
            let grid: Vec<f64> = (0..=n).map(|i| far * i as f64 / n as f64).collect();
            breaks.extend(zeros_on_monotone_pieces(|a| self.dh1(a), &grid));
            breaks.push(far);
        }
        breaks
    }
}

impl AeroDamping for Envelope {
    #[inline]
    fn h1(&self, a: f64) -> f64 {
        self.p0
            + self
                .terms
                .iter()
                .map(|t| t.p * (-a / t.c).exp())
                .sum::<f64>()
    }
    #[inline]
    fn dh1(&self, a: f64) -> f64 {
        -self
            .terms
            .iter()
            .map(|t| t.p / t.c * (-a / t.c).exp())
            .sum::<f64>()
    }
    #[inline]
    fn h1_and_slope(&self, a: f64) -> (f64, f64) {
        let (mut h, mut d) = (self.p0, 0.0);
        for t in &self.terms {
            let e = t.p * (-a / t.c).exp();
            h += e;
            d -= e / t.c;
        }
        (h, d)
    }
    fn domain(&self) -> (f64, f64) {
        (0.0, f64::INFINITY)
    }
    fn monotone_breaks(&self) -> Vec<f64> {
        self.breaks.clone()
    }
    fn data_range(&self) -> Option<(f64, f64)> {
        self.data_range
    }
    /// Refined to one evaluation per root: Eq. 12 is the model of long Scruton sweeps
    /// (10^5 levels), where the solver's set-up (≈ 0.2 ms) is soon repaid.
    fn sub_grid(&self) -> SubGrid {
        SubGrid {
            initial: 1024,
            max: 4096,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    #[test]
    fn closed_form_of_one_term() {
        let e = Envelope::new(-0.5, vec![Term { p: 60.0, c: 0.02 }]).unwrap();
        let a = e.closed_form_amplitude(10.0).unwrap();
        assert_relative_eq!(e.h1(a), 10.0, max_relative = 1e-12);
        assert!(e.closed_form_amplitude(70.0).is_none());
    }

    #[test]
    fn a_non_monotone_sum_has_its_extremum_as_a_break() {
        // 10 e^{-A/0.01} − 5 e^{-A/0.05}: H' = 0 where (10/0.01) e^{-A/0.01} = (5/0.05) e^{-A/0.05}.
        let e = Envelope::new(
            0.0,
            vec![Term { p: 10.0, c: 0.01 }, Term { p: -5.0, c: 0.05 }],
        )
        .unwrap();
        let (c1, c2) = (0.01f64, 0.05f64);
        let exact = (1000.0f64 / 100.0).ln() / (1.0 / c1 - 1.0 / c2);
        let b = e.monotone_breaks();
        assert_eq!(b.len(), 3);
        assert_relative_eq!(b[1], exact, max_relative = 1e-12);
    }

    proptest! {
        #[test]
        fn derivative_matches_finite_differences(
            p0 in -5.0..5.0f64, p1 in -50.0..50.0f64, p2 in -50.0..50.0f64,
            c1 in 0.005..0.1f64, c2 in 0.005..0.1f64, a in 0.0..0.2f64,
        ) {
            let e = Envelope::new(p0, vec![Term { p: p1, c: c1 }, Term { p: p2, c: c2 }]).unwrap();
            let h = 1e-6;
            let fd = (e.h1(a + h) - e.h1(a - h)) / (2.0 * h);
            prop_assert!((fd - e.dh1(a)).abs() <= 1e-5 * (1.0 + e.dh1(a).abs()));
        }
    }
}
