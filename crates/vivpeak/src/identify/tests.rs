//! Identification against records integrated from a known H1* (Eq. 8, [`super::synthetic`]).

use super::signal::SignalProcessor;
use super::synthetic::{add_white_noise, Eq8};
use super::transient::interp;
use super::*;
use crate::aero::AeroDamping;
use crate::aero::{Envelope, Term};
use crate::response::SteadySolver;
use std::f64::consts::PI;

/// Marra-like set-up (B/D = 4 rectangle, m ≈ 7.3 kg/m, ω0 ≈ 49.5 rad/s).
pub(crate) const SETUP: Setup = Setup {
    mass: 7.3,
    omega: 49.5,
    density: 1.22,
    depth: 0.075,
};

/// The known H1*(A): an Eq. 12 curve shaped like the B/D = 4 rectangle's.
pub(crate) fn truth() -> Envelope {
    Envelope::new(
        -4.0,
        vec![Term { p: 30.0, c: 0.015 }, Term { p: 10.0, c: 0.05 }],
    )
    .unwrap()
}

pub(crate) fn eq8(xi0: f64) -> Eq8 {
    Eq8 {
        mass: SETUP.mass,
        omega: SETUP.omega,
        damping: xi0,
        density: SETUP.density,
        depth: SETUP.depth,
    }
}

fn record(xi0: f64, a0: f64, duration: f64, fs: f64) -> Record {
    let e = truth();
    let (t, y) = eq8(xi0).simulate(|a| e.h1(a), None, a0, duration, fs);
    Record::new(&t, &y).unwrap()
}

/// Largest relative error of `c` against the truth over the middle 80 % of its range.
fn middle_error(c: &H1Curve) -> f64 {
    let e = truth();
    let (lo, hi) = (c.amplitudes[0], c.amplitudes[c.amplitudes.len() - 1]);
    let (a0, a1) = (lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo));
    c.amplitudes
        .iter()
        .zip(&c.h1)
        .filter(|(a, _)| **a >= a0 && **a <= a1)
        .map(|(&a, &h)| ((h - e.h1(a)) / e.h1(a)).abs())
        .fold(0.0, f64::max)
}

fn opts(bootstrap: usize) -> Options {
    Options {
        bootstrap,
        ..Options::default()
    }
}

fn noisy(xi0: f64, a0: f64, duration: f64, fs: f64, seed: u64) -> Record {
    let e = truth();
    let (t, mut y) = eq8(xi0).simulate(|a| e.h1(a), None, a0, duration, fs);
    add_white_noise(&mut y, 0.01 * steady(xi0) * SETUP.depth, seed);
    Record::new(&t, &y).unwrap()
}

/// The true steady amplitude at ξ0 (Eq. 11 on the true curve).
fn steady(xi0: f64) -> f64 {
    SteadySolver::new(truth())
        .unwrap()
        .peak(SETUP.h1_per_damping() * xi0)
        .amplitude
}

fn run(r: &Record, xi0: f64, o: &Options) -> H1Curve {
    identify(
        &mut SignalProcessor::new(),
        r,
        &SETUP,
        &StillAir::Constant(xi0),
        o,
    )
    .unwrap()
}

/// (covered, counted) amplitudes of the band.
fn coverage(c: &H1Curve) -> (usize, usize) {
    let e = truth();
    let (lo, hi) = c.band().unwrap();
    let mut n = (0, 0);
    for k in 0..c.amplitudes.len() {
        if lo[k].is_finite() {
            n.1 += 1;
            let t = e.h1(c.amplitudes[k]);
            if lo[k] <= t && t <= hi[k] {
                n.0 += 1;
            }
        }
    }
    n
}

/// Largest relative error of the peak amplitudes predicted from `c` (as a PCHIP curve)
/// against those of the true curve, at damping levels whose true peak lies in the middle
/// 80 % of the curve's range.
fn peak_error(c: &H1Curve) -> f64 {
    let e = truth();
    let curve = c.curve(8.14).unwrap();
    let solver = SteadySolver::new(&curve).unwrap();
    let (lo, hi) = (c.amplitudes[0], c.amplitudes[c.amplitudes.len() - 1]);
    let mut worst: f64 = 0.0;
    for k in 1..10 {
        let a = lo + (hi - lo) * (0.1 + 0.08 * k as f64);
        let level = e.h1(a);
        let got = solver.peak(level).amplitude;
        worst = worst.max((got - a).abs() / a);
    }
    worst
}

#[test]
fn clean_decay_and_grow_records_give_h1_within_2_percent_and_peaks_within_3() {
    for (xi0, a0) in [(0.005, 0.045), (0.003, 0.002)] {
        let c = run(&record(xi0, a0, 30.0, 500.0), xi0, &opts(0));
        let err = middle_error(&c);
        assert!(err < 0.02, "ξ0 {xi0}: H1* error {err}");
        let pe = peak_error(&c);
        assert!(pe < 0.03, "ξ0 {xi0}: peak error {pe}");
        // it reached the true steady amplitude, and says so
        let s = c.steady_amplitudes[0];
        assert!((s / steady(xi0) - 1.0).abs() < 0.01, "{s}");
    }
}

#[test]
fn noisy_records_give_h1_within_8_percent_and_bands_that_cover_the_truth() {
    const SEEDS: u64 = 4;
    let (mut covered, mut counted) = (0, 0);
    for (i, (xi0, a0)) in [(0.005, 0.045), (0.003, 0.002)].into_iter().enumerate() {
        for seed in 0..SEEDS {
            let r = noisy(xi0, a0, 30.0, 500.0, 11 + 7 * seed + i as u64);
            let c = run(&r, xi0, &opts(100));
            let err = middle_error(&c);
            assert!(err < 0.08, "ξ0 {xi0} seed {seed}: H1* error {err}");
            let pe = peak_error(&c);
            assert!(pe < 0.03, "ξ0 {xi0} seed {seed}: peak error {pe}");
            let (a, b) = coverage(&c);
            covered += a;
            counted += b;
        }
    }
    let frac = covered as f64 / counted as f64;
    eprintln!("coverage {frac}");
    assert!(
        frac >= 0.85,
        "the 90 % band covers the truth at {frac} of the amplitudes"
    );
}

#[test]
fn decay_and_grow_records_of_one_ur_agree_where_they_overlap() {
    // Decay at ξ0 = 0.005 covers A ≈ 0.020–0.036, grow at ξ0 = 0.003 covers 0.004–0.028.
    for noise in [false, true] {
        let (d, g) = if noise {
            (
                noisy(0.005, 0.045, 30.0, 500.0, 3),
                noisy(0.003, 0.002, 30.0, 500.0, 4),
            )
        } else {
            (
                record(0.005, 0.045, 30.0, 500.0),
                record(0.003, 0.002, 30.0, 500.0),
            )
        };
        let o = opts(if noise { 60 } else { 0 });
        let cd = run(&d, 0.005, &o);
        let cg = run(&g, 0.003, &o);
        assert_eq!(cd.methods, ["decay"]);
        assert_eq!(cg.methods, ["grow"]);
        let lo = cd.amplitudes[0].max(cg.amplitudes[0]);
        let hi = cd.amplitudes[cd.amplitudes.len() - 1].min(cg.amplitudes[cg.amplitudes.len() - 1]);
        assert!(hi > lo + 0.005, "overlap {lo}..{hi}");
        let tol = if noise { 0.03 } else { 0.01 };
        for k in 0..=20 {
            let a = lo + (hi - lo) * k as f64 / 20.0;
            let (x, y) = (
                interp(&cd.amplitudes, &cd.h1, a),
                interp(&cg.amplitudes, &cg.h1, a),
            );
            assert!(
                ((x - y) / y).abs() < tol,
                "noise {noise}: A {a}: decay {x} grow {y}"
            );
        }
        let m = merge(&[cd, cg]);
        assert_eq!(m.source(), "decay+grow");
        let err = middle_error(&m);
        assert!(err < if noise { 0.08 } else { 0.02 }, "merged error {err}");
        assert_eq!(m.replicates.len(), o.bootstrap);
    }
}

#[test]
fn sampling_from_100_hz_to_5_khz() {
    for fs in [100.0, 5000.0] {
        let c = run(&record(0.005, 0.045, 30.0, fs), 0.005, &opts(0));
        let err = middle_error(&c);
        assert!(err < 0.02, "fs {fs}: {err}");
    }
    // 3.2 samples per cycle of f0 = 7.88 Hz are too few for the band-pass and is refused.
    let r = record(0.005, 0.045, 30.0, 25.0);
    let e = damping_curve(&mut SignalProcessor::new(), &r, &SETUP, &opts(0)).unwrap_err();
    assert!(matches!(e, IdentifyError::Undersampled { .. }), "{e}");
}

#[test]
fn a_slow_drift_is_removed() {
    let e = truth();
    let (t, mut y) = eq8(0.005).simulate(|a| e.h1(a), None, 0.045, 30.0, 500.0);
    let a = steady(0.005) * SETUP.depth;
    for (ti, yi) in t.iter().zip(y.iter_mut()) {
        // a trend and a slow wander of the mean, both larger than the oscillation
        *yi += 2.0 * a * ti / 30.0 + 1.5 * a * (2.0 * PI * 0.05 * ti).sin() + 0.003;
    }
    let c = run(&Record::new(&t, &y).unwrap(), 0.005, &opts(0));
    let err = middle_error(&c);
    assert!(err < 0.02, "{err}");
}

#[test]
fn a_second_mode_is_filtered_out_or_refused_when_it_beats() {
    let e = truth();
    let (t, y) = eq8(0.005).simulate(|a| e.h1(a), None, 0.045, 30.0, 500.0);
    let f0 = SETUP.omega / (2.0 * PI);
    let a = steady(0.005) * SETUP.depth;
    let with_mode = |ratio: f64| {
        let y2: Vec<f64> = t
            .iter()
            .zip(&y)
            .map(|(&ti, &yi)| {
                yi + 0.5 * a * (-0.05 * ti).exp() * (2.0 * PI * ratio * f0 * ti).sin()
            })
            .collect();
        Record::new(&t, &y2).unwrap()
    };
    // A torsion-like mode at 2.2 f0 is far outside the band: no effect.
    let c = run(&with_mode(2.2), 0.005, &opts(0));
    assert!(middle_error(&c) < 0.02, "{}", middle_error(&c));
    // A mode at 1.15 f0 falls in the default band and makes the amplitude beat: refused.
    let err = damping_curve(
        &mut SignalProcessor::new(),
        &with_mode(1.15),
        &SETUP,
        &opts(0),
    )
    .unwrap_err();
    assert!(matches!(err, IdentifyError::Beating { .. }), "{err}");
    assert!(err.to_string().contains("bandwidth"), "{err}");
    // With the band narrowed as the message says, it is filtered out again.
    let narrow = Options {
        band: 0.025,
        ..opts(0)
    };
    let c = run(&with_mode(1.15), 0.005, &narrow);
    assert!(middle_error(&c) < 0.02, "{}", middle_error(&c));
}

#[test]
fn a_record_that_never_settles_is_used_over_its_range_with_a_warning() {
    let c = run(&record(0.005, 0.045, 6.0, 500.0), 0.005, &opts(0));
    assert!(c.steady_amplitudes.is_empty());
    assert!(
        c.warnings
            .iter()
            .any(|w| w.contains("before reaching a steady state")),
        "{:?}",
        c.warnings
    );
    assert!(middle_error(&c) < 0.02, "{}", middle_error(&c));
    assert!(c.amplitudes[0] > 1.2 * steady(0.005));
}

#[test]
fn steady_and_contradicted_records_are_refused() {
    let s = steady(0.005);
    let r = record(0.005, s, 20.0, 500.0);
    let e = damping_curve(&mut SignalProcessor::new(), &r, &SETUP, &opts(0)).unwrap_err();
    assert!(matches!(e, IdentifyError::Steady { .. }), "{e}");
    let r = record(0.005, 0.045, 20.0, 500.0);
    let o = Options {
        kind: Some(Kind::Grow),
        ..opts(0)
    };
    let e = damping_curve(&mut SignalProcessor::new(), &r, &SETUP, &o).unwrap_err();
    assert!(matches!(e, IdentifyError::KindMismatch { .. }), "{e}");
    // Noise alone.
    let mut y = vec![0.0; 20_000];
    add_white_noise(&mut y, 1e-4, 9);
    let t: Vec<f64> = (0..y.len()).map(|i| i as f64 / 500.0).collect();
    let e = damping_curve(
        &mut SignalProcessor::new(),
        &Record::new(&t, &y).unwrap(),
        &SETUP,
        &opts(0),
    );
    assert!(e.is_err(), "{:?}", e.map(|c| c.kind));
}

#[test]
fn bad_samples_are_refused_with_their_index() {
    let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.01).collect();
    let y = vec![0.0; 100];
    assert!(matches!(
        Record::new(&t[..50], &y[..50]),
        Err(IdentifyError::TooShort { .. })
    ));
    let mut y2 = y.clone();
    y2[70] = f64::NAN;
    assert_eq!(
        Record::new(&t, &y2),
        Err(IdentifyError::NotFinite {
            sample: 70,
            what: "y"
        })
    );
    let mut t2 = t.clone();
    t2[40] = t2[39];
    assert!(matches!(
        Record::new(&t2, &y),
        Err(IdentifyError::TimeNotIncreasing { sample: 40, .. })
    ));
    let mut t3 = t.clone();
    for v in &mut t3[60..] {
        *v += 0.003;
    }
    assert!(matches!(
        Record::new(&t3, &y),
        Err(IdentifyError::UnevenSampling { sample: 60, .. })
    ));
}

#[test]
fn amplitude_dependent_still_air_damping_from_a_wind_off_decay() {
    // ξ0(A) rising with amplitude (friction-like), the same in the wind-off and wind-on tests.
    let xi0 = |a: f64| 0.003 + 0.06 * a;
    let e = truth();
    let (t, y) = eq8(0.0).simulate(|_| 0.0, Some(&xi0), 0.05, 40.0, 500.0);
    let mut p = SignalProcessor::new();
    let off = damping_curve(&mut p, &Record::new(&t, &y).unwrap(), &SETUP, &opts(0)).unwrap();
    assert_eq!(off.kind, Kind::Decay);
    for (a, x) in off
        .amplitudes
        .iter()
        .zip(&off.xi)
        .skip(2)
        .take(off.amplitudes.len() - 4)
    {
        assert!(
            (x / xi0(*a) - 1.0).abs() < 0.01,
            "A {a}: ξ0 {x} vs {}",
            xi0(*a)
        );
    }
    let (t, y) = eq8(0.0).simulate(|a| e.h1(a), Some(&xi0), 0.045, 30.0, 500.0);
    let c = identify(
        &mut p,
        &Record::new(&t, &y).unwrap(),
        &SETUP,
        &StillAir::Measured(off),
        &opts(0),
    )
    .unwrap();
    assert!(middle_error(&c) < 0.02, "{}", middle_error(&c));
    // Taking ξ0 as a constant (its value at the steady amplitude) instead is visibly wrong.
    let a_s = c.steady_amplitudes[0];
    let c2 = identify(
        &mut p,
        &Record::new(&t, &y).unwrap(),
        &SETUP,
        &StillAir::Constant(xi0(a_s)),
        &opts(0),
    )
    .unwrap();
    assert!(middle_error(&c2) > 0.03, "{}", middle_error(&c2));
}

#[test]
fn steady_points_correct_a_transient_curve_with_a_wrong_still_air_damping() {
    // The record was made at ξ0 = 0.005 but is analysed with 0.0055 (10 % off): the
    // transient H1* is shifted by 2m·0.0005/(ρD²) ≈ 1.06. Steady amplitudes measured at three
    // Sc (points on the true curve, Eq. 11) put it back.
    let r = record(0.005, 0.045, 30.0, 500.0);
    let wrong = run(&r, 0.0055, &opts(40));
    assert!(middle_error(&wrong) > 0.05, "{}", middle_error(&wrong));
    let e = truth();
    let pts: Vec<(f64, f64)> = [0.022, 0.028, 0.034, 0.05]
        .iter()
        .map(|&a| (a, e.h1(a)))
        .collect();
    let c = combine_with_steady(&wrong, &pts, 40, 1);
    assert_eq!(c.source(), "decay+steady");
    assert!(c.amplitudes.contains(&0.05));
    assert!(middle_error(&c) < 0.02, "{}", middle_error(&c));
    assert!(c
        .warnings
        .iter()
        .any(|w| w.contains("differs from the steady point")));
    let (lo, hi) = c.band().unwrap();
    assert!(lo.iter().zip(&hi).all(|(l, h)| l.is_nan() || l <= h));
    // Steady points alone: a curve through them with resampling replicates.
    let s = steady_curve(&pts, 50, 2);
    assert_eq!(s.h1.len(), 4);
    assert_eq!(s.replicates.len(), 50);
}

#[test]
fn a_record_of_a_million_samples_is_handled() {
    // 200 s at 5 kHz: the analysis is a few FFTs and a small smoothing problem.
    let c = run(&record(0.005, 0.045, 200.0, 5000.0), 0.005, &opts(0));
    assert!(middle_error(&c) < 0.02, "{}", middle_error(&c));
}

/// A decay record clipped by its sensor is refused, naming the clip and where it ends (it
/// was identified: H1* rising with A above the clip, the peak at Sc = 10 18 % high); the
/// same record unclipped, and quantised to 8 bits at 1 000 samples a cycle (its top flat
/// within a step for 4 % of a cycle), are not.
#[test]
fn a_clipped_record_is_refused_and_a_coarsely_quantised_one_is_not() {
    let e = truth();
    let fs = 400.0;
    let (t, y) = eq8(0.005).simulate(|a| e.h1(a), None, 0.06, 30.0, fs);
    let clip = 0.033 * SETUP.depth;
    let clipped: Vec<f64> = y.iter().map(|v| v.clamp(-clip, clip)).collect();
    let r = Record::new(&t, &clipped).unwrap();
    let err = damping_curve(&mut SignalProcessor::new(), &r, &SETUP, &opts(0)).unwrap_err();
    match &err {
        IdentifyError::Clipped {
            value,
            t_last,
            runs,
            ..
        } => {
            assert!((value.abs() - clip).abs() < 1e-15, "{err}");
            // Clipped while the amplitude is above the clip: the decay passes A = 0.033
            // after some cycles, and the message says where.
            assert!(*runs > 3 && *t_last > 0.0 && *t_last < 30.0, "{err}");
            let after = interp_time(&t, &y, clip);
            assert!((t_last - after).abs() < 0.1, "{t_last} vs {after}");
        }
        other => panic!("{other}"),
    }
    assert!(err.to_string().contains("clipped"), "{err}");
    assert!(Record::new(&t, &y)
        .unwrap()
        .check_clipped(SETUP.omega / (2.0 * PI))
        .is_ok());
    // 8 bits over ±A of a sine sampled 1 000 times a cycle: steps of A/128.
    let f0 = 2.0;
    let tq: Vec<f64> = (0..20_000).map(|i| i as f64 / (1000.0 * f0)).collect();
    let yq: Vec<f64> = tq
        .iter()
        .map(|&t| ((2.0 * PI * f0 * t).sin() * 128.0).round() / 128.0 * 0.002)
        .collect();
    let q = Record::new(&tq, &yq).unwrap();
    assert!(q.check_clipped(f0).is_ok(), "{:?}", q.check_clipped(f0));
    // A grow record's steady part at f0 = 7.88 Hz, 1 kHz, in steps of 1.2 % of its
    // amplitude (10 µm on 0.825 mm, as a review's record): its top level lasts 7 samples,
    // 5.5 % of a cycle, which the 5 % rule alone refused; not clipping.
    let (f0, fs) = (7.88, 1000.0);
    let tq: Vec<f64> = (0..20_000).map(|i| i as f64 / fs).collect();
    let yq: Vec<f64> = tq
        .iter()
        .map(|&t| ((8.2499e-4 * (2.0 * PI * f0 * t).sin()) / 1e-5).round() * 1e-5)
        .collect();
    let q = Record::new(&tq, &yq).unwrap();
    assert!(q.check_clipped(f0).is_ok(), "{:?}", q.check_clipped(f0));
    // The same steps, clipped at 0.7 mm: refused.
    let yc: Vec<f64> = yq.iter().map(|v| v.clamp(-7e-4, 7e-4)).collect();
    let c = Record::new(&tq, &yc).unwrap();
    assert!(matches!(
        c.check_clipped(f0),
        Err(IdentifyError::Clipped { .. })
    ));
}

/// The time of the last sample of `y` at or above `level` in magnitude.
fn interp_time(t: &[f64], y: &[f64], level: f64) -> f64 {
    let i = y
        .iter()
        .rposition(|v| v.abs() >= level * (1.0 - 1e-12))
        .unwrap();
    t[i]
}

/// A record in mm is refused by the library too (the Python module's `identify` took one).
#[test]
fn a_record_in_millimetres_is_refused() {
    let e = truth();
    let (t, y) = eq8(0.005).simulate(|a| e.h1(a), None, 0.045, 10.0, 400.0);
    let mm: Vec<f64> = y.iter().map(|v| 1000.0 * v).collect();
    let r = Record::new(&t, &mm).unwrap();
    let err = damping_curve(&mut SignalProcessor::new(), &r, &SETUP, &opts(0)).unwrap_err();
    assert!(
        matches!(err, IdentifyError::LargerThanDepth { .. }),
        "{err}"
    );
    assert!(err.to_string().contains("was it given in mm?"), "{err}");
}

/// The Eq. 12 envelope fitted to the Marra et al. (2015) peaks of a B/D = 4 rectangle
/// (`vivpeak run examples/marra2015/case.toml --json`), as a known H1*(A).
fn marra() -> Envelope {
    Envelope::new(
        -0.6007377120708242,
        vec![
            Term {
                p: 25063.100136763383,
                c: 0.0013980019144023959,
            },
            Term {
                p: 74.74679497386705,
                c: 0.018117598197150038,
            },
        ],
    )
    .unwrap()
}

/// The damping level Sc·B/(2πD) of the B/D = 4 section at Sc = 4.5, and its ξ0.
fn sc45() -> (f64, f64) {
    let level = 4.5 * 4.0 / (2.0 * PI);
    (level, level / SETUP.h1_per_damping())
}

/// A decay of the Sc = 4.5 section from A = 0.14 made with `h`, `duration` s at 100 Hz,
/// with white noise of `noise` × the steady amplitude; and that steady amplitude.
fn sc45_decay(h: &Envelope, duration: f64, noise: f64, seed: u64) -> (Record, f64) {
    let (level, xi0) = sc45();
    let a_s = SteadySolver::new(h.clone()).unwrap().peak(level).amplitude;
    let (t, mut y) = eq8(xi0).simulate(|a| h.h1(a), None, 0.14, duration, 100.0);
    if noise > 0.0 {
        add_white_noise(&mut y, noise * a_s * SETUP.depth, seed);
    }
    (Record::new(&t, &y).unwrap(), a_s)
}

/// Largest error of `c` against `h` at the points of amplitude below `a_max`, relative to
/// |H1*| or a tenth of the damping level, whichever is larger (H1* crosses zero on the way).
fn error_below(c: &H1Curve, h: &Envelope, a_max: f64) -> (f64, f64) {
    let floor = 0.1 * sc45().0;
    c.amplitudes
        .iter()
        .zip(&c.h1)
        .filter(|(a, _)| **a <= a_max)
        .map(|(&a, &v)| ((v - h.h1(a)).abs() / h.h1(a).abs().max(floor), a))
        .fold((0.0, f64::NAN), |w, e| if e.0 > w.0 { e } else { w })
}

/// Issue 22: the clean decay of the B/D = 4 section at Sc = 4.5 from A = 0.14. Before, H1*
/// within a few per cent above the settled amplitude read the damping level: on a 1000 s
/// record the smoother's 80 knots were 12.5 s apart against a settling time constant of
/// 4 s (H1* 3 % off at 2.4 % above the settled amplitude, 5–10 % off up to 30 % above it).
/// Now the settled tail is left out of the smoothing but for a margin, the curve is right
/// to its end, and its end is the settled amplitude itself with H1* = 2mξ0/(ρD²) (Eq. 11).
#[test]
fn a_clean_decay_is_identified_up_to_its_settled_amplitude() {
    let (level, _) = sc45();
    for (name, h) in [("marra", marra()), ("bench", truth())] {
        for duration in [100.0, 1000.0] {
            let (r, a_s) = sc45_decay(&h, duration, 0.0, 0);
            let c = run(&r, sc45().1, &opts(0));
            let what = format!("{name}, {duration} s");
            // the steady point: the settled amplitude, exactly the damping level
            assert_eq!(c.steady_amplitudes.len(), 1, "{what}");
            assert_eq!(c.amplitudes[0], c.steady_amplitudes[0], "{what}");
            assert!((c.amplitudes[0] / a_s - 1.0).abs() < 1e-5, "{what}");
            assert!((c.h1[0] / level - 1.0).abs() < 1e-12, "{what}");
            // within 1 % everywhere, the settled end included
            let (err, at) = error_below(&c, &h, 1.0);
            assert!(err < 0.01, "{what}: {:.2} % at A = {at}", 100.0 * err);
            let (near, at) = error_below(&c, &h, 1.3 * a_s);
            assert!(near < 0.003, "{what}: {:.2} % at A = {at}", 100.0 * near);
            // and nothing cut: a clean envelope never turns back
            assert!(
                !c.warnings.iter().any(|w| w.contains("not identified")),
                "{what}: {:?}",
                c.warnings
            );
        }
    }
}

/// A noisy settled decay: its smoothed envelope wanders about the settled amplitude, and the
/// amplitudes it crosses there again are cut from the curve, with a warning that names the
/// amplitude of the cut; the settled amplitude stays as the steady point.
#[test]
fn a_noisy_settled_decay_is_cut_where_its_envelope_turns_back_and_says_so() {
    let (level, xi0) = sc45();
    let h = marra();
    for seed in 0..3 {
        let (r, a_s) = sc45_decay(&h, 100.0, 0.03, 40 + seed);
        let d = damping_curve(&mut SignalProcessor::new(), &r, &SETUP, &opts(0)).unwrap();
        let s = d.steady_amplitude.unwrap();
        assert!((s / a_s - 1.0).abs() < 3e-3, "seed {seed}: {s} vs {a_s}");
        let (lo, cut) = d.undetermined[0];
        assert!(lo <= s && s < cut, "seed {seed}: {:?} {s}", d.undetermined);
        // the grid: the steady point, then nothing below the cut
        assert_eq!((d.amplitudes[0], d.xi[0]), (s, 0.0));
        assert!(d.amplitudes[1..].iter().all(|&a| a >= cut), "seed {seed}");
        let c = run(&r, xi0, &opts(0));
        assert_eq!(c.h1[0], SETUP.h1_per_damping() * xi0);
        assert!((c.h1[0] / level - 1.0).abs() < 1e-12);
        let said = format!(
            "H1* is not identified between the settled amplitude A = {s:.5} and A = {cut:.5}"
        );
        assert!(
            c.warnings.iter().any(|w| w.starts_with(&said)),
            "seed {seed}: {said}\n{:?}",
            c.warnings
        );
        // what is kept near the settled end is within the noise's few per cent
        let (near, at) = error_below(&c, &h, 1.1 * a_s);
        assert!(
            near < 0.03,
            "seed {seed}: {:.2} % at A = {at}",
            100.0 * near
        );
    }
}

/// A clean record that ends still creeping towards its steady amplitude (0.3 % above it):
/// the settled amplitude is where that creep is heading, the zero of ξ_tot(A) linear near
/// it (3.4·10⁻⁴ off; the tail's mean is 0.3 % off). One that ends farther from it (2 %) has
/// not settled, and says so.
#[test]
fn a_record_ending_near_its_steady_state_extrapolates_to_it_and_one_farther_says_it_has_not_settled(
) {
    let h = marra();
    let (r, a_s) = sc45_decay(&h, 30.0, 0.0, 0);
    let c = run(&r, sc45().1, &opts(0));
    let s = c.steady_amplitudes[0];
    assert!((s / a_s - 1.0).abs() < 5e-4, "{s} vs {a_s}");
    assert!(c.amplitudes[1] > s * 1.002, "{:?}", &c.amplitudes[..3]);
    let (err, at) = error_below(&c, &h, 1.0);
    assert!(err < 0.01, "{:.2} % at A = {at}", 100.0 * err);
    let (r, _) = sc45_decay(&h, 20.0, 0.0, 0);
    let c = run(&r, sc45().1, &opts(0));
    assert!(c.steady_amplitudes.is_empty());
    assert!(
        c.warnings
            .iter()
            .any(|w| w.contains("before reaching a steady state") && w.contains("still falls by")),
        "{:?}",
        c.warnings
    );
}
