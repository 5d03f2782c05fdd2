//! Points on the upper envelope of H1* from test data, and the fit of Eq. 12 (and of the
//! van der Pol polynomial) to them.
//!
//! Each steady amplitude A measured at Scruton number Sc gives one point
//! H1*(A) = Sc·B/(2πD) (Eq. 11); a peak amplitude over all Ur is a point on H1*max itself.
//!
//! The fit of Eq. 12 uses variable projection: for fixed decay scales c_i the P's are linear
//! and are solved exactly by least squares, so the search runs over the n scales alone, on a
//! log-spaced grid (every start is tried, so the answer does not depend on luck) followed by
//! a Levenberg–Marquardt polish. With at most three nonlinear parameters a hand-written LM
//! is shorter and faster than wrapping a general crate; the linear solves use nalgebra's SVD.

use crate::aero::{AeroDamping, Curve, Envelope, Family, Term, UpperEnvelope, VanDerPol};
use crate::error::{Error, Result};
use crate::response::SteadySolver;
use crate::section::Section;
use nalgebra::{DMatrix, DVector};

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

/// How many exponential terms of Eq. 12 to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Terms {
    /// Exactly this many (1 to 3).
    Fixed(usize),
    /// The number with the smallest corrected Akaike information criterion (AICc), among those
    /// the data can support.
    Auto,
}

/// The result of fitting Eq. 12.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeFit {
    /// The fitted envelope, carrying the data's amplitude range.
    pub envelope: Envelope,
    /// RMS residual in H1*.
    pub rms_h1: f64,
    /// RMS error of the amplitudes the fit predicts at the points' damping levels.
    pub rms_amplitude: f64,
    /// Largest relative error of a predicted amplitude.
    pub max_relative_amplitude: f64,
    /// The amplitude range [min, max] of the data.
    pub amplitude_range: (f64, f64),
    /// AICc of every candidate number of terms tried, (n, AICc).
    pub criterion: Vec<(usize, f64)>,
    /// Largest amount by which the fit passes below a data point, with that point's amplitude
    /// (A, H1*data − H1*fit); `None` when the fit is on or above every point.
    pub undershoot: Option<(f64, f64)>,
    /// Amplitude predicted by the fit at each point's level, in the order of the points.
    pub predicted: Vec<f64>,
    /// Which fit this is.
    pub fit: Fit,
    /// Standard errors and conditioning of the parameters.
    pub uncertainty: Uncertainty,
}

/// The result of fitting the van der Pol polynomial H1* = c0 + c2 A² to the same points.
#[derive(Debug, Clone, PartialEq)]
pub struct VanDerPolFit {
    /// The fitted model.
    pub model: VanDerPol,
    /// RMS residual in H1*.
    pub rms_h1: f64,
}

fn check_points(points: &[EnvelopePoint]) -> Result<(Vec<f64>, Vec<f64>)> {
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

/// Least-squares P's for fixed scales `c`: returns (P0, P1..Pn, residual sum of squares).
///
/// Modified Gram–Schmidt QR with one re-orthogonalisation pass, written out for the at most
/// four columns of Eq. 12: the grid search calls this hundreds of times per fit, and a general
/// dense solver spends more time allocating than computing at this size. A column that is
/// (numerically) a combination of the others makes the problem singular: `None`, and the
/// grid point is skipped.
fn unconstrained_solve(a: &[f64], h: &[f64], c: &[f64]) -> Option<(Vec<f64>, f64)> {
    let m = a.len();
    let k = c.len() + 1;
    let mut q = vec![0.0; m * k];
    for i in 0..m {
        q[i] = 1.0;
        for (j, cj) in c.iter().enumerate() {
            q[(j + 1) * m + i] = (-a[i] / cj).exp();
        }
    }
    let mut r = [[0.0f64; 4]; 4];
    for j in 0..k {
        let norm0 = q[j * m..(j + 1) * m]
            .iter()
            .map(|x| x * x)
            .sum::<f64>()
            .sqrt();
        for _pass in 0..2 {
            for l in 0..j {
                let dot: f64 = (0..m).map(|i| q[l * m + i] * q[j * m + i]).sum();
                r[l][j] += dot;
                for i in 0..m {
                    q[j * m + i] -= dot * q[l * m + i];
                }
            }
        }
        let norm = q[j * m..(j + 1) * m]
            .iter()
            .map(|x| x * x)
            .sum::<f64>()
            .sqrt();
        if !norm.is_finite() || norm <= 1e-7 * norm0 {
            return None;
        }
        r[j][j] = norm;
        for i in 0..m {
            q[j * m + i] /= norm;
        }
    }
    // Qᵀh, then back substitution.
    let qth: Vec<f64> = (0..k)
        .map(|j| (0..m).map(|i| q[j * m + i] * h[i]).sum())
        .collect();
    let mut p = vec![0.0; k];
    for j in (0..k).rev() {
        let s: f64 = (j + 1..k).map(|l| r[j][l] * p[l]).sum();
        p[j] = (qth[j] - s) / r[j][j];
    }
    let rss = h.iter().map(|x| x * x).sum::<f64>() - qth.iter().map(|x| x * x).sum::<f64>();
    // The shortcut ‖h‖² − ‖Qᵀh‖² loses digits when the fit is nearly exact: recompute then.
    let rss = if rss > 1e-8 * h.iter().map(|x| x * x).sum::<f64>() {
        rss
    } else {
        a.iter()
            .zip(h)
            .map(|(&ai, &hi)| {
                let f = p[0]
                    + c.iter()
                        .zip(&p[1..])
                        .map(|(cj, pj)| pj * (-ai / cj).exp())
                        .sum::<f64>();
                (f - hi) * (f - hi)
            })
            .sum()
    };
    (rss.is_finite() && p.iter().all(|x| x.is_finite())).then_some((p, rss.max(0.0)))
}

/// Smallest ratio between two decay scales: closer terms are nearly collinear, and least
/// squares would pair them with huge opposite P's (a derivative in disguise, not Eq. 12).
const MIN_SCALE_RATIO: f64 = 1.2;

/// Largest size of one signed term within the data, |P_i| e^{−A_min/c_i}, as a multiple of
/// the spread of the data's H1*: a term larger than that must be cancelled by another one.
const MAX_TERM_SPREAD: f64 = 10.0;

/// Smallest ratio between the scales of two terms of opposite sign.
const MIN_OPPOSITE_RATIO: f64 = 2.0;

/// A term must reach this share of the data's H1* spread at two or more distinct amplitudes
/// of the data: a term felt at one point only fits that point, not the curve.
const SUPPORT_SHARE: f64 = 0.01;

/// How the P's of Eq. 12 are chosen ([`Fit`] says which fit the caller asked for).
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
struct Rules {
    /// Whether the fit must be non-increasing over [amin, amax] (false when the data rise).
    monotone: bool,
    amax: f64,
    amin: f64,
    spread: f64,
    /// The distinct data amplitudes, sorted.
    distinct: Vec<f64>,
    /// One-sided fit: the values the curve must not pass below, (A, H1*).
    floor: Vec<(f64, f64)>,
}

impl Rules {
    fn new(a: &[f64], h: &[f64], floor: Vec<(f64, f64)>) -> Self {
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
    fn keeps(&self, p: &[f64], c: &[f64], signed: bool) -> bool {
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
    fn lift(&self, p: &mut [f64], c: &[f64]) {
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

/// One-sided least squares for fixed scales by an active set: from the least-squares P's
/// `p`, the floor point furthest above the curve becomes an equality constraint, the P's of
/// the terms `p` uses are solved again with every constraint so far (the KKT system of
/// equality-constrained least squares), and so on while fewer constraints than P's are
/// active. What is left below the floor (if anything) the caller lifts away with P0. `None`
/// when a system is singular.
fn touch_floor(
    a: &[f64],
    h: &[f64],
    c: &[f64],
    p: &[f64],
    floor: &[(f64, f64)],
) -> Option<Vec<f64>> {
    let cols: Vec<usize> = std::iter::once(0)
        .chain((1..p.len()).filter(|&j| p[j] != 0.0))
        .collect();
    let k = cols.len();
    let basis = |x: f64, j: usize| if j == 0 { 1.0 } else { (-x / c[j - 1]).exp() };
    let scale = h.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let mut q = p.to_vec();
    let mut active: Vec<usize> = Vec::new();
    loop {
        let (worst, deficit) = floor
            .iter()
            .enumerate()
            .map(|(i, &(x, y))| (i, y - eval(&q, c, x)))
            .max_by(|u, v| u.1.total_cmp(&v.1))?;
        if deficit <= 1e-12 * scale || active.contains(&worst) || active.len() + 1 >= k {
            return Some(q);
        }
        active.push(worst);
        let na = active.len();
        let mut m = DMatrix::zeros(k + na, k + na);
        let mut rhs = DVector::zeros(k + na);
        for (&x, &y) in a.iter().zip(h) {
            for (r, &jr) in cols.iter().enumerate() {
                let br = basis(x, jr);
                rhs[r] += br * y;
                for (s, &js) in cols.iter().enumerate() {
                    m[(r, s)] += br * basis(x, js);
                }
            }
        }
        for (i, &f) in active.iter().enumerate() {
            let (x, y) = floor[f];
            for (r, &jr) in cols.iter().enumerate() {
                m[(k + i, r)] = basis(x, jr);
                m[(r, k + i)] = basis(x, jr);
            }
            rhs[k + i] = y;
        }
        let sol = m.lu().solve(&rhs)?;
        if sol.iter().any(|v| !v.is_finite()) {
            return None;
        }
        q = vec![0.0; p.len()];
        for (r, &j) in cols.iter().enumerate() {
            q[j] = sol[r];
        }
    }
}

/// Eq. 12 with P's `p` (P0 first) and scales `c`, at `x`.
fn eval(p: &[f64], c: &[f64], x: f64) -> f64 {
    p[0] + c
        .iter()
        .zip(&p[1..])
        .map(|(ci, pi)| pi * (-x / ci).exp())
        .sum::<f64>()
}

/// The P's for fixed scales `c` under the [`Rules`]: the unconstrained least-squares P's when
/// they keep the rules, else the best P_i ≥ 0 solution (every subset of terms: exact, and
/// cheap at this size); for a one-sided fit, then lifted onto the floor. Returns the P's and
/// the residual sum of squares of what is returned.
fn linear_solve(a: &[f64], h: &[f64], c: &[f64], rules: &Rules) -> Option<(Vec<f64>, f64)> {
    let finish = |mut p: Vec<f64>, rss: f64| {
        if rules.floor.is_empty() {
            return Some((p, rss));
        }
        // The closest curve of these terms that touches the floor where the fit passes
        // furthest below it, if it keeps the rules; else the fit itself, lifted.
        if let Some(q) = touch_floor(a, h, c, &p, &rules.floor) {
            let signed = q[1..].iter().any(|&x| x < 0.0);
            if rules.keeps(&q, c, signed) {
                p = q;
            }
        }
        rules.lift(&mut p, c);
        let rss = a
            .iter()
            .zip(h)
            .map(|(&x, &y)| (eval(&p, c, x) - y).powi(2))
            .sum::<f64>();
        rss.is_finite().then_some((p, rss))
    };
    if let Some((p, rss)) = unconstrained_solve(a, h, c) {
        let signed = p[1..].iter().any(|&x| x < 0.0);
        if rules.keeps(&p, c, signed) {
            return finish(p, rss);
        }
    }
    let n = c.len();
    let mut best: Option<(Vec<f64>, f64)> = None;
    // The full set was tried above: under the same rules it cannot pass here either.
    for mask in (1u32..(1 << n) - 1).rev() {
        let kept: Vec<usize> = (0..n).filter(|i| mask >> i & 1 == 1).collect();
        let sub: Vec<f64> = kept.iter().map(|&i| c[i]).collect();
        let Some((p, rss)) = unconstrained_solve(a, h, &sub) else {
            continue;
        };
        if p[1..].iter().all(|&x| x >= 0.0)
            && rules.keeps(&p, &sub, false)
            && best.as_ref().is_none_or(|b| rss < b.1)
        {
            let mut full = vec![0.0; n + 1];
            full[0] = p[0];
            for (k, &i) in kept.iter().enumerate() {
                full[i + 1] = p[k + 1];
            }
            best = Some((full, rss));
        }
    }
    match best {
        Some((p, rss)) => finish(p, rss),
        None => {
            // No term keeps the rules: the constant alone (P0 = the mean).
            let mean = h.iter().sum::<f64>() / h.len() as f64;
            let mut p = vec![0.0; n + 1];
            p[0] = mean;
            let rss = h.iter().map(|y| (y - mean).powi(2)).sum();
            finish(p, rss)
        }
    }
}

fn projected_residuals(a: &[f64], h: &[f64], theta: &[f64], rules: &Rules) -> Option<Vec<f64>> {
    let mut sorted = theta.to_vec();
    sorted.sort_by(f64::total_cmp);
    if sorted
        .windows(2)
        .any(|w| w[1] - w[0] < MIN_SCALE_RATIO.ln())
    {
        return None;
    }
    let c: Vec<f64> = theta.iter().map(|t| t.exp()).collect();
    let (p, _) = linear_solve(a, h, &c, rules)?;
    Some(
        a.iter()
            .zip(h)
            .map(|(&ai, &hi)| eval(&p, &c, ai) - hi)
            .collect(),
    )
}

/// Levenberg–Marquardt on the log-scales θ = ln c of the projected problem, finite-difference
/// Jacobian, θ kept inside [lo, hi].
fn polish(a: &[f64], h: &[f64], mut theta: Vec<f64>, lo: f64, hi: f64, rules: &Rules) -> Vec<f64> {
    let n = theta.len();
    let rss = |t: &[f64]| {
        projected_residuals(a, h, t, rules).map_or(f64::INFINITY, |r| r.iter().map(|x| x * x).sum())
    };
    let mut f = rss(&theta);
    let mut mu = 1e-3;
    for _ in 0..50 {
        let Some(r) = projected_residuals(a, h, &theta, rules) else {
            break;
        };
        let step = 1e-6;
        let mut jac = DMatrix::zeros(a.len(), n);
        for j in 0..n {
            let mut tp = theta.clone();
            let mut tm = theta.clone();
            tp[j] += step;
            tm[j] -= step;
            let (Some(rp), Some(rm)) = (
                projected_residuals(a, h, &tp, rules),
                projected_residuals(a, h, &tm, rules),
            ) else {
                return theta;
            };
            for i in 0..a.len() {
                jac[(i, j)] = (rp[i] - rm[i]) / (2.0 * step);
            }
        }
        let rv = DVector::from_vec(r);
        let jtj = jac.transpose() * &jac;
        let g = jac.transpose() * rv;
        let mut improved = false;
        for _ in 0..20 {
            let mut lhs = jtj.clone();
            for j in 0..n {
                lhs[(j, j)] += mu * (jtj[(j, j)] + 1e-12);
            }
            let Some(delta) = lhs.lu().solve(&(-&g)) else {
                break;
            };
            let cand: Vec<f64> = theta
                .iter()
                .zip(delta.iter())
                .map(|(t, d)| (t + d).clamp(lo, hi))
                .collect();
            let fc = rss(&cand);
            if fc < f {
                let rel = (f - fc) / f.max(f64::MIN_POSITIVE);
                theta = cand;
                f = fc;
                mu = (mu * 0.3).max(1e-12);
                improved = true;
                if rel < 1e-10 {
                    return theta;
                }
                break;
            }
            mu *= 10.0;
        }
        if !improved {
            break;
        }
    }
    theta
}

/// Best scales for `n` terms: every point of a log-spaced grid of ordered scale tuples is
/// tried, the best few are polished, and the best polished one is returned with its RSS.
fn best_scales(
    a: &[f64],
    h: &[f64],
    n: usize,
    (lo, hi): (f64, f64),
    rules: &Rules,
) -> Option<(Vec<f64>, f64)> {
    let grid_len = match n {
        1 => 60,
        2 => 28,
        _ => 12,
    };
    let grid: Vec<f64> = (0..grid_len)
        .map(|i| lo + (hi - lo) * i as f64 / (grid_len - 1) as f64)
        .collect();
    // Strictly increasing index tuples (c1 < c2 < …: the terms are interchangeable).
    let mut starts: Vec<(f64, Vec<f64>)> = Vec::new();
    for idx in increasing_tuples(grid_len, n) {
        let theta: Vec<f64> = idx.iter().map(|&i| grid[i]).collect();
        let c: Vec<f64> = theta.iter().map(|t| t.exp()).collect();
        if let Some((_, rss)) = linear_solve(a, h, &c, rules) {
            starts.push((rss, theta));
        }
    }
    starts.sort_by(|x, y| x.0.total_cmp(&y.0));
    starts
        .into_iter()
        .take(3)
        .map(|(_, t)| {
            let t = polish(a, h, t, lo, hi, rules);
            let c: Vec<f64> = t.iter().map(|x| x.exp()).collect();
            let rss = linear_solve(a, h, &c, rules).map_or(f64::INFINITY, |s| s.1);
            (c, rss)
        })
        .min_by(|x, y| x.1.total_cmp(&y.1))
}

/// All strictly increasing `n`-tuples of indices below `len`, in lexicographic order.
fn increasing_tuples(len: usize, n: usize) -> Vec<Vec<usize>> {
    if n == 0 {
        return vec![Vec::new()];
    }
    let mut out = Vec::new();
    for t in increasing_tuples(len, n - 1) {
        let from = t.last().map_or(0, |&l| l + 1);
        for i in from..len {
            let mut u = t.clone();
            u.push(i);
            out.push(u);
        }
    }
    out
}

fn envelope_from(a: &[f64], h: &[f64], c: &[f64], rules: &Rules) -> Result<Envelope> {
    let (p, _) = linear_solve(a, h, c, rules)
        .ok_or_else(|| Error::Fit("singular least-squares problem".into()))?;
    // A term held at P = 0 (by the P_i ≥ 0 fallback) has no scale worth reporting: leave it out.
    let mut terms: Vec<Term> = c
        .iter()
        .zip(&p[1..])
        .filter(|(_, &p)| p != 0.0)
        .map(|(&c, &p)| Term { p, c })
        .collect();
    terms.sort_by(|x, y| x.c.total_cmp(&y.c));
    Envelope::new(p[0], terms)
}

/// Which Eq. 12 fit (the case file's `[aero] fit`, a contract key).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Fit {
    /// Least squares in H1* at the envelope points, under the [`Rules`] (the default).
    #[default]
    LeastSquares,
    /// The fit closest to the data that is nowhere below the upper boundary of the curves
    /// nor below any peak or steady point within the data's amplitude range (checked on a
    /// fine grid): the envelope model is then conservative against the DF model.
    OneSided,
}

impl Fit {
    /// The name used in the case file and the JSON.
    pub fn name(self) -> &'static str {
        match self {
            Fit::LeastSquares => "least-squares",
            Fit::OneSided => "one-sided",
        }
    }
}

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

/// Fits Eq. 12 to envelope points by least squares (see [`fit_envelope_with`]).
///
/// The Marra et al. (2015) peaks of a B/D = 4 rectangle, each a point of H1*max (Eq. 11),
/// fitted with two terms; every measured peak comes back within 3 %:
///
/// ```
/// use vivpeak::fit::{fit_envelope, peak_points, Terms};
/// use vivpeak::section::Section;
///
/// let section = Section::new(0.3, 0.075)?; // B, D in m
/// let peaks = [(1.9, 0.06545), (3.3, 0.06079), (6.0, 0.05083), (8.7, 0.04642), (13.0, 0.03862),
///              (21.7, 0.0295), (38.7, 0.01975), (54.4, 0.01415), (78.1, 0.011)]; // (Sc, A)
/// let fit = fit_envelope(&peak_points(&section, &peaks), Terms::Fixed(2))?;
/// assert!(fit.max_relative_amplitude < 0.03);
/// assert_eq!(fit.envelope.terms().len(), 2);
/// # Ok::<(), vivpeak::Error>(())
/// ```
pub fn fit_envelope(points: &[EnvelopePoint], terms: Terms) -> Result<EnvelopeFit> {
    fit_envelope_with(points, terms, Fit::LeastSquares, None)
}

/// Fits Eq. 12 to envelope points: the kind of fit `fit`; for [`Fit::OneSided`], `boundary`
/// is the upper boundary of the family the points came from (if any), which the curve must
/// not pass below anywhere within the data's amplitude range.
pub fn fit_envelope_with(
    points: &[EnvelopePoint],
    terms: Terms,
    fit: Fit,
    boundary: Option<&UpperEnvelope>,
) -> Result<EnvelopeFit> {
    let (a, h) = check_points(points)?;
    let m = a.len();
    let amin = a.iter().copied().fold(f64::INFINITY, f64::min);
    let amax = a.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    // Decay scales much below the data's spacing or far above its range are indistinguishable
    // from a step or from the constant P0.
    let lo = ((amax - amin) / 200.0).max(amax * 1e-4).ln();
    let hi = (20.0 * amax).ln();
    let candidates: Vec<usize> = match terms {
        Terms::Fixed(n) if (1..=3).contains(&n) => {
            if m < 2 * n + 1 {
                return Err(Error::Fit(format!(
                    "{n} term(s) of Eq. 12 have {} parameters but there are only {m} points",
                    2 * n + 1
                )));
            }
            vec![n]
        }
        Terms::Fixed(n) => {
            return Err(Error::Fit(format!("number of terms {n} must be 1, 2 or 3")))
        }
        Terms::Auto => (1..=3).filter(|&n| m >= 2 * n + 3).collect(),
    };
    if candidates.is_empty() {
        return Err(Error::Fit(format!(
            "{m} points are too few to choose the number of terms (need 5)"
        )));
    }
    let floor = match fit {
        Fit::LeastSquares => Vec::new(),
        Fit::OneSided => floor_points(&a, &h, boundary, (amin, amax), 512),
    };
    let rules = Rules::new(&a, &h, floor);
    let mut criterion = Vec::new();
    let mut best: Option<(f64, Vec<f64>)> = None;
    for &n in &candidates {
        let (c, rss) = best_scales(&a, &h, n, (lo, hi), &rules)
            .ok_or_else(|| Error::Fit("no start converged".into()))?;
        let k = (2 * n + 1) as f64;
        let mf = m as f64;
        let rss_floor = rss.max(1e-300 * mf);
        // AICc needs m > k + 1; with fewer points a fixed n is taken without a criterion.
        let aicc = (mf - k - 1.0 > 0.0)
            .then(|| mf * (rss_floor / mf).ln() + 2.0 * k + 2.0 * k * (k + 1.0) / (mf - k - 1.0));
        if let Some(v) = aicc {
            criterion.push((n, v));
        }
        let value = aicc.unwrap_or(f64::INFINITY);
        if best.as_ref().is_none_or(|(b, _)| value < *b) {
            best = Some((value, c));
        }
    }
    let (_, c) = best.expect("at least one candidate");
    let mut envelope = envelope_from(&a, &h, &c, &rules)?;
    if fit == Fit::OneSided {
        // The floor was sampled on a grid; between its samples the curve may still dip below
        // the boundary: find the largest dip exactly and lift by what is left.
        let at_points = a
            .iter()
            .zip(&h)
            .map(|(&x, &y)| y - envelope.h1(x))
            .fold(0.0f64, f64::max);
        let deficit = boundary
            .map_or(0.0, |b| largest_deficit(&envelope, b, (amin, amax)))
            .max(at_points);
        if deficit > 0.0 {
            envelope = Envelope::new(envelope.p0() + deficit, envelope.terms().to_vec())?;
        }
    }
    let envelope = envelope.with_data_range(amin, amax);
    let rms_h1 = (a
        .iter()
        .zip(&h)
        .map(|(&x, &y)| (envelope.h1(x) - y).powi(2))
        .sum::<f64>()
        / m as f64)
        .sqrt();
    // A handful of levels: a coarse sub-grid (the sweep's refined one would cost more to
    // build than the whole fit).
    let solver = SteadySolver::with_sub_grid(
        &envelope,
        crate::aero::SubGrid {
            initial: 64,
            max: 64,
        },
    )?;
    let predicted: Vec<f64> = h.iter().map(|&y| solver.peak(y).amplitude).collect();
    let rms_amplitude = (predicted
        .iter()
        .zip(&a)
        .map(|(p, x)| (p - x).powi(2))
        .sum::<f64>()
        / m as f64)
        .sqrt();
    let max_relative_amplitude = predicted
        .iter()
        .zip(&a)
        .map(|(p, x)| ((p - x) / x).abs())
        .fold(0.0, f64::max);
    let undershoot = a
        .iter()
        .zip(&h)
        .map(|(&x, &y)| (x, y - envelope.h1(x)))
        .filter(|d| d.1 > 1e-9 * (1.0 + d.1.abs()))
        .max_by(|x, y| x.1.total_cmp(&y.1));
    let uncertainty = uncertainty(&a, &h, &envelope);
    Ok(EnvelopeFit {
        envelope,
        rms_h1,
        rms_amplitude,
        max_relative_amplitude,
        amplitude_range: (amin, amax),
        criterion,
        undershoot,
        predicted,
        fit,
        uncertainty,
    })
}

/// What a one-sided fit must not pass below: every data point, and the upper boundary of
/// the family sampled at `n` amplitudes across the data's range (where a curve covers them).
fn floor_points(
    a: &[f64],
    h: &[f64],
    boundary: Option<&UpperEnvelope>,
    (amin, amax): (f64, f64),
    n: usize,
) -> Vec<(f64, f64)> {
    let mut floor: Vec<(f64, f64)> = a.iter().copied().zip(h.iter().copied()).collect();
    if let Some(b) = boundary {
        floor.extend(
            (0..n)
                .map(|k| amin + (amax - amin) * k as f64 / (n - 1) as f64)
                .map(|x| (x, b.h1(x)))
                .filter(|p| p.1.is_finite()),
        );
    }
    floor
}

/// The largest b(A) − H1*max(A) over [lo, hi] where the boundary b is defined: between two
/// breaks of b (its knots and crossings) both are smooth, so 16 samples per interval and a
/// golden-section search around the largest find the maximum to rounding.
fn largest_deficit(env: &Envelope, b: &UpperEnvelope, (lo, hi): (f64, f64)) -> f64 {
    let d = |x: f64| {
        let v = b.h1(x) - env.h1(x);
        if v.is_finite() {
            v
        } else {
            f64::NEG_INFINITY
        }
    };
    let mut xs: Vec<f64> = b
        .monotone_breaks()
        .into_iter()
        .filter(|&x| x > lo && x < hi)
        .collect();
    xs.push(lo);
    xs.push(hi);
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    let mut worst = f64::NEG_INFINITY;
    for w in xs.windows(2) {
        let (x0, x1) = (w[0], w[1]);
        let step = (x1 - x0) / 16.0;
        let (k, v) = (0..=16usize)
            .map(|k| (k, d(x0 + step * k as f64)))
            .max_by(|p, q| p.1.total_cmp(&q.1))
            .expect("17 samples");
        worst = worst.max(v);
        let (mut l, mut r) = (
            x0 + step * k.saturating_sub(1) as f64,
            x0 + step * (k + 1).min(16) as f64,
        );
        const G: f64 = 0.618_033_988_749_894_9;
        for _ in 0..60 {
            let (m1, m2) = (r - G * (r - l), l + G * (r - l));
            if d(m1) >= d(m2) {
                r = m2;
            } else {
                l = m1;
            }
        }
        worst = worst.max(d(0.5 * (l + r)));
    }
    worst
}

/// Standard errors from the Jacobian of Eq. 12 in (P0, P_i, c_i) at the fit, with the
/// residual variance s² = RSS/(m − k), and the condition number of that Jacobian with its
/// columns scaled to unit norm (nalgebra's SVD).
fn uncertainty(a: &[f64], h: &[f64], env: &Envelope) -> Uncertainty {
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

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn pts(e: &Envelope, a: &[f64]) -> Vec<EnvelopePoint> {
        a.iter()
            .map(|&x| EnvelopePoint {
                amplitude: x,
                h1: e.h1(x),
                source: Source::Peak { scruton: 0.0 },
            })
            .collect()
    }

    #[test]
    fn recovers_an_exact_two_term_envelope() {
        let truth = Envelope::new(
            -0.6,
            vec![Term { p: 70.0, c: 0.006 }, Term { p: 14.0, c: 0.03 }],
        )
        .unwrap();
        let a: Vec<f64> = (0..15).map(|i| 0.005 + 0.005 * i as f64).collect();
        let fit = fit_envelope(&pts(&truth, &a), Terms::Fixed(2)).unwrap();
        assert!(fit.rms_h1 < 1e-8, "rms {}", fit.rms_h1);
        let t = fit.envelope.terms();
        assert_relative_eq!(t[0].c, 0.006, max_relative = 1e-5);
        assert_relative_eq!(t[1].c, 0.03, max_relative = 1e-5);
        assert_relative_eq!(fit.envelope.p0(), -0.6, max_relative = 1e-4);
    }

    #[test]
    fn auto_prefers_one_term_for_one_term_data_and_two_for_two() {
        let one = Envelope::new(-0.2, vec![Term { p: 30.0, c: 0.015 }]).unwrap();
        let a: Vec<f64> = (0..12).map(|i| 0.005 + 0.006 * i as f64).collect();
        // Deterministic "noise" so that the extra terms of n = 2 cannot fit it away for free.
        let mut p = pts(&one, &a);
        for (i, q) in p.iter_mut().enumerate() {
            q.h1 += 0.01 * if i % 2 == 0 { 1.0 } else { -1.0 };
        }
        let fit = fit_envelope(&p, Terms::Auto).unwrap();
        assert_eq!(fit.envelope.terms().len(), 1, "{:?}", fit.criterion);
        let two = Envelope::new(
            -0.6,
            vec![Term { p: 70.0, c: 0.006 }, Term { p: 14.0, c: 0.03 }],
        )
        .unwrap();
        let mut p = pts(&two, &a);
        for (i, q) in p.iter_mut().enumerate() {
            q.h1 += 0.01 * if i % 2 == 0 { 1.0 } else { -1.0 };
        }
        let fit = fit_envelope(&p, Terms::Auto).unwrap();
        assert_eq!(fit.envelope.terms().len(), 2, "{:?}", fit.criterion);
    }

    #[test]
    fn van_der_pol_fit_recovers_its_polynomial() {
        let v = VanDerPol::new(20.0, 2000.0).unwrap();
        let p: Vec<EnvelopePoint> = [0.01, 0.02, 0.03, 0.04]
            .iter()
            .map(|&x| EnvelopePoint {
                amplitude: x,
                h1: v.h1(x),
                source: Source::Peak { scruton: 0.0 },
            })
            .collect();
        let f = fit_van_der_pol(&p).unwrap();
        assert_relative_eq!(f.model.h0, 20.0, max_relative = 1e-10);
        assert_relative_eq!(f.model.epsilon, 2000.0, max_relative = 1e-10);
    }

    #[test]
    fn steady_amplitudes_become_curves_per_ur() {
        let s = Section::new(0.3, 0.075).unwrap();
        let fam = steady_family(
            &s,
            &[
                (8.0, 10.0, 0.03),
                (8.0, 20.0, 0.02),
                (9.0, 5.0, 0.05),
                (9.0, 30.0, 0.01),
            ],
        )
        .unwrap();
        assert_eq!(fam.curves().len(), 2);
        assert_relative_eq!(fam.curves()[0].values()[0], s.damping_level(20.0));
        assert!(steady_family(&s, &[(8.0, 10.0, 0.03), (8.0, 20.0, 0.03)]).is_err());
    }

    /// A plateau that then falls (logistic), as H1*(A) identified from real sections often is:
    /// concave where it turns, which a sum of decaying exponentials with P_i ≥ 0 (convex)
    /// cannot follow.
    fn plateau(x: f64) -> f64 {
        12.0 / (1.0 + ((x - 0.04) / 0.012).exp()) - 1.0
    }

    fn plateau_points(n: usize) -> Vec<EnvelopePoint> {
        (0..n)
            .map(|i| {
                let x = 0.005 + 0.075 * i as f64 / (n - 1) as f64;
                EnvelopePoint {
                    amplitude: x,
                    h1: plateau(x),
                    source: Source::Peak { scruton: 0.0 },
                }
            })
            .collect()
    }

    #[test]
    fn signed_terms_follow_a_plateau_then_fall() {
        let p = plateau_points(30);
        let fit = fit_envelope(&p, Terms::Auto).unwrap();
        let e = &fit.envelope;
        assert!(e.terms().iter().any(|t| t.p < 0.0), "{e:?}");
        // Judged by the amplitudes it predicts at the points' own levels (docs/model.md),
        // over the steep part of the fall (on the plateau and on the flat tail |dH1*/dA| → 0
        // and any error in H1* is an unbounded error in A).
        let worst = p
            .iter()
            .zip(&fit.predicted)
            .filter(|(q, _)| q.amplitude > 0.03 && q.amplitude < 0.06)
            .map(|(q, a)| ((a - q.amplitude) / q.amplitude).abs())
            .fold(0.0f64, f64::max);
        assert!(worst < 0.05, "worst {worst}: {e:?} {:?}", fit.criterion);
        // Non-increasing over the data (to 1e-6 of its spread of 12).
        let mut low = f64::INFINITY;
        for k in 0..=20_000 {
            let x = 0.005 + 0.075 * k as f64 / 20_000.0;
            assert!(e.h1(x) <= low + 2e-5, "rises at {x}: {e:?}");
            low = low.min(e.h1(x));
        }
        // The P_i ≥ 0 fit of the past (one decaying exponential family) missed by far more.
        let mut convex = f64::INFINITY;
        for c in [0.01, 0.02, 0.04, 0.08] {
            let (a, h): (Vec<f64>, Vec<f64>) = p.iter().map(|q| (q.amplitude, q.h1)).unzip();
            let rules = Rules::new(&a, &h, Vec::new());
            if let Some((pp, _)) = linear_solve(&a, &h, &[c], &rules) {
                if pp[1] >= 0.0 {
                    let rss: f64 = a
                        .iter()
                        .zip(&h)
                        .map(|(&x, &y)| (eval(&pp, &[c], x) - y).powi(2))
                        .sum();
                    convex = convex.min(rss);
                }
            }
        }
        let rss: f64 = p.iter().map(|q| (e.h1(q.amplitude) - q.h1).powi(2)).sum();
        assert!(rss < 0.25 * convex, "signed rss {rss} vs convex {convex}");
    }

    #[test]
    fn the_rules_keep_signed_fits_sensible() {
        // Data with a hump Eq. 12 cannot follow: unconstrained least squares pairs two nearly
        // equal scales with huge opposite P's.
        let a: Vec<f64> = (0..20).map(|i| 0.004 + 0.0018 * i as f64).collect();
        let p: Vec<EnvelopePoint> = a
            .iter()
            .map(|&x| EnvelopePoint {
                amplitude: x,
                h1: 30.0 * (-x / 0.02).exp() + 4.0 * (-((x - 0.02) / 0.006).powi(2)).exp(),
                source: Source::Peak { scruton: 0.0 },
            })
            .collect();
        let hs: Vec<f64> = p.iter().map(|q| q.h1).collect();
        let spread = hs.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - hs.iter().copied().fold(f64::INFINITY, f64::min);
        for terms in [Terms::Fixed(2), Terms::Fixed(3), Terms::Auto] {
            let fit = fit_envelope(&p, terms).unwrap();
            let t = fit.envelope.terms();
            for q in t {
                assert!(
                    q.p.abs() * (-a[0] / q.c).exp() <= MAX_TERM_SPREAD * spread * (1.0 + 1e-12),
                    "{:?}",
                    fit.envelope
                );
            }
            for w in t.windows(2) {
                assert!(w[1].c / w[0].c >= MIN_SCALE_RATIO * (1.0 - 1e-9), "{t:?}");
            }
            // No unbounded growth at a level the data reach.
            assert!(fit.envelope.p0() < hs.iter().copied().fold(f64::INFINITY, f64::min) + 1e-9);
        }
    }

    #[test]
    fn a_one_sided_fit_is_nowhere_below_the_boundary_or_the_points() {
        // Three crossing curves; their upper boundary is what the DF model can reach.
        let curve = |ur: f64, shift: f64, scale: f64| {
            let a: Vec<f64> = (0..15).map(|i| 0.006 + 0.005 * i as f64).collect();
            let h = a.iter().map(|&x| scale * plateau(x - shift)).collect();
            Curve::new(ur, a, h).unwrap()
        };
        let fam = Family::new(vec![
            curve(8.0, -0.01, 0.8),
            curve(8.5, 0.0, 1.0),
            curve(9.0, 0.012, 0.7),
        ])
        .unwrap();
        let pts = boundary_points(&fam, false);
        let upper = UpperEnvelope::new(fam);
        let ls = fit_envelope(&pts, Terms::Fixed(2)).unwrap();
        let one = fit_envelope_with(&pts, Terms::Fixed(2), Fit::OneSided, Some(&upper)).unwrap();
        assert_eq!(one.fit, Fit::OneSided);
        let (lo, hi) = one.amplitude_range;
        let mut ls_below = false;
        for k in 0..=20_000 {
            let x = lo + (hi - lo) * k as f64 / 20_000.0;
            let b = upper.h1(x);
            if b.is_finite() {
                assert!(
                    one.envelope.h1(x) >= b - 1e-9 * b.abs().max(1.0),
                    "below at {x}"
                );
                ls_below |= ls.envelope.h1(x) < b - 1e-6;
            }
        }
        assert!(one.undershoot.is_none(), "{:?}", one.undershoot);
        // The least-squares fit does pass below (else this test would show nothing).
        assert!(ls_below);
        // Closest to the data among such curves: not far above the least-squares one.
        assert!(
            one.rms_h1 < 3.0 * ls.rms_h1 + 0.05,
            "{} vs {}",
            one.rms_h1,
            ls.rms_h1
        );
    }

    #[test]
    fn uncertainty_flags_a_fit_the_data_cannot_determine() {
        let one = Envelope::new(-0.2, vec![Term { p: 30.0, c: 0.015 }]).unwrap();
        let a: Vec<f64> = (0..12).map(|i| 0.005 + 0.006 * i as f64).collect();
        let mut p = pts(&one, &a);
        for (i, q) in p.iter_mut().enumerate() {
            q.h1 += 0.01 * if i % 3 == 0 { 1.0 } else { -0.5 };
        }
        let fit = fit_envelope(&p, Terms::Fixed(1)).unwrap();
        let u = &fit.uncertainty;
        assert!(!u.ill_determined, "{u:?}");
        let (sp, sc) = u.terms[0];
        assert!(
            sp.unwrap() < 0.05 * 30.0 && sc.unwrap() < 0.05 * 0.015,
            "{u:?}"
        );
        // Three terms on one-term data: the extra parameters trade against each other.
        let fit3 = fit_envelope(&p, Terms::Fixed(3)).unwrap();
        if fit3.envelope.terms().len() > 1 {
            assert!(fit3.uncertainty.ill_determined, "{:?}", fit3.uncertainty);
        }
    }

    #[test]
    fn too_few_points_are_refused() {
        let e = Envelope::new(0.0, vec![Term { p: 1.0, c: 0.01 }]).unwrap();
        assert!(fit_envelope(&pts(&e, &[0.01, 0.02, 0.03, 0.04]), Terms::Fixed(2)).is_err());
        assert!(fit_envelope(&pts(&e, &[0.01, 0.02, 0.03, 0.04]), Terms::Fixed(4)).is_err());
        assert!(fit_envelope(&pts(&e, &[0.01]), Terms::Fixed(1)).is_err());
    }
}

#[cfg(test)]
mod marra {
    //! The Marra et al. (2015) peak amplitudes of a B/D = 4 rectangle (examples/marra2015).
    use super::*;

    use crate::testing::MARRA_2015_PEAKS as PEAKS;

    #[test]
    fn two_terms_reproduce_every_measured_peak_within_5_percent() {
        let s = Section::new(0.3, 0.075).unwrap();
        let p = peak_points(&s, &PEAKS);
        let fit = fit_envelope(&p, Terms::Fixed(2)).unwrap();
        eprintln!(
            "{:?} {:?} {:?}",
            fit.envelope, fit.predicted, fit.max_relative_amplitude
        );
        assert!(
            fit.max_relative_amplitude < 0.05,
            "{}",
            fit.max_relative_amplitude
        );
        let auto = fit_envelope(&p, Terms::Auto).unwrap();
        eprintln!(
            "auto {:?} {:?}",
            auto.criterion, auto.max_relative_amplitude
        );
        // Van der Pol cannot follow them (docs/model.md): it misses some peak by far more.
        let v = fit_van_der_pol(&p).unwrap();
        let worst = PEAKS
            .iter()
            .map(|&(sc, a)| {
                (v.model.rigid_amplitude(s.damping_level(sc)).unwrap_or(0.0) - a).abs() / a
            })
            .fold(0.0, f64::max);
        eprintln!("vdp {:?} worst {worst}", v.model);
        assert!(worst > 0.2, "{worst}");
    }
}
