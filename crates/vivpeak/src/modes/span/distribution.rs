//! The φ²-weighted distribution of s = |φ| over a mode, its prefix moments and the reduced
//! rule of two nodes per bin: what every span average is computed from.

use super::super::ModeShape;
use super::cubic::PiecewiseCubic;
use std::sync::Arc;

/// The φ²-weighted distribution of s = |φ| over the deck: W_j = w_j φ_j² / Σ w φ² with the
/// shape's quadrature weights w_j, sorted by s, with prefix sums of its moments.
#[derive(Debug, Clone, PartialEq)]
pub struct SpanDistribution {
    pub(super) s: Vec<f64>,
    pub(super) w: Vec<f64>,
    /// prefix[q][k] = Σ_{j<k} W_j s_j^q, q = 0..=3.
    pub(super) prefix: [Vec<f64>; 4],
    pub(super) nodes: Vec<(f64, f64)>,
    pub(super) bins: Vec<Bin>,
    pub(super) peaks: Vec<f64>,
    /// Values of s shared by several points (a regular mesh repeats each |φ| in every half
    /// wave), heaviest first: under the hold rule H̄ has a kink at a = lo/s for each, with a
    /// slope jump proportional to the cluster's weight, so the tables put a point there.
    pub(super) clusters: Vec<f64>,
    /// Bucket index of s: lut[j] = #{s < j·top/NB} for j ≤ NB (top = the largest s, or
    /// 1), lut[NB + 1] = n, and `lut_scale` = NB/top. It narrows the
    /// search for the node count below a knot to a bucket or two (the searches for every
    /// knot at every table point were most of the time of a bridge run).
    pub(super) lut: Vec<u32>,
    pub(super) lut_scale: f64,
    /// (s_j, Σ_{i≤j} W_i), thinned: the below-data shares of every table of this mode.
    pub(super) share: Arc<[(f64, f64)]>,
}

/// One bin of the reduced rule: its points `start..end` of the sorted s (values `lo..=hi`),
/// their weight, and its nodes `nodes.0..nodes.1` of the rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Bin {
    pub(super) lo: f64,
    pub(super) hi: f64,
    pub(super) start: usize,
    pub(super) end: usize,
    pub(super) weight: f64,
    pub(super) nodes: (usize, usize),
}

/// Most local maxima of |φ| whose images a = knot / max get table points of their own.
pub(super) const MAX_PEAKS: usize = 16;

/// A piece of a cubic whose start is more than this many piece lengths from A = 0 (so that
/// the moment expansion would lose more than ~6 digits), or that holds this few nodes, is
/// summed node by node.
pub(super) const DIRECT_BETA: f64 = 40.0;
pub(super) const DIRECT_NODES: usize = 8;

/// Bins of the reduced rule (two nodes each): uniform in √s, finer near the nodes of the
/// mode where a steep H(a s) varies fastest.
pub(super) const BINS: usize = 96;

impl SpanDistribution {
    /// The distribution of `shape`.
    pub fn new(shape: &ModeShape) -> Self {
        let mut pairs: Vec<(f64, f64)> = shape
            .phi()
            .iter()
            .zip(shape.weights())
            .map(|(&p, &w)| (p.abs(), w * p * p))
            .filter(|&(_, w)| w > 0.0)
            .collect();
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let total: f64 = pairs.iter().map(|p| p.1).sum();
        let s: Vec<f64> = pairs.iter().map(|p| p.0).collect();
        let w: Vec<f64> = pairs.iter().map(|p| p.1 / total).collect();
        let mut prefix: [Vec<f64>; 4] = Default::default();
        for (q, pre) in prefix.iter_mut().enumerate() {
            pre.reserve(s.len() + 1);
            let mut acc = 0.0;
            pre.push(0.0);
            for (si, wi) in s.iter().zip(&w) {
                acc += wi * si.powi(q as i32);
                pre.push(acc);
            }
        }
        let (nodes, bins) = reduce(&s, &w);
        // Local extrema of |φ| (other than its zeros): there the density of s is singular,
        // so H̄ is not smooth at a = (model break) / (extremum); those a get table points.
        let ph = shape.phi();
        let mut peaks: Vec<f64> = (0..ph.len())
            .filter(|&i| {
                let v = ph[i].abs();
                let l = if i == 0 { v } else { ph[i - 1].abs() };
                let r = if i + 1 == ph.len() {
                    v
                } else {
                    ph[i + 1].abs()
                };
                (l <= v && r <= v) || (l >= v && r >= v)
            })
            .map(|i| ph[i].abs())
            .filter(|&v| v > 0.0)
            .collect();
        peaks.sort_by(|a, b| b.total_cmp(a));
        peaks.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * *b);
        peaks.truncate(MAX_PEAKS);
        let clusters = clusters(&s, &w);
        let (lut, lut_scale) = bucket_index(&s);
        let share = share_table(&s, &prefix[0]).into();
        Self {
            s,
            w,
            prefix,
            nodes,
            bins,
            peaks,
            clusters,
            lut,
            lut_scale,
            share,
        }
    }

    /// The number of nodes with a·s < k: the same as `s.partition_point(|&x| a * x < k)`
    /// (the same predicate decides, so the same index, bit for bit), searched only within
    /// the buckets of s around k/a. (The searches use [`Self::count_below_from`]; this is its
    /// form from zero, checked against the plain search in the tests.)
    #[cfg(test)]
    pub(super) fn count_below(&self, a: f64, k: f64) -> usize {
        self.count_below_from(a, 1.0 / a, k, 0)
    }

    /// [`Self::count_below`] when it is known to be at least `from` (the count of a smaller
    /// knot at the same a); `inv_a` = 1/a (only the bucket depends on it, so its rounding
    /// does not matter: one division per amplitude instead of one per knot).
    #[inline]
    pub(super) fn count_below_from(&self, a: f64, inv_a: f64, k: f64, from: usize) -> usize {
        let n = self.s.len();
        let t = k * inv_a;
        if !(a > 0.0 && t > 0.0 && t.is_finite()) {
            return self.s.partition_point(|&x| a * x < k);
        }
        let nb = self.lut.len() - 2;
        // With h = top/NB and j = ⌊t/h⌋: every s below (j−1)h ≤ t − h has a·s < k, and every
        // s from (j+2)h ≥ t + h on has a·s ≥ k (the margins h dwarf any rounding); no s
        // exceeds top, so j ≥ NB + 2 means all of them.
        // t > 0, so the (saturating) cast is the floor.
        let j = (t * self.lut_scale) as usize;
        if j > nb + 2 {
            return n;
        }
        let lo = if j == 0 {
            0
        } else {
            self.lut[(j - 1).min(nb + 1)] as usize
        }
        .max(from);
        let hi = if j + 2 > nb + 1 {
            n
        } else {
            self.lut[j + 2] as usize
        };
        lo + self.s[lo..hi].partition_point(|&x| a * x < k)
    }

    /// The sorted values s = |φ| (points where φ = 0 carry no weight and are dropped).
    pub fn s(&self) -> &[f64] {
        &self.s
    }

    /// Their weights W (sum 1).
    pub fn weights(&self) -> &[f64] {
        &self.w
    }

    /// The reduced rule (s, W): two nodes per bin of s matching its moments of order ≤ 3.
    pub fn nodes(&self) -> &[(f64, f64)] {
        &self.nodes
    }

    /// Σ W s^q, q ≤ 3: ∫|φ|^{q+2} / ∫φ² (q = 2 gives ∫φ⁴/∫φ²).
    pub fn moment(&self, q: usize) -> f64 {
        self.prefix[q][self.s.len()]
    }

    /// The share Σ W of the span average with s < `s_max` (i.e. ∫_{|φ|<s_max} φ² / ∫ φ²).
    pub fn share_below(&self, s_max: f64) -> f64 {
        self.prefix[0][self.s.partition_point(|&x| x < s_max)]
    }

    /// H̄(a) = Σ W_j h(a s_j) over every point: the exact sum of the shape's quadrature
    /// (a slow reference for the fast paths).
    pub fn average_direct(&self, h: impl Fn(f64) -> f64, a: f64) -> f64 {
        self.s.iter().zip(&self.w).map(|(s, w)| w * h(a * s)).sum()
    }

    /// Exact H̄ and dH̄/da of a piecewise cubic at `a` (hold rule below its first knot).
    pub(super) fn cubic_average(&self, c: &PiecewiseCubic, a: f64) -> (f64, f64) {
        let bounds = self.knot_bounds(&c.knots, a);
        self.cubic_average_at(c, a, &bounds)
    }

    /// The number of nodes below each knot at amplitude `a` (on the stack for the usual
    /// curve sizes).
    pub(super) fn knot_bounds(&self, knots: &[f64], a: f64) -> smallvec::SmallVec<[usize; 128]> {
        let (n, m) = (self.s.len(), knots.len());
        let top = self.s.last().copied().unwrap_or(0.0);
        let mut bounds = smallvec::SmallVec::with_capacity(m);
        let mut from = 0;
        let inv_a = 1.0 / a;
        for &k in knots {
            if a > 0.0 && a * top < k {
                // a·s ≤ a·top < k for every node, here and at every later (larger) knot.
                bounds.resize(m, n);
                break;
            }
            from = self.count_below_from(a, inv_a, k, from);
            bounds.push(from);
        }
        bounds
    }

    /// The moment sums of nodes `lo..hi` on a piece with t = αs + β: [m0, t1, t2, t3]
    /// (Σ W t^q, which multiply the cubic's coefficients) and [m1, u1, u2] (Σ W s t^q, for
    /// its slope), from the prefix sums of the raw moments.
    #[inline]
    pub(super) fn moment_sums(
        &self,
        lo: usize,
        hi: usize,
        al: f64,
        be: f64,
    ) -> ([f64; 4], [f64; 3]) {
        let m = |q: usize| self.prefix[q][hi] - self.prefix[q][lo];
        let (m0, m1, m2, m3) = (m(0), m(1), m(2), m(3));
        let t1 = al * m1 + be * m0;
        let t2 = al * al * m2 + 2.0 * al * be * m1 + be * be * m0;
        let t3 = al * al * al * m3
            + 3.0 * al * al * be * m2
            + 3.0 * al * be * be * m1
            + be * be * be * m0;
        let u1 = al * m2 + be * m1;
        let u2 = al * al * m3 + 2.0 * al * be * m2 + be * be * m1;
        ([m0, t1, t2, t3], [m1, u1, u2])
    }

    /// [`Self::cubic_average`] at every point of `grid`.
    pub(super) fn cubic_average_sorted(&self, c: &PiecewiseCubic, grid: &[f64]) -> Vec<(f64, f64)> {
        grid.iter().map(|&a| self.cubic_average(c, a)).collect()
    }

    pub(super) fn cubic_average_at(
        &self,
        c: &PiecewiseCubic,
        a: f64,
        bounds: &[usize],
    ) -> (f64, f64) {
        let n = self.s.len();
        let k0 = c.knots[0];
        if a <= 0.0 {
            let (h, d) = c.eval(0.0f64.max(k0));
            return if k0 > 0.0 {
                (h, 0.0)
            } else {
                (h, d * self.moment(1))
            };
        }
        let mut lo = bounds[0];
        let mut h = c.eval(k0).0 * self.prefix[0][lo];
        let mut dh = 0.0;
        let last = c.coef.len() - 1;
        for (i, e) in c.coef.iter().enumerate() {
            if lo >= n {
                break; // every node is placed: the remaining pieces are empty
            }
            let hi = if i == last { n } else { bounds[i + 1] };
            if hi > lo {
                let len = c.knots[i + 1] - c.knots[i];
                let al = a / len;
                let be = -c.knots[i] / len;
                if be.abs() > DIRECT_BETA || hi - lo <= DIRECT_NODES {
                    // A short piece far from A = 0: expanding (αs + β)³ through raw moments
                    // would cancel catastrophically; sum its few nodes directly.
                    for k in lo..hi {
                        let t = al * self.s[k] + be;
                        h += self.w[k] * (e[0] + t * (e[1] + t * (e[2] + t * e[3])));
                        dh += self.w[k] * self.s[k] * (e[1] + t * (2.0 * e[2] + 3.0 * t * e[3]))
                            / len;
                    }
                } else {
                    let (t, d) = self.moment_sums(lo, hi, al, be);
                    h += e[0] * t[0] + e[1] * t[1] + e[2] * t[2] + e[3] * t[3];
                    dh += (e[1] * d[0] + 2.0 * e[2] * d[1] + 3.0 * e[3] * d[2]) / len;
                }
            }
            lo = hi.max(lo);
        }
        (h, dh)
    }
}

/// The part of [`SpanDistribution::cubic_average`] that depends on the knots only, at one
/// amplitude a: for every piece holding nodes, the sums that multiply its four coefficients
/// (value) and three of them (slope), so that each cubic on those knots then costs a short
/// dot product. Built once per a for a family whose curves share their amplitudes.
#[derive(Debug, Clone, Default)]
pub(super) struct CubicBasis {
    /// Σ W of the nodes below the first knot (held at the curve's first value).
    pub(super) held: f64,
    /// Piece index, the sums [m0, t1, t2, t3] (see `cubic_average_at`) and the slope's
    /// [m1, 2 u1, 3 u2] / len, scaled here once so that applying a cubic needs no division
    /// (the division per piece and curve had been the bound on the family's tables).
    pub(super) pieces: Vec<(usize, [f64; 4], [f64; 3])>,
    /// a ≤ 0: no basis, each cubic is evaluated on its own.
    pub(super) degenerate: bool,
}

impl CubicBasis {
    /// H̄ and dH̄/da of the cubic `c` (on the knots the basis was built for); `h0` its value
    /// at the first knot. The same arithmetic as `cubic_average_at` on moment-summed pieces.
    #[inline]
    pub(super) fn apply(&self, c: &PiecewiseCubic, h0: f64) -> (f64, f64) {
        let mut h = h0 * self.held;
        let mut dh = 0.0;
        for &(i, t, d) in &self.pieces {
            let e = &c.coef[i];
            h += e[0] * t[0] + e[1] * t[1] + e[2] * t[2] + e[3] * t[3];
            dh += e[1] * d[0] + e[2] * d[1] + e[3] * d[2];
        }
        (h, dh)
    }
}

impl SpanDistribution {
    /// The [`CubicBasis`] of the knots `knots` at `a` (reusing `out`'s storage).
    pub(super) fn cubic_basis(&self, knots: &[f64], a: f64, out: &mut CubicBasis) {
        out.pieces.clear();
        out.held = 0.0;
        out.degenerate = a <= 0.0;
        if out.degenerate {
            return;
        }
        let n = self.s.len();
        let m = knots.len();
        let bounds = self.knot_bounds(knots, a);
        let mut lo = bounds[0];
        out.held = self.prefix[0][lo];
        let last = m - 2;
        for i in 0..m - 1 {
            if lo >= n {
                break;
            }
            let hi = if i == last { n } else { bounds[i + 1] };
            if hi > lo {
                let len = knots[i + 1] - knots[i];
                let al = a / len;
                let be = -knots[i] / len;
                if be.abs() > DIRECT_BETA || hi - lo <= DIRECT_NODES {
                    let (mut t, mut d) = ([0.0; 4], [0.0; 3]);
                    for k in lo..hi {
                        let x = al * self.s[k] + be;
                        let w = self.w[k];
                        let ws = w * self.s[k];
                        t[0] += w;
                        t[1] += w * x;
                        t[2] += w * x * x;
                        t[3] += w * x * x * x;
                        d[0] += ws;
                        d[1] += ws * x;
                        d[2] += ws * x * x;
                    }
                    out.pieces.push((i, t, slope_sums(d, len)));
                } else {
                    let (t, d) = self.moment_sums(lo, hi, al, be);
                    out.pieces.push((i, t, slope_sums(d, len)));
                }
            }
            lo = hi.max(lo);
        }
    }
}

/// The slope sums [m1, u1, u2] of a piece of length `len` as [m1, 2 u1, 3 u2] / len: what
/// multiplies the cubic's coefficients e1, e2, e3 in dH̄/da.
#[inline]
pub(super) fn slope_sums(d: [f64; 3], len: f64) -> [f64; 3] {
    let inv = 1.0 / len;
    [d[0] * inv, 2.0 * d[1] * inv, 3.0 * d[2] * inv]
}

/// Most clusters of equal s whose kinks get table points of their own.
pub(super) const MAX_CLUSTERS: usize = 256;
/// Least weight (share of ∫φ²) of a cluster whose kink gets a table point: lighter kinks are
/// left to the refinement's slope test (a regular mesh of a high mode repeats each |φ| in
/// every half wave, a few per cent of the weight each; a fine mesh spreads its repeats thin).
pub(super) const MIN_CLUSTER_WEIGHT: f64 = 0.005;

/// The values of the sorted `s` that two or more points share (to 1e-9 relative) with at
/// least [`MIN_CLUSTER_WEIGHT`] between them, heaviest first, at most [`MAX_CLUSTERS`].
pub(super) fn clusters(s: &[f64], w: &[f64]) -> Vec<f64> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut i = 0;
    while i < s.len() {
        let mut j = i + 1;
        let mut weight = w[i];
        while j < s.len() && s[j] - s[i] <= 1e-9 * s[i] {
            weight += w[j];
            j += 1;
        }
        if j - i >= 2 && s[i] > 0.0 && weight >= MIN_CLUSTER_WEIGHT {
            out.push((s[i], weight));
        }
        i = j;
    }
    out.sort_by(|a, b| b.1.total_cmp(&a.1));
    out.truncate(MAX_CLUSTERS);
    out.into_iter().map(|c| c.0).collect()
}

/// The bucket index of the sorted `s` (≥ 0) and NB/top: NB = 2n buckets (at least 16) over
/// [0, top], top = the largest s (1 for a normalised shape), entry j = #{s < j·top/NB} for
/// j ≤ NB, then n.
pub(super) fn bucket_index(s: &[f64]) -> (Vec<u32>, f64) {
    let n = s.len();
    let nb = (2 * n).max(16);
    let top = s.last().copied().filter(|&x| x > 0.0).unwrap_or(1.0);
    let mut lut = Vec::with_capacity(nb + 2);
    let mut i = 0;
    for j in 0..=nb {
        let edge = top * (j as f64 / nb as f64);
        while i < n && s[i] < edge {
            i += 1;
        }
        lut.push(i as u32);
    }
    lut.push(n as u32);
    (lut, nb as f64 / top)
}

/// Two nodes per bin (bins uniform in √s) matching the bin's moments Σ W s^q, q = 0..3:
/// the two-point Gauss rule of the bin's own weight distribution.
///
/// The moments are taken about the bin's weighted mean μ (two passes), not a fixed point:
/// with central moments (m0, 0, m2, m3) the orthogonal quadratic is x² − (m3/m2) x − m2/m0,
/// whose roots are at least 2σ apart (σ² = m2/m0), so the nodes never coincide and the
/// weights stay positive. (Raw moments about the bin centre lose every digit of the variance
/// when a bin holds one tight cluster of s: a mirror-symmetric shape gives pairs of nearly
/// equal |φ|, an FE export adds 1e-9 of noise; the nodes then coincided and the weights
/// were ±∞.) A bin whose spread is below 1e-12 of its width is one node at its mean: the
/// error is then O(σ²), far below any digit that matters.
pub(super) fn reduce(s: &[f64], w: &[f64]) -> (Vec<(f64, f64)>, Vec<Bin>) {
    let mut out = Vec::with_capacity(2 * BINS);
    let mut bins = Vec::with_capacity(BINS);
    let mut j = 0;
    for b in 0..BINS {
        let top = ((b + 1) as f64 / BINS as f64).powi(2);
        let bottom = (b as f64 / BINS as f64).powi(2);
        let start = j;
        while j < s.len() && (s[j] < top || b + 1 == BINS) {
            j += 1;
        }
        if j == start {
            continue;
        }
        let (ss, ws) = (&s[start..j], &w[start..j]);
        let m0: f64 = ws.iter().sum();
        let mean = ss.iter().zip(ws).map(|(s, w)| w * s).sum::<f64>() / m0;
        // The mean of values within [s_start, s_end−1] lies there too, up to rounding.
        let mean = mean.clamp(ss[0], ss[ss.len() - 1]);
        let (mut m2, mut m3) = (0.0f64, 0.0f64);
        for (s, w) in ss.iter().zip(ws) {
            let d = s - mean;
            m2 += w * d * d;
            m3 += w * d * d * d;
        }
        let first = out.len();
        let mut bin = Bin {
            lo: ss[0],
            hi: ss[ss.len() - 1],
            start,
            end: j,
            weight: m0,
            nodes: (first, first + 1),
        };
        let var = m2 / m0;
        let width = top - bottom;
        if ss.len() == 1 || var.sqrt() <= 1e-12 * width {
            out.push((mean, m0));
            bins.push(bin);
            continue;
        }
        bin.nodes.1 = first + 2;
        bins.push(bin);
        // Nodes μ + x with x² − g x − σ² = 0, g = m3/m2 (|g| ≤ the bin's spread).
        let g = m3 / m2;
        let disc = (0.25 * g * g + var).sqrt();
        let (x1, x2) = (0.5 * g - disc, 0.5 * g + disc);
        // Weights from Σ W x = 0: W1 x1 + W2 x2 = 0, W1 + W2 = m0.
        let w2 = -x1 / (x2 - x1) * m0;
        let w1 = m0 - w2;
        // The nodes lie within the bin's values (Gauss nodes of a distribution on them);
        // the clamp only guards the sorted order against rounding at the ends.
        out.push(((mean + x1).clamp(ss[0], ss[ss.len() - 1]), w1));
        out.push(((mean + x2).clamp(ss[0], ss[ss.len() - 1]), w2));
    }
    // Gauss nodes lie within their bin's values, and the bins are disjoint: the nodes are
    // sorted by s (`first_free_node` relies on it).
    debug_assert!(out.windows(2).all(|p| p[0].0 <= p[1].0));
    (out, bins)
}

/// (s_j, Σ_{i≤j} W_i) of the distribution, thinned to at most a few thousand entries.
pub(super) fn share_table(s: &[f64], prefix0: &[f64]) -> Vec<(f64, f64)> {
    let n = s.len();
    let step = n.div_ceil(4096).max(1);
    (0..n)
        .filter(|i| i % step == step - 1 || *i == n - 1)
        .map(|i| (s[i], prefix0[i + 1]))
        .collect()
}
