//! Eq. 12 evaluated for time stepping: the stages of an RK4 step (and successive steps)
//! ask for H1* at amplitudes a hair apart, so each exponential is taken from the last one
//! computed, exp(−(A0 + δ)/c) = exp(−A0/c)·exp(−δ/c), with exp(−δ/c) from its Taylor series
//! while |δ|/c ≤ 2⁻¹⁰ (truncation below 10⁻¹⁷ relative: the same number as `exp` to
//! rounding). A fresh exponential is taken whenever the amplitude has moved further.

use crate::aero::{AeroDamping, Envelope};
use std::cell::Cell;

/// |δ|/c below which the series replaces `exp`.
const SERIES_LIMIT: f64 = 1.0 / 64.0;

/// The Eq. 12 envelope of exactly `N` exponential terms with the cache described in the
/// module doc: the same H1*(A) as [`Envelope`] (to rounding), cheaper in a time integration
/// of several trajectories at once ([`super::simulate_lanes`]), where the exponentials'
/// throughput rather than their latency limits. It remembers the last amplitude it was asked
/// about, so give each trajectory its own (a clone starts with an empty cache); it is not
/// `Sync`.
#[derive(Debug)]
pub struct CachedEnvelope<const N: usize> {
    envelope: Envelope,
    p0: f64,
    p: [f64; N],
    inv_c: [f64; N],
    limit: f64,
    /// (A0, P_i exp(−A0/c_i)).
    cache: Cell<(f64, [f64; N])>,
}

impl<const N: usize> CachedEnvelope<N> {
    /// Wraps `envelope`; `None` unless it has exactly `N` terms.
    pub fn new(envelope: Envelope) -> Option<Self> {
        let terms = envelope.terms();
        if terms.len() != N || N == 0 {
            return None;
        }
        let p = std::array::from_fn(|i| terms[i].p);
        let inv_c = std::array::from_fn(|i| 1.0 / terms[i].c);
        let c_min = terms.iter().map(|t| t.c).fold(f64::INFINITY, f64::min);
        Some(Self {
            p0: envelope.p0(),
            p,
            inv_c,
            limit: SERIES_LIMIT * c_min,
            cache: Cell::new((f64::NAN, [0.0; N])),
            envelope,
        })
    }

    /// The envelope.
    pub fn envelope(&self) -> &Envelope {
        &self.envelope
    }

    #[cold]
    #[inline(never)]
    fn refresh(&self, a: f64) -> f64 {
        let e: [f64; N] = std::array::from_fn(|i| self.p[i] * (-a * self.inv_c[i]).exp());
        self.cache.set((a, e));
        self.p0 + e.iter().sum::<f64>()
    }
}

impl<const N: usize> Clone for CachedEnvelope<N> {
    fn clone(&self) -> Self {
        Self::new(self.envelope.clone()).expect("same number of terms")
    }
}

impl<const N: usize> AeroDamping for CachedEnvelope<N> {
    #[inline(always)]
    fn h1(&self, a: f64) -> f64 {
        let (a0, e) = self.cache.get();
        let d = a - a0;
        // NaN (empty cache, or a non-finite amplitude) takes the slow path too.
        if d.is_nan() || d.abs() > self.limit {
            return self.refresh(a);
        }
        let mut h = self.p0;
        for (ei, ic) in e.iter().zip(&self.inv_c) {
            // exp(x), |x| ≤ 2⁻⁶, degree 7 by Estrin's scheme (shorter dependency chain).
            let x = -d * ic;
            let x2 = x * x;
            let lo = (1.0 + x) + x2 * (0.5 + x * (1.0 / 6.0));
            let hi = (1.0 / 24.0 + x * (1.0 / 120.0)) + x2 * (1.0 / 720.0 + x * (1.0 / 5040.0));
            h += ei * (lo + (x2 * x2) * hi);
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

    fn check<const N: usize>() {
        let all = [
            Term { p: 45.0, c: 0.012 },
            Term { p: 9.0, c: 0.05 },
            Term { p: -3.0, c: 0.004 },
        ];
        let env = Envelope::new(-0.8, all[..N].to_vec()).unwrap();
        let fast = CachedEnvelope::<N>::new(env.clone()).unwrap();
        assert!(CachedEnvelope::<4>::new(env.clone()).is_none());
        let mut rng = SplitMix64(N as u64);
        let mut a: f64 = 0.01;
        let scale = env.p0().abs() + env.terms().iter().map(|t| t.p.abs()).sum::<f64>();
        for i in 0..200_000 {
            // Mostly small moves (as between RK4 stages), now and then a jump.
            a = if i % 1000 == 0 {
                rng.uniform(0.0, 0.3)
            } else {
                (a + rng.uniform(-6e-5, 6e-5)).abs()
            };
            let (x, y) = (fast.h1(a), env.h1(a));
            assert!((x - y).abs() <= 4e-16 * scale, "A = {a}: {x} vs {y}");
        }
    }

    #[test]
    fn equals_the_envelope_to_rounding_along_any_path() {
        check::<1>();
        check::<2>();
        check::<3>();
    }
}
