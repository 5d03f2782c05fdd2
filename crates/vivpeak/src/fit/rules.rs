//! The rules of a sensible Eq. 12 that every candidate fit must keep.

#[cfg(test)]
use super::least_squares::eval;
use super::lsi::{Constraint, MAX_UNKNOWNS};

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

/// The rules of a *sensible* Eq. 12 (docs/fitting.md), which the P's for fixed scales keep as
/// constraints of their least-squares solve ([`super::lsi`]), not as a filter after it:
/// - P_i of either sign (the paper puts no sign on them: a signed pair follows a plateau that
///   then falls, which a sum of decaying exponentials with P_i ≥ 0, always convex, cannot);
/// - non-increasing over the data's amplitude range, unless the data themselves rise there:
///   dH1*/dA ≤ 0 at the amplitudes where an unconstrained curve would climb, added one by one
///   (an exchange method) until it climbs nowhere on a grid finer than c_min/16;
/// - no term larger than [`MAX_TERM_SPREAD`] × the spread of the data within their range
///   (this is what rules out huge P's that cancel each other or P0): two linear bounds on
///   each P_i;
/// - every term felt (≥ [`SUPPORT_SHARE`] of the spread) at two or more data amplitudes, and
///   terms of opposite sign at least [`MIN_OPPOSITE_RATIO`] apart: these two cut the P's into
///   pieces (|P_i| ≥ τ_i is not convex), so each sign pattern the scales allow is one convex
///   problem, and the best of them is the answer (exact: the union of the pieces is the
///   feasible set);
/// - scales at least [`MIN_SCALE_RATIO`] apart (a rule of the scale search, not of the P's);
/// - for a one-sided fit, nowhere below its floor: each floor point is a constraint.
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

    /// Whether the P's `p` (P0 first) on scales `c` keep the rules, checked directly (the
    /// tests' independent check of what the constrained solve returns); `signed` applies the
    /// rules that only signed terms can break.
    #[cfg(test)]
    pub(super) fn keeps(&self, p: &[f64], c: &[f64], signed: bool) -> bool {
        let terms = || c.iter().zip(&p[1..]);
        for (&ci, &pi) in terms() {
            if pi == 0.0 {
                continue;
            }
            let at = |x: f64| pi.abs() * (-x / ci).exp();
            if at(self.amin) > MAX_TERM_SPREAD * self.spread * (1.0 + 1e-9) {
                return false;
            }
            let felt = self
                .distinct
                .iter()
                .take_while(|&&x| at(x) >= SUPPORT_SHARE * self.spread * (1.0 - 1e-9))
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

    /// The constraints of scales `c` that hold whatever the signs of the P's: the term-size
    /// bounds |P_i| e^{−A_min/c_i} ≤ [`MAX_TERM_SPREAD`] × spread, and the floor of a
    /// one-sided fit, H1*(x) ≥ y at each floor point. Unknowns (P0, P1..Pn).
    pub(super) fn base_constraints(&self, c: &[f64]) -> Vec<Constraint> {
        let mut out = Vec::with_capacity(2 * c.len() + self.floor.len());
        for (i, &ci) in c.iter().enumerate() {
            let bound = MAX_TERM_SPREAD * self.spread * (self.amin / ci).exp();
            for sign in [1.0, -1.0] {
                let mut row = [0.0; MAX_UNKNOWNS];
                row[i + 1] = -sign;
                out.push(Constraint { row, rhs: -bound });
            }
        }
        for &(x, y) in &self.floor {
            out.push(Constraint {
                row: basis_row(c, x),
                rhs: y,
            });
        }
        out
    }

    /// The smallest |P_i| at which term i of scale `ci` is felt at two data amplitudes:
    /// |P_i| e^{−x₂/c_i} ≥ [`SUPPORT_SHARE`] × spread, x₂ the second smallest distinct one
    /// (the terms decay, so the two smallest amplitudes feel them most).
    pub(super) fn felt_threshold(&self, ci: f64) -> f64 {
        let x2 = self.distinct.get(1).copied().unwrap_or(self.amax);
        SUPPORT_SHARE * self.spread * (x2 / ci).exp()
    }

    /// Whether P's `p` on scales `c` keep the two sign rules (every term felt at two data
    /// amplitudes, opposite signs far enough apart), to the rounding of a solve on their
    /// boundary.
    pub(super) fn signs_ok(&self, p: &[f64], c: &[f64]) -> bool {
        let felt = c
            .iter()
            .zip(&p[1..])
            .all(|(&ci, &pi)| pi.abs() >= self.felt_threshold(ci) * (1.0 - 1e-9));
        felt && opposite_ok(p, c)
    }

    /// Sign patterns of the n terms (+1 or −1 each) that the opposite-sign rule allows on
    /// scales `c`.
    pub(super) fn sign_patterns(&self, c: &[f64]) -> Vec<Vec<f64>> {
        let n = c.len();
        (0..1u32 << n)
            .map(|mask| {
                (0..n)
                    .map(|i| if mask >> i & 1 == 1 { -1.0 } else { 1.0 })
                    .collect::<Vec<f64>>()
            })
            .filter(|s| {
                let mut p = vec![0.0];
                p.extend(s);
                opposite_ok(&p, c)
            })
            .collect()
    }

    /// Whether the monotone rule applies (the data do not rise).
    pub(super) fn monotone(&self) -> bool {
        self.monotone
    }

    /// Where the curve of P's `p` on scales `c` climbs within the data's range: the maxima
    /// of dH1*/dA (bracketed on a grid c_min/16 apart, then found by golden section) where
    /// it exceeds a climb of 1e-7 of the spread over the whole range. Empty when every
    /// P_i ≥ 0 (a sum of decaying exponentials never climbs).
    pub(super) fn climbs(&self, p: &[f64], c: &[f64]) -> Vec<f64> {
        if p[1..].iter().all(|&v| v >= 0.0) {
            return Vec::new();
        }
        let cmin = c.iter().copied().fold(f64::INFINITY, f64::min);
        let span = self.amax - self.amin;
        // The slope varies on the scale of c_min, and its positive tip may be a fraction of
        // it wide: a grid c_min/16 apart brackets each of its (at most n − 1) maxima, which
        // the golden section below then finds exactly (c_min/4 missed a tip 0.15 c_min wide
        // climbing 5.7e-4 of the spread: the property test below caught it).
        let n = ((16.0 * span / cmin).ceil() as usize).clamp(64, 4096);
        let step = span / n as f64;
        // dH1*/dA = −Σ P_i/c_i e^{−x/c_i}, each exponential stepped by its ratio (no exp per
        // grid point).
        let mut e: Vec<f64> = c.iter().map(|&ci| (-self.amin / ci).exp()).collect();
        let ratio: Vec<f64> = c.iter().map(|&ci| (-step / ci).exp()).collect();
        // A slope that would climb 1e-7 of the spread over the whole range (Rules::keeps
        // allows a climb of 1e-6 of it).
        let tol = 1e-7 * self.spread / span.max(f64::MIN_POSITIVE);
        let mut slope = Vec::with_capacity(n + 1);
        for _ in 0..=n {
            let d: f64 = -c
                .iter()
                .zip(&p[1..])
                .zip(&e)
                .map(|((ci, pi), ei)| pi / ci * ei)
                .sum::<f64>();
            slope.push(d);
            e.iter_mut().zip(&ratio).for_each(|(ei, r)| *ei *= r);
        }
        let at = |j: usize| {
            if j == n {
                self.amax
            } else {
                self.amin + step * j as f64
            }
        };
        let slope_at = |x: f64| -> f64 {
            -c.iter()
                .zip(&p[1..])
                .map(|(ci, pi)| pi / ci * (-x / ci).exp())
                .sum::<f64>()
        };
        (0..=n)
            .filter(|&j| {
                slope[j] > tol
                    && (j == 0 || slope[j] >= slope[j - 1])
                    && (j == n || slope[j] >= slope[j + 1])
            })
            .map(|j| {
                // The largest slope itself, between the grid's neighbours (golden section):
                // a constraint there keeps the curve from climbing between grid points too.
                let (mut l, mut r) = (at(j.saturating_sub(1)), at((j + 1).min(n)));
                const G: f64 = 0.618_033_988_749_894_9;
                for _ in 0..40 {
                    let (m1, m2) = (r - G * (r - l), l + G * (r - l));
                    if slope_at(m1) >= slope_at(m2) {
                        r = m2;
                    } else {
                        l = m1;
                    }
                }
                0.5 * (l + r)
            })
            .collect()
    }
}

/// The row of Eq. 12's basis (1, e^{−x/c_1}, …) at amplitude `x`.
pub(super) fn basis_row(c: &[f64], x: f64) -> [f64; MAX_UNKNOWNS] {
    let mut row = [0.0; MAX_UNKNOWNS];
    row[0] = 1.0;
    for (i, &ci) in c.iter().enumerate() {
        row[i + 1] = (-x / ci).exp();
    }
    row
}

/// The constraint −dH1*/dA ≥ 0 at amplitude `x` on scales `c`, scaled by c_min (so its
/// entries are of the size of the basis').
pub(super) fn falling_at(c: &[f64], x: f64) -> Constraint {
    let cmin = c.iter().copied().fold(f64::INFINITY, f64::min);
    let mut row = [0.0; MAX_UNKNOWNS];
    for (i, &ci) in c.iter().enumerate() {
        row[i + 1] = cmin / ci * (-x / ci).exp();
    }
    Constraint { row, rhs: 0.0 }
}

/// The opposite-sign rule: two terms of opposite sign at least [`MIN_OPPOSITE_RATIO`] apart.
fn opposite_ok(p: &[f64], c: &[f64]) -> bool {
    let terms = || c.iter().zip(&p[1..]);
    for (i, (&ci, &pi)) in terms().enumerate() {
        for (&cj, &pj) in terms().skip(i + 1) {
            if pi * pj < 0.0 && (ci / cj).max(cj / ci) < MIN_OPPOSITE_RATIO {
                return false;
            }
        }
    }
    true
}
