//! Python values in and out: arrays read in place when their layout allows, every number
//! checked with the command line's words (the argument's name where the command line names
//! a file, a line or a key), results as NumPy arrays that never hold a NaN.

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat};

/// A `ValueError` with `message`.
pub fn value_error(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// The library's error as Python's: a defect of the library (a number that came out NaN or
/// infinite from checked inputs) is a `RuntimeError`, anything else bad input (`ValueError`).
pub fn library_error(context: &str, e: vivpeak::Error) -> PyErr {
    let message = if context.is_empty() {
        e.to_string()
    } else {
        format!("{context}: {e}")
    };
    if e.is_internal() {
        PyRuntimeError::new_err(message)
    } else {
        PyValueError::new_err(message)
    }
}

/// A message of the command line as Python's error: its internal errors (exit status 3)
/// are `RuntimeError`, its input errors (status 2) `ValueError`.
pub fn cli_error(message: String) -> PyErr {
    if vivpeak_cli::diag::is_internal(&message) {
        PyRuntimeError::new_err(message)
    } else {
        PyValueError::new_err(message)
    }
}

/// An array argument of any shape as contiguous float64 values, read in place when it
/// already is a contiguous float64 array (no copy), converted once otherwise (lists,
/// integers, float32, strided views, pandas Series).
pub struct Floats<'py> {
    array: PyReadonlyArray1<'py, f64>,
    /// The shape it was given in (empty for a scalar).
    shape: Vec<usize>,
}

impl<'py> Floats<'py> {
    /// Reads `obj` (the argument `name`).
    pub fn new(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Self> {
        if let Ok(a) = obj.cast::<PyArray1<f64>>() {
            if a.is_contiguous() {
                return Ok(Floats {
                    shape: vec![a.len()],
                    array: a.readonly(),
                });
            }
        }
        let py = obj.py();
        let np = py.import("numpy")?;
        let float64 = np.getattr("float64")?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("dtype", &float64)?;
        let given = np
            .call_method("asarray", (obj,), Some(&kwargs))
            .map_err(|e| value_error(format!("{name}: must be numbers ({e})")))?;
        let shape: Vec<usize> = given.getattr("shape")?.extract()?;
        let flat = np
            .call_method1("ascontiguousarray", (given,))?
            .call_method1("reshape", (-1,))?;
        let array = flat
            .cast_into::<PyArray1<f64>>()
            .map_err(|e| value_error(format!("{name}: must be numbers ({e})")))?;
        Ok(Floats {
            array: array.readonly(),
            shape,
        })
    }

    /// A one-dimensional argument: a scalar counts as one value, more dimensions are refused.
    pub fn vector(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Self> {
        let f = Self::new(obj, name)?;
        if f.shape.len() > 1 {
            return Err(value_error(format!(
                "{name}: must be a one-dimensional array, got shape {:?}",
                f.shape
            )));
        }
        Ok(f)
    }

    /// The values, in order (a view of the array: no copy).
    pub fn values(&self) -> &[f64] {
        self.array
            .as_slice()
            .expect("a contiguous array, made so in Floats::new")
    }

    /// Refuses a NaN or infinite value, naming its index.
    pub fn finite(self, name: &str) -> PyResult<Self> {
        if let Some(i) = self.values().iter().position(|v| !v.is_finite()) {
            return Err(value_error(format!(
                "{name}[{i}]: must be a finite number, got {}",
                self.values()[i]
            )));
        }
        Ok(self)
    }

    /// Refuses a value that is not a positive, finite number (`what` says what it is, as
    /// the command line says it: "Scruton numbers must be positive").
    pub fn positive(self, name: &str, what: &str) -> PyResult<Self> {
        if let Some(i) = self
            .values()
            .iter()
            .position(|v| !(v.is_finite() && *v > 0.0))
        {
            return Err(value_error(format!(
                "{name}[{i}]: {what} must be positive, got {}",
                self.values()[i]
            )));
        }
        Ok(self)
    }

    /// Refuses a value that is negative or not finite.
    pub fn non_negative(self, name: &str) -> PyResult<Self> {
        if let Some(i) = self
            .values()
            .iter()
            .position(|v| !(v.is_finite() && *v >= 0.0))
        {
            return Err(value_error(format!(
                "{name}[{i}]: {} must be zero or positive",
                self.values()[i]
            )));
        }
        Ok(self)
    }

    /// Refuses measured amplitudes A = y/D that are not in [0, 1]: above 1 the swing would
    /// exceed the deck's depth, no VIV data do that, and every answer would be wrong by the
    /// same factor (the command line refuses such files the same way).
    pub fn amplitudes(self, name: &str) -> PyResult<Self> {
        let s = self.non_negative(name)?;
        if let Some(i) = s
            .values()
            .iter()
            .position(|&v| v > vivpeak::fit::MAX_DATA_AMPLITUDE)
        {
            return Err(value_error(format!(
                "{name}[{i}]: A = {} is above 1; amplitudes are A = y/D, the vibration over the deck depth (were they given in mm instead of m, or as y instead of y/D?)",
                s.values()[i]
            )));
        }
        Ok(s)
    }

    /// Number of values.
    pub fn len(&self) -> usize {
        self.values().len()
    }

    /// The results `out` (one per value) in the shape the argument was given in: a Python
    /// float for a scalar.
    pub fn shaped(&self, py: Python<'py>, out: Vec<f64>) -> PyResult<Py<PyAny>> {
        if self.shape.is_empty() {
            return Ok(PyFloat::new(py, out[0]).into_any().unbind());
        }
        let a = PyArray1::from_vec(py, out);
        if self.shape.len() == 1 {
            return Ok(a.into_any().unbind());
        }
        Ok(a.reshape(self.shape.clone())?.into_any().unbind())
    }

    /// Booleans `out` (one per value) in the shape the argument was given in.
    pub fn shaped_bool(&self, py: Python<'py>, out: Vec<bool>) -> PyResult<Py<PyAny>> {
        if self.shape.is_empty() {
            return Ok(pyo3::types::PyBool::new(py, out[0])
                .to_owned()
                .into_any()
                .unbind());
        }
        let a = PyArray1::from_vec(py, out);
        if self.shape.len() == 1 {
            return Ok(a.into_any().unbind());
        }
        let b: Bound<'py, PyArrayDyn<bool>> = a.reshape(self.shape.clone())?;
        Ok(b.into_any().unbind())
    }
}

/// A scalar argument that must be finite.
pub fn finite(name: &str, x: f64) -> PyResult<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(value_error(format!(
            "{name}: must be a finite number, got {x}"
        )))
    }
}

/// A scalar argument that must be positive and finite (the command line's
/// "must be a positive number, got …").
pub fn positive(name: &str, x: f64) -> PyResult<f64> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(value_error(format!(
            "{name}: must be a positive number, got {x}"
        )))
    }
}

/// The section B × D (m) of the arguments `width` and `depth`; an implausible one (B/D
/// outside 0.5–30, D above 20 m or below 5 mm: a unit slip, most often) is warned about
/// with `VivpeakWarning`, as the command line warns.
pub fn section(width: f64, depth: f64) -> PyResult<vivpeak::section::Section> {
    let (w, d) = (positive("width", width)?, positive("depth", depth)?);
    let s = vivpeak::section::Section::new(w, d).map_err(|e| library_error("width, depth", e))?;
    let warnings: Vec<String> = s
        .plausibility_warnings()
        .into_iter()
        .map(|w| format!("width, depth: {w}"))
        .collect();
    if !warnings.is_empty() {
        Python::attach(|py| warn_all(py, &warnings))?;
    }
    Ok(s)
}

/// Air of density `density` (kg/m³).
pub fn air(density: f64) -> PyResult<vivpeak::section::Air> {
    vivpeak::section::Air::new(positive("density", density)?)
        .map_err(|e| library_error("density", e))
}

/// A float64 array of `values` (taken over: no copy).
pub fn array(py: Python<'_>, values: Vec<f64>) -> Py<PyAny> {
    PyArray1::from_vec(py, values).into_any().unbind()
}

/// A NumPy masked array of `values`, masked where they are `None` (a quantity that has no
/// value there, as the command line's `null`): the data under the mask are the type's
/// default (0, false), never NaN.
pub fn masked<T: numpy::Element + Copy + Default>(
    py: Python<'_>,
    values: &[Option<T>],
) -> PyResult<Py<PyAny>> {
    let data: Vec<T> = values.iter().map(|v| v.unwrap_or_default()).collect();
    let mask: Vec<bool> = values.iter().map(Option::is_none).collect();
    let ma = py.import("numpy.ma")?;
    let kwargs = PyDict::new(py);
    kwargs.set_item("mask", PyArray1::from_vec(py, mask))?;
    Ok(ma
        .call_method(
            "masked_array",
            (PyArray1::from_vec(py, data),),
            Some(&kwargs),
        )?
        .unbind())
}

/// A JSON text as the Python object `json.loads` makes of it.
pub fn from_json(py: Python<'_>, json: &[u8]) -> PyResult<Py<PyAny>> {
    let loads = py.import("json")?.getattr("loads")?;
    Ok(loads
        .call1((pyo3::types::PyBytes::new(py, json),))?
        .unbind())
}

/// Emits each of `warnings` as a Python warning of category `vivpeak.VivpeakWarning`.
pub fn warn_all(py: Python<'_>, warnings: &[String]) -> PyResult<()> {
    if warnings.is_empty() {
        return Ok(());
    }
    let category = py.get_type::<crate::VivpeakWarning>();
    let warn = py.import("warnings")?.getattr("warn")?;
    for w in warnings {
        // stacklevel 1: the innermost Python frame, the line of the caller (a Rust function has no frame).
        warn.call1((w.as_str(), &category, 1))?;
    }
    Ok(())
}
