//! `vivpeak run` with a `[bridge]` table: the real binary in a temporary directory.

use crate::util::vivpeak;
use std::f64::consts::PI;
use std::path::Path;

const HEAD: &str = r#"
[section]
width = 24.0
depth = 6.0
strouhal = 0.12
[aero.envelope]
p0 = -0.6
terms = [ { p = 40.0, c = 0.008 }, { p = 30.0, c = 0.03 } ]
[aero.vdp]
h0 = 31.88
epsilon = 1137.6
"#;

fn sine_csv(n: usize, len: f64) -> String {
    let mut s = String::from("x,phi\n");
    for i in 0..n {
        let x = len * i as f64 / (n - 1) as f64;
        s.push_str(&format!("{x},{}\n", -2.0 * (PI * x / len).sin()));
    }
    s
}

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

#[test]
fn a_sine_mode_end_to_end_with_the_designers_numbers() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "m1.csv", &sine_csv(1001, 1000.0));
    write(
        dir.path(),
        "case.toml",
        &format!(
            "{HEAD}\n[bridge]\ndamping = [0.002, 0.004]\n[[bridge.mode]]\nname = \"m1\"\nfrequency = 0.2\nmass = 30.0e3\nshape = \"m1.csv\"\n"
        ),
    );
    let (ok, out, err) = vivpeak(dir.path(), &["run", "case.toml", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rows = v["modes"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for key in [
        "name",
        "omega",
        "frequency_hz",
        "damping",
        "scruton",
        "amax",
        "amax_rigid",
        "lambda",
        "amax_df",
        "lambda_df",
        "amax_vdp",
        "lambda_vdp",
        "amax_m",
        "acceleration",
        "u_peak",
        "allowable_m",
        "passes",
        "damping_required",
    ] {
        assert!(rows[0].get(key).is_some(), "missing key {key}");
    }
    let r = &rows[0];
    let f = r["frequency_hz"].as_f64().unwrap();
    assert!((r["omega"].as_f64().unwrap() - 2.0 * PI * 0.2).abs() < 1e-12);
    // Sc = 4π m ξ/(ρ B D) with the standard air.
    let sc = 4.0 * PI * 30.0e3 * 0.002 / (1.225 * 24.0 * 6.0);
    assert!((r["scruton"].as_f64().unwrap() - sc).abs() < 1e-9 * sc);
    let a = r["amax"].as_f64().unwrap();
    assert!((r["amax_m"].as_f64().unwrap() - 6.0 * a).abs() < 1e-12);
    let w = r["omega"].as_f64().unwrap();
    assert!((r["acceleration"].as_f64().unwrap() - w * w * 6.0 * a).abs() < 1e-9);
    // No family: U from the Strouhal number, U = f D / St.
    assert!((r["u_peak"].as_f64().unwrap() - f * 6.0 / 0.12).abs() < 1e-9);
    assert_eq!(r["u_peak_source"], "strouhal");
    // JTG/T 3360-01-2018: 0.04/f m.
    assert!((r["allowable_m"].as_f64().unwrap() - 0.04 / f).abs() < 1e-12);
    assert_eq!(r["passes"].as_bool().unwrap(), 6.0 * a <= 0.04 / f);
    // λ_vdP of a sine, from the van der Pol path.
    assert!((r["lambda_vdp"].as_f64().unwrap() - (4.0f64 / 3.0).sqrt()).abs() < 1e-6);
    assert!(r["lambda"].as_f64().unwrap() > 1.0);
    // At the damping required the envelope peak is the allowable amplitude: H̄(a_allow)
    // equals that damping's level; check by running at it.
    let xi = r["damping_required"].as_f64().unwrap();
    write(
        dir.path(),
        "req.toml",
        &format!(
            "{HEAD}\n[bridge]\ndamping = [{xi}]\n[[bridge.mode]]\nname = \"m1\"\nfrequency = 0.2\nmass = 30.0e3\nshape = \"m1.csv\"\n"
        ),
    );
    let (ok, out, err) = vivpeak(dir.path(), &["run", "req.toml", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let got = v["modes"][0]["amax_m"].as_f64().unwrap();
    assert!((got - 0.04 / f).abs() < 1e-5 * got, "{got} vs {}", 0.04 / f);
    // Text output names the mode and has its table.
    let (ok, out, _) = vivpeak(dir.path(), &["run", "case.toml"]);
    assert!(ok);
    assert!(
        out.contains("Mode \"m1\"") && out.contains("λ vdP"),
        "{out}"
    );
}

#[test]
fn a_girder_alone_gives_its_modes() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "case.toml",
        &format!(
            "{HEAD}\n[bridge]\ndamping = [0.003]\nallowable_acceleration = 0.5\n[bridge.girder]\nspans = [400.0]\nstiffness = 2.0e12\nmass = 3.0e4\nmodes = 2\nelements = 60\n"
        ),
    );
    let (ok, out, err) = vivpeak(dir.path(), &["run", "case.toml", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rows = v["modes"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for (n, r) in rows.iter().enumerate() {
        let k = (n + 1) as f64 * PI / 400.0;
        let exact = k * k * (2.0e12f64 / 3.0e4).sqrt();
        let w = r["omega"].as_f64().unwrap();
        assert!((w - exact).abs() < 1e-5 * exact, "{w} vs {exact}");
        assert!((r["mass"].as_f64().unwrap() - 3.0e4).abs() < 1e-6);
        assert!((r["allowable_m"].as_f64().unwrap() - 0.5 / (w * w)).abs() < 1e-12);
    }
}

/// The bad-input table: each case must fail with exit code 2, naming file, line and problem.
#[test]
fn bad_bridge_inputs_get_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "ok.csv", &sine_csv(11, 100.0));
    write(d, "two.csv", "x,phi\n0,0\n1,1\n");
    write(d, "back.csv", "x,phi\n0,0\n1,1\n2,0.5\n1,0.7\n3,0\n");
    write(d, "zero.csv", "x,phi\n0,0\n1,0\n2,0\n");
    write(d, "text.csv", "x,phi\n0,0\n1,abc\n2,0\n");
    write(d, "badmass.csv", "x,phi,mass\n0,0,1\n1,1,-3\n2,0,1\n");
    let mode = |extra: &str| {
        format!("{HEAD}\n[bridge]\ndamping = [0.002]\n[[bridge.mode]]\nname = \"m\"\n{extra}\n")
    };
    let cases: Vec<(&str, String, &[&str])> = vec![
        ("two points", mode("omega = 1.0\nmass = 3e4\nshape = \"two.csv\""), &["two.csv", "at least 3"]),
        ("x back", mode("omega = 1.0\nmass = 3e4\nshape = \"back.csv\""), &["back.csv", "line 5", "x = 1 is given twice with different phi: 1 on line 3 and 0.7 here, 30.00 % of max |φ| apart, more than the 0.1 %"]),
        ("zero", mode("omega = 1.0\nmass = 3e4\nshape = \"zero.csv\""), &["zero.csv", "zero everywhere"]),
        ("text", mode("omega = 1.0\nmass = 3e4\nshape = \"text.csv\""), &["text.csv", "line 3", "not a number"]),
        ("bad mass col", mode("omega = 1.0\nshape = \"badmass.csv\""), &["badmass.csv", "line 3", "mass"]),
        ("missing file", mode("omega = 1.0\nmass = 3e4\nshape = \"nope.csv\""), &["nope.csv", "no such file"]),
        ("no omega", mode("mass = 3e4\nshape = \"ok.csv\""), &["case.toml", "omega", "missing"]),
        ("both omega", mode("omega = 1.0\nfrequency = 0.2\nmass = 3e4\nshape = \"ok.csv\""), &["line", "not both"]),
        ("no mass", mode("omega = 1.0\nshape = \"ok.csv\""), &["mass", "missing"]),
        ("neg mass", mode("omega = 1.0\nmass = -3\nshape = \"ok.csv\""), &["line", "mass", "positive"]),
        ("no shape", mode("omega = 1.0\nmass = 3e4"), &["shape", "missing"]),
        ("girder_mode no girder", mode("omega = 1.0\nmass = 3e4\ngirder_mode = 1"), &["girder_mode", "[bridge.girder]"]),
        ("typo", mode("omega = 1.0\nmass = 3e4\nshap = \"ok.csv\""), &["line", "unknown key `shap`", "did you mean `shape`"]),
        ("damping 5", format!("{HEAD}\n[bridge]\ndamping = [5.0]\n[bridge.girder]\nspans = [100.0]\nstiffness = 1e10\nmass = 1e4\n"), &["line", "damping", "5 is a damping ratio of 500 %"]),
        // Per cent typed as ratios ran at 30 to 75 % and printed "PASSES".
        ("damping in per cent", format!("{HEAD}\n[bridge]\ndamping = [0.3, 0.5, 0.75]\n[bridge.girder]\nspans = [100.0]\nstiffness = 1e10\nmass = 1e4\n"), &["line", "[bridge] damping", "0.3 is a damping ratio of 30 %", "a ratio, not a percentage", "0.5 % is 0.005"]),
        ("empty damping", format!("{HEAD}\n[bridge]\ndamping = []\n[bridge.girder]\nspans = [100.0]\nstiffness = 1e10\nmass = 1e4\n"), &["damping", "empty"]),
        ("no modes", format!("{HEAD}\n[bridge]\ndamping = [0.002]\n"), &["no modes"]),
        ("neg span", format!("{HEAD}\n[bridge]\ndamping = [0.002]\n[bridge.girder]\nspans = [100.0, -5.0]\nstiffness = 1e10\nmass = 1e4\n"), &["line", "spans", "positive"]),
        ("ei per span", format!("{HEAD}\n[bridge]\ndamping = [0.002]\n[bridge.girder]\nspans = [100.0, 50.0]\nstiffness = [1e10, 1e10, 1e10]\nmass = 1e4\n"), &["line", "stiffness", "3 values for 2 spans"]),
        ("neg tension", format!("{HEAD}\n[bridge]\ndamping = [0.002]\n[bridge.girder]\nspans = [100.0]\nstiffness = 1e10\nmass = 1e4\ntension = -1.0\n"), &["line", "tension"]),
        ("modes 0", format!("{HEAD}\n[bridge]\ndamping = [0.002]\n[bridge.girder]\nspans = [100.0]\nstiffness = 1e10\nmass = 1e4\nmodes = 0\n"), &["line", "modes", "from 1"]),
        ("a span of nothing", format!("{HEAD}\n[bridge]\ndamping = [0.002]\n[bridge.girder]\nspans = [1e-9, 400.0, 1e-9]\nstiffness = 1e10\nmass = 1e4\nmodes = 1\n"), &["[bridge.girder]", "span 1 is 0.000000001 m, less than 0.001 of the longest span (400 m)"]),
        ("no elements", format!("{HEAD}\n[bridge]\ndamping = [0.002]\n[bridge.girder]\nspans = [100.0, 400.0, 100.0]\nstiffness = 1e10\nmass = 1e4\nmodes = 1\nelements = 0\n"), &["[bridge.girder] elements", "from 12 to 600"]),
        ("too few elements", format!("{HEAD}\n[bridge]\ndamping = [0.002]\n[bridge.girder]\nspans = [100.0, 400.0, 100.0]\nstiffness = 1e10\nmass = 1e4\nmodes = 1\nelements = 2\n"), &["[bridge.girder] elements", "from 12 to 600"]),
        ("too many modes", format!("{HEAD}\n[bridge]\ndamping = [0.002]\n[bridge.girder]\nspans = [100.0]\nstiffness = 1e10\nmass = 1e4\nmodes = 50\nelements = 4\n"), &["degrees of freedom"]),
        ("below_data", format!("{HEAD}\n[bridge]\ndamping = [0.002]\nbelow_data = \"clamp\"\n[bridge.girder]\nspans = [100.0]\nstiffness = 1e10\nmass = 1e4\n"), &["line", "below_data", "hold"]),
        ("both limits", format!("{HEAD}\n[bridge]\ndamping = [0.002]\nallowable = 0.1\nallowable_acceleration = 0.3\n[bridge.girder]\nspans = [100.0]\nstiffness = 1e10\nmass = 1e4\n"), &["line", "not both"]),
    ];
    for (what, text, needles) in cases {
        write(d, "case.toml", &text);
        let (ok, _, err) = vivpeak(d, &["run", "case.toml"]);
        assert!(!ok, "{what}: should fail");
        assert!(!err.contains("panicked"), "{what}: {err}");
        for n in needles {
            assert!(err.contains(n), "{what}: `{n}` not in: {err}");
        }
    }
}

#[test]
fn the_bundled_bridges_run_and_the_envelope_is_above_df() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    for case in [
        "examples/cable-stayed/case.toml",
        "examples/suspension/case.toml",
    ] {
        let (ok, out, err) = vivpeak(&root, &["run", case, "--json", "-q"]);
        assert!(ok, "{case}: {err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        let rows = v["modes"].as_array().unwrap();
        assert_eq!(rows.len(), 5 * 8);
        for r in rows {
            if let (Some(e), Some(d)) = (r["amax"].as_f64(), r["amax_df"].as_f64()) {
                // The family's upper boundary equals the envelope at its tabulated amplitudes;
                // between them PCHIP may differ slightly, hence the small margin.
                assert!(
                    e >= d * 0.99,
                    "{case} {}: envelope {e} below DF {d}",
                    r["name"]
                );
            }
        }
        // Sec. 5.3 (Figs. 13b, 14b): the mode-shape correction factor λ of the envelope and
        // DF models falls as ξ0 rises; van der Pol's does not depend on ξ0; the envelope's
        // λ lies above the DF model's (its peaks are the higher).
        let mut names: Vec<&str> = rows.iter().map(|r| r["name"].as_str().unwrap()).collect();
        names.dedup();
        for name in names {
            let mut m: Vec<&serde_json::Value> =
                rows.iter().filter(|r| r["name"] == name).collect();
            m.sort_by(|a, b| {
                a["damping"]
                    .as_f64()
                    .unwrap()
                    .total_cmp(&b["damping"].as_f64().unwrap())
            });
            let col = |k: &str| -> Vec<f64> { m.iter().filter_map(|r| r[k].as_f64()).collect() };
            let (env, df, vdp) = (col("lambda"), col("lambda_df"), col("lambda_vdp"));
            assert_eq!(env.len(), m.len(), "{case} {name}");
            assert!(df.len() >= 4, "{case} {name}: {df:?}");
            for l in [&env, &df] {
                assert!(l.windows(2).all(|w| w[1] < w[0]), "{case} {name}: λ {l:?}");
            }
            assert!(
                vdp.windows(2).all(|w| (w[1] - w[0]).abs() < 1e-9),
                "{case} {name}: {vdp:?}"
            );
            for r in &m {
                if let (Some(e), Some(d)) = (r["lambda"].as_f64(), r["lambda_df"].as_f64()) {
                    assert!(e > d, "{case} {name}: λ envelope {e} ≤ λ DF {d}");
                }
            }
        }
    }
}

/// A single 1000 m span from `[bridge.girder]` with the Marra envelope and van der Pol:
/// every mode answers (no null, no NaN, the peaks settle), and the damping required is the
/// exact sine's ρD²H̄(a_allow)/(2m), H̄ by Simpson's rule, H1* held below A = 0.011.
#[test]
fn a_single_span_girder_answers_every_mode_with_the_exact_sines_damping_required() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "case.toml",
        r#"
[air]
density = 1.225
[section]
width = 24.0
depth = 6.0
[aero.envelope]
p0 = -0.6007375220397368
terms = [ { p = 25063.131432395967, c = 0.001398001681499896 },
          { p = 74.74679687993105, c = 0.01811759773794742 } ]
amplitude_range = [0.011, 0.06545]
[aero.vdp]
h0 = 31.879973999076057
epsilon = 1137.618282022777
[bridge]
damping = [0.001, 0.003]
allowable = 0.2
[bridge.girder]
spans = [1000.0]
stiffness = 2.0e12
mass = 30.0e3
"#,
    );
    let (ok, out, err) = vivpeak(dir.path(), &["run", "case.toml", "--json", "-q"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rows = v["modes"].as_array().unwrap();
    assert_eq!(
        rows.len(),
        5 * 2,
        "five girder modes (the default) × two dampings"
    );
    // H̄(a_allow) of the exact sine (the same for every number of half waves), Eq. 12 held
    // at its value at A = 0.011 below it; Simpson's rule with 10^5 intervals on [0, π].
    let (p0, terms) = (
        -0.6007375220397368,
        [
            (25063.131432395967, 0.001398001681499896),
            (74.74679687993105, 0.01811759773794742),
        ],
    );
    let h1 = |a: f64| p0 + terms.iter().map(|(p, c)| p * (-a / c).exp()).sum::<f64>();
    let a_allow = 0.2 / 6.0;
    let n = 100_000;
    let (mut num, mut den) = (0.0, 0.0);
    for i in 0..=n {
        let u = PI * i as f64 / n as f64;
        let w = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let s = u.sin();
        num += w * s * s * h1((a_allow * s).max(0.011));
        den += w * s * s;
    }
    let xi_req = 1.225 * 6.0 * 6.0 * (num / den) / (2.0 * 30.0e3);
    assert!((xi_req - 0.0118669).abs() < 1e-6, "reference {xi_req}");
    for r in rows {
        let what = format!("{} at ξ0 = {}", r["name"], r["damping"]);
        for key in ["amax", "amax_vdp", "lambda", "amax_m"] {
            let x = r[key].as_f64();
            assert!(
                x.is_some_and(|x| x.is_finite() && x > 0.0),
                "{what}: {key} = {}",
                r[key]
            );
        }
        assert!(r["passes"].is_boolean(), "{what}: passes = {}", r["passes"]);
        assert_eq!(r["tail"], "settles", "{what}");
        assert!(
            (r["mass"].as_f64().unwrap() - 30.0e3).abs() < 1e-6 * 30.0e3,
            "{what}"
        );
        let got = r["damping_required"].as_f64();
        assert!(
            got.is_some_and(|g| (g - xi_req).abs() <= 2e-3 * xi_req),
            "{what}: damping_required {} vs the exact sine's {xi_req}",
            r["damping_required"]
        );
    }
}

/// A shape file as an FE program may write it — from the far end, each support node twice,
/// x in millimetres — or with x in absurd units gives the designer's numbers of the plain
/// file.
#[test]
fn an_fe_export_in_any_order_and_unit_gives_the_same_rows() {
    let dir = tempfile::tempdir().unwrap();
    let plain = sine_csv(401, 1000.0);
    let mut rows: Vec<&str> = plain.lines().skip(1).collect();
    rows.reverse();
    let mut fe = String::from("x,phi\n");
    for (i, r) in rows.iter().enumerate() {
        let (x, p) = r.split_once(',').unwrap();
        let line = format!("{},{p}\n", x.parse::<f64>().unwrap() * 1000.0);
        fe.push_str(&line);
        if i % 100 == 0 {
            fe.push_str(&line);
        }
    }
    write(dir.path(), "plain.csv", &plain);
    write(dir.path(), "fe.csv", &fe);
    // x in units of 1e-150 m or 1e155 m: only ratios of x enter (h0·h1 of the quadrature
    // had underflowed and overflowed there).
    for (name, scale) in [("tiny.csv", 1e-150), ("huge.csv", 1e155)] {
        let mut t = String::from("x,phi\n");
        for r in plain.lines().skip(1) {
            let (x, p) = r.split_once(',').unwrap();
            t.push_str(&format!("{:e},{p}\n", x.parse::<f64>().unwrap() * scale));
        }
        write(dir.path(), name, &t);
    }
    let mut json = Vec::new();
    for f in ["plain.csv", "fe.csv", "tiny.csv", "huge.csv"] {
        write(
            dir.path(),
            "case.toml",
            &format!(
                "{HEAD}\n[bridge]\ndamping = [0.001, 0.003]\nallowable = 0.2\n[[bridge.mode]]\nname = \"m\"\nfrequency = 0.2\nmass = 30.0e3\nshape = \"{f}\"\n"
            ),
        );
        let (ok, out, err) = vivpeak(dir.path(), &["run", "case.toml", "--json"]);
        assert!(ok, "{f}: {err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        json.push(v["modes"].clone());
    }
    for (a, b) in json[0]
        .as_array()
        .unwrap()
        .iter()
        .zip(json[1].as_array().unwrap())
    {
        for key in ["amax", "amax_vdp", "lambda", "amax_m", "damping_required"] {
            let (x, y) = (a[key].as_f64().unwrap(), b[key].as_f64().unwrap());
            assert!((x - y).abs() <= 1e-9 * x.abs(), "{key}: {x} vs {y}");
        }
        assert_eq!(a["passes"], b["passes"]);
    }
}

/// Every mode's shape file is one of the case's inputs (the files an output must never
/// replace), in case order, however the shapes were spread over the threads that read them.
/// (They were collected only on the thread that read the case: from this test's thread,
/// which is not one of the pool's, none of them was.)
#[test]
fn every_shape_file_is_an_input_of_the_case() {
    let dir = tempfile::tempdir().unwrap();
    let mut case = format!("{HEAD}\n[bridge]\ndamping = [0.002]\n");
    for m in 1..=8 {
        write(dir.path(), &format!("m{m}.csv"), &sine_csv(201, 500.0));
        case.push_str(&format!(
            "[[bridge.mode]]\nfrequency = {}\nmass = 30.0e3\nshape = \"m{m}.csv\"\n",
            0.1 * m as f64
        ));
    }
    write(dir.path(), "case.toml", &case);
    let path = dir.path().join("case.toml");
    for _ in 0..5 {
        let case = vivpeak_cli::case::Case::load(&path).unwrap();
        let names: Vec<String> = case
            .inputs
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        let want: Vec<String> = std::iter::once("case.toml".to_string())
            .chain((1..=8).map(|m| format!("m{m}.csv")))
            .collect();
        assert_eq!(names, want);
    }
}

/// Two modes of one name were assessed as one (the second's rows under the first's
/// frequency and allowable amplitude, its larger required damping lost); an empty name
/// keyed nothing. Both are refused at the name's line, and so is an explicit name that
/// repeats the default one of another entry.
#[test]
fn mode_names_are_distinct_and_not_blank() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "m.csv", &sine_csv(101, 500.0));
    let mode = |name: &str, f: f64| {
        format!("[[bridge.mode]]\n{name}frequency = {f}\nmass = 30.0e3\nshape = \"m.csv\"\n")
    };
    // The line of the `n`-th (from 0) line of `text` that starts with `start`.
    let line = |text: &str, start: &str, n: usize| {
        text.lines()
            .enumerate()
            .filter(|(_, l)| l.starts_with(start))
            .nth(n)
            .unwrap()
            .0
            + 1
    };
    let cases = [
        (
            vec![mode("name = \"m1\"\n", 0.2), mode("name = \"m1\"\n", 0.3)],
            (
                "name",
                1,
                "\"m1\" is also the name of mode 1",
                Some(("name", 0)),
            ),
        ),
        (
            vec![mode("", 0.2), mode("name = \"mode 1\"\n", 0.3)],
            (
                "name",
                0,
                "\"mode 1\" is also the name of mode 1",
                Some(("[[bridge.mode]]", 0)),
            ),
        ),
        (
            vec![mode("name = \"  \"\n", 0.2)],
            ("name", 0, "is empty", None),
        ),
    ];
    for (modes, (at, n, problem, first)) in cases {
        let text = format!("{HEAD}\n[bridge]\ndamping = [0.002]\n{}", modes.concat());
        write(dir.path(), "case.toml", &text);
        let (ok, _, err) = vivpeak(dir.path(), &["run", "case.toml"]);
        assert!(!ok, "accepted:\n{text}");
        let mut want = format!(
            "line {}: [[bridge.mode]] name: {problem}",
            line(&text, at, n)
        );
        if let Some((s, k)) = first {
            want.push_str(&format!(" (line {})", line(&text, s, k)));
        }
        assert!(err.contains(&want), "{err}\nwanted {want}\nfor\n{text}");
    }
    // Renamed, the same modes are two: the verdict governs by the stiffer-damping one.
    let text = format!(
        "{HEAD}\n[bridge]\ndamping = [0.002]\n{}{}",
        mode("name = \"m1\"\n", 0.2),
        mode("name = \"m2\"\n", 0.3)
    );
    write(dir.path(), "case.toml", &text);
    let (ok, out, err) = vivpeak(dir.path(), &["run", "case.toml", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["verdict"]["modes"].as_array().unwrap().len(), 2);
}

/// A half sine exported at 11, 15 or 21 points (an FE model of 10 to 20 elements) answers
/// as the same sine at 20 001 points: the span averages are summed on the spline through
/// the points. Summed over the points themselves, 11 gave A_max 0.65 % and the required
/// damping 2 % off (15 points: 0.4 % below, unconservative), under a warning that claimed
/// 1e-3.
#[test]
fn a_coarse_fe_export_answers_as_the_fine_shape() {
    let dir = tempfile::tempdir().unwrap();
    let answer = |n: usize| {
        write(dir.path(), "m.csv", &sine_csv(n, 1000.0));
        write(
            dir.path(),
            "case.toml",
            &format!(
                "{HEAD}\n[bridge]\ndamping = [0.002, 0.005]\n[[bridge.mode]]\nfrequency = 0.2\nmass = 30.0e3\nshape = \"m.csv\"\n"
            ),
        );
        let (ok, out, err) = vivpeak(dir.path(), &["run", "case.toml", "--json"]);
        assert!(ok, "{err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        let rows = v["modes"].as_array().unwrap().clone();
        let take = |k: &str| {
            rows.iter()
                .map(|r| r[k].as_f64().unwrap())
                .collect::<Vec<_>>()
        };
        (take("amax"), take("damping_required"), err)
    };
    let (fine_a, fine_req, fine_err) = answer(20_001);
    assert!(!fine_err.contains("far apart"), "{fine_err}");
    // 41 points (|Δφ| = 0.08) are resampled too, without a warning: the spline between
    // such points is the sine to 1e-6.
    // An even count has no point on the antinode: the amplitude is at the spline's largest
    // deflection, between the two middle points (it was at the largest given point: 10
    // points read 1.5 % low, and the damping required 2.3 %, unconservative).
    for (n, warned) in [
        (10, true),
        (11, true),
        (15, true),
        (16, true),
        (21, true),
        (41, false),
    ] {
        let (a, req, err) = answer(n);
        assert_eq!(
            err.contains("the mode shape's points are far apart"),
            warned,
            "{n}: {err}"
        );
        for (x, y) in a.iter().chain(&req).zip(fine_a.iter().chain(&fine_req)) {
            assert!((x / y - 1.0).abs() < 2e-4, "{n} points: {x} against {y}");
        }
    }
}

/// `modal_mass` is the generalised mass ∫ m φ² dx of the shape as the file gives it, as an
/// FE program reports the two: a shape of amplitude 2 (∫φ² = 4·L/2) and one normalised to
/// unit modal mass (M = 1) both give m_eq = m (it was read against the shape scaled to
/// max |φ| = 1: 4 times m for the first, an unconservative peak; 1/(m·4·L/2) for the second).
#[test]
fn a_modal_mass_belongs_to_the_shape_as_the_file_gives_it() {
    let dir = tempfile::tempdir().unwrap();
    let (len, m) = (1000.0, 30.0e3);
    write(dir.path(), "two.csv", &sine_csv(401, len));
    // Mass-normalised: φ/√M with M = m·∫(2 sin)² dx = m·4·L/2.
    let big_m = m * 4.0 * len / 2.0;
    let mut unit = String::from("x,phi\n");
    for r in sine_csv(401, len).lines().skip(1) {
        let (x, p) = r.split_once(',').unwrap();
        unit.push_str(&format!(
            "{x},{:e}\n",
            p.parse::<f64>().unwrap() / big_m.sqrt()
        ));
    }
    write(dir.path(), "unit.csv", &unit);
    let mut rows = Vec::new();
    for (shape, mass) in [
        ("two.csv", format!("mass = {m:e}")),
        ("two.csv", format!("modal_mass = {big_m:e}")),
        ("unit.csv", "modal_mass = 1.0".to_string()),
    ] {
        write(
            dir.path(),
            "case.toml",
            &format!(
                "{HEAD}\n[bridge]\ndamping = [0.001, 0.003]\nallowable = 0.2\n[[bridge.mode]]\nname = \"m\"\nfrequency = 0.2\n{mass}\nshape = \"{shape}\"\n"
            ),
        );
        let (ok, out, err) = vivpeak(dir.path(), &["run", "case.toml", "--json"]);
        assert!(ok, "{shape} {mass}: {err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        let row = v["modes"][0].clone();
        let got = row["mass"].as_f64().unwrap();
        assert!((got / m - 1.0).abs() < 1e-6, "{shape} {mass}: m_eq = {got}");
        rows.push(row);
    }
    for r in &rows[1..] {
        let (a, b) = (
            rows[0]["amax_m"].as_f64().unwrap(),
            r["amax_m"].as_f64().unwrap(),
        );
        assert!((a - b).abs() <= 1e-6 * a, "{a} vs {b}");
    }
}

/// Numbers no bridge deck has are answered, with a warning that names the mode, the value
/// and the likely slip; a plain mode has none of them.
#[test]
fn implausible_modes_are_answered_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "sine.csv", &sine_csv(401, 1000.0));
    // Half a sine: its largest |φ| at its end (a cantilever, or part of the deck).
    let mut half = String::from("x,phi\n");
    for i in 0..201 {
        let x = 2.5 * i as f64;
        half.push_str(&format!("{x},{}\n", (PI * x / 1000.0).sin()));
    }
    write(dir.path(), "half.csv", &half);
    let run = |mode: &str| {
        write(
            dir.path(),
            "case.toml",
            &format!(
                "{HEAD}\n[bridge]\ndamping = [0.003]\n[[bridge.mode]]\nname = \"m\"\n{mode}\n"
            ),
        );
        let (ok, _, err) = vivpeak(dir.path(), &["run", "case.toml"]);
        assert!(ok, "{mode}: {err}");
        crate::util::joined(&err)
    };
    let plain = run("frequency = 0.2\nmass = 3.0e4\nshape = \"sine.csv\"");
    assert!(
        !plain.contains("outside the") && !plain.contains("at its end"),
        "{plain}"
    );
    let fast = run("frequency = 200.0\nmass = 3.0e4\nshape = \"sine.csv\"");
    assert!(
        fast.contains("m: f = 200 Hz is outside the 0.02 to 20 Hz"),
        "{fast}"
    );
    let tonnes = run("frequency = 0.2\nmass = 30.0\nshape = \"sine.csv\"");
    assert!(
        tonnes.contains("m_eq = 30 kg/m is outside the 50 to"),
        "{tonnes}"
    );
    let part = run("frequency = 0.2\nmass = 3.0e4\nshape = \"half.csv\"");
    assert!(
        part.contains("m: the shape's largest |φ| is at its end (x = 500)"),
        "{part}"
    );
    // A uniform shape (the rigid deck's) has its largest |φ| everywhere: no warning.
    write(dir.path(), "flat.csv", "x,phi\n0,1\n500,1\n1000,1\n");
    let flat = run("frequency = 0.2\nmass = 3.0e4\nshape = \"flat.csv\"");
    assert!(!flat.contains("at its end"), "{flat}");
}

/// A girder's `modes` count below the mode the entries take says so (the entries act).
#[test]
fn a_girder_count_below_the_mode_taken_is_warned() {
    let dir = tempfile::tempdir().unwrap();
    let girder = "[bridge.girder]\nspans = [400.0]\nstiffness = 2.0e12\nmass = 3.0e4\n";
    let run = |modes: u32| {
        write(
            dir.path(),
            "case.toml",
            &format!("{HEAD}\n[bridge]\ndamping = [0.003]\n[[bridge.mode]]\nname = \"m\"\ngirder_mode = 2\n{girder}modes = {modes}\n"),
        );
        let (ok, out, err) = vivpeak(dir.path(), &["run", "case.toml", "--json"]);
        assert!(ok, "{err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        (v["modes"].clone(), crate::util::joined(&err))
    };
    let (out1, err1) = run(1);
    assert!(
        err1.contains("[bridge.girder] modes: modes = 1 is not what is assessed"),
        "{err1}"
    );
    let (out2, err2) = run(2);
    assert!(!err2.contains("not what is assessed"), "{err2}");
    // The same mode is assessed either way.
    assert_eq!(out1, out2);
}

/// `fit = "none"` on curves that start at different amplitudes (Ur 8 from 0.002, Ur 9 from
/// 0.01): the DF model holds each curve at its own first value below it, the boundary only
/// below the family's smallest, so on a flexible deck the boundary's peak can fall below the
/// DF's. It did so silently (against Sec. 5.3: the envelope model is conservative); now a
/// warning names it and the larger, DF answer.
#[test]
fn a_boundary_below_the_df_model_on_a_flexible_deck_is_said() {
    let dir = tempfile::tempdir().unwrap();
    let mut fam = String::from("ur,amplitude,h1\n");
    for i in 0..30 {
        let a = 0.002 + 0.002 * i as f64;
        fam.push_str(&format!("8.0,{a},{}\n", 10.0 - 150.0 * a));
    }
    for i in 0..26 {
        let a = 0.01 + 0.002 * i as f64;
        fam.push_str(&format!("9.0,{a},{}\n", 30.0 - 500.0 * a));
    }
    write(dir.path(), "family.csv", &fam);
    write(dir.path(), "s1.csv", &sine_csv(601, 300.0));
    write(
        dir.path(),
        "case.toml",
        "[section]\nwidth = 24.0\ndepth = 6.0\n[aero]\nfamily = \"family.csv\"\nfit = \"none\"\n[bridge]\ndamping = [0.01, 0.015, 0.02]\nallowable = 0.5\n[[bridge.mode]]\nname = \"sine\"\nfrequency = 0.3\nmass = 20000\nshape = \"s1.csv\"\n",
    );
    let (ok, out, err) = vivpeak(dir.path(), &["run", "case.toml", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let below = v["modes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["amax"].as_f64().unwrap() < r["amax_df"].as_f64().unwrap())
        .count();
    assert!(below > 0, "the case no longer shows it: {out}");
    let err = crate::util::joined(&err);
    assert!(
        err.contains("sine: the measured boundary's peak (fit = \"none\") is below the DF model's"),
        "{err}"
    );
}

/// `fit = "none"`, a curve (Ur 8) still above the level where its data end at 0.5 %: the
/// flexible peak is not known, only that it exceeds the other curve's 0.056, which already
/// fails the limit: FAIL, not "—" (a regression of the not-known rule, review helper-13).
/// The same family with a measured peak among the points: the curves' ends do not decide.
#[test]
fn a_peak_known_only_to_exceed_a_failing_amplitude_fails() {
    let dir = tempfile::tempdir().unwrap();
    let mut fam = String::from("ur,amplitude,h1\n");
    for i in 0..=10 {
        let a = 0.01 + 0.002 * i as f64;
        fam.push_str(&format!("8,{a},{}\n", 40.0 - 1750.0 * (a - 0.01)));
    }
    for i in 0..=10 {
        let a = 0.01 + 0.005 * i as f64;
        fam.push_str(&format!("9,{a},{}\n", 30.0 - 620.0 * (a - 0.01)));
    }
    write(dir.path(), "family.csv", &fam);
    write(dir.path(), "fine.csv", &sine_csv(2001, 300.0));
    let case = "[air]\ndensity = 1.225\n[section]\nwidth = 24.0\ndepth = 6.0\n[aero]\nfamily = \"family.csv\"\nfit = \"none\"\n[bridge]\ndamping = [0.005, 0.03]\n[[bridge.mode]]\nname = \"m\"\nfrequency = 0.3\nmass = 30000\nshape = \"fine.csv\"\n";
    write(dir.path(), "case.toml", case);
    let (ok, out, err) = vivpeak(dir.path(), &["run", "case.toml", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let r = &v["modes"][0];
    assert_eq!(r["tail"], "above_range", "{r}");
    assert_eq!(r["passes"], false, "{r}");
    assert_eq!(v["verdict"]["passes"], false);
    // Measured peaks up to A = 0.055 among the points: the boundary is theirs there, and
    // the rows are known (they had turned "not known" with the DF's tail).
    write(
        dir.path(),
        "peaks.csv",
        "scruton,amplitude
3.0,0.055
8.0,0.045
",
    );
    write(
        dir.path(),
        "case.toml",
        &case.replace(
            "fit = \"none\"\n",
            "fit = \"none\"\npeaks = \"peaks.csv\"\n",
        ),
    );
    let (ok, out, err) = vivpeak(dir.path(), &["run", "case.toml", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let r = &v["modes"][0];
    assert_eq!(r["tail"], "settles", "{r}");
    assert!(r["amax"].as_f64().is_some(), "{r}");
}

/// A coarse shape whose spline rises far above its points is refused; one a little above
/// them (4 points of a half sine: 15 %) is answered with a warning that says so.
#[test]
fn a_spline_far_above_its_points_is_refused_and_a_little_above_warned() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "wild.csv",
        "x,phi\n0,0\n0.001,1\n100,0.9\n100.001,0\n",
    );
    write(dir.path(), "four.csv", &sine_csv(4, 300.0));
    let run = |shape: &str| {
        write(
            dir.path(),
            "case.toml",
            &format!("{HEAD}\n[bridge]\ndamping = [0.003]\n[[bridge.mode]]\nname = \"m\"\nfrequency = 0.3\nmass = 3.0e4\nshape = \"{shape}\"\n"),
        );
        vivpeak(dir.path(), &["run", "case.toml"])
    };
    let (ok, _, err) = run("wild.csv");
    assert!(!ok);
    assert!(
        err.contains("wild.csv")
            && err.contains("the natural cubic spline through its points rises"),
        "{err}"
    );
    let (ok, _, err) = run("four.csv");
    assert!(ok, "{err}");
    let err = crate::util::joined(&err);
    assert!(
        err.contains("m: the natural cubic spline through the shape's points rises"),
        "{err}"
    );
}

/// A node given twice whose φ agree but whose mass differs is refused naming the mass.
#[test]
fn a_mass_step_at_a_node_is_named_as_the_mass() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "dup.csv",
        "x,phi,mass\n0,0,2e4\n100,0.6,2e4\n150,1,2e4\n150,0.999,3e4\n200,0.6,3e4\n300,0,3e4\n",
    );
    write(
        dir.path(),
        "case.toml",
        &format!("{HEAD}\n[bridge]\ndamping = [0.003]\n[[bridge.mode]]\nname = \"m\"\nfrequency = 0.3\nshape = \"dup.csv\"\n"),
    );
    let (ok, _, err) = vivpeak(dir.path(), &["run", "case.toml"]);
    assert!(!ok);
    assert!(err.contains("line 5: column `mass`: x = 150 is given twice with different mass: 20000 on line 4 and 30000 here"), "{err}");
}

#[test]
fn a_damping_ratio_above_5_percent_is_answered_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "m1.csv", &sine_csv(101, 1000.0));
    write(
        dir.path(),
        "case.toml",
        &format!(
            "{HEAD}\n[bridge]\ndamping = [0.002, 0.08]\n[[bridge.mode]]\nname = \"m1\"\nfrequency = 0.2\nmass = 30.0e3\nshape = \"m1.csv\"\n"
        ),
    );
    let (ok, _, err) = vivpeak(dir.path(), &["run", "case.toml"]);
    assert!(ok, "{err}");
    assert!(
        err.contains("[bridge] damping: a damping ratio of 0.08 is 8 % of critical"),
        "{err}"
    );
}

#[test]
fn an_implausible_section_is_answered_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    for (depth, want) in [
        (
            "3000.0",
            "B/D = 0.008 (B = 24 m, D = 3000 m) is outside 0.5 to 30",
        ),
        ("3000.0", "depth D = 3000 m is more than 20 m"),
        ("0.001", "less than 5 mm"),
    ] {
        write(
            dir.path(),
            "case.toml",
            &format!(
                "{}\n[sectional]\nscruton = [10.0]\n",
                HEAD.replace("depth = 6.0", &format!("depth = {depth}"))
            ),
        );
        let (ok, _, err) = vivpeak(dir.path(), &["run", "case.toml"]);
        assert!(ok, "{err}");
        assert!(err.contains(want), "{depth}: {err}");
    }
    // A deck of B/D = 4 is not warned about.
    write(
        dir.path(),
        "case.toml",
        &format!("{HEAD}\n[sectional]\nscruton = [10.0]\n"),
    );
    let (_, _, err) = vivpeak(dir.path(), &["run", "case.toml"]);
    assert!(!err.contains("[section]:"), "{err}");
}
