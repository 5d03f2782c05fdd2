//! Eq. 12 evaluated for time stepping: the stages of an RK4 step (and successive steps)
//! ask for H1* at amplitudes a hair apart, so each exponential is taken from the last one
//! computed, exp(−(A0 + δ)/c) = exp(−A0/c)·exp(−δ/c), with exp(−δ/c) from its Taylor series
//! while |δ|/c ≤ 2⁻¹⁰ (truncation below 10⁻¹⁷ relative: the same number as `exp` to
//! rounding). A fresh exponential is taken whenever the amplitude has moved further.

use crate::aero::{AeroDamping, Envelope};
use std::cell::Cell;

/// Most exponential terms the cached path handles; longer envelopes are evaluated directly.
const MAX_TERMS: usize = 3;

/// |δ|/c below which the series replaces `exp`.
const SERIES_LIMIT: f64 = 1.0 / 64.0;

/// The Eq. 12 envelope with the cache described in the module doc: the same H1*(A) as
/// [`Envelope`] (to rounding), several times cheaper in a time integration. It remembers the
/// last amplitude it was asked about, so give each trajectory its own (a clone starts with
/// an empty cache); it is not `Sync`.
#[derive(Debug)]
pub struct CachedEnvelope {
    envelope: Envelope,
    p0: f64,
    n: usize,
    p: [f64; MAX_TERMS],
    inv_c: [f64; MAX_TERMS],
    limit: f64,
    /// (A0, P_i exp(−A0/c_i)).
    cache: Cell<(f64, [f64; MAX_TERMS])>,
}

impl CachedEnvelope {
    /// Wraps `envelope`.
    pub fn new(envelope: Envelope) -> Self {
        let terms = envelope.terms();
        let mut p = [0.0; MAX_TERMS];
        let mut inv_c = [0.0; MAX_TERMS];
        for (i, t) in terms.iter().take(MAX_TERMS).enumerate() {
            p[i] = t.p;
            inv_c[i] = 1.0 / t.c;
        }
        let c_min = terms.iter().map(|t| t.c).fold(f64::INFINITY, f64::min);
        Self {
            p0: envelope.p0(),
            n: if terms.len() <= MAX_TERMS {
                terms.len()
            } else {
                usize::MAX
            },
            p,
            inv_c,
            limit: SERIES_LIMIT * c_min,
            cache: Cell::new((f64::NAN, [0.0; MAX_TERMS])),
            envelope,
        }
    }

    /// The envelope.
    pub fn envelope(&self) -> &Envelope {
        &self.envelope
    }

    #[cold]
    #[inline(never)]
    #[allow(clippy::needless_range_loop)]
    fn refresh(&self, a: f64) -> f64 {
        if self.n == usize::MAX {
            return self.envelope.h1(a);
        }
        let mut e = [0.0; MAX_TERMS];
        let mut h = self.p0;
        for i in 0..self.n {
            e[i] = self.p[i] * (-a * self.inv_c[i]).exp();
            h += e[i];
        }
        self.cache.set((a, e));
        h
    }
}

impl Clone for CachedEnvelope {
    fn clone(&self) -> Self {
        Self::new(self.envelope.clone())
    }
}

impl AeroDamping for CachedEnvelope {
    #[inline(always)]
    #[allow(clippy::needless_range_loop)]
    fn h1(&self, a: f64) -> f64 {
        let (a0, e) = self.cache.get();
        let d = a - a0;
        // NaN (empty cache, or a non-finite amplitude) takes the slow path too.
        if d.is_nan() || d.abs() > self.limit {
            return self.refresh(a);
        }
        let mut h = self.p0;
        // All MAX_TERMS slots (unused ones have P = 0): a fixed loop the compiler unrolls.
        for i in 0..MAX_TERMS {
            let x = -d * self.inv_c[i];
            let q = 1.0 / 24.0 + x * (1.0 / 120.0 + x * (1.0 / 720.0 + x * (1.0 / 5040.0)));
            h += e[i] * (1.0 + x * (1.0 + x * (0.5 + x * (1.0 / 6.0 + x * q))));
        }
        h
    }
    fn dh1(&self, a: f64) -> f64 {
        self.envelope.dh1(a)
    }
    fn h1_and_slope(&self, a: f64) -> (f64, f64) {
        self.envelope.h1_and_slope(a)
    }
    fn domain(&self) -> (f64, f64) {
        self.envelope.domain()
    }
    fn monotone_breaks(&self) -> Vec<f64> {
        self.envelope.monotone_breaks()
    }
    fn data_range(&self) -> Option<(f64, f64)> {
        self.envelope.data_range()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::Term;
    use crate::testing::SplitMix64;

    #[test]
    fn equals_the_envelope_to_rounding_along_any_path() {
        for terms in [1usize, 2, 3, 4] {
            let all = [
                Term { p: 45.0, c: 0.012 },
                Term { p: 9.0, c: 0.05 },
                Term { p: -3.0, c: 0.004 },
                Term { p: 1.0, c: 0.1 },
            ];
            let env = Envelope::new(-0.8, all[..terms].to_vec()).unwrap();
            let fast = CachedEnvelope::new(env.clone());
            let mut rng = SplitMix64(terms as u64);
            let mut a: f64 = 0.01;
            for i in 0..200_000 {
                // Mostly tiny moves (as in a time integration), now and then a jump.
                a = if i % 1000 == 0 {
                    rng.uniform(0.0, 0.3)
                } else {
                    (a + rng.uniform(-2e-5, 2e-5)).abs()
                };
                let (x, y) = (fast.h1(a), env.h1(a));
                let scale = env.p0().abs() + env.terms().iter().map(|t| t.p.abs()).sum::<f64>();
                assert!((x - y).abs() <= 4e-16 * scale, "A = {a}: {x} vs {y}");
            }
        }
    }
}
