//! The case file (TOML): parsed with every key's location kept, then validated into library
//! types. Paths inside are relative to the case file; SI units.
//!
//! The keys are a contract shared with other tools: add, never rename.

pub mod bridge;
mod checks;
pub mod shapes;
pub mod signal;
pub mod simulate;
pub mod simulate_mode;

use crate::data::{collect_reads, read_table, read_text, Table, MAX_CASE_BYTES};
use crate::diag::{finite, positive, InputError, Source};
use serde::Deserialize;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::Spanned;
use vivpeak::aero::{Curve, Envelope, Family, Term, VanDerPol};
use vivpeak::fit::Terms;
use vivpeak::section::{Air, Section, STANDARD_AIR_DENSITY};
use vivpeak::study::AeroData;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCase {
    title: Option<String>,
    description: Option<String>,
    air: Option<RawAir>,
    section: Option<RawSection>,
    aero: Option<RawAero>,
    sectional: Option<RawSectional>,
    simulate: Option<simulate::RawSimulate>,
    bridge: Option<bridge::RawBridge>,
}

/// The top-level keys of [`RawCase`] alone, read first: a misspelt table (`[brigde]`) is
/// then named as such, with a did-you-mean, before a table of the right name that it left
/// incomplete (`[[bridge.mode]]` below it: "bridge: missing key damping") is reported.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)] // read for its keys only
struct TopKeys {
    title: Option<serde::de::IgnoredAny>,
    description: Option<serde::de::IgnoredAny>,
    air: Option<serde::de::IgnoredAny>,
    section: Option<serde::de::IgnoredAny>,
    aero: Option<serde::de::IgnoredAny>,
    sectional: Option<serde::de::IgnoredAny>,
    simulate: Option<serde::de::IgnoredAny>,
    bridge: Option<serde::de::IgnoredAny>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAir {
    density: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSection {
    width: Spanned<f64>,
    depth: Spanned<f64>,
    strouhal: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAero {
    family: Option<Spanned<String>>,
    steady: Option<Spanned<String>>,
    peaks: Option<Spanned<String>>,
    terms: Option<Spanned<shapes::TermsKey>>,
    fit: Option<Spanned<shapes::FitKey>>,
    envelope: Option<Spanned<RawEnvelope>>,
    vdp: Option<RawVdp>,
    signal: Option<Spanned<Vec<Spanned<signal::RawSignal>>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEnvelope {
    p0: Spanned<f64>,
    terms: Spanned<Vec<RawTerm>>,
    amplitude_range: Option<Spanned<Vec<f64>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTerm {
    p: Spanned<f64>,
    c: Spanned<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVdp {
    h0: Spanned<f64>,
    epsilon: Spanned<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSectional {
    scruton: Spanned<shapes::Scruton>,
}

pub use vivpeak::study::{FitChoice, PeakData, SteadyData};

/// The sources of H1* of a case ([`AeroData`]) and the files they were read from.
#[derive(Debug, Clone)]
pub struct Aero {
    /// The data and models, for the library.
    pub data: AeroData,
    /// The files as written in the case (`aero.family`, `aero.steady`, `aero.peaks`), for
    /// messages.
    pub family_path: Option<PathBuf>,
    /// See `family_path`.
    pub steady_path: Option<PathBuf>,
    /// See `family_path`.
    pub peaks_path: Option<PathBuf>,
    /// The `[[aero.signal]]` records, read but not yet identified.
    pub signals: Option<signal::Signals>,
}

/// What a case says about itself, for the report's title and its echo of the inputs.
#[derive(Debug, Clone, Default)]
pub struct About {
    /// `title`: one line naming the study (the report's title).
    pub title: Option<String>,
    /// `description`: what the case is, where its data come from.
    pub description: Option<String>,
    /// The case file's text as it was read.
    pub text: String,
}

/// A validated case.
#[derive(Debug, Clone)]
pub struct Case {
    /// The case file.
    pub path: PathBuf,
    /// Its title, description and text.
    pub about: About,
    /// `[air]`.
    pub air: Air,
    /// `[section]`.
    pub section: Section,
    /// `[aero]`.
    pub aero: Aero,
    /// `[sectional] scruton`: the Scruton numbers to evaluate.
    pub scruton: Option<Vec<f64>>,
    /// Things worth telling the user about the inputs (not errors).
    pub warnings: Vec<String>,
    /// `[simulate]`: a time-domain simulation (`vivpeak simulate`).
    pub simulate: Option<simulate::SimulateSpec>,
    /// `[bridge]`: the modes of a flexible deck.
    pub bridge: Option<bridge::Bridge>,
    /// Every file the case reads, itself first: no output may replace one of them.
    pub inputs: Vec<PathBuf>,
}

/// Largest Scruton sweep accepted (`count` of a range).
pub const MAX_SWEEP: usize = 10_000_000;

impl Case {
    /// Reads and validates the case file at `path`, and every data file it names.
    pub fn load(path: &Path) -> Result<Case, InputError> {
        let text = read_text(path, "case file", MAX_CASE_BYTES)?;
        Self::parse(path, &text)
    }

    /// Validates case-file text `text` that was read from `path`, reading the data files
    /// it names.
    pub fn parse(path: &Path, text: &str) -> Result<Case, InputError> {
        let (case, read) = collect_reads(|| Self::parse_keys(path, text));
        let mut case = case?;
        case.inputs = std::iter::once(path.to_path_buf()).chain(read).collect();
        Ok(case)
    }

    fn parse_keys(path: &Path, text: &str) -> Result<Case, InputError> {
        let src = Source { path, text };
        // Through serde_path_to_error, so that a value of the wrong type is named by its key
        // path (`section.width`), not only by its line.
        fn typed<T: serde::de::DeserializeOwned>(
            src: &Source,
            text: &str,
        ) -> Result<T, InputError> {
            toml::Deserializer::parse(text)
                .map_err(|e| src.error(e.span(), "case file", e.message()).0)
                .and_then(|de| {
                    serde_path_to_error::deserialize(de).map_err(|e| {
                        // toml's Spanned<T> is a struct with private field names: not the user's.
                        let path = e
                            .path()
                            .to_string()
                            .split('.')
                            .filter(|k| !k.starts_with("$__serde_spanned"))
                            .collect::<Vec<_>>()
                            .join(".");
                        let inner = e.into_inner();
                        let msg = shapes::reword(inner.message());
                        let key = if path.is_empty() || path == "." {
                            "case file".to_string()
                        } else {
                            shapes::key_name(&path)
                        };
                        src.error(inner.span(), &key, msg).0
                    })
                })
                .map_err(InputError)
        }
        typed::<TopKeys>(&src, text)?;
        let raw: RawCase = typed(&src, text)?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let air = match raw.air.as_ref().and_then(|a| a.density.as_ref()) {
            Some(d) => Air::new(positive(&src, d, "[air] density")?)
                .map_err(|e| src.error(Some(d.span()), "[air] density", e))?,
            None => Air::new(STANDARD_AIR_DENSITY).expect("standard air is valid"),
        };
        let rs = raw.section.as_ref().ok_or_else(|| {
            src.error(
                None,
                "[section]",
                "missing table; it needs width and depth (m)",
            )
        })?;
        let width = positive(&src, &rs.width, "[section] width")?;
        let depth = positive(&src, &rs.depth, "[section] depth")?;
        let mut section = Section::new(width, depth)
            .map_err(|e| src.error(Some(rs.width.span()), "[section]", e))?;
        let section_warnings: Vec<String> = section
            .plausibility_warnings()
            .into_iter()
            .map(|w| format!("[section]: {w}"))
            .collect();
        if let Some(st) = &rs.strouhal {
            let v = positive(&src, st, "[section] strouhal")?;
            section = section
                .with_strouhal(v)
                .map_err(|e| src.error(Some(st.span()), "[section] strouhal", e))?;
        }
        let ra = raw.aero.as_ref().ok_or_else(|| {
            src.error(
                None,
                "[aero]",
                "missing table; give at least one source of H1*: family, steady, peaks, [aero.envelope] or [aero.vdp]",
            )
        })?;
        let mut warnings = section_warnings;
        let mut aero = load_aero(&src, &dir, &section, ra, &mut warnings)?;
        if let Some(sig) = &ra.signal {
            if sig.get_ref().is_empty() {
                return Err(src.error(
                    Some(sig.span()),
                    "[[aero.signal]]",
                    "the list of records is empty",
                ));
            }
            aero.signals = Some(signal::load_signals(
                &src,
                &dir,
                &section,
                &air,
                sig.get_ref(),
            )?);
        }
        let scruton = raw
            .sectional
            .as_ref()
            .map(|s| scruton_list(&src, &s.scruton))
            .transpose()?;
        let bridge = raw
            .bridge
            .as_ref()
            .map(|b| bridge::load(&src, &dir, b))
            .transpose()?;
        if let Some(b) = &bridge {
            bridge::check_magnitudes(&src, b, &air, &section)?;
            warnings.extend(bridge::damping_warnings(b));
        }
        if let Some(rb) = &raw.bridge {
            warnings.extend(bridge::unused_keys(&src, rb));
        }
        // After [bridge]: `[simulate] mode` names one of its modes.
        let simulate = raw
            .simulate
            .as_ref()
            .map(|r| simulate::validate(&src, r, &air, &section, bridge.as_ref()))
            .transpose()?;
        Ok(Case {
            path: path.to_path_buf(),
            about: About {
                title: raw.title.clone().filter(|t| !t.trim().is_empty()),
                description: raw.description.clone().filter(|t| !t.trim().is_empty()),
                text: text.to_string(),
            },
            air,
            section,
            aero,
            scruton,
            warnings,
            simulate,
            bridge,
            inputs: Vec::new(),
        })
    }
}

fn data_path(dir: &Path, file: &Spanned<String>) -> PathBuf {
    dir.join(file.get_ref())
}

fn load_aero(
    src: &Source,
    dir: &Path,
    section: &Section,
    ra: &RawAero,
    warnings: &mut Vec<String>,
) -> Result<Aero, InputError> {
    let family = ra
        .family
        .as_ref()
        .map(|f| {
            load_family(&read_table(
                &data_path(dir, f),
                "family file",
                &["ur", "amplitude", "h1"],
                &[],
            )?)
        })
        .transpose()?;
    let steady = ra
        .steady
        .as_ref()
        .map(|f| {
            load_steady(
                section,
                &read_table(
                    &data_path(dir, f),
                    "steady-amplitude file",
                    &["ur", "scruton", "amplitude"],
                    &[],
                )?,
                warnings,
            )
        })
        .transpose()?;
    let peaks = ra
        .peaks
        .as_ref()
        .map(|f| {
            let table = read_table(
                &data_path(dir, f),
                "peak-amplitude file",
                &["scruton", "amplitude"],
                &[
                    "ur_at_peak",
                    "frequency_hz",
                    "mass_kg_per_m",
                    "damping_ratio",
                    "air_density",
                ],
            )?;
            load_peaks(section, &table, warnings)
        })
        .transpose()?;
    let terms = match ra.terms.as_ref().map(|t| (t.get_ref(), t.span())) {
        None => Terms::Auto,
        Some((shapes::TermsKey::Fixed(n @ 1..=4), _)) => Terms::Fixed(*n as usize),
        Some((shapes::TermsKey::Word(w), _)) if w == "auto" => Terms::Auto,
        Some((other, span)) => {
            let got = match other {
                shapes::TermsKey::Fixed(n) => n.to_string(),
                shapes::TermsKey::Word(w) => format!("\"{}\"", w.escape_debug()),
            };
            return Err(src.error(
                Some(span),
                "[aero] terms",
                format!("must be 1, 2, 3, 4 or \"auto\", got {got}"),
            ));
        }
    };
    let fit = match ra.fit.as_ref().map(|f| *f.get_ref()) {
        None | Some(shapes::FitKey::LeastSquares) => {
            FitChoice::Eq12(vivpeak::fit::Fit::LeastSquares)
        }
        Some(shapes::FitKey::OneSided) => FitChoice::Eq12(vivpeak::fit::Fit::OneSided),
        Some(shapes::FitKey::None) => FitChoice::None,
    };
    let envelope = ra
        .envelope
        .as_ref()
        .map(|e| {
            let re = e.get_ref();
            let p0 = finite(src, &re.p0, "[aero.envelope] p0")?;
            if re.terms.get_ref().is_empty() {
                return Err(src.error(
                    Some(re.terms.span()),
                    "[aero.envelope] terms",
                    "needs at least one {{ p, c }} term",
                ));
            }
            let terms = re
                .terms
                .get_ref()
                .iter()
                .map(|t| {
                    Ok(Term {
                        p: finite(src, &t.p, "[aero.envelope] terms.p")?,
                        c: positive(src, &t.c, "[aero.envelope] terms.c")?,
                    })
                })
                .collect::<Result<Vec<_>, InputError>>()?;
            let env = Envelope::new(p0, terms)
                .map_err(|err| src.error(Some(e.span()), "[aero.envelope]", err))?;
            match &re.amplitude_range {
                None => Ok(env),
                Some(r) => match r.get_ref().as_slice() {
                    [lo, hi] if lo.is_finite() && hi.is_finite() && *lo > 0.0 && hi > lo => {
                        Ok(env.with_data_range(*lo, *hi))
                    }
                    _ => Err(src.error(
                        Some(r.span()),
                        "[aero.envelope] amplitude_range",
                        "must be [lo, hi] with 0 < lo < hi: the amplitudes A of the data the envelope was fitted to",
                    )),
                },
            }
        })
        .transpose()?;
    let vdp = ra
        .vdp
        .as_ref()
        .map(|v| {
            let h0 = finite(src, &v.h0, "[aero.vdp] h0")?;
            let eps = finite(src, &v.epsilon, "[aero.vdp] epsilon")?;
            VanDerPol::new(h0, eps).map_err(|e| src.error(Some(v.h0.span()), "[aero.vdp]", e))
        })
        .transpose()?;
    if family.is_none()
        && steady.is_none()
        && peaks.is_none()
        && envelope.is_none()
        && vdp.is_none()
        && ra.signal.is_none()
    {
        return Err(src.error(
            None,
            "[aero]",
            "no source of H1*: give family, steady, peaks, [[aero.signal]], [aero.envelope] or [aero.vdp]",
        ));
    }
    if fit == FitChoice::None && ra.terms.is_some() {
        warnings.push(format!(
            "{}: [aero] terms is ignored with fit = \"none\" (no Eq. 12 is fitted)",
            src.path.display()
        ));
    }
    let written = |f: &Option<Spanned<String>>| f.as_ref().map(|f| PathBuf::from(f.get_ref()));
    Ok(Aero {
        family_path: written(&ra.family),
        steady_path: written(&ra.steady),
        peaks_path: written(&ra.peaks),
        signals: None,
        data: AeroData {
            family,
            steady,
            peaks,
            identified: None,
            terms,
            fit,
            envelope,
            vdp,
        },
    })
}

/// Rows grouped by a key column, in file order: (key, row indices).
/// The rows of `t` grouped by the value of column `key` ([`vivpeak::aero::group_by_value`]).
fn groups(t: &Table, key: &str) -> Vec<(f64, Vec<usize>)> {
    vivpeak::aero::group_by_value(t.column(key))
}

fn check_positive(t: &Table, col: &str, allow_zero: bool) -> Result<(), InputError> {
    for (i, &v) in t.column(col).iter().enumerate() {
        if v < 0.0 || (!allow_zero && v == 0.0) {
            let need = if allow_zero {
                "zero or positive"
            } else {
                "positive"
            };
            return Err(t.error_at(i, col, format!("{v} must be {need}")));
        }
    }
    Ok(())
}

/// The family of a table with columns `ur,amplitude,h1` (`[aero] family`): one curve per
/// Ur, in file order, each checked (Ur positive, A zero or positive and strictly
/// increasing, two points or more), errors naming the line and column. The Python module's
/// `Family.from_csv` reads files with it too.
pub fn load_family(t: &Table) -> Result<Family, InputError> {
    check_positive(t, "ur", false)?;
    check_positive(t, "amplitude", true)?;
    checks::plausible_amplitudes(t, "amplitude")?;
    let (a, h) = (t.column("amplitude"), t.column("h1"));
    let mut curves = Vec::new();
    for (ur, rows) in groups(t, "ur") {
        if rows.len() < 2 {
            return Err(t.error_at(
                rows[0],
                "ur",
                format!("the curve Ur = {ur} has a single point; a curve needs at least two"),
            ));
        }
        for w in rows.windows(2) {
            if a[w[1]] <= a[w[0]] {
                let what = if a[w[1]] == a[w[0]] {
                    "repeats"
                } else {
                    "is below"
                };
                return Err(t.error_at(
                    w[1],
                    "amplitude",
                    format!(
                        "{} {what} the previous amplitude {} of curve Ur = {ur} (line {}); amplitudes must be strictly increasing within a curve",
                        a[w[1]],
                        a[w[0]],
                        t.lines[w[0]]
                    ),
                ));
            }
        }
        let curve = Curve::new(
            ur,
            rows.iter().map(|&i| a[i]).collect(),
            rows.iter().map(|&i| h[i]).collect(),
        )
        .map_err(|e| t.error_at(rows[0], "ur", e))?;
        curves.push(curve);
    }
    Family::new(curves).map_err(|e| InputError(format!("{}: {e}", t.path.display())))
}

fn load_steady(
    section: &Section,
    t: &Table,
    warnings: &mut Vec<String>,
) -> Result<SteadyData, InputError> {
    check_positive(t, "ur", false)?;
    check_positive(t, "scruton", false)?;
    check_positive(t, "amplitude", false)?;
    checks::plausible_amplitudes(t, "amplitude")?;
    let (ur, sc, a) = (t.column("ur"), t.column("scruton"), t.column("amplitude"));
    let mut singles = Vec::new();
    for (u, rows) in groups(t, "ur") {
        checks::falling_with_scruton(
            t,
            &rows,
            &format!("steady amplitudes at Ur = {u}"),
            warnings,
        );
        if rows.len() < 2 {
            let i = rows[0];
            singles.push((ur[i], sc[i], a[i]));
            warnings.push(format!(
                "{}: line {}: Ur = {u} has a single steady amplitude: it is an envelope point (A = {}, H1* = Sc·B/(2πD)), not a curve; a curve of H1* (for the DF model) needs two or more Scruton numbers",
                t.path.display(),
                t.lines[i],
                a[i]
            ));
            continue;
        }
        for (k, &i) in rows.iter().enumerate() {
            if let Some(&j) = rows[..k].iter().find(|&&j| a[j] == a[i]) {
                return Err(t.error_at(
                    i,
                    "amplitude",
                    format!(
                        "duplicate amplitude {} at Ur = {u} (also on line {})",
                        a[i], t.lines[j]
                    ),
                ));
            }
        }
    }
    let rows: Vec<(f64, f64, f64)> = (0..t.len()).map(|i| (ur[i], sc[i], a[i])).collect();
    let curves: Vec<(f64, f64, f64)> = rows
        .iter()
        .copied()
        .filter(|r| !singles.contains(r))
        .collect();
    let family = (!curves.is_empty())
        .then(|| vivpeak::fit::steady_family(section, &curves))
        .transpose()
        .map_err(|e| InputError(format!("{}: {e}", t.path.display())))?;
    Ok(SteadyData {
        rows,
        family,
        singles,
    })
}

fn load_peaks(
    section: &Section,
    t: &Table,
    warnings: &mut Vec<String>,
) -> Result<PeakData, InputError> {
    check_positive(t, "scruton", false)?;
    check_positive(t, "amplitude", false)?;
    checks::plausible_amplitudes(t, "amplitude")?;
    checks::falling_with_scruton(t, &(0..t.len()).collect::<Vec<_>>(), "peaks", warnings);
    for (col, zero_ok) in [
        ("ur_at_peak", false),
        ("frequency_hz", false),
        ("mass_kg_per_m", false),
        ("damping_ratio", true),
        ("air_density", false),
    ] {
        if t.optional(col).is_some() {
            check_positive(t, col, zero_ok)?;
        }
    }
    // With the test set-up given, its Scruton number can be checked (Sc = 4π m ξ0/(ρ B D)).
    if let (Some(m), Some(xi), Some(rho)) = (
        t.optional("mass_kg_per_m"),
        t.optional("damping_ratio"),
        t.optional("air_density"),
    ) {
        for i in 0..t.len() {
            let air = vivpeak::section::Air { density: rho[i] };
            let sc = vivpeak::section::scruton(m[i], xi[i], &air, section);
            let given = t.column("scruton")[i];
            if ((sc - given) / given).abs() > 0.05 {
                warnings.push(format!(
                    "{}: line {}: the set-up gives Sc = 4π m ξ0/(ρ B D) = {sc:.3}, but the scruton column says {given}; check the section's B and D",
                    t.path.display(),
                    t.lines[i]
                ));
            }
        }
    }
    let rows = t
        .column("scruton")
        .iter()
        .copied()
        .zip(t.column("amplitude").iter().copied())
        .collect();
    Ok(PeakData {
        rows,
        ur: t.optional("ur_at_peak").map(<[f64]>::to_vec),
    })
}

fn scruton_list(src: &Source, v: &Spanned<shapes::Scruton>) -> Result<Vec<f64>, InputError> {
    let key = "[sectional] scruton";
    let span: Option<Range<usize>> = Some(v.span());
    let list = match v.get_ref() {
        shapes::Scruton::List(items) => {
            if items.is_empty() {
                return Err(src.error(span, key, "the list of Scruton numbers is empty"));
            }
            items.clone()
        }
        shapes::Scruton::Range(r) => {
            let (from, to) = (r.from, r.to);
            let count = match usize::try_from(r.count) {
                Ok(n) if (1..=MAX_SWEEP).contains(&n) => n,
                _ => {
                    return Err(src.error(
                        span,
                        key,
                        format!(
                            "`count` = {} must be a whole number from 1 to {MAX_SWEEP}",
                            r.count
                        ),
                    ))
                }
            };
            if !(from.is_finite() && to.is_finite() && from > 0.0 && to >= from) {
                return Err(src.error(
                    span,
                    key,
                    format!("the range needs 0 < from <= to, got from = {from}, to = {to}"),
                ));
            }
            if count == 1 && from != to {
                return Err(src.error(span, key, "`count` = 1 needs from = to"));
            }
            let step = |i: usize| {
                if count == 1 {
                    0.0
                } else {
                    i as f64 / (count - 1) as f64
                }
            };
            match r.spacing {
                shapes::Spacing::Log => {
                    let ratio = to / from;
                    (0..count).map(|i| from * ratio.powf(step(i))).collect()
                }
                shapes::Spacing::Linear => {
                    (0..count).map(|i| from + (to - from) * step(i)).collect()
                }
            }
        }
    };
    if let Some(bad) = list.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
        return Err(src.error(
            span,
            key,
            format!("Scruton numbers must be positive, got {bad}"),
        ));
    }
    Ok(list)
}
