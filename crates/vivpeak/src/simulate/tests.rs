//! Checks of the simulator against closed forms, conservation laws, harmonic balance
//! ([`SteadySolver`], closed forms of model.md) and the adaptive integrator.

use super::*;
use crate::aero::{Curve, Envelope, Term};
use crate::testing::lock_in_family;
use approx::assert_relative_eq;
use std::f64::consts::{PI, TAU};

/// H1* constant: a linear oscillator with a known exact solution.
#[derive(Debug, Clone, Copy)]
struct Constant(f64);

impl AeroDamping for Constant {
    fn h1(&self, _a: f64) -> f64 {
        self.0
    }
    fn dh1(&self, _a: f64) -> f64 {
        0.0
    }
    fn domain(&self) -> (f64, f64) {
        (0.0, f64::INFINITY)
    }
    fn monotone_breaks(&self) -> Vec<f64> {
        vec![0.0]
    }
}

/// The span average H̄(a) = ∫H(a sin πx) sin²πx dx / ∫sin²πx dx of a sine mode on [0, 1],
/// by the midpoint rule (independent of the library's own quadrature; the integrand's
/// periodic extension is C², so the rule converges as n⁻⁴). For models decreasing in A,
/// H̄ decreases too.
struct SineMode<M> {
    model: M,
    n: usize,
}

impl<M: AeroDamping> AeroDamping for SineMode<M> {
    fn h1(&self, a: f64) -> f64 {
        let n = self.n as f64;
        (0..self.n)
            .map(|k| {
                let s = (PI * (k as f64 + 0.5) / n).sin();
                self.model.h1(a * s) * s * s
            })
            .sum::<f64>()
            * 2.0
            / n
    }
    fn dh1(&self, a: f64) -> f64 {
        let n = self.n as f64;
        (0..self.n)
            .map(|k| {
                let s = (PI * (k as f64 + 0.5) / n).sin();
                self.model.dh1(a * s) * s * s * s
            })
            .sum::<f64>()
            * 2.0
            / n
    }
    fn domain(&self) -> (f64, f64) {
        // a|φ| ≤ a: the mode needs the model from 0 up to a.
        let (lo, hi) = self.model.domain();
        assert_eq!(lo, 0.0, "a mode needs H1* down to A = 0");
        (0.0, hi)
    }
    fn monotone_breaks(&self) -> Vec<f64> {
        let (_, hi) = self.model.domain();
        if hi.is_finite() {
            vec![0.0, hi]
        } else {
            vec![0.0]
        }
    }
}

const RHO: f64 = 1.25;
const DEPTH: f64 = 0.1;
const OMEGA: f64 = TAU;
/// ρD²/m = 0.005: a light section, so that a record settles in tens of periods.
const MASS: f64 = RHO * DEPTH * DEPTH / 0.005;

fn air() -> Air {
    Air::new(RHO).unwrap()
}

fn structure_at_level(level: f64) -> Structure {
    // level = 2mξ0/(ρD²) ⇒ ξ0 = level·ρD²/(2m).
    Structure::new(MASS, OMEGA, level * RHO * DEPTH * DEPTH / (2.0 * MASS)).unwrap()
}

fn envelope() -> Envelope {
    Envelope::new(
        -1.0,
        vec![Term { p: 40.0, c: 0.01 }, Term { p: 10.0, c: 0.04 }],
    )
    .unwrap()
}

/// The Ur ≈ 9 curve of the synthetic lock-in family (data on [0.002, 0.09]).
fn family_curve() -> Curve {
    let fam = lock_in_family(5, 30);
    fam.curves()[3].clone()
}

/// A curve of the same shape with data from A = 0, for a mode (whose nodes see A → 0).
fn curve_from_zero() -> Curve {
    let a: Vec<f64> = (0..=45).map(|i| 0.002 * i as f64).collect();
    let h = a
        .iter()
        .map(|&x| 50.0 * (-x / 0.012).exp() + 10.0 * (-x / 0.035).exp() - 0.6)
        .collect();
    Curve::new(9.0, a, h).unwrap()
}

/// Runs from amplitude `a0` (y = a0·D, ẏ = 0) and checks the steady amplitude against
/// `expected` within `tol`; returns the summary.
fn settles_at<S: Oscillator>(
    system: &S,
    a0: f64,
    duration: f64,
    expected: f64,
    tol: f64,
) -> Summary {
    let settings = Settings::per_period(OMEGA, 64.0, duration);
    let s = simulate(system, a0 * DEPTH, 0.0, &settings, |_, _, _, _| {}).unwrap();
    let err = (s.steady_amplitude - expected).abs() / expected;
    assert!(
        err < tol,
        "from A0 = {a0}: steady {} vs algebraic {expected}: error {err:.2e} (drift {:.1e})",
        s.steady_amplitude,
        s.drift
    );
    assert!(s.drift.abs() < 1e-3, "not settled: drift {}", s.drift);
    s
}

/// The amplitude harmonic balance predicts from `a0`, asserting it is not trivial.
fn algebraic<M: AeroDamping>(model: M, level: f64, a0: f64) -> f64 {
    let solver = SteadySolver::new(model).unwrap();
    let a = reached_amplitude(&solver, level, a0).expect("a steady state is reached");
    assert!(
        a > 0.0 && (a - a0).abs() > 0.2 * a0.min(a),
        "trivial case {a0} → {a}"
    );
    a
}

#[test]
fn rk4_shows_fourth_order_on_a_damped_oscillator() {
    // Constant H1* below the level: ÿ + 2ζω0ẏ + ω0²y = 0 with ζ = ξ0 − (ρD²/m)H1*/2.
    let st = structure_at_level(10.0);
    let h = 4.0;
    let sys = Sectional::new(Constant(h), &st, &air(), DEPTH).unwrap();
    let zeta = st.damping - 0.005 * h / 2.0;
    let wd = OMEGA * (1.0 - zeta * zeta).sqrt();
    let (y0, t_end) = (0.01, 10.0);
    let decay = y0 * (-zeta * OMEGA * t_end).exp();
    let (c, sn) = ((wd * t_end).cos(), (wd * t_end).sin());
    let exact_y = decay * (c + zeta * OMEGA / wd * sn);
    let exact_v = -decay * OMEGA * OMEGA / wd * sn;
    // The error of the whole state (y, ẏ/ω0), so that no phase of the end point hides it.
    let errors: Vec<f64> = [16.0, 32.0, 64.0, 128.0]
        .iter()
        .map(|&n| {
            let s = simulate(
                &sys,
                y0,
                0.0,
                &Settings::per_period(OMEGA, n, t_end),
                |_, _, _, _| {},
            )
            .unwrap();
            (s.y - exact_y).hypot((s.v - exact_v) / OMEGA)
        })
        .collect();
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (order - 4.0).abs() < 0.15,
            "observed order {order}: {errors:?}"
        );
    }
}

#[test]
fn zero_net_damping_conserves_energy_to_the_schemes_accuracy() {
    // H1* = 2mξ0/(ρD²) exactly: ÿ + ω0²y = 0, E = ẏ² + ω0²y² constant.
    let level = 10.0;
    let st = structure_at_level(level);
    let sys = Sectional::new(Constant(level), &st, &air(), DEPTH).unwrap();
    let y0 = 0.003;
    let e0 = OMEGA * OMEGA * y0 * y0;
    let periods = 1000.0;
    // RK4 multiplies E by |R(iωh)|² = 1 − (ωh)⁶/72 + (ωh)⁸/576 per step.
    let n = 32.0;
    let s = simulate(
        &sys,
        y0,
        0.0,
        &Settings::per_period(OMEGA, n, periods),
        |_, _, _, _| {},
    )
    .unwrap();
    let e = s.v * s.v + OMEGA * OMEGA * s.y * s.y;
    let wh = TAU / n;
    let per_step = 1.0 - wh.powi(6) / 72.0 + wh.powi(8) / 576.0;
    let predicted = per_step.powf(s.steps as f64);
    assert_relative_eq!(e / e0, predicted, max_relative = 1e-9);
    // Dormand–Prince: energy to its tolerance (global error grows at most linearly in time).
    let tol = Tolerance {
        relative: 1e-10,
        absolute: 1e-14,
    };
    let d = dormand_prince(&sys, y0, 0.0, periods, tol, 10_000_000, |_, _, _| {}).unwrap();
    let e = d.v * d.v + OMEGA * OMEGA * d.y * d.y;
    // Each accepted step keeps its local error (relative to the state) below the tolerance,
    // and the energy is quadratic in the state: the drift stays within 2 × steps × tolerance.
    let drift = (e / e0 - 1.0).abs();
    assert!(drift < 2.0 * d.accepted as f64 * tol.relative, "{drift}");
    assert!(drift < 1e-6, "{drift}");
    // And the phase: y(t) = y0 cos ω0t, at t = 1000 periods.
    assert!((d.y - y0).abs() < 1e-5 * y0, "{}", d.y / y0 - 1.0);
}

#[test]
fn envelope_sectional_grows_and_decays_to_harmonic_balance() {
    let level = 10.0;
    let sys = Sectional::new(envelope(), &structure_at_level(level), &air(), DEPTH).unwrap();
    for a0 in [0.001, 0.08] {
        let expected = algebraic(envelope(), level, a0);
        settles_at(&sys, a0, 150.0, expected, 1e-5);
    }
}

#[test]
fn family_curve_sectional_grows_and_decays_to_harmonic_balance() {
    let c = family_curve();
    // A level the curve crosses inside its data.
    let level = c.h1(0.03);
    let sys = Sectional::new(c.clone(), &structure_at_level(level), &air(), DEPTH).unwrap();
    for a0 in [0.003, 0.085] {
        let expected = algebraic(&c, level, a0);
        settles_at(&sys, a0, 200.0, expected, 1e-5);
    }
}

#[test]
fn van_der_pol_true_force_grows_and_decays_to_the_closed_form() {
    let vdp = VanDerPol::new(30.0, 1000.0).unwrap();
    let level = 10.0;
    let expected = vdp.rigid_amplitude(level).unwrap();
    let sys = VanDerPolDeck::new(vdp, &structure_at_level(level), &air(), DEPTH).unwrap();
    for a0 in [0.002, 0.12] {
        settles_at(&sys, a0, 150.0, expected, 5e-4);
    }
    // The cubic force itself, not its describing function: at the limit cycle the net
    // damping coefficient changes sign within each cycle.
    assert!(sys.accel(0.0, 0.0, 1.0) > 0.0 || sys.accel(0.0, 0.1 * DEPTH, 1.0) < 0.0);
}

#[test]
fn envelope_single_mode_grows_and_decays_to_harmonic_balance() {
    let level = 8.0;
    let hbar = SineMode {
        model: envelope(),
        n: 32,
    };
    let sys = Sectional::new(hbar, &structure_at_level(level), &air(), DEPTH).unwrap();
    for a0 in [0.001, 0.1] {
        let expected = algebraic(
            SineMode {
                model: envelope(),
                n: 32,
            },
            level,
            a0,
        );
        let s = settles_at(&sys, a0, 150.0, expected, 1e-5);
        // The flexible deck's peak is above the rigid one at the same Sc (λ > 1).
        let rigid = SteadySolver::new(envelope()).unwrap().peak(level).amplitude;
        assert!(s.steady_amplitude > rigid);
    }
}

#[test]
fn family_curve_single_mode_grows_and_decays_to_harmonic_balance() {
    let c = curve_from_zero();
    let hbar = |n| SineMode {
        model: c.clone(),
        n,
    };
    let level = hbar(32).h1(0.04);
    let sys = Sectional::new(hbar(32), &structure_at_level(level), &air(), DEPTH).unwrap();
    for a0 in [0.002, 0.085] {
        let expected = algebraic(hbar(32), level, a0);
        settles_at(&sys, a0, 120.0, expected, 1e-5);
    }
}

#[test]
fn van_der_pol_single_mode_matches_lambda_sqrt_four_thirds() {
    // model.md: λ_vdP = √(∫φ²/∫φ⁴) = √(4/3) for a sine, independent of ξ0.
    let vdp = VanDerPol::new(30.0, 1000.0).unwrap();
    let level = 12.0;
    let expected = vdp.rigid_amplitude(level).unwrap() * (4.0f64 / 3.0).sqrt();
    let st = structure_at_level(level);
    let true_force = VanDerPolDeck::new(vdp, &st, &air(), DEPTH)
        .unwrap()
        .with_mode_shape_factor(0.75)
        .unwrap();
    // The describing function averaged over the span, integrated as Eq. 10b.
    let span_average = Sectional::new(SineMode { model: vdp, n: 32 }, &st, &air(), DEPTH).unwrap();
    for a0 in [0.002, 0.12] {
        settles_at(&true_force, a0, 150.0, expected, 5e-4);
        settles_at(&span_average, a0, 150.0, expected, 1e-5);
    }
}

#[test]
fn rk4_agrees_with_dormand_prince() {
    let level = 10.0;
    let sys = Sectional::new(envelope(), &structure_at_level(level), &air(), DEPTH).unwrap();
    let (y0, t_end) = (0.001 * DEPTH, 60.0);
    let s = simulate(
        &sys,
        y0,
        0.0,
        &Settings::per_period(OMEGA, 128.0, t_end),
        |_, _, _, _| {},
    )
    .unwrap();
    let tol = Tolerance {
        relative: 1e-11,
        absolute: 1e-15,
    };
    let d = dormand_prince(&sys, y0, 0.0, t_end, tol, 10_000_000, |_, _, _| {}).unwrap();
    let scale = sys.amplitude(d.y, d.v) * DEPTH;
    assert!((s.y - d.y).abs() < 1e-4 * scale, "{} vs {}", s.y, d.y);
    assert!((s.v - d.v).abs() < 1e-4 * scale * OMEGA);
    assert_relative_eq!(s.steady_amplitude, d.steady_amplitude, max_relative = 1e-4);
    let expected = algebraic(envelope(), level, 0.001);
    assert_relative_eq!(d.steady_amplitude, expected, max_relative = 1e-3);
}

#[test]
fn outside_the_data_the_run_stops_or_holds_and_says_so() {
    let c = family_curve(); // data on [0.002, 0.09]
    let level = c.h1(0.03);
    let sys = Sectional::new(c.clone(), &structure_at_level(level), &air(), DEPTH).unwrap();
    let mut settings = Settings::per_period(OMEGA, 64.0, 200.0);
    // Starting below the data.
    let err = simulate(&sys, 0.001 * DEPTH, 0.0, &settings, |_, _, _, _| {}).unwrap_err();
    assert!(
        matches!(err, SimulationError::LeftRange { time, .. } if time == 0.0),
        "{err:?}"
    );
    assert!(err.to_string().contains("left the model's range"));
    // Holding H1* at its end value: it grows out of the hole and settles where it should.
    settings.outside = Outside::Hold;
    let s = simulate(&sys, 0.001 * DEPTH, 0.0, &settings, |_, _, _, _| {}).unwrap();
    let x = s.outside.expect("the excursion is reported");
    assert_eq!(x.first_time, 0.0);
    assert!(x.time_outside > 0.0 && x.time_outside < 20.0);
    assert_relative_eq!(
        s.steady_amplitude,
        algebraic(&c, level, 0.003),
        max_relative = 1e-3
    );
    // Decaying to rest through the bottom of the data: stopped there, not silently held.
    let high = Sectional::new(
        c.clone(),
        &structure_at_level(c.h1(0.002) + 1.0),
        &air(),
        DEPTH,
    )
    .unwrap();
    settings.outside = Outside::Stop;
    let err = simulate(&high, 0.05 * DEPTH, 0.0, &settings, |_, _, _, _| {}).unwrap_err();
    match err {
        SimulationError::LeftRange {
            time, amplitude, ..
        } => {
            assert!(time > 0.0 && amplitude < 0.002)
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn unbounded_growth_is_reported_not_returned() {
    // Below the envelope's floor P0 the net damping is negative at every amplitude.
    let e = Envelope::new(5.0, vec![Term { p: 40.0, c: 0.01 }]).unwrap();
    let sys = Sectional::new(e, &structure_at_level(1.0), &air(), DEPTH).unwrap();
    let err = simulate(
        &sys,
        0.01 * DEPTH,
        0.0,
        &Settings::per_period(OMEGA, 32.0, 2000.0),
        |_, _, _, _| {},
    )
    .unwrap_err();
    assert!(matches!(err, SimulationError::Diverged { .. }), "{err:?}");
    let bad = Settings {
        dt: 0.0,
        duration: 1.0,
        outside: Outside::Stop,
    };
    assert!(simulate(&sys, 0.0, 0.0, &bad, |_, _, _, _| {}).is_err());
}

#[test]
fn harmonic_forcing_gives_the_linear_frequency_response() {
    // Constant H1*: a linear oscillator; forcing (ρU²D/m)C_L sin ωs t has the steady
    // response amplitude F/√((ω0² − ωs²)² + (2ζω0ωs)²).
    let st = structure_at_level(10.0);
    let h = 0.0;
    let u = 5.0;
    let ws = 0.9 * OMEGA;
    let mut f = Forcing::new(RHO, u, DEPTH, MASS);
    f.lift = Some(Lift {
        coefficient: 0.002,
        omega: ws,
        phase: 0.3,
    });
    let scale = f.scale;
    let sys = Sectional::new(Constant(h), &st, &air(), DEPTH)
        .unwrap()
        .with_excitation(f);
    let zeta = st.damping;
    let amp = scale * 0.002
        / ((OMEGA * OMEGA - ws * ws).powi(2) + (2.0 * zeta * OMEGA * ws).powi(2)).sqrt();
    // Transient decays as e^{-ζω0 t}, ζω0 = 0.157/s; measure the peak of y over the last 10 s.
    let t_end = 200.0;
    let mut peak: f64 = 0.0;
    simulate(
        &sys,
        0.0,
        0.0,
        &Settings::per_period(OMEGA, 128.0, t_end),
        |_, t, y, _| {
            if t > t_end - 10.0 {
                peak = peak.max(y.abs());
            }
        },
    )
    .unwrap();
    assert_relative_eq!(peak, amp, max_relative = 1e-3);
}

#[test]
fn aerodynamic_stiffness_shifts_the_frequency() {
    let level = 10.0;
    let st = structure_at_level(level);
    let h4 = 20.0;
    let sys = Sectional::new(Constant(level), &st, &air(), DEPTH)
        .unwrap()
        .with_stiffness(h4)
        .unwrap();
    let w = OMEGA * (1.0 - 0.005 * h4).sqrt();
    let (y0, t_end) = (0.001, 20.0);
    let s = simulate(
        &sys,
        y0,
        0.0,
        &Settings::per_period(OMEGA, 128.0, t_end),
        |_, _, _, _| {},
    )
    .unwrap();
    assert!((s.y - y0 * (w * t_end).cos()).abs() < 1e-6 * y0);
    assert!(Sectional::new(Constant(level), &st, &air(), DEPTH)
        .unwrap()
        .with_stiffness(1.0 / 0.005)
        .is_err());
}

#[test]
fn records_are_reproducible_from_their_seed() {
    let level = 10.0;
    let st = structure_at_level(level);
    let make = |seed| {
        let mut f = Forcing::new(RHO, 5.0, DEPTH, MASS);
        f.lift = Some(Lift {
            coefficient: 0.01,
            omega: 1.05 * OMEGA,
            phase: 0.0,
        });
        f.buffeting = Some(Buffeting::generate(0.02, 0.2, 0.01, 30.0, seed).unwrap());
        let sys = Sectional::new(envelope(), &st, &air(), DEPTH)
            .unwrap()
            .with_excitation(f);
        record(
            &sys,
            0.001 * DEPTH,
            0.0,
            &Settings::per_period(OMEGA, 64.0, 30.0),
            4,
            1e-5,
            seed,
        )
        .unwrap()
    };
    let (s1, r1) = make(1);
    let (s2, r2) = make(1);
    let (_, r3) = make(2);
    assert_eq!(s1, s2);
    assert_eq!(r1, r2);
    assert_ne!(r1, r3);
    assert_eq!(r1.len() as u64, s1.steps / 4 + 1);
    assert_eq!(r1[0].t, 0.0);
    // The noise is on the displacement: its first sample differs from y0 by about 1e-5 m.
    assert!((r1[0].y - 0.001 * DEPTH).abs() < 6e-5);
    assert!(record(
        &make_plain(),
        0.0,
        0.0,
        &Settings::per_period(OMEGA, 8.0, 1.0),
        0,
        0.0,
        1
    )
    .is_err());
}

fn make_plain() -> Sectional<Envelope> {
    Sectional::new(envelope(), &structure_at_level(10.0), &air(), DEPTH).unwrap()
}

#[test]
fn reached_amplitude_follows_the_flow_of_the_amplitude() {
    // A non-monotone H1*: rises then falls; at a level between H1*(0) and the top there is an
    // unstable threshold below the stable state.
    let e = Envelope::new(
        0.0,
        vec![Term { p: 40.0, c: 0.02 }, Term { p: -30.0, c: 0.005 }],
    )
    .unwrap();
    let level = 15.0;
    let solver = SteadySolver::new(&e).unwrap();
    let st = solver.steady_states(level);
    assert_eq!(st.states.len(), 2);
    let (thr, top) = (st.states[0].amplitude, st.states[1].amplitude);
    assert_eq!(reached_amplitude(&solver, level, 0.5 * thr), Some(0.0));
    assert_eq!(reached_amplitude(&solver, level, 1.1 * thr), Some(top));
    assert_eq!(reached_amplitude(&solver, level, 2.0 * top), Some(top));
    // And the simulation agrees on both sides of the threshold.
    let sys = Sectional::new(&e, &structure_at_level(level), &air(), DEPTH).unwrap();
    let below = simulate(
        &sys,
        0.9 * thr * DEPTH,
        0.0,
        &Settings::per_period(OMEGA, 32.0, 200.0),
        |_, _, _, _| {},
    )
    .unwrap();
    assert!(below.steady_amplitude < 1e-3 * thr);
    settles_at(&sys, 1.1 * thr, 200.0, top, 1e-3);
}

mod property {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

        /// One-term envelopes: the record lands on the closed form A = −c ln[(h − P0)/P1]
        /// (model.md), from below and from above.
        #[test]
        fn one_term_records_land_on_the_closed_form(
            p0 in -2.0..0.0f64, p1 in 20.0..60.0f64, c in 0.005..0.05f64,
            ratio in 0.05..0.5f64, from_above in proptest::bool::ANY,
        ) {
            let level = p0 + ratio * p1;
            // A damping level must be positive (the structure's damping ratio is level-based):
            // the ranges above can give p0 + ratio·p1 ≤ 0, which is no record to simulate.
            prop_assume!(level > 0.05);
            let exact = -c * ratio.ln();
            let env = Envelope::new(p0, vec![Term { p: p1, c }]).unwrap();
            // ρD²/m = 0.05: settles within a few tens of periods.
            let st = Structure::new(RHO * DEPTH * DEPTH / 0.05, OMEGA, level * 0.05 / 2.0).unwrap();
            let sys = Sectional::new(&env, &st, &air(), DEPTH).unwrap();
            let a0 = if from_above { 3.0 * exact } else { 0.02 * exact };
            let s = simulate(&sys, a0 * DEPTH, 0.0, &Settings::per_period(OMEGA, 64.0, 150.0), |_, _, _, _| {}).unwrap();
            prop_assert!((s.steady_amplitude / exact - 1.0).abs() < 5e-3,
                "{} vs {exact}", s.steady_amplitude);
        }
    }
}

#[test]
fn nonsense_set_ups_are_refused() {
    let st = structure_at_level(10.0);
    let bad_depth = Sectional::new(envelope(), &st, &air(), 0.0);
    assert!(matches!(bad_depth, Err(SimulationError::Invalid(_))));
    let sys = Sectional::new(envelope(), &st, &air(), DEPTH).unwrap();
    assert!(sys.clone().with_stiffness(f64::NAN).is_err());
    let vdp =
        VanDerPolDeck::new(VanDerPol::new(30.0, 1000.0).unwrap(), &st, &air(), DEPTH).unwrap();
    assert!(vdp.clone().with_mode_shape_factor(1.5).is_err());
    assert!(vdp.with_mode_shape_factor(0.0).is_err());
    let settings = Settings::per_period(OMEGA, 64.0, 1.0);
    assert!(simulate(&sys, f64::NAN, 0.0, &settings, |_, _, _, _| {}).is_err());
    let long = Settings::per_period(OMEGA, 64.0, 1e12);
    assert!(simulate(&sys, 0.0, 0.0, &long, |_, _, _, _| {}).is_err());
    assert!(Buffeting::generate(0.1, 1.0, 1e-9, 1e3, 0).is_err());
    let tol = Tolerance {
        relative: 0.0,
        absolute: 1e-12,
    };
    assert!(dormand_prince(&sys, 0.001, 0.0, 1.0, tol, 1000, |_, _, _| {}).is_err());
}

#[test]
fn the_study_runs_a_section_and_a_mode_and_observes_the_record() {
    use crate::modes::ModeShape;
    use crate::section::Section;
    use study::{Mode, Model, Problem, Shedding, StudyError};
    // A sine mode: van der Pol's antinode amplitude is √(4/3) times the section's (∫φ⁴/∫φ²
    // = 3/4 scales its cubic term), each on its own algebra.
    let x: Vec<f64> = (0..=200).map(|i| f64::from(i) / 200.0).collect();
    let phi = x.iter().map(|x| (PI * x).sin()).collect();
    let shape = ModeShape::new(x, phi).unwrap();
    let vdp = VanDerPol::new(30.0, 1000.0).unwrap();
    let section = Section::new(0.3, DEPTH).unwrap();
    let settings = Settings::per_period(OMEGA, 64.0, 100.0);
    let mut p = Problem::new(
        Model::VanDerPol(vdp),
        structure_at_level(10.0),
        air(),
        section,
        0.01,
        settings,
    );
    assert_relative_eq!(p.damping_level(), 10.0, max_relative = 1e-12);
    let mut samples = 0u64;
    let rigid = study::run_observed(&p, 10, |_, _, _| samples += 1).unwrap();
    assert_eq!(samples, rigid.summary.steps / 10 + 1);
    assert!(rigid.settled && rigid.check.is_none());
    let closed = 2.0 * ((1.0 - 10.0 / 30.0) / 1000.0f64).sqrt();
    assert_relative_eq!(
        rigid.algebraic_amplitude.unwrap(),
        closed,
        max_relative = 1e-9
    );
    assert!(rigid.relative_difference.unwrap().abs() < 1e-3);
    p.mode = Some(Mode {
        shape,
        hold_below_data: true,
    });
    p.check = true;
    let mode = study::run(&p).unwrap();
    assert!(mode.relative_difference.unwrap().abs() < 1e-3);
    assert!(mode.check.unwrap().relative_difference.abs() < 1e-4);
    let ratio = mode.summary.steady_amplitude / rigid.summary.steady_amplitude;
    assert_relative_eq!(ratio, (4.0f64 / 3.0).sqrt(), max_relative = 5e-3);
    // The forcing of Eq. 5 needs a wind speed.
    p.extras.lift = Some(Shedding {
        coefficient: 0.01,
        phase: 0.0,
    });
    assert!(matches!(
        study::run(&p),
        Err(StudyError::Simulation(SimulationError::Invalid(_)))
    ));
}
