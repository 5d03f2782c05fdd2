//! H1*(A) of one reduced speed from a decay- or grow-to-resonance record (paper Sec. 4), as
//! the command line identifies one `[[aero.signal]]` entry: `vivpeak.identify`.

use crate::convert::{self, value_error, Floats};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vivpeak::identify::{IdentifyError, Kind, Options, Record, Setup};
use vivpeak::section::Section;
use vivpeak::study::{identify_records, RecordRef, SignalRecord, StillAirSource};
use vivpeak_cli::case::signal::MAX_BOOTSTRAP;

/// A record error in the words of the command line, the record's file replaced by the
/// arguments that hold it (`prefix` is "" for `t, y` and "still_air: " for the wind-off
/// record).
fn record_error(prefix: &str, e: IdentifyError) -> String {
    match e {
        IdentifyError::TimeNotIncreasing {
            sample,
            t,
            previous,
        } => format!(
            "{prefix}t[{sample}]: time {t} does not increase (previous {previous}); times must be strictly increasing"
        ),
        IdentifyError::UnevenSampling {
            sample,
            dt,
            expected,
        } => format!(
            "{prefix}t[{sample}]: time step {dt} s differs from the record's mean step {expected} s by more than 5 %: resample the record uniformly"
        ),
        IdentifyError::NotFinite { sample, what } => {
            format!("{prefix}{what}[{sample}]: not a finite number")
        }
        e @ (IdentifyError::LargerThanDepth { sample, .. }
        | IdentifyError::Clipped { sample, .. }) => format!("{prefix}y[{sample}]: {e}"),
        other => format!("{prefix}t, y: {other}"),
    }
}

/// A record of the arguments `t`, `y` (`prefix` names them in messages).
fn record(t: &Bound<'_, PyAny>, y: &Bound<'_, PyAny>, prefix: &str) -> PyResult<Record> {
    let t = Floats::vector(t, &format!("{prefix}t"))?.finite(&format!("{prefix}t"))?;
    let y = Floats::vector(y, &format!("{prefix}y"))?.finite(&format!("{prefix}y"))?;
    Record::new(t.values(), y.values()).map_err(|e| value_error(record_error(prefix, e)))
}

/// A whole-number argument in `range`, with the command line's message.
fn whole(name: &str, v: i64, range: std::ops::RangeInclusive<i64>) -> PyResult<i64> {
    if range.contains(&v) {
        Ok(v)
    } else {
        Err(value_error(format!(
            "{name}: must be a whole number from {} to {}, got {v}",
            range.start(),
            range.end()
        )))
    }
}

/// identify(t, y, mass, omega, damping, depth, density=1.225, kind=None, bootstrap=200, *,
/// bandwidth=0.1, points=25, seed=1, still_air=None) -> dict
///
/// Identifies H1*(A) from one free-vibration record at one reduced speed (paper Sec. 4) as
/// the command line identifies an `[[aero.signal]]` entry: y(t) (s, m; uniform sampling) is
/// detrended, band-passed around f0 (zero-phase Gaussian, σf/f0 = `bandwidth`) and turned
/// into its analytic signal; the amplitude A(t) = |y|/D is smoothed (penalised spline of
/// ln A) and gives ξ_tot(A) = −(dA/dt)/(ω0 A) and H1*(A) = 2m[ξ0 − ξ_tot(A)]/(ρD²).
///
/// `mass` kg/m, `omega` the still-air ω0 (rad/s), `damping` the still-air ξ0 (or None with
/// `still_air=(t, y)`, a wind-off decay record giving ξ0(A)), `depth` D (m), `density`
/// kg/m³; `kind` "decay" or "grow" (detected when None); `bootstrap` replicates for the 90 %
/// bands (0: none), `points` amplitudes reported, `seed` of the bootstrap.
///
/// Returns a dict: amplitude (A = y/D), h1 (H1* there), h1_low and h1_high (the 90 % band,
/// masked arrays masked where a band cannot be formed; None without bootstrap), kind,
/// source, steady_amplitude (where the record settled, or None), amplitude_range and
/// warnings (also issued as `vivpeak.VivpeakWarning`).
#[pyfunction]
#[pyo3(signature = (
    t, y, mass, omega, damping, depth, density=1.225, kind=None, bootstrap=200, *,
    bandwidth=0.1, points=25, seed=1, still_air=None
))]
#[allow(clippy::too_many_arguments)]
pub fn identify(
    py: Python<'_>,
    t: &Bound<'_, PyAny>,
    y: &Bound<'_, PyAny>,
    mass: f64,
    omega: f64,
    damping: Option<f64>,
    depth: f64,
    density: f64,
    kind: Option<&str>,
    bootstrap: i64,
    bandwidth: f64,
    points: i64,
    seed: i64,
    still_air: Option<(Bound<'_, PyAny>, Bound<'_, PyAny>)>,
) -> PyResult<Py<PyAny>> {
    let mass = convert::positive("mass", mass)?;
    let omega = convert::positive("omega", omega)?;
    let depth = convert::positive("depth", depth)?;
    let density = convert::positive("density", density)?;
    let kind = match kind {
        None => None,
        Some("decay") => Some(Kind::Decay),
        Some("grow") => Some(Kind::Grow),
        Some(other) => {
            return Err(value_error(format!(
                "kind: must be \"decay\" or \"grow\", got \"{}\"",
                other.escape_debug()
            )))
        }
    };
    if !(bandwidth.is_finite() && (0.005..=0.3).contains(&bandwidth)) {
        return Err(value_error(format!(
            "bandwidth: must be between 0.005 and 0.3 (σf/f0 of the band-pass), got {bandwidth}"
        )));
    }
    let options = Options {
        band: bandwidth,
        points: whole("points", points, 3..=1000)? as usize,
        bootstrap: whole("bootstrap", bootstrap, 0..=MAX_BOOTSTRAP)? as usize,
        seed: whole("seed", seed, 0..=i64::MAX)? as u64,
        kind,
    };
    let (still, still_records) = match (damping, &still_air) {
        (Some(x), None) => {
            if x != 0.0 {
                vivpeak::section::check_damping_ratio(x)
                    .map_err(|why| value_error(format!("damping: {why}")))?;
            }
            (StillAirSource::Constant(x), Vec::new())
        }
        (None, Some((st, sy))) => (
            StillAirSource::Record(0),
            vec![record(st, sy, "still_air: ")?],
        ),
        (Some(_), Some(_)) => {
            return Err(value_error(
                "damping: give damping (ξ0) or still_air (a wind-off decay record), not both",
            ))
        }
        (None, None) => return Err(value_error(
            "damping: missing; give damping (the still-air damping ratio ξ0) or still_air=(t, y)",
        )),
    };
    let rec = record(t, y, "")?;
    let setup = Setup {
        mass,
        omega,
        density,
        depth,
    };
    let signal = SignalRecord {
        name: "t, y".into(),
        source: "t, y".into(),
        record: rec,
        // One record: its reduced speed enters no number, only the grouping of records.
        ur: 1.0,
        setup,
        still_air: still,
        options,
    };
    // The section's width enters only steady amplitudes, which there are none of here.
    let section = Section::new(depth, depth).map_err(|e| convert::library_error("depth", e))?;
    let names = vec!["still_air".to_string()];
    let identified = py
        .detach(|| identify_records(&[signal], &still_records, &names, None, &section))
        .map_err(|e| {
            value_error(match (e.record, e.error) {
                (RecordRef::StillAir(_), e @ IdentifyError::StillAirGrows { .. }) => {
                    format!("still_air: {e}")
                }
                (RecordRef::StillAir(_), e) => record_error("still_air: ", e),
                (RecordRef::Signal(_), e @ IdentifyError::StillAirRange { .. }) => {
                    format!("still_air: t, y: {e}")
                }
                (RecordRef::Signal(_), e) => record_error("", e),
            })
        })?;
    let curve = &identified.curves[0];
    let info = &identified.records[0];
    let c = &curve.curve;
    let d = PyDict::new(py);
    d.set_item("amplitude", convert::array(py, c.amplitudes.clone()))?;
    d.set_item("h1", convert::array(py, c.h1.clone()))?;
    match c.band() {
        Some((lo, hi)) => {
            let finite = |v: &[f64]| -> Vec<Option<f64>> {
                v.iter().map(|x| x.is_finite().then_some(*x)).collect()
            };
            d.set_item("h1_low", convert::masked(py, &finite(&lo))?)?;
            d.set_item("h1_high", convert::masked(py, &finite(&hi))?)?;
        }
        None => {
            d.set_item("h1_low", py.None())?;
            d.set_item("h1_high", py.None())?;
        }
    }
    d.set_item("kind", info.kind)?;
    d.set_item("source", c.source())?;
    d.set_item("steady_amplitude", info.steady_amplitude)?;
    d.set_item(
        "amplitude_range",
        (info.amplitude_range[0], info.amplitude_range[1]),
    )?;
    d.set_item("warnings", identified.warnings.clone())?;
    convert::warn_all(py, &identified.warnings)?;
    Ok(d.into_any().unbind())
}
