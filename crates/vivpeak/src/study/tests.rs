//! The study's fast paths against plain ones, and its refusals.

use super::*;
use crate::fit::Terms;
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
    let mut aero = AeroData::from_peaks(PEAKS[..3].to_vec());
    aero.terms = Terms::Fixed(2);
    let e = Models::build(&aero, &section()).unwrap_err();
    assert!(matches!(e, ModelsError::Fit { points: 3, .. }), "{e:?}");
    assert!(e.to_string().contains("3 envelope point"), "{e}");
    // The default ("auto") fits the one term three points allow, two points none.
    aero.terms = Terms::Auto;
    let m = Models::build(&aero, &section()).unwrap();
    assert_eq!(m.envelope.unwrap().1.unwrap().envelope.terms().len(), 1);
    let e = Models::build(&AeroData::from_peaks(PEAKS[..2].to_vec()), &section()).unwrap_err();
    assert!(
        e.to_string().contains("2 envelope points are too few"),
        "{e}"
    );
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

/// A family of straight curves H1* = h0 − 100 (A − a0) from A = a0 to `top` (PCHIP keeps a
/// straight line straight, so every root is in closed form).
fn straight_family(curves: &[(f64, f64, f64, f64)]) -> crate::aero::Family {
    let curves = curves
        .iter()
        .map(|&(ur, a0, top, h0)| {
            let a: Vec<f64> = (0..5).map(|k| a0 + (top - a0) * k as f64 / 4.0).collect();
            let h = a.iter().map(|x| h0 - 100.0 * (x - a0)).collect();
            crate::aero::Curve::new(ur, a, h).unwrap()
        })
        .collect();
    crate::aero::Family::new(curves).unwrap()
}

fn boundary_models(data: AeroData, s: &Section) -> Models {
    Models::build(
        &AeroData {
            fit: FitChoice::None,
            ..data
        },
        s,
    )
    .unwrap()
}

#[test]
fn a_df_peak_above_the_family_s_data_is_not_known() {
    let s = section();
    let sc = |level: f64| s.scruton_at_level(level);
    // Ur 8 runs from 10 at A = 0.01 to 6 at 0.05, Ur 9 from 8 to 4.
    let family = straight_family(&[(8.0, 0.01, 0.05, 10.0), (9.0, 0.01, 0.05, 8.0)]);
    let data = AeroData {
        family: Some(family.clone()),
        ..AeroData::default()
    };
    let models = boundary_models(data, &s);
    let sweep = sectional::sweep(&models, &s, &[sc(9.5), sc(5.0)]).unwrap();
    // Level 9.5: only Ur 8 reaches it, at 10 − 100 (A − 0.01) = 9.5.
    let known = &sweep.rows[0];
    assert!((known.amax_df.unwrap() - 0.015).abs() < 1e-9, "{known:?}");
    assert_eq!(
        (known.ur_peak, known.df_tail),
        (Some(8.0), Some(Tail::Settles))
    );
    // Level 5: Ur 9 settles at 0.03, but Ur 8 is still above the level (6) at the top of
    // the data: its peak, the largest, lies above them (not at their top, 0.05).
    let above = &sweep.rows[1];
    assert_eq!((above.amax_df, above.ur_peak), (None, None), "{above:?}");
    assert!(matches!(above.df_tail, Some(Tail::AboveRange { .. })));
    let counts = Counts::of(&sweep.rows);
    assert_eq!(counts.df_above, 1);
    assert!(
        sweep
            .warnings
            .iter()
            .any(|w| w.contains("1 of 2") && w.contains("DF peak above")),
        "{:?}",
        sweep.warnings
    );
    // The maximum over the curves that a bridge's DF model takes says the same.
    let solvers = crate::response::rigid::family_solvers(&family).unwrap();
    let (_, p) = crate::response::rigid::largest_peak(&solvers, 5.0).unwrap();
    assert!(matches!(p.tail, Tail::AboveRange { .. }), "{p:?}");
    let (i, p) = crate::response::rigid::largest_peak(&solvers, 9.5).unwrap();
    assert_eq!(
        (i, p.settled().map(|a| (a - 0.015).abs() < 1e-9)),
        (0, Some(true))
    );
}

#[test]
fn a_bridge_row_gives_no_wind_speed_for_a_df_peak_above_the_data() {
    let s = Section::new(12.0, 3.0).unwrap();
    let air = Air::new(1.225).unwrap();
    // Two curves over the same amplitudes: 10 → 6 and 8 → 4 from A = 0.01 to 0.05.
    let family = straight_family(&[(8.0, 0.01, 0.05, 10.0), (9.0, 0.01, 0.05, 8.0)]);
    let data = AeroData {
        family: Some(family),
        ..AeroData::default()
    };
    let models = boundary_models(data, &s);
    let girder = crate::modes::girder::Girder::new(vec![80.0], &[2.0e11], &[2.0e4], 0.0).unwrap();
    let mode = BridgeMode::from_girder(&girder, 1).unwrap();
    // Level 5 (ξ0 = level ρD²/(2m)): H̄ of Ur 8 is at least H1*(0.05) = 6 > 5 at every a,
    // so the DF peak lies above the data; level 8 has one within them.
    let mass = mode.mass;
    let xi = |level: f64| level * 1.225 * 9.0 / (2.0 * mass);
    let study = Bridge::new(vec![mode.clone()], vec![xi(5.0), xi(8.0)], Limit::Code)
        .unwrap()
        .assess(&models, &air, &s)
        .unwrap();
    let (above, known) = (&study.rows[0], &study.rows[1]);
    assert_eq!(above.amax_df, None);
    assert_eq!(
        (above.ur_peak, above.u_peak, above.u_peak_source),
        (None, None, None)
    );
    assert!(
        known.amax_df.is_some_and(|a| a > 0.01 && a < 0.05),
        "{known:?}"
    );
    assert_eq!(
        (known.ur_peak, known.u_peak_source),
        (Some(8.0), Some("df"))
    );
    // With a Strouhal number the wind speed is its estimate, and says so.
    let st = s.with_strouhal(0.12).unwrap();
    let study = Bridge::new(vec![mode], vec![xi(5.0)], Limit::Code)
        .unwrap()
        .assess(&models, &air, &st)
        .unwrap();
    let r = &study.rows[0];
    assert_eq!(r.u_peak_source, Some("strouhal"));
    assert!((r.u_peak.unwrap() - r.frequency_hz * 3.0 / 0.12).abs() < 1e-9);
}

#[test]
fn the_measured_boundary_and_a_held_table_know_no_peak_below_their_data() {
    let s = Section::new(12.0, 3.0).unwrap();
    let air = Air::new(1.225).unwrap();
    let boundary = boundary_models(AeroData::from_peaks(PEAKS.to_vec()), &s);
    // The data's smallest amplitude, 0.013, is the peak at their largest Sc, 40.
    let sweep = sectional::sweep(&boundary, &s, &[30.0, 40.0, 50.0, 80.0]).unwrap();
    assert!((sweep.rows[0].amax.unwrap() - 0.021).abs() < 1e-9);
    assert!((sweep.rows[1].amax.unwrap() - 0.013).abs() < 1e-12);
    for r in &sweep.rows[2..] {
        assert_eq!(r.amax, None, "{r:?}");
        assert!(r.extrapolated);
        assert_eq!(r.tail, Tail::BelowRange { lo: 0.013 });
    }
    assert_eq!(
        (sweep.extrapolated, Counts::of(&sweep.rows).below_data),
        (2, 2)
    );
    assert!(sweep
        .warnings
        .iter()
        .any(|w| w.contains("below the envelope's data")));
    // A bridge above Sc = 40: the deck's peak is below 0.013 (y < 0.039 m), so it passes a
    // 0.05 m limit, and against a 0.02 m one it is not known. Eq. 12 held below its data
    // (the default) says the same; as it is, it has an answer (flagged).
    let girder = crate::modes::girder::Girder::new(vec![80.0], &[2.0e11], &[2.0e4], 0.0).unwrap();
    let mode = BridgeMode::from_girder(&girder, 1).unwrap();
    let xi = 80.0 * 1.225 * 12.0 * 3.0 / (4.0 * std::f64::consts::PI * mode.mass);
    let eq12 = Models::build(&AeroData::from_peaks(PEAKS.to_vec()), &s).unwrap();
    for (models, fitted) in [(&boundary, false), (&eq12, true)] {
        for (limit, passes) in [(0.05, Some(true)), (0.02, None)] {
            let study = Bridge::new(vec![mode.clone()], vec![xi], Limit::Metres(limit))
                .unwrap()
                .assess(models, &air, &s)
                .unwrap();
            let r = &study.rows[0];
            assert!((r.scruton - 80.0).abs() < 1e-9);
            assert_eq!((r.amax, r.amax_m, r.lambda), (None, None, None), "{r:?}");
            assert_eq!(
                (r.tail, r.extrapolated),
                (Tail::BelowRange { lo: 0.013 }, true)
            );
            assert_eq!(r.passes, passes);
            assert_eq!(r.amax_rigid.is_some(), fitted, "{r:?}");
            assert_eq!(r.amax_extrapolate.is_some(), fitted);
        }
    }
}

/// Ur 8 measured to A = 0.03 only (10 → 8), Ur 9 below it to 0.05 (7 → 3): the measured
/// boundary joins the end of Ur 8 to Ur 9 between 0.03 and 0.04.
fn gap_models(s: &Section) -> Models {
    let family = straight_family(&[(8.0, 0.01, 0.03, 10.0), (9.0, 0.01, 0.05, 7.0)]);
    boundary_models(
        AeroData {
            family: Some(family),
            ..AeroData::default()
        },
        s,
    )
}

#[test]
fn a_peak_where_the_curve_on_top_ends_is_above_its_data() {
    let s = section();
    let models = gap_models(&s);
    assert_eq!(models.boundary_gaps(), vec![(0.03, 0.04)]);
    let sc = |level: f64| s.scruton_at_level(level);
    let sweep = sectional::sweep(&models, &s, &[sc(9.0), sc(6.0), sc(3.5)]).unwrap();
    // Level 9: on Ur 8, 10 − 100 (A − 0.01) = 9 at A = 0.02, within its data.
    let r = &sweep.rows[0];
    assert!((r.amax.unwrap() - 0.02).abs() < 1e-9, "{r:?}");
    assert_eq!((r.tail, r.extrapolated), (Tail::Settles, false));
    // Level 6: the boundary falls through it only between Ur 8's last amplitude (where Ur 8
    // is still at 8) and Ur 9's next one (4): Ur 8's peak lies above its data. The DF model
    // says so of Ur 8; the envelope says the same, not a root of its interpolation.
    let r = &sweep.rows[1];
    assert_eq!(r.tail, Tail::AboveRange { hi: 0.03 }, "{r:?}");
    assert_eq!((r.amax, r.extrapolated), (Some(0.03), true));
    assert!(r.steady.iter().all(|x| x.amplitude <= 0.03), "{r:?}");
    assert!(matches!(r.df_tail, Some(Tail::AboveRange { hi }) if hi == 0.03));
    // Level 3.5: past the gap, on Ur 9 (the boundary there is its two last points), but
    // Ur 8 is still above the level where its data end: the maximum over Ur is not known,
    // at least Ur 9's root. The DF model says the same.
    let r = &sweep.rows[2];
    assert!(r.amax.is_some_and(|a| a > 0.04 && a < 0.05), "{r:?}");
    assert_eq!(
        (r.tail, r.extrapolated),
        (Tail::AboveRange { hi: 0.03 }, true)
    );
    assert_eq!(r.df_tail, Some(Tail::AboveRange { hi: 0.03 }));
    let mut warnings = Vec::new();
    models.envelope_summary(&mut warnings);
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("A = 0.03000 to 0.04000") && w.contains("above the data")),
        "{warnings:?}"
    );
    // Eq. 12 has no gaps, whatever the data.
    let fitted = Models::build(
        &AeroData {
            family: models.family.clone(),
            ..AeroData::default()
        },
        &s,
    )
    .unwrap();
    assert!(fitted.boundary_gaps().is_empty());
}

#[test]
fn the_damping_required_keeps_a_mode_s_peak_out_of_a_gap_of_the_boundary() {
    let s = Section::new(12.0, 3.0).unwrap();
    let air = Air::new(1.225).unwrap();
    let models = gap_models(&s);
    let girder = crate::modes::girder::Girder::new(vec![80.0], &[2.0e11], &[2.0e4], 0.0).unwrap();
    let mode = BridgeMode::from_girder(&girder, 1).unwrap();
    let mass = mode.mass;
    let xi = |level: f64| level * 1.225 * 9.0 / (2.0 * mass);
    // Allowable A = 0.045 (y = 0.135 m), above the gap; and 0.06, above the data (which the
    // boundary does not know: not a required damping of 0).
    for allowable in [0.135, 0.18] {
        let damping: Vec<f64> = (0..=80).map(|k| xi(2.0 + 0.1 * k as f64)).collect();
        let study = Bridge::new(vec![mode.clone()], damping, Limit::Metres(allowable))
            .unwrap()
            .assess(&models, &air, &s)
            .unwrap();
        let req = study.rows[0].damping_required.unwrap();
        assert!(req > xi(2.0), "{req}");
        // Every damping ratio from the required one up passes, its peak known from the data
        // (or below them); below it some does not.
        for r in &study.rows {
            if r.damping >= req {
                assert_eq!(r.passes, Some(true), "{allowable}: {r:?}");
                assert!(!matches!(r.tail, Tail::AboveRange { .. }), "{r:?}");
            }
        }
        assert!(
            study
                .rows
                .iter()
                .any(|r| r.damping < req && r.passes != Some(true)),
            "{allowable}"
        );
    }
}

#[test]
fn the_measured_boundary_needs_damping_to_keep_a_peak_within_its_data() {
    // An allowable amplitude above the data (A = 0.1 > 0.05): the boundary knows no peak
    // there, so the damping needed is the one that keeps the peak within the data, not 0.
    let s = Section::new(12.0, 3.0).unwrap();
    let air = Air::new(1.225).unwrap();
    let family = straight_family(&[(8.0, 0.01, 0.05, 10.0), (9.0, 0.01, 0.05, 8.0)]);
    let models = boundary_models(
        AeroData {
            family: Some(family),
            ..AeroData::default()
        },
        &s,
    );
    let girder = crate::modes::girder::Girder::new(vec![80.0], &[2.0e11], &[2.0e4], 0.0).unwrap();
    let mode = BridgeMode::from_girder(&girder, 1).unwrap();
    let xi = |level: f64| level * 1.225 * 9.0 / (2.0 * mode.mass);
    let damping: Vec<f64> = (0..=60).map(|k| xi(3.0 + 0.1 * k as f64)).collect();
    let study = Bridge::new(vec![mode.clone()], damping, Limit::Metres(0.3))
        .unwrap()
        .assess(&models, &air, &s)
        .unwrap();
    let req = study.rows[0].damping_required.unwrap();
    // H̄ of Ur 8 is at least its value at the top, 6, over the whole span at a = 0.05.
    assert!(req >= xi(6.0) * (1.0 - 1e-9), "{req} against {}", xi(6.0));
    for r in &study.rows {
        let known = !matches!(r.tail, Tail::AboveRange { .. });
        assert_eq!(known, r.damping >= req, "{req}: {r:?}");
    }
}

#[test]
fn a_df_model_below_the_level_over_the_family_s_data_knows_no_peak_below_them() {
    // Both curves start at A = 0.01 (at 10 and 8) and fall: at level 12 each is below it over
    // all its data, so any steady amplitude lies below 0.01 (not known), not "no VIV".
    let s = Section::new(12.0, 3.0).unwrap();
    let air = Air::new(1.225).unwrap();
    let family = straight_family(&[(8.0, 0.01, 0.05, 10.0), (9.0, 0.01, 0.05, 8.0)]);
    assert_eq!(family.known_from(), 0.01);
    let models = Models::build(&AeroData::from_family(family), &s).unwrap();
    let sweep = sectional::sweep(&models, &s, &[s.scruton_at_level(12.0)]).unwrap();
    let r = &sweep.rows[0];
    assert_eq!(
        (r.amax_df, r.ur_peak, r.df_tail),
        (None, None, Some(Tail::BelowRange { lo: 0.01 })),
        "{r:?}"
    );
    assert_eq!(Counts::of(&sweep.rows).df_below, 1);
    assert!(
        sweep.warnings.iter().any(|w| w.contains("DF model below")),
        "{:?}",
        sweep.warnings
    );
    // A bridge mode at the same level: the span averages hold each curve at its first value
    // below its data, so H̄ ≤ 10 < 12 at every a; the DF row says the same.
    let girder = crate::modes::girder::Girder::new(vec![80.0], &[2.0e11], &[2.0e4], 0.0).unwrap();
    let mode = BridgeMode::from_girder(&girder, 1).unwrap();
    let xi = 12.0 * 1.225 * 9.0 / (2.0 * mode.mass);
    let study = Bridge::new(vec![mode], vec![xi, 0.75 * xi], Limit::Code)
        .unwrap()
        .assess(&models, &air, &s)
        .unwrap();
    let r = &study.rows[0];
    assert_eq!(
        (r.amax_df, r.lambda_df, r.amax_rigid_df, r.df_tail),
        (None, None, None, Some(Tail::BelowRange { lo: 0.01 })),
        "{r:?}"
    );
    // Level 9 is within the data: a number, settled.
    let r = &study.rows[1];
    assert!(r.amax_df.is_some_and(|a| a > 0.01 && a < 0.05), "{r:?}");
    assert_eq!(r.df_tail, Some(Tail::Settles));
}

#[test]
fn no_damping_is_required_of_a_limit_below_the_data_of_a_held_envelope() {
    // The peaks' smallest amplitude is 0.013 (y = 0.039 m on D = 3 m): a 0.02 m limit
    // (A = 0.0067) is below the data, where the held envelope knows no peak. No damping is
    // known to meet it: none is required (a number would be met only by a peak the rows call
    // "< data"), and a warning says why; Eq. 12 used as it is below the data gives one.
    let s = Section::new(12.0, 3.0).unwrap();
    let air = Air::new(1.225).unwrap();
    let girder = crate::modes::girder::Girder::new(vec![80.0], &[2.0e11], &[2.0e4], 0.0).unwrap();
    let mode = BridgeMode::from_girder(&girder, 1).unwrap();
    let xi = |sc: f64| sc * 1.225 * 12.0 * 3.0 / (4.0 * std::f64::consts::PI * mode.mass);
    let models = Models::build(&AeroData::from_peaks(PEAKS.to_vec()), &s).unwrap();
    let damping = vec![xi(5.0), xi(40.0), xi(80.0)];
    for (rule, required) in [(BelowData::Hold, false), (BelowData::Extrapolate, true)] {
        let study = Bridge::new(vec![mode.clone()], damping.clone(), Limit::Metres(0.02))
            .unwrap()
            .with_below_data(rule)
            .assess(&models, &air, &s)
            .unwrap();
        assert_eq!(
            study.rows[0].damping_required.is_some(),
            required,
            "{rule:?}"
        );
        assert_eq!(
            study
                .warnings
                .iter()
                .any(|w| w.contains("no damping is known")),
            !required,
            "{:?}",
            study.warnings
        );
        // Held, no row passes (the largest damping's peak is below the data, not known);
        // as it is, Eq. 12 extrapolated below the data passes at Sc = 80, flagged.
        let last = &study.rows[2];
        if required {
            assert_eq!((last.passes, last.extrapolated), (Some(true), true));
        } else {
            assert!(study.rows.iter().all(|r| r.passes != Some(true)));
        }
    }
}

#[test]
fn the_df_maximum_is_not_known_while_a_curve_is_excited_where_its_data_end() {
    // Ur 8 from 12 at A = 0.01 to 10 at 0.03 (its end), Ur 9 from 11.5 to 7.5 at 0.05. At
    // level 9, Ur 9 settles at 0.035 (11.5 − 100 (A − 0.01) = 9), beyond the end of Ur 8,
    // which is still at 10 > 9 there: its steady amplitude, above 0.03, may be the larger.
    let s = section();
    let family = straight_family(&[(8.0, 0.01, 0.03, 12.0), (9.0, 0.01, 0.05, 11.5)]);
    let solvers = crate::response::rigid::family_solvers(&family).unwrap();
    let (i, p) = crate::response::rigid::largest_peak(&solvers, 9.0).unwrap();
    assert_eq!(
        (i, p.tail, p.extrapolated),
        (0, Tail::AboveRange { hi: 0.03 }, true)
    );
    assert!((p.amplitude - 0.035).abs() < 1e-12, "{p:?}");
    let d = crate::response::rigid::describing_function(&solvers, 9.0);
    assert_eq!(d.peak, p);
    let models = Models::build(&AeroData::from_family(family), &s).unwrap();
    let r = &sectional::sweep(&models, &s, &[s.scruton_at_level(9.0)])
        .unwrap()
        .rows[0];
    assert_eq!((r.amax_df, r.ur_peak), (None, None), "{r:?}");
    assert_eq!(r.df_tail, Some(Tail::AboveRange { hi: 0.03 }));
    // At level 10.5 Ur 8 settles within its data (at 0.025) and is known; Ur 9 settles at
    // 0.02: the maximum is Ur 8's.
    let (i, p) = crate::response::rigid::largest_peak(&solvers, 10.5).unwrap();
    assert_eq!((i, p.tail), (0, Tail::Settles));
    assert!((p.amplitude - 0.025).abs() < 1e-12, "{p:?}");
}

#[test]
fn the_measured_boundary_of_a_family_is_the_maximum_over_its_curves() {
    use crate::aero::AeroDamping;
    // Ur 8: 40 − 800 A and Ur 9: 26 − 200 A on A = 0.01 … 0.04 cross at A = 0.02333 (between
    // grid points): PCHIP through the boundary's grid points alone dips below the maximum
    // there. With fit = "none" the envelope's rigid peak is the DF model's, the maximum over
    // Ur of the closed-form roots.
    let s = section();
    let a: Vec<f64> = (0..7).map(|k| 0.01 + 0.005 * k as f64).collect();
    let curve = |ur: f64, h0: f64, slope: f64| {
        let h = a.iter().map(|x| h0 - slope * x).collect();
        crate::aero::Curve::new(ur, a.clone(), h).unwrap()
    };
    let family =
        crate::aero::Family::new(vec![curve(8.0, 40.0, 800.0), curve(9.0, 26.0, 200.0)]).unwrap();
    let upper = crate::aero::UpperEnvelope::new(family.clone());
    let models = boundary_models(AeroData::from_family(family), &s);
    let (model, _) = models.envelope.as_ref().unwrap();
    for k in 0..=3000 {
        let x = 0.01 + 0.03 * k as f64 / 3000.0;
        let (b, e) = (model.h1(x), upper.h1(x));
        assert!(
            b >= e - 1e-9 * e.abs().max(1.0),
            "at A = {x}: {b} below {e}"
        );
    }
    for level in [24.0, 22.0, 21.4, 20.0, 19.0] {
        let want = ((40.0 - level) / 800.0f64).max((26.0 - level) / 200.0);
        let r = &sectional::sweep(&models, &s, &[s.scruton_at_level(level)])
            .unwrap()
            .rows[0];
        assert!((r.amax.unwrap() - want).abs() < 1e-9, "{level}: {r:?}");
        assert!((r.amax_df.unwrap() - want).abs() < 1e-9, "{level}: {r:?}");
    }
}

#[test]
fn the_measured_boundary_does_not_rise_above_a_curve_that_starts_or_ends_beside_it() {
    // Next to a curve whose data start or end inside the range, PCHIP through the grid points
    // overshoots the maximum over the curves (its slopes blend the join's): the boundary now
    // follows the curve on top from above as well. Ur 8 (0.02, 7)–(0.04, 3) over Ur 9
    // (0.01, 5)–(0.05, 1): at level 6, Ur 8's root 0.025; Ur 8 (0.005, 9)–(0.01, 8) beside
    // Ur 9 from 0.02: at level 8.5, 0.0075.
    let s = section();
    let family = |rows: &[(f64, &[(f64, f64)])]| {
        let curves = rows
            .iter()
            .map(|(ur, p)| {
                let (a, h) = p.iter().copied().unzip();
                crate::aero::Curve::new(*ur, a, h).unwrap()
            })
            .collect();
        crate::aero::Family::new(curves).unwrap()
    };
    for (fam, level, want) in [
        (
            family(&[
                (8.0, &[(0.02, 7.0), (0.04, 3.0)]),
                (9.0, &[(0.01, 5.0), (0.03, 3.0), (0.05, 1.0)]),
            ]),
            6.0,
            0.025,
        ),
        (
            family(&[
                (8.0, &[(0.005, 9.0), (0.01, 8.0)]),
                (9.0, &[(0.02, 5.0), (0.03, 3.0), (0.05, 1.0)]),
            ]),
            8.5,
            0.0075,
        ),
    ] {
        let models = boundary_models(AeroData::from_family(fam), &s);
        let r = &sectional::sweep(&models, &s, &[s.scruton_at_level(level)])
            .unwrap()
            .rows[0];
        assert!((r.amax.unwrap() - want).abs() < 1e-9, "{level}: {r:?}");
        assert_eq!(r.tail, Tail::Settles);
    }
}

#[test]
fn a_measured_peak_fills_a_gap_and_the_comparison_reads_the_boundary_as_the_rows_do() {
    // Ur 8 (0.01, 8)–(0.03, 4) ends above Ur 9 (0.01, 5)–(0.05, 1); a measured peak (A = 0.04
    // at level 3.5) is a point of the envelope between them: no gap there, and the boundary
    // passes through it.
    let s = section();
    let a8 = [0.01, 0.02, 0.03];
    let a9 = [0.01, 0.03, 0.05];
    let family = crate::aero::Family::new(vec![
        crate::aero::Curve::new(8.0, a8.to_vec(), vec![8.0, 6.0, 4.0]).unwrap(),
        crate::aero::Curve::new(9.0, a9.to_vec(), vec![5.0, 3.0, 1.0]).unwrap(),
    ])
    .unwrap();
    let sc = s.scruton_at_level(3.5);
    let with_peak = boundary_models(
        AeroData {
            family: Some(family.clone()),
            peaks: Some(PeakData {
                rows: vec![(sc, 0.04)],
                ur: None,
            }),
            ..AeroData::default()
        },
        &s,
    );
    assert!(with_peak.boundary_gaps().is_empty());
    let c = sectional::compare(&with_peak, &s, &[(sc, 0.04)], None).unwrap();
    assert!((c[0].amax.unwrap() - 0.04).abs() < 1e-12, "{c:?}");
    // Without it, the join is a gap: the comparison, like the row, knows no peak there.
    let alone = boundary_models(AeroData::from_family(family), &s);
    assert_eq!(alone.boundary_gaps(), vec![(0.03, 0.05)]);
    let c = sectional::compare(&alone, &s, &[(sc, 0.04)], None).unwrap();
    let row = &sectional::sweep(&alone, &s, &[sc]).unwrap().rows[0];
    assert_eq!((c[0].amax, c[0].error), (None, None), "{c:?}");
    assert_eq!(row.tail, Tail::AboveRange { hi: 0.03 });
}

/// The frequency of a mode given in Hz comes back as given, not as ω/2π's last-digit noise;
/// any ω gives a frequency within an ulp or two of ω/2π whose 2π·f is ω.
#[test]
fn a_frequency_given_in_hz_comes_back_as_given() {
    use super::bridge::frequency_of;
    use std::f64::consts::PI;
    for f in [0.379, 0.2, 1.0, 7.88, 0.134, 123.456] {
        assert_eq!(frequency_of(2.0 * PI * f), f);
    }
    assert_eq!((2.0 * PI * 0.379) / (2.0 * PI), 0.37900000000000006);
    for omega in [1.245, 0.8421, 49.5, 1e-3] {
        let f = frequency_of(omega);
        assert!(
            (f - omega / (2.0 * PI)).abs() <= 4.0 * f64::EPSILON * f,
            "{omega}"
        );
    }
}

/// A curve below the one on top whose data end while it is still above the level (Ur 8.6:
/// 7 → 6 up to A = 0.02) leaves the maximum over Ur not known, though the boundary settles
/// on the top curve (Ur 9: 12 → 7 up to 0.06): the boundary's peak says so, as the DF
/// model's does (it printed a settled peak beside the DF's "> data"; review helper-12).
#[test]
fn a_lower_curve_still_excited_where_it_ends_leaves_the_boundary_not_known() {
    let s = section();
    let family = straight_family(&[(8.6, 0.01, 0.02, 7.0), (9.0, 0.01, 0.06, 12.0)]);
    let models = boundary_models(
        AeroData {
            family: Some(family),
            ..AeroData::default()
        },
        &s,
    );
    assert!(models.boundary_gaps().is_empty());
    assert_eq!(models.curve_ends().len(), 2);
    let sc = |level: f64| s.scruton_at_level(level);
    let sweep = sectional::sweep(&models, &s, &[sc(6.5), sc(5.5), sc(9.0)]).unwrap();
    // Level 6.5: Ur 9 (7 where it ends) crosses it at A = 0.065, beyond its data; level
    // 5.5: both curves are above it where they end. Both models say "above the data".
    for r in &sweep.rows[..2] {
        assert!(matches!(r.tail, Tail::AboveRange { .. }), "{r:?}");
        assert!(matches!(r.df_tail, Some(Tail::AboveRange { .. })), "{r:?}");
    }
    // Level 9: Ur 9's root at A = 0.04 within its data, Ur 8.6 below 9 all along its data
    // (7 at most): both known, and equal.
    let r = &sweep.rows[2];
    assert_eq!(r.tail, Tail::Settles, "{r:?}");
    assert!((r.amax.unwrap() - 0.04).abs() < 1e-9, "{r:?}");
    assert!((r.amax_df.unwrap() - 0.04).abs() < 1e-9, "{r:?}");
    // Ur 8.6 there is below the level over all its data: its lock-in point is "< data"
    // (any steady amplitude below its first, 0.01), not a 0 of no VIV.
    let l = &r.lock_in.as_ref().unwrap()[0];
    assert_eq!(
        (l.ur, l.peak, l.tail),
        (8.6, None, Tail::BelowRange { lo: 0.01 })
    );
    // Level 6.6 with Ur 9 measured further (to 0.08): its root at 0.064 is within its data,
    // but Ur 8.6 ends at 6 < 6.6: known. At 5.9 Ur 8.6 ends above the level: not known,
    // where the boundary alone settles at 0.071.
    let family = straight_family(&[(8.6, 0.01, 0.02, 7.0), (9.0, 0.01, 0.08, 12.0)]);
    let models = boundary_models(
        AeroData {
            family: Some(family),
            ..AeroData::default()
        },
        &s,
    );
    let sweep = sectional::sweep(&models, &s, &[sc(6.6), sc(5.9)]).unwrap();
    let (known, unknown) = (&sweep.rows[0], &sweep.rows[1]);
    assert_eq!(known.tail, Tail::Settles, "{known:?}");
    assert!((known.amax.unwrap() - 0.064).abs() < 1e-9, "{known:?}");
    assert_eq!(known.df_tail, Some(Tail::Settles));
    assert_eq!(unknown.tail, Tail::AboveRange { hi: 0.02 }, "{unknown:?}");
    assert!((unknown.amax.unwrap() - 0.071).abs() < 1e-9, "{unknown:?}");
    assert!(unknown.extrapolated);
    assert_eq!(unknown.df_tail, Some(Tail::AboveRange { hi: 0.02 }));
    // The verdict's range of Sc known from the data starts where Ur 8.6 ends (level 6), not
    // where the boundary's data end (Ur 9 at 5).
    let [lo, _] = super::verdict::scruton_within_data(&models, &s).unwrap();
    assert!((lo - sc(6.0)).abs() < 1e-9 * sc(6.0), "{lo} vs {}", sc(6.0));
}

#[test]
fn a_curve_below_the_level_whose_data_start_above_the_df_peak_brackets_it() {
    // Ur 8 settles at A = 0.02 at level 10 (H1* = 30 − 1000 A); Ur 9 is measured from
    // A = 0.05 only and is below 10 there: its steady state, if any, lies below 0.05.
    use crate::aero::{Curve, Family};
    let low = Curve::new(8.0, vec![0.005, 0.04], vec![25.0, -10.0]).unwrap();
    let late = Curve::new(9.0, vec![0.05, 0.08], vec![6.0, 2.0]).unwrap();
    let s = section();
    let aero = AeroData::from_family(Family::new(vec![low, late]).unwrap());
    let models = Models::build(&aero, &s).unwrap();
    let sc = 10.0 / s.damping_level(1.0);
    let sweep = sectional::sweep(&models, &s, &[sc]).unwrap();
    let r = &sweep.rows[0];
    assert!((r.amax_df.unwrap() - 0.02).abs() < 1e-9, "{r:?}");
    assert_eq!(r.df_bracket, Some([r.amax_df.unwrap(), 0.05]));
    assert!(sweep
        .warnings
        .iter()
        .any(|w| w.contains("known only within a bracket")));
    // At a level the late curve exceeds over its data, no bracket: it settles within them.
    let sc = 4.0 / s.damping_level(1.0);
    let r = &sectional::sweep(&models, &s, &[sc]).unwrap().rows[0];
    assert_eq!(r.df_bracket, None, "{r:?}");
}
