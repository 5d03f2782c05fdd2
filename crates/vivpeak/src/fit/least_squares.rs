//! The least-squares fit of Eq. 12 by variable projection: the P's for fixed scales
//! (exactly, under the [`Rules`]), and the search over the scales (a log-spaced grid, then a
//! Levenberg–Marquardt polish).

use super::lsi;
use super::rules::{falling_at, Rules, MIN_SCALE_RATIO};
use crate::aero::{Envelope, Term};
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// The QR factors of Eq. 12's basis (1, e^{−A/c_1}, …) at the amplitudes `a`, against `h`
/// ([`lsi::factor`]); `None` when a column is (numerically) a combination of the others,
/// and the grid point is skipped.
fn factor(a: &[f64], h: &[f64], c: &[f64]) -> Option<lsi::Factored> {
    // The exponentials once, not once per use in the factorisation.
    let cols: Vec<Vec<f64>> = c
        .iter()
        .map(|&cj| a.iter().map(|&x| (-x / cj).exp()).collect())
        .collect();
    lsi::factor(
        a.len(),
        c.len() + 1,
        |j, i| if j == 0 { 1.0 } else { cols[j - 1][i] },
        h,
    )
}

/// Eq. 12 with P's `p` (P0 first) and scales `c`, at `x`.
pub(super) fn eval(p: &[f64], c: &[f64], x: f64) -> f64 {
    p[0] + c
        .iter()
        .zip(&p[1..])
        .map(|(ci, pi)| pi * (-x / ci).exp())
        .sum::<f64>()
}

/// The P's for fixed scales `c` under the [`Rules`], as constraints of the least-squares
/// solve (exact, [`lsi`]): the best P's that keep every rule, on the rules' boundary when
/// they bind. Returns the P's and their residual sum of squares; `None` when no P's on these
/// scales keep the rules (or the basis is singular).
///
/// The sign rules (every term felt, opposite signs apart) are not convex: the problem
/// without them is solved first, and if its answer keeps them it is the optimum; else every
/// sign pattern the scales allow is solved with |P_i| ≥ τ_i of its sign, and the best kept.
pub(super) fn linear_solve(
    a: &[f64],
    h: &[f64],
    c: &[f64],
    rules: &Rules,
) -> Option<(Vec<f64>, f64)> {
    match relaxed_solve(a, h, c, rules)? {
        Relaxed::Exact(sol) => Some(sol),
        Relaxed::Bound { fac, base, .. } => with_signs(&fac, &base, c, rules),
    }
}

/// P's (P0 first) and their residual sum of squares.
type Solution = (Vec<f64>, f64);

/// The problem of [`linear_solve`] without the sign rules: its answer when that keeps them
/// (it is then the optimum), else a lower bound of the optimum's RSS and what the sign
/// patterns need to be solved from.
pub(super) enum Relaxed {
    /// The answer, the sign rules kept.
    Exact((Vec<f64>, f64)),
    /// The sign rules broken: the optimum's RSS is at least `rss`.
    Bound {
        rss: f64,
        fac: Box<lsi::Factored>,
        base: Vec<lsi::Constraint>,
    },
}

impl Relaxed {
    /// The RSS of the answer, or its lower bound.
    pub(super) fn rss(&self) -> f64 {
        match self {
            Relaxed::Exact((_, rss)) | Relaxed::Bound { rss, .. } => *rss,
        }
    }
}

/// [`Relaxed`] for scales `c` (`None`: singular basis, or no P's keep the convex rules).
pub(super) fn relaxed_solve(a: &[f64], h: &[f64], c: &[f64], rules: &Rules) -> Option<Relaxed> {
    let fac = factor(a, h, c)?;
    let base = rules.base_constraints(c);
    let relaxed = monotone_solve(&fac, base.clone(), c, rules)?;
    Some(if rules.signs_ok(&relaxed.0, c) {
        Relaxed::Exact(relaxed)
    } else {
        Relaxed::Bound {
            rss: relaxed.1,
            fac: Box::new(fac),
            base,
        }
    })
}

/// The best of the sign patterns the scales `c` allow, each a convex problem with
/// s_i P_i ≥ τ_i added to `base`.
pub(super) fn with_signs(
    fac: &lsi::Factored,
    base: &[lsi::Constraint],
    c: &[f64],
    rules: &Rules,
) -> Option<(Vec<f64>, f64)> {
    with_patterns(fac, base, c, rules, rules.sign_patterns(c)).map(|(sol, _)| sol)
}

/// [`with_signs`] over the patterns `patterns` only, with the pattern of the best.
fn with_patterns(
    fac: &lsi::Factored,
    base: &[lsi::Constraint],
    c: &[f64],
    rules: &Rules,
    patterns: Vec<Vec<f64>>,
) -> Option<(Solution, Vec<f64>)> {
    let mut best: Option<(Solution, Vec<f64>)> = None;
    for signs in patterns {
        let mut cons = base.to_vec();
        for (i, (&s, &ci)) in signs.iter().zip(c).enumerate() {
            let mut row = [0.0; lsi::MAX_UNKNOWNS];
            row[i + 1] = s;
            cons.push(lsi::Constraint {
                row,
                rhs: rules.felt_threshold(ci),
            });
        }
        if let Some(sol) = monotone_solve(fac, cons, c, rules) {
            if best.as_ref().is_none_or(|b| sol.1 < b.0 .1) {
                best = Some((sol, signs));
            }
        }
    }
    best
}

/// [`lsi::solve`] under `cons` and the monotone rule: where the answer climbs, dH1*/dA ≤ 0
/// there becomes a constraint and the problem is solved again (an exchange method; two or
/// three rounds in practice, as n exponentials turn at most n − 1 times).
fn monotone_solve(
    fac: &lsi::Factored,
    mut cons: Vec<lsi::Constraint>,
    c: &[f64],
    rules: &Rules,
) -> Option<(Vec<f64>, f64)> {
    for _ in 0..16 {
        let (p, rss) = lsi::solve(fac, &cons)?;
        if !rules.monotone() {
            return Some((p, rss));
        }
        let climbs = rules.climbs(&p, c);
        if climbs.is_empty() {
            return Some((p, rss));
        }
        cons.extend(climbs.into_iter().map(|x| falling_at(c, x)));
    }
    None
}

/// The residuals of the projected problem at log-scales `theta`. `pattern` is the sign
/// pattern the polish keeps to while the sign rules bind (found at its first point, where
/// every allowed pattern is tried): a local search does not cross to another piece of the
/// feasible set, and trying every pattern at every step multiplied its cost by up to eight.
/// The polished scales are then solved in full ([`linear_solve`]).
fn projected_residuals(
    a: &[f64],
    h: &[f64],
    theta: &[f64],
    rules: &Rules,
    pattern: &std::cell::RefCell<Option<Vec<f64>>>,
) -> Option<Vec<f64>> {
    let mut sorted = theta.to_vec();
    sorted.sort_by(f64::total_cmp);
    if sorted
        .windows(2)
        .any(|w| w[1] - w[0] < MIN_SCALE_RATIO.ln())
    {
        return None;
    }
    let c: Vec<f64> = theta.iter().map(|t| t.exp()).collect();
    let p = match relaxed_solve(a, h, &c, rules)? {
        Relaxed::Exact((p, _)) => p,
        Relaxed::Bound { fac, base, .. } => {
            let known = pattern.borrow().clone();
            let patterns = match known {
                Some(s) if rules.sign_patterns(&c).contains(&s) => vec![s],
                _ => rules.sign_patterns(&c),
            };
            let ((p, _), s) = with_patterns(&fac, &base, &c, rules, patterns)?;
            *pattern.borrow_mut() = Some(s);
            p
        }
    };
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
    let pattern = std::cell::RefCell::new(None);
    let projected_residuals = |a: &[f64], h: &[f64], t: &[f64], rules: &Rules| {
        projected_residuals(a, h, t, rules, &pattern)
    };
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
pub(super) fn best_scales(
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
    // The grid only ranks starting points: on a large data set it is searched on an even
    // subset across the amplitudes (every k-th point in amplitude order), and the polish
    // below then on the best start alone with every point. 10^6 peaks: the fit 23 s → 2 s;
    // up to GRID_POINTS points (every data set measured in a tunnel) nothing changes.
    let (ga, gh) = grid_subset(a, h);
    // Strictly increasing index tuples (c1 < c2 < …: the terms are interchangeable).
    // Every tuple's problem without the sign rules first: its RSS bounds the full one from
    // below, so the tuples are solved in full in the order of their bounds, until the bound
    // exceeds the third best RSS found (the same three best as solving every tuple, at a
    // fraction of the sign patterns).
    let mut bounds: Vec<(Relaxed, Vec<f64>, Vec<f64>)> = Vec::new();
    for idx in increasing_tuples(grid_len, n) {
        let theta: Vec<f64> = idx.iter().map(|&i| grid[i]).collect();
        let c: Vec<f64> = theta.iter().map(|t| t.exp()).collect();
        if let Some(r) = relaxed_solve(&ga, &gh, &c, rules) {
            bounds.push((r, theta, c));
        }
    }
    bounds.sort_by(|x, y| x.0.rss().total_cmp(&y.0.rss()));
    let mut starts: Vec<(f64, Vec<f64>)> = Vec::new();
    for (r, theta, c) in bounds {
        let third = if starts.len() >= 3 {
            starts[2].0
        } else {
            f64::INFINITY
        };
        if r.rss() > third {
            break;
        }
        let rss = match r {
            Relaxed::Exact((_, rss)) => Some(rss),
            Relaxed::Bound { fac, base, .. } => with_signs(&fac, &base, &c, rules).map(|s| s.1),
        };
        if let Some(rss) = rss {
            starts.push((rss, theta));
            starts.sort_by(|x, y| x.0.total_cmp(&y.0));
        }
    }
    // The best few polished on the grid's points; on a subset, the best of those polished
    // again on every point.
    let polished = |pa: &[f64], ph: &[f64], t: Vec<f64>| {
        let t = polish(pa, ph, t, lo, hi, rules);
        let c: Vec<f64> = t.iter().map(|x| x.exp()).collect();
        let rss = linear_solve(pa, ph, &c, rules).map_or(f64::INFINITY, |s| s.1);
        (t, c, rss)
    };
    let best = starts
        .into_iter()
        .take(3)
        .map(|(_, t)| polished(&ga, &gh, t))
        .min_by(|x, y| x.2.total_cmp(&y.2))?;
    let (_, c, rss) = if ga.len() < a.len() {
        polished(a, h, best.0)
    } else {
        best
    };
    Some((c, rss))
}

/// Most points the grid search of [`best_scales`] works on.
const GRID_POINTS: usize = 4096;

/// The points the grid search works on: all of them up to [`GRID_POINTS`], else an even
/// subset in amplitude order (the smallest and the largest amplitude always in it).
fn grid_subset(a: &[f64], h: &[f64]) -> (Vec<f64>, Vec<f64>) {
    if a.len() <= GRID_POINTS {
        return (a.to_vec(), h.to_vec());
    }
    let mut order: Vec<usize> = (0..a.len()).collect();
    order.sort_by(|&i, &j| a[i].total_cmp(&a[j]));
    let last = order.len() - 1;
    (0..GRID_POINTS)
        .map(|k| order[k * last / (GRID_POINTS - 1)])
        .map(|i| (a[i], h[i]))
        .unzip()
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

pub(super) fn envelope_from(a: &[f64], h: &[f64], c: &[f64], rules: &Rules) -> Result<Envelope> {
    let (p, _) = linear_solve(a, h, c, rules)
        .ok_or_else(|| Error::Fit("singular least-squares problem".into()))?;
    let mut terms: Vec<Term> = c
        .iter()
        .zip(&p[1..])
        .filter(|(_, &p)| p != 0.0)
        .map(|(&c, &p)| Term { p, c })
        .collect();
    terms.sort_by(|x, y| x.c.total_cmp(&y.c));
    Envelope::new(p[0], terms)
}
