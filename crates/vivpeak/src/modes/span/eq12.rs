//! The Eq. 12 fast path: the exponentials of Eq. 12 at the reduced rule's nodes, computed
//! once per amplitude for the held and the plain table together.

use super::refine::refine_in_step;
use super::{SpanAverage, SpanDistribution};
use crate::aero::Envelope;

impl<'m> SpanAverage<&'m Envelope> {
    /// The span averages of Eq. 12 over a mode, held below `lo` (as
    /// [`SpanAverage::held_below`]) and as it is (as [`SpanAverage::new`]), built in step:
    /// at every point either table needs, the exponentials of Eq. 12 at the reduced rule's
    /// nodes are computed once and serve both tables.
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

    /// [`SpanAverage::new`] of Eq. 12, its exponentials at the nodes computed in one pass
    /// per amplitude.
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
    pub(super) fn first_free_node(&self, a: f64) -> usize {
        match self.hold {
            None => 0,
            Some(_) if a <= 0.0 => self.nodes.len(),
            Some((lo, _)) => self.nodes.partition_point(|p| p.0 < lo / a),
        }
    }

    /// `nodes_average` of the held table, with the model's values at the nodes taken from
    /// `ev` (evaluated at the same a, from at most [`Self::first_free_node`] on).
    pub(super) fn nodes_average_with(&self, a: f64, ev: &EnvelopeNodes) -> (f64, f64) {
        let Some((lo, h_lo)) = self.hold else {
            return ev.sum();
        };
        if a <= 0.0 {
            return (h_lo, 0.0);
        }
        // Eq. 12 at the points of the bin that straddles the kink (hundreds, where |φ|
        // clusters near the antinode) in one vectorised pass, not point by point.
        self.held_average(
            a,
            lo,
            h_lo,
            |n, _| (ev.h[n], ev.d[n]),
            |s, w| ev.at_points(a, s, w),
        )
    }
}

/// Eq. 12 and its slope at a·s for every node s of the reduced rule, at one a.
pub(super) struct EnvelopeNodes {
    pub(super) p0: f64,
    /// (P_i, −1/c_i) of each term.
    pub(super) terms: Vec<(f64, f64)>,
    pub(super) s: Vec<f64>,
    pub(super) w: Vec<f64>,
    /// W s of each node.
    pub(super) ws: Vec<f64>,
    pub(super) h: Vec<f64>,
    pub(super) d: Vec<f64>,
    pub(super) plain: (f64, f64),
}

impl EnvelopeNodes {
    pub(super) fn new(env: &Envelope, nodes: &[(f64, f64)]) -> Self {
        let n = nodes.len();
        Self {
            p0: env.p0(),
            terms: env.terms().iter().map(|t| (t.p, -1.0 / t.c)).collect(),
            s: nodes.iter().map(|p| p.0).collect(),
            w: nodes.iter().map(|p| p.1).collect(),
            ws: nodes.iter().map(|p| p.0 * p.1).collect(),
            h: vec![0.0; n],
            d: vec![0.0; n],
            plain: (0.0, 0.0),
        }
    }

    /// Fills `h`, `d` with H(a s) and H'(a s) at the nodes `from..`, and, when `from` is 0,
    /// `plain` with the plain span average Σ W H(a s), Σ W s H'(a s) (NaN otherwise). Each
    /// node's values do not depend on `from`.
    pub(super) fn at(&mut self, a: f64, from: usize) {
        let n = self.s.len();
        let from = from.min(n);
        {
            let (s, h, d) = (&self.s[from..n], &mut self.h[from..n], &mut self.d[from..n]);
            h.fill(self.p0);
            d.fill(0.0);
            crate::simd::add_exponential_terms(a, &self.terms, s, h, d);
        }
        if from > 0 {
            self.plain = (f64::NAN, f64::NAN);
            return;
        }
        let (w, ws, h, d) = (&self.w[..n], &self.ws[..n], &self.h[..n], &self.d[..n]);
        // Four partial sums, so that the sums vectorise.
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

    /// Σ W H(a s) and Σ W s H'(a s) over the points (s, W) given (not the nodes), at a.
    pub(super) fn at_points(&self, a: f64, s: &[f64], w: &[f64]) -> (f64, f64) {
        // A block at a time on the stack.
        const BLOCK: usize = 64;
        let (mut sh, mut sd) = (0.0, 0.0);
        for (s, w) in s.chunks(BLOCK).zip(w.chunks(BLOCK)) {
            let n = s.len();
            let (mut hb, mut db) = ([self.p0; BLOCK], [0.0; BLOCK]);
            crate::simd::add_exponential_terms(a, &self.terms, s, &mut hb[..n], &mut db[..n]);
            for i in 0..n {
                sh += w[i] * hb[i];
                sd += w[i] * s[i] * db[i];
            }
        }
        (sh, sd)
    }

    /// Σ W H(a s) and Σ W s H'(a s) over every node (the plain span average) at the a of
    /// the last [`Self::at`].
    pub(super) fn sum(&self) -> (f64, f64) {
        self.plain
    }
}
