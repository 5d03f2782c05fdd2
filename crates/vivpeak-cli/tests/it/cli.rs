//! Tests of the `vivpeak` command line: the real binary in a temporary directory.

use crate::util::{self, Dir, CASE};
use approx::assert_relative_eq;
use serde_json::Value;

fn json(out: &util::Output) -> Value {
    assert_eq!(out.code, 0, "stderr: {}", out.stderr);
    serde_json::from_str(&out.stdout).expect("valid JSON")
}

#[test]
fn bare_vivpeak_says_what_to_do() {
    let out = Dir::new().run(&[]);
    assert_ne!(out.code, 0);
    let all = format!("{}{}", out.stdout, out.stderr);
    assert!(all.contains("Usage"), "{all}");
    assert!(
        all.contains("Peak vertical vortex-induced vibration"),
        "{all}"
    );
    assert!(all.contains("Start here: `vivpeak example`"), "{all}");
    for sub in ["example", "run", "report", "simulate"] {
        assert!(all.contains(sub), "{sub}: {all}");
    }
}

#[test]
fn the_marra_example_reproduces_every_measured_peak_within_5_percent() {
    let out = util::run_in(
        &util::root(),
        &["run", "examples/marra2015/case.toml", "--json"],
    );
    let v = json(&out);
    let rows = v["comparison"].as_array().unwrap();
    assert_eq!(rows.len(), 9);
    for r in rows {
        let err = r["error"].as_f64().unwrap();
        assert!(err.abs() < 0.05, "Sc {}: error {err}", r["scruton"]);
    }
    // Van der Pol cannot follow them (docs/model.md): it misses at least one by over 20 %.
    let worst = rows
        .iter()
        .map(|r| r["error_vdp"].as_f64().unwrap().abs())
        .fold(0.0, f64::max);
    assert!(worst > 0.2, "{worst}");
    // The contract keys.
    let env = &v["envelope"];
    for k in ["p0", "terms", "rmse", "amplitude_range"] {
        assert!(!env[k].is_null(), "envelope.{k}");
    }
    assert_eq!(env["terms"].as_array().unwrap().len(), 2);
    for k in ["h0", "epsilon"] {
        assert!(v["vdp"][k].is_number(), "vdp.{k}");
    }
    for r in v["sectional"].as_array().unwrap() {
        for k in [
            "scruton",
            "amax",
            "amax_df",
            "ur_peak",
            "amax_vdp",
            "extrapolated",
        ] {
            assert!(r.get(k).is_some(), "sectional.{k}");
        }
    }
}

#[test]
fn the_text_report_has_the_comparison_and_says_how_far_van_der_pol_misses() {
    let out = util::run_in(&util::root(), &["run", "examples/marra2015/case.toml"]);
    assert_eq!(out.code, 0, "{}", out.stderr);
    assert!(out
        .stdout
        .contains("Measured peak amplitudes against the models"));
    assert!(out.stdout.contains("van der Pol:    largest error"));
    assert!(out.stderr.contains("extrapolation"), "{}", out.stderr);
    let quiet = util::run_in(
        &util::root(),
        &["run", "examples/marra2015/case.toml", "--quiet"],
    );
    assert!(quiet.stderr.is_empty(), "{}", quiet.stderr);
}

#[test]
fn a_given_one_term_envelope_gives_the_closed_form() {
    let d = Dir::new();
    d.write(
        "case.toml",
        "[section]\nwidth = 0.3\ndepth = 0.075\n[aero.envelope]\np0 = -0.5\nterms = [{ p = 60.0, c = 0.012 }]\n[sectional]\nscruton = { from = 0.5, to = 120.0, count = 50 }\n",
    );
    let v = json(&d.run(&["run", "case.toml", "--json"]));
    let h_zero = 59.5;
    for r in v["sectional"].as_array().unwrap() {
        let sc = r["scruton"].as_f64().unwrap();
        let h = sc * 0.3 / (2.0 * std::f64::consts::PI * 0.075);
        let a = r["amax"].as_f64().unwrap();
        if h < h_zero {
            assert_relative_eq!(a, -0.012 * ((h + 0.5) / 60.0).ln(), max_relative = 1e-9);
        } else {
            assert_eq!(a, 0.0, "no VIV above H1*max(0) at Sc = {sc}");
        }
    }
    assert!(v["envelope"]["rmse"].is_null());
    assert!(v["vdp"].is_null());
    assert!(v["sectional"][0]["amax_df"].is_null());
}

#[test]
fn a_long_sweep_is_the_closed_form_on_any_number_of_threads() {
    // 60 000 values: long enough to be split over threads (20 000 per thread at least).
    let d = Dir::new();
    d.write(
        "case.toml",
        "[section]\nwidth = 0.3\ndepth = 0.075\n[aero.envelope]\np0 = -0.5\nterms = [{ p = 60.0, c = 0.012 }]\n[aero.vdp]\nh0 = 20.0\nepsilon = 2000.0\n[sectional]\nscruton = { from = 0.5, to = 120.0, count = 60000 }\n",
    );
    let run = |threads: &str| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_vivpeak"))
            .args(["run", "case.toml", "--json"])
            .env("VIVPEAK_THREADS", threads)
            .current_dir(d.tmp.path())
            .output()
            .expect("run vivpeak");
        assert!(out.status.success());
        String::from_utf8(out.stdout).unwrap()
    };
    let (one, many) = (run("1"), run("3"));
    assert!(one == many, "the JSON depends on the number of threads");
    let v: Value = serde_json::from_str(&many).unwrap();
    let rows = v["sectional"].as_array().unwrap();
    assert_eq!(rows.len(), 60000);
    for (i, r) in rows.iter().enumerate() {
        let sc = r["scruton"].as_f64().unwrap();
        assert_relative_eq!(sc, 0.5 + 119.5 * i as f64 / 59999.0, max_relative = 1e-12);
        let h = sc * 0.3 / (2.0 * std::f64::consts::PI * 0.075);
        let a = r["amax"].as_f64().unwrap();
        if h < 59.5 {
            assert_relative_eq!(a, -0.012 * ((h + 0.5) / 60.0).ln(), max_relative = 1e-9);
            assert_eq!(r["steady"][0]["amplitude"].as_f64(), Some(a));
        } else {
            assert_eq!(a, 0.0);
        }
        // van der Pol: A = 2 sqrt((1 − h/h0)/ε) below h0, none above.
        let vdp = r["amax_vdp"].as_f64().unwrap();
        let want = if h < 20.0 {
            2.0 * ((1.0 - h / 20.0) / 2000.0).sqrt()
        } else {
            0.0
        };
        assert_relative_eq!(vdp, want, max_relative = 1e-9, epsilon = 1e-12);
    }
}

#[test]
fn a_family_gives_the_df_model_beside_the_envelope() {
    let d = Dir::valid();
    d.write(
        "case.toml",
        &CASE
            .replace(
                "peaks = \"peaks.csv\"",
                "family = \"family.csv\"\nsteady = \"steady.csv\"",
            )
            .replace("terms = 2", "terms = 1"),
    );
    // family Ur 8, 9 and steady Ur 8, 9 collide: refused with both named.
    let out = d.run(&["run", "case.toml"]);
    assert_ne!(out.code, 0);
    assert!(
        out.stderr.contains("Ur = 8") && out.stderr.contains("family and steady"),
        "{}",
        out.stderr
    );
    d.write(
        "steady.csv",
        "ur,scruton,amplitude\n10.0,80.0,0.02\n10.0,20.0,0.04\n",
    );
    let v = json(&d.run(&["run", "case.toml", "--json"]));
    for r in v["sectional"].as_array().unwrap() {
        let lock = r["lock_in"].as_array().unwrap();
        assert_eq!(lock.len(), 3);
        // The DF peak is the maximum over Ur of the per-curve peaks, unless some curve is
        // above the level where its data end (its steady amplitude, above them, may be the
        // largest: no answer).
        let above = lock.iter().any(|l| l["tail"] == "above_range");
        let best = lock
            .iter()
            .filter(|l| l["peak"].is_number())
            .max_by(|a, b| {
                a["peak"]
                    .as_f64()
                    .unwrap()
                    .total_cmp(&b["peak"].as_f64().unwrap())
            })
            .unwrap();
        if above {
            assert!(r["amax_df"].is_null() && r["ur_peak"].is_null(), "{r}");
            assert_eq!(r["df_tail"], "above_range");
        } else {
            let a = best["peak"].as_f64().unwrap();
            assert_eq!(r["amax_df"].as_f64().unwrap(), a);
            if a > 0.0 {
                assert!(r["ur_peak"].is_number());
            }
        }
    }
    assert!(v["points"]
        .as_array()
        .unwrap()
        .iter()
        .any(|p| p["source"] == "steady"));
}

/// The three ways of making the envelope from the Marra peaks: least squares (the
/// default), one-sided (nowhere below a measured peak: never below it at the points' own
/// Sc), and none (the peaks themselves, interpolated: each measured peak back exactly).
#[test]
fn the_fit_key_chooses_least_squares_one_sided_or_the_data_themselves() {
    let mut amax = Vec::new();
    for fit in ["least-squares", "one-sided", "none"] {
        let d = Dir::valid();
        d.write(
            "case.toml",
            &CASE
                .replace("terms = 2", &format!("terms = 2\nfit = \"{fit}\""))
                .replace(
                    "scruton = [2.0, 10.0, 50.0]",
                    "scruton = [1.9, 3.3, 6.0, 8.7, 13.0, 21.7, 38.7, 54.4, 78.1]",
                ),
        );
        let out = d.run(&["run", "case.toml", "--json"]);
        assert_eq!(out.code, 0, "{fit}: {}", out.stderr);
        let v = json(&out);
        assert_eq!(v["envelope"]["fit"], fit);
        let rows = v["sectional"].as_array().unwrap();
        let measured: Vec<f64> = util::PEAKS
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
            .collect();
        let a: Vec<f64> = rows.iter().map(|r| r["amax"].as_f64().unwrap()).collect();
        for (got, want) in a.iter().zip(&measured) {
            match fit {
                "one-sided" => assert!(*got >= want * (1.0 - 1e-9), "{fit}: {got} < {want}"),
                "none" => assert!((got - want).abs() <= 1e-6 * want, "{fit}: {got} vs {want}"),
                _ => assert!((got - want).abs() <= 0.05 * want, "{fit}: {got} vs {want}"),
            }
        }
        if fit == "none" {
            assert!(v["envelope"]["p0"].is_null());
            assert_eq!(v["envelope"]["terms"].as_array().unwrap().len(), 0);
        } else {
            let u = &v["envelope"]["uncertainty"];
            assert!(u["condition"].as_f64().unwrap() >= 1.0, "{u}");
        }
        amax.push(a);
    }
    // One-sided lies on or above least squares' closest curve somewhere.
    assert!(amax[1].iter().zip(&amax[0]).any(|(o, l)| o > l));
}

/// A Ur with one steady amplitude is no curve, but still a point of the envelope.
#[test]
fn a_single_steady_amplitude_is_an_envelope_point_with_a_warning() {
    let d = Dir::valid();
    d.write(
        "case.toml",
        &CASE.replace(
            "peaks = \"peaks.csv\"",
            "peaks = \"peaks.csv\"\nsteady = \"steady.csv\"",
        ),
    )
    .write("steady.csv", &format!("{}9.1,7.0,0.05\n", util::STEADY));
    let out = d.run(&["run", "case.toml", "--json"]);
    assert_eq!(out.code, 0, "{}", out.stderr);
    assert!(
        out.stderr
            .contains("steady.csv: line 7: Ur = 9.1 has a single steady amplitude"),
        "{}",
        out.stderr
    );
    let v = json(&out);
    let p = v["points"].as_array().unwrap();
    assert!(p
        .iter()
        .any(|p| p["source"] == "steady" && p["ur"] == 9.1 && p["amplitude"] == 0.05));
}

/// One malformed input: what to write, and what the error must say.
struct Bad {
    what: &'static str,
    file: &'static str,
    text: &'static [u8],
    expect: &'static [&'static str],
}

fn bad_cases() -> Vec<Bad> {
    vec![
        Bad {
            what: "missing key",
            file: "case.toml",
            text: b"[section]\nwidth = 0.3\n[aero]\npeaks = \"peaks.csv\"\n",
            expect: &["case.toml", "line", "missing key `depth`"],
        },
        Bad {
            what: "unknown key with a did-you-mean",
            file: "case.toml",
            text: b"[section]\nwidht = 0.3\ndepth = 0.075\n[aero]\npeaks = \"peaks.csv\"\n",
            expect: &["case.toml", "line 2", "unknown key `widht`", "did you mean `width`?"],
        },
        Bad {
            what: "unknown table",
            file: "case.toml",
            text: b"[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\npeaks = \"peaks.csv\"\n[sectinal]\nscruton = [1.0]\n",
            expect: &["case.toml", "line 6", "`sectinal`", "did you mean `sectional`?"],
        },
        Bad {
            // A misspelt table whose sub-table below it makes one of the right name: the
            // typo is named, not the right table's missing key.
            what: "unknown table before its own sub-table",
            file: "case.toml",
            text: b"[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\npeaks = \"peaks.csv\"\n[brigde]\ndamping = [0.003]\n[[bridge.mode]]\nomega = 1.0\n",
            expect: &["case.toml", "line 6", "unknown key `brigde`", "did you mean `bridge`?"],
        },
        Bad {
            what: "wrong type",
            file: "case.toml",
            text: b"[section]\nwidth = \"wide\"\ndepth = 0.075\n[aero]\npeaks = \"peaks.csv\"\n",
            expect: &["case.toml", "line 2", "[section] width", "must be a finite number, got string"],
        },
        Bad {
            what: "unknown fit",
            file: "case.toml",
            text: b"[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\npeaks = \"peaks.csv\"\nfit = \"best\"\n",
            expect: &["case.toml", "line 6", "[aero] fit", "\"one-sided\"", "\"none\""],
        },
        Bad {
            what: "all H1* zero",
            file: "family.csv",
            text: b"ur,amplitude,h1\n8.0,0.01,0.0\n8.0,0.02,0.0\n8.0,0.03,0.0\n9.0,0.01,0.0\n9.0,0.04,0.0\n",
            expect: &["case.toml", "family.csv", "all H1* values are zero"],
        },
        Bad {
            what: "zero width",
            file: "case.toml",
            text: b"[section]\nwidth = 0.0\ndepth = 0.075\n[aero]\npeaks = \"peaks.csv\"\n",
            expect: &["case.toml", "line 2", "[section] width", "positive"],
        },
        Bad {
            what: "negative depth",
            file: "case.toml",
            text: b"[section]\nwidth = 0.3\ndepth = -0.075\n[aero]\npeaks = \"peaks.csv\"\n",
            expect: &["case.toml", "line 3", "[section] depth", "positive"],
        },
        Bad {
            what: "NaN depth",
            file: "case.toml",
            text: b"[section]\nwidth = 0.3\ndepth = nan\n[aero]\npeaks = \"peaks.csv\"\n",
            expect: &["case.toml", "line 3", "[section] depth"],
        },
        Bad {
            what: "zero air density",
            file: "case.toml",
            text: b"[air]\ndensity = 0\n[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\npeaks = \"peaks.csv\"\n",
            expect: &["case.toml", "line 2", "[air] density"],
        },
        Bad {
            what: "negative mass in the test set-up",
            file: "peaks.csv",
            text: b"scruton,amplitude,mass_kg_per_m,damping_ratio,air_density\n1.9,0.065,-7.0,0.0006,1.2\n3.3,0.06,7.0,0.001,1.2\n6.0,0.05,7.0,0.0018,1.2\n8.7,0.046,7.0,0.0026,1.2\n13.0,0.038,7.0,0.0039,1.2\n",
            expect: &["peaks.csv", "line 2", "mass_kg_per_m", "positive"],
        },
        Bad {
            what: "negative damping in the test set-up",
            file: "peaks.csv",
            text: b"scruton,amplitude,mass_kg_per_m,damping_ratio,air_density\n1.9,0.065,7.0,0.0006,1.2\n3.3,0.06,7.0,-0.001,1.2\n6.0,0.05,7.0,0.0018,1.2\n8.7,0.046,7.0,0.0026,1.2\n13.0,0.038,7.0,0.0039,1.2\n",
            expect: &["peaks.csv", "line 3", "damping_ratio"],
        },
        Bad {
            what: "NaN in a CSV",
            file: "peaks.csv",
            text: b"scruton,amplitude\n1.9,0.065\n3.3,NaN\n6.0,0.05\n",
            expect: &["peaks.csv", "line 3", "column `amplitude`", "not a finite number"],
        },
        Bad {
            what: "text in a CSV",
            file: "peaks.csv",
            text: b"scruton,amplitude\n1.9,0.065\n3.3,big\n",
            expect: &["peaks.csv", "line 3", "'big' is not a number"],
        },
        Bad {
            what: "wrong column name",
            file: "peaks.csv",
            text: b"scruton,amplitud\n1.9,0.065\n",
            expect: &["peaks.csv", "line 1", "unknown column `amplitud`", "did you mean `amplitude`?"],
        },
        Bad {
            what: "semicolons for commas",
            file: "peaks.csv",
            text: b"scruton;amplitude\n1,9;0,065\n",
            expect: &["peaks.csv", "line 1", "separated by semicolons; the file must be comma-separated"],
        },
        Bad {
            what: "tabs for commas",
            file: "peaks.csv",
            text: b"scruton\tamplitude\n1.9\t0.065\n",
            expect: &["peaks.csv", "line 1", "separated by tabs"],
        },
        Bad {
            what: "a column named twice",
            file: "peaks.csv",
            text: b"scruton,amplitude,Amplitude\n1.9,0.065,0.07\n",
            expect: &["peaks.csv", "line 1", "column `amplitude` appears twice"],
        },
        Bad {
            what: "missing column",
            file: "peaks.csv",
            text: b"scruton\n1.9\n",
            expect: &["peaks.csv", "missing column `amplitude`"],
        },
        Bad {
            what: "ragged row",
            file: "peaks.csv",
            text: b"scruton,amplitude\n1.9,0.065\n3.3\n",
            expect: &["peaks.csv", "line 3", "fields"],
        },
        Bad {
            what: "empty file",
            file: "peaks.csv",
            text: b"",
            expect: &["peaks.csv", "empty"],
        },
        Bad {
            what: "header only",
            file: "peaks.csv",
            text: b"scruton,amplitude\n",
            expect: &["peaks.csv", "no data rows"],
        },
        Bad {
            what: "unsorted amplitudes in a family",
            file: "family.csv",
            text: b"ur,amplitude,h1\n8.0,0.02,10.0\n8.0,0.01,20.0\n",
            expect: &["family.csv", "line 3", "strictly increasing"],
        },
        Bad {
            what: "duplicate amplitudes in a family",
            file: "family.csv",
            text: b"ur,amplitude,h1\n8.0,0.01,10.0\n8.0,0.01,20.0\n",
            expect: &["family.csv", "line 3", "repeats"],
        },
        Bad {
            what: "a curve with one point",
            file: "family.csv",
            text: b"ur,amplitude,h1\n8.0,0.01,10.0\n8.0,0.02,5.0\n9.0,0.01,12.0\n",
            expect: &["family.csv", "line 4", "Ur = 9", "single point"],
        },
        Bad {
            what: "duplicate steady amplitude",
            file: "steady.csv",
            text: b"ur,scruton,amplitude\n8.0,5.0,0.03\n8.0,9.0,0.03\n",
            expect: &["steady.csv", "line 3", "duplicate amplitude"],
        },
        Bad {
            what: "empty Sc list",
            file: "case.toml",
            text: b"[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\npeaks = \"peaks.csv\"\n[sectional]\nscruton = []\n",
            expect: &["case.toml", "line 7", "[sectional] scruton", "empty"],
        },
        Bad {
            what: "negative Sc",
            file: "case.toml",
            text: b"[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\npeaks = \"peaks.csv\"\n[sectional]\nscruton = [1.0, -2.0]\n",
            expect: &["case.toml", "line 7", "positive"],
        },
        Bad {
            what: "backwards Sc range",
            file: "case.toml",
            text: b"[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\npeaks = \"peaks.csv\"\n[sectional]\nscruton = { from = 50.0, to = 1.0, count = 10 }\n",
            expect: &["case.toml", "line 7", "from <= to"],
        },
        Bad {
            what: "Sc range key typo",
            file: "case.toml",
            text: b"[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\npeaks = \"peaks.csv\"\n[sectional]\nscruton = { from = 1.0, too = 50.0, count = 10 }\n",
            expect: &["case.toml", "line 7", "`too`", "did you mean `to`?"],
        },
        Bad {
            what: "a path that does not exist",
            file: "case.toml",
            text: b"[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\npeaks = \"nowhere.csv\"\n",
            expect: &["nowhere.csv", "no such file"],
        },
        Bad {
            what: "a non-UTF-8 file",
            file: "peaks.csv",
            text: b"scruton,amplitude\n1.9,0.065\n3.3,0.06\xff\n",
            expect: &["peaks.csv", "line 3", "not UTF-8"],
        },
        Bad {
            what: "a non-UTF-8 case file",
            file: "case.toml",
            text: b"[section]\nwidth = 0.3 \xfe\n",
            expect: &["case.toml", "line 2", "not UTF-8"],
        },
        Bad {
            what: "TOML syntax error",
            file: "case.toml",
            text: b"[section\nwidth = 0.3\n",
            expect: &["case.toml", "line 1"],
        },
        Bad {
            what: "bad number of terms",
            file: "case.toml",
            text: b"[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\npeaks = \"peaks.csv\"\nterms = 5\n",
            expect: &["case.toml", "line 6", "[aero] terms", "\"auto\""],
        },
        Bad {
            what: "a decay scale of zero",
            file: "case.toml",
            text: b"[section]\nwidth = 0.3\ndepth = 0.075\n[aero.envelope]\np0 = 0.0\nterms = [{ p = 10.0, c = 0.0 }]\n",
            expect: &["case.toml", "line 6", "terms.c", "positive"],
        },
        Bad {
            what: "no source of H1*",
            file: "case.toml",
            text: b"[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\nterms = 2\n",
            expect: &["case.toml", "no source of H1*"],
        },
        Bad {
            what: "too few points for two terms",
            file: "peaks.csv",
            text: b"scruton,amplitude\n1.9,0.065\n3.3,0.06\n6.0,0.05\n",
            expect: &["case.toml", "cannot fit Eq. 12", "only 3 envelope points"],
        },
    ]
}

#[test]
fn every_malformed_input_gets_a_clear_located_error() {
    let cases = bad_cases();
    assert!(cases.len() >= 15);
    for b in cases {
        let d = Dir::valid();
        d.write(
            "case.toml",
            &CASE.replace("peaks = \"peaks.csv\"", "peaks = \"peaks.csv\"\n"),
        );
        if b.file == "family.csv" {
            d.write(
                "case.toml",
                &CASE.replace("peaks = \"peaks.csv\"", "family = \"family.csv\""),
            );
        }
        if b.file == "steady.csv" {
            d.write(
                "case.toml",
                &CASE.replace("peaks = \"peaks.csv\"", "steady = \"steady.csv\""),
            );
        }
        d.write_bytes(b.file, b.text);
        let out = d.run(&["run", "case.toml"]);
        assert_eq!(
            out.code, 2,
            "{}: exit code {} (stderr {})",
            b.what, out.code, out.stderr
        );
        assert!(
            !out.stderr.contains("panicked"),
            "{}: {}",
            b.what,
            out.stderr
        );
        assert!(out.stdout.is_empty(), "{}: printed {}", b.what, out.stdout);
        for e in b.expect {
            assert!(
                out.stderr.contains(e),
                "{}: expected `{e}` in: {}",
                b.what,
                out.stderr
            );
        }
    }
}

mod never_panics {
    //! Mangled case files and data: every outcome is a result, never a panic.
    use crate::util::{Dir, CASE, FAMILY, PEAKS};
    use proptest::prelude::*;
    use std::path::Path;

    fn mangle(text: &str, cut: usize, insert: &str, at: usize) -> String {
        let mut s: Vec<char> = text.chars().collect();
        let at = at % (s.len() + 1);
        let cut = cut.min(s.len() - at.min(s.len()));
        s.splice(at..at + cut, insert.chars());
        s.into_iter().collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn mangled_inputs_give_results_not_panics(
            cut in 0usize..6, at in 0usize..400, insert in "[ -~\\n]{0,6}", which in 0usize..3,
        ) {
            let d = Dir::new();
            let case = CASE.replace("peaks = \"peaks.csv\"", "peaks = \"peaks.csv\"\nfamily = \"family.csv\"");
            let (mut c, mut p, mut f) = (case.clone(), PEAKS.to_string(), FAMILY.to_string());
            match which {
                0 => c = mangle(&case, cut, &insert, at),
                1 => p = mangle(PEAKS, cut, &insert, at),
                _ => f = mangle(FAMILY, cut, &insert, at),
            }
            d.write("case.toml", &c).write("peaks.csv", &p).write("family.csv", &f);
            let path = d.path("case.toml");
            if let Ok(case) = vivpeak_cli::case::Case::load(Path::new(&path)) {
                if let Ok(models) = vivpeak_cli::run::models(&case) {
                    let _ = vivpeak_cli::run::run_with(&case, &models)
                        .map(|r| vivpeak_cli::output::render(&r));
                }
            }
        }
    }
}
