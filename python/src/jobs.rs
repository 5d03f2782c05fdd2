//! The command line's jobs from Python: `run(case)` is `vivpeak run CASE --json` and
//! `simulate(case)` is `vivpeak simulate CASE --json`, the same objects by construction
//! (the command line's own code writes the JSON, which `json.loads` reads); `simulate(model,
//! …)` is a sectional `[simulate]` table given as arguments.

use crate::convert::{self, cli_error, from_json, value_error};
use crate::models::{PyEnvelope, PyVanDerPol};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use vivpeak::aero::EnvelopeModel;
use vivpeak::section::Structure;
use vivpeak::simulate::study::{self, Model};
use vivpeak_cli::case::Case;

/// run(case_path) -> dict
///
/// Runs a case file as `vivpeak run CASE --json` does and returns the same object (the
/// command line writes the JSON, `json.loads` reads it): `envelope`, `vdp`, `points`,
/// `sectional`, `comparison`, `modes`, `identified`, … and `warnings` (see the README's
/// "JSON output"). `case` echoes the path as given. Errors are `ValueError`s with the
/// command line's message (file, line, key); the work runs without the GIL, on every core.
#[pyfunction]
pub fn run(py: Python<'_>, case_path: PathBuf) -> PyResult<Py<PyAny>> {
    let json = py
        .detach(move || -> Result<Vec<u8>, String> {
            let case = Case::load(&case_path).map_err(|e| e.0)?;
            let models = vivpeak_cli::run::models(&case).map_err(|e| e.0)?;
            let report = vivpeak_cli::run::run_with(&case, &models).map_err(|e| e.0)?;
            let mut out = Vec::with_capacity(1 << 16);
            vivpeak_cli::output::json::write(&mut out, &report).map_err(|e| e.to_string())?;
            Ok(out)
        })
        .map_err(cli_error)?;
    from_json(py, &json)
}

/// The path written into the case text that `simulate(model, …)` validates, and stripped
/// from its messages again.
const ARGUMENTS: &str = "<simulate arguments>";

/// A message of the command line about the case text of [`ARGUMENTS`] in terms of the
/// arguments: "<…>: line 9: [simulate] dt: 0.5 s is too coarse" → "dt: 0.5 s is too coarse".
fn argument_message(message: &str) -> String {
    let rest = message
        .strip_prefix(ARGUMENTS)
        .and_then(|r| r.strip_prefix(": "))
        .unwrap_or(message);
    let rest = match rest.strip_prefix("line ") {
        Some(r) => r.split_once(": ").map_or(rest, |(_, t)| t),
        None => rest,
    };
    let rest = match rest.strip_prefix('[').and_then(|r| r.split_once(']')) {
        Some((_, after)) => after
            .strip_prefix(": ")
            .or_else(|| after.strip_prefix(' '))
            .unwrap_or(after),
        None => rest,
    };
    rest.replace("missing key `", "missing argument `")
}

/// A number as TOML writes it (NaN and infinities too, for the command line to refuse).
fn toml_number(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{x:?}")
    }
}

/// The optional `[simulate]` keys given as arguments.
#[derive(Default)]
struct Optional {
    numbers: Vec<(&'static str, f64)>,
    seed: Option<i64>,
    outside: Option<String>,
    check: bool,
}

/// simulate(model, *, scruton, mass, omega | frequency, width, depth, initial_amplitude,
/// duration, density=1.225, strouhal=None, dt=None, output_interval=None, outside=None,
/// check=False, noise=None, lift=None, lift_phase=None, wind_speed=None, ur=None, h4=None,
/// buffeting=None, buffeting_time=None, seed=None, record=False) -> dict
/// simulate(case_path) -> dict
///
/// Integrates a section model in time (RK4; checked against Dormand–Prince 5(4) with
/// `check=True`) and sets the record's steady amplitude (mean A = y/D over its last 10 %)
/// beside harmonic balance's (Eq. 11), as `vivpeak simulate` does.
///
/// With a case file: the same object as `vivpeak simulate CASE --json`. With a model (an
/// Eq. 12 Envelope or a VanDerPol, whose true cubic force is integrated): the arguments are
/// the keys of a sectional `[simulate]` table (README, "Time-domain simulation") and are
/// checked with the command line's messages; Sc = 4π m ξ0/(ρ B D), `mass` kg/m, `omega`
/// rad/s or `frequency` Hz, B = `width` and D = `depth` in m, `initial_amplitude` A at
/// t = 0, `duration` and `dt` in s. Returns the command line's `simulation` object as a
/// flat dict (steady_amplitude, algebraic_amplitude, relative_difference, settled,
/// time_constant, steps, …) with its `warnings`; with `record=True` also the record as
/// arrays t (s), y (m), v (m/s), one sample every `output_interval` (default dt).
#[pyfunction]
#[pyo3(signature = (
    model, *, scruton=None, mass=None, omega=None, frequency=None, width=None, depth=None,
    initial_amplitude=None, duration=None, density=1.225, strouhal=None, dt=None,
    output_interval=None, outside=None, check=false, noise=None, lift=None, lift_phase=None,
    wind_speed=None, ur=None, h4=None, buffeting=None, buffeting_time=None, seed=None,
    record=false
))]
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    py: Python<'_>,
    model: &Bound<'_, PyAny>,
    scruton: Option<f64>,
    mass: Option<f64>,
    omega: Option<f64>,
    frequency: Option<f64>,
    width: Option<f64>,
    depth: Option<f64>,
    initial_amplitude: Option<f64>,
    duration: Option<f64>,
    density: f64,
    strouhal: Option<f64>,
    dt: Option<f64>,
    output_interval: Option<f64>,
    outside: Option<String>,
    check: bool,
    noise: Option<f64>,
    lift: Option<f64>,
    lift_phase: Option<f64>,
    wind_speed: Option<f64>,
    ur: Option<f64>,
    h4: Option<f64>,
    buffeting: Option<f64>,
    buffeting_time: Option<f64>,
    seed: Option<i64>,
    record: bool,
) -> PyResult<Py<PyAny>> {
    let env = model.cast::<PyEnvelope>().ok();
    let vdp = model.cast::<PyVanDerPol>().ok();
    if env.is_none() && vdp.is_none() {
        let Ok(path) = model.extract::<PathBuf>() else {
            return Err(PyTypeError::new_err(format!(
                "simulate(): model must be a vivpeak.Envelope or VanDerPol, or the path of a case file, got {}",
                model.get_type().name()?
            )));
        };
        let given = [
            scruton,
            mass,
            omega,
            frequency,
            width,
            depth,
            initial_amplitude,
            duration,
            strouhal,
            dt,
            output_interval,
            noise,
            lift,
            lift_phase,
            wind_speed,
            ur,
            h4,
            buffeting,
            buffeting_time,
        ]
        .iter()
        .any(Option::is_some)
            || seed.is_some()
            || outside.is_some()
            || check
            || record
            || density != 1.225;
        if given {
            return Err(PyTypeError::new_err(
                "simulate(case_path): the case file gives the [simulate] table; pass no other arguments (or pass a model instead of the path)",
            ));
        }
        return simulate_case(py, path);
    }
    let need = |v: Option<f64>, name: &str, what: &str| {
        v.ok_or_else(|| {
            PyTypeError::new_err(format!(
                "simulate(): missing keyword argument `{name}` ({what})"
            ))
        })
    };
    let scruton = need(scruton, "scruton", "Sc = 4π m ξ0/(ρ B D)")?;
    let mass = need(mass, "mass", "kg/m")?;
    let width = need(width, "width", "B, m")?;
    let depth = need(depth, "depth", "D, m")?;
    let initial_amplitude = need(initial_amplitude, "initial_amplitude", "A = y/D at t = 0")?;
    let duration = need(duration, "duration", "s")?;
    if omega.is_none() && frequency.is_none() {
        return Err(PyTypeError::new_err(
            "simulate(): missing keyword argument `omega` (rad/s) or `frequency` (Hz)",
        ));
    }
    let lib_model = match (&env, &vdp) {
        (Some(e), _) => match &e.get().model {
            EnvelopeModel::Eq12(e) => Model::Envelope(e.clone()),
            EnvelopeModel::Boundary(_) => {
                return Err(value_error(
                    "model: an envelope with fit=\"none\" (the data's boundary) cannot be simulated from Python yet: fit Eq. 12, or give the data in a case file and call simulate(case_path)",
                ))
            }
        },
        (None, Some(v)) => Model::VanDerPol(v.get().model),
        (None, None) => unreachable!("checked above"),
    };
    let mut text = String::new();
    let _ = writeln!(text, "[air]\ndensity = {}", toml_number(density));
    let _ = writeln!(
        text,
        "[section]\nwidth = {}\ndepth = {}",
        toml_number(width),
        toml_number(depth)
    );
    if let Some(st) = strouhal {
        let _ = writeln!(text, "strouhal = {}", toml_number(st));
    }
    match &lib_model {
        Model::Envelope(e) => {
            let terms: Vec<String> = e
                .terms()
                .iter()
                .map(|t| format!("{{ p = {}, c = {} }}", toml_number(t.p), toml_number(t.c)))
                .collect();
            let _ = writeln!(
                text,
                "[aero.envelope]\np0 = {}\nterms = [{}]",
                toml_number(e.p0()),
                terms.join(", ")
            );
            if let Some((lo, hi)) = vivpeak::aero::AeroDamping::data_range(e) {
                let _ = writeln!(
                    text,
                    "amplitude_range = [{}, {}]",
                    toml_number(lo),
                    toml_number(hi)
                );
            }
        }
        Model::VanDerPol(v) => {
            let _ = writeln!(
                text,
                "[aero.vdp]\nh0 = {}\nepsilon = {}",
                toml_number(v.h0),
                toml_number(v.epsilon)
            );
        }
        _ => unreachable!("only these two are built above"),
    }
    let mut keys = Optional {
        seed,
        outside,
        check,
        ..Optional::default()
    };
    for (k, v) in [
        ("scruton", Some(scruton)),
        ("mass", Some(mass)),
        ("omega", omega),
        ("frequency", frequency),
        ("initial_amplitude", Some(initial_amplitude)),
        ("duration", Some(duration)),
        ("dt", dt),
        ("output_interval", output_interval),
        ("noise", noise),
        ("lift", lift),
        ("lift_phase", lift_phase),
        ("wind_speed", wind_speed),
        ("ur", ur),
        ("h4", h4),
        ("buffeting", buffeting),
        ("buffeting_time", buffeting_time),
    ] {
        if let Some(v) = v {
            keys.numbers.push((k, v));
        }
    }
    let _ = writeln!(text, "[simulate]");
    for (k, v) in &keys.numbers {
        let _ = writeln!(text, "{k} = {}", toml_number(*v));
    }
    if let Some(s) = keys.seed {
        let _ = writeln!(text, "seed = {s}");
    }
    if let Some(o) = &keys.outside {
        let quoted = serde_json::to_string(o).map_err(|e| value_error(e.to_string()))?;
        let _ = writeln!(text, "outside = {quoted}");
    }
    let _ = writeln!(text, "check = {}", keys.check);
    let done = py.detach(move || run_arguments(&text, lib_model, record));
    let (json, series) = done.map_err(|m| cli_error(argument_message(&m)))?;
    let report = from_json(py, &json)?;
    let report = report.bind(py).cast::<PyDict>()?.clone();
    let out = report
        .get_item("simulation")?
        .ok_or_else(|| value_error("internal error: no simulation in the report"))?
        .cast_into::<PyDict>()?;
    let warnings = report
        .get_item("warnings")?
        .unwrap_or_else(|| py.None().into_bound(py));
    out.set_item("warnings", &warnings)?;
    if let Ok(list) = warnings.extract::<Vec<String>>() {
        convert::warn_all(py, &list)?;
    }
    if let Some((t, y, v)) = series {
        out.set_item("t", convert::array(py, t))?;
        out.set_item("y", convert::array(py, y))?;
        out.set_item("v", convert::array(py, v))?;
    }
    Ok(out.into_any().unbind())
}

/// The record of a simulation: t (s), y (m), v (m/s).
type Series = (Vec<f64>, Vec<f64>, Vec<f64>);

/// Validates the case `text` (the arguments as a `[simulate]` table) with the command line,
/// runs its job (the JSON of `vivpeak simulate`), and with `record` integrates the same
/// problem again keeping the record (without the Dormand–Prince check): the command line
/// writes a record only to a file.
fn run_arguments(
    text: &str,
    model: Model,
    record: bool,
) -> Result<(Vec<u8>, Option<Series>), String> {
    let mut case = Case::parse(Path::new(ARGUMENTS), text).map_err(|e| e.0)?;
    if let Model::Envelope(e) = &model {
        // The envelope itself rather than its numbers read back from the text (the same
        // numbers: Rust writes every f64 so that it reads back exactly).
        case.aero.data.envelope = Some(e.clone());
    }
    let report = vivpeak_cli::simulate::run(&case, None).map_err(|e| e.0)?;
    let json = serde_json::to_vec(&report).map_err(|e| e.to_string())?;
    if !record {
        return Ok((json, None));
    }
    let spec = case
        .simulate
        .as_ref()
        .ok_or("internal error: the arguments gave no [simulate] table")?;
    let rows = spec.duration / spec.output_interval;
    if rows > vivpeak_cli::simulate::MAX_ROWS {
        return Err(format!(
            "output_interval: the record would have {rows:.3e} rows, more than {:.0e}: set a longer output_interval (s)",
            vivpeak_cli::simulate::MAX_ROWS
        ));
    }
    let structure =
        Structure::new(spec.mass, spec.omega, spec.damping).map_err(|e| e.to_string())?;
    let mut problem = spec.problem(model, structure, &case.air, &case.section);
    problem.check = false;
    let every = ((spec.output_interval / spec.dt).round() as u64).max(1);
    let n = rows.ceil() as usize + 2;
    let (mut t, mut y, mut v) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    study::run_observed(&problem, every, |ti, yi, vi| {
        t.push(ti);
        y.push(yi);
        v.push(vi);
    })
    .map_err(|e| format!("model: {e}"))?;
    Ok((json, Some((t, y, v))))
}

/// `vivpeak simulate CASE --json` as a dict.
fn simulate_case(py: Python<'_>, path: PathBuf) -> PyResult<Py<PyAny>> {
    let json = py
        .detach(move || -> Result<Vec<u8>, String> {
            let case = Case::load(&path).map_err(|e| e.0)?;
            let report = vivpeak_cli::simulate::run(&case, None).map_err(|e| e.0)?;
            serde_json::to_vec(&report).map_err(|e| e.to_string())
        })
        .map_err(cli_error)?;
    from_json(py, &json)
}
