//! Identification of H1* from one record of 10^6 samples (200 s at 5 kHz of a decay to
//! resonance made with Eq. 8, with white noise of 1 % of its steady amplitude: the record of
//! `bench/identify.toml`): the library's `identify` without and with 200 bootstrap
//! replicates (issue 22: with them ≥ 10× a NumPy/SciPy version of the same job, see
//! bench/README.md), its validation, and the whole `vivpeak run` job of that case
//! in-process, the record's CSV read alone beside it.

use criterion::{criterion_group, criterion_main, Criterion};
use std::fmt::Write;
use std::hint::black_box;
use std::path::Path;
use vivpeak::aero::{AeroDamping, Envelope, Term};
use vivpeak::identify::signal::SignalProcessor;
use vivpeak::identify::synthetic::{add_white_noise, Eq8};
use vivpeak::identify::{identify, Options, Record, Setup, StillAir};
use vivpeak_cli::case::Case;

/// The whole `vivpeak run` job of a case in-process: read it and its data, identify and
/// fit, solve, render the text.
fn whole_run(path: &Path) -> usize {
    let case = Case::load(path).unwrap();
    let models = vivpeak_cli::run::models(&case).unwrap();
    let report = vivpeak_cli::run::run_with(&case, &models).unwrap();
    vivpeak_cli::output::render(&report).len()
}

fn bench(c: &mut Criterion) {
    let truth = Envelope::new(
        -4.0,
        vec![Term { p: 30.0, c: 0.015 }, Term { p: 10.0, c: 0.05 }],
    )
    .unwrap();
    let eq = Eq8 {
        mass: 7.3,
        omega: 49.5,
        damping: 0.005,
        density: 1.22,
        depth: 0.075,
    };
    let (t, mut y) = eq.simulate(|a| truth.h1(a), None, 0.045, 199.9998, 5000.0);
    assert_eq!(t.len(), 1_000_000);
    // 1 % of the steady amplitude A = 0.020, as bench/identify-record.toml
    add_white_noise(&mut y, 0.0002 * 0.075, 1);
    let record = Record::new(&t, &y).unwrap();
    let setup = Setup {
        mass: 7.3,
        omega: 49.5,
        density: 1.22,
        depth: 0.075,
    };
    let still = StillAir::Constant(0.005);
    let mut processor = SignalProcessor::new();
    let mut g = c.benchmark_group("identify");
    g.sample_size(10);
    for boot in [0usize, 200] {
        let o = Options {
            bootstrap: boot,
            ..Options::default()
        };
        g.bench_function(format!("1e6 samples, bootstrap {boot}"), |b| {
            b.iter(|| black_box(identify(&mut processor, &record, &setup, &still, &o).unwrap()))
        });
    }
    g.bench_function("1e6 samples, record validation", |b| {
        b.iter(|| black_box(Record::new(&t, &y).unwrap()))
    });
    let o = Options {
        bootstrap: 0,
        ..Options::default()
    };
    g.bench_function("1e6 samples, validation + identify, bootstrap 0", |b| {
        b.iter(|| {
            let r = Record::new(&t, &y).unwrap();
            black_box(identify(&mut processor, &r, &setup, &still, &o).unwrap())
        })
    });
    // The case of bench/identify.toml on this record, written as `vivpeak simulate` writes a
    // series (t, y, v in full).
    let dir = tempfile::tempdir().unwrap();
    let mut csv = String::with_capacity(60_000_000);
    csv.push_str("t,y,v\n");
    for i in 0..t.len() {
        let v = if i + 1 < t.len() {
            (y[i + 1] - y[i]) * 5000.0
        } else {
            0.0
        };
        let _ = writeln!(csv, "{},{},{v}", t[i], y[i]);
    }
    std::fs::write(dir.path().join("record.csv"), csv).unwrap();
    let case = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../bench/identify.toml"),
    )
    .unwrap()
    .replace("../target/bench/identify-record.csv", "record.csv");
    let path = dir.path().join("case.toml");
    std::fs::write(&path, case).unwrap();
    g.bench_function("bench/identify.toml: read the case and its record", |b| {
        b.iter(|| black_box(Case::load(&path).unwrap()))
    });
    g.bench_function("bench/identify.toml: the whole run job", |b| {
        b.iter(|| black_box(whole_run(&path)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
