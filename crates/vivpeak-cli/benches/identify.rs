//! Identification of H1* from one record of 10^6 samples (200 s at 5 kHz of a decay to
//! resonance made with Eq. 8): the target is under 100 ms without bootstrap.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use vivpeak::aero::{AeroDamping, Envelope, Term};
use vivpeak::identify::signal::SignalProcessor;
use vivpeak::identify::synthetic::Eq8;
use vivpeak::identify::{identify, Options, Record, Setup, StillAir};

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
    let (t, y) = eq.simulate(|a| truth.h1(a), None, 0.045, 199.9998, 5000.0);
    assert_eq!(t.len(), 1_000_000);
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
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
