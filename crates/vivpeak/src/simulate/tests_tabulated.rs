//! The tabulated Eq. 12 and the single-trajectory kernel, against the exact envelope and
//! the generic RK4 driver.

use super::*;
use crate::aero::{Envelope, Term};
use approx::assert_relative_eq;

const RHO: f64 = 1.2;
const DEPTH: f64 = 0.1;
const OMEGA: f64 = 10.0;
/// ρD²/m = 0.005: a light section, so that a record settles in tens of periods.
const MASS: f64 = RHO * DEPTH * DEPTH / 0.005;

fn air() -> Air {
    Air::new(RHO).unwrap()
}

fn structure_at_level(level: f64) -> Structure {
    Structure::new(MASS, OMEGA, level * RHO * DEPTH * DEPTH / (2.0 * MASS)).unwrap()
}

/// Envelopes of one to three terms, one with a negative term (a hump).
fn envelopes() -> Vec<Envelope> {
    let t = |p, c| Term { p, c };
    vec![
        Envelope::new(-0.8, vec![t(45.0, 0.012), t(9.0, 0.05)]).unwrap(),
        Envelope::new(-1.0, vec![t(40.0, 0.01), t(10.0, 0.04)]).unwrap(),
        Envelope::new(-0.5, vec![t(60.0, 0.02)]).unwrap(),
        Envelope::new(0.3, vec![t(30.0, 0.015), t(-12.0, 0.004), t(5.0, 0.08)]).unwrap(),
    ]
}

fn marra() -> Envelope {
    envelopes().remove(0)
}

#[test]
fn the_table_equals_the_envelope_on_a_dense_grid() {
    for env in envelopes() {
        let tab = TabulatedEnvelope::new(env.clone()).unwrap();
        assert!(tab.is_accurate(), "{:e}", tab.max_error());
        let scale = env.p0().abs() + env.terms().iter().map(|t| t.p.abs()).sum::<f64>();
        let slope_scale = env.terms().iter().map(|t| (t.p / t.c).abs()).sum::<f64>();
        // Uniform in A up to far beyond the table, and logarithmic down to far below it.
        let uniform = (0..=400_000).map(|i| 6.0 * i as f64 / 400_000.0);
        let log = (0..=20_000).map(|i| 10f64.powf(-14.0 + 14.0 * i as f64 / 20_000.0));
        let (mut worst, mut worst_slope) = (0.0f64, 0.0f64);
        for a in uniform.chain(log) {
            let e = (tab.h1(a) - env.h1(a)).abs() / scale;
            worst = worst.max(e);
            let (h, d) = tab.h1_and_slope(a);
            assert_eq!(h, tab.h1(a));
            worst_slope = worst_slope.max((d - env.dh1(a)).abs() / slope_scale);
        }
        assert!(worst <= 1e-9, "max relative error {worst:e}");
        // The table's own estimate (three points per interval) is the dense grid's worst.
        assert!(
            worst <= 1.5 * tab.max_error() + 1e-15,
            "{worst:e} vs {:e}",
            tab.max_error()
        );
        assert!(worst_slope <= 1e-7, "slope error {worst_slope:e}");
        let (lo, hi) = tab.table_range();
        let c = env.terms().iter().map(|t| t.c);
        let (c_min, c_max) = (c.clone().fold(1.0, f64::min), c.fold(0.0, f64::max));
        assert!(lo <= 1e-9 * c_min && hi >= 60.0 * c_max, "{lo} {hi}");
    }
}

#[test]
fn an_envelope_without_terms_is_not_tabulated() {
    assert!(TabulatedEnvelope::new(Envelope::new(1.0, vec![]).unwrap()).is_none());
}

fn run_tab(sys: &Sectional<TabulatedEnvelope, impl Excitation>, a0: f64, s: &Settings) -> Summary {
    simulate_tabulated(sys, a0 * DEPTH, 0.0, s, 1, |_, _, _, _| {}).unwrap()
}

/// The kernel's hand-written stages are RK4: the same record as the generic driver on the
/// same model, to rounding (so every difference from the exact record is the table's).
#[test]
fn the_kernel_follows_the_generic_rk4_driver() {
    let st = structure_at_level(10.0);
    let tab = TabulatedEnvelope::new(marra()).unwrap();
    let settings = Settings::per_period(OMEGA, 64.0, 120.0);
    let mut f = Forcing::new(RHO, 3.0, DEPTH, MASS);
    f.lift = Some(Lift {
        coefficient: 0.02,
        omega: 0.97 * OMEGA,
        phase: 0.3,
    });
    let quiet = Sectional::new(tab.clone(), &st, &air(), DEPTH).unwrap();
    let stiff = quiet.clone().with_stiffness(0.7).unwrap();
    let forced = quiet.clone().with_excitation(f);
    fn compare<E: Excitation>(sys: &Sectional<TabulatedEnvelope, E>, settings: &Settings) {
        for a0 in [0.002, 0.3] {
            let g = simulate(sys, a0 * DEPTH, 0.0, settings, |_, _, _, _| {}).unwrap();
            let k = run_tab(sys, a0, settings);
            assert_eq!(g.steps, k.steps);
            assert_relative_eq!(g.steady_amplitude, k.steady_amplitude, max_relative = 1e-11);
            assert_relative_eq!(g.max_amplitude, k.max_amplitude, max_relative = 1e-12);
            assert_relative_eq!(g.final_amplitude, k.final_amplitude, max_relative = 1e-10);
            assert!((g.drift - k.drift).abs() < 1e-9);
            assert!((g.y - k.y).abs() < 1e-10 * DEPTH, "{} {}", g.y, k.y);
            assert!((g.v - k.v).abs() < 1e-10 * DEPTH * OMEGA);
        }
    }
    compare(&quiet, &settings);
    compare(&stiff, &settings);
    compare(&forced, &settings);
}

/// Growing from a small amplitude and decaying from a large one, at several levels: the
/// tabulated record's steady amplitude is the exact envelope's within 1e-6, and harmonic
/// balance's within 0.5 %.
#[test]
fn the_tabulated_record_has_the_exact_records_steady_amplitude() {
    let env = envelopes().remove(1);
    let tab = TabulatedEnvelope::new(env.clone()).unwrap();
    let settings = Settings::per_period(OMEGA, 64.0, 200.0);
    let solver = crate::response::SteadySolver::new(&env).unwrap();
    for level in [6.0, 15.0, 30.0] {
        let st = structure_at_level(level);
        let exact = Sectional::new(&env, &st, &air(), DEPTH).unwrap();
        let fast = Sectional::new(tab.clone(), &st, &air(), DEPTH).unwrap();
        for a0 in [1e-3, 0.2] {
            let e = simulate(&exact, a0 * DEPTH, 0.0, &settings, |_, _, _, _| {}).unwrap();
            let k = run_tab(&fast, a0, &settings);
            let rel = (k.steady_amplitude - e.steady_amplitude).abs() / e.steady_amplitude;
            assert!(rel < 1e-6, "level {level}, A0 = {a0}: {rel:e}");
            let alg = reached_amplitude(&solver, level, a0).unwrap();
            assert!((k.steady_amplitude - alg).abs() < 5e-3 * alg);
        }
    }
}

#[test]
fn the_observer_sees_the_steps_asked_for() {
    let st = structure_at_level(10.0);
    let sys = Sectional::new(TabulatedEnvelope::new(marra()).unwrap(), &st, &air(), DEPTH).unwrap();
    let settings = Settings::per_period(OMEGA, 64.0, 10.0);
    let mut all = Vec::new();
    simulate(&sys, 0.01 * DEPTH, 0.0, &settings, |i, t, y, v| {
        all.push((i, t, y, v))
    })
    .unwrap();
    let mut some = Vec::new();
    let s = simulate_tabulated(&sys, 0.01 * DEPTH, 0.0, &settings, 7, |i, t, y, v| {
        some.push((i, t, y, v))
    })
    .unwrap();
    let expected: Vec<_> = all.iter().filter(|r| r.0 % 7 == 0).collect();
    assert_eq!(some.len(), expected.len());
    assert_eq!(s.steps, all.len() as u64 - 1);
    for (a, b) in some.iter().zip(expected) {
        assert_eq!((a.0, a.1), (b.0, b.1));
        assert!((a.2 - b.2).abs() < 1e-12 * DEPTH && (a.3 - b.3).abs() < 1e-12 * DEPTH * OMEGA);
    }
}

#[test]
fn rest_below_the_table_and_growth_through_its_bottom() {
    let env = envelopes().remove(1);
    let st = structure_at_level(10.0);
    let fast = Sectional::new(
        TabulatedEnvelope::new(env.clone()).unwrap(),
        &st,
        &air(),
        DEPTH,
    )
    .unwrap();
    let exact = Sectional::new(&env, &st, &air(), DEPTH).unwrap();
    let settings = Settings::per_period(OMEGA, 64.0, 300.0);
    let still = run_tab(&fast, 0.0, &settings);
    assert_eq!((still.steady_amplitude, still.y, still.v), (0.0, 0.0, 0.0));
    // From A = 1e-14, below the table (1e-9 c_min), up to the limit cycle.
    let k = run_tab(&fast, 1e-14, &settings);
    let e = simulate(&exact, 1e-14 * DEPTH, 0.0, &settings, |_, _, _, _| {}).unwrap();
    assert!(k.steady_amplitude > 0.01);
    assert_relative_eq!(k.steady_amplitude, e.steady_amplitude, max_relative = 1e-6);
}

#[test]
fn divergence_and_nonsense_are_reported() {
    // P0 above the level: negative net damping at every amplitude, unbounded growth.
    let env = Envelope::new(20.0, vec![Term { p: 5.0, c: 0.01 }]).unwrap();
    let st = structure_at_level(1.0);
    let sys = Sectional::new(TabulatedEnvelope::new(env).unwrap(), &st, &air(), DEPTH).unwrap();
    let settings = Settings::per_period(OMEGA, 64.0, 400.0);
    let r = simulate_tabulated(&sys, 0.01 * DEPTH, 0.0, &settings, 1, |_, _, _, _| {});
    assert!(matches!(r, Err(SimulationError::Diverged { .. })), "{r:?}");
    let mut bad = settings;
    bad.dt = 0.0;
    let run =
        |s: &Settings, every, y0: f64| simulate_tabulated(&sys, y0, 0.0, s, every, |_, _, _, _| {});
    assert!(matches!(
        run(&bad, 1, 0.001),
        Err(SimulationError::Invalid(_))
    ));
    assert!(matches!(
        run(&settings, 0, 0.001),
        Err(SimulationError::Invalid(_))
    ));
    assert!(matches!(
        run(&settings, 1, f64::NAN),
        Err(SimulationError::Invalid(_))
    ));
}
