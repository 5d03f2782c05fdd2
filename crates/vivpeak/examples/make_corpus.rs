//! Writes the mode-shape corpus of `crates/vivpeak/tests/corpus/` (read by
//! `tests/corpus/main.rs`): girder modes of several span layouts and tabulated sines as finite
//! element programs export them (noise, mirrored rows, duplicated nodes, mm and km, uneven
//! grids, any sign and scale). Deterministic: fixed seeds, no dependencies.
//!
//! ```sh
//! cargo run -p vivpeak --release --example make_corpus
//! ```
//!
//! Every `*.csv` of the corpus (and of its `raw/` folder) is deleted and written again, so
//! the folder holds exactly what this program writes. See `tests/corpus/README.md`.

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use vivpeak::modes::girder::{Girder, SAMPLES_PER_ELEMENT};

/// SplitMix64 (the generator of vivpeak's bootstrap and noise, copied so that the corpus does not
/// depend on that module).
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// Units of the x column.
#[derive(Clone, Copy)]
enum Unit {
    M,
    Mm,
    Km,
}

impl Unit {
    /// Decimal places of a value given in nanometres.
    fn decimals(self) -> u32 {
        match self {
            Unit::M => 9,
            Unit::Mm => 6,
            Unit::Km => 12,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Unit::M => "m",
            Unit::Mm => "mm",
            Unit::Km => "km",
        }
    }
}

/// `v` × 10^−`decimals` written exactly, trailing zeros trimmed: the x of every variant of
/// a shape comes from one integer (nanometres), so that a file in mm or km holds exactly
/// the decimal digits of its file in m, shifted.
fn decimal(v: i64, decimals: u32) -> String {
    let p = 10i64.pow(decimals);
    let (sign, a) = if v < 0 { ("-", -v) } else { ("", v) };
    let (int, frac) = (a / p, a % p);
    let mut f = format!("{frac:0width$}", width = decimals as usize);
    while f.ends_with('0') {
        f.pop();
    }
    if f.is_empty() {
        format!("{sign}{int}")
    } else {
        format!("{sign}{int}.{f}")
    }
}

/// One shape as it will be written: x in nanometres, φ as text (so that duplicated rows are
/// the same text), in row order.
#[derive(Clone)]
struct Rows {
    x_nm: Vec<i64>,
    phi: Vec<String>,
}

impl Rows {
    fn new(x: &[f64], phi: &[f64], digits: usize) -> Self {
        Self {
            x_nm: x.iter().map(|&x| (x * 1e9).round() as i64).collect(),
            phi: phi.iter().map(|p| format!("{p:.digits$e}")).collect(),
        }
    }

    /// x' = L − x in the same row order (x decreasing): the shape exported from the far end.
    fn mirrored(&self) -> Self {
        let l = *self.x_nm.iter().max().expect("rows");
        Self {
            x_nm: self.x_nm.iter().map(|x| l - x).collect(),
            phi: self.phi.clone(),
        }
    }

    /// Every row whose index is a multiple of `every` written twice (node of two elements).
    fn duplicated(&self, every: usize) -> Self {
        let mut out = Self {
            x_nm: Vec::new(),
            phi: Vec::new(),
        };
        for (i, (x, p)) in self.x_nm.iter().zip(&self.phi).enumerate() {
            let times = if i % every == 0 { 2 } else { 1 };
            for _ in 0..times {
                out.x_nm.push(*x);
                out.phi.push(p.clone());
            }
        }
        out
    }

    fn text(&self, comment: &str, unit: Unit) -> String {
        let mut s = String::new();
        for line in comment.lines() {
            writeln!(s, "# {line}").unwrap();
        }
        writeln!(
            s,
            "# x in {}; written by crates/vivpeak/examples/make_corpus.rs (do not edit)",
            unit.name()
        )
        .unwrap();
        s.push_str("x,phi\n");
        for (x, p) in self.x_nm.iter().zip(&self.phi) {
            writeln!(s, "{},{p}", decimal(*x, unit.decimals())).unwrap();
        }
        s
    }
}

struct Writer {
    dir: PathBuf,
    files: usize,
    bytes: usize,
}

impl Writer {
    fn write(&mut self, name: &str, rows: &Rows, comment: &str, unit: Unit) {
        let text = rows.text(comment, unit);
        let path = self.dir.join(name);
        fs::create_dir_all(path.parent().expect("parent")).expect("corpus folder");
        fs::write(&path, &text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        self.files += 1;
        self.bytes += text.len();
    }
}

/// Deletes every CSV of the corpus folder and of its `raw/` subfolder.
fn clean(dir: &Path) {
    for d in [dir.to_path_buf(), dir.join("raw")] {
        let Ok(entries) = fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.extension().is_some_and(|x| x == "csv") {
                fs::remove_file(&p).expect("remove old corpus file");
            }
        }
    }
}

const EI: f64 = 2.0e12;
const MASS: f64 = 3.0e4;
const LENGTH: f64 = 1000.0;
const SINE_POINTS: usize = 1001;

/// Multiplicative relative noise of the tabulated sines.
const NOISE: [(f64, &str); 4] = [
    (1e-10, "1e-10"),
    (1e-8, "1e-8"),
    (1e-7, "1e-7"),
    (1e-5, "1e-5"),
];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus");
    fs::create_dir_all(&dir)?;
    clean(&dir);
    let mut w = Writer {
        dir,
        files: 0,
        bytes: 0,
    };
    let mut rng = SplitMix64(0x5EED_C0A9_0001);

    // Girder modes 1–8: φ mass-normalised (∫ m φ² dx = 1, so φ in 1/√kg) with the sign the
    // eigen solver gives, 9 significant digits, as an FE program exports them.
    let layouts: [(&str, Vec<f64>, usize); 7] = [
        ("1x1000", vec![1000.0], 40),
        ("2x500", vec![500.0, 500.0], 40),
        ("3x400", vec![400.0; 3], 40),
        ("4x300", vec![300.0; 4], 40),
        ("300-1088-300", vec![300.0, 1088.0, 300.0], 40),
        ("250-900-400", vec![250.0, 900.0, 400.0], 40),
        (
            "100-100-300-1088-300-100-100",
            vec![100.0, 100.0, 300.0, 1088.0, 300.0, 100.0, 100.0],
            50,
        ),
    ];
    for (tag, spans, elements) in &layouts {
        let modes = Girder::new(spans.clone(), &[EI], &[MASS], 0.0)?
            .with_elements(*elements)?
            .modes(8)?;
        for (j, mode) in modes.iter().enumerate() {
            let sh = &mode.shape;
            let modal = sh.modal_mass().expect("girder shapes carry mass");
            let phi: Vec<f64> = sh.phi().iter().map(|p| p / modal.sqrt()).collect();
            let rows = Rows::new(sh.x(), &phi, 8);
            let name = format!("girder_{tag}_mode{}", j + 1);
            // The girder shares its elements between spans by length (at least 4 a span).
            let elements = (sh.x().len() - 1) / SAMPLES_PER_ELEMENT;
            let comment = format!(
                "Euler-Bernoulli girder pinned at every support, spans {spans:?} m, EI = {EI:e} N m2,\n\
                 m = {MASS:e} kg/m, {elements} elements sampled {SAMPLES_PER_ELEMENT} times each (vivpeak::modes::girder):\n\
                 vertical mode {} (omega = {:.6} rad/s), phi mass-normalised (1/sqrt(kg)).",
                j + 1,
                mode.omega
            );
            w.write(&format!("{name}.csv"), &rows, &comment, Unit::M);
            if *tag == "250-900-400" && (j == 0 || j == 2) {
                for unit in [Unit::Mm, Unit::Km] {
                    let c = format!(
                        "{comment}\nThe same rows as {name}.csv with x in {}.",
                        unit.name()
                    );
                    w.write(&format!("{name}_{}.csv", unit.name()), &rows, &c, unit);
                }
                // Every node where two elements meet written twice.
                let c = format!("{comment}\nEvery node where two elements meet written twice.");
                w.write(
                    &format!("raw/{name}_dup.csv"),
                    &rows.duplicated(SAMPLES_PER_ELEMENT),
                    &c,
                    Unit::M,
                );
                let c = format!(
                    "{comment}\nx measured from the far end: x' = L - x, rows in decreasing x'."
                );
                w.write(
                    &format!("raw/{name}_mirrored.csv"),
                    &rows.mirrored(),
                    &c,
                    Unit::M,
                );
                if j == 0 {
                    let c = format!(
                        "{comment}\nx measured from the far end (rows in decreasing x') and every element node written twice."
                    );
                    w.write(
                        &format!("raw/{name}_mirrored_dup.csv"),
                        &rows.mirrored().duplicated(SAMPLES_PER_ELEMENT),
                        &c,
                        Unit::M,
                    );
                }
            }
            if *tag == "300-1088-300" && j == 1 {
                let c = format!("{comment}\nEvery node where two elements meet written twice.");
                w.write(
                    &format!("raw/{name}_dup.csv"),
                    &rows.duplicated(SAMPLES_PER_ELEMENT),
                    &c,
                    Unit::M,
                );
            }
        }
    }

    // Tabulated sines of k half waves over 1000 m, 1 m spacing, with multiplicative noise.
    let uniform: Vec<f64> = (0..SINE_POINTS)
        .map(|i| LENGTH * i as f64 / (SINE_POINTS - 1) as f64)
        .collect();
    for k in 1..=3 {
        let kf = k as f64;
        for (eps, tag) in NOISE {
            let phi: Vec<f64> = uniform
                .iter()
                .map(|&x| (kf * PI * x / LENGTH).sin() * (1.0 + eps * rng.uniform(-1.0, 1.0)))
                .collect();
            let rows = Rows::new(&uniform, &phi, 12);
            let name = format!("sine_k{k}_noise{tag}");
            let comment = format!(
                "phi = sin({k} pi x / L) (1 + {tag} u), u uniform in [-1, 1), L = 1000 m,\n\
                 {SINE_POINTS} points 1 m apart, 13 significant digits."
            );
            w.write(&format!("{name}.csv"), &rows, &comment, Unit::M);
            if eps == 1e-7 {
                for unit in [Unit::Mm, Unit::Km] {
                    let c = format!(
                        "{comment}\nThe same rows as {name}.csv with x in {}.",
                        unit.name()
                    );
                    w.write(&format!("{name}_{}.csv", unit.name()), &rows, &c, unit);
                }
                let c = format!(
                    "{comment}\nx measured from the far end: x' = L - x, rows in decreasing x'."
                );
                w.write(
                    &format!("raw/{name}_mirrored.csv"),
                    &rows.mirrored(),
                    &c,
                    Unit::M,
                );
                if k == 2 {
                    let c = format!(
                        "{comment}\nEvery 10th point (the nodes of 10 m elements, ends included) written twice."
                    );
                    w.write(
                        &format!("raw/{name}_dup.csv"),
                        &rows.duplicated(10),
                        &c,
                        Unit::M,
                    );
                }
            }
        }
    }

    // Uneven grids, exact sines, arbitrary sign and scale.
    for k in 1..=3 {
        let kf = k as f64;
        // Graded: x = L (u − 0.6 sin(2πu)/(2π)), spacing 0.4 h at the ends to 1.6 h mid-span.
        let graded: Vec<f64> = (0..SINE_POINTS)
            .map(|i| {
                let u = i as f64 / (SINE_POINTS - 1) as f64;
                if i == SINE_POINTS - 1 {
                    LENGTH
                } else {
                    LENGTH * (u - 0.6 * (2.0 * PI * u).sin() / (2.0 * PI))
                }
            })
            .collect();
        let scale = -37.2;
        let phi: Vec<f64> = graded
            .iter()
            .map(|&x| scale * (kf * PI * x / LENGTH).sin())
            .collect();
        let comment = format!(
            "phi = {scale} sin({k} pi x / L), L = 1000 m, {SINE_POINTS} points on a graded grid\n\
             x = L (u - 0.6 sin(2 pi u) / (2 pi)), u uniform: spacing 0.4 m at the ends, 1.6 m mid-span."
        );
        w.write(
            &format!("sine_k{k}_graded.csv"),
            &Rows::new(&graded, &phi, 12),
            &comment,
            Unit::M,
        );
        // Random spacing: gaps uniform in [0.25, 1.75] m (neighbours up to 7× apart), scaled
        // to the span.
        let gaps: Vec<f64> = (1..SINE_POINTS).map(|_| rng.uniform(0.25, 1.75)).collect();
        let total: f64 = gaps.iter().sum();
        let mut x = vec![0.0];
        let mut acc = 0.0;
        for g in &gaps {
            acc += g;
            x.push(LENGTH * acc / total);
        }
        let scale = [0.0042, -1.0e3, 7.5][k - 1];
        let phi: Vec<f64> = x
            .iter()
            .map(|&x| scale * (kf * PI * x / LENGTH).sin())
            .collect();
        let comment = format!(
            "phi = {scale} sin({k} pi x / L), L = 1000 m, {SINE_POINTS} points with random spacing\n\
             (gaps uniform in [0.25, 1.75] m before scaling to L: neighbouring gaps up to 7 times apart)."
        );
        w.write(
            &format!("sine_k{k}_random.csv"),
            &Rows::new(&x, &phi, 12),
            &comment,
            Unit::M,
        );
    }

    println!(
        "wrote {} files, {} bytes, to {}",
        w.files,
        w.bytes,
        w.dir.display()
    );
    Ok(())
}
