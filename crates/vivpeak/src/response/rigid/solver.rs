//! The steady-state solver of one model: its monotone pieces and sub-grids, prepared once,
//! then the roots of H1*(A) = level (Eq. 11), their stability and the peak at each level.

use super::search::{gallop, inverse_hermite, inverse_hermite_fast};
use super::{Peak, States, SteadyState, SteadyStates, Tail};
use crate::aero::{AeroDamping, SubGrid};
use crate::error::{Error, Result};

/// Solver for the steady states of one model at many damping levels: the monotone pieces of
/// H1* and its values at their ends are computed once, each level then costs one bracketed
/// Newton iteration per root.
///
/// Each monotone piece also carries a sub-grid of H1* values: being monotone, it is searched by
/// bisection on the table, and Newton starts from a bracket a fraction of the piece wide, so
/// that a root costs two or three model evaluations instead of a dozen.
#[derive(Debug, Clone)]
pub struct SteadySolver<M> {
    model: M,
    breaks: Vec<f64>,
    values: Vec<f64>,
    /// Sub-grid of piece i: `sub_x[sub_start[i]..sub_start[i + 1]]`, ends included.
    sub_x: Vec<f64>,
    sub_h: Vec<f64>,
    /// Slopes at the nodes, while the sub-grid is refined (then replaced by `sub_inv_d`).
    sub_d: Vec<f64>,
    /// 1/sub_d (dA/dH1* at the node) and 1/(H1*_j − H1*_{j−1}) of the interval ending at
    /// node j: with them the inverse-Hermite start of a root needs no division.
    sub_inv_d: Vec<f64>,
    sub_inv_step: Vec<f64>,
    sub_start: Vec<usize>,
    /// `reach[i]` = (min, max) of `values[i..]`: a piece at or above i can hold a root only
    /// if the level lies in it, so the topmost root is found by bisection, not a scan.
    reach: Vec<(f64, f64)>,
    infinite: bool,
    data_range: Option<(f64, f64)>,
}

/// How far beyond the ends of its data (relative) an answer still counts as within them:
/// an Eq. 12 fit does not pass exactly through the data, so the peak at the Scruton number
/// of the smallest measured amplitude lands a few parts in 10^4 beside it (Marra's
/// Sc = 78.1: A = 0.01099997 for 0.011), which is no extrapolation worth a flag.
pub const DATA_RANGE_TOLERANCE: f64 = 1e-3;

/// Whether amplitude `a` lies within the data [lo, hi], to [`DATA_RANGE_TOLERANCE`].
pub fn within_data(a: f64, lo: f64, hi: f64) -> bool {
    a <= hi * (1.0 + DATA_RANGE_TOLERANCE) && a >= lo * (1.0 - DATA_RANGE_TOLERANCE)
}

/// Relative accuracy of the inverse-Hermite start that sub-grid refinement aims at: from
/// within 1e-9, the first Newton step is below the 1e-7 stopping step of `refine`, so a root
/// costs one evaluation of the model.
const START_TOLERANCE: f64 = 1e-9;

impl<M: AeroDamping> SteadySolver<M> {
    /// Prepares the solver for `model`, with the sub-grid the model asks for
    /// ([`AeroDamping::sub_grid`]).
    ///
    /// Every value the solver will read (the model at its breaks, on its sub-grid and at the
    /// points the search above the last break visits) is checked here: a NaN or infinite
    /// value is [`Error::NonFinite`], never a tail or a peak. Models checked on input are
    /// finite, so this is a defect of the model's construction when it happens.
    pub fn new(model: M) -> Result<Self> {
        let grid = model.sub_grid();
        Self::with_sub_grid(model, grid)
    }

    /// Prepares the solver for `model` with the sub-grid `grid` instead of the model's own
    /// (e.g. a coarse one when only a few levels will be solved: the answers are the same,
    /// Newton just takes a step or two more from a coarser start).
    pub fn with_sub_grid(model: M, grid: SubGrid) -> Result<Self> {
        let breaks = model.monotone_breaks();
        let infinite = model.domain().1.is_infinite();
        let data_range = model.data_range();
        let pieces = breaks.len().saturating_sub(1);
        let per = (grid.initial / pieces.max(1)).clamp(1, 1024);
        let (mut sub_x, mut sub_h, mut sub_d, mut sub_start) = (
            Vec::with_capacity(pieces * (per + 1)),
            Vec::with_capacity(pieces * (per + 1)),
            Vec::with_capacity(pieces * (per + 1)),
            Vec::with_capacity(pieces + 1),
        );
        sub_start.push(0);
        // Each break is evaluated once: a piece starts where the one before ended (the
        // models are continuous), and the values at the breaks are read off the sub-grid.
        let mut values = Vec::with_capacity(breaks.len());
        let mut last: Option<(f64, f64)> = None;
        for w in breaks.windows(2) {
            for k in 0..=per {
                let x = if k == per {
                    w[1]
                } else {
                    w[0] + (w[1] - w[0]) * k as f64 / per as f64
                };
                let (h, d) = match last {
                    Some(hd) if k == 0 => hd,
                    _ => model.h1_and_slope(x),
                };
                if k == 0 {
                    values.push(h);
                }
                sub_x.push(x);
                sub_h.push(h);
                sub_d.push(d);
                last = Some((h, d));
            }
            sub_start.push(sub_x.len());
        }
        match (last, breaks.first()) {
            (Some((h, _)), _) => values.push(h),
            (None, Some(&a)) => values.push(model.h1(a)),
            (None, None) => {}
        }
        let mut reach = vec![(f64::INFINITY, f64::NEG_INFINITY); values.len()];
        let mut acc = (f64::INFINITY, f64::NEG_INFINITY);
        for (r, &v) in reach.iter_mut().zip(&values).rev() {
            acc = (acc.0.min(v), acc.1.max(v));
            *r = acc;
        }
        let mut me = Self {
            model,
            breaks,
            values,
            reach,
            sub_x,
            sub_h,
            sub_d,
            sub_inv_d: Vec::new(),
            sub_inv_step: Vec::new(),
            sub_start,
            infinite,
            data_range,
        };
        me.refine_sub_grid(grid.max);
        // The slopes themselves are only needed while refining.
        me.sub_inv_d = std::mem::take(&mut me.sub_d)
            .into_iter()
            .map(|d| 1.0 / d)
            .collect();
        me.sub_inv_step = (0..me.sub_h.len())
            .map(|j| {
                if j == 0 {
                    0.0
                } else {
                    1.0 / (me.sub_h[j] - me.sub_h[j - 1])
                }
            })
            .collect();
        me.check_finite()?;
        Ok(me)
    }

    /// [`Error::NonFinite`] at the first value of the model the solver would read that is
    /// not finite.
    fn check_finite(&self) -> Result<()> {
        let bad = |what, value: f64, amplitude| {
            Err(Error::NonFinite {
                what,
                value,
                amplitude,
            })
        };
        if self.breaks.is_empty() {
            return bad("the model's amplitude range", f64::NAN, f64::NAN);
        }
        for (x, v) in self.breaks.iter().zip(&self.values) {
            if !v.is_finite() {
                return bad("H1* of the model", *v, *x);
            }
        }
        for (x, v) in self.sub_x.iter().zip(&self.sub_h) {
            if !v.is_finite() {
                return bad("H1* of the model", *v, *x);
            }
        }
        if self.infinite {
            // The points `tail` visits above the last break lie between these two, and there
            // the model is monotone (the trait's contract): finite at both ends, finite between.
            let a_last = self.breaks[self.breaks.len() - 1];
            let first = if a_last > 0.0 { 2.0 * a_last } else { 1e-3 };
            let mut last = first;
            while last * 2.0 <= 2e12 {
                last *= 2.0;
            }
            for x in [first, last] {
                let v = self.model.h1(x);
                if !v.is_finite() {
                    return bad("H1* of the model", v, x);
                }
            }
        }
        Ok(())
    }

    /// Halves every sub-grid interval whose inverse-Hermite start misses the root at its
    /// midpoint by more than [`START_TOLERANCE`], pass after pass, while the grid stays
    /// within `max` nodes. (The midpoint is where the error of a cubic interpolant peaks.)
    fn refine_sub_grid(&mut self, max: usize) {
        while self.sub_x.len() < max {
            let n = self.sub_x.len();
            let (mut x, mut h, mut d) = (
                Vec::with_capacity(2 * n),
                Vec::with_capacity(2 * n),
                Vec::with_capacity(2 * n),
            );
            let mut start = Vec::with_capacity(self.sub_start.len());
            start.push(0);
            let mut split = 0usize;
            for p in self.sub_start.windows(2) {
                for j in p[0]..p[1] {
                    x.push(self.sub_x[j]);
                    h.push(self.sub_h[j]);
                    d.push(self.sub_d[j]);
                    if j + 1 == p[1] || n + split >= max {
                        continue;
                    }
                    let (xa, xb) = (self.sub_x[j], self.sub_x[j + 1]);
                    let xm = 0.5 * (xa + xb);
                    if !(xm > xa && xm < xb) {
                        continue;
                    }
                    let (hm, dm) = self.model.h1_and_slope(xm);
                    let guess = inverse_hermite(
                        xa,
                        xb,
                        self.sub_h[j] - hm,
                        self.sub_h[j + 1] - hm,
                        self.sub_d[j],
                        self.sub_d[j + 1],
                    );
                    if (guess - xm).abs() > START_TOLERANCE * xm.abs() {
                        x.push(xm);
                        h.push(hm);
                        d.push(dm);
                        split += 1;
                    }
                }
                start.push(x.len());
            }
            self.sub_x = x;
            self.sub_h = h;
            self.sub_d = d;
            self.sub_start = start;
            if split == 0 {
                break;
            }
        }
    }

    /// The model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// Every steady state at damping level `level` (Eq. 11).
    pub fn steady_states(&self, level: f64) -> SteadyStates {
        self.states_at(level, None)
    }

    fn states_at(&self, level: f64, mut cursor: Option<&mut Cursor>) -> SteadyStates {
        let mut states = States::new();
        let g0 = self.values[0] - level;
        states.extend(self.root_at_start(level));
        for i in 0..self.breaks.len().saturating_sub(1) {
            let hint = cursor.as_deref_mut().and_then(|c| c.at.get_mut(i));
            if let Some(s) = self.root_on_piece(i, level, hint) {
                states.push(s);
            }
            states.extend(self.root_after_flat(i, level));
        }
        let tail = self.tail(level, &mut states);
        SteadyStates {
            level,
            rest_stable: g0 < 0.0,
            states,
            tail,
        }
    }

    /// Every steady state at damping level `level` and the peak among them, in one pass.
    pub fn solve(&self, level: f64) -> (SteadyStates, Peak) {
        let states = self.steady_states(level);
        let peak = self.peak_of(&states);
        (states, peak)
    }

    /// A cursor for [`Self::solve_near`]: it remembers where on each piece the last root was.
    pub fn cursor(&self) -> Cursor {
        Cursor {
            at: self.sub_start.windows(2).map(|w| w[0] + 1).collect(),
        }
    }

    /// [`Self::solve`] for the next level of a sweep: the sub-grid search starts where the
    /// previous level's root was and gallops from there, so a sorted sweep finds each
    /// bracket in a step or two instead of a bisection of the whole table (whose dependent
    /// loads were most of the cost of a root). Any order of levels gives the same answers.
    pub fn solve_near(&self, level: f64, cursor: &mut Cursor) -> (SteadyStates, Peak) {
        let states = self.states_at(level, Some(cursor));
        let peak = self.peak_of(&states);
        (states, peak)
    }

    fn peak_of(&self, states: &SteadyStates) -> Peak {
        match states.tail {
            Tail::Settles => {
                let a = states
                    .states
                    .iter()
                    .rev()
                    .find(|s| s.stable)
                    .map_or(0.0, |s| s.amplitude);
                self.make_peak(a, Tail::Settles)
            }
            Tail::AboveRange { hi } => self.make_peak(hi, states.tail),
            Tail::Unbounded => self.make_peak(f64::INFINITY, states.tail),
            // Not a tail of the solver's (the studies make it of a peak).
            Tail::BelowRange { lo } => self.make_peak(lo, states.tail),
        }
    }

    /// The peak amplitude at damping level `level`: the largest stable steady amplitude, found
    /// by scanning the pieces from the top down (the fast path of a Scruton sweep).
    ///
    /// The peak of a rigid section at Sc = 10 from a one-term envelope, against the closed
    /// form A = −c1 ln[(h − P0)/P1] (Eq. 12, n = 1):
    ///
    /// ```
    /// use vivpeak::aero::{Envelope, Term};
    /// use vivpeak::response::SteadySolver;
    /// use vivpeak::section::Section;
    ///
    /// let env = Envelope::new(-0.5, vec![Term { p: 30.0, c: 0.015 }])?;
    /// let level = Section::new(0.3, 0.075)?.damping_level(10.0); // Sc·B/(2πD)
    /// let peak = SteadySolver::new(&env)?.peak(level);
    /// let closed = -0.015 * ((level + 0.5) / 30.0).ln();
    /// assert!((peak.settled().unwrap() - closed).abs() < 1e-9);
    /// # Ok::<(), vivpeak::Error>(())
    /// ```
    pub fn peak(&self, level: f64) -> Peak {
        let mut tail_states = States::new();
        let tail = self.tail(level, &mut tail_states);
        if let Some(s) = tail_states.pop() {
            return self.make_peak(s.amplitude, Tail::Settles);
        }
        match tail {
            Tail::Settles => {}
            Tail::AboveRange { hi } => return self.make_peak(hi, tail),
            Tail::Unbounded => return self.make_peak(f64::INFINITY, tail),
            Tail::BelowRange { lo } => return self.make_peak(lo, tail),
        }
        // Above the top root the net damping is positive, so the topmost root is a downward
        // crossing, i.e. stable: it is the peak. No piece above the last i whose suffix of
        // break values spans the level can hold a root (it needs values on both sides).
        let pieces = self.breaks.len().saturating_sub(1);
        let top = self.reach[..pieces].partition_point(|&(lo, hi)| lo <= level && level <= hi);
        for i in (0..top.min(pieces)).rev() {
            if let Some(s) = self.root_on_piece(i, level, None) {
                return self.make_peak(s.amplitude, Tail::Settles);
            }
            if let Some(s) = self.root_after_flat(i, level) {
                return self.make_peak(s.amplitude, Tail::Settles);
            }
        }
        let a = self.root_at_start(level).map_or(0.0, |s| s.amplitude);
        self.make_peak(a, Tail::Settles)
    }

    /// A root at the start of piece `i` > 0 that starts exactly at the level and falls, after
    /// a piece level with it (a boundary held at a measured point's value below the point's
    /// amplitude: that point, at its own Scruton number): the stable root no piece ends with
    /// (a piece ending at the level holds a root only if it crosses it).
    fn root_after_flat(&self, i: usize, level: f64) -> Option<SteadyState> {
        (i > 0
            && i + 1 < self.values.len()
            && self.values[i - 1] == level
            && self.values[i] == level
            && self.values[i + 1] < level)
            .then(|| SteadyState {
                amplitude: self.breaks[i],
                stable: true,
            })
    }

    /// A root exactly at the lower end of a domain that starts above A = 0 (a model of data
    /// whose smallest amplitude has H1* equal to the level, as a measured peak does at its
    /// own Scruton number), where H1* then falls: a stable steady state. (A root at a break
    /// otherwise belongs to the piece that ends there, and no piece ends at the first one.)
    fn root_at_start(&self, level: f64) -> Option<SteadyState> {
        (self.breaks.len() >= 2
            && self.breaks[0] > 0.0
            && self.values[0] == level
            && self.values[1] < level)
            .then(|| SteadyState {
                amplitude: self.breaks[0],
                stable: true,
            })
    }

    /// An upper bound on `self.peak(level).amplitude` at the cost of one bisection: the top
    /// of the highest piece that could hold a root (0 when none can), or +∞ when the tail
    /// above the last break decides the peak (only [`Self::peak`] knows it then). A maximum
    /// over many solvers (the DF model's curves) can skip those that cannot beat the best.
    pub(crate) fn peak_bound(&self, level: f64) -> f64 {
        let n = self.breaks.len();
        let g_last = self.values[n - 1] - level;
        // The cases where `tail` settles without a root of its own (NaN falls through to +∞).
        if !(g_last < 0.0 || (g_last == 0.0 && !self.infinite)) {
            return f64::INFINITY;
        }
        let pieces = n.saturating_sub(1);
        let top = self.reach[..pieces]
            .partition_point(|&(lo, hi)| lo <= level && level <= hi)
            .min(pieces);
        // A root on piece i lies in [breaks[i], breaks[i + 1]].
        if top == 0 {
            self.root_at_start(level).map_or(0.0, |s| s.amplitude)
        } else {
            self.breaks[top]
        }
    }

    fn make_peak(&self, amplitude: f64, tail: Tail) -> Peak {
        let extrapolated = match (tail, self.data_range) {
            // "No VIV" (0) below data that start above 0 is the model's answer below them,
            // as much an extrapolation as a small peak there.
            (Tail::Settles, Some((lo, hi))) => !within_data(amplitude, lo, hi),
            (Tail::Settles, None) => false,
            _ => true,
        };
        Peak {
            amplitude,
            tail,
            extrapolated,
        }
    }

    /// Looks above the last break: on an infinite domain H1* is monotone there, so search
    /// outwards for the crossing; on a finite one, report whether H1* is still above the level.
    fn tail(&self, level: f64, states: &mut States) -> Tail {
        let n = self.breaks.len();
        let (a_last, g_last) = (self.breaks[n - 1], self.values[n - 1] - level);
        if g_last < 0.0 {
            return Tail::Settles;
        }
        if !self.infinite {
            return if g_last == 0.0 {
                Tail::Settles
            } else {
                Tail::AboveRange { hi: a_last }
            };
        }
        let mut lo = a_last;
        let mut hi = if a_last > 0.0 { 2.0 * a_last } else { 1e-3 };
        for _ in 0..2000 {
            let g = self.model.h1(hi) - level;
            if g < 0.0 {
                let a = self.refine(lo, hi, level, 1.0, 0.5 * (lo + hi));
                states.push(SteadyState {
                    amplitude: a,
                    stable: true,
                });
                return Tail::Settles;
            }
            if !g.is_finite() || hi > 1e12 {
                break;
            }
            lo = hi;
            hi *= 2.0;
        }
        Tail::Unbounded
    }

    #[inline]
    fn root_on_piece(&self, i: usize, level: f64, hint: Option<&mut usize>) -> Option<SteadyState> {
        let (ga, gb) = (self.values[i] - level, self.values[i + 1] - level);
        let down = ga > 0.0 && gb <= 0.0;
        let up = ga < 0.0 && gb >= 0.0;
        if !(down || up) {
            return None;
        }
        let amplitude = if gb == 0.0 {
            self.breaks[i + 1]
        } else {
            // The sub-grid is monotone too: find the first node past the crossing.
            let (lo, hi) = (self.sub_start[i], self.sub_start[i + 1]);
            let hs = &self.sub_h[lo..hi];
            let sign_a = ga.signum();
            // First node where g has left the sign it has at the piece's start.
            let before = |h: f64| if sign_a > 0.0 { h > level } else { h < level };
            let past = match hint {
                Some(at) => {
                    let p = gallop(hs, at.saturating_sub(lo), before);
                    *at = lo + p.clamp(1, hs.len() - 1);
                    p
                }
                None => hs.partition_point(|&h| before(h)),
            };
            let j = lo + past.clamp(1, hs.len() - 1);
            let (xa, xb) = (self.sub_x[j - 1], self.sub_x[j]);
            let (ha, hb) = (self.sub_h[j - 1] - level, self.sub_h[j] - level);
            if hb == 0.0 {
                xb
            } else {
                let start = inverse_hermite_fast(
                    xa,
                    xb,
                    ha,
                    self.sub_h[j] - self.sub_h[j - 1],
                    self.sub_inv_step[j],
                    (self.sub_inv_d[j - 1], self.sub_inv_d[j]),
                );
                self.refine(xa, xb, level, sign_a, start)
            }
        };
        Some(SteadyState {
            amplitude,
            stable: down,
        })
    }

    /// Safeguarded Newton (Newton steps kept inside a shrinking bracket, bisection otherwise)
    /// for H1*(A) = level on [a, b], where H1* − level changes sign and has sign `sign_a` at a.
    fn refine(&self, mut a: f64, mut b: f64, level: f64, sign_a: f64, start: f64) -> f64 {
        let mut x = if start > a && start < b {
            start
        } else {
            0.5 * (a + b)
        };
        for _ in 0..100 {
            let (h, dg) = self.model.h1_and_slope(x);
            let g = h - level;
            if g == 0.0 {
                return x;
            }
            if g.signum() == sign_a {
                a = x;
            } else {
                b = x;
            }
            let newton = x - g / dg;
            if dg != 0.0 && newton > a && newton < b {
                // Quadratic convergence: after a step s the error is about |g''/2g'| s²; with
                // s ≤ 1e-7 x and x|g''/g'| of order one to tens (Eq. 12: x/c_i), that is
                // ~1e-13 relative, so one more evaluation would buy nothing.
                if (newton - x).abs() <= 1e-7 * x.abs() {
                    return newton;
                }
                x = newton;
                continue;
            }
            let next = 0.5 * (a + b);
            if b - a <= 4.0 * f64::EPSILON * b.abs() {
                return next;
            }
            x = next;
        }
        x
    }
}

/// Where a sweep's last root was on each monotone piece (see [`SteadySolver::solve_near`]).
#[derive(Debug, Clone)]
pub struct Cursor {
    at: Vec<usize>,
}
