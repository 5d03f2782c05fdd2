//! The flexible-deck benchmark of issue 3: bench/case.toml (5 modes × 100 damping ratios ×
//! the 21-curve synthetic family × 2,500-point shapes), the whole `vivpeak run` job from
//! reading the case to the report. Compare with bench/numpy_flex.py.

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;

fn flex(c: &mut Criterion) {
    let case = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../bench/case.toml");
    c.bench_function(
        "bridge 5 modes x 100 damping x 21 curves x 2500 points",
        |b| {
            b.iter(|| {
                let case = vivpeak_cli::case::Case::load(&case).unwrap();
                let models = vivpeak_cli::run::models(&case).unwrap();
                let report = vivpeak_cli::run::run_with(&case, &models).unwrap();
                std::hint::black_box(report.modes.map(|m| m.len()))
            })
        },
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = flex
}
criterion_main!(benches);
