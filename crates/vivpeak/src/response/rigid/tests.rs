use super::search::gallop;
use super::*;
use crate::aero::AeroDamping;

/// A model that is NaN somewhere: the solver refuses it (an internal error naming the
/// amplitude), it never reads it as a tail or a peak.
#[test]
fn a_non_finite_model_is_an_internal_error_not_a_tail() {
    #[derive(Debug)]
    struct Broken(f64);
    impl AeroDamping for Broken {
        fn h1(&self, a: f64) -> f64 {
            if a > self.0 {
                f64::NAN
            } else {
                10.0 - 100.0 * a
            }
        }
        fn dh1(&self, _: f64) -> f64 {
            -100.0
        }
        fn domain(&self) -> (f64, f64) {
            (0.0, f64::INFINITY)
        }
        fn monotone_breaks(&self) -> Vec<f64> {
            vec![0.0, 0.05]
        }
    }
    for at in [0.02, 0.07, 1e6] {
        let e = SteadySolver::new(Broken(at)).unwrap_err();
        assert!(e.is_internal(), "{e}");
        assert!(e.to_string().contains("internal error"), "{e}");
    }
}
use crate::aero::{Curve, Envelope, Term, UpperEnvelope, VanDerPol};
use approx::assert_relative_eq;
use proptest::prelude::*;

#[test]
fn one_term_envelope_matches_the_closed_form() {
    let env = Envelope::new(-0.8, vec![Term { p: 55.0, c: 0.0125 }]).unwrap();
    let solver = SteadySolver::new(&env).unwrap();
    for i in 1..200 {
        let h = -0.79 + 54.98 * i as f64 / 200.0;
        let exact = -0.0125 * ((h + 0.8) / 55.0).ln();
        let p = solver.peak(h);
        assert_relative_eq!(p.amplitude, exact, max_relative = 1e-9);
        let s = solver.steady_states(h);
        assert_eq!(s.states.len(), 1);
        assert!(s.states[0].stable && !s.rest_stable);
        assert_relative_eq!(s.states[0].amplitude, exact, max_relative = 1e-9);
    }
}

#[test]
fn no_viv_above_the_value_at_zero_amplitude() {
    let env = Envelope::new(
        -0.8,
        vec![Term { p: 40.0, c: 0.01 }, Term { p: 15.0, c: 0.04 }],
    )
    .unwrap();
    let solver = SteadySolver::new(&env).unwrap();
    let h0 = env.at_zero();
    assert_eq!(solver.peak(h0 * (1.0 + 1e-9)).amplitude, 0.0);
    assert!(solver.steady_states(h0 + 1.0).rest_stable);
    assert!(solver.peak(h0 * (1.0 - 1e-6)).amplitude > 0.0);
}

#[test]
fn an_envelope_that_never_falls_below_the_level_is_unbounded() {
    let env = Envelope::new(2.0, vec![Term { p: 10.0, c: 0.01 }]).unwrap();
    let p = SteadySolver::new(&env).unwrap().peak(1.0);
    assert_eq!(p.tail, Tail::Unbounded);
    assert!(p.settled().is_none());
}

#[test]
fn van_der_pol_matches_its_closed_form() {
    let v = VanDerPol::new(20.0, 2000.0).unwrap();
    let solver = SteadySolver::new(v).unwrap();
    for h in [-5.0, 0.0, 5.0, 19.0] {
        assert_relative_eq!(
            solver.peak(h).amplitude,
            v.rigid_amplitude(h).unwrap(),
            max_relative = 1e-12
        );
    }
    assert_eq!(solver.peak(21.0).amplitude, 0.0);
}

#[test]
fn hysteresis_gives_two_stable_branches_and_a_threshold() {
    // Rises then falls then rises then falls: roots down, up, down.
    let c = Curve::new(
        8.0,
        vec![0.0, 0.01, 0.02, 0.03, 0.04],
        vec![3.0, 0.0, 3.0, 6.0, 0.0],
    )
    .unwrap();
    let s = SteadySolver::new(&c).unwrap().steady_states(1.0);
    let kinds: Vec<bool> = s.states.iter().map(|x| x.stable).collect();
    assert_eq!(kinds, vec![true, false, true]);
    assert!(!s.rest_stable);
    assert_eq!(
        SteadySolver::new(&c).unwrap().peak(1.0).amplitude,
        s.states[2].amplitude
    );
}

#[test]
fn a_curve_still_rising_at_its_last_point_is_above_range() {
    let c = Curve::new(8.0, vec![0.01, 0.02], vec![5.0, 4.0]).unwrap();
    let p = SteadySolver::new(&c).unwrap().peak(1.0);
    assert_eq!(p.tail, Tail::AboveRange { hi: 0.02 });
    assert!(p.extrapolated);
}

#[test]
fn gallop_agrees_with_bisection_from_every_start() {
    let xs: Vec<f64> = (0..37).map(|i| (i as f64 * 0.7).sin() + i as f64).collect();
    for level in [-1.0, 0.3, 5.5, 17.2, 36.9, 100.0] {
        let want = xs.partition_point(|&x| x < level);
        for from in 0..=xs.len() + 2 {
            assert_eq!(
                gallop(&xs, from, |x| x < level),
                want,
                "{level} from {from}"
            );
        }
    }
}

/// Counts evaluations of the wrapped model.
struct Counting<'a>(&'a Envelope, std::cell::Cell<usize>);
impl AeroDamping for Counting<'_> {
    fn h1(&self, a: f64) -> f64 {
        self.1.set(self.1.get() + 1);
        self.0.h1(a)
    }
    fn dh1(&self, a: f64) -> f64 {
        self.1.set(self.1.get() + 1);
        self.0.dh1(a)
    }
    fn h1_and_slope(&self, a: f64) -> (f64, f64) {
        self.1.set(self.1.get() + 1);
        self.0.h1_and_slope(a)
    }
    fn domain(&self) -> (f64, f64) {
        self.0.domain()
    }
    fn monotone_breaks(&self) -> Vec<f64> {
        self.0.monotone_breaks()
    }
    fn sub_grid(&self) -> crate::aero::SubGrid {
        self.0.sub_grid()
    }
}

#[test]
fn a_refined_sub_grid_costs_one_evaluation_per_root() {
    // The Marra 2015 fit (steep first term): over the whole range of its Scruton numbers,
    // the start is close enough that Newton stops after its first evaluation.
    let env = Envelope::new(
        -0.6007375220397368,
        vec![
            Term {
                p: 25063.131432395967,
                c: 0.001398001681499896,
            },
            Term {
                p: 74.74679687993105,
                c: 0.01811759773794742,
            },
        ],
    )
    .unwrap();
    let counting = Counting(&env, std::cell::Cell::new(0));
    let solver = SteadySolver::new(&counting).unwrap();
    let reference = SteadySolver::new(&env).unwrap();
    let mut cursor = solver.cursor();
    let levels = 2000;
    counting.1.set(0);
    for i in 0..levels {
        let level = 0.3 + 50.0 * i as f64 / levels as f64;
        let (s, p) = solver.solve_near(level, &mut cursor);
        assert_eq!(s.states.len(), 1);
        let exact = reference.peak(level).amplitude;
        assert_relative_eq!(p.amplitude, exact, max_relative = 1e-12);
        assert_relative_eq!(env.h1(p.amplitude), level, max_relative = 1e-12);
    }
    assert_eq!(counting.1.get(), levels);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]
    /// The sweep path (cursor, any order of levels) and the peak-only path (bisection on
    /// the pieces' reach) give what a plain solve gives.
    #[test]
    fn every_path_to_the_peak_agrees(seed in 0u64..100_000, n in 1usize..6) {
        let fam = crate::testing::random_family(seed, n);
        let env = UpperEnvelope::new(fam.clone());
        let solvers: Vec<_> = fam.curves().iter().map(|c| SteadySolver::new(c).unwrap()).collect();
        let mut rng = crate::testing::SplitMix64(seed);
        let pts = fam.upper_boundary_points();
        let hmin = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let hmax = pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        let env_solver = SteadySolver::new(&env).unwrap();
        let mut cursors: Vec<_> = solvers.iter().map(|s| s.cursor()).collect();
        let mut env_cursor = env_solver.cursor();
        for _ in 0..40 {
            let level = rng.uniform(hmin - 1.0, hmax + 1.0);
            for (s, c) in solvers.iter().zip(cursors.iter_mut()) {
                let (plain, p) = s.solve(level);
                let (near, q) = s.solve_near(level, c);
                prop_assert_eq!(&plain, &near);
                prop_assert_eq!(p, q);
                prop_assert_eq!(s.peak(level), p);
                prop_assert!(p.amplitude <= s.peak_bound(level),
                    "peak {} above its bound {}", p.amplitude, s.peak_bound(level));
            }
            let (plain, p) = env_solver.solve(level);
            let (near, q) = env_solver.solve_near(level, &mut env_cursor);
            prop_assert_eq!(&plain, &near);
            prop_assert_eq!(p, q);
            prop_assert_eq!(env_solver.peak(level), p);
            prop_assert!(p.amplitude <= env_solver.peak_bound(level));
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    /// Rigid deck: the envelope model on the exact upper boundary equals the DF model's
    /// maximum over Ur (docs/model.md, "The envelope model").
    #[test]
    fn envelope_peak_equals_df_maximum_over_ur(seed in 0u64..100_000, n in 1usize..8, t in 0.0..1.0f64) {
        let fam = crate::testing::random_family(seed, n);
        let env = UpperEnvelope::new(fam.clone());
        let pts = fam.upper_boundary_points();
        let hmin = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let hmax = pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        let level = hmin + t * (hmax - hmin);
        let e = SteadySolver::new(&env).unwrap().peak(level);
        let solvers = family_solvers(&fam).unwrap();
        let df = describing_function(&solvers, level);
        // The pruned maximum is the full one, taken from the first curve that reaches it
        // (several can: e.g. curves above their range at the same top amplitude).
        let pruned = largest_peak(&solvers, level);
        prop_assert_eq!(pruned.map_or(0.0, |b| b.1.amplitude), df.peak.amplitude);
        let first = solvers.iter().position(|s| {
            let a = s.peak(level).amplitude;
            a > 0.0 && a == df.peak.amplitude
        });
        prop_assert_eq!(pruned.map(|b| b.0), first);
        prop_assert_eq!(pruned.map(|b| b.1), first.map(|i| solvers[i].peak(level)));
        prop_assert_eq!(e.tail, df.peak.tail);
        prop_assert!((e.amplitude - df.peak.amplitude).abs() <= 1e-10 * (1.0 + df.peak.amplitude),
            "envelope {} vs DF {}", e.amplitude, df.peak.amplitude);
    }
}

#[test]
fn a_peak_in_the_second_of_two_gaps_is_that_gap_s_start() {
    let gaps = [(0.03, 0.0475), (0.05, 0.0625)];
    let settled = |a: f64| Peak {
        amplitude: a,
        tail: Tail::Settles,
        extrapolated: false,
    };
    // In the second gap: its start, whatever the first says.
    let p = settled(0.0515).beyond_gap(&gaps, |_| true);
    assert_eq!((p.amplitude, p.tail), (0.05, Tail::AboveRange { hi: 0.05 }));
    // Between the gaps, past a start above the level: not known, at least the root.
    let p = settled(0.049).beyond_gap(&gaps, |_| true);
    assert_eq!(
        (p.amplitude, p.tail),
        (0.049, Tail::AboveRange { hi: 0.03 })
    );
    // Past a start below the level, or below every gap: as it is.
    assert_eq!(settled(0.049).beyond_gap(&gaps, |_| false), settled(0.049));
    assert_eq!(settled(0.02).beyond_gap(&gaps, |_| true), settled(0.02));
}
