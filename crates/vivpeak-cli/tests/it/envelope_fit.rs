//! The envelope model on measured data (issue 22), from the command line: Eq. 12 solved under
//! its rules as constraints, envelope points only where the envelope is known (lower bounds
//! kept apart), and the number of terms chosen by the amplitude error. Each answer is checked
//! against the truth that made the data: the record's own steady amplitude, or the exact
//! envelope of the generating family.

use crate::util::vivpeak;
use std::f64::consts::PI;
use vivpeak::identify::synthetic::{add_white_noise, Eq8};

const MASS: f64 = 7.3;
const OMEGA: f64 = 49.5;
const RHO: f64 = 1.22;
const D: f64 = 0.075;
const B: f64 = 0.3;
const HEAD: &str = "[air]\ndensity = 1.22\n[section]\nwidth = 0.3\ndepth = 0.075\n";

/// The level Sc·B/(2πD) of the damping ratio `xi0` of this section model.
fn level(xi0: f64) -> f64 {
    2.0 * MASS * xi0 / (RHO * D * D)
}

fn scruton(xi0: f64) -> f64 {
    4.0 * PI * MASS * xi0 / (RHO * B * D)
}

/// The run's JSON; panics with stderr when it fails.
fn run_json(dir: &std::path::Path, case: &str) -> serde_json::Value {
    std::fs::write(dir.join("case.toml"), case).unwrap();
    let (ok, out, err) = vivpeak(dir, &["run", "case.toml", "--json", "--quiet"]);
    assert!(ok, "{err}\n{case}");
    serde_json::from_str(&out).unwrap()
}

fn amax(v: &serde_json::Value, i: usize) -> f64 {
    v["sectional"][i]["amax"].as_f64().unwrap_or(f64::NAN)
}

/// Item 1's curve, as a real twin box gave it: flat within 1 % over the first third of the
/// data (A = 0.0036 to 0.0072), then falling to 40 % of its top at A = 0.0144, steepest at
/// the end; held at its top below the data, and going on falling above.
fn concave(a: f64) -> f64 {
    let t = ((a - 0.0036) / 0.0108).max(0.0);
    let u = ((t - 0.3) / 0.7).max(0.0);
    10.0 * (1.0 - 0.6 * u.powf(1.5))
}

#[test]
fn a_concave_curve_from_a_grow_record_is_followed_by_the_default_fit() {
    // The flat third is flat within 1 %, the end 40 % of the top, and steepest there.
    assert!(concave(0.0072) > 0.99 * concave(0.0036));
    assert!((concave(0.0144) - 4.0).abs() < 1e-12);
    let slope = |x: f64| (concave(x - 1e-6) - concave(x + 1e-6)) / 2e-6;
    assert!(slope(0.0144) > slope(0.012) && slope(0.012) > slope(0.009));
    let dir = tempfile::tempdir().unwrap();
    let a_s = 0.0144;
    let xi0 = concave(a_s) / level(1.0);
    let eq = Eq8 {
        mass: MASS,
        omega: OMEGA,
        damping: xi0,
        density: RHO,
        depth: D,
    };
    let (t, mut y) = eq.simulate(concave, None, 0.0030, 80.0, 100.0);
    let steady = y[y.len() - 500..]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        / D;
    assert!((steady - a_s).abs() < 2e-3 * a_s, "settles at {steady}");
    add_white_noise(&mut y, 0.01 * a_s * D, 11);
    let mut csv = String::from("t,y\n");
    for (a, b) in t.iter().zip(&y) {
        csv.push_str(&format!("{a:.2},{b:.4e}\n"));
    }
    std::fs::write(dir.path().join("grow.csv"), csv).unwrap();
    let sc = scruton(xi0);
    let case = |terms: &str, fit: &str| {
        format!(
            "{HEAD}[aero]\n{terms}fit = \"{fit}\"\n[[aero.signal]]\nfile = \"grow.csv\"\nur = 8.0\nmass = {MASS}\nomega = {OMEGA}\ndamping = {xi0}\nkind = \"grow\"\nbootstrap = 0\n[sectional]\nscruton = [{sc}]\n"
        )
    };
    let rel = |a: f64| (a - steady) / steady;
    // The default: least squares, terms = "auto" (no key).
    let v = run_json(dir.path(), &case("", "least-squares"));
    assert_eq!(v["envelope"]["terms_asked"], "auto");
    let auto = amax(&v, 0);
    assert!(
        rel(auto).abs() < 0.03,
        "auto {auto} vs {steady}: {}",
        v["envelope"]
    );
    let v = run_json(dir.path(), &case("", "one-sided"));
    let one = amax(&v, 0);
    assert!(
        one >= steady * (1.0 - 2e-3) && rel(one) < 0.05,
        "one-sided {one} vs {steady}: {}",
        v["envelope"]
    );
    let v = run_json(dir.path(), &case("", "none"));
    let none = amax(&v, 0);
    assert!(rel(none).abs() < 0.01, "none {none} vs {steady}");
    // terms = 2 is met with two terms, and said to be asked.
    let v = run_json(dir.path(), &case("terms = 2\n", "least-squares"));
    assert_eq!(
        v["envelope"]["terms"].as_array().unwrap().len(),
        2,
        "{}",
        v["envelope"]
    );
    assert_eq!(v["envelope"]["terms_asked"], 2);
    eprintln!(
        "steady {steady}: auto {auto}, one-sided {one}, none {none}, n=2 {}",
        amax(&v, 0)
    );
}

/// The generating family of the steady-amplitude test: H1*(A, Ur) = w(Ur) E(A), E falling,
/// w ≤ 1 largest at Ur = 8.03. Its exact envelope (the maximum over a dense Ur) is E itself.
fn envelope_e(a: f64) -> f64 {
    100.0 * (-a / 0.012).exp() + 8.0 * (-a / 0.04).exp() - 0.5
}

fn weight(ur: f64) -> f64 {
    (-((ur - 8.03) / 0.5).powi(2)).exp()
}

/// The amplitude where w E(A) falls through `level` (E is monotone: bisection), if any.
fn steady_at(w: f64, level: f64) -> Option<f64> {
    let f = |a: f64| w * envelope_e(a) - level;
    let (mut lo, mut hi) = (0.0, 1.0);
    if f(lo) <= 0.0 {
        return None;
    }
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if f(m) > 0.0 {
            lo = m;
        } else {
            hi = m;
        }
    }
    Some(0.5 * (lo + hi))
}

#[test]
fn steady_amplitudes_of_curves_starting_apart_give_the_true_envelope() {
    // 14 Scruton numbers from 1.5 to 100 × 21 Ur (none at the family's centre): the central
    // curves start at A ≈ 0.0067 (their amplitude at the largest Sc), the edge curves far
    // lower and far below them.
    let xis: Vec<f64> = (0..14)
        .map(|k| 1.5 * (100.0f64 / 1.5).powf(k as f64 / 13.0) / scruton(1.0))
        .collect();
    let urs: Vec<f64> = (0..21).map(|j| 7.0 + 0.1 * j as f64).collect();
    let mut rows = String::from("ur,scruton,amplitude\n");
    let mut first = (f64::INFINITY, f64::INFINITY); // smallest A of a central and an edge curve
    for &ur in &urs {
        for &xi in &xis {
            if let Some(a) = steady_at(weight(ur), level(xi)) {
                rows.push_str(&format!("{ur:.2},{:.6},{a:.8}\n", scruton(xi)));
                if (ur - 8.03).abs() < 0.1 {
                    first.0 = first.0.min(a);
                } else {
                    first.1 = first.1.min(a);
                }
            }
        }
    }
    assert!(first.0 > 0.006 && first.1 < 0.002, "{first:?}");
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("steady.csv"), &rows).unwrap();
    let scs: Vec<f64> = xis.iter().map(|&x| scruton(x)).collect();
    let list = scs
        .iter()
        .map(|s| format!("{s:.6}"))
        .collect::<Vec<_>>()
        .join(", ");
    let truth: Vec<f64> = xis
        .iter()
        .map(|&x| steady_at(1.0, level(x)).unwrap())
        .collect();
    let case = |fit: &str| {
        format!(
            "{HEAD}[aero]\nsteady = \"steady.csv\"\nfit = \"{fit}\"\n[sectional]\nscruton = [{list}]\n"
        )
    };
    let mut answers = Vec::new();
    const FITS: [&str; 3] = ["least-squares", "one-sided", "none"];
    for fit in FITS {
        let v = run_json(dir.path(), &case(fit));
        // Each Sc's largest amplitude is an envelope point; the boundary below the central
        // curves' data, held, gives lower bounds only.
        let kinds: Vec<&str> = v["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["kind"].as_str().unwrap())
            .collect();
        assert!(kinds.contains(&"envelope") && kinds.contains(&"lower_bound"));
        for (i, (&sc, &a)) in scs.iter().zip(&truth).enumerate() {
            let got = amax(&v, i);
            assert!(
                ((got - a) / a).abs() < 0.03,
                "{fit} at Sc = {sc}: {got} vs the true envelope's {a}\n{}",
                v["envelope"]
            );
        }
        answers.push(v);
    }
    // A lone steady amplitude at a new Ur (a point of one curve, below the envelope) changes
    // no answer.
    let lone = steady_at(weight(8.75), level(xis[3])).unwrap();
    assert!(lone < 0.9 * truth[3]);
    std::fs::write(
        dir.path().join("steady.csv"),
        format!("{rows}8.75,{:.6},{lone:.8}\n", scs[3]),
    )
    .unwrap();
    for (fit, before) in FITS.iter().zip(&answers) {
        let v = run_json(dir.path(), &case(fit));
        let lower = v["points"]
            .as_array()
            .unwrap()
            .iter()
            .any(|p| p["ur"] == 8.75 && p["kind"] == "lower_bound");
        assert!(lower, "{fit}: the lone point is a lower bound");
        for (i, sc) in scs.iter().enumerate() {
            let (a, b) = (amax(&v, i), amax(before, i));
            assert!((a - b).abs() <= 1e-9 * b, "{fit} at Sc = {sc}: {a} vs {b}");
        }
    }
}

#[test]
fn the_marra_peaks_come_back_within_3_percent_by_default() {
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/marra2015");
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(data.join("peaks.csv"), dir.path().join("peaks.csv")).unwrap();
    let peaks = vivpeak::testing::MARRA_2015_PEAKS;
    let list = peaks
        .iter()
        .map(|p| p.0.to_string())
        .collect::<Vec<_>>()
        .join(", ");
    let v = run_json(
        dir.path(),
        &format!("{HEAD}[aero]\npeaks = \"peaks.csv\"\n[sectional]\nscruton = [{list}]\n"),
    );
    for (i, &(sc, a)) in peaks.iter().enumerate() {
        let got = amax(&v, i);
        assert!(((got - a) / a).abs() < 0.03, "Sc = {sc}: {got} vs {a}");
    }
    assert!(v["envelope"]["max_relative_amplitude"].as_f64().unwrap() < 0.03);
}
