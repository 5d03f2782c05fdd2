//! Search kernels of the solver: galloping search of a sorted table and the inverse-Hermite
//! start of Newton's iteration inside a bracket.

/// `xs.partition_point(before)` for a predicate true on a prefix, searched outwards from
/// `from` in doubling steps, then by bisection: O(log d) for an answer d places away.
#[inline]
pub(super) fn gallop(xs: &[f64], from: usize, before: impl Fn(f64) -> bool) -> usize {
    let n = xs.len();
    let from = from.min(n);
    let (mut lo, mut hi);
    if from < n && before(xs[from]) {
        // The answer lies above `from`.
        lo = from + 1;
        let mut step = 1;
        hi = lo;
        while hi < n && before(xs[hi]) {
            lo = hi + 1;
            hi += step;
            step *= 2;
        }
        hi = hi.min(n);
    } else {
        // The answer is at most `from`.
        hi = from;
        let mut step = 1;
        lo = hi;
        while lo > 0 && !before(xs[lo - 1]) {
            hi = lo - 1;
            lo = lo.saturating_sub(step);
            step *= 2;
        }
    }
    lo + xs[lo..hi].partition_point(|&x| before(x))
}

/// A starting point for Newton inside the bracket [xa, xb] where g = H1* − level goes from
/// `ga` to `gb` with slopes `da`, `db`: the cubic Hermite interpolant of the inverse function
/// x(g) at g = 0 (fourth-order accurate, so one or two Newton steps finish the job), or the
/// secant point when the slopes do not allow it.
#[inline]
pub(super) fn inverse_hermite(xa: f64, xb: f64, ga: f64, gb: f64, da: f64, db: f64) -> f64 {
    let dg = gb - ga;
    inverse_hermite_fast(xa, xb, ga, dg, 1.0 / dg, (1.0 / da, 1.0 / db))
}

/// [`inverse_hermite`] from precomputed reciprocals: `dh` = H1*(xb) − H1*(xa), `inv_dh` its
/// reciprocal, `inv_d` the reciprocal slopes at the ends, `ga` = H1*(xa) − level. The same
/// start up to rounding, without the four divisions on the sweep's critical path.
#[inline]
pub(super) fn inverse_hermite_fast(
    xa: f64,
    xb: f64,
    ga: f64,
    dh: f64,
    inv_dh: f64,
    inv_d: (f64, f64),
) -> f64 {
    let t = -ga * inv_dh;
    let secant = xa + (xb - xa) * t;
    let (ma, mb) = (dh * inv_d.0, dh * inv_d.1);
    // A slope of the wrong sign (or none) means a flat spot: the secant is the safe start.
    if !(ma > 0.0 && mb > 0.0 && ma.is_finite() && mb.is_finite() && t.is_finite()) {
        return if secant.is_finite() {
            secant
        } else {
            0.5 * (xa + xb)
        };
    }
    let (t2, t3) = (t * t, t * t * t);
    let x = (2.0 * t3 - 3.0 * t2 + 1.0) * xa
        + (t3 - 2.0 * t2 + t) * ma
        + (-2.0 * t3 + 3.0 * t2) * xb
        + (t3 - t2) * mb;
    if x > xa.min(xb) && x < xa.max(xb) {
        x
    } else {
        secant
    }
}
