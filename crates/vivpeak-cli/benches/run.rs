//! Benchmarks of the core issue: the whole `vivpeak run` job (read the case and its data,
//! fit, solve, render) for a 10^5-value Scruton sweep on Eq. 12; the DF model over a 21-curve
//! family at 100 Scruton numbers; and the Eq. 12 fit alone (n = 2 and auto).

use criterion::{criterion_group, criterion_main, Criterion};
use std::fmt::Write;
use std::hint::black_box;
use std::path::Path;
use vivpeak::fit::{fit_envelope, peak_points, Terms};
use vivpeak::section::Section;
use vivpeak_cli::case::Case;

fn marra_dir(count: usize) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/marra2015");
    std::fs::copy(root.join("peaks.csv"), dir.path().join("peaks.csv")).unwrap();
    std::fs::write(
        dir.path().join("case.toml"),
        format!(
            "[air]\ndensity = 1.22\n[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\npeaks = \"peaks.csv\"\nterms = 2\n[sectional]\nscruton = {{ from = 0.5, to = 80.0, count = {count} }}\n"
        ),
    )
    .unwrap();
    dir
}

fn family_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let fam = vivpeak::testing::lock_in_family(21, 40);
    let mut csv = String::from("ur,amplitude,h1\n");
    for c in fam.curves() {
        for (a, h) in c.amplitudes().iter().zip(c.values()) {
            let _ = writeln!(csv, "{},{a},{h}", c.ur());
        }
    }
    std::fs::write(dir.path().join("family.csv"), csv).unwrap();
    std::fs::write(
        dir.path().join("case.toml"),
        "[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\nfamily = \"family.csv\"\nterms = 2\n[sectional]\nscruton = { from = 0.5, to = 80.0, count = 100 }\n",
    )
    .unwrap();
    dir
}

fn whole_run(path: &Path, json: bool) -> usize {
    let case = Case::load(path).unwrap();
    let models = vivpeak_cli::run::models(&case).unwrap();
    let report = vivpeak_cli::run::run_with(&case, &models).unwrap();
    if json {
        serde_json::to_vec(&report).unwrap().len()
    } else {
        vivpeak_cli::output::render(&report).len()
    }
}

fn benches(c: &mut Criterion) {
    let sweep = marra_dir(100_000);
    let path = sweep.path().join("case.toml");
    c.bench_function("run: 1e5-value Sc sweep on Eq. 12 (text)", |b| {
        b.iter(|| whole_run(black_box(&path), false))
    });
    c.bench_function("run: 1e5-value Sc sweep on Eq. 12 (json)", |b| {
        b.iter(|| whole_run(black_box(&path), true))
    });

    let fam = family_dir();
    let path = fam.path().join("case.toml");
    c.bench_function("run: DF over a 21-curve family at 100 Sc", |b| {
        b.iter(|| whole_run(black_box(&path), true))
    });

    let s = Section::new(0.3, 0.075).unwrap();
    let points = peak_points(&s, &vivpeak::testing::MARRA_2015_PEAKS);
    c.bench_function("fit: Eq. 12, n = 2, Marra data", |b| {
        b.iter(|| fit_envelope(black_box(&points), Terms::Fixed(2)).unwrap())
    });
    c.bench_function("fit: Eq. 12, auto, Marra data", |b| {
        b.iter(|| fit_envelope(black_box(&points), Terms::Auto).unwrap())
    });
}

criterion_group! {
    name = run;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = benches
}
criterion_main!(run);
