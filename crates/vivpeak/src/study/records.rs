//! H1*(A) of a section from its free-vibration records (Sec. 4): each record identified,
//! the records of one reduced speed merged, and combined with the steady amplitudes measured
//! at that speed when there are some.

use super::models::{same_ur, Identified, IdentifiedCurve, RecordInfo, SteadyData};
use crate::identify::signal::SignalProcessor;
use crate::identify::{
    self, combine_with_steady, damping_curve, merge, DampingCurve, H1Curve, IdentifyError, Kind,
    Options, Record, Setup, StillAir,
};
use crate::section::Section;

/// The records of one Ur: (Ur, curves with their names, bootstrap count, seed).
type UrGroup = (f64, Vec<(H1Curve, String)>, usize, u64);

/// The still-air damping of a record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StillAirSource {
    /// The same ξ0 at every amplitude.
    Constant(f64),
    /// ξ0(A) from the wind-off decay record of this index in the `still_air` list of
    /// [`identify_records`].
    Record(usize),
}

/// One decay- or grow-to-resonance record at one reduced speed, with its test's setup.
#[derive(Debug, Clone)]
pub struct SignalRecord {
    /// The record's name in reports (its file as given).
    pub name: String,
    /// Where it came from, to prefix its warnings (its path).
    pub source: String,
    /// The samples.
    pub record: Record,
    /// Reduced speed U/(f0 D) of the test.
    pub ur: f64,
    /// Mass, frequency and air of the section model.
    pub setup: Setup,
    /// Its still-air damping.
    pub still_air: StillAirSource,
    /// Band-pass, points, bootstrap and the kind of record.
    pub options: Options,
}

/// Which record an [`RecordError`] is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RecordRef {
    /// The record of this index in the signal list.
    Signal(usize),
    /// The wind-off record of this index in the still-air list.
    StillAir(usize),
}

/// A record that could not be identified, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordError {
    /// The record.
    pub record: RecordRef,
    /// Why.
    pub error: IdentifyError,
}

/// Identifies every record of `signals` (their still-air damping from `still_air` where they
/// say so), merges the records of each reduced speed, and combines each with the steady
/// amplitudes of `steady` at that speed (Sec. 4). Warnings name their record (`name:`) or
/// reduced speed.
///
/// A wind-off record is identified once, with the setup and options of the first record that
/// uses it, and must decay.
pub fn identify_records(
    signals: &[SignalRecord],
    still_air: &[Record],
    still_air_names: &[String],
    steady: Option<&SteadyData>,
    section: &Section,
) -> Result<Identified, RecordError> {
    let mut processor = SignalProcessor::new();
    let mut still: Vec<Option<DampingCurve>> = vec![None; still_air.len()];
    let mut per_ur: Vec<UrGroup> = Vec::new();
    let mut records = Vec::new();
    let mut warnings = Vec::new();
    for (i, s) in signals.iter().enumerate() {
        let fail = |record, error| RecordError { record, error };
        let still_air_model = match s.still_air {
            StillAirSource::Constant(x) => StillAir::Constant(x),
            StillAirSource::Record(k) => {
                let rec = still_air.get(k).ok_or_else(|| {
                    fail(
                        RecordRef::Signal(i),
                        IdentifyError::Parameter {
                            name: "still-air record index",
                            value: k as f64,
                            requirement: "must name one of the still-air records given",
                        },
                    )
                })?;
                if still[k].is_none() {
                    let o = Options {
                        kind: None,
                        ..s.options
                    };
                    let c = damping_curve(&mut processor, rec, &s.setup, &o)
                        .map_err(|e| fail(RecordRef::StillAir(k), e))?;
                    if c.kind != Kind::Decay {
                        let e = IdentifyError::StillAirGrows {
                            a_start: c.amplitudes[0],
                            a_end: c.amplitudes[c.amplitudes.len() - 1],
                        };
                        return Err(fail(RecordRef::StillAir(k), e));
                    }
                    let name = still_air_names.get(k).map_or("still-air record", |n| n);
                    warnings.extend(c.warnings.iter().map(|w| format!("{name}: {w}")));
                    still[k] = Some(c);
                }
                StillAir::Measured(still[k].clone().expect("identified above"))
            }
        };
        let curve = identify::identify(
            &mut processor,
            &s.record,
            &s.setup,
            &still_air_model,
            &s.options,
        )
        .map_err(|e| fail(RecordRef::Signal(i), e))?;
        warnings.extend(curve.warnings.iter().map(|w| format!("{}: {w}", s.source)));
        records.push(RecordInfo {
            file: s.name.clone(),
            ur: s.ur,
            kind: curve.methods[0],
            steady_amplitude: curve.steady_amplitudes.first().copied(),
            amplitude_range: [
                curve.amplitudes[0],
                curve.amplitudes[curve.amplitudes.len() - 1],
            ],
        });
        match per_ur.iter_mut().find(|g| same_ur(g.0, s.ur)) {
            Some(g) => {
                g.1.push((curve, s.name.clone()));
                g.2 = g.2.min(s.options.bootstrap);
            }
            None => per_ur.push((
                s.ur,
                vec![(curve, s.name.clone())],
                s.options.bootstrap,
                s.options.seed,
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
