//! The one-sided fit: the curve closest to the data that is nowhere below the points nor
//! the upper boundary of their family within the data's amplitude range: its floor, which
//! the constrained solve of the P's keeps point by point ([`super::rules::Rules`]), and the
//! exact search for what is left between the floor's samples.

use crate::aero::{AeroDamping, Envelope, UpperEnvelope};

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
