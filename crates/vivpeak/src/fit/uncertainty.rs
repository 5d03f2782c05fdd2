//! Standard errors and conditioning of a fit of Eq. 12.

use crate::aero::{AeroDamping, Envelope};
use nalgebra::DMatrix;

/// Standard errors of the fitted parameters and the conditioning of the fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Uncertainty {
    /// Standard error of P0 (`None` when there are no spare points: m ≤ 2n + 1).
    pub p0: Option<f64>,
    /// Standard errors (of P_i, of c_i) of each term, in the order of the envelope's terms.
    pub terms: Vec<(Option<f64>, Option<f64>)>,
    /// Condition number of the Jacobian with unit-norm columns (≥ 1; large: the parameters
    /// trade against each other and are ill-determined even where the curve is not).
    pub condition: f64,
    /// Some P_i or c_i has a standard error above its own size, or the condition number
    /// exceeds 1e8.
    pub ill_determined: bool,
}

/// Standard errors from the Jacobian of Eq. 12 in (P0, P_i, c_i) at the fit, with the
/// residual variance s² = RSS/(m − k), and the condition number of that Jacobian with its
/// columns scaled to unit norm (nalgebra's SVD).
pub(super) fn uncertainty(a: &[f64], h: &[f64], env: &Envelope) -> Uncertainty {
    let terms = env.terms();
    let k = 1 + 2 * terms.len();
    let m = a.len();
    let mut jac = DMatrix::zeros(m, k);
    for (i, &x) in a.iter().enumerate() {
        jac[(i, 0)] = 1.0;
        for (j, t) in terms.iter().enumerate() {
            let e = (-x / t.c).exp();
            jac[(i, 1 + 2 * j)] = e;
            jac[(i, 2 + 2 * j)] = t.p * x / (t.c * t.c) * e;
        }
    }
    let norms: Vec<f64> = (0..k).map(|j| jac.column(j).norm()).collect();
    let mut scaled = jac.clone();
    for (j, &nj) in norms.iter().enumerate() {
        if nj > 0.0 {
            scaled.column_mut(j).scale_mut(1.0 / nj);
        }
    }
    let sv = scaled.clone().svd(false, false).singular_values;
    let smax = sv.iter().copied().fold(0.0f64, f64::max);
    let smin = sv.iter().copied().fold(f64::INFINITY, f64::min);
    let condition = if smin > 0.0 {
        smax / smin
    } else {
        f64::INFINITY
    };
    let rss: f64 = a
        .iter()
        .zip(h)
        .map(|(&x, &y)| (env.h1(x) - y).powi(2))
        .sum();
    // Covariance of the scaled parameters, then back to the parameters' own units.
    let se: Vec<Option<f64>> = match (m > k, (scaled.transpose() * &scaled).try_inverse()) {
        (true, Some(inv)) => {
            let s2 = rss / (m - k) as f64;
            (0..k)
                .map(|j| {
                    let v = s2 * inv[(j, j)];
                    (v.is_finite() && v >= 0.0 && norms[j] > 0.0).then(|| v.sqrt() / norms[j])
                })
                .collect()
        }
        _ => vec![None; k],
    };
    let term_se: Vec<(Option<f64>, Option<f64>)> = (0..terms.len())
        .map(|j| (se[1 + 2 * j], se[2 + 2 * j]))
        .collect();
    let loose = terms
        .iter()
        .zip(&term_se)
        .any(|(t, (sp, sc))| sp.is_some_and(|e| e > t.p.abs()) || sc.is_some_and(|e| e > t.c));
    Uncertainty {
        p0: se[0],
        terms: term_se,
        condition,
        ill_determined: loose || condition > 1e8,
    }
}
