//! `[[aero.signal]]`: free-vibration records (decay- or grow-to-resonance) from which H1*(A)
//! is identified at one Ur (paper Sec. 4), read, validated and run through
//! [`vivpeak::identify`]. Records of one Ur are merged; where the case also has steady
//! amplitudes at that Ur, the two methods are combined ([`vivpeak::identify::combine_with_steady`]).
//!
//! Keys of one entry (SI units; paths relative to the case file):
//! `file` (CSV with columns t,y in s and m), `ur` or `u` (m/s), `mass` (kg/m), `omega`
//! (rad/s) or `frequency` (Hz), `damping` (ξ0) or `still_air` (a wind-off decay CSV),
//! optional `kind` ("decay" | "grow"; detected when absent), `bandwidth` (σf/f0 of the
//! Gaussian band-pass, default 0.1), `points` (amplitudes reported, default 25), `bootstrap`
//! (replicates for the 90 % bands, default 200, 0 for none) and `seed` (default 1).

use crate::data::{read_table, Table};
use crate::diag::positive;
use crate::diag::{InputError, Source};
use serde::Deserialize;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use toml::Spanned;
use vivpeak::identify::signal::SignalProcessor;
use vivpeak::identify::{
    self, combine_with_steady, damping_curve, merge, DampingCurve, H1Curve, IdentifyError, Kind,
    Options, Record, Setup, StillAir,
};
use vivpeak::section::{Air, Section};
use vivpeak::study::SteadyData;

/// One `[[aero.signal]]` entry as read.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSignal {
    file: Spanned<String>,
    ur: Option<Spanned<f64>>,
    u: Option<Spanned<f64>>,
    mass: Option<Spanned<f64>>,
    omega: Option<Spanned<f64>>,
    frequency: Option<Spanned<f64>>,
    damping: Option<Spanned<f64>>,
    still_air: Option<Spanned<String>>,
    kind: Option<Spanned<String>>,
    bandwidth: Option<Spanned<f64>>,
    points: Option<Spanned<i64>>,
    bootstrap: Option<Spanned<i64>>,
    seed: Option<Spanned<i64>>,
}

/// Largest bootstrap count accepted.
pub const MAX_BOOTSTRAP: i64 = 100_000;

pub use vivpeak::study::{Identified, IdentifiedCurve, RecordInfo};

/// The records of one Ur: (Ur, curves with their files, bootstrap count, seed).
type UrGroup = (f64, Vec<(H1Curve, String)>, usize, u64);

fn same_ur(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-6 * a.abs().max(b.abs())
}

fn count(
    src: &Source,
    v: &Option<Spanned<i64>>,
    key: &str,
    default: i64,
    range: std::ops::RangeInclusive<i64>,
) -> Result<i64, InputError> {
    match v {
        None => Ok(default),
        Some(s) if range.contains(s.get_ref()) => Ok(*s.get_ref()),
        Some(s) => Err(src.error(
            Some(s.span()),
            key,
            format!(
                "must be a whole number from {} to {}, got {}",
                range.start(),
                range.end(),
                s.get_ref()
            ),
        )),
    }
}

/// Maps a record error to a message naming the file and, for a sample, its line.
fn record_error(t: &Table, e: IdentifyError) -> InputError {
    match e {
        IdentifyError::TimeNotIncreasing { sample, t: ti, previous } => t.error_at(
            sample,
            "t",
            format!("time {ti} does not increase (previous {previous}); times must be strictly increasing"),
        ),
        IdentifyError::UnevenSampling { sample, dt, expected } => t.error_at(
            sample,
            "t",
            format!("time step {dt} s differs from the record's mean step {expected} s by more than 5 %: resample the record uniformly"),
        ),
        IdentifyError::NotFinite { sample, what } => {
            t.error_at(sample, what, "not a finite number")
        }
        other => InputError(format!("{}: {other}", t.path.display())),
    }
}

fn read_record(path: &Path, what: &str) -> Result<(Table, Record), InputError> {
    let t = read_table(path, what, &["t", "y"], &[])?;
    let r = Record::new(t.column("t"), t.column("y")).map_err(|e| record_error(&t, e))?;
    Ok((t, r))
}

/// Reads, validates and identifies every `[[aero.signal]]` entry; combines with the steady
/// amplitudes of the same Ur when `steady` has them.
pub fn load_signals(
    src: &Source,
    dir: &Path,
    section: &Section,
    air: &Air,
    raw: &[Spanned<RawSignal>],
    steady: Option<&SteadyData>,
) -> Result<Identified, InputError> {
    let mut processor = SignalProcessor::new();
    let mut still_cache: HashMap<PathBuf, DampingCurve> = HashMap::new();
    let mut per_ur: Vec<UrGroup> = Vec::new();
    let mut records = Vec::new();
    let mut warnings = Vec::new();
    for (i, entry) in raw.iter().enumerate() {
        let s = entry.get_ref();
        let key = |k: &str| format!("[[aero.signal]] #{} {k}", i + 1);
        let span = Some(entry.span());
        let mass = match &s.mass {
            Some(m) => positive(src, m, &key("mass"))?,
            None => {
                return Err(src.error(
                    span,
                    &key("mass"),
                    "missing key; give the mass per unit span (kg/m)",
                ))
            }
        };
        let omega = match (&s.omega, &s.frequency) {
            (Some(o), None) => positive(src, o, &key("omega"))?,
            (None, Some(f)) => 2.0 * std::f64::consts::PI * positive(src, f, &key("frequency"))?,
            (Some(o), Some(_)) => {
                return Err(src.error(
                    Some(o.span()),
                    &key("omega"),
                    "give omega (rad/s) or frequency (Hz), not both",
                ))
            }
            (None, None) => {
                return Err(src.error(
                    span,
                    &key("omega"),
                    "missing key; give omega (rad/s) or frequency (Hz)",
                ))
            }
        };
        let f0 = omega / (2.0 * std::f64::consts::PI);
        let ur = match (&s.ur, &s.u) {
            (Some(u), None) => positive(src, u, &key("ur"))?,
            (None, Some(u)) => section.reduced_speed(positive(src, u, &key("u"))?, f0),
            (Some(u), Some(_)) => {
                return Err(src.error(Some(u.span()), &key("ur"), "give ur or u (m/s), not both"))
            }
            (None, None) => {
                return Err(src.error(
                    span,
                    &key("ur"),
                    "missing key; give ur (reduced speed U/(f0 D)) or u (wind speed, m/s)",
                ))
            }
        };
        let kind = match &s.kind {
            None => None,
            Some(k) => match k.get_ref().as_str() {
                "decay" => Some(Kind::Decay),
                "grow" => Some(Kind::Grow),
                other => {
                    return Err(src.error(
                        Some(k.span()),
                        &key("kind"),
                        format!("must be \"decay\" or \"grow\", got \"{other}\""),
                    ))
                }
            },
        };
        let band = match &s.bandwidth {
            None => 0.1,
            Some(b) => {
                let v = *b.get_ref();
                if !(v.is_finite() && (0.005..=0.3).contains(&v)) {
                    return Err(src.error(
                        Some(b.span()),
                        &key("bandwidth"),
                        format!("must be between 0.005 and 0.3 (σf/f0 of the band-pass), got {v}"),
                    ));
                }
                v
            }
        };
        let options = Options {
            band,
            points: count(src, &s.points, &key("points"), 25, 3..=1000)? as usize,
            bootstrap: count(src, &s.bootstrap, &key("bootstrap"), 200, 0..=MAX_BOOTSTRAP)?
                as usize,
            seed: count(src, &s.seed, &key("seed"), 1, 0..=i64::MAX)? as u64,
            kind,
        };
        let setup = Setup {
            mass,
            omega,
            density: air.density,
            depth: section.depth,
        };
        let still = match (&s.damping, &s.still_air) {
            (Some(d), None) => {
                let x = *d.get_ref();
                if !(x.is_finite() && (0.0..0.5).contains(&x)) {
                    return Err(src.error(Some(d.span()), &key("damping"), format!("must be a damping ratio from 0 to 0.5, got {x}")));
                }
                StillAir::Constant(x)
            }
            (None, Some(f)) => {
                let path = dir.join(f.get_ref());
                let curve = match still_cache.get(&path) {
                    Some(c) => c.clone(),
                    None => {
                        let (t, rec) = read_record(&path, "still-air record")?;
                        let o = Options { kind: None, ..options };
                        let c = damping_curve(&mut processor, &rec, &setup, &o)
                            .map_err(|e| record_error(&t, e))?;
                        if c.kind != Kind::Decay {
                            let e = IdentifyError::StillAirGrows {
                                a_start: c.amplitudes[0],
                                a_end: c.amplitudes[c.amplitudes.len() - 1],
                            };
                            return Err(InputError(format!("{}: {e}", path.display())));
                        }
                        for w in &c.warnings {
                            warnings.push(format!("{}: {w}", path.display()));
                        }
                        still_cache.insert(path.clone(), c.clone());
                        c
                    }
                };
                StillAir::Measured(curve)
            }
            (Some(d), Some(_)) => {
                return Err(src.error(Some(d.span()), &key("damping"), "give damping (ξ0) or still_air (a wind-off decay record), not both"))
            }
            (None, None) => {
                return Err(src.error(span, &key("damping"), "missing key; give damping (the still-air damping ratio ξ0) or still_air = \"wind-off.csv\""))
            }
        };
        let path = dir.join(s.file.get_ref());
        let (t, rec) = read_record(&path, "signal record")?;
        let curve = identify::identify(&mut processor, &rec, &setup, &still, &options).map_err(
            |e| match e {
                IdentifyError::StillAirRange { .. } => src.error(
                    s.still_air.as_ref().map(|x| x.span()),
                    &key("still_air"),
                    format!("{}: {e}", path.display()),
                ),
                other => record_error(&t, other),
            },
        )?;
        for w in &curve.warnings {
            warnings.push(format!("{}: {w}", path.display()));
        }
        records.push(RecordInfo {
            file: s.file.get_ref().clone(),
            ur,
            kind: curve.methods[0],
            steady_amplitude: curve.steady_amplitudes.first().copied(),
            amplitude_range: [
                curve.amplitudes[0],
                curve.amplitudes[curve.amplitudes.len() - 1],
            ],
        });
        match per_ur.iter_mut().find(|g| same_ur(g.0, ur)) {
            Some(g) => {
                g.1.push((curve, s.file.get_ref().clone()));
                g.2 = g.2.min(options.bootstrap);
            }
            None => per_ur.push((
                ur,
                vec![(curve, s.file.get_ref().clone())],
                options.bootstrap,
                options.seed,
            )),
        }
    }
    per_ur.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut curves = Vec::new();
    for (ur, group, nboot, seed) in per_ur {
        let files: Vec<String> = group.iter().map(|g| g.1.clone()).collect();
        let merged = merge(&group.into_iter().map(|g| g.0).collect::<Vec<_>>());
        let points: Vec<(f64, f64)> = steady
            .map(|s| {
                s.rows
                    .iter()
                    .filter(|r| same_ur(r.0, ur))
                    .map(|r| (r.2, section.damping_level(r.1)))
                    .collect()
            })
            .unwrap_or_default();
        let with_steady = !points.is_empty();
        let curve = if with_steady {
            let c = combine_with_steady(&merged, &points, nboot, seed);
            for w in c.warnings.iter().skip(merged.warnings.len()) {
                warnings.push(format!("Ur = {ur}: {w}"));
            }
            c
        } else {
            merged
        };
        curves.push(IdentifiedCurve {
            ur,
            curve,
            files,
            with_steady,
        });
    }
    Ok(Identified {
        curves,
        records,
        warnings,
    })
}

/// The text table of the identified curves (part of `vivpeak run`'s output).
pub fn render_identified(
    report: &crate::run::Report,
    rows: &[vivpeak::study::IdentifiedRow],
    out: &mut String,
) {
    use crate::table::{num, Table};
    use std::fmt::Write;
    let _ = writeln!(
        out,
        "H1*(A) identified from records (Sec. 4: H1* = 2m[ξ0(A) − ξ_tot(A)]/(ρD²), ξ_tot = −(dA/dt)/(ω0 A))"
    );
    if let Some(recs) = &report.records {
        let mut t = Table::new(["record", "Ur", "kind", "A from", "A to", "settles at"]);
        for r in recs {
            t.row(vec![
                r.file.clone(),
                num(Some(r.ur), 4),
                r.kind.to_string(),
                num(Some(r.amplitude_range[0]), 4),
                num(Some(r.amplitude_range[1]), 4),
                num(r.steady_amplitude, 4),
            ]);
        }
        t.render(out);
    }
    let mut t = Table::new(["Ur", "A", "H1*", "90 % low", "90 % high", "source"]);
    for r in rows {
        t.row(vec![
            num(Some(r.ur), 4),
            num(Some(r.amplitude), 4),
            num(Some(r.h1), 5),
            num(r.h1_low, 5),
            num(r.h1_high, 5),
            r.source.clone(),
        ]);
    }
    t.render(out);
    out.push('\n');
}
