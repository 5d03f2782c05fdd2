//! The Eq. 12 fast path: the exponentials of Eq. 12 at the reduced rule's nodes, computed
//! once per amplitude for the held and the plain table together.

use super::refine::refine_in_step;
use super::{SpanAverage, SpanDistribution};
use crate::aero::Envelope;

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
        self.held_average(a, lo, h_lo, |n, _| (ev.h[n], ev.d[n]))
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
    pub(super) x: Vec<f64>,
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
            x: vec![0.0; n],
            plain: (0.0, 0.0),
        }
    }

    /// Fills `h`, `d` with H(a s) and H'(a s) at the nodes `from..`, and, when `from` is 0,
    /// `plain` with the plain span average Σ W H(a s), Σ W s H'(a s) (NaN otherwise). Each
    /// node's values do not depend on `from`.
    pub(super) fn at(&mut self, a: f64, from: usize) {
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
    pub(super) unsafe fn at_avx2(&mut self, a: f64, from: usize) {
        self.at_kernel::<true>(a, from);
    }

    #[inline(always)]
    pub(super) fn at_kernel<const FMA: bool>(&mut self, a: f64, from: usize) {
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
    pub(super) fn sum(&self) -> (f64, f64) {
        self.plain
    }
}

/// Whether the processor has AVX2 and FMA (checked once, then cached by std).
#[cfg(target_arch = "x86_64")]
#[inline]
pub(super) fn has_avx2_fma() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

/// e^x in place for every x ≤ 0 (within 2 ulp; x below −708 gives ≈ 0 instead of a
/// subnormal). Written for the compiler to vectorise (no branches, no table), with AVX2 and
/// FMA where the processor has them: the exponentials of Eq. 12 at the nodes were the
/// largest single cost of the bridge tables, and libm's exp is one scalar call each.
/// (The tables call the kernel inside their own vectorised loop; this is its test entry.)
#[cfg(test)]
pub(super) fn exp_in_place(x: &mut [f64]) {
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
pub(super) unsafe fn exp_avx2(x: &mut [f64]) {
    exp_kernel::<true>(x);
}

#[inline(always)]
pub(super) fn exp_kernel<const FMA: bool>(xs: &mut [f64]) {
    #[inline(always)]
    pub(super) fn madd<const FMA: bool>(a: f64, b: f64, c: f64) -> f64 {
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
    pub(super) fn one<const FMA: bool>(v: f64) -> f64 {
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
