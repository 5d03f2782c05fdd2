//! The least-squares fit of Eq. 12 by variable projection: the P's for fixed scales
//! (exactly, under the [`Rules`]), and the search over the scales (a log-spaced grid, then a
//! Levenberg–Marquardt polish).

use super::one_sided::touch_floor;
use super::rules::{Rules, MIN_SCALE_RATIO};
use crate::aero::{Envelope, Term};
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// Least-squares P's for fixed scales `c`: returns (P0, P1..Pn, residual sum of squares).
///
/// Modified Gram–Schmidt QR with one re-orthogonalisation pass, written out for the at most
/// four columns of Eq. 12: the grid search calls this hundreds of times per fit, and a general
/// dense solver spends more time allocating than computing at this size. A column that is
/// (numerically) a combination of the others makes the problem singular: `None`, and the
/// grid point is skipped.
pub(super) fn unconstrained_solve(a: &[f64], h: &[f64], c: &[f64]) -> Option<(Vec<f64>, f64)> {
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

/// Eq. 12 with P's `p` (P0 first) and scales `c`, at `x`.
pub(super) fn eval(p: &[f64], c: &[f64], x: f64) -> f64 {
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
pub(super) fn linear_solve(
    a: &[f64],
    h: &[f64],
    c: &[f64],
    rules: &Rules,
) -> Option<(Vec<f64>, f64)> {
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
    let mut starts: Vec<(f64, Vec<f64>)> = Vec::new();
    for idx in increasing_tuples(grid_len, n) {
        let theta: Vec<f64> = idx.iter().map(|&i| grid[i]).collect();
        let c: Vec<f64> = theta.iter().map(|t| t.exp()).collect();
        if let Some((_, rss)) = linear_solve(&ga, &gh, &c, rules) {
            starts.push((rss, theta));
        }
    }
    starts.sort_by(|x, y| x.0.total_cmp(&y.0));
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
