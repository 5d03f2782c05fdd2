//! The one vectorised kernel of the crate: e^x over a slice, for the exponentials of Eq. 12
//! at a mode's quadrature nodes, which are most of a bridge's time (nodes × terms × the
//! amplitudes of the span-average refinement). libm's `exp` is one scalar call each; this
//! loop has no branches and no table, so the compiler vectorises it, four lanes with FMA on
//! a processor that has AVX2 (checked once at run time), two lanes on the baseline target.
//!
//! Measured on `vivpeak run bench/case.toml` (bench/README.md): `f64::exp` makes the whole
//! run 20 % slower, and so do the `wide` crate's SIMD exp and this loop on the baseline
//! target alone (two lanes, no FMA); only the AVX2 path keeps the bridge job at 50× its
//! NumPy version, which is why this file exists.

/// Adds the exponential terms of Eq. 12 at the nodes: for every (P, k) of `terms` and every
/// node i, `h[i] += P e^{k a s[i]}` and `d[i] += k P e^{k a s[i]}` (k = −1/c, a s[i] ≥ 0:
/// every exponent is ≤ 0). The exponentials are those of [`exp_nonpositive`].
pub(crate) fn add_exponential_terms(
    a: f64,
    terms: &[(f64, f64)],
    s: &[f64],
    h: &mut [f64],
    d: &mut [f64],
) {
    #[cfg(target_arch = "x86_64")]
    {
        if has_avx2_fma() {
            // SAFETY: the processor has the features `terms_avx2` is compiled for.
            unsafe { terms_avx2(a, terms, s, h, d) };
            return;
        }
    }
    terms_loop::<false>(a, terms, s, h, d);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn terms_avx2(a: f64, terms: &[(f64, f64)], s: &[f64], h: &mut [f64], d: &mut [f64]) {
    terms_loop::<true>(a, terms, s, h, d);
}

#[inline(always)]
fn terms_loop<const FMA: bool>(
    a: f64,
    terms: &[(f64, f64)],
    s: &[f64],
    h: &mut [f64],
    d: &mut [f64],
) {
    // Nodes a block at a time, so that the exponentials stay in the first-level cache
    // between the exp and the sums.
    const BLOCK: usize = 256;
    let mut x = [0.0f64; BLOCK];
    for ((s, h), d) in s
        .chunks(BLOCK)
        .zip(h.chunks_mut(BLOCK))
        .zip(d.chunks_mut(BLOCK))
    {
        let x = &mut x[..s.len()];
        for &(p, k) in terms {
            let f = a * k;
            for (x, &s) in x.iter_mut().zip(s) {
                *x = f * s;
            }
            exp_loop::<FMA>(x);
            let pk = p * k;
            for ((h, d), &x) in h.iter_mut().zip(d.iter_mut()).zip(x.iter()) {
                *h += p * x;
                *d += pk * x;
            }
        }
    }
}

/// Whether the processor has AVX2 and FMA (std caches the answer).
#[cfg(target_arch = "x86_64")]
fn has_avx2_fma() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

/// e^x in place for every x ≤ 0, within 2 ulp of `f64::exp` (x below −708 gives ≈ 0
/// instead of a subnormal). A NaN stays NaN.
#[cfg(test)]
pub(crate) fn exp_nonpositive(xs: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    {
        if has_avx2_fma() {
            // SAFETY: the processor has the features `exp_avx2` is compiled for.
            unsafe { exp_avx2(xs) };
            return;
        }
    }
    exp_loop::<false>(xs);
}

#[cfg(all(test, target_arch = "x86_64"))]
#[target_feature(enable = "avx2,fma")]
unsafe fn exp_avx2(xs: &mut [f64]) {
    exp_loop::<true>(xs);
}

/// The loop, with fused multiply-adds when `FMA` (inlined into each caller, so that it is
/// compiled for the caller's target features).
#[inline(always)]
fn exp_loop<const FMA: bool>(xs: &mut [f64]) {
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
    for v in xs.iter_mut() {
        // (A NaN fails the comparison and goes through as NaN.)
        let x = if *v < -708.0 { -708.0 } else { *v };
        let t = madd::<FMA>(x, LOG2E, SHIFT);
        let n = t - SHIFT;
        let r = madd::<FMA>(-n, LN2_LO, madd::<FMA>(-n, LN2_HI, x));
        let mut p = C[11];
        for &c in C[..11].iter().rev() {
            p = madd::<FMA>(p, r, c);
        }
        let p = madd::<FMA>(madd::<FMA>(p, r, 1.0), r, 1.0);
        // 2^n from the integer in t's low bits (n ≥ −1022 after the clamp).
        let bits = (t.to_bits().wrapping_sub(SHIFT.to_bits()).wrapping_add(1023)) << 52;
        *v = p * f64::from_bits(bits);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_is_within_two_ulp_of_std_over_the_range_used() {
        let mut xs: Vec<f64> = (0..200_001)
            .map(|i| -708.0 * i as f64 / 200_000.0)
            .collect();
        xs.extend([
            0.0,
            -0.0,
            -1e-300,
            -1e-17,
            -0.5 * std::f64::consts::LN_2,
            -745.0,
        ]);
        let mut got = xs.clone();
        exp_nonpositive(&mut got);
        for (x, g) in xs.iter().zip(&got) {
            let want = x.exp();
            if *x < -708.0 {
                assert!(*g >= 0.0 && *g < 1e-307, "{x}: {g}");
                continue;
            }
            let ulps = (g.to_bits() as i64 - want.to_bits() as i64).abs();
            assert!(ulps <= 2, "exp({x}) = {g}, std {want}: {ulps} ulp");
        }
        let mut nan = [f64::NAN];
        exp_nonpositive(&mut nan);
        assert!(nan[0].is_nan());
        // The baseline loop too, where the AVX2 one ran above.
        let mut base = xs.clone();
        exp_loop::<false>(&mut base);
        for (x, g) in xs.iter().zip(&base).filter(|(x, _)| **x >= -708.0) {
            let ulps = (g.to_bits() as i64 - x.exp().to_bits() as i64).abs();
            assert!(ulps <= 2, "exp({x}) = {g}: {ulps} ulp");
        }
    }
}
