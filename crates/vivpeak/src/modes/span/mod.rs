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

mod cubic;
mod distribution;
mod eq12;
mod refine;
#[cfg(test)]
mod tests;

pub(crate) use cubic::PiecewiseCubic;
pub use distribution::SpanDistribution;

use crate::aero::{AeroDamping, Curve, EnvelopeModel, SubGrid, UpperEnvelope};
use cubic::{hermite_coefficients, quadratic_roots_01};
use distribution::{Bin, CubicBasis};
use refine::{refine_in_step, Exact, Refiner, GEOMETRIC_POINTS, GEOMETRIC_SPAN, UNIFORM_POINTS};
use std::sync::Arc;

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
    pub(crate) fn with_cubic(model: M, cubic: PiecewiseCubic, dist: &SpanDistribution) -> Self {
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
    pub(crate) fn map_model<N: AeroDamping>(self, f: impl FnOnce(M) -> N) -> SpanAverage<N> {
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

    /// Σ W H(a s), Σ W s H'(a s) over the points (s, W), H held below its kink.
    fn points_average(&self, a: f64, s: &[f64], w: &[f64]) -> (f64, f64) {
        let (mut h, mut d) = (0.0, 0.0);
        for (&s, &w) in s.iter().zip(w) {
            let (hv, dv) = self.held(a * s);
            h += w * hv;
            d += w * s * dv;
        }
        (h, d)
    }

    fn nodes_average(&self, a: f64) -> (f64, f64) {
        match self.hold {
            Some((lo, h_lo)) if !self.raw.0.is_empty() => {
                if a <= 0.0 {
                    return (h_lo, 0.0);
                }
                self.held_average(
                    a,
                    lo,
                    h_lo,
                    |_, s| self.model.h1_and_slope(a * s),
                    |s, w| self.points_average(a, s, w),
                )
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
    /// `h_lo` below it), with the model's value and slope at node n (value s) from `node`,
    /// and Σ W H(a s), Σ W s H'(a s) over given points (s, W) from `points`.
    /// The bins are sorted and disjoint: those wholly below the kink s = lo/a come first
    /// (held whole), then at most one across it (its points below the kink held, those
    /// above summed by `points`), then those above it (their nodes, in order).
    fn held_average(
        &self,
        a: f64,
        lo: f64,
        h_lo: f64,
        node: impl Fn(usize, f64) -> (f64, f64),
        points: impl Fn(&[f64], &[f64]) -> (f64, f64),
    ) -> (f64, f64) {
        let (mut h, mut d) = (0.0, 0.0);
        let t = lo / a;
        let first = self.bins.partition_point(|b| b.hi < t);
        let mut held = self.held_weight[first];
        let mut upper = first;
        if let Some(b) = self.bins.get(first).filter(|b| b.lo < t) {
            upper += 1;
            let (s, w) = (&self.raw.0[b.start..b.end], &self.raw.1[b.start..b.end]);
            // The points are sorted by s: those below the kink are held.
            let k = s.partition_point(|&x| x < t);
            held += w[..k].iter().sum::<f64>();
            let (sh, sd) = points(&s[k..], &w[k..]);
            h += sh;
            d += sd;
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

impl<'m> SpanAverage<&'m EnvelopeModel> {
    /// The span averages of an envelope model over a mode. For Eq. 12 with a data range
    /// starting at `lo`: (held below `lo`, as it is), built in step
    /// ([`SpanAverage::envelope_pair`]); without one, (as it is, `None`). For the boundary of
    /// the data (`fit = "none"`): one table by the exact moment sums, held below its first
    /// amplitude as every tabulated model is, and `None`.
    pub(crate) fn of_envelope_model(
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
    pub(crate) fn of_upper_envelope(env: UpperEnvelope, dist: &SpanDistribution) -> Self {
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
