//! The `[simulate] kernel` key end to end: it keeps parsing (case files are a contract) but
//! changes nothing since the tabulated Eq. 12 kernel was removed, and a value that is none
//! of "auto", "tabulated", "exact" is still refused.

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
fn the_kernel_key_is_accepted_and_changes_nothing() {
    // Since the tabulated kernel was removed, "auto", "tabulated" and "exact" all run the
    // exact model: the same record, bit for bit, and the JSON says "exact".
    let dir = tempfile::tempdir().unwrap();
    let none = json(dir.path(), "", &["--out", "none.csv"]);
    assert_eq!(none["kernel"], "exact");
    assert!(none["table_error"].is_null());
    let series = std::fs::read(dir.path().join("none.csv")).unwrap();
    assert_eq!(
        read_series(&dir.path().join("none.csv")).len() as u64,
        none["samples"].as_u64().unwrap()
    );
    for k in ["auto", "tabulated", "exact"] {
        let out = format!("{k}.csv");
        let j = json(dir.path(), &format!("kernel = \"{k}\"\n"), &["--out", &out]);
        assert_eq!(j["kernel"], "exact", "{k}");
        assert!(j["table_error"].is_null(), "{k}");
        for key in [
            "steady_amplitude",
            "steps",
            "final_amplitude",
            "max_amplitude",
        ] {
            assert_eq!(j[key], none[key], "{k}: {key}");
        }
        assert_eq!(std::fs::read(dir.path().join(&out)).unwrap(), series, "{k}");
    }
    let (code, text, _) = run(dir.path(), "kernel = \"tabulated\"\n", &[]);
    assert_eq!(code, 0);
    assert!(
        text.contains("exact") && !text.contains("tabulated"),
        "{text}"
    );
}

#[test]
fn the_kernel_key_is_ignored_with_the_extras_and_other_models() {
    let dir = tempfile::tempdir().unwrap();
    let extra =
        "h4 = 0.5\nlift = 0.01\nur = 8.0\nbuffeting = 0.005\nbuffeting_time = 0.05\nseed = 3\n";
    // The lift needs [section] strouhal.
    let case = BASE.replace("depth = 0.075\n", "depth = 0.075\nstrouhal = 0.12\n");
    let go = |more: &str| {
        let text = format!("{case}{extra}{more}");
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
    let (t, e) = (go("kernel = \"tabulated\"\n"), go("kernel = \"exact\"\n"));
    assert_eq!(t["kernel"], "exact");
    assert_eq!(t["steady_amplitude"], e["steady_amplitude"]);
    // "tabulated" used to be refused for a model other than Eq. 12: now it is ignored too.
    let (v, w) = (
        go("model = \"vdp\"\nkernel = \"tabulated\"\n"),
        go("model = \"vdp\"\n"),
    );
    assert_eq!(v["kernel"], "exact");
    assert_eq!(v["model"], "vdp");
    assert_eq!(v["steady_amplitude"], w["steady_amplitude"]);
}

#[test]
fn a_kernel_that_is_not_one_of_the_three_is_refused() {
    let dir = tempfile::tempdir().unwrap();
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
