//! The study's fast paths against plain ones, and its refusals.

use super::*;
use crate::section::{Air, Section};

const PEAKS: [(f64, f64); 5] = [
    (5.0, 0.066),
    (10.0, 0.047),
    (20.0, 0.030),
    (30.0, 0.021),
    (40.0, 0.013),
];

fn section() -> Section {
    Section::new(0.3, 0.075).unwrap()
}

#[test]
fn rows_in_pieces_are_the_rows_of_the_whole_sweep() {
    let s = section();
    let data = AeroData {
        family: Some(crate::testing::lock_in_family(9, 12)),
        ..AeroData::from_peaks(PEAKS.to_vec())
    };
    let models = Models::build(&data, &s).unwrap();
    let list: Vec<f64> = (0..257).map(|i| 0.5 + 0.31 * i as f64).collect();
    let sweeper = Sweeper::new(&models, &s, list.len()).unwrap();
    let whole = sweeper.rows(&list);
    // One row at a time, each from a fresh cursor: the cursor is a hint only.
    let alone: Vec<SectionalRow> = list.iter().flat_map(|&sc| sweeper.rows(&[sc])).collect();
    assert_eq!(whole, alone);
    for chunk in [1, 7, 64, 1000] {
        let pieces = sweeper.map_chunks(&list, chunk, |first, rows| (first, rows.to_vec()));
        let mut at = 0;
        for (first, rows) in &pieces {
            assert_eq!(*first, at);
            at += rows.len();
        }
        let joined: Vec<SectionalRow> = pieces.into_iter().flat_map(|p| p.1).collect();
        assert_eq!(joined, whole, "runs of {chunk}");
    }
    let mut counts = Counts::default();
    counts.add(&whole);
    let sweep = sectional::sweep(&models, &s, &list).unwrap();
    assert_eq!(
        (sweep.extrapolated, sweep.unbounded, counts.rows),
        (counts.extrapolated, counts.unbounded, list.len())
    );
    // With a family every row carries the DF model's lock-in states, one per curve.
    assert!(whole
        .iter()
        .all(|r| r.lock_in.as_ref().is_some_and(|l| l.len() == 9)));
}

#[test]
fn a_bridge_is_refused_without_modes_or_with_a_damping_ratio_out_of_range() {
    let girder = crate::modes::girder::Girder::new(vec![60.0], &[2.0e11], &[2.0e4], 0.0).unwrap();
    let mode = BridgeMode::from_girder(&girder, 1).unwrap();
    assert!(Bridge::new(Vec::new(), vec![0.01], Limit::Code).is_err());
    assert!(Bridge::new(vec![mode.clone()], Vec::new(), Limit::Code).is_err());
    for bad in [0.0, 1.0, -0.01, f64::NAN] {
        assert!(
            Bridge::new(vec![mode.clone()], vec![bad], Limit::Code).is_err(),
            "{bad}"
        );
    }
    let broken = BridgeMode {
        mass: f64::NAN,
        ..mode.clone()
    };
    assert!(Bridge::new(vec![broken], vec![0.01], Limit::Code).is_err());
    // Two modes of one name would be assessed as one; a blank name keys nothing.
    let named = |name: &str| BridgeMode {
        name: name.into(),
        ..mode.clone()
    };
    for modes in [vec![named("a"), named("a")], vec![named(" ")]] {
        assert!(Bridge::new(modes.clone(), vec![0.01], Limit::Code).is_err());
        let bridge = Bridge {
            modes,
            ..Bridge::new(vec![named("a")], vec![0.01], Limit::Code).unwrap()
        };
        let models = Models::build(&AeroData::from_peaks(PEAKS.to_vec()), &section()).unwrap();
        let air = Air::new(1.225).unwrap();
        assert!(bridge.assess(&models, &air, &section()).is_err());
    }
    assert!(Bridge::new(vec![named("a"), named("b")], vec![0.01], Limit::Code).is_ok());
}

#[test]
fn the_limits_are_the_code_and_the_given_ones() {
    let omega = 2.0 * std::f64::consts::PI * 0.5;
    // JTG/T 3360-01-2018: 0.04/f m.
    assert!((Limit::Code.metres(omega) - 0.08).abs() < 1e-15);
    assert_eq!(Limit::Metres(0.1).metres(omega), 0.1);
    // An acceleration limit a: amplitude a/ω².
    assert!((Limit::Acceleration(0.5).metres(omega) - 0.5 / (omega * omega)).abs() < 1e-15);
}

#[test]
fn too_few_points_for_the_terms_is_a_fit_error_naming_the_count() {
    let e = Models::build(&AeroData::from_peaks(PEAKS[..3].to_vec()), &section()).unwrap_err();
    assert!(matches!(e, ModelsError::Fit { points: 3, .. }), "{e:?}");
    assert!(e.to_string().contains("3 envelope point"), "{e}");
}

#[test]
fn the_required_damping_brings_the_peak_to_the_limit() {
    let s = Section::new(12.0, 3.0).unwrap();
    let models = Models::build(&AeroData::from_peaks(PEAKS.to_vec()), &s).unwrap();
    let girder = crate::modes::girder::Girder::new(vec![80.0], &[2.0e11], &[2.0e4], 0.0).unwrap();
    let mode = BridgeMode::from_girder(&girder, 1).unwrap();
    let air = Air::new(1.225).unwrap();
    let limit = Limit::Metres(0.05);
    let first = Bridge::new(vec![mode.clone()], vec![0.002], limit)
        .unwrap()
        .assess(&models, &air, &s)
        .unwrap();
    let need = first.rows[0].damping_required.unwrap();
    assert!(need > 0.002, "{need}");
    let at = Bridge::new(vec![mode], vec![need], limit)
        .unwrap()
        .assess(&models, &air, &s)
        .unwrap();
    let y = at.rows[0].amax_m.unwrap();
    assert!((y - 0.05).abs() < 1e-4 * 0.05, "{y}");
}

#[test]
fn a_turn_of_eq12_is_warned_of_only_inside_the_data() {
    use crate::aero::{Envelope, EnvelopeModel, Term};
    use crate::fit::Terms;
    let warned = |e: Envelope| {
        let mut w = Vec::new();
        envelope::summarize(&EnvelopeModel::Eq12(e), None, &[], Terms::Fixed(2), &mut w);
        w.iter().any(|m| m.contains("not monotone"))
    };
    let falls = || {
        Envelope::new(
            -0.6,
            vec![Term { p: 25.0, c: 0.01 }, Term { p: 10.0, c: 0.03 }],
        )
        .unwrap()
    };
    // Monotone everywhere: no warning, however wide the data range (its end of the modelled
    // range, 40 c_max, is not a turn).
    assert!(!warned(falls().with_data_range(1e-300, 1e300)));
    assert!(!warned(falls().with_data_range(0.01, 0.06)));
    // 10 e^(−A/0.01) − 5 e^(−A/0.03) turns where dH1*/dA = 0: A = 0.03 ln 6 / 2 = 0.0269.
    let turns = Envelope::new(
        0.0,
        vec![Term { p: 10.0, c: 0.01 }, Term { p: -5.0, c: 0.03 }],
    )
    .unwrap()
    .with_data_range(0.01, 0.06);
    assert!(warned(turns));
}
