//! Piecewise cubics in A (a tabulated curve, the exact upper boundary of a family) and the
//! small algebra of cubic Hermite pieces the tables use.

use crate::aero::{AeroDamping, Curve, UpperEnvelope};

/// A piecewise cubic in A: on [knots[i], knots[i+1]] it is Σ_p e_p t^p with
/// t = (A − knots[i]) / (knots[i+1] − knots[i]).
#[derive(Debug, Clone, PartialEq)]
pub struct PiecewiseCubic {
    pub(super) knots: Vec<f64>,
    pub(super) coef: Vec<[f64; 4]>,
}

impl PiecewiseCubic {
    /// The cubic Hermite interpolant of `values` and `slopes` at `knots` (strictly
    /// increasing, at least two).
    pub fn hermite(knots: &[f64], values: &[f64], slopes: &[f64]) -> Self {
        let coef = (0..knots.len() - 1)
            .map(|i| {
                let len = knots[i + 1] - knots[i];
                hermite_coefficients(
                    values[i],
                    values[i + 1],
                    len * slopes[i],
                    len * slopes[i + 1],
                )
            })
            .collect();
        Self {
            knots: knots.to_vec(),
            coef,
        }
    }

    /// The exact piecewise-cubic form of a PCHIP curve.
    pub fn from_curve(c: &Curve) -> Self {
        Self::hermite(c.amplitudes(), c.values(), c.slopes())
    }

    /// The exact piecewise-cubic form of the upper boundary of a family (between its breaks
    /// one curve dominates), or `None` when some stretch of its domain has no curve.
    pub fn from_upper_envelope(env: &UpperEnvelope) -> Option<Self> {
        let b = env.monotone_breaks();
        let curves = env.family().curves();
        let mut values = Vec::with_capacity(b.len());
        let mut slopes = Vec::with_capacity(b.len());
        let mut coef = Vec::with_capacity(b.len());
        for w in b.windows(2) {
            let mid = 0.5 * (w[0] + w[1]);
            let best = curves
                .iter()
                .filter(|c| c.domain().0 <= w[0] && c.domain().1 >= w[1])
                .max_by(|x, y| x.h1(mid).total_cmp(&y.h1(mid)))?;
            let (h0, d0) = (best.h1(w[0]), best.dh1(w[0]));
            let (h1, d1) = (best.h1(w[1]), best.dh1(w[1]));
            let len = w[1] - w[0];
            coef.push(hermite_coefficients(h0, h1, len * d0, len * d1));
            values.push(h0);
            slopes.push(d0);
        }
        Some(Self { knots: b, coef })
    }

    /// Value and slope at `a` (clamped to the end pieces).
    pub fn eval(&self, a: f64) -> (f64, f64) {
        let k = self
            .knots
            .partition_point(|&x| x <= a)
            .saturating_sub(1)
            .min(self.coef.len() - 1);
        let len = self.knots[k + 1] - self.knots[k];
        let t = (a - self.knots[k]) / len;
        let e = &self.coef[k];
        (
            e[0] + t * (e[1] + t * (e[2] + t * e[3])),
            (e[1] + t * (2.0 * e[2] + 3.0 * t * e[3])) / len,
        )
    }
}

/// Power-basis coefficients in t ∈ [0, 1] of the cubic with end values h0, h1 and end
/// derivatives (per unit t) g0, g1.
pub(super) fn hermite_coefficients(h0: f64, h1: f64, g0: f64, g1: f64) -> [f64; 4] {
    [
        h0,
        g0,
        3.0 * (h1 - h0) - 2.0 * g0 - g1,
        2.0 * (h0 - h1) + g0 + g1,
    ]
}

/// Roots in (0, 1) of a t² + b t + c, increasing (on the stack: one call per table piece).
pub(super) fn quadratic_roots_01(a: f64, b: f64, c: f64) -> smallvec::SmallVec<[f64; 2]> {
    let mut r = smallvec::SmallVec::new();
    let scale = a.abs().max(b.abs()).max(c.abs());
    if scale == 0.0 {
        return r;
    }
    if a.abs() <= 1e-14 * scale {
        if b != 0.0 {
            r.push(-c / b);
        }
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc >= 0.0 {
            let q = -0.5 * (b + b.signum() * disc.sqrt());
            r.push(q / a);
            if q != 0.0 {
                r.push(c / q);
            }
        }
    }
    r.retain(|t| *t > 1e-12 && *t < 1.0 - 1e-12);
    if r.len() == 2 && r[1] < r[0] {
        r.swap(0, 1);
    }
    r
}
