//! The rules of a sensible Eq. 12 that every candidate fit must keep.

use super::least_squares::eval;

/// Smallest ratio between two decay scales: closer terms are nearly collinear, and least
/// squares would pair them with huge opposite P's (a derivative in disguise, not Eq. 12).
pub(super) const MIN_SCALE_RATIO: f64 = 1.2;

/// Largest size of one signed term within the data, |P_i| e^{−A_min/c_i}, as a multiple of
/// the spread of the data's H1*: a term larger than that must be cancelled by another one.
pub(super) const MAX_TERM_SPREAD: f64 = 10.0;

/// Smallest ratio between the scales of two terms of opposite sign.
const MIN_OPPOSITE_RATIO: f64 = 2.0;

/// A term must reach this share of the data's H1* spread at two or more distinct amplitudes
/// of the data: a term felt at one point only fits that point, not the curve.
const SUPPORT_SHARE: f64 = 0.01;

/// How the P's of Eq. 12 are chosen ([`Fit`](super::Fit) says which fit the caller asked for).
///
/// The constraints of a *sensible* Eq. 12, applied to every candidate (docs/fitting.md):
/// - P_i of either sign (the paper puts no sign on them: a signed pair follows a plateau that
///   then falls, which a sum of decaying exponentials with P_i ≥ 0, always convex, cannot);
/// - non-increasing over the data's amplitude range (checked on a grid finer than c_i/4),
///   unless the data themselves rise there;
/// - no term larger than [`MAX_TERM_SPREAD`] × the spread of the data within their range
///   (this is what rules out huge P's that cancel each other or P0), scales at least
///   [`MIN_SCALE_RATIO`] apart, and terms of opposite sign at least [`MIN_OPPOSITE_RATIO`]
///   apart (closer, a signed pair is a derivative in disguise);
/// - every term felt (≥ [`SUPPORT_SHARE`] of the spread) at two or more data amplitudes.
///
/// A candidate whose unconstrained least-squares P's break a rule falls back to P_i ≥ 0
/// (every subset of terms, exact), which is always monotone; the scale search then simply
/// prefers the best candidate that keeps the rules.
#[derive(Debug, Clone)]
pub(super) struct Rules {
    /// Whether the fit must be non-increasing over [amin, amax] (false when the data rise).
    monotone: bool,
    amax: f64,
    amin: f64,
    spread: f64,
    /// The distinct data amplitudes, sorted.
    distinct: Vec<f64>,
    /// One-sided fit: the values the curve must not pass below, (A, H1*).
    pub(super) floor: Vec<(f64, f64)>,
}

impl Rules {
    pub(super) fn new(a: &[f64], h: &[f64], floor: Vec<(f64, f64)>) -> Self {
        let amin = a.iter().copied().fold(f64::INFINITY, f64::min);
        let amax = a.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let hmin = h.iter().copied().fold(f64::INFINITY, f64::min);
        let hmax = h.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let spread = if hmax > hmin {
            hmax - hmin
        } else {
            hmax.abs().max(1.0)
        };
        let mut order: Vec<usize> = (0..a.len()).collect();
        order.sort_by(|&i, &j| a[i].total_cmp(&a[j]));
        let mut distinct: Vec<f64> = order.iter().map(|&i| a[i]).collect();
        distinct.dedup();
        // The data rise when the upper boundary of the points, read from the largest amplitude
        // down, climbs by more than 2 % of the spread somewhere: then a monotone fit would
        // refuse what was measured.
        let mut best_above = f64::NEG_INFINITY;
        let mut rise = 0.0f64;
        for &i in order.iter().rev() {
            rise = rise.max(best_above - h[i]);
            best_above = best_above.max(h[i]);
        }
        Self {
            monotone: rise <= 0.02 * spread,
            amax,
            amin,
            spread,
            distinct,
            floor,
        }
    }

    /// Whether the P's `p` (P0 first) on scales `c` keep the rules; `signed` applies the rules
    /// that only signed terms can break.
    pub(super) fn keeps(&self, p: &[f64], c: &[f64], signed: bool) -> bool {
        let terms = || c.iter().zip(&p[1..]);
        for (&ci, &pi) in terms() {
            if pi == 0.0 {
                continue;
            }
            let at = |x: f64| pi.abs() * (-x / ci).exp();
            if at(self.amin) > MAX_TERM_SPREAD * self.spread {
                return false;
            }
            let felt = self
                .distinct
                .iter()
                .take_while(|&&x| at(x) >= SUPPORT_SHARE * self.spread)
                .count();
            if felt < 2 {
                return false;
            }
        }
        if signed {
            // Terms of opposite sign on nearby scales are a derivative in disguise.
            for (i, (&ci, &pi)) in terms().enumerate() {
                for (&cj, &pj) in terms().skip(i + 1) {
                    if pi * pj < 0.0 && (ci / cj).max(cj / ci) < MIN_OPPOSITE_RATIO {
                        return false;
                    }
                }
            }
            if self.monotone {
                // The curve may not climb by more than 1e-6 of the spread anywhere in the
                // range: n exponentials turn at most n − 1 times, on the scale of the
                // shortest c, so a grid c/16 apart sees every climb that size.
                let cmin = c.iter().copied().fold(f64::INFINITY, f64::min);
                let span = self.amax - self.amin;
                let n = ((16.0 * span / cmin).ceil() as usize).clamp(64, 4096);
                let mut low = f64::INFINITY;
                for k in 0..=n {
                    let v = eval(p, c, self.amin + span * k as f64 / n as f64);
                    if v > low + 1e-6 * self.spread {
                        return false;
                    }
                    low = low.min(v);
                }
            }
        }
        true
    }

    /// One-sided fit: raises P0 until the curve is nowhere below the floor.
    pub(super) fn lift(&self, p: &mut [f64], c: &[f64]) {
        let deficit = self
            .floor
            .iter()
            .map(|&(x, y)| y - eval(p, c, x))
            .fold(f64::NEG_INFINITY, f64::max);
        if deficit > 0.0 {
            p[0] += deficit;
        }
    }
}
