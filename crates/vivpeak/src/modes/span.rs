//! Span averages H̄(a) = ∫ H(a|φ|) φ² dx / ∫ φ² dx of a sectional model over a mode shape
//! (the left side of Eq. 10b divided by ∫φ²): a model of the mode's amplitude a in its own
//! right, which the steady-state solver of the rigid section then solves unchanged.
//!
//! How it is made fast: H̄ depends on the shape only through the φ²-weighted distribution
//! of s = |φ| ([`SpanDistribution`], built once per mode). H̄ is tabulated once per mode and
//! model on a dense grid of a, with exact values *and* slopes, and interpolated by cubic
//! Hermite pieces (fourth order); the solver then works on the table for every damping ratio.
//! The table values come from
//! - for piecewise-cubic models (a tabulated [`Curve`], an [`UpperEnvelope`]): an exact sum
//!   over the pieces with prefix sums of the moments Σ W s^q (q ≤ 3) of the sorted s, so
//!   each value costs O(pieces · log n) instead of O(n);
//! - for any other model (Eq. 12, van der Pol): a reduced rule of two nodes per bin of s that
//!   matches the moments q ≤ 3 of the distribution in each bin (exact for cubics in s,
//!   fourth order otherwise).
//!
//! Below the data: a tabulated model is undefined below its lowest amplitude `lo`, yet near
//! a mode's nodes a|φ| → 0. The rule here: **below `lo`, H is held at H(lo)** (the value at
//! the lowest data amplitude, no extrapolation). It applies to any model whose domain starts
//! above zero. Users are told how much of the span lies below the data
//! ([`SpanAverage::below_data_share`]). A model defined down to A = 0 (Eq. 12) is used as
//! it is, and [`SpanAverage::below_data_excess`] says how much its extrapolation adds.

use super::ModeShape;
use crate::aero::{AeroDamping, Curve, Envelope, EnvelopeModel, SubGrid, UpperEnvelope};
use std::sync::Arc;

/// The φ²-weighted distribution of s = |φ| over the deck: W_j = w_j φ_j² / Σ w φ² with the
/// shape's quadrature weights w_j, sorted by s, with prefix sums of its moments.
#[derive(Debug, Clone, PartialEq)]
pub struct SpanDistribution {
    s: Vec<f64>,
    w: Vec<f64>,
    /// prefix[q][k] = Σ_{j<k} W_j s_j^q, q = 0..=3.
    prefix: [Vec<f64>; 4],
    nodes: Vec<(f64, f64)>,
    bins: Vec<Bin>,
    peaks: Vec<f64>,
    /// Values of s shared by several points (a regular mesh repeats each |φ| in every half
    /// wave), heaviest first: under the hold rule H̄ has a kink at a = lo/s for each, with a
    /// slope jump proportional to the cluster's weight, so the tables put a point there.
    clusters: Vec<f64>,
    /// Bucket index of s: lut[j] = #{s < j·top/NB} for j ≤ NB (top = the largest s, or
    /// 1), lut[NB + 1] = n, and `lut_scale` = NB/top. It narrows the
    /// search for the node count below a knot to a bucket or two (the searches for every
    /// knot at every table point were most of the time of a bridge run).
    lut: Vec<u32>,
    lut_scale: f64,
    /// (s_j, Σ_{i≤j} W_i), thinned: the below-data shares of every table of this mode.
    share: Arc<[(f64, f64)]>,
}

/// One bin of the reduced rule: its points `start..end` of the sorted s (values `lo..=hi`),
/// their weight, and its nodes `nodes.0..nodes.1` of the rule.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Bin {
    lo: f64,
    hi: f64,
    start: usize,
    end: usize,
    weight: f64,
    nodes: (usize, usize),
}

/// Most local maxima of |φ| whose images a = knot / max get table points of their own.
const MAX_PEAKS: usize = 16;

/// A piece of a cubic whose start is more than this many piece lengths from A = 0 (so that
/// the moment expansion would lose more than ~6 digits), or that holds this few nodes, is
/// summed node by node.
const DIRECT_BETA: f64 = 40.0;
const DIRECT_NODES: usize = 8;

/// Bins of the reduced rule (two nodes each): uniform in √s, finer near the nodes of the
/// mode where a steep H(a s) varies fastest.
const BINS: usize = 96;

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
    fn count_below(&self, a: f64, k: f64) -> usize {
        self.count_below_from(a, 1.0 / a, k, 0)
    }

    /// [`Self::count_below`] when it is known to be at least `from` (the count of a smaller
    /// knot at the same a); `inv_a` = 1/a (only the bucket depends on it, so its rounding
    /// does not matter: one division per amplitude instead of one per knot).
    #[inline]
    fn count_below_from(&self, a: f64, inv_a: f64, k: f64, from: usize) -> usize {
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
    fn cubic_average(&self, c: &PiecewiseCubic, a: f64) -> (f64, f64) {
        let bounds = self.knot_bounds(&c.knots, a);
        self.cubic_average_at(c, a, &bounds)
    }

    /// The number of nodes below each knot at amplitude `a` (on the stack for the usual
    /// curve sizes).
    fn knot_bounds(&self, knots: &[f64], a: f64) -> smallvec::SmallVec<[usize; 128]> {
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
    fn moment_sums(&self, lo: usize, hi: usize, al: f64, be: f64) -> ([f64; 4], [f64; 3]) {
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
    fn cubic_average_sorted(&self, c: &PiecewiseCubic, grid: &[f64]) -> Vec<(f64, f64)> {
        grid.iter().map(|&a| self.cubic_average(c, a)).collect()
    }

    fn cubic_average_at(&self, c: &PiecewiseCubic, a: f64, bounds: &[usize]) -> (f64, f64) {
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
struct CubicBasis {
    /// Σ W of the nodes below the first knot (held at the curve's first value).
    held: f64,
    /// Piece index, the sums [m0, t1, t2, t3] (see `cubic_average_at`) and the slope's
    /// [m1, 2 u1, 3 u2] / len, scaled here once so that applying a cubic needs no division
    /// (the division per piece and curve had been the bound on the family's tables).
    pieces: Vec<(usize, [f64; 4], [f64; 3])>,
    /// a ≤ 0: no basis, each cubic is evaluated on its own.
    degenerate: bool,
}

impl CubicBasis {
    /// H̄ and dH̄/da of the cubic `c` (on the knots the basis was built for); `h0` its value
    /// at the first knot. The same arithmetic as `cubic_average_at` on moment-summed pieces.
    #[inline]
    fn apply(&self, c: &PiecewiseCubic, h0: f64) -> (f64, f64) {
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
    fn cubic_basis(&self, knots: &[f64], a: f64, out: &mut CubicBasis) {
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
fn slope_sums(d: [f64; 3], len: f64) -> [f64; 3] {
    let inv = 1.0 / len;
    [d[0] * inv, 2.0 * d[1] * inv, 3.0 * d[2] * inv]
}

/// Most clusters of equal s whose kinks get table points of their own.
const MAX_CLUSTERS: usize = 256;
/// Least weight (share of ∫φ²) of a cluster whose kink gets a table point: lighter kinks are
/// left to the refinement's slope test (a regular mesh of a high mode repeats each |φ| in
/// every half wave, a few per cent of the weight each; a fine mesh spreads its repeats thin).
const MIN_CLUSTER_WEIGHT: f64 = 0.005;

/// The values of the sorted `s` that two or more points share (to 1e-9 relative) with at
/// least [`MIN_CLUSTER_WEIGHT`] between them, heaviest first, at most [`MAX_CLUSTERS`].
fn clusters(s: &[f64], w: &[f64]) -> Vec<f64> {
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
fn bucket_index(s: &[f64]) -> (Vec<u32>, f64) {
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
fn reduce(s: &[f64], w: &[f64]) -> (Vec<(f64, f64)>, Vec<Bin>) {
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

/// A piecewise cubic in A: on [knots[i], knots[i+1]] it is Σ_p e_p t^p with
/// t = (A − knots[i]) / (knots[i+1] − knots[i]).
#[derive(Debug, Clone, PartialEq)]
pub struct PiecewiseCubic {
    knots: Vec<f64>,
    coef: Vec<[f64; 4]>,
}

impl PiecewiseCubic {
    /// The cubic Hermite interpolant of `values` and `slopes` at `knots` (strictly
    /// increasing, at least two).
    pub fn hermite(knots: &[f64], values: &[f64], slopes: &[f64]) -> Self {
        let coef = (0..knots.len() - 1)
            .map(|i| {
                let len = knots[i + 1] - knots[i];
                hermite_coefficients(
                    values[i],
                    values[i + 1],
                    len * slopes[i],
                    len * slopes[i + 1],
                )
            })
            .collect();
        Self {
            knots: knots.to_vec(),
            coef,
        }
    }

    /// The exact piecewise-cubic form of a PCHIP curve.
    pub fn from_curve(c: &Curve) -> Self {
        Self::hermite(c.amplitudes(), c.values(), c.slopes())
    }

    /// The exact piecewise-cubic form of the upper boundary of a family (between its breaks
    /// one curve dominates), or `None` when some stretch of its domain has no curve.
    pub fn from_upper_envelope(env: &UpperEnvelope) -> Option<Self> {
        let b = env.monotone_breaks();
        let curves = env.family().curves();
        let mut values = Vec::with_capacity(b.len());
        let mut slopes = Vec::with_capacity(b.len());
        let mut coef = Vec::with_capacity(b.len());
        for w in b.windows(2) {
            let mid = 0.5 * (w[0] + w[1]);
            let best = curves
                .iter()
                .filter(|c| c.domain().0 <= w[0] && c.domain().1 >= w[1])
                .max_by(|x, y| x.h1(mid).total_cmp(&y.h1(mid)))?;
            let (h0, d0) = (best.h1(w[0]), best.dh1(w[0]));
            let (h1, d1) = (best.h1(w[1]), best.dh1(w[1]));
            let len = w[1] - w[0];
            coef.push(hermite_coefficients(h0, h1, len * d0, len * d1));
            values.push(h0);
            slopes.push(d0);
        }
        Some(Self { knots: b, coef })
    }

    /// Value and slope at `a` (clamped to the end pieces).
    pub fn eval(&self, a: f64) -> (f64, f64) {
        let k = self
            .knots
            .partition_point(|&x| x <= a)
            .saturating_sub(1)
            .min(self.coef.len() - 1);
        let len = self.knots[k + 1] - self.knots[k];
        let t = (a - self.knots[k]) / len;
        let e = &self.coef[k];
        (
            e[0] + t * (e[1] + t * (e[2] + t * e[3])),
            (e[1] + t * (2.0 * e[2] + 3.0 * t * e[3])) / len,
        )
    }
}

/// Power-basis coefficients in t ∈ [0, 1] of the cubic with end values h0, h1 and end
/// derivatives (per unit t) g0, g1.
fn hermite_coefficients(h0: f64, h1: f64, g0: f64, g1: f64) -> [f64; 4] {
    [
        h0,
        g0,
        3.0 * (h1 - h0) - 2.0 * g0 - g1,
        2.0 * (h0 - h1) + g0 + g1,
    ]
}

/// How table values are computed exactly.
#[derive(Debug, Clone, PartialEq)]
enum Exact {
    Cubic(PiecewiseCubic),
    Nodes,
}

/// Grid sizes of the table before refinement: uniform points on a finite domain, geometric
/// ones on an infinite one (relative spacing 7 %); the refinement (value and slope at every
/// midpoint) does the rest, so a denser start only costs time.
const UNIFORM_POINTS: usize = 40;
const GEOMETRIC_POINTS: usize = 160;
const GEOMETRIC_SPAN: f64 = 1e5;
/// Refinement of the table: passes (each halves the intervals it splits; eight reach 1/256 of
/// the initial spacing, enough for the (a − lo/p)^{3/2} start of H̄ at each hold kink),
/// tolerance relative to the local |H̄|, and a cap on its size.
const REFINE_PASSES: usize = 8;
/// (1e-6 keeps amplitudes within a few 1e-6 of the exact sums; tighter costs 3x the time.)
const REFINE_TOLERANCE: f64 = 1e-6;
const MAX_TABLE_POINTS: usize = 2500;

/// The adaptive refinement of one table: every interval whose Hermite midpoint misses the
/// exact value by more than REFINE_TOLERANCE of the local |H̄| (at least 1, since H1* and
/// the damping levels that matter are of order 1 to 100) is halved; only the halves of split
/// intervals are looked at again (a few passes, capped). Driven from outside ([`Self::mids`]
/// then [`Self::accept`]) so that tables sharing their exact sums can be refined in step.
///
/// The points are kept in the order they were computed and sorted once at the end: a pass
/// costs only its own intervals (rebuilding the sorted table every pass was a tenth of the
/// time of a bridge's describing-function tables).
struct Refiner {
    /// (A, H̄, dH̄/dA) of every point so far, in the order computed.
    points: Vec<(f64, f64, f64)>,
    /// The intervals to look at in the next pass, as indices into `points`, increasing.
    todo: Vec<(u32, u32)>,
    passes: usize,
}

impl Refiner {
    /// A table on the increasing `grid` with its exact values and slopes.
    fn new(grid: Vec<f64>, values: Vec<f64>, slopes: Vec<f64>) -> Self {
        let points: Vec<(f64, f64, f64)> = grid
            .iter()
            .zip(&values)
            .zip(&slopes)
            .map(|((&a, &h), &d)| (a, h, d))
            .collect();
        let todo = (1..points.len() as u32).map(|i| (i - 1, i)).collect();
        Self {
            points,
            todo,
            passes: 0,
        }
    }

    /// The midpoints to compute exactly for the next pass, increasing (none when done).
    fn mids(&self) -> Vec<f64> {
        if self.passes >= REFINE_PASSES || self.points.len() >= MAX_TABLE_POINTS {
            return Vec::new();
        }
        let p = &self.points;
        self.todo
            .iter()
            .map(|&(l, r)| 0.5 * (p[l as usize].0 + p[r as usize].0))
            .collect()
    }

    /// One pass: the exact values and slopes at the points [`Self::mids`] gave.
    fn accept(&mut self, mids: &[f64], exact_mid: &[(f64, f64)]) {
        self.passes += 1;
        let mut next = Vec::with_capacity(2 * self.todo.len());
        for (k, &(l, r)) in self.todo.iter().enumerate() {
            let ((x0, v0, s0), (x1, v1, s1)) = (self.points[l as usize], self.points[r as usize]);
            let (mid, (h, d)) = (mids[k], exact_mid[k]);
            let len = x1 - x0;
            let e = hermite_coefficients(v0, v1, len * s0, len * s1);
            let guess = e[0] + 0.5 * (e[1] + 0.5 * (e[2] + 0.5 * e[3]));
            // The slope too: a kink of H̄ inside the interval (the hold rule's, at a = lo/s
            // for every s) can leave the midpoint value right by chance, never its slope.
            let guess_slope = e[1] + e[2] + 0.75 * e[3];
            let local = v0.abs().max(v1.abs()).max(1.0);
            let off = (h - guess).abs().max(0.25 * (len * d - guess_slope).abs());
            if off > REFINE_TOLERANCE * local && mid > x0 && mid < x1 {
                let m = self.points.len() as u32;
                self.points.push((mid, h, d));
                next.push((l, m));
                next.push((m, r));
            }
        }
        self.todo = next;
    }

    /// The refined table: grid, values and slopes, by increasing A.
    fn into_table(mut self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        // Every point is distinct (a midpoint lies strictly inside its interval).
        self.points.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let n = self.points.len();
        let (mut g, mut v, mut d) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        for (a, h, s) in self.points {
            g.push(a);
            v.push(h);
            d.push(s);
        }
        (g, v, d)
    }
}

/// Builds and refines several tables in step, from their initial grids: at every point
/// that any of them needs, `eval(a, need, out)` computes the exact value and slope of the
/// tables k with `need[k]` into `out[k]` (so that work shared between the tables, e.g. the
/// model's values at the shape's nodes, is done once per point). Each table ends up exactly
/// as if it had been refined alone.
fn refine_in_step(
    grids: Vec<Vec<f64>>,
    mut eval: impl FnMut(f64, &[bool], &mut [(f64, f64)]),
) -> Vec<Refiner> {
    let k = grids.len();
    let mut need = vec![false; k];
    let mut out = vec![(0.0, 0.0); k];
    // The values of every table at its sorted points `pts[j]`.
    let mut run = |pts: &[&[f64]]| -> Vec<Vec<(f64, f64)>> {
        let mut res: Vec<Vec<(f64, f64)>> =
            pts.iter().map(|p| Vec::with_capacity(p.len())).collect();
        let mut at = vec![0usize; k];
        // The lists are strictly increasing: walk their union in order (a k-way merge; the
        // smallest head next), each point once.
        loop {
            let mut next: Option<f64> = None;
            for j in 0..k {
                if let Some(&v) = pts[j].get(at[j]) {
                    if next.is_none_or(|a| v < a) {
                        next = Some(v);
                    }
                }
            }
            let Some(a) = next else { break };
            for j in 0..k {
                need[j] = pts[j].get(at[j]) == Some(&a);
            }
            eval(a, &need, &mut out);
            for j in 0..k {
                if need[j] {
                    at[j] += 1;
                    res[j].push(out[j]);
                }
            }
        }
        res
    };
    let first = run(&grids.iter().map(|g| g.as_slice()).collect::<Vec<_>>());
    let mut refiners: Vec<Refiner> = grids
        .into_iter()
        .zip(first)
        .map(|(g, vs)| {
            let (v, d) = vs.into_iter().unzip();
            Refiner::new(g, v, d)
        })
        .collect();
    loop {
        let mids: Vec<Vec<f64>> = refiners.iter().map(Refiner::mids).collect();
        if mids.iter().all(|m| m.is_empty()) {
            break;
        }
        let exact = run(&mids.iter().map(|m| m.as_slice()).collect::<Vec<_>>());
        for ((r, m), e) in refiners.iter_mut().zip(&mids).zip(&exact) {
            if !m.is_empty() {
                r.accept(m, e);
            }
        }
    }
    refiners
}

/// The span average H̄(a) of a sectional model over one mode (Eq. 10b), tabulated once and
/// usable wherever an [`AeroDamping`] is: solving H̄(a) = Sc·B/(2πD), with Sc from the
/// mode's equivalent mass, gives the mode's steady amplitudes a = A_max (max |φ| = 1).
#[derive(Debug, Clone, PartialEq)]
pub struct SpanAverage<M> {
    model: M,
    hold: Option<(f64, f64)>,
    nodes: Vec<(f64, f64)>,
    bins: Vec<Bin>,
    /// held_weight[m] = Σ W of the first m bins, summed in order (as the held table's
    /// evaluation would sum them bin by bin).
    held_weight: Vec<f64>,
    /// The sorted (s, W) of every point, kept only under the hold rule (for the bins that
    /// straddle the hold's kink).
    raw: (Vec<f64>, Vec<f64>),
    grid: Vec<f64>,
    values: Vec<f64>,
    slopes: Vec<f64>,
    breaks: Vec<f64>,
    domain: (f64, f64),
    data_lo: Option<f64>,
    /// Shared by every table of the mode (built once with the distribution).
    s_sorted_share: Arc<[(f64, f64)]>,
}

impl<M: AeroDamping> SpanAverage<M> {
    /// The span average of any model over the distribution `dist`, through the reduced rule
    /// of two nodes per bin of s.
    pub fn new(model: M, dist: &SpanDistribution) -> Self {
        Self::build(model, dist, Exact::Nodes, None)
    }

    /// The same, with the model held at its value at amplitude `lo` below `lo` (the hold
    /// rule applied to a model that is defined below its data, e.g. Eq. 12 below the
    /// smallest amplitude it was fitted to).
    pub fn held_below(model: M, lo: f64, dist: &SpanDistribution) -> Self {
        Self::build(model, dist, Exact::Nodes, Some(lo))
    }

    /// The span average of a model that is exactly the piecewise cubic `cubic` (checked
    /// by the caller), through the exact moment sums.
    pub fn with_cubic(model: M, cubic: PiecewiseCubic, dist: &SpanDistribution) -> Self {
        Self::build(model, dist, Exact::Cubic(cubic), None)
    }

    fn build(model: M, dist: &SpanDistribution, exact: Exact, hold_at: Option<f64>) -> Self {
        let (mut me, grid) = Self::prepare(model, dist, matches!(exact, Exact::Nodes), hold_at);
        let exact_at = |me: &Self, pts: &[f64]| -> Vec<(f64, f64)> {
            match &exact {
                Exact::Cubic(c) => dist.cubic_average_sorted(c, pts),
                Exact::Nodes => pts.iter().map(|&a| me.nodes_average(a)).collect(),
            }
        };
        let (values, slopes): (Vec<f64>, Vec<f64>) = exact_at(&me, &grid).into_iter().unzip();
        let mut refiner = Refiner::new(grid, values, slopes);
        loop {
            let mids = refiner.mids();
            if mids.is_empty() {
                break;
            }
            let exact_mid = exact_at(&me, &mids);
            refiner.accept(&mids, &exact_mid);
        }
        me.finish(refiner);
        me
    }

    /// The table's model data and its initial grid (before any value is computed).
    fn prepare(
        model: M,
        dist: &SpanDistribution,
        nodes: bool,
        hold_at: Option<f64>,
    ) -> (Self, Vec<f64>) {
        let (lo, hi) = model.domain();
        let hold = match hold_at {
            Some(l) if l > lo => Some((l, model.h1(l))),
            _ => (lo > 0.0).then(|| (lo, model.h1(lo))),
        };
        let data_lo = model.data_range().map(|r| r.0).filter(|&l| l > 0.0);
        let mut grid: Vec<f64> = if hi.is_finite() {
            (0..UNIFORM_POINTS)
                .map(|i| lo + (hi - lo) * i as f64 / (UNIFORM_POINTS - 1) as f64)
                .collect()
        } else {
            let mut top = model
                .monotone_breaks()
                .last()
                .copied()
                .unwrap_or(0.0)
                .max(model.data_range().map_or(0.0, |r| 3.0 * r.1));
            if top <= lo {
                top = lo + 1.0;
            }
            let span = top - lo;
            let mut g = vec![lo];
            g.extend((0..GEOMETRIC_POINTS).map(|i| {
                lo + span * GEOMETRIC_SPAN.powf(i as f64 / (GEOMETRIC_POINTS - 1) as f64 - 1.0)
            }));
            g
        };
        // The model's own breaks seen through each local maximum of |φ| (with max |φ| = 1
        // this includes the breaks themselves, so a rigid "mode" reproduces the model).
        let top = grid[grid.len() - 1];
        let mut breaks = model.monotone_breaks();
        if let Some((l, _)) = hold {
            breaks.push(l); // the kink of the hold rule
        }
        for &p in &dist.peaks {
            grid.extend(breaks.iter().map(|b| b / p).filter(|&b| b > lo && b < top));
        }
        if let Some((l, _)) = hold {
            grid.extend(
                dist.clusters
                    .iter()
                    .map(|s| l / s)
                    .filter(|&b| b > lo && b < top),
            );
        }
        grid.sort_by(f64::total_cmp);
        grid.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs().max(1e-300));
        let me = Self {
            model,
            hold,
            nodes: if nodes {
                dist.nodes.clone()
            } else {
                Vec::new()
            },
            bins: if nodes { dist.bins.clone() } else { Vec::new() },
            held_weight: if nodes {
                let mut acc = 0.0;
                std::iter::once(0.0)
                    .chain(dist.bins.iter().map(|b| {
                        acc += b.weight;
                        acc
                    }))
                    .collect()
            } else {
                Vec::new()
            },
            raw: if hold.is_some() && nodes {
                (dist.s.clone(), dist.w.clone())
            } else {
                (Vec::new(), Vec::new())
            },
            grid: Vec::new(),
            values: Vec::new(),
            slopes: Vec::new(),
            breaks: Vec::new(),
            domain: (lo, hi),
            data_lo,
            s_sorted_share: dist.share.clone(),
        };
        (me, grid)
    }

    /// Takes the refined table and finds its monotone pieces.
    fn finish(&mut self, refiner: Refiner) {
        let (grid, values, slopes) = refiner.into_table();
        // Breaks: the grid and the interior critical points of each Hermite piece.
        let mut breaks = Vec::with_capacity(grid.len() + 8);
        for i in 0..grid.len() {
            breaks.push(grid[i]);
            if i + 1 < grid.len() {
                let len = grid[i + 1] - grid[i];
                let e = hermite_coefficients(
                    values[i],
                    values[i + 1],
                    len * slopes[i],
                    len * slopes[i + 1],
                );
                for t in quadratic_roots_01(3.0 * e[3], 2.0 * e[2], e[1]) {
                    breaks.push(grid[i] + t * len);
                }
            }
        }
        self.grid = grid;
        self.values = values;
        self.slopes = slopes;
        self.breaks = breaks;
    }

    /// The sectional model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The same table with its model replaced by `f(model)`, which must be the same function
    /// of A (e.g. the model wrapped in [`crate::aero::EnvelopeModel`]): the table is kept,
    /// and the new model serves the evaluations beyond it.
    pub fn map_model<N: AeroDamping>(self, f: impl FnOnce(M) -> N) -> SpanAverage<N> {
        SpanAverage {
            model: f(self.model),
            hold: self.hold,
            nodes: self.nodes,
            bins: self.bins,
            held_weight: self.held_weight,
            raw: self.raw,
            grid: self.grid,
            values: self.values,
            slopes: self.slopes,
            breaks: self.breaks,
            domain: self.domain,
            data_lo: self.data_lo,
            s_sorted_share: self.s_sorted_share,
        }
    }

    /// The model with the hold rule: H(lo) below its lowest amplitude, slope 0 there.
    #[inline]
    fn held(&self, amp: f64) -> (f64, f64) {
        match self.hold {
            Some((lo, h)) if amp < lo => (h, 0.0),
            _ => self.model.h1_and_slope(amp),
        }
    }

    fn nodes_average(&self, a: f64) -> (f64, f64) {
        match self.hold {
            Some((lo, h_lo)) if !self.raw.0.is_empty() => {
                if a <= 0.0 {
                    return (h_lo, 0.0);
                }
                self.held_average(a, lo, h_lo, |_, s| self.model.h1_and_slope(a * s))
            }
            _ => {
                let (mut h, mut d) = (0.0, 0.0);
                for &(s, w) in &self.nodes {
                    let (hv, dv) = self.held(a * s);
                    h += w * hv;
                    d += w * s * dv;
                }
                (h, d)
            }
        }
    }

    /// H̄ and dH̄/da at a > 0 under the hold rule (kink at local amplitude `lo`, value
    /// `h_lo` below it), with the model's value and slope at node n (value s) from `node`.
    /// The bins are sorted and disjoint: those wholly below the kink s = lo/a come first
    /// (held whole), then at most one across it (summed point by point), then those above
    /// it (their nodes, in order). The sums run in the order of a bin-by-bin loop.
    fn held_average(
        &self,
        a: f64,
        lo: f64,
        h_lo: f64,
        node: impl Fn(usize, f64) -> (f64, f64),
    ) -> (f64, f64) {
        let (mut h, mut d) = (0.0, 0.0);
        let t = lo / a;
        let first = self.bins.partition_point(|b| b.hi < t);
        let mut held = self.held_weight[first];
        let mut upper = first;
        if let Some(b) = self.bins.get(first).filter(|b| b.lo < t) {
            upper += 1;
            for k in b.start..b.end {
                let s = self.raw.0[k];
                if s < t {
                    held += self.raw.1[k];
                } else {
                    let (hv, dv) = self.held(a * s);
                    h += self.raw.1[k] * hv;
                    d += self.raw.1[k] * s * dv;
                }
            }
        }
        if let Some(b) = self.bins.get(upper) {
            for n in b.nodes.0..self.nodes.len() {
                let (s, w) = self.nodes[n];
                let (hv, dv) = if a * s < lo { (h_lo, 0.0) } else { node(n, s) };
                h += w * hv;
                d += w * s * dv;
            }
        }
        h += held * h_lo;
        (h, d)
    }

    /// H̄ and dH̄/da at `a` from the table (or, beyond it on an infinite domain, exactly).
    #[inline]
    fn eval(&self, a: f64) -> (f64, f64) {
        if !(a >= self.domain.0 && a <= self.domain.1) {
            return (f64::NEG_INFINITY, 0.0);
        }
        let n = self.grid.len();
        if a > self.grid[n - 1] {
            return self.nodes_average(a);
        }
        let k = self
            .grid
            .partition_point(|&x| x <= a)
            .saturating_sub(1)
            .min(n - 2);
        let len = self.grid[k + 1] - self.grid[k];
        let t = (a - self.grid[k]) / len;
        let e = hermite_coefficients(
            self.values[k],
            self.values[k + 1],
            len * self.slopes[k],
            len * self.slopes[k + 1],
        );
        (
            e[0] + t * (e[1] + t * (e[2] + t * e[3])),
            (e[1] + t * (2.0 * e[2] + 3.0 * t * e[3])) / len,
        )
    }

    /// The share of the span average (∫φ²-weighted) where the local amplitude a|φ| lies
    /// below the lowest amplitude of the model's data, at mode amplitude `a`.
    pub fn below_data_share(&self, a: f64) -> f64 {
        let lo = match (self.data_lo, self.hold) {
            (Some(l), _) => l,
            (None, Some((l, _))) => l,
            _ => return 0.0,
        };
        if a <= 0.0 {
            return 1.0;
        }
        let i = self.s_sorted_share.partition_point(|p| a * p.0 < lo);
        if i == 0 {
            0.0
        } else {
            self.s_sorted_share[i - 1].1
        }
    }

    /// What the model's values below its data add to H̄(a) compared with holding H at its
    /// value at the lowest data amplitude: Σ_{a s < lo} W (H(a s) − H(lo)). Zero for models
    /// under the hold rule; for Eq. 12 the part of H̄ that is pure extrapolation.
    pub fn below_data_excess(&self, a: f64) -> f64 {
        let lo = match (self.data_lo, self.hold) {
            (Some(l), None) => l,
            _ => return 0.0,
        };
        let h_lo = self.model.h1(lo);
        if a <= 0.0 {
            return 0.0;
        }
        self.nodes
            .iter()
            .filter(|&&(s, _)| a * s < lo)
            .map(|&(s, w)| w * (self.model.h1(a * s) - h_lo))
            .sum()
    }

    /// The largest H̄ on [a, ∞) within the domain: the damping level at and above which the
    /// peak amplitude is at most `a` (for a decreasing H̄ simply H̄(a)). `None` when H̄ rises
    /// without bound beyond the table.
    pub fn max_from(&self, a: f64) -> Option<f64> {
        let a = a.max(self.domain.0);
        if a > self.domain.1 {
            return Some(f64::NEG_INFINITY);
        }
        // A NaN anywhere is kept (f64::max would skip it and report a level that was never
        // computed); the caller turns it into an error.
        let nan_max = |x: f64, y: f64| {
            if x.is_nan() || y.is_nan() {
                f64::NAN
            } else {
                x.max(y)
            }
        };
        let mut best = self.h1(a);
        for &b in self.breaks.iter().filter(|&&b| b > a) {
            best = nan_max(best, self.h1(b));
        }
        if self.domain.1.is_infinite() {
            let top = self.grid[self.grid.len() - 1].max(a);
            let (h_top, d_top) = self.nodes_average(top);
            best = nan_max(best, h_top);
            if d_top > 0.0 {
                // Rising beyond the table: follow it outwards while it rises.
                let mut x = top;
                let mut h = h_top;
                for _ in 0..200 {
                    let next = self.nodes_average(2.0 * x).0;
                    if next.is_nan() {
                        return Some(f64::NAN);
                    }
                    if !next.is_finite() || next <= h {
                        break;
                    }
                    h = next;
                    x *= 2.0;
                    if x > 1e12 {
                        return None;
                    }
                }
                best = nan_max(best, h);
            }
        }
        Some(best)
    }
}

/// (s_j, Σ_{i≤j} W_i) of the distribution, thinned to at most a few thousand entries.
fn share_table(s: &[f64], prefix0: &[f64]) -> Vec<(f64, f64)> {
    let n = s.len();
    let step = n.div_ceil(4096).max(1);
    (0..n)
        .filter(|i| i % step == step - 1 || *i == n - 1)
        .map(|i| (s[i], prefix0[i + 1]))
        .collect()
}

/// Roots in (0, 1) of a t² + b t + c, increasing (on the stack: one call per table piece).
fn quadratic_roots_01(a: f64, b: f64, c: f64) -> smallvec::SmallVec<[f64; 2]> {
    let mut r = smallvec::SmallVec::new();
    let scale = a.abs().max(b.abs()).max(c.abs());
    if scale == 0.0 {
        return r;
    }
    if a.abs() <= 1e-14 * scale {
        if b != 0.0 {
            r.push(-c / b);
        }
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc >= 0.0 {
            let q = -0.5 * (b + b.signum() * disc.sqrt());
            r.push(q / a);
            if q != 0.0 {
                r.push(c / q);
            }
        }
    }
    r.retain(|t| *t > 1e-12 && *t < 1.0 - 1e-12);
    if r.len() == 2 && r[1] < r[0] {
        r.swap(0, 1);
    }
    r
}

impl SpanAverage<Curve> {
    /// The span average of one tabulated curve (exact moment sums; hold rule below its data).
    pub fn of_curve(curve: Curve, dist: &SpanDistribution) -> Self {
        let cubic = PiecewiseCubic::from_curve(&curve);
        Self::with_cubic(curve, cubic, dist)
    }
}

impl SpanAverage<Curve> {
    /// The span averages of several curves, each the same table as [`Self::of_curve`]
    /// would build. Curves that share their amplitudes (as the curves of a measured family
    /// usually do) are built together: their tables start on the same grid and refine
    /// by halving, so every point any of them needs is a point of one shared dyadic tree,
    /// where the node counts and moment sums of the knots are computed once for all of them
    /// and each curve adds only its coefficients' dot product.
    pub fn of_curves(curves: &[Curve], dist: &SpanDistribution) -> Vec<Self> {
        let mut out: Vec<Option<Self>> = vec![None; curves.len()];
        let mut done = vec![false; curves.len()];
        for i in 0..curves.len() {
            if done[i] {
                continue;
            }
            let group: Vec<usize> = (i..curves.len())
                .filter(|&j| !done[j] && curves[j].amplitudes() == curves[i].amplitudes())
                .collect();
            for &j in &group {
                done[j] = true;
            }
            if group.len() == 1 {
                out[i] = Some(Self::of_curve(curves[i].clone(), dist));
                continue;
            }
            let built = Self::shared_knots(group.iter().map(|&j| curves[j].clone()), dist);
            for (&j, sa) in group.iter().zip(built) {
                out[j] = Some(sa);
            }
        }
        out.into_iter()
            .map(|s| s.expect("every curve built"))
            .collect()
    }

    /// [`Self::of_curves`] for curves with the same amplitudes.
    fn shared_knots(curves: impl Iterator<Item = Curve>, dist: &SpanDistribution) -> Vec<Self> {
        let mut tables = Vec::new();
        let mut cubics = Vec::new();
        let mut grids = Vec::new();
        for c in curves {
            let cubic = PiecewiseCubic::from_curve(&c);
            // Same knots, same hold point, same peaks: the same initial grid.
            let (me, grid) = Self::prepare(c, dist, false, None);
            let h0 = cubic.eval(cubic.knots[0]).0;
            tables.push(me);
            cubics.push((cubic, h0));
            grids.push(grid);
        }
        let knots = cubics[0].0.knots.clone();
        let mut basis = CubicBasis::default();
        let refiners = refine_in_step(grids, |a, need, out| {
            dist.cubic_basis(&knots, a, &mut basis);
            for ((o, &n), (c, h0)) in out.iter_mut().zip(need).zip(&cubics) {
                if n {
                    *o = if basis.degenerate {
                        dist.cubic_average(c, a)
                    } else {
                        basis.apply(c, *h0)
                    };
                }
            }
        });
        for (t, r) in tables.iter_mut().zip(refiners) {
            t.finish(r);
        }
        tables
    }
}

impl<'m> SpanAverage<&'m Envelope> {
    /// The span averages of Eq. 12 over a mode, held below `lo` (as
    /// [`SpanAverage::held_below`]) and as it is (as [`SpanAverage::new`]), built in step:
    /// at every point either table needs, the exponentials of Eq. 12 at the reduced rule's
    /// nodes are computed once (a vectorised exp) and serve both tables.
    pub fn envelope_pair(env: &'m Envelope, lo: f64, dist: &SpanDistribution) -> (Self, Self) {
        let (mut held, g_held) = Self::prepare(env, dist, true, Some(lo));
        let (mut plain, g_plain) = Self::prepare(env, dist, true, None);
        let mut ev = EnvelopeNodes::new(env, &plain.nodes);
        let refiners = refine_in_step(vec![g_held, g_plain], |a, need, out| {
            // The held table alone needs Eq. 12 only at the nodes above its kink; most of
            // its points (around the kinks' images) need few of them.
            ev.at(a, if need[1] { 0 } else { held.first_free_node(a) });
            if need[0] {
                out[0] = held.nodes_average_with(a, &ev);
            }
            if need[1] {
                out[1] = ev.sum();
            }
        });
        let mut r = refiners.into_iter();
        held.finish(r.next().expect("two tables"));
        plain.finish(r.next().expect("two tables"));
        (held, plain)
    }

    /// [`SpanAverage::new`] of Eq. 12 with the vectorised exponentials.
    pub fn of_envelope(env: &'m Envelope, dist: &SpanDistribution) -> Self {
        let (mut plain, grid) = Self::prepare(env, dist, true, None);
        let mut ev = EnvelopeNodes::new(env, &plain.nodes);
        let refiners = refine_in_step(vec![grid], |a, _, out| {
            ev.at(a, 0);
            out[0] = ev.sum();
        });
        plain.finish(refiners.into_iter().next().expect("one table"));
        plain
    }

    /// The first node of the reduced rule whose local amplitude a·s may lie above the hold
    /// rule's kink: `nodes_average_with` reads the model's values only from here on (the
    /// nodes are sorted by s, and a bin's nodes lie within its values).
    fn first_free_node(&self, a: f64) -> usize {
        match self.hold {
            None => 0,
            Some(_) if a <= 0.0 => self.nodes.len(),
            Some((lo, _)) => self.nodes.partition_point(|p| p.0 < lo / a),
        }
    }

    /// `nodes_average` of the held table, with the model's values at the nodes taken from
    /// `ev` (evaluated at the same a, from at most [`Self::first_free_node`] on).
    fn nodes_average_with(&self, a: f64, ev: &EnvelopeNodes) -> (f64, f64) {
        let Some((lo, h_lo)) = self.hold else {
            return ev.sum();
        };
        if a <= 0.0 {
            return (h_lo, 0.0);
        }
        self.held_average(a, lo, h_lo, |n, _| (ev.h[n], ev.d[n]))
    }
}

/// Eq. 12 and its slope at a·s for every node s of the reduced rule, at one a.
struct EnvelopeNodes {
    p0: f64,
    /// (P_i, −1/c_i) of each term.
    terms: Vec<(f64, f64)>,
    s: Vec<f64>,
    w: Vec<f64>,
    /// W s of each node.
    ws: Vec<f64>,
    h: Vec<f64>,
    d: Vec<f64>,
    x: Vec<f64>,
    plain: (f64, f64),
}

impl EnvelopeNodes {
    fn new(env: &Envelope, nodes: &[(f64, f64)]) -> Self {
        let n = nodes.len();
        Self {
            p0: env.p0(),
            terms: env.terms().iter().map(|t| (t.p, -1.0 / t.c)).collect(),
            s: nodes.iter().map(|p| p.0).collect(),
            w: nodes.iter().map(|p| p.1).collect(),
            ws: nodes.iter().map(|p| p.0 * p.1).collect(),
            h: vec![0.0; n],
            d: vec![0.0; n],
            x: vec![0.0; n],
            plain: (0.0, 0.0),
        }
    }

    /// Fills `h`, `d` with H(a s) and H'(a s) at the nodes `from..`, and, when `from` is 0,
    /// `plain` with the plain span average Σ W H(a s), Σ W s H'(a s) (NaN otherwise). Each
    /// node's values do not depend on `from`.
    fn at(&mut self, a: f64, from: usize) {
        #[cfg(target_arch = "x86_64")]
        {
            if has_avx2_fma() {
                // SAFETY: the processor supports the features the function is compiled for.
                unsafe { self.at_avx2(a, from) };
                return;
            }
        }
        self.at_kernel::<false>(a, from);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn at_avx2(&mut self, a: f64, from: usize) {
        self.at_kernel::<true>(a, from);
    }

    #[inline(always)]
    fn at_kernel<const FMA: bool>(&mut self, a: f64, from: usize) {
        let n = self.s.len();
        let from = from.min(n);
        {
            let (s, h, d, x) = (
                &self.s[from..n],
                &mut self.h[from..n],
                &mut self.d[from..n],
                &mut self.x[from..n],
            );
            h.fill(self.p0);
            d.fill(0.0);
            for &(p, k) in &self.terms {
                let f = a * k;
                for (x, &s) in x.iter_mut().zip(s) {
                    *x = f * s;
                }
                exp_kernel::<FMA>(x);
                for i in 0..x.len() {
                    let e = p * x[i];
                    h[i] += e;
                    d[i] += e * k;
                }
            }
        }
        if from > 0 {
            self.plain = (f64::NAN, f64::NAN);
            return;
        }
        let (w, ws, h, d) = (&self.w[..n], &self.ws[..n], &self.h[..n], &self.d[..n]);
        // Four partial sums, so that the sums vectorise too.
        let (mut sh, mut sd) = ([0.0f64; 4], [0.0f64; 4]);
        let mut i = 0;
        while i + 4 <= n {
            for j in 0..4 {
                sh[j] += w[i + j] * h[i + j];
                sd[j] += ws[i + j] * d[i + j];
            }
            i += 4;
        }
        for j in i..n {
            sh[0] += w[j] * h[j];
            sd[0] += ws[j] * d[j];
        }
        self.plain = (
            (sh[0] + sh[1]) + (sh[2] + sh[3]),
            (sd[0] + sd[1]) + (sd[2] + sd[3]),
        );
    }

    /// Σ W H(a s) and Σ W s H'(a s) over every node (the plain span average) at the a of
    /// the last [`Self::at`].
    fn sum(&self) -> (f64, f64) {
        self.plain
    }
}

/// Whether the processor has AVX2 and FMA (checked once, then cached by std).
#[cfg(target_arch = "x86_64")]
#[inline]
fn has_avx2_fma() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

/// e^x in place for every x ≤ 0 (within 2 ulp; x below −708 gives ≈ 0 instead of a
/// subnormal). Written for the compiler to vectorise (no branches, no table), with AVX2 and
/// FMA where the processor has them: the exponentials of Eq. 12 at the nodes were the
/// largest single cost of the bridge tables, and libm's exp is one scalar call each.
/// (The tables call the kernel inside their own vectorised loop; this is its test entry.)
#[cfg(test)]
fn exp_in_place(x: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    {
        if has_avx2_fma() {
            // SAFETY: the processor supports the features the function is compiled for.
            unsafe { exp_avx2(x) };
            return;
        }
    }
    exp_kernel::<false>(x);
}

#[cfg(all(test, target_arch = "x86_64"))]
#[target_feature(enable = "avx2,fma")]
unsafe fn exp_avx2(x: &mut [f64]) {
    exp_kernel::<true>(x);
}

#[inline(always)]
fn exp_kernel<const FMA: bool>(xs: &mut [f64]) {
    #[inline(always)]
    fn madd<const FMA: bool>(a: f64, b: f64, c: f64) -> f64 {
        if FMA {
            a.mul_add(b, c)
        } else {
            a * b + c
        }
    }
    const LOG2E: f64 = std::f64::consts::LOG2_E;
    // ln 2 split so that n·LN2_HI is exact for |n| < 2^11.
    const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76);
    // 1.5·2^52: adding it rounds to an integer held in the low bits of the mantissa.
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    // Taylor coefficients 1/k!, k = 2..13: on |r| ≤ ln2/2 the remainder is below 2e-16.
    const C: [f64; 12] = [
        1.0 / 2.0,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5040.0,
        1.0 / 40320.0,
        1.0 / 362880.0,
        1.0 / 3628800.0,
        1.0 / 39916800.0,
        1.0 / 479001600.0,
        1.0 / 6227020800.0,
    ];
    #[inline(always)]
    fn one<const FMA: bool>(v: f64) -> f64 {
        let x = if v < -708.0 { -708.0 } else { v };
        let t = madd::<FMA>(x, LOG2E, SHIFT);
        let n = t - SHIFT;
        let r = madd::<FMA>(-n, LN2_LO, madd::<FMA>(-n, LN2_HI, x));
        let mut p = C[11];
        p = madd::<FMA>(p, r, C[10]);
        p = madd::<FMA>(p, r, C[9]);
        p = madd::<FMA>(p, r, C[8]);
        p = madd::<FMA>(p, r, C[7]);
        p = madd::<FMA>(p, r, C[6]);
        p = madd::<FMA>(p, r, C[5]);
        p = madd::<FMA>(p, r, C[4]);
        p = madd::<FMA>(p, r, C[3]);
        p = madd::<FMA>(p, r, C[2]);
        p = madd::<FMA>(p, r, C[1]);
        p = madd::<FMA>(p, r, C[0]);
        let p = madd::<FMA>(madd::<FMA>(p, r, 1.0), r, 1.0);
        // 2^n from the integer in t's low bits (n ≥ −1022 after the clamp).
        let bits = (t.to_bits().wrapping_sub(SHIFT.to_bits()).wrapping_add(1023)) << 52;
        p * f64::from_bits(bits)
    }
    // A plain loop without branches, which the compiler vectorises.
    for v in xs.iter_mut() {
        *v = one::<FMA>(*v);
    }
}

impl<'m> SpanAverage<&'m EnvelopeModel> {
    /// The span averages of an envelope model over a mode. For Eq. 12 with a data range
    /// starting at `lo`: (held below `lo`, as it is), built in step
    /// ([`SpanAverage::envelope_pair`]); without one, (as it is, `None`). For the boundary of
    /// the data (`fit = "none"`): one table by the exact moment sums, held below its first
    /// amplitude as every tabulated model is, and `None`.
    pub fn of_envelope_model(
        model: &'m EnvelopeModel,
        lo: Option<f64>,
        dist: &SpanDistribution,
    ) -> (Self, Option<Self>) {
        match (model, lo) {
            (EnvelopeModel::Eq12(e), Some(lo)) => {
                let (held, plain) = SpanAverage::envelope_pair(e, lo, dist);
                (held.map_model(|_| model), Some(plain.map_model(|_| model)))
            }
            (EnvelopeModel::Eq12(e), None) => {
                (SpanAverage::of_envelope(e, dist).map_model(|_| model), None)
            }
            (EnvelopeModel::Boundary(c), _) => (
                SpanAverage::with_cubic(model, PiecewiseCubic::from_curve(c), dist),
                None,
            ),
        }
    }
}

impl SpanAverage<UpperEnvelope> {
    /// The span average of the exact upper boundary of a family (exact moment sums where
    /// the boundary is covered everywhere, the reduced rule otherwise).
    pub fn of_upper_envelope(env: UpperEnvelope, dist: &SpanDistribution) -> Self {
        match PiecewiseCubic::from_upper_envelope(&env) {
            Some(c) => Self::with_cubic(env, c, dist),
            None => Self::new(env, dist),
        }
    }
}

impl<M: AeroDamping> AeroDamping for SpanAverage<M> {
    fn h1(&self, a: f64) -> f64 {
        self.eval(a).0
    }
    fn dh1(&self, a: f64) -> f64 {
        self.eval(a).1
    }
    fn h1_and_slope(&self, a: f64) -> (f64, f64) {
        self.eval(a)
    }
    fn domain(&self) -> (f64, f64) {
        self.domain
    }
    fn monotone_breaks(&self) -> Vec<f64> {
        self.breaks.clone()
    }
    fn data_range(&self) -> Option<(f64, f64)> {
        self.model.data_range()
    }
    /// The table's pieces are already short cubics: a solver needs no sub-grid of its own.
    fn sub_grid(&self) -> SubGrid {
        SubGrid::PIECE_ENDS
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::{Envelope, Term, VanDerPol};
    use crate::testing::{random_family, SplitMix64};
    use std::f64::consts::PI;

    /// A random multi-span shape on an uneven grid: sines of random span count with random
    /// amplitude per span, plus a little smooth noise.
    pub(crate) fn random_shape(seed: u64, n: usize) -> ModeShape {
        let mut rng = SplitMix64(seed);
        let spans = 1 + (rng.next_u64() % 4) as usize;
        let amps: Vec<f64> = (0..spans).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let half = 1 + (rng.next_u64() % 3) as usize;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let u = i as f64 / (n - 1) as f64;
                spans as f64 * (u + 0.1 * (2.0 * PI * u).sin() / (2.0 * PI))
            })
            .collect();
        let phi = x
            .iter()
            .map(|&x| {
                let k = (x.floor() as usize).min(spans - 1);
                amps[k] * (half as f64 * PI * (x - k as f64)).sin() + 0.01 * (0.7 * x).sin()
            })
            .collect();
        ModeShape::new(x, phi).unwrap()
    }

    /// The slow, obviously correct reference: the shape's quadrature in x, H held at the
    /// lowest data amplitude below it.
    fn naive<M: AeroDamping>(shape: &ModeShape, m: &M, a: f64) -> f64 {
        let lo = m.domain().0;
        quadrature_average(shape, |amp| if amp < lo { m.h1(lo) } else { m.h1(amp) }, a)
    }

    /// ∫ h(a|φ|) φ² dx / ∫ φ² dx by the shape's own quadrature in x.
    fn quadrature_average(shape: &ModeShape, h: impl Fn(f64) -> f64, a: f64) -> f64 {
        let num: f64 = shape
            .weights()
            .iter()
            .zip(shape.phi())
            .map(|(w, p)| w * p * p * h(a * p.abs()))
            .sum();
        num / shape.phi2_integral()
    }

    /// Like `random_family`, without the noise (measured curves are smooth on the scale of
    /// their point spacing; the noisy ones only test the solvers' root bracketing).
    fn smooth_family(seed: u64, n: usize) -> crate::aero::Family {
        let mut rng = SplitMix64(seed);
        let curves = (0..n)
            .map(|k| {
                let m = 6 + (rng.next_u64() % 20) as usize;
                let a: Vec<f64> = (0..m)
                    .map(|i| 0.002 + 0.078 * (i as f64 / (m - 1) as f64).powf(1.3))
                    .collect();
                let (p1, c1, p2, c2, p0) = (
                    rng.uniform(5.0, 60.0),
                    rng.uniform(0.004, 0.03),
                    rng.uniform(0.0, 20.0),
                    rng.uniform(0.02, 0.1),
                    rng.uniform(-3.0, 0.5),
                );
                let h = a
                    .iter()
                    .map(|&x| p1 * (-x / c1).exp() + p2 * (-x / c2).exp() + p0)
                    .collect();
                Curve::new(7.0 + 0.3 * k as f64, a, h).unwrap()
            })
            .collect();
        crate::aero::Family::new(curves).unwrap()
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + b.abs())
    }

    /// Mirror-symmetric shapes put pairs of nearly equal |φ| in one bin; an FE export adds
    /// 1e-9 of noise. The reduced rule stays finite and exact there (it gave ±∞ weights and
    /// NaN averages when its moments were taken about the bin centre).
    #[test]
    fn clustered_bins_give_finite_exact_averages() {
        let env = Envelope::new(
            -0.6,
            vec![
                Term {
                    p: 25063.0,
                    c: 0.0014,
                },
                Term { p: 74.7, c: 0.018 },
            ],
        )
        .unwrap();
        let mut rng = SplitMix64(7);
        for (k, noise) in [(1usize, 0.0), (1, 1e-9), (2, 1e-7), (3, 1e-9), (1, 1e-5)] {
            let n = 2001;
            let x: Vec<f64> = (0..n).map(|i| 1000.0 * i as f64 / (n - 1) as f64).collect();
            let phi: Vec<f64> = x
                .iter()
                .map(|&x| {
                    (k as f64 * PI * x / 1000.0).sin() * (1.0 + noise * rng.uniform(-1.0, 1.0))
                })
                .collect();
            let shape = ModeShape::new(x, phi).unwrap();
            let dist = shape.distribution();
            assert!(dist.nodes().iter().all(|&(s, w)| s.is_finite() && w > 0.0));
            let sa = SpanAverage::new(&env, &dist);
            for i in 0..60 {
                let a = 0.0025 * i as f64;
                let e = naive(&shape, &env, a);
                assert!(
                    close(sa.h1(a), e, 3e-6),
                    "k={k} noise={noise} a={a}: {} vs {e}",
                    sa.h1(a)
                );
            }
        }
    }

    #[test]
    fn fast_paths_match_the_naive_quadrature() {
        let env = Envelope::new(
            -0.6,
            vec![
                Term {
                    p: 25063.0,
                    c: 0.0014,
                },
                Term { p: 74.7, c: 0.018 },
            ],
        )
        .unwrap();
        let vdp = VanDerPol::new(31.9, 1137.6).unwrap();
        for seed in 0..6u64 {
            let shape = random_shape(seed, 500 + 37 * seed as usize);
            let dist = shape.distribution();
            let fam = smooth_family(seed, 5);
            let mut rng = SplitMix64(seed + 99);
            let upper = UpperEnvelope::new(fam.clone());
            let sa_env = SpanAverage::new(&env, &dist);
            let sa_vdp = SpanAverage::new(vdp, &dist);
            let sa_up = SpanAverage::of_upper_envelope(upper.clone(), &dist);
            let curves: Vec<SpanAverage<Curve>> = fam
                .curves()
                .iter()
                .map(|c| SpanAverage::of_curve(c.clone(), &dist))
                .collect();
            for _ in 0..40 {
                let a = rng.uniform(0.0, 0.15);
                let e = naive(&shape, &env, a);
                assert!(
                    close(sa_env.h1(a), e, 3e-6),
                    "env a={a}: {} vs {e}",
                    sa_env.h1(a)
                );
                let v = naive(&shape, &vdp, a);
                assert!(close(sa_vdp.h1(a), v, 1e-10), "vdp a={a}");
                let b = rng.uniform(0.002, 0.08);
                let u = naive(&shape, &upper, b);
                assert!(
                    close(sa_up.h1(b), u, 3e-6),
                    "upper a={b}: {} vs {u}",
                    sa_up.h1(b)
                );

                for (c, sc) in fam.curves().iter().zip(&curves) {
                    let r = naive(&shape, c, b);
                    assert!(close(sc.h1(b), r, 3e-6), "curve a={b}: {} vs {r}", sc.h1(b));
                }
            }
        }
    }

    /// A family whose curves share their amplitudes (two knot sets, so that the grouping is
    /// exercised too), random smooth values, a few with a rise and fall like lock-in curves.
    fn shared_knot_family(seed: u64, n: usize) -> crate::aero::Family {
        let mut rng = SplitMix64(seed);
        let grids: Vec<Vec<f64>> = (0..2)
            .map(|_| {
                let m = 8 + (rng.next_u64() % 40) as usize;
                let (lo, hi) = (rng.uniform(0.001, 0.012), rng.uniform(0.05, 0.1));
                (0..m)
                    .map(|i| lo * (hi / lo).powf(i as f64 / (m - 1) as f64))
                    .collect()
            })
            .collect();
        let curves = (0..n)
            .map(|k| {
                let a = grids[usize::from(k % 3 == 2)].clone();
                let (p1, c1, p2, c2, p0) = (
                    rng.uniform(5.0, 60.0),
                    rng.uniform(0.004, 0.03),
                    rng.uniform(-20.0, 20.0),
                    rng.uniform(0.01, 0.1),
                    rng.uniform(-3.0, 0.5),
                );
                let h = a
                    .iter()
                    .map(|&x| p1 * (-x / c1).exp() + p2 * (-x / c2).exp() * (x / c2) + p0)
                    .collect();
                Curve::new(7.0 + 0.3 * k as f64, a, h).unwrap()
            })
            .collect();
        crate::aero::Family::new(curves).unwrap()
    }

    #[test]
    fn curves_built_in_step_match_the_curves_built_alone() {
        // The shared-knot path must give each curve the table of_curve gives it: the same
        // grid (same refinement decisions) and the same values up to rounding.
        for seed in 0..8u64 {
            let shape = random_shape(seed + 40, 400 + 97 * seed as usize);
            let dist = shape.distribution();
            let fam = shared_knot_family(seed, 2 + (seed % 6) as usize);
            let together = SpanAverage::of_curves(fam.curves(), &dist);
            assert_eq!(together.len(), fam.curves().len());
            let mut rng = SplitMix64(seed + 5);
            for (c, t) in fam.curves().iter().zip(&together) {
                let alone = SpanAverage::of_curve(c.clone(), &dist);
                assert_eq!(t.model().ur(), c.ur());
                assert_eq!(t.grid, alone.grid, "seed {seed}: grids differ");
                for (x, y) in t.values.iter().zip(&alone.values) {
                    assert!(close(*x, *y, 1e-12), "seed {seed}: {x} vs {y}");
                }
                for (x, y) in t.slopes.iter().zip(&alone.slopes) {
                    assert!((x - y).abs() <= 1e-10 * (1.0 + y.abs()), "{x} vs {y}");
                }
                // and against the slow reference, where the curve is defined (these curves
                // and shapes are rougher than `smooth_family`'s: 1e-5)
                let (lo, hi) = c.domain();
                for _ in 0..20 {
                    let a = rng.uniform(lo, hi);
                    let r = naive(&shape, c, a);
                    assert!(close(t.h1(a), r, 1e-5), "a={a}: {} vs {r}", t.h1(a));
                }
            }
        }
    }

    #[test]
    fn envelope_tables_built_in_step_match_the_tables_built_alone() {
        let mut rng = SplitMix64(77);
        for seed in 0..6u64 {
            let env = Envelope::new(
                rng.uniform(-1.0, 0.0),
                vec![
                    Term {
                        p: rng.uniform(100.0, 3e4),
                        c: rng.uniform(0.001, 0.004),
                    },
                    Term {
                        p: rng.uniform(10.0, 100.0),
                        c: rng.uniform(0.01, 0.03),
                    },
                ],
            )
            .unwrap()
            .with_data_range(0.011, 0.065);
            let shape = random_shape(seed + 11, 500 + 300 * seed as usize);
            let dist = shape.distribution();
            let lo = rng.uniform(0.005, 0.02);
            let (held, plain) = SpanAverage::envelope_pair(&env, lo, &dist);
            let held_alone = SpanAverage::held_below(&env, lo, &dist);
            let plain_alone = SpanAverage::new(&env, &dist);
            let single = SpanAverage::of_envelope(&env, &dist);
            for (t, alone) in [
                (&held, &held_alone),
                (&plain, &plain_alone),
                (&single, &plain_alone),
            ] {
                assert_eq!(t.grid, alone.grid, "seed {seed}: grids differ");
                for (x, y) in t.values.iter().zip(&alone.values) {
                    assert!(close(*x, *y, 1e-13), "seed {seed}: {x} vs {y}");
                }
                for (x, y) in t.slopes.iter().zip(&alone.slopes) {
                    assert!((x - y).abs() <= 1e-12 * (1.0 + y.abs()), "{x} vs {y}");
                }
            }
            // Against the slow reference: the reduced rule's two nodes per bin are only
            // ~1e-4 accurate for the steepest of these random envelopes (c1 = 0.001).
            for _ in 0..30 {
                let a = rng.uniform(0.0, 0.15);
                let e = quadrature_average(&shape, |amp| env.h1(amp.max(lo)), a);
                assert!(
                    close(held.h1(a), e, 1e-4),
                    "held a={a}: {} vs {e}",
                    held.h1(a)
                );
                let e = naive(&shape, &env, a);
                assert!(close(plain.h1(a), e, 1e-4), "a={a}: {} vs {e}", plain.h1(a));
            }
        }
    }

    #[test]
    fn the_vectorised_exp_is_within_two_ulp() {
        let mut rng = SplitMix64(3);
        let mut xs: Vec<f64> = (0..20000)
            .map(|_| -rng.uniform(0.0, 1.0).powi(3) * 760.0)
            .collect();
        xs.extend([
            0.0,
            -0.0,
            -1e-300,
            -0.5 * std::f64::consts::LN_2,
            -708.0,
            -708.5,
            -800.0,
        ]);
        let mut ys = xs.clone();
        exp_in_place(&mut ys);
        let mut zs = xs.clone();
        exp_kernel::<false>(&mut zs);
        for ((&x, &y), &z) in xs.iter().zip(&ys).zip(&zs) {
            let e = x.exp();
            if x < -708.0 {
                assert!((0.0..=4e-308).contains(&y) && z <= 4e-308, "x={x}: {y}");
                continue;
            }
            for v in [y, z] {
                assert!((v - e).abs() <= 2.0 * f64::EPSILON * e, "x={x}: {v} vs {e}");
            }
        }
    }

    #[test]
    fn bucketed_counts_match_the_plain_search() {
        // The fast path of the node counts against the plain binary search over all nodes,
        // at random and at awkward (knot, a) pairs: exactly the same index.
        for seed in 0..4u64 {
            let shape = random_shape(seed, 300 + 211 * seed as usize);
            let dist = shape.distribution();
            let s = dist.s();
            let mut rng = SplitMix64(seed + 7);
            let check = |a: f64, k: f64| {
                let plain = s.partition_point(|&x| a * x < k);
                assert_eq!(dist.count_below(a, k), plain, "a={a} k={k}");
            };
            for _ in 0..2000 {
                check(rng.uniform(1e-4, 0.2), rng.uniform(0.0, 0.1));
            }
            for &x in s.iter().step_by(7) {
                for a in [0.01, 0.037, 0.1, 1.0, 3.3] {
                    // k exactly at a node's image and one ulp either side
                    let k = a * x;
                    for kk in [k, f64::from_bits(k.to_bits() + 1), k * (1.0 - 1e-16)] {
                        check(a, kk);
                    }
                }
            }
            for (a, k) in [
                (0.0, 0.01),
                (0.0, 0.0),
                (1e-300, 1.0),
                (5.0, 0.0),
                (1.0, 2.0),
                (1.0, 1.0),
            ] {
                check(a, k);
            }
            // The whole evaluation (bounds of every knot, early exits) against the plain
            // searches, through a random piecewise cubic.
            let knots: Vec<f64> = (0..30).map(|i| 0.002 + 0.003 * i as f64).collect();
            let values: Vec<f64> = knots.iter().map(|&k| 40.0 * (-k / 0.02).exp()).collect();
            let slopes: Vec<f64> = knots.iter().map(|&k| -2000.0 * (-k / 0.02).exp()).collect();
            let c = PiecewiseCubic::hermite(&knots, &values, &slopes);
            for _ in 0..300 {
                let a = rng.uniform(0.0, 0.2);
                let bounds: Vec<usize> = knots
                    .iter()
                    .map(|&k| s.partition_point(|&x| a * x < k))
                    .collect();
                assert_eq!(
                    dist.cubic_average(&c, a),
                    dist.cubic_average_at(&c, a, &bounds)
                );
            }
        }
    }

    #[test]
    fn slopes_match_finite_differences() {
        let shape = random_shape(3, 800);
        let dist = shape.distribution();
        let fam = random_family(7, 3);
        let c = fam.curves()[1].clone();
        let sc = SpanAverage::of_curve(c, &dist);
        for i in 1..50 {
            let a = 0.003 + 0.075 * i as f64 / 50.0;
            let h = 1e-6;
            let fd = (sc.h1(a + h) - sc.h1(a - h)) / (2.0 * h);
            assert!(close(sc.dh1(a), fd, 1e-3), "{} vs {fd}", sc.dh1(a));
        }
    }

    #[test]
    fn a_rigid_mode_reproduces_the_model() {
        let x: Vec<f64> = (0..50).map(|i| i as f64).collect();
        let shape = ModeShape::new(x, vec![1.0; 50]).unwrap();
        let dist = shape.distribution();
        assert_eq!(dist.nodes().len(), 1);
        let fam = random_family(11, 3);
        for c in fam.curves() {
            let sc = SpanAverage::of_curve(c.clone(), &dist);
            for i in 0..=100 {
                let a = c.domain().0 + (c.domain().1 - c.domain().0) * i as f64 / 100.0;
                assert!(
                    close(sc.h1(a), c.h1(a), 1e-9),
                    "a={a} {} vs {}",
                    sc.h1(a),
                    c.h1(a)
                );
            }
        }
    }

    #[test]
    fn share_below_the_data_of_a_sine() {
        // ∫_{|sin|<ε} sin² / ∫ sin² over a half wave: (2/π)(arcsin ε − ε√(1−ε²)).
        let n = 20001;
        let x: Vec<f64> = (0..n).map(|i| i as f64 / (n - 1) as f64).collect();
        let phi = x.iter().map(|&x| (PI * x).sin()).collect();
        let shape = ModeShape::new(x, phi).unwrap();
        let dist = shape.distribution();
        let curve = Curve::new(8.0, vec![0.01, 0.1], vec![10.0, 0.0]).unwrap();
        let sc = SpanAverage::of_curve(curve, &dist);
        let a = 0.05;
        let eps: f64 = 0.01 / a;
        let exact = (2.0 / PI) * (eps.asin() - eps * (1.0 - eps * eps).sqrt());
        assert!(
            (sc.below_data_share(a) - exact).abs() < 1e-4,
            "{} vs {exact}",
            sc.below_data_share(a)
        );
    }
}
