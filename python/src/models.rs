//! The envelope H1*max(A) (Eq. 12, or the data's boundary with `fit="none"`) and the van der
//! Pol model as Python classes, the fits that make them, and the sectional peaks they give
//! (Eq. 10a at the damping level of Eq. 11).

use crate::convert::{self, finite, library_error, value_error, Floats};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PySequence};
use rayon::prelude::*;
use std::sync::OnceLock;
use vivpeak::aero::{AeroDamping, Envelope as Eq12, EnvelopeModel, Term, VanDerPol as Vdp};
use vivpeak::fit::{self, EnvelopeFit, EnvelopePoint, Source, Terms};
use vivpeak::response::rigid::Cursor;
use vivpeak::response::{Peak, SteadySolver};
use vivpeak::section::Section;

/// Values per piece of a sweep split over the threads (as the command line's sweep: runs
/// of 1 024 that stay in cache, each with a cursor of its own).
pub const RUN: usize = 1_024;

/// Sweeps shorter than this stay on the calling thread (handing work to the pool costs
/// tens of µs; 4 096 envelope solves take about 0.4 ms).
pub const SERIAL: usize = 4_096;

/// The `terms` argument: a number of Eq. 12 terms or a word.
#[derive(FromPyObject)]
pub enum TermsArg {
    /// 1 to 4.
    Number(i64),
    /// "auto".
    Word(String),
}

impl TermsArg {
    /// The library's choice, refused with the command line's message otherwise.
    pub fn terms(&self) -> PyResult<Terms> {
        match self {
            TermsArg::Number(n @ 1..=4) => Ok(Terms::Fixed(*n as usize)),
            TermsArg::Word(w) if w == "auto" => Ok(Terms::Auto),
            TermsArg::Number(n) => Err(value_error(format!(
                "terms: must be 1, 2, 3, 4 or \"auto\", got {n}"
            ))),
            TermsArg::Word(w) => Err(value_error(format!(
                "terms: must be 1, 2, 3, 4 or \"auto\", got \"{}\"",
                w.escape_debug()
            ))),
        }
    }
}

/// How the envelope is made of its points (`fit`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FitArg {
    /// Eq. 12 by least squares, or one-sided.
    Eq12(fit::Fit),
    /// The points themselves, joined monotonically.
    None,
}

/// The `fit` argument, refused with the command line's words otherwise.
pub fn fit_arg(fit: &str) -> PyResult<FitArg> {
    match fit {
        "least-squares" => Ok(FitArg::Eq12(fit::Fit::LeastSquares)),
        "one-sided" => Ok(FitArg::Eq12(fit::Fit::OneSided)),
        "none" => Ok(FitArg::None),
        other => Err(value_error(format!(
            "fit: must be \"least-squares\", \"one-sided\" or \"none\", got \"{}\"",
            other.escape_debug()
        ))),
    }
}

/// The amplitude of a peak as Python sees it: 0 without VIV, `inf` when the growth is
/// unbounded; above the data of a boundary model the top of the data (as the JSON's `amax`).
fn amplitude(p: &Peak) -> f64 {
    p.amplitude
}

/// The peaks of `solver` at the damping levels of `scruton` for `section`, with the
/// extrapolation flags: computed as the command line's sweep computes them (runs of
/// [`RUN`] values, each with its own cursor, over the rayon pool when long), so that the
/// numbers are the same.
fn sweep<M: AeroDamping + Sync>(
    solver: &SteadySolver<M>,
    section: &Section,
    scruton: &[f64],
    below: Option<f64>,
    gaps: &[(f64, f64)],
) -> (Vec<f64>, Vec<bool>) {
    let mut a = vec![0.0; scruton.len()];
    let mut x = vec![false; scruton.len()];
    let run = |a: &mut [f64], x: &mut [bool], sc: &[f64], cursor: &mut Cursor| {
        for ((a, x), &sc) in a.iter_mut().zip(x.iter_mut()).zip(sc) {
            let level = section.damping_level(sc);
            let (_, p) = solver.solve_near(level, cursor);
            // A model not known below its data (the measured boundary): "no VIV" there is
            // "below the data's smallest amplitude", given as that amplitude (an upper bound,
            // flagged), as the command line's null with tail "below_range".
            // Nor where the curve on top of a family's boundary ends above the level: the
            // peak there is not known, given as a lower bound (flagged).
            let p = match below {
                Some(lo) => p
                    .below_data(Some(lo))
                    .beyond_gap(gaps, |x| solver.model().h1(x) > level),
                None => p,
            };
            *a = amplitude(&p);
            *x = p.extrapolated;
        }
    };
    // One cursor per run, made here rather than on the threads: each thread making its own
    // (a few bytes each, in the threads' malloc arenas) made the two threads of this
    // machine each twice as slow inside a Python process (not in a Rust one; measured, and
    // gone with MALLOC_ARENA_MAX=1), and the numbers do not depend on the cursor.
    let mut cursors: Vec<Cursor> = (0..scruton.len().div_ceil(RUN))
        .map(|_| solver.cursor())
        .collect();
    if scruton.len() < SERIAL {
        for (((a, x), sc), c) in a
            .chunks_mut(RUN)
            .zip(x.chunks_mut(RUN))
            .zip(scruton.chunks(RUN))
            .zip(cursors.iter_mut())
        {
            run(a, x, sc, c);
        }
    } else {
        a.par_chunks_mut(RUN)
            .zip(x.par_chunks_mut(RUN))
            .zip(scruton.par_chunks(RUN))
            .zip(cursors.par_iter_mut())
            .for_each(|(((a, x), sc), c)| run(a, x, sc, c));
    }
    (a, x)
}

/// Refuses a NaN among results (a defect: the solver checks every value it reads).
pub fn no_nan(values: &[f64], what: &str) -> PyResult<()> {
    if values.iter().any(|v| v.is_nan()) {
        return Err(pyo3::exceptions::PyRuntimeError::new_err(format!(
            "internal error: {what} came out NaN; please report it with the inputs"
        )));
    }
    Ok(())
}

/// The upper envelope H1*max(A) of a deck section: Eq. 12, H1*max = P0 + Σ P_i exp(−A/c_i)
/// (dimensionless, D-based, A = y/D), fitted to data by `vivpeak.fit_envelope` or given as
/// `Envelope(p0, terms=[(p, c), ...])`; with `fit="none"` the data's upper boundary itself,
/// joined monotonically (PCHIP) over the data's amplitude range.
///
/// `peak_amplitude(scruton, width, depth)` gives the peak VIV amplitude A = y/D of the rigid
/// section at each Scruton number Sc = 4π m ξ0 / (ρ B D) (Eq. 10a: the largest stable root
/// of H1*max(A) = Sc·B/(2πD), Eq. 11).
#[pyclass(module = "vivpeak", name = "Envelope", frozen)]
pub struct PyEnvelope {
    /// The model.
    pub model: EnvelopeModel,
    /// Its fit, when it was fitted.
    pub fit: Option<EnvelopeFit>,
    /// The points it was made of (empty when given).
    pub points: Vec<EnvelopePoint>,
    /// The number of terms asked for (for the summary's `criterion`).
    pub terms: Terms,
    /// The gaps of a family's measured boundary (`EnvelopeModel::boundary_gaps`).
    pub gaps: Vec<(f64, f64)>,
    solver: OnceLock<SteadySolver<EnvelopeModel>>,
}

impl PyEnvelope {
    /// An envelope model with its fit and points.
    pub fn new(
        model: EnvelopeModel,
        fit: Option<EnvelopeFit>,
        points: Vec<EnvelopePoint>,
        terms: Terms,
    ) -> Self {
        PyEnvelope {
            model,
            fit,
            points,
            terms,
            gaps: Vec::new(),
            solver: OnceLock::new(),
        }
    }

    /// The steady-state solver of the model, prepared on first use.
    fn solver(&self) -> PyResult<&SteadySolver<EnvelopeModel>> {
        if let Some(s) = self.solver.get() {
            return Ok(s);
        }
        let s = SteadySolver::new(self.model.clone()).map_err(|e| library_error("", e))?;
        Ok(self.solver.get_or_init(|| s))
    }

    /// The summary (the JSON's `envelope` object) and its warnings.
    pub fn summary_with_warnings(&self) -> (vivpeak::study::EnvelopeSummary, Vec<String>) {
        // In the command line's order: the boundary's gaps, then the summary's own.
        let mut warnings: Vec<String> = vivpeak::study::envelope::gap_warning(&self.gaps)
            .into_iter()
            .collect();
        let s = vivpeak::study::envelope::summarize(
            &self.model,
            self.fit.as_ref(),
            &self.points,
            self.terms,
            &mut warnings,
        );
        (s, warnings)
    }

    fn peaks(
        &self,
        py: Python<'_>,
        scruton: &Floats<'_>,
        width: f64,
        depth: f64,
    ) -> PyResult<(Vec<f64>, Vec<bool>)> {
        let section = convert::section(width, depth)?;
        let sc = scruton.values();
        let solver = self.solver()?;
        let below = match &self.model {
            EnvelopeModel::Boundary(_) => self.model.data_range().map(|r| r.0),
            EnvelopeModel::Eq12(_) => None,
        };
        let gaps = &self.gaps;
        let (a, x) = py.detach(|| sweep(solver, &section, sc, below, gaps));
        no_nan(&a, "a peak amplitude")?;
        Ok((a, x))
    }
}

/// Reads `terms` of `Envelope(p0, terms)`: (p, c) pairs or {"p": …, "c": …} mappings.
fn read_terms(terms: &Bound<'_, PyAny>) -> PyResult<Vec<Term>> {
    let seq = terms
        .cast::<PySequence>()
        .map_err(|_| value_error("terms: must be a list of (p, c) pairs"))?;
    let mut out = Vec::new();
    for (i, item) in seq.try_iter()?.enumerate() {
        let item = item?;
        let (p, c): (f64, f64) = if let Ok(d) = item.cast::<PyDict>() {
            let get = |k: &str| -> PyResult<f64> {
                d.get_item(k)?
                    .ok_or_else(|| value_error(format!("terms[{i}]: missing key `{k}`")))?
                    .extract()
            };
            (get("p")?, get("c")?)
        } else {
            item.extract()
                .map_err(|_| value_error(format!("terms[{i}]: must be a (p, c) pair of numbers")))?
        };
        let p = finite(&format!("terms[{i}].p"), p)?;
        let c = convert::positive(&format!("terms[{i}].c"), c)?;
        out.push(Term { p, c });
    }
    if out.is_empty() {
        return Err(value_error("terms: needs at least one (p, c) term"));
    }
    Ok(out)
}

#[pymethods]
impl PyEnvelope {
    /// Envelope(p0, terms, amplitude_range=None)
    ///
    /// The Eq. 12 envelope H1*max(A) = p0 + Σ p_i exp(−A/c_i) given directly: `terms` is a
    /// list of (p, c) pairs (or of {"p": …, "c": …} as in the JSON), c_i > 0 in units of
    /// A = y/D. `amplitude_range=(lo, hi)`, the amplitudes of the data it was fitted to,
    /// marks answers outside it as extrapolations.
    #[new]
    #[pyo3(signature = (p0, terms, amplitude_range=None))]
    fn py_new(
        p0: f64,
        terms: &Bound<'_, PyAny>,
        amplitude_range: Option<(f64, f64)>,
    ) -> PyResult<Self> {
        let p0 = finite("p0", p0)?;
        let terms = read_terms(terms)?;
        let mut env = Eq12::new(p0, terms).map_err(|e| library_error("", e))?;
        if let Some((lo, hi)) = amplitude_range {
            if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
                return Err(value_error(
                    "amplitude_range: must be (lo, hi) with 0 < lo < hi: the amplitudes A of the data the envelope was fitted to",
                ));
            }
            env = env.with_data_range(lo, hi);
        }
        Ok(PyEnvelope::new(
            EnvelopeModel::Eq12(env),
            None,
            Vec::new(),
            Terms::Fixed(2),
        ))
    }

    /// P0 = H1*max(A → ∞) of Eq. 12 (None with `fit="none"`: no Eq. 12).
    #[getter]
    fn p0(&self) -> Option<f64> {
        self.model.eq12().map(Eq12::p0)
    }

    /// The Eq. 12 terms as (P_i, c_i) pairs, c_i in units of A = y/D (empty with
    /// `fit="none"`).
    #[getter]
    fn terms(&self) -> Vec<(f64, f64)> {
        self.model
            .eq12()
            .map(|e| e.terms().iter().map(|t| (t.p, t.c)).collect())
            .unwrap_or_default()
    }

    /// RMS residual in H1* at the points it was fitted to (0 with `fit="none"`; None when
    /// given directly).
    #[getter]
    fn rmse(&self) -> Option<f64> {
        match (&self.model, &self.fit) {
            (EnvelopeModel::Boundary(_), _) => Some(0.0),
            (_, f) => f.as_ref().map(|f| f.rms_h1),
        }
    }

    /// The amplitude range (min, max) of the data, A = y/D (None when given without one).
    #[getter]
    fn amplitude_range(&self) -> Option<(f64, f64)> {
        self.model.data_range()
    }

    /// How it was made: "least-squares", "one-sided", "none" (the data's boundary) or
    /// "case" (given directly).
    #[getter]
    fn fit(&self) -> &'static str {
        match (&self.model, &self.fit) {
            (EnvelopeModel::Boundary(_), _) => "none",
            (_, Some(f)) => f.fit.name(),
            (_, None) => "case",
        }
    }

    /// H1*max(0) = P0 + ΣP_i: no VIV at a damping level Sc·B/(2πD) above it.
    #[getter]
    fn h1_at_zero(&self) -> f64 {
        self.model.at_zero()
    }

    /// The command line's JSON `envelope` object for this envelope (p0, terms, fit, rmse,
    /// amplitude_range, uncertainty, aicc, undershoot, …), as a dict.
    #[getter]
    fn summary(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let (s, _) = self.summary_with_warnings();
        let json = serde_json::to_vec(&s).map_err(|e| value_error(e.to_string()))?;
        convert::from_json(py, &json)
    }

    /// h1(a) -> ndarray
    ///
    /// H1*max at amplitudes `a` = y/D (≥ 0; any shape; a float for a float). With
    /// `fit="none"` the boundary is defined over the data only: outside it H1*max is -inf
    /// (no excitation known there).
    fn h1(&self, py: Python<'_>, a: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let a = Floats::new(a, "a")?.non_negative("a")?;
        let values = a.values();
        let out: Vec<f64> = py.detach(|| values.iter().map(|&x| self.model.h1(x)).collect());
        no_nan(&out, "H1*max")?;
        a.shaped(py, out)
    }

    /// peak_amplitude(scruton, width, depth, return_extrapolated=False) -> ndarray
    ///
    /// The peak amplitude A = y/D of the rigid section (Eq. 10a) at each Scruton number
    /// Sc = 4π m ξ0/(ρ B D) of `scruton` (any shape; a float for a float), for a section of
    /// width B and depth D in m: the largest stable root of H1*max(A) = Sc·B/(2πD) (Eq. 11).
    /// NaN-free: 0 where there is no VIV, `inf` where the envelope predicts unbounded growth
    /// (Sc below P0·2πD/B); for the measured boundary (`fit="none"`), which is not known
    /// below its data, the data's smallest amplitude where the peak lies below it (an upper
    /// bound, flagged as extrapolated; the command line's null with tail "below_range"). With `return_extrapolated=True`, also a boolean array: the answer
    /// lies outside the data's amplitude range. Long sweeps run on every core, without the
    /// GIL.
    #[pyo3(signature = (scruton, width, depth, return_extrapolated=false))]
    fn peak_amplitude(
        &self,
        py: Python<'_>,
        scruton: &Bound<'_, PyAny>,
        width: f64,
        depth: f64,
        return_extrapolated: bool,
    ) -> PyResult<Py<PyAny>> {
        let sc = Floats::new(scruton, "scruton")?.positive("scruton", "Scruton numbers")?;
        let (a, x) = self.peaks(py, &sc, width, depth)?;
        let a = sc.shaped(py, a)?;
        if return_extrapolated {
            let x = sc.shaped_bool(py, x)?;
            Ok((a, x).into_pyobject(py)?.into_any().unbind())
        } else {
            Ok(a)
        }
    }

    /// extrapolated(scruton, width, depth) -> ndarray of bool
    ///
    /// Whether the peak at each Scruton number lies outside the amplitude range of the data
    /// the envelope was fitted to (an extrapolation of Eq. 12); all False without a range.
    fn extrapolated(
        &self,
        py: Python<'_>,
        scruton: &Bound<'_, PyAny>,
        width: f64,
        depth: f64,
    ) -> PyResult<Py<PyAny>> {
        let sc = Floats::new(scruton, "scruton")?.positive("scruton", "Scruton numbers")?;
        let (_, x) = self.peaks(py, &sc, width, depth)?;
        sc.shaped_bool(py, x)
    }

    fn __repr__(&self) -> String {
        match self.model.eq12() {
            Some(e) => {
                let terms: Vec<String> = e
                    .terms()
                    .iter()
                    .map(|t| format!("({}, {})", t.p, t.c))
                    .collect();
                let range = self
                    .model
                    .data_range()
                    .map(|(lo, hi)| format!(", amplitude_range=({lo}, {hi})"))
                    .unwrap_or_default();
                format!(
                    "Envelope(p0={}, terms=[{}]{range})  # fit: {}",
                    e.p0(),
                    terms.join(", "),
                    self.fit()
                )
            }
            None => {
                let (lo, hi) = self.model.data_range().unwrap_or((0.0, 0.0));
                format!("<Envelope fit=\"none\": the data's upper boundary over A in [{lo}, {hi}]>")
            }
        }
    }
}

/// The points (A, H1*) of the arguments `amplitude` and `h1`, checked.
pub fn points(amplitude: &Bound<'_, PyAny>, h1: &Bound<'_, PyAny>) -> PyResult<Vec<EnvelopePoint>> {
    let a = Floats::vector(amplitude, "amplitude")?.amplitudes("amplitude")?;
    let h = Floats::vector(h1, "h1")?.finite("h1")?;
    if a.len() != h.len() {
        return Err(value_error(format!(
            "amplitude and h1: {} amplitudes but {} values of H1*",
            a.len(),
            h.len()
        )));
    }
    Ok(a.values()
        .iter()
        .zip(h.values())
        .map(|(&amplitude, &h1)| EnvelopePoint {
            amplitude,
            h1,
            // The fit does not look at where a point came from.
            source: Source::Peak { scruton: 0.0 },
            kind: fit::PointKind::Envelope,
        })
        .collect())
}

/// Makes the envelope of `points` (named `sources` in messages) as the command line does:
/// Eq. 12 by least squares or one-sided (against `upper`, the family's exact boundary, if
/// any), or the boundary itself with `fit="none"`.
pub fn make_envelope(
    py: Python<'_>,
    points: Vec<EnvelopePoint>,
    terms: Terms,
    fit: FitArg,
    upper: Option<&vivpeak::aero::UpperEnvelope>,
    sources: &str,
) -> PyResult<PyEnvelope> {
    let n = points.len();
    match fit {
        FitArg::None => {
            let pts: Vec<(f64, f64)> = points.iter().map(|p| (p.amplitude, p.h1)).collect();
            // A family's boundary is its curves' exact maximum, as the command line's.
            let model = match upper {
                Some(u) => EnvelopeModel::boundary_over(&pts, u),
                None => EnvelopeModel::boundary(&pts),
            }
            .map_err(|e| {
                library_error(
                    &format!("fit = \"none\": the {n} envelope point(s) of {sources}"),
                    e,
                )
            })?;
            let mut env = PyEnvelope::new(model, None, points, terms);
            if let Some(u) = upper {
                env.gaps = env.model.boundary_gaps(u.family());
            }
            Ok(env)
        }
        FitArg::Eq12(kind) => {
            let f = py
                .detach(|| fit::fit_envelope_with(&points, terms, kind, upper))
                .map_err(|e| {
                    library_error(
                        &format!("cannot fit Eq. 12 to the {n} envelope point(s) of {sources}"),
                        e,
                    )
                })?;
            Ok(PyEnvelope::new(
                EnvelopeModel::Eq12(f.envelope.clone()),
                Some(f),
                points,
                terms,
            ))
        }
    }
}

/// fit_envelope(amplitude, h1, terms="auto", fit="least-squares") -> Envelope
///
/// Fits Eq. 12, H1*max(A) = P0 + Σ P_i exp(−A/c_i), to envelope points (A = y/D, H1*):
/// e.g. measured peaks, A at H1* = Sc·B/(2πD) (Eq. 11; `vivpeak.damping_level`), or a
/// family's upper boundary (`Family.upper_envelope()`). `terms` is 1 to 4 or "auto" (the
/// default: the number whose fit predicts the data's amplitudes best, by the AICc of the
/// amplitude errors over the data's levels); `fit` is "least-squares" (variable projection under the fit's rules),
/// "one-sided" (nowhere below the points within their range) or "none" (the points
/// joined monotonically, no Eq. 12). The command line's warnings about the fit (a curve
/// below its data, ill-determined parameters, …) are issued as `vivpeak.VivpeakWarning`.
#[pyfunction]
#[pyo3(
    signature = (amplitude, h1, terms=TermsArg::Word("auto".to_string()), fit="least-squares"),
    text_signature = "(amplitude, h1, terms='auto', fit='least-squares')"
)]
pub fn fit_envelope(
    py: Python<'_>,
    amplitude: &Bound<'_, PyAny>,
    h1: &Bound<'_, PyAny>,
    terms: TermsArg,
    fit: &str,
) -> PyResult<PyEnvelope> {
    let terms = terms.terms()?;
    let fit = fit_arg(fit)?;
    let points = points(amplitude, h1)?;
    let env = make_envelope(py, points, terms, fit, None, "amplitude, h1")?;
    convert::warn_all(py, &env.summary_with_warnings().1)?;
    Ok(env)
}

/// Scanlan's van der Pol-type model H1*(A) = h0 (1 − ε A²/4), the paper's comparison:
/// `VanDerPol(h0, epsilon)`, or fitted to envelope points by `vivpeak.fit_van_der_pol`.
#[pyclass(module = "vivpeak", name = "VanDerPol", frozen)]
pub struct PyVanDerPol {
    /// The model.
    pub model: Vdp,
    /// Its fit residual, when fitted.
    pub rms: Option<f64>,
}

#[pymethods]
impl PyVanDerPol {
    /// VanDerPol(h0, epsilon): H1*(A) = h0 (1 − ε A²/4), A = y/D.
    #[new]
    fn py_new(h0: f64, epsilon: f64) -> PyResult<Self> {
        let model = Vdp::new(finite("h0", h0)?, finite("epsilon", epsilon)?)
            .map_err(|e| library_error("", e))?;
        Ok(PyVanDerPol { model, rms: None })
    }

    /// h0 = H1*(0).
    #[getter]
    fn h0(&self) -> f64 {
        self.model.h0
    }

    /// ε, the nonlinear damping parameter.
    #[getter]
    fn epsilon(&self) -> f64 {
        self.model.epsilon
    }

    /// RMS residual in H1* of its fit (None when given directly).
    #[getter]
    fn rmse(&self) -> Option<f64> {
        self.rms
    }

    /// h1(a) -> ndarray: H1* at amplitudes `a` = y/D (≥ 0).
    fn h1(&self, py: Python<'_>, a: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let a = Floats::new(a, "a")?.non_negative("a")?;
        let out: Vec<f64> = a.values().iter().map(|&x| self.model.h1(x)).collect();
        a.shaped(py, out)
    }

    /// peak_amplitude(scruton, width, depth) -> ndarray
    ///
    /// The rigid section's steady amplitude A = 2√[(1 − h/h0)/ε] at the damping level
    /// h = Sc·B/(2πD) of each Scruton number (B, D in m): 0 without VIV (h ≥ h0), `inf`
    /// where the model has no limit cycle (ε ≤ 0).
    fn peak_amplitude(
        &self,
        py: Python<'_>,
        scruton: &Bound<'_, PyAny>,
        width: f64,
        depth: f64,
    ) -> PyResult<Py<PyAny>> {
        let section = convert::section(width, depth)?;
        let sc = Floats::new(scruton, "scruton")?.positive("scruton", "Scruton numbers")?;
        let out: Vec<f64> = sc
            .values()
            .iter()
            .map(|&s| {
                self.model
                    .rigid_amplitude(section.damping_level(s))
                    .unwrap_or(f64::INFINITY)
            })
            .collect();
        sc.shaped(py, out)
    }

    fn __repr__(&self) -> String {
        format!(
            "VanDerPol(h0={}, epsilon={})",
            self.model.h0, self.model.epsilon
        )
    }
}

/// fit_van_der_pol(amplitude, h1) -> VanDerPol
///
/// Fits the van der Pol polynomial H1* = c0 + c2 A² (h0 = c0, ε = −4c2/c0) to envelope
/// points (A = y/D, H1*) by linear least squares, as the command line fits it beside Eq. 12.
#[pyfunction]
pub fn fit_van_der_pol(
    py: Python<'_>,
    amplitude: &Bound<'_, PyAny>,
    h1: &Bound<'_, PyAny>,
) -> PyResult<PyVanDerPol> {
    let points = points(amplitude, h1)?;
    let f = py.detach(|| fit::fit_van_der_pol(&points)).map_err(|e| {
        library_error(
            "cannot fit van der Pol to the envelope points of amplitude, h1",
            e,
        )
    })?;
    let v = PyVanDerPol {
        model: f.model,
        rms: Some(f.rms_h1),
    };
    let mut warnings = Vec::new();
    if v.model.h0 > 0.0 && v.model.epsilon <= 0.0 {
        warnings.push(format!(
            "the van der Pol model has ε = {:.4} ≤ 0: it has no limit cycle below its damping level h0 = {:.4}",
            v.model.epsilon, v.model.h0
        ));
    }
    convert::warn_all(py, &warnings)?;
    Ok(v)
}

/// damping_level(scruton, width, depth) -> ndarray
///
/// The damping level Sc·B/(2πD) = 2mξ0/(ρD²) of each Scruton number (Eq. 11): the value of
/// H1* a steady amplitude sits at, i.e. the H1* of a measured peak as an envelope point.
#[pyfunction]
pub fn damping_level(
    py: Python<'_>,
    scruton: &Bound<'_, PyAny>,
    width: f64,
    depth: f64,
) -> PyResult<Py<PyAny>> {
    let section = convert::section(width, depth)?;
    let sc = Floats::new(scruton, "scruton")?.finite("scruton")?;
    let out = sc
        .values()
        .iter()
        .map(|&s| section.damping_level(s))
        .collect();
    sc.shaped(py, out)
}

/// scruton_number(mass, damping, width, depth, density=1.225) -> ndarray
///
/// Sc = 4π m ξ0 / (ρ B D) for a mass per unit span m (kg/m) and damping ratio ξ0 (either
/// may be an array), a section B × D (m) and air of density ρ (kg/m³).
#[pyfunction]
#[pyo3(signature = (mass, damping, width, depth, density=1.225))]
pub fn scruton_number(
    py: Python<'_>,
    mass: &Bound<'_, PyAny>,
    damping: &Bound<'_, PyAny>,
    width: f64,
    depth: f64,
    density: f64,
) -> PyResult<Py<PyAny>> {
    let section = convert::section(width, depth)?;
    let air = convert::air(density)?;
    let np = py.import("numpy")?;
    // Broadcast the two arguments against each other as NumPy does.
    let pair = np.call_method1("broadcast_arrays", (mass, damping))?;
    let m = Floats::new(&pair.get_item(0)?, "mass")?.positive("mass", "masses")?;
    let xi = Floats::new(&pair.get_item(1)?, "damping")?.non_negative("damping")?;
    // A percentage typed as a ratio (scruton_number(7.19, 5, …) for 0.5 %) is refused.
    if let Some(&x) = xi
        .values()
        .iter()
        .find(|&&x| x >= vivpeak::section::MAX_DAMPING_RATIO)
    {
        let why = vivpeak::section::check_damping_ratio(x).unwrap_err();
        return Err(value_error(format!("damping: {why}")));
    }
    let out = m
        .values()
        .iter()
        .zip(xi.values())
        .map(|(&m, &x)| vivpeak::section::scruton(m, x, &air, &section))
        .collect();
    m.shaped(py, out)
}
