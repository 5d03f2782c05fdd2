//! Synthetic, reproducible H1*(A, K) families for tests and benchmarks (compiled for the
//! crate's own tests, and for others with the `testing` feature). Not measured data:
//! their curves are shaped like those of a B/D = 4 rectangle (high H1* at small amplitude,
//! falling with A; curves of different Ur crossing) so that the solvers meet realistic cases.

use crate::aero::{Curve, Family};
pub use crate::rng::SplitMix64;

/// The Marra et al. (2015) peak amplitudes of a B/D = 4 rectangle, (Sc, A = y/D), as in
/// `examples/marra2015/peaks.csv` (a digitisation of their figure, ±2 % reading error).
pub const MARRA_2015_PEAKS: [(f64, f64); 9] = [
    (1.9, 0.06545),
    (3.3, 0.06079),
    (6.0, 0.05083),
    (8.7, 0.04642),
    (13.0, 0.03862),
    (21.7, 0.02950),
    (38.7, 0.01975),
    (54.4, 0.01415),
    (78.1, 0.01100),
];

/// A random family of `n` curves on the common amplitude range [0.002, 0.08], each on its own
/// grid, with random but physically shaped values: H1* = w (P1 e^{−A/c1} + P2 e^{−A/c2} + P0),
/// plus a little noise that may make a curve non-monotone.
pub fn random_family(seed: u64, n: usize) -> Family {
    let mut rng = SplitMix64(seed);
    let curves = (0..n)
        .map(|k| {
            let ur = 7.0 + 0.25 * k as f64 + rng.uniform(0.0, 0.2);
            let m = 3 + (rng.next_u64() % 12) as usize;
            let mut a: Vec<f64> = (0..m).map(|_| rng.uniform(0.002, 0.08)).collect();
            a.push(0.002);
            a.push(0.08);
            a.sort_by(f64::total_cmp);
            a.dedup_by(|x, y| (*x - *y).abs() < 1e-6);
            let (p1, c1, p2, c2, p0) = (
                rng.uniform(5.0, 60.0),
                rng.uniform(0.004, 0.03),
                rng.uniform(0.0, 20.0),
                rng.uniform(0.02, 0.1),
                rng.uniform(-3.0, 0.5),
            );
            let w = rng.uniform(0.3, 1.0);
            let noise = rng.uniform(0.0, 2.0);
            let h: Vec<f64> = a
                .iter()
                .map(|&x| {
                    w * (p1 * (-x / c1).exp() + p2 * (-x / c2).exp() + p0)
                        + noise * rng.uniform(-1.0, 1.0)
                })
                .collect();
            Curve::new(ur, a, h).expect("synthetic curve is valid")
        })
        .collect();
    Family::new(curves).expect("synthetic family is valid")
}

/// A smooth lock-in family of `n` curves over Ur ∈ [7, 11] on a common grid of `points`
/// amplitudes in [0.002, 0.09]: the curve nearest Ur ≈ 9.5 dominates at small A and curves at
/// lower Ur at large A, as in the paper's Fig. 6.
pub fn lock_in_family(n: usize, points: usize) -> Family {
    let curves = (0..n)
        .map(|k| {
            let s = if n > 1 {
                k as f64 / (n - 1) as f64
            } else {
                0.5
            };
            let ur = 7.0 + 4.0 * s;
            let w = (-((ur - 9.2) / 1.2).powi(2)).exp();
            let c1 = 0.008 + 0.012 * (1.0 - s);
            let a: Vec<f64> = (0..points)
                .map(|i| 0.002 + 0.088 * i as f64 / (points - 1) as f64)
                .collect();
            let h: Vec<f64> = a
                .iter()
                .map(|&x| w * (60.0 * (-x / c1).exp() + 12.0 * (-x / 0.035).exp()) - 0.6)
                .collect();
            Curve::new(ur, a, h).expect("synthetic curve is valid")
        })
        .collect();
    Family::new(curves).expect("synthetic family is valid")
}
