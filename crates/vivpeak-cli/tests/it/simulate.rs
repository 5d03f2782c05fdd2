//! `vivpeak simulate` end to end: the real binary in a temporary directory.

use crate::util::run_in as vivpeak;
use std::path::{Path, PathBuf};

const BASE: &str = r#"
[air]
density = 1.22

[section]
width = 0.3
depth = 0.075

[aero.envelope]
p0 = -0.8
terms = [{ p = 45.0, c = 0.012 }, { p = 9.0, c = 0.05 }]

[aero.vdp]
h0 = 30.0
epsilon = 1000.0

[simulate]
scruton = 21.7
mass = 7.19
omega = 49.5
initial_amplitude = 0.001
duration = 100.0
"#;

fn write_case(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("case.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn json(dir: &Path, text: &str) -> serde_json::Value {
    write_case(dir, text);
    let r = vivpeak(dir, &["simulate", "case.toml", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    serde_json::from_str(&r.stdout).unwrap()
}

/// The Eq. 12 envelope's steady amplitude at the case's damping level, by bisection here
/// (independent of the library's solver): H1* falls monotonically through the level.
fn envelope_amplitude(level: f64) -> f64 {
    let h = |a: f64| -0.8 + 45.0 * (-a / 0.012f64).exp() + 9.0 * (-a / 0.05f64).exp();
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if h(m) > level {
            lo = m
        } else {
            hi = m
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn json_has_the_contract_keys_and_the_record_matches_harmonic_balance() {
    let dir = tempfile::tempdir().unwrap();
    let v = json(dir.path(), BASE);
    let s = &v["simulation"];
    for k in [
        "steady_amplitude",
        "steps",
        "duration",
        "algebraic_amplitude",
        "dt",
        "model",
        "drift",
        "settled",
    ] {
        assert!(!s[k].is_null(), "missing {k}: {v}");
    }
    assert_eq!(s["model"], "envelope");
    assert_eq!(s["duration"], 100.0);
    // Level = Sc·B/(2πD).
    let level = 21.7 * 0.3 / (2.0 * std::f64::consts::PI * 0.075);
    let expected = envelope_amplitude(level);
    let got = s["steady_amplitude"].as_f64().unwrap();
    assert!((got / expected - 1.0).abs() < 5e-3, "{got} vs {expected}");
    let alg = s["algebraic_amplitude"].as_f64().unwrap();
    assert!((alg / expected - 1.0).abs() < 1e-9);
    assert_eq!(s["settled"], true);
    // Steps: 64 per period by default.
    let steps = s["steps"].as_u64().unwrap() as f64;
    let per_period = 2.0 * std::f64::consts::PI / 49.5;
    assert!((steps - (100.0 / per_period * 64.0).ceil()).abs() <= 1.0);
}

#[test]
fn van_der_pol_from_rest_and_from_above_reaches_its_closed_form() {
    let dir = tempfile::tempdir().unwrap();
    let level = 21.7 * 0.3 / (2.0 * std::f64::consts::PI * 0.075);
    let closed = 2.0 * ((1.0 - level / 30.0) / 1000.0f64).sqrt();
    for a0 in ["0.001", "0.1"] {
        let text = BASE
            .replace(
                "initial_amplitude = 0.001",
                &format!("initial_amplitude = {a0}\nmodel = \"vdp\""),
            )
            .replace("duration = 100.0", "duration = 300.0");
        let v = json(dir.path(), &text);
        let got = v["simulation"]["steady_amplitude"].as_f64().unwrap();
        assert!(
            (got / closed - 1.0).abs() < 5e-3,
            "from {a0}: {got} vs {closed}"
        );
    }
}

#[test]
fn the_series_is_written_whole_with_its_header() {
    let dir = tempfile::tempdir().unwrap();
    let text = BASE.replace(
        "duration = 100.0",
        "duration = 10.0\noutput_interval = 0.01",
    );
    write_case(dir.path(), &text);
    let r = vivpeak(
        dir.path(),
        &["simulate", "case.toml", "--json", "--out", "series.csv"],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let csv = std::fs::read_to_string(dir.path().join("series.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t,y,v"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(
        rows.len() as u64,
        v["simulation"]["samples"].as_u64().unwrap()
    );
    assert_eq!(rows[0], vec![0.0, 0.001 * 0.075, 0.0]);
    // Rows every ≈ 0.01 s (a whole number of steps), up to the end.
    let dt = rows[1][0] - rows[0][0];
    assert!((dt - 0.01).abs() < 0.5 * v["simulation"]["dt"].as_f64().unwrap());
    assert!((rows.last().unwrap()[0] - 10.0).abs() < dt);
    assert!(rows
        .iter()
        .all(|r| r.len() == 3 && r.iter().all(|x| x.is_finite())));
    // The energy-like amplitude of the last row matches the JSON's final amplitude.
    let last = rows.last().unwrap();
    let a = (last[1].powi(2) + (last[2] / 49.5).powi(2)).sqrt() / 0.075;
    let fin = v["simulation"]["final_amplitude"].as_f64().unwrap();
    if (last[0] - 10.0).abs() < 1e-9 {
        assert!((a / fin - 1.0).abs() < 1e-9);
    }
    assert_eq!(v["simulation"]["series"], "series.csv");
    // Only the series file is left behind (no temporary file).
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn records_with_noise_and_buffeting_are_reproducible_from_the_seed() {
    let dir = tempfile::tempdir().unwrap();
    let text = |seed: u32| {
        BASE.replace(
            "duration = 100.0",
            &format!("duration = 5.0\nnoise = 0.0005\nbuffeting = 0.05\nbuffeting_time = 0.1\nlift = 0.02\nur = 8.0\nh4 = 1.0\nseed = {seed}"),
        )
        .replace("depth = 0.075", "depth = 0.075\nstrouhal = 0.125")
    };
    let series = |seed| {
        write_case(dir.path(), &text(seed));
        let r = vivpeak(dir.path(), &["simulate", "case.toml", "--out", "s.csv"]);
        assert_eq!(r.code, 0, "{}", r.stderr);
        assert!(
            crate::util::joined(&r.stderr)
                .contains("algebraic amplitude beside the record ignores them"),
            "{}",
            r.stderr
        );
        std::fs::read_to_string(dir.path().join("s.csv")).unwrap()
    };
    let (a, b, c) = (series(7), series(7), series(8));
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn text_output_shows_both_amplitudes() {
    let dir = tempfile::tempdir().unwrap();
    write_case(dir.path(), BASE);
    let r = vivpeak(dir.path(), &["simulate", "case.toml"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stdout.contains("steady amplitude (record)"),
        "{}",
        r.stdout
    );
    assert!(r.stdout.contains("steady amplitude (algebra)"));
}

#[test]
fn bad_simulate_tables_are_refused_with_the_line_and_the_key() {
    let dir = tempfile::tempdir().unwrap();
    // (replace this, with that, the message must contain, on line)
    let line_of =
        |text: &str, needle: &str| text.lines().position(|l| l.contains(needle)).map(|i| i + 1);
    let cases: &[(&str, &str, &str, Option<&str>)] = &[
        ("duration = 100.0\n", "", "missing key `duration`", None),
        (
            "scruton = 21.7",
            "scruton = -2",
            "[simulate] scruton: must be a positive number",
            Some("scruton = -2"),
        ),
        (
            "duration = 100.0",
            "durration = 100.0",
            "did you mean `duration`",
            Some("durration"),
        ),
        (
            "omega = 49.5",
            "omega = 49.5\nfrequency = 7.88",
            "not both",
            Some("omega = 49.5"),
        ),
        (
            "omega = 49.5",
            "",
            "missing key `omega` (rad/s) or `frequency` (Hz)",
            None,
        ),
        (
            "duration = 100.0",
            "duration = 100.0\ndt = 0.05",
            "too coarse",
            Some("dt = 0.05"),
        ),
        (
            "duration = 100.0",
            "duration = 1e9",
            "more than",
            Some("duration = 1e9"),
        ),
        (
            "duration = 100.0",
            "duration = \"long\"",
            "[simulate] duration: must be a finite number",
            Some("duration = \"long\""),
        ),
        (
            "duration = 100.0",
            "duration = 100.0\nmodel = \"bogus\"",
            "must be \"envelope\", \"vdp\", \"upper\"",
            Some("model ="),
        ),
        (
            "duration = 100.0",
            "duration = 100.0\nmodel = \"ur:8\"",
            "has no family",
            Some("model ="),
        ),
        (
            "scruton = 21.7",
            "mode = \"mode 1\"\ndamping = 0.002",
            "has no [bridge]",
            Some("mode ="),
        ),
        (
            "scruton = 21.7",
            "mode = \"mode 1\"",
            "needs `damping`",
            Some("mode ="),
        ),
        (
            "scruton = 21.7",
            "mode = \"mode 1\"\ndamping = 2",
            "2 is a damping ratio of 200 %: a ratio, not a percentage",
            Some("damping ="),
        ),
        (
            "scruton = 21.7",
            "damping = 0.002",
            "damping goes with `mode`",
            Some("damping ="),
        ),
        (
            "duration = 100.0",
            "duration = 100.0\nlift = 0.1\nur = 8",
            "needs `strouhal` in [section]",
            Some("lift ="),
        ),
        (
            "duration = 100.0",
            "duration = 100.0\nlift = 0.1",
            "give `wind_speed` (m/s) or `ur`",
            Some("lift ="),
        ),
        (
            "duration = 100.0",
            "duration = 100.0\nbuffeting = 0.1",
            "needs `buffeting_time`",
            Some("buffeting ="),
        ),
        (
            "initial_amplitude = 0.001",
            "initial_amplitude = 0",
            "exact rest stays at rest",
            Some("initial_amplitude"),
        ),
        (
            "duration = 100.0",
            "duration = 100.0\nseed = -1",
            "whole number",
            Some("seed ="),
        ),
        (
            "duration = 100.0",
            "duration = 100.0\nseed = 1.5",
            "whole number",
            Some("seed ="),
        ),
        (
            "duration = 100.0",
            "duration = 100.0\nh4 = 1e6",
            "leaves no stiffness",
            Some("h4 ="),
        ),
        (
            "duration = 100.0",
            "duration = 100.0\noutside = \"maybe\"",
            "\"stop\" or \"hold\"",
            Some("outside ="),
        ),
        (
            "duration = 100.0",
            "duration = 100.0\noutput_interval = 1e-6",
            "shorter than the time step",
            Some("output_interval"),
        ),
        ("mass = 7.19", "mass = 0.0001", "ξ0", Some("scruton =")),
    ];
    for (from, to, message, at) in cases {
        let text = BASE.replacen(from, to, 1);
        assert_ne!(text, BASE, "{from}");
        write_case(dir.path(), &text);
        let r = vivpeak(dir.path(), &["simulate", "case.toml"]);
        assert_eq!(r.code, 2, "{to}: {}", r.stdout);
        assert!(r.stderr.contains(message), "{to}: {}", r.stderr);
        assert!(r.stderr.contains("case.toml"), "{}", r.stderr);
        assert!(!r.stderr.contains("panicked"), "{}", r.stderr);
        if let Some(needle) = at {
            let n = line_of(&text, needle).unwrap();
            assert!(
                r.stderr.contains(&format!("line {n}:")),
                "{to}: wanted line {n}: {}",
                r.stderr
            );
        }
    }
}

#[test]
fn a_case_without_simulate_says_what_it_needs() {
    let dir = tempfile::tempdir().unwrap();
    let text = &BASE[..BASE.find("[simulate]").unwrap()];
    write_case(dir.path(), text);
    let r = vivpeak(dir.path(), &["simulate", "case.toml"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("[simulate]: missing table"),
        "{}",
        r.stderr
    );
}

#[test]
fn a_run_that_fails_leaves_no_series_behind() {
    let dir = tempfile::tempdir().unwrap();
    // A family curve with data from A = 0.002 only, and a start below it.
    let mut fam = String::from("ur,amplitude,h1\n");
    for i in 0..40 {
        let a = 0.002 + 0.002 * i as f64;
        fam.push_str(&format!("8.0,{a},{}\n", 50.0 * (-a / 0.015f64).exp() - 0.5));
    }
    std::fs::write(dir.path().join("family.csv"), fam).unwrap();
    let text = BASE
        .replace(
            "[aero.envelope]",
            "[aero]\nfamily = \"family.csv\"\n\n[aero.envelope]",
        )
        .replace("duration = 100.0", "duration = 100.0\nmodel = \"ur:8\"");
    write_case(dir.path(), &text);
    let r = vivpeak(dir.path(), &["simulate", "case.toml", "--out", "s.csv"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("left the model's range"), "{}", r.stderr);
    assert!(
        r.stderr.contains(&format!(
            "line {}:",
            text.lines().position(|l| l.contains("model =")).unwrap() + 1
        )),
        "{}",
        r.stderr
    );
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    // Holding H1* at the curve's end value instead: it runs, and says so.
    let held = text.replace("model = \"ur:8\"", "model = \"ur:8\"\noutside = \"hold\"");
    write_case(dir.path(), &held);
    let r = vivpeak(dir.path(), &["simulate", "case.toml", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stderr.contains("left the model's range"), "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert!(v["simulation"]["outside"]["time_outside"].as_f64().unwrap() > 0.0);
    let (got, alg) = (
        v["simulation"]["steady_amplitude"].as_f64().unwrap(),
        v["simulation"]["algebraic_amplitude"].as_f64().unwrap(),
    );
    assert!((got / alg - 1.0).abs() < 5e-3, "{got} vs {alg}");
    assert_eq!(v["simulation"]["model"], "ur:8");
    // The family's exact upper boundary (one curve here: the same curve).
    let upper = held.replace("model = \"ur:8\"", "model = \"upper\"");
    write_case(dir.path(), &upper);
    let r = vivpeak(dir.path(), &["simulate", "case.toml", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let u: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(u["simulation"]["model"], "upper");
    assert_eq!(
        u["simulation"]["steady_amplitude"],
        v["simulation"]["steady_amplitude"]
    );
    // An output directory that does not exist: a clear error.
    write_case(
        dir.path(),
        &BASE.replace("duration = 100.0", "duration = 1.0"),
    );
    let r = vivpeak(
        dir.path(),
        &["simulate", "case.toml", "--out", "no/such/dir/s.csv"],
    );
    assert_eq!(r.code, 2);
    assert!(
        r.stderr
            .contains("cannot write: there is no folder no/such/dir"),
        "{}",
        r.stderr
    );
}

#[test]
fn the_adaptive_check_agrees_with_the_rk4_record() {
    let dir = tempfile::tempdir().unwrap();
    let v = json(
        dir.path(),
        &BASE.replace("duration = 100.0", "duration = 60.0\ncheck = true"),
    );
    let s = &v["simulation"];
    let c = &s["check"];
    assert!(c["accepted"].as_u64().unwrap() > 0, "{v}");
    // RK4 at 64 steps per period vs Dormand–Prince at 1e-10: the difference is RK4's
    // numerical damping, which the report estimates beforehand (same sign, same order).
    let diff = c["relative_difference"].as_f64().unwrap();
    let bias = s["rk4_bias"].as_f64().unwrap();
    assert!(
        diff.abs() < 1e-4 && diff < 0.0 && bias < 0.0,
        "{diff} {bias}"
    );
    assert!(diff / bias > 0.2 && diff / bias < 5.0, "{diff} {bias}");
    // The adaptive record lands on harmonic balance.
    let alg = s["algebraic_amplitude"].as_f64().unwrap();
    assert!((c["steady_amplitude"].as_f64().unwrap() / alg - 1.0).abs() < 1e-6);
    // Without the key, no check.
    let v = json(dir.path(), BASE);
    assert!(v["simulation"]["check"].is_null());
    write_case(
        dir.path(),
        &BASE.replace("duration = 100.0", "duration = 60.0\ncheck = 1"),
    );
    let r = vivpeak(dir.path(), &["simulate", "case.toml"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("[simulate] check: must be true or false"),
        "{}",
        r.stderr
    );
}

/// A record written by `simulate --out` (columns t,y,v) is a record `[[aero.signal]]`
/// takes (its v column was refused as unknown), and identifying it gives back the H1* that
/// drove it: the identification inverts the simulation.
#[test]
fn a_simulated_record_identifies_the_h1_that_made_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let sim = BASE.replace("duration = 100.0", "duration = 30.0");
    write_case(d, &sim);
    let r = vivpeak(
        d,
        &[
            "simulate",
            "case.toml",
            "--json",
            "--out",
            "rec.csv",
            "--quiet",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let s: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let damping = s["simulation"]["damping"].as_f64().unwrap();
    assert!(std::fs::read_to_string(d.join("rec.csv"))
        .unwrap()
        .starts_with("t,y,v\n"));
    write_case(
        d,
        &format!(
            "[air]\ndensity = 1.22\n[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\nterms = 1\n[[aero.signal]]\nfile = \"rec.csv\"\nur = 8.0\nmass = 7.19\nomega = 49.5\ndamping = {damping:e}\nkind = \"grow\"\nbootstrap = 0\n"
        ),
    );
    let r = vivpeak(d, &["run", "case.toml", "--json", "--quiet"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let rows = v["identified"].as_array().unwrap();
    assert!(rows.len() >= 10, "{rows:?}");
    let h = |a: f64| -0.8 + 45.0 * (-a / 0.012f64).exp() + 9.0 * (-a / 0.05f64).exp();
    for r in rows {
        let (a, h1) = (r["amplitude"].as_f64().unwrap(), r["h1"].as_f64().unwrap());
        assert!(
            (h1 - h(a)).abs() < 0.02 * h(a).abs() + 0.05,
            "A = {a}: {h1} vs {}",
            h(a)
        );
    }
}
