use super::least_squares::{eval, linear_solve};
use super::rules::{Rules, MAX_TERM_SPREAD, MIN_SCALE_RATIO};
use super::*;
use crate::aero::{Curve, Family, Term, VanDerPol};
use crate::section::Section;
use approx::assert_relative_eq;

fn pts(e: &Envelope, a: &[f64]) -> Vec<EnvelopePoint> {
    a.iter()
        .map(|&x| EnvelopePoint {
            amplitude: x,
            h1: e.h1(x),
            source: Source::Peak { scruton: 0.0 },
            kind: PointKind::Envelope,
        })
        .collect()
}

#[test]
fn recovers_an_exact_two_term_envelope() {
    let truth = Envelope::new(
        -0.6,
        vec![Term { p: 70.0, c: 0.006 }, Term { p: 14.0, c: 0.03 }],
    )
    .unwrap();
    let a: Vec<f64> = (0..15).map(|i| 0.005 + 0.005 * i as f64).collect();
    let fit = fit_envelope(&pts(&truth, &a), Terms::Fixed(2)).unwrap();
    assert!(fit.rms_h1 < 1e-8, "rms {}", fit.rms_h1);
    let t = fit.envelope.terms();
    assert_relative_eq!(t[0].c, 0.006, max_relative = 1e-5);
    assert_relative_eq!(t[1].c, 0.03, max_relative = 1e-5);
    assert_relative_eq!(fit.envelope.p0(), -0.6, max_relative = 1e-4);
}

#[test]
fn a_large_data_set_is_fitted_as_exactly_through_the_subset_search() {
    // 20 000 points in shuffled order (more than the grid search works on): the same
    // envelope as from 15, with every point in the final polish.
    let truth = Envelope::new(
        -0.6,
        vec![Term { p: 70.0, c: 0.006 }, Term { p: 14.0, c: 0.03 }],
    )
    .unwrap();
    let n = 20_000;
    let a: Vec<f64> = (0..n)
        .map(|i| 0.005 + 0.07 * ((i * 7919) % n) as f64 / n as f64)
        .collect();
    let fit = fit_envelope(&pts(&truth, &a), Terms::Fixed(2)).unwrap();
    assert!(fit.rms_h1 < 1e-8, "rms {}", fit.rms_h1);
    let t = fit.envelope.terms();
    assert_relative_eq!(t[0].c, 0.006, max_relative = 1e-5);
    assert_relative_eq!(t[1].c, 0.03, max_relative = 1e-5);
    assert_relative_eq!(t[0].p, 70.0, max_relative = 1e-4);
    assert_relative_eq!(fit.envelope.p0(), -0.6, max_relative = 1e-4);
}

#[test]
fn auto_prefers_one_term_for_one_term_data_and_two_for_two() {
    let one = Envelope::new(-0.2, vec![Term { p: 30.0, c: 0.015 }]).unwrap();
    let a: Vec<f64> = (0..12).map(|i| 0.005 + 0.006 * i as f64).collect();
    // Deterministic "noise" so that the extra terms of n = 2 cannot fit it away for free.
    let mut p = pts(&one, &a);
    for (i, q) in p.iter_mut().enumerate() {
        q.h1 += 0.01 * if i % 2 == 0 { 1.0 } else { -1.0 };
    }
    let fit = fit_envelope(&p, Terms::Auto).unwrap();
    assert_eq!(fit.envelope.terms().len(), 1, "{:?}", fit.criterion);
    let two = Envelope::new(
        -0.6,
        vec![Term { p: 70.0, c: 0.006 }, Term { p: 14.0, c: 0.03 }],
    )
    .unwrap();
    let mut p = pts(&two, &a);
    for (i, q) in p.iter_mut().enumerate() {
        q.h1 += 0.01 * if i % 2 == 0 { 1.0 } else { -1.0 };
    }
    let fit = fit_envelope(&p, Terms::Auto).unwrap();
    assert_eq!(fit.envelope.terms().len(), 2, "{:?}", fit.criterion);
}

#[test]
fn van_der_pol_fit_recovers_its_polynomial() {
    let v = VanDerPol::new(20.0, 2000.0).unwrap();
    let p: Vec<EnvelopePoint> = [0.01, 0.02, 0.03, 0.04]
        .iter()
        .map(|&x| EnvelopePoint {
            amplitude: x,
            h1: v.h1(x),
            source: Source::Peak { scruton: 0.0 },
            kind: PointKind::Envelope,
        })
        .collect();
    let f = fit_van_der_pol(&p).unwrap();
    assert_relative_eq!(f.model.h0, 20.0, max_relative = 1e-10);
    assert_relative_eq!(f.model.epsilon, 2000.0, max_relative = 1e-10);
}

#[test]
fn steady_amplitudes_become_curves_per_ur() {
    let s = Section::new(0.3, 0.075).unwrap();
    let fam = steady_family(
        &s,
        &[
            (8.0, 10.0, 0.03),
            (8.0, 20.0, 0.02),
            (9.0, 5.0, 0.05),
            (9.0, 30.0, 0.01),
        ],
    )
    .unwrap();
    assert_eq!(fam.curves().len(), 2);
    assert_relative_eq!(fam.curves()[0].values()[0], s.damping_level(20.0));
    assert!(steady_family(&s, &[(8.0, 10.0, 0.03), (8.0, 20.0, 0.03)]).is_err());
}

/// A plateau that then falls (logistic), as H1*(A) identified from real sections often is:
/// concave where it turns, which a sum of decaying exponentials with P_i ≥ 0 (convex)
/// cannot follow.
fn plateau(x: f64) -> f64 {
    12.0 / (1.0 + ((x - 0.04) / 0.012).exp()) - 1.0
}

fn plateau_points(n: usize) -> Vec<EnvelopePoint> {
    (0..n)
        .map(|i| {
            let x = 0.005 + 0.075 * i as f64 / (n - 1) as f64;
            EnvelopePoint {
                amplitude: x,
                h1: plateau(x),
                source: Source::Peak { scruton: 0.0 },
                kind: PointKind::Envelope,
            }
        })
        .collect()
}

#[test]
fn signed_terms_follow_a_plateau_then_fall() {
    let p = plateau_points(30);
    let fit = fit_envelope(&p, Terms::Auto).unwrap();
    let e = &fit.envelope;
    assert!(e.terms().iter().any(|t| t.p < 0.0), "{e:?}");
    // Judged by the amplitudes it predicts at the points' own levels (docs/model.md),
    // over the steep part of the fall (on the plateau and on the flat tail |dH1*/dA| → 0
    // and any error in H1* is an unbounded error in A).
    let worst = p
        .iter()
        .zip(&fit.predicted)
        .filter(|(q, _)| q.amplitude > 0.03 && q.amplitude < 0.06)
        .map(|(q, a)| ((a - q.amplitude) / q.amplitude).abs())
        .fold(0.0f64, f64::max);
    assert!(worst < 0.05, "worst {worst}: {e:?} {:?}", fit.criterion);
    // Non-increasing over the data (to 1e-6 of its spread of 12).
    let mut low = f64::INFINITY;
    for k in 0..=20_000 {
        let x = 0.005 + 0.075 * k as f64 / 20_000.0;
        assert!(e.h1(x) <= low + 2e-5, "rises at {x}: {e:?}");
        low = low.min(e.h1(x));
    }
    // The P_i ≥ 0 fit of the past (one decaying exponential family) missed by far more.
    let mut convex = f64::INFINITY;
    for c in [0.01, 0.02, 0.04, 0.08] {
        let (a, h): (Vec<f64>, Vec<f64>) = p.iter().map(|q| (q.amplitude, q.h1)).unzip();
        let rules = Rules::new(&a, &h, Vec::new());
        if let Some((pp, _)) = linear_solve(&a, &h, &[c], &rules) {
            if pp[1] >= 0.0 {
                let rss: f64 = a
                    .iter()
                    .zip(&h)
                    .map(|(&x, &y)| (eval(&pp, &[c], x) - y).powi(2))
                    .sum();
                convex = convex.min(rss);
            }
        }
    }
    let rss: f64 = p.iter().map(|q| (e.h1(q.amplitude) - q.h1).powi(2)).sum();
    assert!(rss < 0.25 * convex, "signed rss {rss} vs convex {convex}");
}

#[test]
fn the_rules_keep_signed_fits_sensible() {
    // Data with a hump Eq. 12 cannot follow: unconstrained least squares pairs two nearly
    // equal scales with huge opposite P's.
    let a: Vec<f64> = (0..20).map(|i| 0.004 + 0.0018 * i as f64).collect();
    let p: Vec<EnvelopePoint> = a
        .iter()
        .map(|&x| EnvelopePoint {
            amplitude: x,
            h1: 30.0 * (-x / 0.02).exp() + 4.0 * (-((x - 0.02) / 0.006).powi(2)).exp(),
            source: Source::Peak { scruton: 0.0 },
            kind: PointKind::Envelope,
        })
        .collect();
    let hs: Vec<f64> = p.iter().map(|q| q.h1).collect();
    let spread = hs.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - hs.iter().copied().fold(f64::INFINITY, f64::min);
    for terms in [Terms::Fixed(2), Terms::Fixed(3), Terms::Auto] {
        let fit = fit_envelope(&p, terms).unwrap();
        let t = fit.envelope.terms();
        for q in t {
            assert!(
                q.p.abs() * (-a[0] / q.c).exp() <= MAX_TERM_SPREAD * spread * (1.0 + 1e-12),
                "{:?}",
                fit.envelope
            );
        }
        for w in t.windows(2) {
            assert!(w[1].c / w[0].c >= MIN_SCALE_RATIO * (1.0 - 1e-9), "{t:?}");
        }
        // No unbounded growth at a level the data reach.
        assert!(fit.envelope.p0() < hs.iter().copied().fold(f64::INFINITY, f64::min) + 1e-9);
    }
}

#[test]
fn a_one_sided_fit_is_nowhere_below_the_boundary_or_the_points() {
    // Three crossing curves; their upper boundary is what the DF model can reach.
    let curve = |ur: f64, shift: f64, scale: f64| {
        let a: Vec<f64> = (0..15).map(|i| 0.006 + 0.005 * i as f64).collect();
        let h = a.iter().map(|&x| scale * plateau(x - shift)).collect();
        Curve::new(ur, a, h).unwrap()
    };
    let fam = Family::new(vec![
        curve(8.0, -0.01, 0.8),
        curve(8.5, 0.0, 1.0),
        curve(9.0, 0.012, 0.7),
    ])
    .unwrap();
    let pts = boundary_points(&fam, false);
    let upper = UpperEnvelope::new(fam);
    let ls = fit_envelope(&pts, Terms::Fixed(2)).unwrap();
    let one = fit_envelope_with(&pts, Terms::Fixed(2), Fit::OneSided, Some(&upper)).unwrap();
    assert_eq!(one.fit, Fit::OneSided);
    let (lo, hi) = one.amplitude_range;
    let mut ls_below = false;
    for k in 0..=20_000 {
        let x = lo + (hi - lo) * k as f64 / 20_000.0;
        let b = upper.h1(x);
        if b.is_finite() {
            assert!(
                one.envelope.h1(x) >= b - 1e-9 * b.abs().max(1.0),
                "below at {x}"
            );
            ls_below |= ls.envelope.h1(x) < b - 1e-6;
        }
    }
    assert!(one.undershoot.is_none(), "{:?}", one.undershoot);
    // The least-squares fit does pass below (else this test would show nothing).
    assert!(ls_below);
    // Closest to the data among such curves: not far above the least-squares one.
    assert!(
        one.rms_h1 < 3.0 * ls.rms_h1 + 0.05,
        "{} vs {}",
        one.rms_h1,
        ls.rms_h1
    );
}

#[test]
fn uncertainty_flags_a_fit_the_data_cannot_determine() {
    let one = Envelope::new(-0.2, vec![Term { p: 30.0, c: 0.015 }]).unwrap();
    let a: Vec<f64> = (0..12).map(|i| 0.005 + 0.006 * i as f64).collect();
    let mut p = pts(&one, &a);
    for (i, q) in p.iter_mut().enumerate() {
        q.h1 += 0.01 * if i % 3 == 0 { 1.0 } else { -0.5 };
    }
    let fit = fit_envelope(&p, Terms::Fixed(1)).unwrap();
    let u = &fit.uncertainty;
    assert!(!u.ill_determined, "{u:?}");
    let (sp, sc) = u.terms[0];
    assert!(
        sp.unwrap() < 0.05 * 30.0 && sc.unwrap() < 0.05 * 0.015,
        "{u:?}"
    );
    // Three terms on one-term data: the extra parameters trade against each other.
    let fit3 = fit_envelope(&p, Terms::Fixed(3)).unwrap();
    if fit3.envelope.terms().len() > 1 {
        assert!(fit3.uncertainty.ill_determined, "{:?}", fit3.uncertainty);
    }
}

#[test]
fn too_few_points_are_refused() {
    let e = Envelope::new(0.0, vec![Term { p: 1.0, c: 0.01 }]).unwrap();
    assert!(fit_envelope(&pts(&e, &[0.01, 0.02, 0.03, 0.04]), Terms::Fixed(2)).is_err());
    assert!(fit_envelope(&pts(&e, &[0.01, 0.02, 0.03, 0.04]), Terms::Fixed(4)).is_err());
    assert!(fit_envelope(&pts(&e, &[0.01]), Terms::Fixed(1)).is_err());
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
    /// For fixed scales, the constrained solve keeps every rule (checked directly by
    /// `Rules::keeps`, on its own grid), and no P's that keep them fit better: none of 2 000
    /// random P's near the answer that keep the rules has a smaller residual.
    #[test]
    fn the_constrained_p_keep_every_rule_and_none_that_keep_them_fit_better(
        seed in 0u64..100_000, n in 1usize..=3,
    ) {
        let mut rng = crate::rng::SplitMix64(seed);
        let a: Vec<f64> = (0..14).map(|i| 0.004 + 0.005 * i as f64).collect();
        // A plateau-then-fall with noise: the rules bind on such data.
        let h: Vec<f64> = a.iter().map(|&x| plateau(x) + rng.uniform(-0.3, 0.3)).collect();
        let mut c: Vec<f64> = (0..n).map(|k| 0.003 * 2.5f64.powi(k as i32) * rng.uniform(0.8, 1.2)).collect();
        c.sort_by(f64::total_cmp);
        let rules = Rules::new(&a, &h, Vec::new());
        let Some((p, rss)) = linear_solve(&a, &h, &c, &rules) else { return Ok(()) };
        proptest::prop_assert!(rules.keeps(&p, &c, true), "{p:?} on {c:?}");
        let res = |q: &[f64]| a.iter().zip(&h).map(|(&x, &y)| (eval(q, &c, x) - y).powi(2)).sum::<f64>();
        proptest::prop_assert!((res(&p) - rss).abs() <= 1e-8 * (1.0 + rss));
        for _ in 0..2000 {
            let q: Vec<f64> = p.iter().map(|v| v * (1.0 + rng.uniform(-0.05, 0.05)) + rng.uniform(-0.05, 0.05)).collect();
            // (keeps allows a climb of 1e-6 of the spread; the solve allows none.)
            let strict = (0..=2000).all(|k| {
                let x = a[0] + (a[13] - a[0]) * k as f64 / 2000.0;
                let d: f64 = c.iter().zip(&q[1..]).map(|(ci, qi)| qi / ci * (-x / ci).exp()).sum();
                d >= 0.0
            });
            if strict && rules.keeps(&q, &c, true) {
                proptest::prop_assert!(res(&q) >= rss * (1.0 - 1e-9), "{q:?} fits better ({}) than {p:?} ({rss})", res(&q));
            }
        }
    }
}
