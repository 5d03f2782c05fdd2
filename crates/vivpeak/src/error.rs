//! Typed errors of the library. Each variant carries the numbers a user needs to act on it.

use thiserror::Error;

/// Everything that can go wrong inside the science crate.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// A physical input is not a finite number in its allowed range.
    #[error("{name} = {value}: {requirement}")]
    InvalidParameter {
        /// Name of the quantity, in the paper's words (e.g. "depth D").
        name: &'static str,
        /// The offending value.
        value: f64,
        /// What the value must satisfy (e.g. "must be positive and finite").
        requirement: &'static str,
    },
    /// A tabulated curve cannot be built from the given points.
    #[error("curve {curve}: {problem}")]
    BadCurve {
        /// Label of the curve (e.g. "Ur = 8.14").
        curve: String,
        /// What is wrong with its points.
        problem: String,
    },
    /// An input that is not physically meaningful as a whole (a bridge without modes, a
    /// damping ratio outside (0, 1)), in words.
    #[error("{0}")]
    InvalidInput(String),
    /// A fit could not be carried out.
    #[error("fit failed: {0}")]
    Fit(String),
    /// The aerodynamic damping stays negative at every amplitude: the response grows without
    /// bound and there is no steady state.
    #[error("no steady state at Sc = {scruton}: H1* stays above the damping level {level} at every amplitude (unbounded growth)")]
    NoSteadyState {
        /// Scruton number of the request.
        scruton: f64,
        /// The level Sc·B/(2πD) that H1* had to fall to (Eq. 11).
        level: f64,
    },
    /// A mode shape cannot be used (too few points, x not increasing, φ all zero, ...).
    #[error("mode shape: {problem}")]
    BadModeShape {
        /// What is wrong with it.
        problem: String,
    },
    /// A girder finite-element model cannot be built or solved.
    #[error("girder: {problem}")]
    BadGirder {
        /// What is wrong with it.
        problem: String,
    },
    /// An answer was requested outside the amplitude range over which a model is defined.
    #[error("amplitude {amplitude} lies outside the range [{}, {}] of the data", .fitted.0, .fitted.1)]
    OutOfRange {
        /// The amplitude A = y/D.
        amplitude: f64,
        /// The amplitude range of the data.
        fitted: (f64, f64),
    },
    /// A computation produced a number that is not finite from inputs that were checked and
    /// are: a defect of the library, never an answer. Callers report it as an internal error
    /// (the command line exits with status 3) with what to send in.
    #[error("internal error: {what} is not finite ({value}) at A = {amplitude}; please report it with the case and its data files")]
    NonFinite {
        /// The quantity (e.g. "H1* of the model").
        what: &'static str,
        /// The value found (NaN or ±∞).
        value: f64,
        /// The amplitude at which it was found.
        amplitude: f64,
    },
}

impl Error {
    /// Whether this is a defect of the library rather than of the input.
    pub fn is_internal(&self) -> bool {
        matches!(self, Error::NonFinite { .. })
    }
}

/// Result alias of the library.
pub type Result<T> = std::result::Result<T, Error>;

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            requirement: "must be a positive, finite number",
        })
    }
}

/// Checks that `value` is finite and not negative.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            requirement: "must be a finite number, zero or positive",
        })
    }
}

/// Checks that `value` is finite.
pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            requirement: "must be a finite number",
        })
    }
}
