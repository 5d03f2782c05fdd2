//! The benchmark sweep of `python/bench/peak_amplitude.py` in Rust, in-process: the Marra
//! peaks, Eq. 12 with two terms, 10^5 Scruton numbers from 0.5 to 80 (bench/README.md,
//! `run`). Times (best of 30) the fit, the command line's sweep (`Sweeper::map_chunks`,
//! every model, as `vivpeak run` computes its text table) and the envelope's solver alone
//! over the same levels as `Envelope.peak_amplitude` runs it (runs of 1 024 with a cursor
//! on the rayon pool).

use rayon::prelude::*;
use std::time::Instant;
use vivpeak::response::SteadySolver;
use vivpeak::section::Section;
use vivpeak::study::{AeroData, Models, Sweeper};

fn main() {
    let section = Section::new(0.3, 0.075).expect("a valid section");
    let peaks = vec![
        (1.9, 0.06545),
        (3.3, 0.06079),
        (6.0, 0.05083),
        (8.7, 0.04642),
        (13.0, 0.03862),
        (21.7, 0.0295),
        (38.7, 0.01975),
        (54.4, 0.01415),
        (78.1, 0.011),
    ];
    let n = 100_000;
    let sc: Vec<f64> = (0..n)
        .map(|i| 0.5 + (80.0 - 0.5) * i as f64 / (n - 1) as f64)
        .collect();
    let mut best = [f64::INFINITY; 3];
    for _ in 0..30 {
        let t = Instant::now();
        let models = Models::build(&AeroData::from_peaks(peaks.clone()), &section).expect("fit");
        let fit = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let sweeper = Sweeper::new(&models, &section, n).expect("solvers");
        let sums = sweeper.map_chunks(&sc, 1024, |_, rows| {
            rows.iter().map(|r| r.amax.unwrap_or(0.0)).sum::<f64>()
        });
        let sweep = t.elapsed().as_secs_f64();
        std::hint::black_box(sums);
        let solver = SteadySolver::new(models.envelope_model().expect("an envelope").clone())
            .expect("solver");
        let t = Instant::now();
        let mut out = vec![0.0; n];
        out.par_chunks_mut(1024)
            .zip(sc.par_chunks(1024))
            .for_each(|(o, c)| {
                let mut cursor = solver.cursor();
                for (o, &s) in o.iter_mut().zip(c) {
                    *o = solver
                        .solve_near(section.damping_level(s), &mut cursor)
                        .1
                        .amplitude;
                }
            });
        let alone = t.elapsed().as_secs_f64();
        std::hint::black_box(out);
        for (b, x) in best.iter_mut().zip([fit, sweep, alone]) {
            *b = b.min(x);
        }
    }
    println!(
        "best of 30: fit {:.2} ms; the command line's sweep (every model) {:.2} ms; the envelope's solver alone {:.2} ms",
        best[0] * 1e3,
        best[1] * 1e3,
        best[2] * 1e3
    );
}
