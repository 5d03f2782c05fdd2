//! Property tests over the mode-shape corpus of `tests/corpus/` (girder modes and tabulated
//! sines as FE programs export them, written by `examples/make_corpus.rs`; see the corpus
//! README). Every shape goes through every fast span-average table (Eq. 10b) and the
//! steady-state solver, with the Marra fit of Eq. 12, a van der Pol model and a small family
//! of PCHIP curves, and the answers are checked against slow references and each other.
//!
//! Files in `tests/corpus/raw/` have x decreasing or repeated, as FE programs write them;
//! they are read through [`sort_and_merge`] so that the tests work whether or not
//! `ModeShape::new` accepts them itself.

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::sync::LazyLock;
use vivpeak::aero::{AeroDamping, Curve, Envelope, Term, VanDerPol};
use vivpeak::modes::{ModeShape, SpanAverage, SpanDistribution};
use vivpeak::response::flexible::required_level;
use vivpeak::response::{Peak, SteadySolver, SteadyStates, Tail};

mod averages;
mod peaks;
mod sine;
mod variants;

// ---------------------------------------------------------------------------------------
// The models and the deck.

/// Mass per unit length (kg/m), deck width and depth (m), air density (kg/m³).
const MASS: f64 = 30_000.0;
const WIDTH: f64 = 24.0;
const DEPTH: f64 = 6.0;
const RHO: f64 = 1.225;
/// Mechanical damping ratios ξ0.
const DAMPING: [f64; 5] = [0.0005, 0.001, 0.002, 0.004, 0.008];
/// Smallest amplitude of the Marra data: Eq. 12 is held at its value there below it.
const HOLD: f64 = 0.011;
/// Allowable amplitude: 0.2 m over D.
const A_ALLOW: f64 = 0.2 / DEPTH;

/// The Marra et al. (2015) fit of Eq. 12 (examples/cable-stayed/case.toml).
static ENV: LazyLock<Envelope> = LazyLock::new(|| {
    Envelope::new(
        -0.6007375220397368,
        vec![
            Term {
                p: 25063.131432395967,
                c: 0.001398001681499896,
            },
            Term {
                p: 74.74679687993105,
                c: 0.01811759773794742,
            },
        ],
    )
    .expect("Marra envelope")
    .with_data_range(0.011, 0.06545)
});

fn vdp() -> VanDerPol {
    VanDerPol::new(31.879973999076057, 1137.618282022777).expect("van der Pol")
}

/// Five PCHIP curves: three smooth lock-in curves on one amplitude grid (the shared-knots
/// path of `of_curves`; the weakest has no VIV at the highest damping), one that rises then
/// falls (an unstable threshold below its peak), and one with alternating noise on a short
/// domain (many monotone pieces, the answer often above the data).
static CURVES: LazyLock<Vec<Curve>> = LazyLock::new(|| {
    let grid: Vec<f64> = (0..10).map(|i| 0.002 + 0.088 * i as f64 / 9.0).collect();
    let lock_in = |ur: f64, w: f64, c1: f64| {
        let h = grid
            .iter()
            .map(|&a| w * (60.0 * (-a / c1).exp() + 12.0 * (-a / 0.035).exp()) - 0.6)
            .collect();
        Curve::new(ur, grid.clone(), h).expect("lock-in curve")
    };
    let bump_a = vec![0.003, 0.006, 0.011, 0.018, 0.027, 0.038, 0.05, 0.065, 0.08];
    let bump_h = bump_a
        .iter()
        .map(|&a: &f64| -0.5 + 30.0 * (a / 0.02) * (1.0 - a / 0.02).exp())
        .collect();
    let noisy_a: Vec<f64> = (0..12).map(|i| 0.004 + 0.056 * i as f64 / 11.0).collect();
    let noisy_h = noisy_a
        .iter()
        .enumerate()
        .map(|(i, &a)| 40.0 * (-a / 0.01).exp() + 3.0 + if i % 2 == 0 { 0.8 } else { -0.8 })
        .collect();
    vec![
        lock_in(8.0, 0.15, 0.02),
        lock_in(9.0, 1.0, 0.014),
        lock_in(10.0, 0.8, 0.008),
        Curve::new(11.0, bump_a, bump_h).expect("bump curve"),
        Curve::new(7.5, noisy_a, noisy_h).expect("noisy curve"),
    ]
});

/// The damping level Sc·B/(2πD) = 2mξ0/(ρD²) of damping ratio ξ0.
fn level(xi: f64) -> f64 {
    let sc = 4.0 * PI * MASS * xi / (RHO * WIDTH * DEPTH);
    sc * WIDTH / (2.0 * PI * DEPTH)
}

/// The damping ratio whose level is `level`.
fn damping_of(level: f64) -> f64 {
    level * RHO * DEPTH * DEPTH / (2.0 * MASS)
}

/// The steady-state solver of a model (one place to change when the constructor returns a
/// `Result`).
fn solver<M: AeroDamping>(model: M) -> SteadySolver<M> {
    SteadySolver::new(model).expect("a finite table")
}

// ---------------------------------------------------------------------------------------
// The corpus.

fn corpus_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus")
}

/// The rows (x, φ) of a corpus CSV: `#` comment lines, then the header `x,phi`, then rows.
fn read_csv(path: &Path) -> (Vec<f64>, Vec<f64>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) = lines
        .next()
        .unwrap_or_else(|| panic!("{}: empty", path.display()));
    assert_eq!(header.trim(), "x,phi", "{}: header", path.display());
    let (mut x, mut phi) = (Vec::new(), Vec::new());
    for (i, line) in lines {
        let mut cols = line.split(',').map(|c| {
            c.trim()
                .parse::<f64>()
                .unwrap_or_else(|e| panic!("{} line {}: `{c}`: {e}", path.display(), i + 1))
        });
        let (Some(a), Some(b), None) = (cols.next(), cols.next(), cols.next()) else {
            panic!(
                "{} line {}: want two columns: {line}",
                path.display(),
                i + 1
            );
        };
        x.push(a);
        phi.push(b);
    }
    (x, phi)
}

/// The points sorted by x, with repeated x merged into one point when their φ agree (as
/// FE programs write a node shared by two elements twice). Panics on a repeated x whose φ
/// differ: that is a discontinuous shape, not an export quirk.
fn sort_and_merge(name: &str, x: &[f64], phi: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut pts: Vec<(f64, f64)> = x.iter().copied().zip(phi.iter().copied()).collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let big = phi.iter().fold(0.0f64, |m, p| m.max(p.abs()));
    let (mut xs, mut ps): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    for (x, p) in pts {
        if xs.last() == Some(&x) {
            let q = *ps.last().expect("a point");
            assert!(
                (p - q).abs() <= 1e-12 * big,
                "{name}: x = {x} twice with φ = {q} and {p}"
            );
            continue;
        }
        xs.push(x);
        ps.push(p);
    }
    (xs, ps)
}

type Table<M> = SteadySolver<SpanAverage<M>>;

/// One corpus shape with every fast table built over it.
struct Entry {
    /// File name without `.csv`, with `raw/` in front for the raw files.
    name: String,
    /// The rows as read (before any sorting).
    rows: (Vec<f64>, Vec<f64>),
    shape: ModeShape,
    dist: SpanDistribution,
    env: Table<&'static Envelope>,
    held: Table<&'static Envelope>,
    pair_held: Table<&'static Envelope>,
    pair_plain: Table<&'static Envelope>,
    of_env: Table<&'static Envelope>,
    vdp: Table<VanDerPol>,
    curves: Vec<Table<Curve>>,
    curves_shared: Vec<Table<Curve>>,
}

/// The slow reference model a table averages.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Reference {
    /// Eq. 12 as it is, down to A = 0.
    Plain,
    /// Eq. 12 held at H(0.011) below A = 0.011.
    Held,
    Vdp,
    /// Curve i, held at its first value below its first amplitude.
    Curve(usize),
}

impl Reference {
    fn h(self, amp: f64) -> f64 {
        match self {
            Reference::Plain => ENV.h1(amp),
            Reference::Held => ENV.h1(amp.max(HOLD)),
            Reference::Vdp => vdp().h1(amp),
            Reference::Curve(i) => {
                let c = &CURVES[i];
                c.h1(amp.max(c.domain().0))
            }
        }
    }

    fn is_envelope(self) -> bool {
        matches!(self, Reference::Plain | Reference::Held)
    }

    /// Eq. 12 and van der Pol are defined at every amplitude (a curve only on its data).
    fn defined_everywhere(self) -> bool {
        self.is_envelope() || self == Reference::Vdp
    }
}

/// What the tests ask of a table's solver, whatever its model type.
trait Solve: Sync {
    fn peak(&self, level: f64) -> Peak;
    fn solve(&self, level: f64) -> (SteadyStates, Peak);
    fn h(&self, a: f64) -> f64;
    fn domain(&self) -> (f64, f64);
    fn required(&self, a: f64) -> Option<f64>;
}

impl<M: AeroDamping + Sync> Solve for Table<M> {
    fn peak(&self, level: f64) -> Peak {
        SteadySolver::peak(self, level)
    }
    fn solve(&self, level: f64) -> (SteadyStates, Peak) {
        SteadySolver::solve(self, level)
    }
    fn h(&self, a: f64) -> f64 {
        self.model().h1(a)
    }
    fn domain(&self) -> (f64, f64) {
        self.model().domain()
    }
    fn required(&self, a: f64) -> Option<f64> {
        required_level(self, a).expect("a finite H̄")
    }
}

impl Entry {
    fn load(dir: &Path, file: &str) -> Self {
        let path = dir.join(file);
        let name = file.trim_end_matches(".csv").to_string();
        let rows = read_csv(&path);
        let shape = if name.starts_with("raw/") {
            let (x, phi) = sort_and_merge(&name, &rows.0, &rows.1);
            ModeShape::new(x, phi)
        } else {
            ModeShape::new(rows.0.clone(), rows.1.clone())
        }
        .unwrap_or_else(|e| panic!("{name}: {e}"));
        // Over the shape's own points (the fast tables against its own quadrature), not the
        // spline a coarse shape is resampled on.
        let dist = SpanDistribution::new(&shape);
        let env: &'static Envelope = &ENV;
        let (pair_held, pair_plain) = SpanAverage::envelope_pair(env, HOLD, &dist);
        Self {
            env: solver(SpanAverage::new(env, &dist)),
            held: solver(SpanAverage::held_below(env, HOLD, &dist)),
            pair_held: solver(pair_held),
            pair_plain: solver(pair_plain),
            of_env: solver(SpanAverage::of_envelope(env, &dist)),
            vdp: solver(SpanAverage::new(vdp(), &dist)),
            curves: CURVES
                .iter()
                .map(|c| solver(SpanAverage::of_curve(c.clone(), &dist)))
                .collect(),
            curves_shared: SpanAverage::of_curves(&CURVES, &dist)
                .into_iter()
                .map(solver)
                .collect(),
            name,
            rows,
            shape,
            dist,
        }
    }

    /// Every table with its name and the model it averages.
    fn tables(&self) -> Vec<(String, &dyn Solve, Reference)> {
        let mut t: Vec<(String, &dyn Solve, Reference)> = vec![
            ("Eq12 new".into(), &self.env, Reference::Plain),
            ("Eq12 held_below".into(), &self.held, Reference::Held),
            (
                "Eq12 envelope_pair.held".into(),
                &self.pair_held,
                Reference::Held,
            ),
            (
                "Eq12 envelope_pair.plain".into(),
                &self.pair_plain,
                Reference::Plain,
            ),
            ("Eq12 of_envelope".into(), &self.of_env, Reference::Plain),
            ("vdP new".into(), &self.vdp, Reference::Vdp),
        ];
        for (i, (a, b)) in self.curves.iter().zip(&self.curves_shared).enumerate() {
            let ur = CURVES[i].ur();
            t.push((format!("curve Ur={ur} of_curve"), a, Reference::Curve(i)));
            t.push((format!("curve Ur={ur} of_curves"), b, Reference::Curve(i)));
        }
        t
    }
}

/// Every corpus file, loaded once for all the tests (the raw folder's files prefixed with
/// `raw/`), sorted by name.
static CORPUS: LazyLock<Vec<Entry>> = LazyLock::new(|| {
    let dir = corpus_dir();
    let mut files = Vec::new();
    for (sub, prefix) in [(dir.clone(), ""), (dir.join("raw"), "raw/")] {
        for e in std::fs::read_dir(&sub).unwrap_or_else(|e| panic!("{}: {e}", sub.display())) {
            let p = e.expect("dir entry").path();
            if p.extension().is_some_and(|x| x == "csv") {
                let f = p.file_name().expect("name").to_string_lossy().into_owned();
                files.push(format!("{prefix}{f}"));
            }
        }
    }
    files.sort();
    // Two threads: the build is most of the suite's time and the machine has two cores.
    let half = files.len() / 2;
    let (a, b) = files.split_at(half);
    std::thread::scope(|s| {
        let h = s.spawn(|| a.iter().map(|f| Entry::load(&dir, f)).collect::<Vec<_>>());
        let mut out: Vec<Entry> = b.iter().map(|f| Entry::load(&dir, f)).collect();
        let mut first = h.join().expect("loader thread");
        first.append(&mut out);
        first
    })
});

fn entry(name: &str) -> &'static Entry {
    CORPUS
        .iter()
        .find(|e| e.name == name)
        .unwrap_or_else(|| panic!("no corpus file {name}.csv"))
}

// ---------------------------------------------------------------------------------------
// Helpers.

/// |got − want| ≤ rel·|want| + abs (false for NaN).
fn close(got: f64, want: f64, rel: f64, abs: f64) -> bool {
    (got - want).abs() <= rel * want.abs() + abs
}

/// Failures collected over the whole corpus, reported together.
#[derive(Default)]
struct Failures(Vec<String>);

impl Failures {
    fn check(&mut self, ok: bool, msg: impl FnOnce() -> String) {
        if !ok {
            self.0.push(msg());
        }
    }

    fn finish(self, what: &str) {
        if !self.0.is_empty() {
            let n = self.0.len();
            let shown: Vec<&str> = self.0.iter().take(60).map(String::as_str).collect();
            panic!("{what}: {n} failure(s):\n{}", shown.join("\n"));
        }
    }
}

/// The worst deviation, over the corpus, of each file and model from a reference.
#[derive(Default)]
struct Worst(BTreeMap<(String, String), (f64, String, f64, f64)>);

impl Worst {
    /// Records the deviation of `got` from `want` (at the point `at` names) measured in
    /// units of the tolerance rel·|want| + abs.
    #[allow(clippy::too_many_arguments)]
    fn add(
        &mut self,
        file: &str,
        model: &str,
        at: impl FnOnce() -> String,
        got: f64,
        want: f64,
        rel: f64,
        abs: f64,
    ) {
        let ratio = (got - want).abs() / (rel * want.abs() + abs);
        let ratio = if ratio.is_nan() { f64::INFINITY } else { ratio };
        let slot = self
            .0
            .entry((file.to_string(), model.to_string()))
            .or_insert((0.0, String::new(), got, want));
        if ratio > slot.0 {
            *slot = (ratio, at(), got, want);
        }
    }

    /// Panics listing every file and model beyond its tolerance, worst first (the first 60,
    /// or all with `CORPUS_ALL` set).
    fn finish(self, what: &str) {
        let mut bad: Vec<_> = self.0.into_iter().filter(|(_, v)| v.0 > 1.0).collect();
        if bad.is_empty() {
            return;
        }
        bad.sort_by(|x, y| y.1 .0.total_cmp(&x.1 .0));
        let shown = if std::env::var_os("CORPUS_ALL").is_some() {
            usize::MAX
        } else {
            60
        };
        let lines: Vec<String> = bad
            .iter()
            .take(shown)
            .map(|((file, model), (ratio, at, got, want))| {
                format!(
                    "{file} {model}: {at}: {got:.10} vs {want:.10} (relative {:.1e}, {ratio:.0}× the tolerance)",
                    (got - want) / want.abs()
                )
            })
            .collect();
        panic!(
            "{what}: {} file/model pair(s) fail, worst first:\n{}",
            bad.len(),
            lines.join("\n")
        );
    }
}

/// Amplitudes in [lo, hi]: a uniform grid of `uniform` points and `scattered` points
/// off it (golden-ratio sequence), so that both table knots and points between them are hit.
fn amplitudes(lo: f64, hi: f64, uniform: usize, scattered: usize) -> Vec<f64> {
    let mut a: Vec<f64> = (0..uniform)
        .map(|i| lo + (hi - lo) * i as f64 / (uniform - 1) as f64)
        .collect();
    a.extend((1..=scattered).map(|j| lo + (hi - lo) * (j as f64 * 0.618_033_988_749_895).fract()));
    a
}

/// The amplitudes a table is compared at: [0, 0.2] within its domain.
fn table_amplitudes(t: &dyn Solve, uniform: usize, scattered: usize) -> Vec<f64> {
    let (lo, hi) = t.domain();
    amplitudes(lo.max(0.0), hi.min(0.2), uniform, scattered)
}

/// H̄(a) = Σ W h(a s) / Σ W over points (s, W).
fn average(points: &[(f64, f64)], r: Reference, a: f64) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for &(s, w) in points {
        num += w * r.h(a * s);
        den += w;
    }
    num / den
}

/// (|φ|, w φ²) of the shape's own grid and quadrature weights: the naive form of the span
/// average, computed without the library's `SpanDistribution`.
fn own_grid(shape: &ModeShape) -> Vec<(f64, f64)> {
    shape
        .phi()
        .iter()
        .zip(shape.weights())
        .map(|(&p, &w)| (p.abs(), w * p * p))
        .collect()
}

/// Sub-intervals per interval of the fine quadrature (even: Simpson on each interval).
const REFINE: usize = 20;

/// (|φ|, W) of a quadrature 20× finer than the shape's grid: φ interpolated by the cubic
/// through the four nearest points (Lagrange), Simpson's rule on 20 sub-intervals of every
/// interval. Independent of the library's quadrature weights and distribution.
fn fine_grid(shape: &ModeShape) -> Vec<(f64, f64)> {
    let (x, phi) = (shape.x(), shape.phi());
    let n = x.len();
    let mut out = Vec::with_capacity((n - 1) * (REFINE + 1));
    for i in 0..n - 1 {
        let j0 = i.saturating_sub(1).min(n.saturating_sub(4));
        let stencil = j0..(j0 + 4).min(n);
        let h = x[i + 1] - x[i];
        for k in 0..=REFINE {
            let xx = if k == REFINE {
                x[i + 1]
            } else {
                x[i] + h * k as f64 / REFINE as f64
            };
            let mut p = 0.0;
            for j in stencil.clone() {
                let mut l = 1.0;
                for m in stencil.clone() {
                    if m != j {
                        l *= (xx - x[m]) / (x[j] - x[m]);
                    }
                }
                p += l * phi[j];
            }
            let c = if k == 0 || k == REFINE {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            out.push((p.abs(), c * h / (3.0 * REFINE as f64) * p * p));
        }
    }
    out
}

/// For a file `stem_mm` or `stem_km`, or `raw/stem_mirrored`, `raw/stem_dup`,
/// `raw/stem_mirrored_dup`: the base file `stem` whose shape it is.
fn base_of(name: &str) -> Option<(&str, &'static str)> {
    for (suffix, what) in [
        ("_mm", "x in mm"),
        ("_km", "x in km"),
        ("_mirrored_dup", "mirrored, duplicated nodes"),
        ("_mirrored", "mirrored"),
        ("_dup", "duplicated nodes"),
    ] {
        if let Some(stem) = name.strip_suffix(suffix) {
            return Some((stem.strip_prefix("raw/").unwrap_or(stem), what));
        }
    }
    None
}

// ---------------------------------------------------------------------------------------
// The corpus itself.

#[test]
fn the_corpus_has_every_kind_of_shape_and_is_small() {
    let names: Vec<&str> = CORPUS.iter().map(|e| e.name.as_str()).collect();
    let count = |p: &str| names.iter().filter(|n| n.starts_with(p)).count();
    for layout in [
        "1x1000",
        "2x500",
        "3x400",
        "4x300",
        "300-1088-300",
        "250-900-400",
        "100-100-300-1088-300-100-100",
    ] {
        for m in 1..=8 {
            entry(&format!("girder_{layout}_mode{m}"));
        }
    }
    for k in 1..=3 {
        for noise in ["1e-10", "1e-8", "1e-7", "1e-5"] {
            entry(&format!("sine_k{k}_noise{noise}"));
        }
        entry(&format!("sine_k{k}_graded"));
        entry(&format!("sine_k{k}_random"));
    }
    assert!(count("raw/") >= 4, "raw files: {names:?}");
    for e in CORPUS.iter() {
        let (x, _) = &e.rows;
        let increasing = x.windows(2).all(|w| w[1] > w[0]);
        if e.name.starts_with("raw/") {
            assert!(
                !increasing,
                "{}: increasing x belongs in the corpus, not raw/",
                e.name
            );
        } else {
            assert!(increasing, "{}: x not increasing: put it in raw/", e.name);
        }
        if let Some((stem, _)) = base_of(&e.name) {
            entry(stem); // the base of every variant exists
        }
    }
    let bytes: u64 = CORPUS
        .iter()
        .map(|e| {
            std::fs::metadata(corpus_dir().join(format!("{}.csv", e.name)))
                .expect("file")
                .len()
        })
        .sum();
    assert!(bytes < 2_000_000, "the corpus has {bytes} bytes");
}

/// Whether `ModeShape::new` takes FE exports as they are (rows in decreasing x, nodes
/// written twice) and gives the shape of the sorted, merged points.
#[test]

fn mode_shape_new_accepts_reversed_and_duplicated_x() {
    let mut f = Failures::default();
    for e in CORPUS.iter().filter(|e| e.name.starts_with("raw/")) {
        match ModeShape::new(e.rows.0.clone(), e.rows.1.clone()) {
            Ok(s) => f.check(s.x() == e.shape.x() && s.phi() == e.shape.phi(), || {
                format!("{}: accepted, but not as the sorted, merged points", e.name)
            }),
            Err(err) => f.0.push(format!("{}: {err}", e.name)),
        }
    }
    f.finish("raw FE exports refused by ModeShape::new");
}
