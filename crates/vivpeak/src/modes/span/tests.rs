//! Tests of the span averages against slow, obviously correct quadratures.

use super::cubic::*;
use super::*;
use crate::aero::{Envelope, Term, VanDerPol};
use crate::modes::ModeShape;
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
    // Over the same points (`phi2_integral` is the spline's for a coarse shape).
    num / shape.integral(|p| p * p)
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
            .map(|&x| (k as f64 * PI * x / 1000.0).sin() * (1.0 + noise * rng.uniform(-1.0, 1.0)))
            .collect();
        let shape = ModeShape::new(x, phi).unwrap();
        let dist = SpanDistribution::new(&shape);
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
        let dist = SpanDistribution::new(&shape);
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
        let dist = SpanDistribution::new(&shape);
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
        let dist = SpanDistribution::new(&shape);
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
fn bucketed_counts_match_the_plain_search() {
    // The fast path of the node counts against the plain binary search over all nodes,
    // at random and at awkward (knot, a) pairs: exactly the same index.
    for seed in 0..4u64 {
        let shape = random_shape(seed, 300 + 211 * seed as usize);
        let dist = SpanDistribution::new(&shape);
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
    let dist = SpanDistribution::new(&shape);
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
    let dist = SpanDistribution::new(&shape);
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
    let dist = SpanDistribution::new(&shape);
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
