//! `[[aero.signal]]`: free-vibration records (decay- or grow-to-resonance) from which H1*(A)
//! is identified at one Ur (paper Sec. 4), read and validated into the library's
//! [`SignalRecord`]s. The identification itself ([`vivpeak::study::identify_records`]) runs
//! when the models are built, not while the case is read; [`Signals::identify`] names the
//! record and line of anything it refuses.
//!
//! Keys of one entry (SI units; paths relative to the case file):
//! `file` (CSV with columns t,y in s and m; a `v` column, as `simulate --out` writes, is
//! ignored), `ur` or `u` (m/s), `mass` (kg/m), `omega`
//! (rad/s) or `frequency` (Hz), `damping` (ξ0) or `still_air` (a wind-off decay CSV),
//! optional `kind` ("decay" | "grow"; detected when absent), `bandwidth` (σf/f0 of the
//! Gaussian band-pass, default 0.1), `points` (amplitudes reported, default 25), `bootstrap`
//! (replicates for the 90 % bands, default 200, 0 for none) and `seed` (default 1).

use crate::data::{read_table, Table};
use crate::diag::positive;
use crate::diag::{InputError, Source};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use toml::Spanned;
use vivpeak::identify::{IdentifyError, Kind, Options, Record, Setup};
use vivpeak::section::{Air, Section};
use vivpeak::study::{
    identify_records, Identified, RecordRef, SignalRecord, SteadyData, StillAirSource,
};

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

/// Largest bootstrap count accepted: each replicate re-identifies the record (a 10^6-sample
/// record: 2 ms a replicate, so 5 000 take about 10 s); bands settle within a few hundred.
pub const MAX_BOOTSTRAP: i64 = 5_000;

/// `v` if given (a whole number in `range`), else `default`.
fn count(
    src: &Source,
    v: &Option<Spanned<i64>>,
    key: &str,
    default: i64,
    range: std::ops::RangeInclusive<i64>,
) -> Result<i64, InputError> {
    v.as_ref()
        .map_or(Ok(default), |s| crate::diag::whole(src, s, key, range))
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
        e @ (IdentifyError::LargerThanDepth { sample, .. }
        | IdentifyError::Clipped { sample, .. }) => t.error_at(sample, "y", e.to_string()),
        other => InputError(format!("{}: {other}", t.path.display())),
    }
}

fn read_record(path: &Path, what: &str, depth: f64) -> Result<(Table, Record), InputError> {
    // `v` (m/s) is read and not used: a record written by `vivpeak simulate --out` has it.
    let t = read_table(path, what, &["t", "y"], &["v"])?;
    let r = Record::new(t.column("t"), t.column("y"))
        .and_then(|r| r.check_depth(depth).map(|_| r))
        .map_err(|e| record_error(&t, e))?;
    Ok((t, r))
}

/// The `[[aero.signal]]` records of a case, read and validated, with what it takes to name
/// a record's file, line and key in a message.
#[derive(Debug, Clone)]
pub struct Signals {
    /// The records, for the library.
    pub records: Vec<SignalRecord>,
    /// The wind-off records they refer to (each file read once).
    pub still_air: Vec<Record>,
    /// The tables of `records`, for the line of a sample.
    tables: Vec<Table>,
    /// The tables of `still_air`.
    still_tables: Vec<Table>,
    /// Where each entry's `still_air` key is, as a message prefix (`case: line N: key`).
    still_air_at: Vec<String>,
}

impl Signals {
    /// Identifies the records and combines them with `steady` ([`identify_records`]),
    /// an error naming the record's file (and line of a sample) or the case's key.
    pub fn identify(
        &self,
        steady: Option<&SteadyData>,
        section: &Section,
    ) -> Result<Identified, InputError> {
        let names: Vec<String> = self
            .still_tables
            .iter()
            .map(|t| t.path.display().to_string())
            .collect();
        identify_records(&self.records, &self.still_air, &names, steady, section).map_err(|e| {
            match e.record {
                RecordRef::StillAir(k) => {
                    let t = &self.still_tables[k];
                    match e.error {
                        e @ IdentifyError::StillAirGrows { .. } => {
                            InputError(format!("{}: {e}", t.path.display()))
                        }
                        other => record_error(t, other),
                    }
                }
                RecordRef::Signal(i) => {
                    let t = &self.tables[i];
                    match e.error {
                        e @ IdentifyError::StillAirRange { .. } => InputError(format!(
                            "{}: {}: {e}",
                            self.still_air_at[i],
                            t.path.display()
                        )),
                        other => record_error(t, other),
                    }
                }
            }
        })
    }
}

/// Reads and validates every `[[aero.signal]]` entry and the records they name (no
/// identification: see [`Signals::identify`]).
pub fn load_signals(
    src: &Source,
    dir: &Path,
    section: &Section,
    air: &Air,
    raw: &[Spanned<RawSignal>],
) -> Result<Signals, InputError> {
    let mut out = Signals {
        records: Vec::new(),
        still_air: Vec::new(),
        tables: Vec::new(),
        still_tables: Vec::new(),
        still_air_at: Vec::new(),
    };
    let mut still_paths: Vec<PathBuf> = Vec::new();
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
                // 0 is a record made without structural damping; a percentage typed as a
                // ratio (0.5 for 0.5 %) is refused.
                if x != 0.0 {
                    vivpeak::section::check_damping_ratio(x)
                        .map_err(|why| src.error(Some(d.span()), &key("damping"), why))?;
                }
                StillAirSource::Constant(x)
            }
            (None, Some(f)) => {
                let path = dir.join(f.get_ref());
                let k = match still_paths.iter().position(|p| *p == path) {
                    Some(k) => k,
                    None => {
                        let (t, rec) = read_record(&path, "still-air record", section.depth)?;
                        still_paths.push(path);
                        out.still_air.push(rec);
                        out.still_tables.push(t);
                        out.still_air.len() - 1
                    }
                };
                StillAirSource::Record(k)
            }
            (Some(d), Some(_)) => {
                return Err(src.error(Some(d.span()), &key("damping"), "give damping (ξ0) or still_air (a wind-off decay record), not both"))
            }
            (None, None) => {
                return Err(src.error(span, &key("damping"), "missing key; give damping (the still-air damping ratio ξ0) or still_air = \"wind-off.csv\""))
            }
        };
        let path = dir.join(s.file.get_ref());
        let (t, record) = read_record(&path, "signal record", section.depth)?;
        out.still_air_at
            .push(src.locate(s.still_air.as_ref().map(|x| x.span()), &key("still_air")));
        out.tables.push(t);
        out.records.push(SignalRecord {
            name: s.file.get_ref().clone(),
            source: path.display().to_string(),
            record,
            ur,
            setup,
            still_air: still,
            options,
        });
    }
    Ok(out)
}
