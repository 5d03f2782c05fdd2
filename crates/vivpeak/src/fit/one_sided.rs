//! The one-sided fit: the curve closest to the data that is nowhere below the points nor
//! the upper boundary of their family within the data's amplitude range.

use super::least_squares::eval;
use crate::aero::{AeroDamping, Envelope, UpperEnvelope};
use nalgebra::{DMatrix, DVector};

/// One-sided least squares for fixed scales by an active set: from the least-squares P's
/// `p`, the floor point furthest above the curve becomes an equality constraint, the P's of
/// the terms `p` uses are solved again with every constraint so far (the KKT system of
/// equality-constrained least squares), and so on while fewer constraints than P's are
/// active. What is left below the floor (if anything) the caller lifts away with P0. `None`
/// when a system is singular.
pub(super) fn touch_floor(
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

/// What a one-sided fit must not pass below: every data point, and the upper boundary of
/// the family sampled at `n` amplitudes across the data's range (where a curve covers them).
pub(super) fn floor_points(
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
pub(super) fn largest_deficit(env: &Envelope, b: &UpperEnvelope, (lo, hi): (f64, f64)) -> f64 {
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
