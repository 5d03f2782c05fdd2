//! RK4 steps per second of the simulator's one driver (`vivpeak::simulate::simulate`), one
//! trajectory on one core, for each model. Each step evaluates the model four times.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use vivpeak::aero::{Envelope, Term, VanDerPol};
use vivpeak::section::{Air, Structure};
use vivpeak::simulate::{simulate, Forcing, Lift, Oscillator, Sectional, Settings, VanDerPolDeck};
use vivpeak::testing::lock_in_family;

const STEPS: f64 = 1_000_000.0;

fn settings(omega: f64) -> Settings {
    // 64 steps per period, one million steps.
    Settings::per_period(omega, 64.0, STEPS / 64.0 * std::f64::consts::TAU / omega)
}

fn run<S: Oscillator>(sys: &S, omega: f64) -> f64 {
    let s = simulate(sys, black_box(1e-4), 0.0, &settings(omega), |_, _, _, _| {}).unwrap();
    s.steady_amplitude
}

fn bench(c: &mut Criterion) {
    // Marra-like set-up: D = 0.075 m, m = 7.19 kg/m, f0 = 7.88 Hz, Sc ≈ 21.7.
    let air = Air::new(1.22).unwrap();
    let depth = 0.075;
    let st = Structure::new(7.19, 49.5, 0.0065).unwrap();
    let env = Envelope::new(
        -0.8,
        vec![Term { p: 45.0, c: 0.012 }, Term { p: 9.0, c: 0.05 }],
    )
    .unwrap();
    // Calibration for a shared machine: one million dependent multiply-adds (about 6 to 8
    // cycles each on an idle x86-64 core); read the other numbers against it.
    let mut cal = c.benchmark_group("calibration");
    cal.throughput(Throughput::Elements(1_000_000));
    cal.sample_size(10);
    cal.bench_function("dependent_mul_add_chain", |b| {
        b.iter(|| {
            let mut x = black_box(0.5f64);
            for _ in 0..1_000_000 {
                x = x * 0.999 + 0.0001;
            }
            x
        })
    });
    cal.finish();
    let mut g = c.benchmark_group("simulate");
    g.throughput(Throughput::Elements(STEPS as u64));
    g.sample_size(10);
    let sys = Sectional::new(&env, &st, &air, depth).unwrap();
    g.bench_function("sectional_envelope_eq12_rk4", |b| {
        b.iter(|| run(&sys, st.omega))
    });
    let one = Envelope::new(-0.8, vec![Term { p: 45.0, c: 0.012 }]).unwrap();
    let sys1 = Sectional::new(&one, &st, &air, depth).unwrap();
    g.bench_function("sectional_envelope_one_term_rk4", |b| {
        b.iter(|| run(&sys1, st.omega))
    });
    let fam = lock_in_family(9, 30);
    let curve = fam.curves()[5].clone();
    let sysc = Sectional::new(&curve, &st, &air, depth).unwrap();
    g.bench_function("sectional_family_curve_rk4", |b| {
        b.iter(|| {
            let mut s = settings(st.omega);
            s.outside = vivpeak::simulate::Outside::Hold;
            simulate(&sysc, black_box(0.003 * depth), 0.0, &s, |_, _, _, _| {})
                .unwrap()
                .steady_amplitude
        })
    });
    let vdp = VanDerPolDeck::new(VanDerPol::new(30.0, 1000.0).unwrap(), &st, &air, depth).unwrap();
    g.bench_function("van_der_pol_true_force_rk4", |b| {
        b.iter(|| run(&vdp, st.omega))
    });
    let mut f = Forcing::new(air.density, 8.0 * 7.88 * depth, depth, st.mass);
    f.lift = Some(Lift {
        coefficient: 0.01,
        omega: st.omega,
        phase: 0.0,
    });
    let forced = Sectional::new(&env, &st, &air, depth)
        .unwrap()
        .with_excitation(f);
    g.bench_function("sectional_envelope_with_lift_forcing_rk4", |b| {
        b.iter(|| run(&forced, st.omega))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
