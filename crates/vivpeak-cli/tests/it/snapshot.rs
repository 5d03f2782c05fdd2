//! The JSON of every bundled example against its snapshot in `snapshots/`: a guard for
//! refactors (the JSON is a contract, issue 12) — the same keys and strings, and numbers
//! to 1e-9 relative (not bits: an FMA or the vectorised exp of `simd.rs` may move the last
//! digit). After a deliberate change of the answers, `VIVPEAK_UPDATE_SNAPSHOTS=1 cargo test
//! -p vivpeak-cli --test it snapshot` rewrites them; say why in the commit.

use serde_json::Value;
use std::path::Path;

const EXAMPLES: [&str; 6] = [
    "cable-stayed",
    "identification",
    "marra2015",
    "simulate",
    "suspension",
    "synthetic-b4",
];

/// The differences between `want` and `got` at `path`, at most a few.
fn compare(want: &Value, got: &Value, path: &str, out: &mut Vec<String>) {
    if out.len() >= 10 {
        return;
    }
    match (want, got) {
        (Value::Object(a), Value::Object(b)) => {
            for k in a.keys().chain(b.keys().filter(|k| !a.contains_key(*k))) {
                match (a.get(k), b.get(k)) {
                    (Some(x), Some(y)) => compare(x, y, &format!("{path}.{k}"), out),
                    (Some(_), None) => out.push(format!("{path}.{k}: missing (a contract key?)")),
                    (None, Some(_)) => out.push(format!("{path}.{k}: new (update the snapshot)")),
                    (None, None) => {}
                }
            }
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => {
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                compare(x, y, &format!("{path}[{i}]"), out);
            }
        }
        (Value::Number(a), Value::Number(b)) => {
            let (x, y) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            if (x - y).abs() > 1e-9 * x.abs().max(y.abs()) {
                out.push(format!("{path}: {x} → {y}"));
            }
        }
        _ if want == got => {}
        _ => out.push(format!("{path}: {want} → {got}")),
    }
}

#[test]
fn every_bundled_examples_json_matches_its_snapshot() {
    let root = crate::util::root();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/it/snapshots");
    let update = std::env::var_os("VIVPEAK_UPDATE_SNAPSHOTS").is_some();
    let mut failures = Vec::new();
    for name in EXAMPLES {
        let case = format!("examples/{name}/case.toml");
        let out = crate::util::run_in(&root, &["run", &case, "--json", "--quiet"]);
        assert_eq!(out.code, 0, "{name}: {}", out.stderr);
        let got: Value = serde_json::from_str(&out.stdout).expect("JSON");
        let file = dir.join(format!("{name}.json"));
        if update {
            std::fs::write(&file, serde_json::to_string_pretty(&got).unwrap() + "\n").unwrap();
            continue;
        }
        let want: Value = serde_json::from_str(
            &std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display())),
        )
        .expect("snapshot JSON");
        let mut diff = Vec::new();
        compare(&want, &got, name, &mut diff);
        failures.extend(diff);
    }
    assert!(
        failures.is_empty(),
        "the examples' JSON moved from its snapshots:\n{}",
        failures.join("\n")
    );
}

/// `vivpeak run --json` writes the report field by field and its sweep in parallel pieces;
/// its bytes must be those of serde's derived `Serialize` of the same report, on every
/// example and on a sweep long enough for several chunks and pieces, with the DF model's
/// lock-in states, bands-free.
#[test]
fn the_streamed_json_is_the_derived_json_byte_for_byte() {
    let d = crate::util::Dir::new();
    let family = crate::util::root().join("examples/synthetic-b4/family.csv");
    d.write(
        "long.toml",
        &format!(
            "[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\nfamily = {:?}\n[sectional]\nscruton = {{ from = 0.5, to = 60.0, count = 40000 }}\n",
            family.display().to_string()
        ),
    );
    let mut cases: Vec<std::path::PathBuf> = EXAMPLES
        .iter()
        .map(|e| crate::util::root().join(format!("examples/{e}/case.toml")))
        .collect();
    cases.push(d.path("long.toml"));
    for path in cases {
        let case = vivpeak_cli::case::Case::load(&path).unwrap();
        let models = vivpeak_cli::run::models(&case).unwrap();
        let report = vivpeak_cli::run::run_with(&case, &models).unwrap();
        let derived = serde_json::to_vec(&report).unwrap();
        let report = vivpeak_cli::run::run_with(&case, &models).unwrap();
        let mut streamed = Vec::new();
        vivpeak_cli::output::json::write(&mut streamed, &report).unwrap();
        assert!(
            derived == streamed,
            "{}: the streamed JSON differs from the derived one",
            path.display()
        );
    }
}
