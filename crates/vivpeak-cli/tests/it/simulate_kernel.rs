//! `vivpeak simulate` kernels end to end: the tabulated Eq. 12 kernel by default for an
//! envelope, the exact one on request, the same record from both, and clear refusals.

use std::path::Path;
use std::process::Command;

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
duration = 60.0
output_interval = 0.01
"#;

fn run(dir: &Path, extra: &str, args: &[&str]) -> (i32, String, String) {
    std::fs::write(dir.join("case.toml"), format!("{BASE}{extra}")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_vivpeak"))
        .args(["simulate", "case.toml"])
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn json(dir: &Path, extra: &str, args: &[&str]) -> serde_json::Value {
    let mut a = vec!["--json"];
    a.extend_from_slice(args);
    let (code, out, err) = run(dir, extra, &a);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str::<serde_json::Value>(&out).unwrap()["simulation"].clone()
}

fn read_series(p: &Path) -> Vec<[f64; 3]> {
    let text = std::fs::read_to_string(p).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}

#[test]
fn the_envelope_runs_tabulated_by_default_and_agrees_with_exact() {
    let dir = tempfile::tempdir().unwrap();
    let fast = json(dir.path(), "", &["--out", "fast.csv"]);
    assert_eq!(fast["kernel"], "tabulated");
    assert!(fast["table_error"].as_f64().unwrap() <= 1e-9);
    let auto = json(dir.path(), "kernel = \"auto\"\n", &[]);
    assert_eq!(auto["kernel"], "tabulated");
    let exact = json(dir.path(), "kernel = \"exact\"\n", &["--out", "exact.csv"]);
    assert_eq!(exact["kernel"], "exact");
    assert!(exact["table_error"].is_null());
    let (a, b) = (
        fast["steady_amplitude"].as_f64().unwrap(),
        exact["steady_amplitude"].as_f64().unwrap(),
    );
    assert!((a - b).abs() <= 1e-6 * b, "{a} vs {b}");
    assert_eq!(fast["steps"], exact["steps"]);
    // The series: the same rows at the same times, the same motion to the table's error.
    let (f, e) = (
        read_series(&dir.path().join("fast.csv")),
        read_series(&dir.path().join("exact.csv")),
    );
    assert_eq!(f.len(), e.len());
    assert_eq!(f.len() as u64, fast["samples"].as_u64().unwrap());
    let y_max = e.iter().map(|r| r[1].abs()).fold(0.0, f64::max);
    for (r, s) in f.iter().zip(&e) {
        assert_eq!(r[0], s[0]);
        assert!(
            (r[1] - s[1]).abs() <= 1e-6 * y_max,
            "t = {}: {} vs {}",
            r[0],
            r[1],
            s[1]
        );
    }
    // Explicitly asked for, it is the same run; the text output names the kernel.
    let tab = json(dir.path(), "kernel = \"tabulated\"\n", &[]);
    assert_eq!(tab["steady_amplitude"], fast["steady_amplitude"]);
    let (code, text, _) = run(dir.path(), "", &[]);
    assert_eq!(code, 0);
    assert!(text.contains("tabulated"), "{text}");
}

#[test]
fn the_tabulated_kernel_carries_the_extras() {
    let dir = tempfile::tempdir().unwrap();
    let extra =
        "h4 = 0.5\nlift = 0.01\nur = 8.0\nbuffeting = 0.005\nbuffeting_time = 0.05\nseed = 3\n";
    // The lift needs [section] strouhal.
    let case = BASE.replace("depth = 0.075\n", "depth = 0.075\nstrouhal = 0.12\n");
    let go = |k: &str| {
        let text = format!("{case}{extra}kernel = \"{k}\"\n");
        std::fs::write(dir.path().join("case.toml"), text).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_vivpeak"))
            .args(["simulate", "case.toml", "--json"])
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()["simulation"].clone()
    };
    let (f, e) = (go("tabulated"), go("exact"));
    assert_eq!(f["kernel"], "tabulated");
    let (a, b) = (
        f["steady_amplitude"].as_f64().unwrap(),
        e["steady_amplitude"].as_f64().unwrap(),
    );
    assert!((a - b).abs() <= 1e-6 * b, "{a} vs {b}");
}

#[test]
fn other_models_run_exact_and_refuse_the_tabulated_kernel() {
    let dir = tempfile::tempdir().unwrap();
    let v = json(dir.path(), "model = \"vdp\"\n", &[]);
    assert_eq!(v["kernel"], "exact");
    let (code, _, err) = run(dir.path(), "model = \"vdp\"\nkernel = \"tabulated\"\n", &[]);
    assert_ne!(code, 0);
    assert!(
        err.contains("case.toml: line") && err.contains("kernel") && err.contains("vdp"),
        "{err}"
    );
    let (code, _, err) = run(dir.path(), "kernel = \"fast\"\n", &[]);
    assert_ne!(code, 0);
    assert!(
        err.contains("[simulate] kernel") && err.contains("\"fast\""),
        "{err}"
    );
    let (code, _, err) = run(dir.path(), "kernel = 3\n", &[]);
    assert_ne!(code, 0);
    assert!(err.contains("[simulate] kernel"), "{err}");
}
