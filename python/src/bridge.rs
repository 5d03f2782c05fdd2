//! A flexible deck, one vertical mode at a time (paper Sec. 5.3, Eq. 10b): the peak through
//! the mode shape with the designer's numbers (`mode_peak`, the command line's `modes`
//! rows), and the modes of a continuous girder (`girder_modes`).

use crate::convert::{self, library_error, value_error, Floats};
use crate::family::PyFamily;
use crate::models::{PyEnvelope, PyVanDerPol};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PySequence};
use vivpeak::fit::Terms;
use vivpeak::modes::girder::Girder;
use vivpeak::modes::ModeShape;
use vivpeak::study::{BelowData, Bridge, BridgeMode, Limit, ModeRow, Models};

/// The models of the `model` argument: an Envelope, a Family or a VanDerPol, or a list of
/// them (at most one of each kind).
fn models_of(model: &Bound<'_, PyAny>) -> PyResult<Models> {
    let mut models = Models {
        points: Vec::new(),
        family: None,
        envelope: None,
        vdp: None,
        replicates: Vec::new(),
        terms: Terms::Fixed(2),
        identified: None,
    };
    let items: Vec<Bound<'_, PyAny>> =
        if model.cast::<PySequence>().is_ok() && !model.is_instance_of::<pyo3::types::PyString>() {
            model.try_iter()?.collect::<PyResult<_>>()?
        } else {
            vec![model.clone()]
        };
    let twice = |what: &str| value_error(format!("model: gives {what} twice; give one of each"));
    for item in &items {
        if let Ok(e) = item.cast::<PyEnvelope>() {
            let e = e.get();
            if models.envelope.is_some() {
                return Err(twice("an Envelope"));
            }
            models.envelope = Some((e.model.clone(), e.fit.clone()));
        } else if let Ok(f) = item.cast::<PyFamily>() {
            if models.family.is_some() {
                return Err(twice("a Family"));
            }
            models.family = Some(f.get().family.clone());
        } else if let Ok(v) = item.cast::<PyVanDerPol>() {
            if models.vdp.is_some() {
                return Err(twice("a VanDerPol"));
            }
            let v = v.get();
            models.vdp = Some((v.model, v.rms));
        } else {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "model: must be a vivpeak.Envelope, Family or VanDerPol (or a list of them), got {}",
                item.get_type().name()?
            )));
        }
    }
    if models.envelope.is_none() && models.family.is_none() && models.vdp.is_none() {
        return Err(value_error(
            "model: give at least one model (an Envelope, a Family or a VanDerPol)",
        ));
    }
    Ok(models)
}

/// The rows' values of one field, as a float array (amplitudes: `inf` where a present model
/// gives no settled amplitude, i.e. grows without bound or beyond its data).
fn amplitudes(py: Python<'_>, rows: &[ModeRow], f: impl Fn(&ModeRow) -> Option<f64>) -> Py<PyAny> {
    convert::array(
        py,
        rows.iter().map(|r| f(r).unwrap_or(f64::INFINITY)).collect(),
    )
}

fn floats(py: Python<'_>, rows: &[ModeRow], f: impl Fn(&ModeRow) -> f64) -> Py<PyAny> {
    convert::array(py, rows.iter().map(f).collect())
}

fn optional(
    py: Python<'_>,
    rows: &[ModeRow],
    f: impl Fn(&ModeRow) -> Option<f64>,
) -> PyResult<Py<PyAny>> {
    let v: Vec<Option<f64>> = rows.iter().map(f).collect();
    convert::masked(py, &v)
}

/// mode_peak(model, x, phi, omega, mass, damping, width, depth, density=1.225, *,
/// allowable=None, allowable_acceleration=None, below_data="hold", strouhal=None) -> dict
///
/// The peak VIV amplitude of one vertical mode of a flexible deck through its shape
/// (Eq. 10b) at each mechanical damping ratio ξ0 of `damping`, beside the rigid deck at the
/// same Sc, with the designer's numbers: the command line's `modes` rows as a dict of
/// arrays, one value per damping ratio (`pandas.DataFrame(result)` makes the table).
///
/// `model` is an Envelope (envelope model), a Family (DF model) or a VanDerPol, or a list of
/// them; `x`, `phi` the shape (any spacing, order, sign, normalisation, length unit);
/// `omega` in rad/s; `mass` the equivalent mass per unit length M/∫φ² (kg/m); B = `width`,
/// D = `depth` in m; `density` in kg/m³. The allowable amplitude is `allowable` (m), or
/// `allowable_acceleration` (m/s²), or by default JTG/T 3360-01-2018's 0.04/f m (f in Hz).
/// `below_data` says what H1*max does below the envelope data's smallest amplitude near the
/// nodes: "hold" (the default) or "extrapolate" (Eq. 12 as it is).
///
/// Keys always there: damping, scruton, level, omega, frequency_hz, mass, allowable_m,
/// shape_points, lambda_vdp_closed_form. With an Envelope: amax (A at the largest
/// deflection), amax_rigid, lambda, amax_m (m), acceleration (m/s²), passes,
/// damping_required, extrapolated, below_data_share, below_data_excess, and amax_hold /
/// amax_extrapolate when it has a data range. With a Family: amax_df, lambda_df,
/// amax_rigid_df, ur_peak. With a VanDerPol: amax_vdp, lambda_vdp, amax_rigid_vdp. With a
/// Family or `strouhal`: u_peak (m/s), u_lock_in_low, u_lock_in_high (m/s).
///
/// Amplitudes are 0 without VIV and `inf` where the model grows without bound (or beyond
/// its data); quantities that have no value in a row (λ without VIV, ur_peak, u_peak,
/// damping_required when no damping suffices, passes when unbounded) are masked arrays,
/// masked there: no NaN is ever returned.
#[pyfunction]
#[pyo3(signature = (
    model, x, phi, omega, mass, damping, width, depth, density=1.225, *,
    allowable=None, allowable_acceleration=None, below_data="hold", strouhal=None
))]
#[allow(clippy::too_many_arguments)]
pub fn mode_peak(
    py: Python<'_>,
    model: &Bound<'_, PyAny>,
    x: &Bound<'_, PyAny>,
    phi: &Bound<'_, PyAny>,
    omega: f64,
    mass: f64,
    damping: &Bound<'_, PyAny>,
    width: f64,
    depth: f64,
    density: f64,
    allowable: Option<f64>,
    allowable_acceleration: Option<f64>,
    below_data: &str,
    strouhal: Option<f64>,
) -> PyResult<Py<PyAny>> {
    let models = models_of(model)?;
    let mut section = convert::section(width, depth)?;
    if let Some(st) = strouhal {
        section = section
            .with_strouhal(convert::positive("strouhal", st)?)
            .map_err(|e| library_error("strouhal", e))?;
    }
    let air = convert::air(density)?;
    let omega = convert::positive("omega", omega)?;
    let mass = convert::positive("mass", mass)?;
    let xs = Floats::vector(x, "x")?.finite("x")?;
    let ps = Floats::vector(phi, "phi")?.finite("phi")?;
    if xs.len() != ps.len() {
        return Err(value_error(format!(
            "x, phi: {} x values but {} φ values",
            xs.len(),
            ps.len()
        )));
    }
    let damping = Floats::vector(damping, "damping")?;
    if damping.len() == 0 {
        return Err(value_error("damping: the list of damping ratios is empty"));
    }
    // A percentage typed as a ratio (0.5 for 0.5 %) is refused, as the case file's is.
    for (i, &xi) in damping.values().iter().enumerate() {
        vivpeak::section::check_damping_ratio(xi)
            .map_err(|why| value_error(format!("damping[{i}]: {why}")))?;
    }
    let limit = match (allowable, allowable_acceleration) {
        (Some(_), Some(_)) => {
            return Err(value_error(
                "allowable_acceleration: give either allowable (m) or allowable_acceleration (m/s²), not both",
            ))
        }
        (Some(a), None) => Limit::Metres(convert::positive("allowable", a)?),
        (None, Some(b)) => Limit::Acceleration(convert::positive("allowable_acceleration", b)?),
        (None, None) => Limit::Code,
    };
    let below = match below_data {
        "hold" => BelowData::Hold,
        "extrapolate" => BelowData::Extrapolate,
        other => {
            return Err(value_error(format!(
                "below_data: must be \"hold\" or \"extrapolate\", got \"{}\"",
                other.escape_debug()
            )))
        }
    };
    let (has_env, has_family, has_vdp) = (
        models.envelope.is_some(),
        models.family.is_some(),
        models.vdp.is_some(),
    );
    let (xv, pv, dv) = (
        xs.values().to_vec(),
        ps.values().to_vec(),
        damping.values().to_vec(),
    );
    let rows = py
        .detach(move || -> Result<Vec<ModeRow>, PyErrMessage> {
            let shape = ModeShape::new(xv, pv).map_err(|e| PyErrMessage::input("x, phi", e))?;
            let mode = BridgeMode {
                name: "mode".into(),
                omega,
                mass,
                shape,
                source: "x, phi".into(),
            };
            let bridge = Bridge::new(vec![mode], dv, limit)
                .map_err(|e| PyErrMessage::input("", e))?
                .with_below_data(below);
            let study = bridge
                .assess(&models, &air, &section)
                .map_err(|e| PyErrMessage::input("", e))?;
            Ok(study.rows)
        })
        .map_err(PyErrMessage::into_err)?;
    let d = PyDict::new(py);
    d.set_item("damping", floats(py, &rows, |r| r.damping))?;
    d.set_item("scruton", floats(py, &rows, |r| r.scruton))?;
    d.set_item("level", floats(py, &rows, |r| r.level))?;
    d.set_item("omega", floats(py, &rows, |r| r.omega))?;
    d.set_item("frequency_hz", floats(py, &rows, |r| r.frequency_hz))?;
    d.set_item("mass", floats(py, &rows, |r| r.mass))?;
    d.set_item("allowable_m", floats(py, &rows, |r| r.allowable_m))?;
    d.set_item(
        "shape_points",
        PyArray1::from_vec(py, rows.iter().map(|r| r.shape_points as i64).collect()),
    )?;
    d.set_item(
        "lambda_vdp_closed_form",
        floats(py, &rows, |r| r.lambda_vdp_closed_form),
    )?;
    if has_env {
        d.set_item("amax", amplitudes(py, &rows, |r| r.amax))?;
        d.set_item("amax_rigid", amplitudes(py, &rows, |r| r.amax_rigid))?;
        d.set_item("lambda", optional(py, &rows, |r| r.lambda)?)?;
        d.set_item("amax_m", amplitudes(py, &rows, |r| r.amax_m))?;
        d.set_item("acceleration", amplitudes(py, &rows, |r| r.acceleration))?;
        let passes: Vec<Option<bool>> = rows.iter().map(|r| r.passes).collect();
        d.set_item("passes", convert::masked(py, &passes)?)?;
        d.set_item(
            "damping_required",
            optional(py, &rows, |r| r.damping_required)?,
        )?;
        d.set_item(
            "extrapolated",
            PyArray1::from_vec(py, rows.iter().map(|r| r.extrapolated).collect()),
        )?;
        d.set_item(
            "below_data_share",
            optional(py, &rows, |r| r.below_data_share)?,
        )?;
        d.set_item(
            "below_data_excess",
            optional(py, &rows, |r| r.below_data_excess)?,
        )?;
        if rows
            .iter()
            .all(|r| r.below_data_rule != "none (no data range)")
        {
            d.set_item("amax_hold", amplitudes(py, &rows, |r| r.amax_hold))?;
            d.set_item(
                "amax_extrapolate",
                amplitudes(py, &rows, |r| r.amax_extrapolate),
            )?;
        }
    }
    if has_family {
        d.set_item("amax_df", amplitudes(py, &rows, |r| r.amax_df))?;
        d.set_item("lambda_df", optional(py, &rows, |r| r.lambda_df)?)?;
        d.set_item("amax_rigid_df", amplitudes(py, &rows, |r| r.amax_rigid_df))?;
        d.set_item("ur_peak", optional(py, &rows, |r| r.ur_peak)?)?;
    }
    if has_vdp {
        d.set_item("amax_vdp", amplitudes(py, &rows, |r| r.amax_vdp))?;
        d.set_item("lambda_vdp", optional(py, &rows, |r| r.lambda_vdp)?)?;
        d.set_item(
            "amax_rigid_vdp",
            amplitudes(py, &rows, |r| r.amax_rigid_vdp),
        )?;
    }
    if has_family || strouhal.is_some() {
        d.set_item("u_peak", optional(py, &rows, |r| r.u_peak)?)?;
        d.set_item(
            "u_lock_in_low",
            optional(py, &rows, |r| r.u_lock_in.map(|u| u[0]))?,
        )?;
        d.set_item(
            "u_lock_in_high",
            optional(py, &rows, |r| r.u_lock_in.map(|u| u[1]))?,
        )?;
    }
    Ok(d.into_any().unbind())
}

/// A library error carried out of a call without the GIL, made a Python error after it.
struct PyErrMessage {
    message: String,
    internal: bool,
}

impl PyErrMessage {
    fn input(context: &str, e: vivpeak::Error) -> Self {
        PyErrMessage {
            message: if context.is_empty() {
                e.to_string()
            } else {
                format!("{context}: {e}")
            },
            internal: e.is_internal(),
        }
    }

    fn into_err(self) -> PyErr {
        if self.internal {
            pyo3::exceptions::PyRuntimeError::new_err(self.message)
        } else {
            value_error(self.message)
        }
    }
}

/// Reads a number or a list of numbers (`stiffness`, `mass` of a girder).
fn numbers(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let v = Floats::vector(obj, name)?;
    if v.len() == 0 {
        return Err(value_error(format!("{name}: the list is empty")));
    }
    if let Some(b) = v.values().iter().find(|x| !(x.is_finite() && **x > 0.0)) {
        return Err(value_error(format!(
            "{name}: values must be positive, got {b}"
        )));
    }
    Ok(v.values().to_vec())
}

/// girder_modes(spans, stiffness, mass, modes, tension=0.0, *, elements=None,
/// return_mass=False) -> (omega, x, phi)
///
/// The first `modes` vertical modes of a continuous Euler–Bernoulli girder pinned at every
/// support (finite elements; a preliminary-design model, as `[bridge.girder]`): span
/// lengths `spans` (m), bending stiffness EI `stiffness` (N m²) and `mass` (kg/m) each one
/// value or one per span, axial `tension` (N, a first model of a suspension deck),
/// `elements` finite elements over the whole girder (default 200). Returns the circular
/// frequencies ω (rad/s, shape (modes,)), the points x (m, shape (n,)) and the shapes φ
/// (shape (modes, n), max |φ| = 1 each); with `return_mass=True` also the equivalent mass
/// M/∫φ² of each mode (kg/m), the `mass` of `mode_peak`.
#[pyfunction]
#[pyo3(signature = (spans, stiffness, mass, modes, tension=0.0, *, elements=None, return_mass=false))]
#[allow(clippy::too_many_arguments)]
pub fn girder_modes(
    py: Python<'_>,
    spans: &Bound<'_, PyAny>,
    stiffness: &Bound<'_, PyAny>,
    mass: &Bound<'_, PyAny>,
    modes: i64,
    tension: f64,
    elements: Option<i64>,
    return_mass: bool,
) -> PyResult<Py<PyAny>> {
    let spans_v = Floats::vector(spans, "spans")?;
    if spans_v.len() == 0 {
        return Err(value_error("spans: needs at least one span length (m)"));
    }
    if let Some(b) = spans_v
        .values()
        .iter()
        .find(|x| !(x.is_finite() && **x > 0.0))
    {
        return Err(value_error(format!(
            "spans: span lengths must be positive, got {b}"
        )));
    }
    let spans_v = spans_v.values().to_vec();
    let ei = numbers(stiffness, "stiffness")?;
    let m = numbers(mass, "mass")?;
    for (name, list) in [("stiffness", &ei), ("mass", &m)] {
        if list.len() != 1 && list.len() != spans_v.len() {
            return Err(value_error(format!(
                "{name}: has {} values for {} spans; give one value or one per span",
                list.len(),
                spans_v.len()
            )));
        }
    }
    if !(tension.is_finite() && tension >= 0.0) {
        return Err(value_error(format!(
            "tension: must be zero or a positive tension in N, got {tension}"
        )));
    }
    if !(1..=50).contains(&modes) {
        return Err(value_error(format!(
            "modes: must be a whole number from 1 to 50, got {modes}"
        )));
    }
    let max = vivpeak::modes::girder::MAX_ELEMENTS as i64;
    if let Some(e) = elements {
        if !(1..=max).contains(&e) {
            return Err(value_error(format!(
                "elements: must be a whole number from 1 to {max}, got {e}"
            )));
        }
    }
    let solved = py
        .detach(move || -> Result<_, PyErrMessage> {
            let mut g =
                Girder::new(spans_v, &ei, &m, tension).map_err(|e| PyErrMessage::input("", e))?;
            if let Some(e) = elements {
                g = g
                    .with_elements(e as usize)
                    .map_err(|e| PyErrMessage::input("elements", e))?;
            }
            g.modes(modes as usize)
                .map_err(|e| PyErrMessage::input("", e))
        })
        .map_err(PyErrMessage::into_err)?;
    let x = solved[0].shape.x().to_vec();
    if solved.iter().any(|s| s.shape.x() != x.as_slice()) {
        return Err(pyo3::exceptions::PyRuntimeError::new_err(
            "internal error: the girder's modes are sampled at different points; please report it",
        ));
    }
    let omega: Vec<f64> = solved.iter().map(|s| s.omega).collect();
    let phi: Vec<Vec<f64>> = solved.iter().map(|s| s.shape.phi().to_vec()).collect();
    let phi = PyArray2::from_vec2(py, &phi).map_err(|e| value_error(e.to_string()))?;
    let omega = convert::array(py, omega);
    let x = convert::array(py, x);
    if return_mass {
        let masses = solved
            .iter()
            .map(|s| {
                s.shape.equivalent_mass().ok_or_else(|| {
                    pyo3::exceptions::PyRuntimeError::new_err(
                        "internal error: a girder mode has no mass; please report it",
                    )
                })
            })
            .collect::<PyResult<Vec<f64>>>()?;
        let masses = convert::array(py, masses);
        Ok((omega, x, phi, masses)
            .into_pyobject(py)?
            .into_any()
            .unbind())
    } else {
        Ok((omega, x, phi).into_pyobject(py)?.into_any().unbind())
    }
}
