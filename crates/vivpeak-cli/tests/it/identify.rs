//! `[[aero.signal]]` from the command line: identification of H1* from records, its JSON,
//! and bad records refused with messages that name the file and the line or key.
//!
//! `cargo test -p vivpeak-cli --test it -- --ignored write_example_records` regenerates the synthetic
//! records of `examples/identification/` (see its SOURCE.md).

use crate::util::vivpeak;
use std::f64::consts::PI;
use std::path::Path;
use vivpeak::aero::{AeroDamping, Envelope, Term};
use vivpeak::identify::synthetic::{add_white_noise, Eq8};
use vivpeak::response::SteadySolver;

const MASS: f64 = 7.3;
const OMEGA: f64 = 49.5;
const RHO: f64 = 1.22;
const D: f64 = 0.075;
const B: f64 = 0.3;

/// The known H1*(A) at Ur = 8.14 of the example (an Eq. 12 curve).
fn truth_814() -> Envelope {
    Envelope::new(
        -4.0,
        vec![Term { p: 30.0, c: 0.015 }, Term { p: 10.0, c: 0.05 }],
    )
    .unwrap()
}

/// The known H1*(A) at Ur = 9.0.
fn truth_900() -> Envelope {
    Envelope::new(
        -3.0,
        vec![Term { p: 22.0, c: 0.02 }, Term { p: 6.0, c: 0.06 }],
    )
    .unwrap()
}

/// Amplitude-dependent still-air damping of the Ur = 9.0 tests.
fn xi_still(a: f64) -> f64 {
    0.0035 + 0.02 * a
}

fn eq8(xi0: f64) -> Eq8 {
    Eq8 {
        mass: MASS,
        omega: OMEGA,
        damping: xi0,
        density: RHO,
        depth: D,
    }
}

fn level(xi0: f64) -> f64 {
    2.0 * MASS * xi0 / (RHO * D * D)
}

/// A record as CSV text, its values in full.
fn record_csv(t: &[f64], y: &[f64]) -> String {
    let mut s = String::from("t,y\n");
    for (a, b) in t.iter().zip(y) {
        s.push_str(&format!("{a},{b}\n"));
    }
    s
}

fn write_csv(path: &Path, t: &[f64], y: &[f64]) {
    let mut s = String::from("t,y\n");
    for (a, b) in t.iter().zip(y) {
        s.push_str(&format!("{a:.2},{b:.4e}\n"));
    }
    std::fs::write(path, s).unwrap();
}

/// Writes the records of a case like the example into `dir`: 100 Hz, white noise of 1 % of
/// the steady amplitude.
fn write_records(dir: &Path) {
    let fs = 100.0;
    let noisy =
        |xi0: f64, h: &Envelope, xi: Option<&dyn Fn(f64) -> f64>, a0: f64, dur: f64, seed: u64| {
            let (t, mut y) = eq8(xi0).simulate(|a| h.h1(a), xi, a0, dur, fs);
            let a_s = SteadySolver::new(h)
                .unwrap()
                .peak(level(xi.map_or(xi0, |f| f(0.02))))
                .amplitude;
            add_white_noise(&mut y, 0.01 * a_s * D, seed);
            (t, y)
        };
    let h = truth_814();
    let (t, y) = noisy(0.005, &h, None, 0.045, 25.0, 1);
    write_csv(&dir.join("decay-8.14.csv"), &t, &y);
    let (t, y) = noisy(0.003, &h, None, 0.002, 25.0, 2);
    write_csv(&dir.join("grow-8.14.csv"), &t, &y);
    let zero = Envelope::new(0.0, vec![]).unwrap();
    let (t, y) = noisy(0.0, &zero, Some(&xi_still), 0.05, 25.0, 3);
    write_csv(&dir.join("wind-off.csv"), &t, &y);
    let (t, y) = noisy(0.0, &truth_900(), Some(&xi_still), 0.05, 25.0, 4);
    write_csv(&dir.join("decay-9.00.csv"), &t, &y);
    // Steady amplitudes at Ur = 8.14 and three Scruton numbers (Eq. 11 on the true curve).
    let mut s = String::from("ur,scruton,amplitude\n");
    for xi0 in [0.004, 0.0055, 0.007] {
        let sc = 4.0 * PI * MASS * xi0 / (RHO * B * D);
        let a = SteadySolver::new(&h).unwrap().peak(level(xi0)).amplitude;
        s.push_str(&format!("8.14,{sc:.4},{a:.6}\n"));
    }
    std::fs::write(dir.join("steady.csv"), s).unwrap();
}

#[test]
#[ignore = "writes examples/identification/*.csv"]
fn write_example_records() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/identification");
    write_records(&dir);
}

const HEAD: &str =
    "[air]\ndensity = 1.22\n[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\nterms = 1\n";

fn signal(file: &str, extra: &str) -> String {
    format!("[[aero.signal]]\nfile = \"{file}\"\nur = 8.14\nmass = 7.3\nomega = 49.5\n{extra}\n")
}

/// A temp dir with the example's records, and a case file `text` in it.
fn case_dir(text: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    write_records(dir.path());
    std::fs::write(dir.path().join("case.toml"), text).unwrap();
    dir
}

/// The error of a case that must fail.
fn joined_err(text: &str, files: &[(&str, &str)]) -> String {
    let dir = case_dir(text);
    for (name, body) in files {
        std::fs::write(dir.path().join(name), body).unwrap();
    }
    let (ok, _, err) = vivpeak(dir.path(), &["run", "case.toml"]);
    assert!(!ok, "should fail: {text}");
    err
}

fn fails_with(text: &str, files: &[(&str, &str)], needles: &[&str]) {
    let err = joined_err(text, files);
    for n in needles {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn the_example_identifies_h1_with_bands_and_peak_bands() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/identification");
    let dir = tempfile::tempdir().unwrap();
    for f in std::fs::read_dir(&src).unwrap() {
        let f = f.unwrap().path();
        std::fs::copy(&f, dir.path().join(f.file_name().unwrap())).unwrap();
    }
    // fewer replicates than the example's 50: the debug binary refits Eq. 12 for each
    let case = std::fs::read_to_string(dir.path().join("case.toml"))
        .unwrap()
        .replace("bootstrap = 50", "bootstrap = 12");
    std::fs::write(dir.path().join("case.toml"), case).unwrap();
    let (ok, out, err) = vivpeak(dir.path(), &["run", "case.toml", "--json"]);
    assert!(ok, "{err}");
    let r: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rows = r["identified"].as_array().unwrap();
    let (t1, t2) = (truth_814(), truth_900());
    let mut worst: f64 = 0.0;
    for row in rows {
        let (ur, a, h) = (
            row["ur"].as_f64().unwrap(),
            row["amplitude"].as_f64().unwrap(),
            row["h1"].as_f64().unwrap(),
        );
        let truth = if ur == 8.14 { t1.h1(a) } else { t2.h1(a) };
        // the outer ends of each curve are edge-affected; judge 0.006 < A < 0.034
        if (0.006..0.034).contains(&a) {
            worst = worst.max(((h - truth) / truth).abs());
        }
        for k in ["h1_low", "h1_high", "source", "records"] {
            assert!(row.get(k).is_some(), "{k}");
        }
    }
    assert!(worst < 0.08, "identified H1* off the truth by {worst}");
    let sources: Vec<&str> = rows.iter().map(|x| x["source"].as_str().unwrap()).collect();
    assert!(sources.contains(&"decay+grow+steady"), "{sources:?}");
    assert!(sources.contains(&"decay"), "{sources:?}");
    let kinds: Vec<&str> = r["records"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["kind"].as_str().unwrap())
        .collect();
    assert_eq!(kinds, ["decay", "grow", "decay"]);
    // Peaks at Sc 10–30 lie in the data; each has a band around it, and the truth's
    // DF peak (Ur 8.14 dominates there) is inside the band or within 3 %.
    for s in r["sectional"].as_array().unwrap() {
        let sc = s["scruton"].as_f64().unwrap();
        if sc < 10.0 {
            continue;
        }
        let (a, lo, hi) = (
            s["amax"].as_f64().unwrap(),
            s["amax_low"].as_f64().unwrap(),
            s["amax_high"].as_f64().unwrap(),
        );
        assert!(lo <= a && a <= hi, "Sc {sc}: {lo} {a} {hi}");
        let level = sc * B / (2.0 * PI * D);
        let truth = SteadySolver::new(&t1)
            .unwrap()
            .peak(level)
            .amplitude
            .max(SteadySolver::new(&t2).unwrap().peak(level).amplitude);
        assert!((a - truth).abs() / truth < 0.03, "Sc {sc}: {a} vs {truth}");
    }
    assert!(r["envelope_band"].as_array().unwrap().len() > 5);
    // and the text tables
    let (ok, text, _) = vivpeak(dir.path(), &["run", "case.toml", "-q"]);
    assert!(ok);
    assert!(text.contains("identified from records"), "{text}");
    assert!(text.contains("90 % low"), "{text}");
}

#[test]
fn without_records_the_bands_are_null() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/marra2015");
    let (ok, out, err) = vivpeak(&dir, &["run", "case.toml", "--json"]);
    assert!(ok, "{err}");
    let r: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(r["identified"].is_null());
    for s in r["sectional"].as_array().unwrap() {
        assert!(s["amax_low"].is_null() && s["amax_high"].is_null());
    }
}

#[test]
fn u_and_frequency_may_replace_ur_and_omega() {
    // U = Ur f0 D: 8.14 · 7.8781 · 0.075 m/s
    let u = 8.14 * OMEGA / (2.0 * PI) * D;
    let text = format!(
        "{HEAD}[[aero.signal]]\nfile = \"decay-8.14.csv\"\nu = {u}\nmass = 7.3\nfrequency = {}\ndamping = 0.005\nbootstrap = 0\n",
        OMEGA / (2.0 * PI)
    );
    let dir = case_dir(&text);
    let (ok, out, err) = vivpeak(dir.path(), &["run", "case.toml", "--json"]);
    assert!(ok, "{err}");
    let r: serde_json::Value = serde_json::from_str(&out).unwrap();
    let ur = r["identified"][0]["ur"].as_f64().unwrap();
    assert!((ur - 8.14).abs() < 1e-9, "{ur}");
    assert!(r["identified"][0]["h1_low"].is_null());
}

#[test]
fn bad_records_are_refused_with_file_and_line() {
    let case = format!(
        "{HEAD}{}",
        signal("rec.csv", "damping = 0.005\nbootstrap = 0")
    );
    let rows = |f: &dyn Fn(usize) -> String| -> String {
        let mut s = String::from("t,y\n");
        for i in 0..400 {
            s.push_str(&f(i));
        }
        s
    };
    let wave = |i: usize| 0.001 * (0.5 * i as f64).sin();
    fails_with(
        &case,
        &[("rec.csv", "t\n0\n0.01\n")],
        &["rec.csv", "missing column `y`"],
    );
    fails_with(
        &case,
        &[("rec.csv", "t,y,z\n0,1,2\n")],
        &["rec.csv", "unknown column `z`"],
    );
    let body = rows(&|i| {
        format!(
            "{},{}\n",
            if i == 100 { 0.98 } else { i as f64 * 0.01 },
            wave(i)
        )
    });
    fails_with(
        &case,
        &[("rec.csv", &body)],
        &["rec.csv", "line 102", "column `t`", "does not increase"],
    );
    let body = rows(&|i| {
        format!(
            "{},{}\n",
            i as f64 * 0.01 + if i >= 200 { 0.002 } else { 0.0 },
            wave(i)
        )
    });
    fails_with(
        &case,
        &[("rec.csv", &body)],
        &["rec.csv", "line 202", "column `t`", "resample"],
    );
    let body = rows(&|i| {
        format!(
            "{},{}\n",
            i as f64 * 0.01,
            if i == 7 {
                "NaN".into()
            } else {
                wave(i).to_string()
            }
        )
    });
    fails_with(
        &case,
        &[("rec.csv", &body)],
        &["rec.csv", "line 9", "not a finite number"],
    );
    fails_with(
        &case,
        &[("rec.csv", "t,y\n0,0\n0.01,0.1\n0.02,0\n")],
        &["rec.csv", "too short", "64"],
    );
    fails_with(&case, &[("rec.csv", "t,y\n")], &["rec.csv", "no data rows"]);
    let case2 = format!("{HEAD}{}", signal("missing.csv", "damping = 0.005"));
    fails_with(&case2, &[], &["missing.csv", "no such file"]);
}

#[test]
fn records_that_cannot_be_identified_say_why() {
    // Two seconds: too short once the filter's ends are trimmed.
    let short = {
        let (t, y) = eq8(0.005).simulate(|a| truth_814().h1(a), None, 0.04, 2.0, 100.0);
        record_csv(&t, &y)
    };
    let case = format!("{HEAD}{}", signal("short.csv", "damping = 0.005"));
    fails_with(
        &case,
        &[("short.csv", &short)],
        &["short.csv", "too short", "cycles"],
    );
    // A decay record said to grow.
    let case = format!(
        "{HEAD}{}",
        signal("decay-8.14.csv", "damping = 0.005\nkind = \"grow\"")
    );
    fails_with(&case, &[], &["decay-8.14.csv", "kind = \"grow\"", "falls"]);
    // A wind-on record used as the still-air record: it grows.
    let case = format!(
        "{HEAD}{}",
        signal("decay-8.14.csv", "still_air = \"grow-8.14.csv\"")
    );
    fails_with(&case, &[], &["grow-8.14.csv", "still-air record grows"]);
    // Sampled too slowly for f0 = 7.9 Hz (every fourth sample of 100 Hz: 25 Hz).
    let text = std::fs::read_to_string(case_dir("").path().join("decay-8.14.csv")).unwrap();
    let slow: String = text
        .lines()
        .enumerate()
        .filter(|(i, _)| *i == 0 || (i - 1) % 4 == 0)
        .map(|(_, l)| format!("{l}\n"))
        .collect();
    let case = format!("{HEAD}{}", signal("slow.csv", "damping = 0.005"));
    fails_with(&case, &[("slow.csv", &slow)], &["slow.csv", "too slow"]);
    assert!(!joined_err(&case, &[("slow.csv", &slow)]).contains("in ms"));
    // Times in ms: 0.1 Hz sampling, which in s would be 100 Hz: the message says so, with
    // its numbers to 4 digits.
    let ms: String = text
        .lines()
        .enumerate()
        .map(|(i, l)| match (i, l.split_once(',')) {
            (0, _) | (_, None) => format!("{l}\n"),
            (_, Some((t, y))) => format!("{},{y}\n", 1000.0 * t.parse::<f64>().unwrap()),
        })
        .collect();
    let case = format!("{HEAD}{}", signal("ms.csv", "damping = 0.005"));
    fails_with(
        &case,
        &[("ms.csv", &ms)],
        &[
            "ms.csv",
            "sampling at 0.1 Hz is too slow for f0 = 7.878 Hz",
            "was t given in ms?",
        ],
    );
    // Clipped by the sensor at 0.6 of its largest value: the file, the line of the longest
    // run and where the clipping ends.
    let (t, y) = eq8(0.005).simulate(|a| truth_814().h1(a), None, 0.04, 20.0, 100.0);
    let c = 0.6 * y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let clipped = record_csv(&t, &y.iter().map(|v| v.clamp(-c, c)).collect::<Vec<_>>());
    let case = format!("{HEAD}{}", signal("clipped.csv", "damping = 0.005"));
    fails_with(
        &case,
        &[("clipped.csv", &clipped)],
        &[
            "clipped.csv: line ",
            "column `y`",
            "the record is clipped",
            "cut the record to start after t = ",
        ],
    );
}

#[test]
fn bad_keys_are_refused_with_line_and_key() {
    let k = |extra: &str| format!("{HEAD}{}", signal("decay-8.14.csv", extra));
    fails_with(
        &k("damping = 0.005\nbandwith = 0.1"),
        &[],
        &[
            "case.toml",
            "line",
            "unknown key `bandwith`",
            "did you mean `bandwidth`",
        ],
    );
    fails_with(&k(""), &[], &["case.toml", "damping", "still_air"]);
    fails_with(
        &k("damping = 0.005\nstill_air = \"wind-off.csv\""),
        &[],
        &["case.toml", "line", "not both"],
    );
    fails_with(
        &k("damping = 0.005\nkind = \"decaying\""),
        &[],
        &["case.toml", "line 14", "kind", "\"decay\" or \"grow\""],
    );
    fails_with(
        &k("damping = -0.1"),
        &[],
        &["case.toml", "line 13", "damping", "damping ratio"],
    );
    fails_with(
        &k("damping = 0.005\nbandwidth = 0.9"),
        &[],
        &["case.toml", "bandwidth", "0.005 and 0.3"],
    );
    fails_with(
        &k("damping = 0.005\nbootstrap = -3"),
        &[],
        &["case.toml", "bootstrap", "whole number"],
    );
    fails_with(
        &k("damping = 0.005\nu = 4.8"),
        &[],
        &["case.toml", "ur", "not both"],
    );
    fails_with(
        &format!("{HEAD}[[aero.signal]]\nfile = \"decay-8.14.csv\"\nur = 8.14\nomega = 49.5\ndamping = 0.005\n"),
        &[],
        &["case.toml", "mass", "missing key"],
    );
    fails_with(
        &format!("{HEAD}[[aero.signal]]\nfile = \"decay-8.14.csv\"\nur = 8.14\nmass = 7.3\nomega = 49.5\nfrequency = 7.9\ndamping = 0.005\n"),
        &[],
        &["case.toml", "omega", "not both"],
    );
}

#[test]
fn steady_curves_at_other_ur_enter_the_envelope_and_its_band() {
    // Steady amplitudes at Ur = 9.5 only (no record there): four Sc on the Ur = 9.0 curve.
    let mut steady = String::from("ur,scruton,amplitude\n");
    for xi0 in [0.002, 0.003, 0.004, 0.005] {
        let sc = 4.0 * PI * MASS * xi0 / (RHO * B * D);
        let a = SteadySolver::new(truth_900())
            .unwrap()
            .peak(level(xi0))
            .amplitude;
        steady.push_str(&format!("9.5,{sc},{a}\n"));
    }
    let text = format!(
        "{}steady = \"other.csv\"\n{}[sectional]\nscruton = [12.0, 20.0]\n",
        HEAD,
        signal("decay-8.14.csv", "damping = 0.005\nbootstrap = 12")
    );
    let dir = case_dir(&text);
    std::fs::write(dir.path().join("other.csv"), steady).unwrap();
    let (ok, out, err) = vivpeak(dir.path(), &["run", "case.toml", "--json"]);
    assert!(ok, "{err}");
    let r: serde_json::Value = serde_json::from_str(&out).unwrap();
    let sources: Vec<&str> = r["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["source"].as_str().unwrap())
        .collect();
    assert!(sources.contains(&"identified"), "{sources:?}");
    for s in r["sectional"].as_array().unwrap() {
        let (lo, a, hi) = (
            s["amax_low"].as_f64().unwrap(),
            s["amax"].as_f64().unwrap(),
            s["amax_high"].as_f64().unwrap(),
        );
        assert!(lo <= a && a <= hi && hi > lo, "{lo} {a} {hi}");
    }
}

/// A plateau that then falls (logistic in A): concave where it turns, as H1* identified from
/// real sections often is, and beyond any sum of decaying exponentials with P_i ≥ 0.
fn plateau(a: f64) -> f64 {
    12.0 / (1.0 + ((a - 0.04) / 0.012).exp()) - 1.0
}

/// The test of Eq. 12 on a curve it was not made for: identify the plateau from a
/// grow-to-resonance record (1 % noise) and ask each fit for the peak at the record's own
/// Scruton number. `terms = "auto"` lands within 3 % of the record's steady amplitude,
/// `fit = "none"` within 1 %, and `"one-sided"` is never below it.
#[test]
fn a_concave_curve_identified_from_a_grow_record_gives_its_steady_amplitude_back() {
    let dir = tempfile::tempdir().unwrap();
    let a_s = 0.045;
    let xi0 = plateau(a_s) * RHO * D * D / (2.0 * MASS);
    let (t, mut y) = eq8(xi0).simulate(plateau, None, 0.003, 60.0, 100.0);
    // The record's own steady amplitude: the mean envelope over its last 5 s.
    let steady = y[y.len() - 500..]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        / D;
    assert!(
        (steady - a_s).abs() < 2e-3 * a_s,
        "record settles at {steady}"
    );
    add_white_noise(&mut y, 0.01 * a_s * D, 7);
    write_csv(&dir.path().join("grow.csv"), &t, &y);
    let sc = 4.0 * PI * MASS * xi0 / (RHO * B * D);
    let mut got = Vec::new();
    for (fit, terms) in [
        ("least-squares", "\"auto\""),
        ("none", "2"),
        ("one-sided", "\"auto\""),
    ] {
        let case = format!(
            "[air]\ndensity = 1.22\n[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\nterms = {terms}\nfit = \"{fit}\"\n{}[sectional]\nscruton = [{sc}]\n",
            signal("grow.csv", &format!("damping = {xi0}\nkind = \"grow\"\nbootstrap = 0"))
        );
        std::fs::write(dir.path().join("case.toml"), case).unwrap();
        let (ok, out, err) = vivpeak(dir.path(), &["run", "case.toml", "--json", "--quiet"]);
        assert!(ok, "{fit}: {err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(v["envelope"]["fit"], fit);
        let amax = v["sectional"][0]["amax"].as_f64().unwrap_or(f64::NAN);
        got.push((fit, amax));
    }
    let rel = |a: f64| (a - steady) / steady;
    eprintln!("record's steady amplitude {steady}; peaks at its Sc: {got:?}");
    let (auto, none, one) = (got[0].1, got[1].1, got[2].1);
    assert!(
        rel(auto).abs() < 0.03,
        "auto: {auto} vs the record's {steady} ({got:?})"
    );
    assert!(
        rel(none).abs() < 0.01,
        "none: {none} vs the record's {steady} ({got:?})"
    );
    assert!(
        one >= steady * (1.0 - 2e-3),
        "one-sided: {one} below the record's {steady} ({got:?})"
    );
}
