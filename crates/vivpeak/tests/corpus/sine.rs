//! The analytic sine.

use super::*;

/// Intervals of the Simpson rule of the exact sine.
const EXACT_INTERVALS: usize = 100_000;

/// (|sin u|, W) of Simpson's rule with 10^5 intervals on u ∈ [0, π]: the exact sine's span
/// average, the same for every number k of half waves (each half wave has the same
/// distribution of |φ|).
static EXACT_SINE: LazyLock<Vec<(f64, f64)>> = LazyLock::new(|| {
    let n = EXACT_INTERVALS;
    (0..=n)
        .map(|i| {
            let u = PI * i as f64 / n as f64;
            let c = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let s = u.sin();
            (s.abs(), c * s * s)
        })
        .collect()
});

/// H̄ and dH̄/da of Eq. 12 (plain or held) over points (s, W).
fn envelope_average(points: &[(f64, f64)], held: bool, a: f64) -> (f64, f64) {
    let (mut h, mut d, mut den) = (0.0, 0.0, 0.0);
    for &(s, w) in points {
        let amp = a * s;
        den += w;
        if held && amp < HOLD {
            h += w * ENV.h1(HOLD);
        } else {
            let (v, dv) = ENV.h1_and_slope(amp);
            h += w * v;
            d += w * s * dv;
        }
    }
    (h / den, d / den)
}

/// The root of H̄(a) = `level` (H̄ falling) by Newton from `start`, kept in a bracket.
pub(super) fn envelope_root(points: &[(f64, f64)], held: bool, level: f64, start: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 1.0);
    let mut a = start;
    for _ in 0..100 {
        let (h, d) = envelope_average(points, held, a);
        let g = h - level;
        if g > 0.0 {
            lo = a;
        } else {
            hi = a;
        }
        let mut next = a - g / d;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - a).abs() <= 1e-14 * a || hi - lo <= 1e-15 {
            return next;
        }
        a = next;
    }
    a
}

/// The exact sine's answers (they do not depend on k): Eq. 12 peaks at every damping
/// ([plain, held]), damping required ([plain, held]) and ∫φ⁴/∫φ².
struct ExactSine {
    peaks: Vec<[f64; 2]>,
    required: [f64; 2],
    m4: f64,
}

static EXACT: LazyLock<ExactSine> = LazyLock::new(|| {
    let exact = &*EXACT_SINE;
    // Newton starts from a tabulated sine's answers.
    let start = entry("sine_k1_noise1e-7");
    let peaks = DAMPING
        .iter()
        .map(|&xi| {
            let lv = level(xi);
            [
                envelope_root(exact, false, lv, start.env.peak(lv).amplitude),
                envelope_root(exact, true, lv, start.held.peak(lv).amplitude),
            ]
        })
        .collect();
    let required = [false, true].map(|held| damping_of(envelope_average(exact, held, A_ALLOW).0));
    let (num, den) = exact
        .iter()
        .fold((0.0, 0.0), |(n, d), &(s, w)| (n + w * s * s, d + w));
    ExactSine {
        peaks,
        required,
        m4: num / den,
    }
});

/// The tabulated sines (k = 1, 2, 3 half waves, 1 m spacing) with their peak tolerance: 1e-5
/// for noise up to 1e-7, 1e-4 for noise 1e-5.
fn noisy_sines() -> Vec<(&'static Entry, f64)> {
    let mut out = Vec::new();
    for k in 1..=3 {
        for (noise, tol) in [
            ("1e-10", 1e-5),
            ("1e-8", 1e-5),
            ("1e-7", 1e-5),
            ("1e-5", 1e-4),
        ] {
            out.push((entry(&format!("sine_k{k}_noise{noise}")), tol));
        }
    }
    out
}

/// The Eq. 12 tables of a shape: name, solver, held below 0.011.
fn envelope_tables(e: &Entry) -> [(&'static str, &Table<&'static Envelope>, bool); 4] {
    [
        ("Eq12 new", &e.env, false),
        ("Eq12 held_below", &e.held, true),
        ("Eq12 envelope_pair.plain", &e.pair_plain, false),
        ("Eq12 envelope_pair.held", &e.pair_held, true),
    ]
}

/// The tabulated sines give the exact sine's damping required (Eq. 12, plain and held) to
/// 0.2 % and its van der Pol peaks to 1e-5 (1e-4 with noise 1e-5) at every damping.
#[test]
fn tabulated_sines_give_the_exact_sines_damping_required_and_vdp_peaks() {
    let (exact, v) = (&*EXACT, vdp());
    let mut f = Failures::default();
    for (e, tol) in noisy_sines() {
        for (name, t, held) in envelope_tables(e) {
            let req = damping_of(
                required_level(t, A_ALLOW)
                    .expect("a finite H̄")
                    .expect("required level"),
            );
            let want = exact.required[usize::from(held)];
            f.check(close(req, want, 2e-3, 0.0), || {
                format!(
                    "{} {name}: damping required {req} vs exact sine {want} ({:.1e})",
                    e.name,
                    req / want - 1.0
                )
            });
        }
        for xi in DAMPING {
            let lv = level(xi);
            let got = e.vdp.peak(lv).amplitude;
            let want = 2.0 * ((1.0 - lv / v.h0) / (v.epsilon * exact.m4)).sqrt();
            f.check(close(got, want, tol, 0.0), || {
                format!(
                    "{} vdP: ξ0 = {xi}: peak {got} vs exact sine {want} ({:.1e})",
                    e.name,
                    got / want - 1.0
                )
            });
        }
    }
    f.finish("tabulated sine ≠ exact sine");
}

/// The tabulated sines (k = 1, 2, 3 half waves, noise 1e-10 … 1e-5) give Eq. 12 peaks,
/// plain and held, equal to the root of a direct quadrature of the same file (Newton on
/// Σ w φ² H(a|φ|) / Σ w φ² over its points, no table, no reduced rule) to 1e-5 at every
/// damping.
#[test]
fn tabulated_sines_give_the_direct_quadratures_envelope_peaks() {
    let mut f = Failures::default();
    for (e, _) in noisy_sines() {
        let own = own_grid(&e.shape);
        for (name, t, held) in envelope_tables(e) {
            for &xi in DAMPING.iter() {
                let lv = level(xi);
                let got = t.peak(lv).amplitude;
                let want = envelope_root(&own, held, lv, got);
                f.check(close(got, want, 1e-5, 0.0), || {
                    format!(
                        "{} {name}: ξ0 = {xi}: peak {got} vs direct quadrature {want}",
                        e.name
                    )
                });
            }
        }
    }
    f.finish("tabulated sine's Eq. 12 peak ≠ its direct quadrature's");
}

/// The tabulated sines give the exact sine's Eq. 12 peaks (plain and held) to 1e-5 (1e-4
/// with noise 1e-5) at every damping. Each failure also shows the root of the file's own
/// quadrature (no table): when it misses by as much, the file's grid is the cause.
#[test]
#[ignore = "library limitation: on the k = 2 sines (1 m spacing) the file's own quadrature puts the peak 2.9e-5 (plain) and 1.5e-5 (held) above the exact sine's at ξ0 = 0.0005: the grid does not resolve Eq. 12 near the nodes; see the corpus README"]
fn tabulated_sines_give_the_exact_sines_envelope_peaks() {
    let exact = &*EXACT;
    let mut f = Failures::default();
    for (e, tol) in noisy_sines() {
        let own = own_grid(&e.shape);
        for (name, t, held) in envelope_tables(e) {
            for (&xi, want) in DAMPING.iter().zip(&exact.peaks) {
                let want = want[usize::from(held)];
                let lv = level(xi);
                let got = t.peak(lv).amplitude;
                f.check(close(got, want, tol, 0.0), || {
                    let grid = envelope_root(&own, held, lv, got);
                    format!(
                        "{} {name}: ξ0 = {xi}: peak {got} vs exact sine {want} ({:.1e}); the file's own quadrature: {grid} ({:.1e})",
                        e.name,
                        got / want - 1.0,
                        grid / want - 1.0
                    )
                });
            }
        }
    }
    f.finish("tabulated sine's Eq. 12 peak ≠ exact sine's");
}

/// The span averages of the 1e-7-noise sines equal the exact sine's to 1e-5 relative
/// (+1e-6 absolute) at 25 amplitudes in [0, 0.2]: Eq. 12 plain and held, van der Pol.
#[test]
#[ignore = "library limitation: at 1 m spacing the file's own quadrature misses the exact sine's Eq. 12 average by up to 1.1e-4 at a = 0.1-0.2 (k = 2); see the corpus README"]
fn tabulated_sine_averages_equal_the_exact_sines() {
    let exact = &*EXACT_SINE;
    let mut worst = Worst::default();
    for k in 1..=3 {
        let e = entry(&format!("sine_k{k}_noise1e-7"));
        for (name, t, r) in e.tables() {
            if r.defined_everywhere() {
                for a in table_amplitudes(t, 17, 8) {
                    let want = average(exact, r, a);
                    worst.add(
                        &e.name,
                        &name,
                        || format!("a = {a:.5}"),
                        t.h(a),
                        want,
                        1e-5,
                        1e-6,
                    );
                }
            }
        }
    }
    worst.finish("tabulated sine's H̄ ≠ exact sine's");
}
