//! The verdict and the terminal: the verdict's numbers checked against what does not come
//! from it (the paper's Table 2, the data's amplitude range, Eq. 12 in closed form, and the
//! bridge re-assessed at the damping the verdict requires), the verdict as the last lines of
//! `run`, every extrapolated row marked, every line within 100 columns, the examples citing
//! only data inside the repository, and the first run's helps (a typo's suggestion).

use crate::util::{root, run_in, Dir};
use serde_json::Value;
use std::f64::consts::PI;
use std::path::Path;

/// Every runnable bundled example.
const EXAMPLES: [&str; 6] = [
    "marra2015",
    "simulate",
    "cable-stayed",
    "suspension",
    "identification",
    "synthetic-b4",
];

fn run_json(case: &str) -> Value {
    let out = run_in(&root(), &["run", case, "--json", "--quiet"]);
    assert_eq!(out.code, 0, "{case}: {}", out.stderr);
    serde_json::from_str(&out.stdout).expect("JSON")
}

/// The numbers of a CSV file's column `name` (after `#` comment lines).
fn column(path: &Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = head.iter().position(|h| *h == name).unwrap();
    lines
        .map(|l| l.split(',').nth(k).unwrap().trim().parse().unwrap())
        .collect()
}

/// The amplitude range of the Marra et al. peaks, the envelope's data in every bridge case.
fn marra_range() -> (f64, f64) {
    let a = column(&root().join("examples/marra2015/peaks.csv"), "amplitude");
    (
        a.iter().copied().fold(f64::INFINITY, f64::min),
        a.iter().copied().fold(0.0, f64::max),
    )
}

/// Rows whose envelope peak lies outside [lo, hi] (0 is no VIV, not an extrapolation).
fn outside(rows: &[Value], lo: f64, hi: f64) -> usize {
    rows.iter()
        .filter(|r| {
            r["amax"]
                .as_f64()
                // Within 0.1 % of the data's ends is within them (the fit's own residual).
                .is_some_and(|a| a > hi * (1.0 + 1e-3) || (a > 0.0 && a < lo * (1.0 - 1e-3)))
        })
        .count()
}

#[test]
fn the_bridge_verdicts_agree_with_the_papers_tables_the_data_and_a_re_assessment() {
    let (lo, hi) = marra_range();
    for (name, table, extrapolated) in [
        ("cable-stayed", "table2.csv", 21),
        ("suspension", "table3.csv", 23),
    ] {
        let v = run_json(&format!("examples/{name}/case.toml"));
        let rows = v["modes"].as_array().unwrap();
        let verdict = &v["verdict"];
        // The paper's table: ω and m_eq of each mode, and the code's allowable 0.04/f.
        let dir = root().join("examples").join(name);
        let omega = column(&dir.join(table), "omega_rad_s");
        let mass = column(&dir.join(table), "mass_t_per_m");
        let modes = verdict["modes"].as_array().unwrap();
        assert_eq!(modes.len(), omega.len());
        for (k, m) in modes.iter().enumerate() {
            let f = omega[k] / (2.0 * PI);
            assert!((m["frequency_hz"].as_f64().unwrap() / f - 1.0).abs() < 1e-12);
            assert!((m["mass"].as_f64().unwrap() - 1000.0 * mass[k]).abs() < 1e-6);
            assert!((m["allowable_m"].as_f64().unwrap() - 0.04 / f).abs() < 1e-12);
        }
        // Every row's check against its allowable amplitude; the rows beyond the data, by
        // the data's own amplitude range (the issue counted 21 and 23 of 40).
        for r in rows {
            let pass = r["amax_m"].as_f64().unwrap() <= r["allowable_m"].as_f64().unwrap();
            assert_eq!(r["passes"].as_bool(), Some(pass));
        }
        assert_eq!(outside(rows, lo, hi), extrapolated, "{name}");
        assert_eq!(verdict["extrapolated_rows"], extrapolated, "{name}");
        assert_eq!(verdict["rows"], rows.len());
        assert_eq!(verdict["passes"], rows.iter().all(|r| r["passes"] == true));
        // The largest required damping over the modes, and its mode.
        let (gov, req) = rows
            .iter()
            .map(|r| {
                (
                    r["name"].as_str().unwrap(),
                    r["damping_required"].as_f64().unwrap(),
                )
            })
            .fold(("", 0.0), |b, x| if x.1 > b.1 { x } else { b });
        assert_eq!(verdict["governing_mode"], gov);
        assert_eq!(verdict["damping_required"].as_f64(), Some(req));
        // Re-assessed at its own required damping, every mode's peak is its allowable
        // amplitude and passes (rounding had left some an ulp above it: FAIL at the damping
        // said to be needed); so does the verdict's rounded-up percentage for the governing
        // mode.
        let mut need: Vec<(String, f64)> = Vec::new();
        for r in rows {
            let n = r["name"].as_str().unwrap().to_string();
            if !need.iter().any(|(m, _)| *m == n) {
                need.push((n, r["damping_required"].as_f64().unwrap()));
            }
        }
        let summary = verdict["summary"].as_array().unwrap();
        let printed = summary
            .iter()
            .filter_map(|l| l.as_str()?.split("needs ξ0 ≥ ").nth(1))
            .map(|t| t.split(' ').next().unwrap().parse::<f64>().unwrap() / 100.0)
            .next()
            .unwrap();
        assert!(
            printed >= req && printed < req * 1.01,
            "{printed} for {req}"
        );
        let list: Vec<String> = need
            .iter()
            .map(|(_, x)| format!("{x:?}"))
            .chain([format!("{printed:?}")])
            .collect();
        let case = std::fs::read_to_string(dir.join("case.toml")).unwrap();
        let family = root().join("examples/synthetic-b4/family.csv");
        let at = case
            .lines()
            .map(|l| {
                if l.starts_with("damping = [") {
                    format!("damping = [{}]", list.join(", "))
                } else if l.starts_with("family = ") {
                    format!("family = {:?}", family.display().to_string())
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        let d = Dir::new();
        d.write("case.toml", &at);
        let again = d.run(&["run", "case.toml", "--json", "--quiet"]);
        assert_eq!(again.code, 0, "{}", again.stderr);
        let again: Value = serde_json::from_str(&again.stdout).unwrap();
        let rows = again["modes"].as_array().unwrap();
        let row = |mode: &str, xi: f64| {
            rows.iter()
                .find(|r| r["name"] == mode && r["damping"].as_f64() == Some(xi))
                .unwrap()
        };
        for (mode, xi) in need
            .iter()
            .map(|(m, x)| (m.as_str(), *x))
            .chain([(gov, printed)])
        {
            let r = row(mode, xi);
            let (y, allow) = (
                r["amax_m"].as_f64().unwrap(),
                r["allowable_m"].as_f64().unwrap(),
            );
            assert_eq!(
                r["passes"], true,
                "{name} {mode} at ξ0 = {xi}: {y} m against {allow} m"
            );
            if xi != printed {
                assert!(
                    (y / allow - 1.0).abs() < 1e-3,
                    "{name} {mode}: {y} m against {allow} m"
                );
            }
        }
    }
    // The sentence, word for word where it can be.
    let v = run_json("examples/cable-stayed/case.toml");
    let summary: Vec<&str> = v["verdict"]["summary"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    assert!(
        summary[0].starts_with("FAILS: all 5 modes fail for ξ0 ≤ 1 %"),
        "{summary:?}"
    );
    assert!(
        summary[1].starts_with("governing: mode 5 (0.452 Hz), needs ξ0 ≥ 2.40 %"),
        "{summary:?}"
    );
}

#[test]
fn a_sweep_states_where_its_data_end_instead_of_an_extrapolation_far_below_them() {
    let v = run_json("examples/marra2015/case.toml");
    let (lo, hi) = marra_range();
    let e = &v["envelope"];
    // Eq. 12 in closed form with the fitted parameters, and Eq. 11's Sc = 2πD/B·H1*max(A).
    let h = |a: f64| {
        e["p0"].as_f64().unwrap()
            + e["terms"]
                .as_array()
                .unwrap()
                .iter()
                .map(|t| t["p"].as_f64().unwrap() * (-a / t["c"].as_f64().unwrap()).exp())
                .sum::<f64>()
    };
    let sc = |a: f64| 2.0 * PI * 0.075 / 0.3 * h(a);
    let within = &v["verdict"]["scruton_within_data"];
    assert!((within[0].as_f64().unwrap() / sc(hi) - 1.0).abs() < 1e-9);
    assert!((within[1].as_f64().unwrap() / sc(lo) - 1.0).abs() < 1e-9);
    let rows = v["sectional"].as_array().unwrap();
    assert_eq!(v["verdict"]["extrapolated_rows"], outside(rows, lo, hi));
    // The largest measured Sc, 78.1, whose peak is the data's smallest amplitude: Eq. 12 puts
    // it 3e-6 below (its residual), not an extrapolation.
    let at = rows
        .iter()
        .find(|r| r["scruton"] == 78.1)
        .expect("Sc = 78.1 assessed");
    assert_eq!(at["extrapolated"], false, "{at}");
    assert_eq!(v["verdict"]["sectional"]["scruton_with_viv"][1], 150.0);
    // The text no longer states H1*max(0)'s Sc (≈ 39 500, far below the data) as a finding.
    let out = run_in(&root(), &["run", "examples/marra2015/case.toml"]);
    assert!(!out.stdout.contains("no VIV above Sc"), "{}", out.stdout);
    assert!(out.stdout.contains("lies beyond the data, not a finding"));
}

/// The width of the widest line, in characters.
fn widest(text: &str) -> usize {
    text.lines().map(|l| l.chars().count()).max().unwrap_or(0)
}

#[test]
fn run_ends_with_the_verdict_and_every_line_fits_100_columns() {
    for name in EXAMPLES {
        let case = format!("examples/{name}/case.toml");
        let out = run_in(&root(), &["run", &case]);
        assert_eq!(out.code, 0, "{name}: {}", out.stderr);
        assert!(
            widest(&out.stdout) <= 100,
            "{name}: stdout {} wide",
            widest(&out.stdout)
        );
        // Warnings to a pipe are one line each (scripts match them whole); to a terminal
        // they are wrapped at 100 columns (output::text::warning_lines, tested there).
        assert!(
            out.stderr.lines().all(|l| l.starts_with("warning: ")),
            "{name}: {}",
            out.stderr
        );
        // The verdict is the last block, its statements those of the JSON.
        let v = run_json(&case);
        let block = &out.stdout[out.stdout.rfind("Verdict — ").unwrap()..];
        let joined = crate::util::joined(&block.replace("\n    ", "\n         "));
        for s in v["verdict"]["summary"].as_array().unwrap() {
            assert!(
                joined.contains(&format!("  - {}\n", s.as_str().unwrap())),
                "{name}: {s} in {block}"
            );
        }
        let n = v["warnings"].as_array().unwrap().len();
        let last = out.stdout.trim_end().lines().last().unwrap();
        match n {
            0 => assert_eq!(last, "  - no warnings"),
            n => assert!(last.starts_with(&format!("  - {n} warning")), "{last}"),
        }
        // --wide prints the tables whole: one line per row, however wide.
        let wide = run_in(&root(), &["run", &case, "--wide", "--quiet"]);
        assert_eq!(wide.code, 0);
    }
    let sim = run_in(&root(), &["simulate", "examples/simulate/case.toml"]);
    assert_eq!(sim.code, 0, "{}", sim.stderr);
    assert!(widest(&sim.stdout) <= 100 && widest(&sim.stderr) <= 100);
    let ex = &crate::report::examples().1;
    assert!(widest(&ex.stdout) <= 100, "example: {}", ex.stdout);
}

#[test]
fn every_extrapolated_row_is_marked_in_the_text_and_explained() {
    for (name, extrapolated) in [("cable-stayed", 21), ("suspension", 23)] {
        let out = run_in(
            &root(),
            &[
                "run",
                &format!("examples/{name}/case.toml"),
                "--wide",
                "--quiet",
            ],
        );
        // A mode row is a damping ratio in % then the mark; the tables are whole (--wide).
        let marked = out
            .stdout
            .lines()
            .filter(|l| {
                let mut w = l.split_whitespace();
                w.next().is_some_and(|x| x.parse::<f64>().is_ok()) && w.next() == Some("†")
            })
            .count();
        assert_eq!(marked, extrapolated, "{name}");
        assert!(out
            .stdout
            .contains("† the envelope model's answer lies beyond its data (A = 0.011 to 0.0654)"));
        // ξ0 in per cent, as in the HTML: the first column reads 0.1 … 1.
        assert!(out.stdout.contains("ξ0 [%]"));
    }
}

#[test]
fn the_examples_cite_only_data_inside_the_repository() {
    let root = std::fs::canonicalize(root()).unwrap();
    let mut cited = 0;
    for dir in std::fs::read_dir(root.join("examples")).unwrap().flatten() {
        for file in ["case.toml", "SOURCE.md"] {
            let path = dir.path().join(file);
            let Ok(text) = std::fs::read_to_string(&path) else {
                continue;
            };
            assert!(!text.contains("shared/"), "{}", path.display());
            let words: Vec<&str> = text
                .split(|c: char| c.is_whitespace() || "`\"'()[],;".contains(c))
                .collect();
            for (i, w) in words.iter().enumerate() {
                let w = w.trim_end_matches(['.', ':']);
                let is_path = [".csv", ".toml", ".md", ".py"]
                    .iter()
                    .any(|e| w.ends_with(e));
                // An output named after --out is no citation.
                if !is_path || (i > 0 && words[i - 1] == "--out") {
                    continue;
                }
                let here = dir.path().join(w);
                let found = [here, root.join(w)]
                    .into_iter()
                    .filter_map(|p| std::fs::canonicalize(p).ok())
                    .find(|p| p.is_file());
                let Some(found) = found else {
                    panic!(
                        "{}: cites {w}, which is not in the repository",
                        path.display()
                    );
                };
                assert!(found.starts_with(&root), "{}: {w} outside", path.display());
                cited += 1;
            }
        }
    }
    assert!(cited > 10, "{cited} citations checked");
}

#[test]
fn a_mistyped_command_gets_a_suggestion() {
    for (typed, want) in [("rnu", "run"), ("reprot", "report"), ("exmaple", "example")] {
        let out = run_in(&root(), &[typed]);
        assert_eq!(out.code, 2, "{typed}");
        assert!(
            out.stderr.contains(&format!("'{want}'")),
            "{typed}: {}",
            out.stderr
        );
    }
}

#[test]
fn the_readme_says_how_to_install_and_where_each_command_writes() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    for needle in [
        "cargo install --path crates/vivpeak-cli",
        "vivpeak-examples/",
        "vivpeak-report/",
        "--wide",
        "`verdict`",
        "modes.csv",
    ] {
        assert!(readme.contains(needle), "README: {needle}");
    }
    for cmd in ["run", "report", "example", "simulate"] {
        assert!(
            readme.contains(&format!("`vivpeak {cmd} ")),
            "README: {cmd}"
        );
    }
}
