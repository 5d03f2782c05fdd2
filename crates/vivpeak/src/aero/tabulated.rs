//! Tabulated H1*(A, K): one curve per reduced speed Ur, interpolated in A with monotone
//! piecewise-cubic Hermite interpolation (PCHIP, Fritsch–Carlson), and the exact upper
//! boundary of a family of them (the H1*max(A) of Eq. 9).
//!
//! PCHIP is written here rather than taken from a crate: it is 40 lines, and the solvers
//! need what a general interpolation crate does not give, the guarantee that each cubic
//! piece is monotone (so roots are bracketed by the knots) and the pieces' derivatives.

use super::SubGrid;
use super::{zeros_on_monotone_pieces, AeroDamping};
use crate::error::{Error, Result};

/// One curve H1*(A) at a fixed reduced speed, interpolated by PCHIP between its points and
/// undefined (−∞: no known excitation) outside them.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    ur: f64,
    a: Vec<f64>,
    h: Vec<f64>,
    d: Vec<f64>,
}

impl Curve {
    /// A curve through the points without a reduced speed of its own (`ur()` is 0): the
    /// upper boundary of a family taken as one curve ([`super::EnvelopeModel::Boundary`]).
    pub(crate) fn unlabelled(amplitudes: Vec<f64>, h1: Vec<f64>) -> Result<Self> {
        let mut c = Self::new(1.0, amplitudes, h1)?;
        c.ur = 0.0;
        Ok(c)
    }

    /// A curve at reduced speed `ur` through the points (`amplitudes[i]`, `h1[i]`).
    /// Amplitudes must be finite, non-negative and strictly increasing; at least two points.
    pub fn new(ur: f64, amplitudes: Vec<f64>, h1: Vec<f64>) -> Result<Self> {
        let bad = |problem: String| Error::BadCurve {
            curve: format!("Ur = {ur}"),
            problem,
        };
        if !ur.is_finite() || ur <= 0.0 {
            return Err(bad(format!(
                "reduced speed {ur} must be positive and finite"
            )));
        }
        if amplitudes.len() != h1.len() {
            return Err(bad("amplitudes and H1* values differ in number".into()));
        }
        if amplitudes.len() < 2 {
            return Err(bad(format!(
                "has {} point(s); a curve needs at least two",
                amplitudes.len()
            )));
        }
        for (i, (&a, &h)) in amplitudes.iter().zip(&h1).enumerate() {
            if !a.is_finite() || a < 0.0 {
                return Err(bad(format!(
                    "amplitude {a} (point {}) must be finite and non-negative",
                    i + 1
                )));
            }
            if !h.is_finite() {
                return Err(bad(format!("H1* {h} (point {}) must be finite", i + 1)));
            }
        }
        for (i, w) in amplitudes.windows(2).enumerate() {
            if w[1] <= w[0] {
                let what = if w[1] == w[0] {
                    "repeated"
                } else {
                    "not increasing"
                };
                return Err(bad(format!(
                    "amplitudes must be strictly increasing: {} after {} (points {} and {}) is {what}",
                    w[1],
                    w[0],
                    i + 1,
                    i + 2
                )));
            }
        }
        let d = pchip_slopes(&amplitudes, &h1);
        Ok(Self {
            ur,
            a: amplitudes,
            h: h1,
            d,
        })
    }

    /// The reduced speed Ur = U/(f0 D) of this curve.
    pub fn ur(&self) -> f64 {
        self.ur
    }

    /// The tabulated amplitudes.
    pub fn amplitudes(&self) -> &[f64] {
        &self.a
    }

    /// The tabulated H1* values.
    pub fn values(&self) -> &[f64] {
        &self.h
    }

    /// The PCHIP slopes dH1*/dA at the tabulated amplitudes (the curve is the cubic Hermite
    /// interpolant of values and these slopes).
    pub fn slopes(&self) -> &[f64] {
        &self.d
    }

    /// Index of the piece containing `a` (clamped to the last piece at the upper end).
    #[inline]
    fn piece(&self, a: f64) -> usize {
        let k = self.a.partition_point(|&x| x <= a);
        k.saturating_sub(1).min(self.a.len() - 2)
    }

    /// Whether `a` lies within the curve's data (its first to its last amplitude).
    #[inline]
    pub(crate) fn covers(&self, a: f64) -> bool {
        a >= self.a[0] && a <= self.a[self.a.len() - 1]
    }
}

/// PCHIP knot slopes (Fritsch & Carlson 1980, with the shape-preserving three-point end
/// formula of Moler's `pchip`): each cubic piece is monotone between its knots.
fn pchip_slopes(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let hs: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let del: Vec<f64> = (0..n - 1).map(|k| (y[k + 1] - y[k]) / hs[k]).collect();
    if n == 2 {
        return vec![del[0]; 2];
    }
    let mut d = vec![0.0; n];
    for k in 1..n - 1 {
        if del[k - 1] * del[k] > 0.0 {
            let w1 = 2.0 * hs[k] + hs[k - 1];
            let w2 = hs[k] + 2.0 * hs[k - 1];
            d[k] = (w1 + w2) / (w1 / del[k - 1] + w2 / del[k]);
        }
    }
    let end = |h0: f64, h1: f64, d0: f64, d1: f64| {
        let s = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
        if s.signum() != d0.signum() || d0 == 0.0 {
            0.0
        } else if d0.signum() != d1.signum() && s.abs() > 3.0 * d0.abs() {
            3.0 * d0
        } else {
            s
        }
    };
    d[0] = end(hs[0], hs[1], del[0], del[1]);
    d[n - 1] = end(hs[n - 2], hs[n - 3], del[n - 2], del[n - 3]);
    d
}

impl AeroDamping for Curve {
    fn h1(&self, a: f64) -> f64 {
        if !self.covers(a) {
            return f64::NEG_INFINITY;
        }
        let k = self.piece(a);
        let hk = self.a[k + 1] - self.a[k];
        let t = (a - self.a[k]) / hk;
        let (t2, t3) = (t * t, t * t * t);
        (2.0 * t3 - 3.0 * t2 + 1.0) * self.h[k]
            + (t3 - 2.0 * t2 + t) * hk * self.d[k]
            + (-2.0 * t3 + 3.0 * t2) * self.h[k + 1]
            + (t3 - t2) * hk * self.d[k + 1]
    }
    fn dh1(&self, a: f64) -> f64 {
        if !self.covers(a) {
            return 0.0;
        }
        let k = self.piece(a);
        let hk = self.a[k + 1] - self.a[k];
        let t = (a - self.a[k]) / hk;
        let t2 = t * t;
        (6.0 * t2 - 6.0 * t) * (self.h[k] - self.h[k + 1]) / hk
            + (3.0 * t2 - 4.0 * t + 1.0) * self.d[k]
            + (3.0 * t2 - 2.0 * t) * self.d[k + 1]
    }
    fn domain(&self) -> (f64, f64) {
        (self.a[0], self.a[self.a.len() - 1])
    }
    fn monotone_breaks(&self) -> Vec<f64> {
        self.a.clone()
    }
    /// Eight nodes per piece: a PCHIP piece is a single monotone cubic, on which Newton from
    /// an inverse-Hermite start an eighth of a piece wide converges in two or three steps;
    /// a denser grid would cost more to build than it saves at the hundred-odd levels a
    /// family is usually solved at.
    fn sub_grid(&self) -> SubGrid {
        let n = 8 * (self.a.len() - 1);
        SubGrid { initial: n, max: n }
    }
}

/// Rows grouped by the value of `key`, the groups in the order of their first row: (value,
/// row indices), in linear time (a hash on the value; −0 is +0). A family file or array has
/// one row per point, the rows of one Ur making one curve.
pub fn group_by_value(key: &[f64]) -> Vec<(f64, Vec<usize>)> {
    let mut out: Vec<(f64, Vec<usize>)> = Vec::new();
    let mut index = std::collections::HashMap::new();
    for (i, &k) in key.iter().enumerate() {
        let bits = if k == 0.0 { 0 } else { k.to_bits() };
        let g = *index.entry(bits).or_insert_with(|| {
            out.push((k, Vec::new()));
            out.len() - 1
        });
        out[g].1.push(i);
    }
    out
}

/// The largest family accepted: its curves × the distinct amplitudes of all its points. The
/// upper boundary evaluates every covering curve on every interval of the amplitude grid, so
/// its work grows as this product (measured: 10^5 curves on three shared amplitudes 0.3 s,
/// 2 000 curves on 20 000 amplitudes, 4 × 10^7, 8 s).
pub const MAX_FAMILY_WORK: usize = 10_000_000;

/// A family of H1*(A, K) curves, one per reduced speed, sorted by Ur.
#[derive(Debug, Clone, PartialEq)]
pub struct Family {
    curves: Vec<Curve>,
}

impl Family {
    /// A family of curves; at least one, with distinct reduced speeds.
    pub fn new(mut curves: Vec<Curve>) -> Result<Self> {
        if curves.is_empty() {
            return Err(Error::BadCurve {
                curve: "family".into(),
                problem: "has no curves".into(),
            });
        }
        curves.sort_by(|a, b| a.ur.total_cmp(&b.ur));
        for w in curves.windows(2) {
            if w[0].ur == w[1].ur {
                return Err(Error::BadCurve {
                    curve: format!("Ur = {}", w[0].ur),
                    problem: "appears twice in the family".into(),
                });
            }
        }
        let family = Self { curves };
        let grid = family.amplitude_grid().len();
        if family.curves.len().saturating_mul(grid) > MAX_FAMILY_WORK {
            return Err(Error::BadCurve {
                curve: "family".into(),
                problem: format!(
                    "has {} curves on {grid} distinct amplitudes: more than the model can follow \
                     (curves × distinct amplitudes ≤ {MAX_FAMILY_WORK:.0e}; a wind-tunnel \
                     family has tens of curves of tens of points): thin the curves or use fewer",
                    family.curves.len()
                ),
            });
        }
        Ok(family)
    }

    /// The curves, sorted by Ur.
    pub fn curves(&self) -> &[Curve] {
        &self.curves
    }

    /// The amplitude below which not every curve is known: the largest of the curves' first
    /// amplitudes (0 when every curve starts at A = 0). A DF model whose curves are all
    /// below the damping level over their data knows only that any steady amplitude lies
    /// below it ([`crate::response::Peak::below_data`]), not that there is no VIV.
    pub fn known_from(&self) -> f64 {
        self.curves.iter().map(|c| c.a[0]).fold(0.0, f64::max)
    }

    /// The sorted union of all curves' amplitude grids.
    pub fn amplitude_grid(&self) -> Vec<f64> {
        let mut g: Vec<f64> = self
            .curves
            .iter()
            .flat_map(|c| c.a.iter().copied())
            .collect();
        g.sort_by(f64::total_cmp);
        g.dedup();
        g
    }

    /// The range of reduced speeds covered by the family (the lock-in range of its data).
    pub fn ur_range(&self) -> (f64, f64) {
        (self.curves[0].ur, self.curves[self.curves.len() - 1].ur)
    }

    /// Points on the upper boundary: at every amplitude of the union of the grids, the
    /// largest H1* of the curves whose data cover it, with the Ur it belongs to
    /// (Eq. 9 sampled; these are what Eq. 12 is fitted to).
    pub fn upper_boundary_points(&self) -> Vec<(f64, f64, f64)> {
        self.amplitude_grid()
            .into_iter()
            .filter_map(|a| {
                self.curves
                    .iter()
                    .filter(|c| c.covers(a))
                    .map(|c| (c.h1(a), c.ur))
                    .max_by(|x, y| x.0.total_cmp(&y.0))
                    .map(|(h, ur)| (a, h, ur))
            })
            .collect()
    }
}

impl Family {
    /// Points on the upper boundary of the curves held at their first value below their data,
    /// as the DF model holds them on a flexible deck (the `below_data = "hold"` rule): at
    /// every amplitude of the union of the grids, the largest of the curves covering it and
    /// of the first values of the curves that start above it, with its Ur and whether that
    /// curve is held there (no data: the point is only a lower bound of H1*max, as it is
    /// when a held curve is level with the curve on top).
    ///
    /// Without the hold, the boundary below the first amplitude of the curves that make the
    /// envelope is the maximum over the curves that start lower, often far below (a lower
    /// bound taken for the envelope itself).
    pub fn held_boundary_points(&self) -> Vec<(f64, f64, f64, bool)> {
        self.amplitude_grid()
            .into_iter()
            .filter_map(|a| {
                let mut data: Option<(f64, f64)> = None;
                let mut held: Option<(f64, f64)> = None;
                for c in self.curves.iter().filter(|c| a <= c.a[c.a.len() - 1]) {
                    let (slot, v) = if c.covers(a) {
                        (&mut data, c.h1(a))
                    } else {
                        (&mut held, c.h[0])
                    };
                    if slot.is_none_or(|(b, _)| v > b) {
                        *slot = Some((v, c.ur));
                    }
                }
                match (data, held) {
                    // A held curve level with the one on top may be higher there: the
                    // point is a lower bound (the curves of steady amplitudes all start at
                    // the level of the largest Scruton number).
                    (Some(d), Some(h)) if h.0 >= d.0 => Some((a, h.0, h.1, true)),
                    (Some(d), _) => Some((a, d.0, d.1, false)),
                    (None, Some(h)) => Some((a, h.0, h.1, true)),
                    (None, None) => None,
                }
            })
            .collect()
    }
}

/// The exact upper boundary max over Ur of the PCHIP curves of a family, H1*max(A) (Eq. 9),
/// with the amplitudes where the maximising curve changes found exactly.
#[derive(Debug, Clone, PartialEq)]
pub struct UpperEnvelope {
    family: Family,
    breaks: Vec<f64>,
}

impl UpperEnvelope {
    /// The upper boundary of `family`: its breaks are the family's amplitude grid and the
    /// points where the curve on top changes. On each grid interval every covering curve
    /// is one cubic, so the boundary is followed from curve to curve: from the one on top at
    /// the left end, to the first that overtakes it, and so on — work proportional to the
    /// covering curves times the switches, not to their pairs (10^5 curves on one grid: a
    /// fraction of a second, against hours pair by pair).
    pub fn new(family: Family) -> Self {
        let grid = family.amplitude_grid();
        let mut breaks = grid.clone();
        for w in grid.windows(2) {
            let (x0, x1) = (w[0], w[1]);
            let live: Vec<&Curve> = family
                .curves
                .iter()
                .filter(|c| c.covers(x0) && c.covers(x1))
                .collect();
            breaks.extend(switches(&live, x0, x1));
        }
        breaks.sort_by(f64::total_cmp);
        breaks.dedup();
        Self { family, breaks }
    }

    /// The family this is the boundary of.
    pub fn family(&self) -> &Family {
        &self.family
    }

    /// The reduced speed of the curve that attains the maximum at amplitude `a`.
    pub fn ur_at(&self, a: f64) -> Option<f64> {
        self.family
            .curves
            .iter()
            .filter(|c| c.covers(a))
            .max_by(|x, y| x.h1(a).total_cmp(&y.h1(a)))
            .map(|c| c.ur)
    }
}

/// Where the top curve of `live` changes on the grid interval [x0, x1] (on which each is one
/// cubic), left to right.
fn switches(live: &[&Curve], x0: f64, x1: f64) -> Vec<f64> {
    let mut out = Vec::new();
    if live.len() < 2 {
        return out;
    }
    let probe = 0.5 * (x0 + 0.5 * (x0 + x1));
    // On top just right of x0: the largest value, ties to the largest slope.
    let mut cur = (0..live.len())
        .max_by(|&i, &j| {
            let (p, q) = (live[i], live[j]);
            p.h1(x0)
                .total_cmp(&q.h1(x0))
                .then(p.dh1(x0).total_cmp(&q.dh1(x0)))
        })
        .unwrap_or(0);
    let mut x = x0;
    // Each switch moves strictly right; cubics cross each other at most three times, so
    // this bound is never reached by a real boundary (it guards against rounding loops).
    for _ in 0..4 * live.len() {
        let top = live[cur];
        let mut next: Option<(f64, usize)> = None;
        for (j, q) in live.iter().enumerate() {
            if j == cur {
                continue;
            }
            let f = |t: f64| q.h1(t) - top.h1(t);
            let df = |t: f64| q.dh1(t) - top.dh1(t);
            let limit = next.map_or(x1, |(t, _)| t);
            let mut sub = vec![x];
            sub.extend(
                quadratic_roots_through(df, x0, probe, x1)
                    .into_iter()
                    .filter(|&r| r > x && r < limit),
            );
            sub.push(limit);
            sub.sort_by(f64::total_cmp);
            // The first piece on which q rises through the top curve.
            for p in sub.windows(2) {
                let (fa, fb) = (f(p[0]), f(p[1]));
                if fa <= 0.0 && fb > 0.0 {
                    if let Some(&z) = zeros_on_monotone_pieces(f, p).first() {
                        if z > x && next.is_none_or(|(t, _)| z < t) {
                            next = Some((z, j));
                        }
                    }
                    break;
                }
            }
        }
        match next {
            Some((t, j)) => {
                out.push(t);
                x = t;
                cur = j;
            }
            None => break,
        }
    }
    out
}

/// Real roots of the quadratic through (x0, g(x0)), (xm, g(xm)), (x1, g(x1)).
fn quadratic_roots_through(g: impl Fn(f64) -> f64, x0: f64, xm: f64, x1: f64) -> Vec<f64> {
    let (g0, gm, g1) = (g(x0), g(xm), g(x1));
    // Newton form: g = g0 + b (x − x0) + a (x − x0)(x − xm).
    let b = (gm - g0) / (xm - x0);
    let a = ((g1 - gm) / (x1 - xm) - b) / (x1 - x0);
    // In t = x − x0: a t² + (b − a (xm − x0)) t + g0 = 0.
    let bb = b - a * (xm - x0);
    let scale = g0.abs().max(b.abs() * (x1 - x0)).max(f64::MIN_POSITIVE);
    if a.abs() * (x1 - x0) * (x1 - x0) <= 1e-14 * scale {
        return if bb != 0.0 {
            vec![x0 - g0 / bb]
        } else {
            vec![]
        };
    }
    let disc = bb * bb - 4.0 * a * g0;
    if disc < 0.0 {
        return vec![];
    }
    let q = -0.5 * (bb + bb.signum() * disc.sqrt());
    let mut r = vec![x0 + q / a];
    if q != 0.0 {
        r.push(x0 + g0 / q);
    }
    r
}

impl AeroDamping for UpperEnvelope {
    fn h1(&self, a: f64) -> f64 {
        self.family
            .curves
            .iter()
            .map(|c| c.h1(a))
            .fold(f64::NEG_INFINITY, f64::max)
    }
    fn dh1(&self, a: f64) -> f64 {
        self.family
            .curves
            .iter()
            .filter(|c| c.covers(a))
            .max_by(|x, y| x.h1(a).total_cmp(&y.h1(a)))
            .map_or(0.0, |c| c.dh1(a))
    }
    fn domain(&self) -> (f64, f64) {
        (self.breaks[0], self.breaks[self.breaks.len() - 1])
    }
    fn monotone_breaks(&self) -> Vec<f64> {
        self.breaks.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    #[test]
    fn pchip_reproduces_a_straight_line_and_a_monotone_set_stays_monotone() {
        let c = Curve::new(8.0, vec![0.0, 0.01, 0.03, 0.06], vec![5.0, 4.0, 2.0, -1.0]).unwrap();
        for i in 0..=600 {
            let a = 0.06 * i as f64 / 600.0;
            assert_relative_eq!(c.h1(a), 5.0 - 100.0 * a, epsilon = 1e-12);
        }
        let c = Curve::new(8.0, vec![0.0, 0.01, 0.011, 0.05], vec![10.0, 9.9, 2.0, 1.9]).unwrap();
        let mut last = f64::INFINITY;
        for i in 0..=5000 {
            let h = c.h1(0.05 * i as f64 / 5000.0);
            assert!(h <= last + 1e-12);
            last = h;
        }
    }

    #[test]
    fn bad_curves_are_refused() {
        assert!(Curve::new(8.0, vec![0.01], vec![1.0]).is_err());
        assert!(Curve::new(8.0, vec![0.01, 0.01], vec![1.0, 2.0]).is_err());
        assert!(Curve::new(8.0, vec![0.02, 0.01], vec![1.0, 2.0]).is_err());
        assert!(Curve::new(8.0, vec![0.01, 0.02], vec![1.0, f64::NAN]).is_err());
        assert!(Curve::new(f64::NAN, vec![0.01, 0.02], vec![1.0, 2.0]).is_err());
    }

    #[test]
    fn outside_the_data_a_curve_gives_no_excitation() {
        let c = Curve::new(8.0, vec![0.01, 0.02], vec![1.0, 2.0]).unwrap();
        assert_eq!(c.h1(0.005), f64::NEG_INFINITY);
        assert_eq!(c.h1(0.03), f64::NEG_INFINITY);
    }

    proptest! {
        #[test]
        fn pchip_derivative_matches_finite_differences(
            ys in proptest::collection::vec(-10.0..10.0f64, 3..8), t in 0.02..0.98f64,
        ) {
            let xs: Vec<f64> = (0..ys.len()).map(|i| 0.01 * (i as f64) + 0.001 * (i * i) as f64).collect();
            let c = Curve::new(8.0, xs.clone(), ys).unwrap();
            let a = xs[0] + t * (xs[xs.len() - 1] - xs[0]);
            let h = 1e-7;
            let fd = (c.h1(a + h) - c.h1(a - h)) / (2.0 * h);
            prop_assert!((fd - c.dh1(a)).abs() <= 1e-4 * (1.0 + c.dh1(a).abs()));
        }

        #[test]
        fn between_breaks_the_upper_envelope_is_monotone(seed in 0u64..1000, n in 2usize..14) {
            let fam = crate::testing::random_family(seed, n);
            let env = UpperEnvelope::new(fam);
            let b = env.monotone_breaks();
            for w in b.windows(2) {
                let n = 40;
                let vals: Vec<f64> = (0..=n).map(|i| env.h1(w[0] + (w[1] - w[0]) * i as f64 / n as f64)).collect();
                let up = vals.windows(2).all(|v| v[1] >= v[0] - 1e-9);
                let down = vals.windows(2).all(|v| v[1] <= v[0] + 1e-9);
                prop_assert!(up || down, "not monotone on [{}, {}]: {:?}", w[0], w[1], vals);
                // One curve is on top between two breaks (found by brute force here), unless
                // two are level within rounding.
                let top = |a: f64| {
                    let h: Vec<f64> = env.family().curves().iter().map(|c| c.h1(a)).collect();
                    let best = (0..h.len()).max_by(|&i, &j| h[i].total_cmp(&h[j])).unwrap();
                    (best, h)
                };
                let (first, _) = top(w[0] + 0.01 * (w[1] - w[0]));
                for i in 1..n {
                    let (k, h) = top(w[0] + (w[1] - w[0]) * (0.01 + 0.98 * i as f64 / n as f64));
                    prop_assert!(
                        k == first || (h[k] - h[first]).abs() <= 1e-9 * (1.0 + h[k].abs()),
                        "the top curve changes inside [{}, {}] with no break", w[0], w[1]
                    );
                }
            }
        }
    }
}
