//! `vivpeak simulate` of a single bridge mode (Eq. 10b, `[simulate] mode` + `damping`): the
//! real binary in a temporary directory, against an independent quadrature of H̄ and the
//! bridge job's own numbers.

use crate::util::run_in as vivpeak;
use std::f64::consts::PI;
use std::path::Path;

const RHO: f64 = 1.22;
const B: f64 = 0.3;
const D: f64 = 0.075;
const MASS: f64 = 7.19;
const OMEGA: f64 = 49.5;
const XI: f64 = 0.002;
/// The envelope's data range: below 0.01 it is held (the bridge job's default rule).
const LO: f64 = 0.01;

const CASE: &str = r#"
[air]
density = 1.22

[section]
width = 0.3
depth = 0.075

[aero.envelope]
p0 = -0.8
terms = [{ p = 45.0, c = 0.012 }, { p = 9.0, c = 0.05 }]
amplitude_range = [0.01, 0.1]

[aero.vdp]
h0 = 30.0
epsilon = 1000.0

[bridge]
damping = [0.002]

[[bridge.mode]]
name = "mode 1"
omega = 49.5
mass = 7.19
shape = "shape.csv"

[simulate]
mode = "mode 1"
damping = 0.002
initial_amplitude = 0.001
duration = 100.0
"#;

/// A one-span sine mode of 201 points, scaled and signed arbitrarily (the tool normalises).
fn setup(case: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let mut s = String::from("x,phi\n");
    let n = 201;
    for i in 0..n {
        let x = 100.0 * i as f64 / (n - 1) as f64;
        s.push_str(&format!("{x},{}\n", -3.0 * (PI * x / 100.0).sin()));
    }
    std::fs::write(dir.path().join("shape.csv"), s).unwrap();
    std::fs::write(dir.path().join("case.toml"), case).unwrap();
    dir
}

fn json(dir: &Path, cmd: &str) -> serde_json::Value {
    let r = vivpeak(dir, &[cmd, "case.toml", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    serde_json::from_str(&r.stdout).unwrap()
}

fn level() -> f64 {
    2.0 * MASS * XI / (RHO * D * D)
}

/// H̄(a) of the held envelope over a sine, by a midpoint rule of its own (20,000 points of
/// ∫₀¹ H(a sin πu) sin²πu du / ½), and its root at `level` by bisection (H̄ falls there).
fn envelope_mode_amplitude(level: f64) -> f64 {
    let h = |a: f64| {
        let a = a.max(LO);
        -0.8 + 45.0 * (-a / 0.012f64).exp() + 9.0 * (-a / 0.05f64).exp()
    };
    let n = 20_000;
    let hbar = |a: f64| {
        (0..n)
            .map(|i| {
                let s = (PI * (i as f64 + 0.5) / n as f64).sin();
                h(a * s) * s * s
            })
            .sum::<f64>()
            / n as f64
            * 2.0
    };
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..60 {
        let m = 0.5 * (lo + hi);
        if hbar(m) > level {
            lo = m
        } else {
            hi = m
        }
    }
    0.5 * (lo + hi)
}

fn close(got: f64, want: f64, tol: f64) -> bool {
    (got / want - 1.0).abs() < tol
}

#[test]
fn envelope_mode_grows_and_decays_to_the_bridge_jobs_algebra() {
    let expected = envelope_mode_amplitude(level());
    // The bridge job's peak for the same mode and damping (`vivpeak run`).
    let dir = setup(CASE);
    let bridge = json(dir.path(), "run");
    let amax = bridge["modes"][0]["amax"].as_f64().unwrap();
    assert!(close(amax, expected, 1e-4), "{amax} vs {expected}");
    for a0 in ["0.001", "0.15"] {
        let dir = setup(&CASE.replace(
            "initial_amplitude = 0.001",
            &format!("initial_amplitude = {a0}"),
        ));
        let v = json(dir.path(), "simulate");
        let s = &v["simulation"];
        assert_eq!(s["mode"], "mode 1");
        assert_eq!(s["model"], "envelope");
        assert_eq!(s["settled"], true, "{v}");
        // The mode's mass and frequency, Sc from m_eq and ξ0.
        assert!(close(s["mass"].as_f64().unwrap(), MASS, 1e-12));
        assert!(close(s["omega"].as_f64().unwrap(), OMEGA, 1e-12));
        assert!(close(s["damping"].as_f64().unwrap(), XI, 1e-12));
        let sc = 4.0 * PI * MASS * XI / (RHO * B * D);
        assert!(close(s["scruton"].as_f64().unwrap(), sc, 1e-12));
        assert!(close(s["level"].as_f64().unwrap(), level(), 1e-12));
        // The algebra beside the record is the bridge job's (one root: H̄ falls).
        let alg = s["algebraic_amplitude"].as_f64().unwrap();
        assert!(close(alg, amax, 1e-9), "{alg} vs {amax}");
        let got = s["steady_amplitude"].as_f64().unwrap();
        assert!(close(got, expected, 5e-3), "from {a0}: {got} vs {expected}");
        assert!(s["relative_difference"].as_f64().unwrap().abs() < 5e-3);
        // The flexible deck's antinode amplitude is above the rigid section's at the same Sc.
        let rigid = {
            let h = |a: f64| -0.8 + 45.0 * (-a / 0.012f64).exp() + 9.0 * (-a / 0.05f64).exp();
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..60 {
                let m = 0.5 * (lo + hi);
                if h(m) > level() {
                    lo = m
                } else {
                    hi = m
                }
            }
            lo
        };
        assert!(got > rigid * 1.05, "{got} vs rigid {rigid}");
    }
}

#[test]
fn van_der_pol_mode_gives_lambda_sqrt_four_thirds_against_the_rigid_section() {
    let rigid_closed = 2.0 * ((1.0 - level() / 30.0) / 1000.0f64).sqrt();
    let sc = 4.0 * PI * MASS * XI / (RHO * B * D);
    // The rigid section at the mode's Sc, simulated with the same true cubic force.
    let rigid_case = CASE
        .replace(
            "mode = \"mode 1\"\ndamping = 0.002",
            &format!("scruton = {sc}\nmass = {MASS}\nomega = {OMEGA}"),
        )
        .replace("duration = 100.0", "duration = 100.0\nmodel = \"vdp\"");
    let dir = setup(&rigid_case);
    let v = json(dir.path(), "simulate");
    assert!(v["simulation"]["mode"].is_null());
    let rigid = v["simulation"]["steady_amplitude"].as_f64().unwrap();
    assert!(
        close(rigid, rigid_closed, 5e-3),
        "{rigid} vs {rigid_closed}"
    );
    let bridge = json(dir.path(), "run");
    let amax_vdp = bridge["modes"][0]["amax_vdp"].as_f64().unwrap();
    for a0 in ["0.001", "0.15"] {
        let dir = setup(
            &CASE
                .replace(
                    "initial_amplitude = 0.001",
                    &format!("initial_amplitude = {a0}"),
                )
                .replace("duration = 100.0", "duration = 100.0\nmodel = \"vdp\""),
        );
        let s = &json(dir.path(), "simulate")["simulation"];
        assert_eq!(s["mode"], "mode 1");
        assert_eq!(s["model"], "vdp");
        let got = s["steady_amplitude"].as_f64().unwrap();
        let lambda = got / rigid;
        assert!(
            close(lambda, (4.0f64 / 3.0).sqrt(), 5e-3),
            "from {a0}: λ = {lambda}"
        );
        assert!(close(got, rigid_closed * (4.0f64 / 3.0).sqrt(), 5e-3));
        let alg = s["algebraic_amplitude"].as_f64().unwrap();
        assert!(close(alg, amax_vdp, 1e-9), "{alg} vs {amax_vdp}");
        assert!(close(got, alg, 5e-3), "{got} vs {alg}");
    }
}

#[test]
fn agreeing_mass_and_omega_are_accepted_and_text_output_names_the_mode() {
    let dir = setup(&CASE.replace(
        "damping = 0.002\n",
        "damping = 0.002\nmass = 7.1905\nfrequency = 7.8782\nduration_unused = 0\n",
    ));
    // (an unknown key is still refused)
    let r = vivpeak(dir.path(), &["simulate", "case.toml"]);
    assert!(
        r.code != 0 && r.stderr.contains("duration_unused"),
        "{}",
        r.stderr
    );
    let dir = setup(&CASE.replace(
        "damping = 0.002\n",
        "damping = 0.002\nmass = 7.1905\nfrequency = 7.8782\n",
    ));
    let r = vivpeak(dir.path(), &["simulate", "case.toml"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.contains("mode 1"), "{}", r.stdout);
}

#[test]
fn bad_mode_inputs_get_clear_errors() {
    let no_bridge = {
        let start = CASE.find("[bridge]").unwrap();
        let end = CASE.find("[simulate]").unwrap();
        format!("{}{}", &CASE[..start], &CASE[end..])
    };
    let cases: Vec<(String, &[&str], &str)> = vec![
        (
            CASE.replace("mode = \"mode 1\"\n", "mode = \"mode 2\"\n"),
            &[
                "no mode named \"mode 2\"",
                "did you mean \"mode 1\"?",
                "\"mode 1\"",
            ],
            "mode =",
        ),
        (
            CASE.replace("mode = \"mode 1\"\n", "mode = \"Mode1\"\n"),
            &["did you mean \"mode 1\"?"],
            "mode =",
        ),
        (no_bridge, &["has no [bridge]", "mode \"mode 1\""], "mode ="),
        (
            CASE.replace("damping = 0.002\n", "damping = 0.002\nmass = 8.0\n"),
            &["disagrees", "7.19 kg/m"],
            "mass =",
        ),
        (
            CASE.replace("damping = 0.002\n", "damping = 0.002\nomega = 50.0\n"),
            &["disagrees", "49.5 rad/s"],
            "omega =",
        ),
        (
            CASE.replace("damping = 0.002\n", "damping = 0.002\nfrequency = 8.2\n"),
            &["disagrees", "Hz"],
            "frequency =",
        ),
        (
            CASE.replace("damping = 0.002\n", "damping = 0.0\n"),
            &["must be a positive damping ratio", "got 0"],
            "damping =",
        ),
        (
            CASE.replace("damping = 0.002\n", "damping = -0.01\n"),
            &["must be a positive damping ratio", "got -0.01"],
            "damping =",
        ),
        (
            CASE.replace("damping = 0.002\n", "damping = 0.2\n"),
            &["0.2 is a damping ratio of 20 %", "0.5 % is 0.005"],
            "damping =",
        ),
        (
            CASE.replace("damping = 0.002\n", "damping = nan\n"),
            &["finite number"],
            "damping =",
        ),
        (
            CASE.replace("damping = 0.002\n", ""),
            &["needs `damping`"],
            "mode =",
        ),
        (
            CASE.replace("damping = 0.002\n", "damping = 0.002\nscruton = 4.0\n"),
            &["not both"],
            "scruton =",
        ),
    ];
    for (text, needles, at) in cases {
        let dir = setup(&text);
        let r = vivpeak(dir.path(), &["simulate", "case.toml", "--json"]);
        assert!(r.code != 0, "accepted:\n{text}");
        assert!(!r.stderr.contains("panicked"), "{}", r.stderr);
        for n in needles {
            assert!(r.stderr.contains(n), "want {n:?} in: {}", r.stderr);
        }
        // The last such line: [simulate] comes after [bridge].
        let lines: Vec<&str> = text.lines().collect();
        let line = lines.iter().rposition(|l| l.starts_with(at)).unwrap() + 1;
        assert!(
            r.stderr.contains(&format!("line {line}:")),
            "want line {line} in: {}",
            r.stderr
        );
        assert!(r.stderr.contains("[simulate]"), "{}", r.stderr);
    }
}

#[test]
fn family_curve_mode_grows_and_decays_to_the_bridge_jobs_algebra() {
    // One curve, Ur = 8: H1*(A) = 50 e^(−A/0.015) − 0.5 tabulated on [0.002, 0.08].
    let h = |a: f64| 50.0 * (-a / 0.015f64).exp() - 0.5;
    let mut fam = String::from("ur,amplitude,h1\n");
    for i in 0..40 {
        let a = 0.002 + 0.002 * i as f64;
        fam.push_str(&format!("8.0,{a},{}\n", h(a)));
    }
    // Independent: H held below the data (A < 0.002), midpoint rule over the sine, bisection.
    let n = 20_000;
    let hbar = |a: f64| {
        (0..n)
            .map(|i| {
                let s = (PI * (i as f64 + 0.5) / n as f64).sin();
                h((a * s).max(0.002)) * s * s
            })
            .sum::<f64>()
            * 2.0
            / n as f64
    };
    let (mut lo, mut hi) = (0.002, 0.08);
    for _ in 0..60 {
        let m = 0.5 * (lo + hi);
        if hbar(m) > level() {
            lo = m
        } else {
            hi = m
        }
    }
    let expected = lo;
    let case = CASE.replace(
        "[aero.envelope]",
        "[aero]\nfamily = \"family.csv\"\n\n[aero.envelope]",
    );
    let dir = setup(&case);
    std::fs::write(dir.path().join("family.csv"), &fam).unwrap();
    let amax_df = json(dir.path(), "run")["modes"][0]["amax_df"]
        .as_f64()
        .unwrap();
    // (the PCHIP of 40 samples against the exponential itself)
    assert!(close(amax_df, expected, 1e-3), "{amax_df} vs {expected}");
    for a0 in ["0.003", "0.075"] {
        let dir = setup(
            &case
                .replace(
                    "initial_amplitude = 0.001",
                    &format!("initial_amplitude = {a0}"),
                )
                .replace("duration = 100.0", "duration = 100.0\nmodel = \"ur:8\""),
        );
        std::fs::write(dir.path().join("family.csv"), &fam).unwrap();
        let s = &json(dir.path(), "simulate")["simulation"];
        assert_eq!(s["mode"], "mode 1");
        assert_eq!(s["model"], "ur:8");
        assert_eq!(s["settled"], true, "{s}");
        let got = s["steady_amplitude"].as_f64().unwrap();
        let alg = s["algebraic_amplitude"].as_f64().unwrap();
        assert!(close(alg, amax_df, 1e-9), "{alg} vs {amax_df}");
        assert!(close(got, alg, 5e-3), "from {a0}: {got} vs {alg}");
        assert!(close(got, expected, 5e-3), "from {a0}: {got} vs {expected}");
    }
}
