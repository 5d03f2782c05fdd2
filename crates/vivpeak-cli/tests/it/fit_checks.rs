//! Measured amplitudes that cannot be what the model needs: amplitudes not in y/D (refused),
//! peaks that do not fall as Sc rises (named by line), and what the fit, van der Pol and
//! the verdict say of data that give no bounded peak.

use crate::util::{joined, Dir, CASE, PEAKS};
use serde_json::Value;
use std::f64::consts::PI;

fn json(d: &Dir) -> (Value, String) {
    let out = d.run(&["run", "case.toml", "--json"]);
    assert_eq!(out.code, 0, "stderr: {}", out.stderr);
    (
        serde_json::from_str(&out.stdout).expect("valid JSON"),
        joined(&out.stderr),
    )
}

/// Eq. 12 of the JSON `envelope` at amplitude `a`.
fn eq12(env: &Value, a: f64) -> f64 {
    env["p0"].as_f64().unwrap()
        + env["terms"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| t["p"].as_f64().unwrap() * (-a / t["c"].as_f64().unwrap()).exp())
            .sum::<f64>()
}

/// The Marra peaks with every amplitude scaled by `k`, and the line (2 to 10) `typo` of it
/// multiplied by 10.
fn peaks(k: f64, typo: Option<usize>) -> String {
    let mut out = String::from("scruton,amplitude\n");
    for (i, l) in PEAKS.lines().skip(1).enumerate() {
        let (sc, a) = l.split_once(',').unwrap();
        let a: f64 = (a.parse::<f64>().unwrap() * k * 1e9).round() / 1e9;
        let a = if typo == Some(i + 2) { 10.0 * a } else { a };
        out.push_str(&format!("{sc},{a}\n"));
    }
    out
}

#[test]
fn amplitudes_in_mm_are_refused_with_the_file_line_column_and_the_likely_unit() {
    let d = Dir::new();
    d.write("case.toml", CASE)
        .write("peaks.csv", &peaks(1000.0, None));
    let out = d.run(&["run", "case.toml"]);
    assert_eq!(out.code, 2, "{}", out.stderr);
    for part in [
        "peaks.csv: line 2: column `amplitude`: A = 65.45 is above 1",
        "9 of 9 rows",
        "in mm instead of m, or as y instead of y/D",
    ] {
        assert!(out.stderr.contains(part), "{part}: {}", out.stderr);
    }
    // The same numbers in y/D run; one row above 1 among plausible ones is refused alone.
    d.write("peaks.csv", &peaks(1.0, None));
    assert_eq!(d.run(&["run", "case.toml"]).code, 0);
    d.write("peaks.csv", &peaks(1.0, None).replace("0.0295", "29.5"));
    let out = d.run(&["run", "case.toml"]);
    assert_eq!(out.code, 2);
    assert!(
        out.stderr
            .contains("peaks.csv: line 7: column `amplitude`: A = 29.5 is above 1")
            && out.stderr.contains("1 of 9 rows"),
        "{}",
        out.stderr
    );
    // A family and steady amplitudes in mm too.
    let family = "ur,amplitude,h1\n8,5,30\n8,20,12\n8,50,-1\n";
    let case = CASE.replace(
        "peaks = \"peaks.csv\"\nterms = 2",
        "family = \"family.csv\"",
    );
    d.write("case.toml", &case).write("family.csv", family);
    let out = d.run(&["run", "case.toml"]);
    assert_eq!(out.code, 2);
    assert!(
        out.stderr
            .contains("family.csv: line 2: column `amplitude`: A = 5 is above 1"),
        "{}",
        out.stderr
    );
    let steady = "ur,scruton,amplitude\n8,5,50\n8,20,30\n8,60,12\n";
    let case = CASE.replace(
        "peaks = \"peaks.csv\"\nterms = 2",
        "steady = \"steady.csv\"",
    );
    d.write("case.toml", &case).write("steady.csv", steady);
    let out = d.run(&["run", "case.toml"]);
    assert_eq!(out.code, 2);
    assert!(
        out.stderr
            .contains("steady.csv: line 2: column `amplitude`: A = 50 is above 1"),
        "{}",
        out.stderr
    );
}

#[test]
fn a_record_in_mm_is_refused_naming_its_largest_sample() {
    // A 7.88 Hz oscillation of 5 "m" (5 mm written as m would be 0.005) on a 0.075 m deep
    // section: A = 67.
    let d = Dir::new();
    let mut rec = String::from("t,y\n");
    for i in 0..2000 {
        let t = i as f64 / 100.0;
        rec.push_str(&format!("{t},{}\n", 5.0 * (2.0 * PI * 7.88 * t).cos()));
    }
    let case = CASE.replace(
        "peaks = \"peaks.csv\"\nterms = 2",
        "[[aero.signal]]\nfile = \"rec.csv\"\nur = 8.0\nmass = 7.3\nfrequency = 7.88\ndamping = 0.005",
    );
    d.write("case.toml", &case).write("rec.csv", &rec);
    let out = d.run(&["run", "case.toml"]);
    assert_eq!(out.code, 2, "{}", out.stderr);
    // The first sample (cos 0 = 1) is the largest swing.
    for part in [
        "rec.csv: line 2: column `y`",
        "more than the deck depth D = 0.075 m",
        "was it given in mm?",
    ] {
        assert!(out.stderr.contains(part), "{part}: {}", out.stderr);
    }
}

#[test]
fn a_typo_in_the_peaks_is_named_by_its_line_and_the_warnings_agree_with_the_data() {
    // Line 7 (Sc = 21.7) typed 0.295 for 0.0295: above the five peaks at smaller Sc.
    let d = Dir::new();
    d.write("case.toml", CASE)
        .write("peaks.csv", &peaks(1.0, Some(7)));
    let (v, err) = json(&d);
    let named: Vec<&str> = err
        .lines()
        .filter(|l| l.contains("do not fall as Sc rises"))
        .collect();
    assert_eq!(named.len(), 1, "{err}");
    assert!(
        named[0].contains("peaks.csv: the peaks do not fall as Sc rises at line 7 (Sc = 21.7, A = 0.295): it conflicts with line 2 (Sc = 1.9, A = 0.06545)"),
        "{err}"
    );
    // Nothing is dropped: all nine peaks are envelope points.
    assert_eq!(v["points"].as_array().unwrap().len(), 9);
    // The undershoot warning counts the points above the fit, as the JSON's curve has them.
    let env = &v["envelope"];
    let above = v["points"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| {
            let (a, h) = (p["amplitude"].as_f64().unwrap(), p["h1"].as_f64().unwrap());
            h - eq12(env, a) > 1e-9 * (1.0 + h.abs())
        })
        .count();
    let under: Vec<&str> = err.lines().filter(|l| l.contains("passes below")).collect();
    assert!(above > 0);
    assert_eq!(under.len(), 1, "{err}");
    assert!(
        under[0].contains(&format!("passes below {above} of its 9 points")),
        "{}",
        under[0]
    );
    assert!(!under[0].contains("0.0 % below"), "{}", under[0]);
    // Its limit P0 lies above every data point: at no Sc is the peak a bounded one within
    // the data, so the verdict states no Sc range as covered by them.
    let p0 = env["p0"].as_f64().unwrap();
    assert!(v["points"]
        .as_array()
        .unwrap()
        .iter()
        .all(|p| p["h1"].as_f64().unwrap() < p0));
    assert!(v["verdict"]["scruton_within_data"].is_null());
    let summary = v["verdict"]["summary"].to_string();
    assert!(summary.contains("cover no Scruton number"), "{summary}");
    // The corrected file gives none of it, and the data's Sc range is that of Eq. 11 at the
    // data's amplitude ends.
    d.write("peaks.csv", &peaks(1.0, None));
    let (v, err) = json(&d);
    assert!(!err.contains("do not fall"), "{err}");
    let within = &v["verdict"]["scruton_within_data"];
    let env = &v["envelope"];
    let sc = |a: f64| eq12(env, a) * 2.0 * PI * 0.075 / 0.3;
    assert!((within[0].as_f64().unwrap() - sc(0.06545)).abs() < 1e-9 * sc(0.06545));
    assert!((within[1].as_f64().unwrap() - sc(0.011)).abs() < 1e-9 * sc(0.011));
}

#[test]
fn peaks_that_rise_with_scruton_are_named_and_steady_amplitudes_per_reduced_speed_too() {
    let d = Dir::new();
    d.write("case.toml", CASE).write(
        "peaks.csv",
        "scruton,amplitude\n2,0.01\n5,0.02\n10,0.03\n20,0.04\n40,0.05\n80,0.06\n",
    );
    let (_, err) = json(&d);
    assert!(
        err.contains("peaks.csv: the peaks do not fall as Sc rises at 5 of 6 points, line 2 (Sc = 2, A = 0.01)"),
        "{err}"
    );
    for l in err.lines().filter(|l| l.contains("passes below")) {
        assert!(!l.contains("passes below 0 of"), "{l}");
    }
    // At Ur = 9 the amplitude rises from Sc = 3 to 10 (line 5); Ur = 8 falls.
    let steady = "ur,scruton,amplitude\n8,5,0.05\n8,20,0.03\n9,3,0.04\n9,10,0.045\n";
    let case = CASE.replace(
        "peaks = \"peaks.csv\"\nterms = 2",
        "steady = \"steady.csv\"\nterms = 1",
    );
    d.write("case.toml", &case).write("steady.csv", steady);
    let out = d.run(&["run", "case.toml"]);
    let err = joined(&out.stderr);
    let named: Vec<&str> = err.lines().filter(|l| l.contains("do not fall")).collect();
    assert_eq!(named.len(), 1, "{err}");
    assert!(
        named[0].contains("steady.csv: the steady amplitudes at Ur = 9 do not fall as Sc rises at line 4 (Sc = 3, A = 0.04): it conflicts with line 5 (Sc = 10, A = 0.045)"),
        "{err}"
    );
}

#[test]
fn a_flat_family_has_no_van_der_pol_amplitude_and_no_largest_peak() {
    // H1* = 20 at every A and Ur: nothing limits the amplitude below the level 20; above it
    // there is no VIV.
    let mut family = String::from("ur,amplitude,h1\n");
    for ur in [8.0, 9.0] {
        for i in 1..=10 {
            family.push_str(&format!("{ur},{},20.0\n", 0.01 * i as f64));
        }
    }
    let case = CASE
        .replace(
            "peaks = \"peaks.csv\"\nterms = 2",
            "family = \"family.csv\"",
        )
        .replace("[2.0, 10.0, 50.0]", "[2.0, 40.0]");
    let d = Dir::new();
    d.write("case.toml", &case).write("family.csv", &family);
    let (v, err) = json(&d);
    // Level at Sc: Sc·B/(2πD) = 1.27 (below 20: VIV) and 25.5 (above: none).
    assert_eq!(v["vdp"]["epsilon"].as_f64(), Some(0.0));
    let rows = v["sectional"].as_array().unwrap();
    assert!(rows[0]["amax_vdp"].is_null(), "{}", rows[0]);
    assert_eq!(rows[1]["amax_vdp"].as_f64(), Some(0.0));
    assert!(
        err.contains("the van der Pol fit has no amplitude-limiting term"),
        "{err}"
    );
    assert_eq!(rows[0]["tail"], "unbounded");
    let verdict = &v["verdict"];
    assert!(verdict["sectional"]["amax_largest"].is_null());
    let summary = verdict["summary"].to_string();
    assert!(!summary.contains("largest peak A = 0"), "{summary}");
    assert!(
        summary.contains("the peak unbounded at 1 of them"),
        "{summary}"
    );
    assert!(verdict["scruton_within_data"].is_null());
}

/// A dense scan whose points scatter about a falling curve (200 peaks, ±5 % noise by a
/// fixed pseudo-random sequence) is said to scatter, in one warning, not named line by line
/// as if every crossing pair held a typo.
#[test]
fn a_scattered_dense_scan_is_said_to_scatter_not_named_line_by_line() {
    let mut csv = String::from("scruton,amplitude\n");
    let mut state = 12345u64;
    for i in 0..200 {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let noise = ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.1;
        let sc = 2.0 + 70.0 * i as f64 / 199.0;
        csv.push_str(&format!(
            "{sc},{}\n",
            0.07 * (-sc / 30.0).exp() * (1.0 + noise)
        ));
    }
    let d = Dir::new();
    d.write("case.toml", CASE).write("peaks.csv", &csv);
    let (_, err) = json(&d);
    let lines: Vec<&str> = err.lines().filter(|l| l.contains("Sc rises")).collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(lines[0].contains("peaks.csv: the peaks scatter: "), "{err}");
    assert!(!lines[0].contains("line "), "{err}");
}
