//! A family of tabulated H1*(A, K) curves, one per reduced speed: its upper boundary (the
//! envelope points), the envelope fitted to it as the command line fits it, and the
//! describing-function (DF) model's peak over Ur (paper Sec. 3).

use crate::convert::{self, library_error, value_error, Floats};
use crate::models::{fit_arg, make_envelope, no_nan, PyEnvelope, TermsArg, RUN, SERIAL};
use pyo3::prelude::*;
use rayon::prelude::*;
use std::path::PathBuf;
use std::sync::OnceLock;
use vivpeak::aero::{Curve, Family, UpperEnvelope};
use vivpeak::response::rigid::{describing_function, family_solvers};
use vivpeak::response::{SteadySolver, Tail};

/// A family of H1*(A, K) curves (D-based H1*, A = y/D), one per reduced speed
/// Ur = U/(f0 D): `Family.from_arrays(ur, amplitude, h1)` or `Family.from_csv(path)`
/// (columns ur,amplitude,h1). Each curve is interpolated in A by monotone cubic Hermite
/// interpolation (PCHIP) over its own data and never extrapolated.
#[pyclass(module = "vivpeak", name = "Family", frozen)]
pub struct PyFamily {
    /// The curves.
    pub family: Family,
    solvers: OnceLock<Vec<SteadySolver<Curve>>>,
}

impl PyFamily {
    fn new(family: Family) -> Self {
        PyFamily {
            family,
            solvers: OnceLock::new(),
        }
    }

    fn solvers(&self) -> PyResult<&[SteadySolver<Curve>]> {
        if let Some(s) = self.solvers.get() {
            return Ok(s);
        }
        let s = family_solvers(&self.family).map_err(|e| library_error("", e))?;
        Ok(self.solvers.get_or_init(|| s))
    }
}

#[pymethods]
impl PyFamily {
    /// Family.from_arrays(ur, amplitude, h1) -> Family
    ///
    /// The curves of three equally long arrays, one row per point: the rows of one Ur
    /// (reduced speed U/(f0 D), > 0) form one curve, its amplitudes A = y/D (0 ≤ A ≤ 1: above 1 is refused, a unit mistake) strictly
    /// increasing, at least two points; h1 is the D-based H1* there. The checks and their
    /// messages are those of the command line's family file, rows named by index.
    #[staticmethod]
    fn from_arrays(
        ur: &Bound<'_, PyAny>,
        amplitude: &Bound<'_, PyAny>,
        h1: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let ur = Floats::vector(ur, "ur")?;
        let a = Floats::vector(amplitude, "amplitude")?;
        let h = Floats::vector(h1, "h1")?.finite("h1")?;
        if ur.len() != a.len() || a.len() != h.len() {
            return Err(value_error(format!(
                "ur, amplitude and h1: must be equally long, got {}, {} and {} values",
                ur.len(),
                a.len(),
                h.len()
            )));
        }
        if ur.len() == 0 {
            return Err(value_error("ur, amplitude and h1: no rows"));
        }
        let ur = ur.positive("ur", "Ur values")?;
        let a = a.amplitudes("amplitude")?;
        let (u, a, h) = (ur.values(), a.values(), h.values());
        let mut curves = Vec::new();
        for (urk, rows) in vivpeak::aero::group_by_value(u) {
            if rows.len() < 2 {
                return Err(value_error(format!(
                    "ur[{}]: the curve Ur = {urk} has a single point; a curve needs at least two",
                    rows[0]
                )));
            }
            for w in rows.windows(2) {
                if a[w[1]] <= a[w[0]] {
                    let what = if a[w[1]] == a[w[0]] {
                        "repeats"
                    } else {
                        "is below"
                    };
                    return Err(value_error(format!(
                        "amplitude[{}]: {} {what} the previous amplitude {} of curve Ur = {urk} (amplitude[{}]); amplitudes must be strictly increasing within a curve",
                        w[1], a[w[1]], a[w[0]], w[0]
                    )));
                }
            }
            let curve = Curve::new(
                urk,
                rows.iter().map(|&i| a[i]).collect(),
                rows.iter().map(|&i| h[i]).collect(),
            )
            .map_err(|e| library_error(&format!("ur[{}]", rows[0]), e))?;
            curves.push(curve);
        }
        let family = Family::new(curves).map_err(|e| library_error("", e))?;
        Ok(PyFamily::new(family))
    }

    /// Family.from_csv(path) -> Family
    ///
    /// Reads a family file as the command line reads `[aero] family`: CSV with a header
    /// `ur,amplitude,h1`, `#` comment lines, every value a finite number; errors name the
    /// file, the line and the column.
    #[staticmethod]
    fn from_csv(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let family = py
            .detach(|| {
                let table = vivpeak_cli::data::read_table(
                    &path,
                    "family file",
                    &["ur", "amplitude", "h1"],
                    &[],
                )?;
                vivpeak_cli::case::load_family(&table)
            })
            .map_err(|e| convert::cli_error(e.0))?;
        Ok(PyFamily::new(family))
    }

    /// The reduced speeds Ur of the curves, increasing.
    #[getter]
    fn ur(&self, py: Python<'_>) -> Py<PyAny> {
        convert::array(py, self.family.curves().iter().map(Curve::ur).collect())
    }

    /// The amplitude below which not every curve is known: the largest of the curves' first
    /// amplitudes (where every curve is below the damping level over its data, any DF peak
    /// lies below it).
    #[getter]
    fn known_from(&self) -> f64 {
        self.family.known_from()
    }

    /// The curves as (ur, amplitude, h1) tuples of a float and two arrays, by increasing Ur.
    #[getter]
    fn curves(&self, py: Python<'_>) -> Vec<(f64, Py<PyAny>, Py<PyAny>)> {
        self.family
            .curves()
            .iter()
            .map(|c| {
                (
                    c.ur(),
                    convert::array(py, c.amplitudes().to_vec()),
                    convert::array(py, c.values().to_vec()),
                )
            })
            .collect()
    }

    fn __len__(&self) -> usize {
        self.family.curves().len()
    }

    /// upper_envelope() -> (amplitude, h1, ur)
    ///
    /// The upper boundary of the family, H1*max(A) = max over Ur of H1*(A, Ur) (Eq. 9), at
    /// every amplitude of the union of the curves' grids, each curve held at its first value
    /// below its data as the DF model holds it: three arrays, with the Ur of the curve that
    /// is highest there. These are the command line's points (JSON `points`);
    /// `Family.fit_envelope()` fits those where the curve on top has data (the rest are only
    /// lower bounds of H1*max).
    fn upper_envelope(&self, py: Python<'_>) -> (Py<PyAny>, Py<PyAny>, Py<PyAny>) {
        let pts = self.family.held_boundary_points();
        let a = pts.iter().map(|p| p.0).collect();
        let h = pts.iter().map(|p| p.1).collect();
        let u = pts.iter().map(|p| p.2).collect();
        (
            convert::array(py, a),
            convert::array(py, h),
            convert::array(py, u),
        )
    }

    /// fit_envelope(terms="auto", fit="least-squares") -> Envelope
    ///
    /// The envelope of the family as the command line makes it from `[aero] family`: Eq. 12
    /// fitted to the upper boundary's points (`terms` 1 to 4 or "auto", the default); with
    /// `fit="one-sided"` nowhere below the family's exact upper boundary within the data's
    /// range; with `fit="none"` the boundary points joined monotonically.
    #[pyo3(
        signature = (terms=TermsArg::Word("auto".to_string()), fit="least-squares"),
        text_signature = "($self, terms='auto', fit='least-squares')"
    )]
    fn fit_envelope(&self, py: Python<'_>, terms: TermsArg, fit: &str) -> PyResult<PyEnvelope> {
        let terms = terms.terms()?;
        let fit = fit_arg(fit)?;
        let points = vivpeak::fit::boundary_points(&self.family, false);
        let upper = UpperEnvelope::new(self.family.clone());
        let env = make_envelope(py, points, terms, fit, Some(&upper), "the family")?;
        convert::warn_all(py, &env.summary_with_warnings().1)?;
        Ok(env)
    }

    /// peak_amplitude(scruton, width, depth, return_ur=False) -> ndarray
    ///
    /// The describing-function (DF) model of the rigid section: at each Scruton number
    /// Sc = 4π m ξ0/(ρ B D) (B, D in m), the steady amplitudes of every curve at the damping
    /// level Sc·B/(2πD) (Eq. 11), and the largest stable one over Ur: the DF peak A = y/D
    /// (`inf` where it lies above its curve's data: not known, the command line's null; where
    /// every curve is below the level over its data, the curves' first amplitude
    /// `Family.known_from`: any peak lies below it, an upper bound, the command line's null
    /// with df_tail "below_range"; 0 only for curves that start at A = 0). With
    /// `return_ur=True`, also the Ur of the peak as a masked array (masked where there is no
    /// VIV or the peak is not known).
    #[pyo3(signature = (scruton, width, depth, return_ur=false))]
    fn peak_amplitude(
        &self,
        py: Python<'_>,
        scruton: &Bound<'_, PyAny>,
        width: f64,
        depth: f64,
        return_ur: bool,
    ) -> PyResult<Py<PyAny>> {
        let section = convert::section(width, depth)?;
        let sc = Floats::new(scruton, "scruton")?.positive("scruton", "Scruton numbers")?;
        let solvers = self.solvers()?;
        let values = sc.values();
        // A peak above its curve's data is not known (the command line's null with df_tail
        // "above_range"): inf, as unbounded growth, never the top of the data, which is
        // only a lower bound.
        let lo = self.family.known_from();
        let one = |s: f64| {
            let d = describing_function(solvers, section.damping_level(s));
            match d.peak.below_data(Some(lo)) {
                p if p.tail == Tail::Settles => (p.amplitude, p.settled().and(d.ur_peak)),
                p if matches!(p.tail, Tail::BelowRange { .. }) => (lo, None),
                _ => (f64::INFINITY, None),
            }
        };
        let rows: Vec<(f64, Option<f64>)> = py.detach(|| {
            if values.len() < SERIAL / 16 {
                values.iter().map(|&s| one(s)).collect()
            } else {
                values
                    .par_iter()
                    .with_min_len(RUN / 16)
                    .map(|&s| one(s))
                    .collect()
            }
        });
        let a: Vec<f64> = rows.iter().map(|r| r.0).collect();
        no_nan(&a, "a DF peak amplitude")?;
        let a = sc.shaped(py, a)?;
        if return_ur {
            let ur: Vec<Option<f64>> = rows.iter().map(|r| r.1).collect();
            let ur = convert::masked(py, &ur)?;
            Ok((a, ur).into_pyobject(py)?.into_any().unbind())
        } else {
            Ok(a)
        }
    }

    fn __repr__(&self) -> String {
        let (lo, hi) = self.family.ur_range();
        format!(
            "<Family of {} curves, Ur from {lo} to {hi}>",
            self.family.curves().len()
        )
    }
}
