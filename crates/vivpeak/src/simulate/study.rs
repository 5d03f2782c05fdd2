//! A whole simulation study from typed inputs: the oscillator for a model (a section,
//! Eq. 7/8 with the extras of Eq. 5, or one bridge mode, Eq. 10b), its RK4 record with an
//! observer, the optional Dormand–Prince check, and the record set beside harmonic balance
//! (Eq. 11): the amplitude the algebra says a free vibration from the same start reaches,
//! and the settling time constant there.
//!
//! This is what `vivpeak simulate` runs; another program builds a [`Problem`] and calls
//! [`run`] (or [`run_observed`] to keep the record):
//!
//! ```
//! use vivpeak::aero::{Envelope, Term};
//! use vivpeak::section::{Air, Section, Structure};
//! use vivpeak::simulate::study::{self, Model, Problem};
//! use vivpeak::simulate::Settings;
//!
//! let env = Envelope::new(-0.5, vec![Term { p: 30.0, c: 0.015 }])?;
//! let structure = Structure::new(7.3, 49.5, 0.003)?;
//! let problem = Problem::new(
//!     Model::Envelope(env),
//!     structure,
//!     Air::new(1.22)?,
//!     Section::new(0.3, 0.075)?,
//!     0.001,                                      // A = y/D at t = 0
//!     Settings::per_period(49.5, 64.0, 200.0),    // 64 steps a period, 200 s
//! );
//! let sim = study::run(&problem).unwrap();
//! let algebra = sim.algebraic_amplitude.unwrap();
//! assert!(sim.settled);
//! assert!((sim.summary.steady_amplitude / algebra - 1.0).abs() < 1e-3);
//! # Ok::<(), vivpeak::Error>(())
//! ```

use super::{
    dormand_prince, reached_amplitude, simulate, AdaptiveSummary, Buffeting, Forcing, Gaussian,
    Lift, Oscillator, Outside, Quiet, Sectional, Settings, SimulationError, Summary, Tolerance,
    VanDerPolDeck,
};
use crate::aero::{AeroDamping, Curve, Envelope, UpperEnvelope, VanDerPol};
use crate::modes::{ModeShape, SpanAverage};
use crate::response::SteadySolver;
use crate::section::{Air, Section, Structure};

/// Relative drift of the mean amplitude over the last 10 % ([`Summary::drift`]) below which
/// a record counts as settled.
pub const SETTLED_DRIFT: f64 = 1e-3;
/// Fewest periods of the structure in the last 10 % of a record that counts as settled: a
/// flat mean over less says nothing (a record of one step has no drift at all).
pub const SETTLED_PERIODS: f64 = 5.0;
/// Fewest settling time constants τ a record must last to count as settled: after 5τ the
/// start's offset from the steady amplitude is down to e⁻⁵ < 1 % (a deck so heavy that τ is
/// centuries keeps its starting amplitude, with no drift, for any record one can run).
pub const SETTLED_TIME_CONSTANTS: f64 = 5.0;

/// Why a record does not count as settled, if it does not: its mean amplitude still moves
/// ([`SETTLED_DRIFT`]), or it is too short to tell ([`SETTLED_PERIODS`],
/// [`SETTLED_TIME_CONSTANTS`]).
pub fn unsettled(s: &Summary, omega: f64, time_constant: Option<f64>) -> Option<String> {
    let periods = 0.1 * s.duration * omega / std::f64::consts::TAU;
    if periods.is_nan() || periods < SETTLED_PERIODS {
        return Some(format!(
            "its last 10 % spans {periods:.3e} periods of the structure, fewer than the \
             {SETTLED_PERIODS} needed to tell a steady amplitude"
        ));
    }
    if let Some(t) =
        time_constant.filter(|t| s.duration.is_nan() || s.duration < SETTLED_TIME_CONSTANTS * t)
    {
        return Some(format!(
            "it lasts {} s, less than {SETTLED_TIME_CONSTANTS} settling time constants \
             (τ ≈ {} s near the steady amplitude)",
            crate::study::digits::sig(s.duration, 4),
            crate::study::digits::sig(t, 4)
        ));
    }
    if s.drift.is_nan() || s.drift.abs() >= SETTLED_DRIFT {
        return Some(format!(
            "its mean amplitude changed by {} % over its last 10 %",
            crate::study::digits::sig(100.0 * s.drift, 4)
        ));
    }
    None
}

/// Tolerances of the Dormand–Prince check: relative 1e-10, absolute this times the depth D.
pub const CHECK_ABSOLUTE: f64 = 1e-12;

/// Most steps the Dormand–Prince check may attempt.
pub const CHECK_MAX_STEPS: u64 = 1_000_000_000;

/// The seed of the measurement noise is the problem's seed XOR this, so that adding noise
/// does not change the buffeting drawn from the same seed.
pub const NOISE_STREAM: u64 = 0x6E6F_6973_65AA_5500;

/// The aerodynamic model that drives a simulation.
#[derive(Debug, Clone)]
pub enum Model {
    /// The Eq. 12 envelope H1*max(A) (the envelope model).
    Envelope(Envelope),
    /// One tabulated H1*(A) curve: a family's curve at one reduced speed, or a measured
    /// upper boundary used as the envelope.
    Curve(Curve),
    /// The exact upper boundary H1*max(A) of a family of curves (Eq. 9).
    Upper(UpperEnvelope),
    /// Scanlan's van der Pol model, with its true nonlinear force
    /// ρω0D²·h0(1 − εy²/D²)ẏ rather than its describing function.
    VanDerPol(VanDerPol),
}

/// One vertical bridge mode, simulated as its generalised coordinate (Eq. 10b): H1* is
/// replaced by its span average H̄(a) = ∫H1*(a|φ|)φ²dx/∫φ²dx and A by the antinode
/// amplitude a = q/D (max|φ| = 1). [`Problem::structure`] then holds the mode's ω, its
/// equivalent mass M/∫φ²dx and its damping ratio.
#[derive(Debug, Clone)]
pub struct Mode {
    /// The mode shape (max|φ| = 1).
    pub shape: ModeShape,
    /// Hold the Eq. 12 envelope at its value at the smallest amplitude of its data below
    /// it, as the bridge assessment does under `below_data = "hold"` (tabulated curves are
    /// always held below their data).
    pub hold_below_data: bool,
}

impl Mode {
    /// The van der Pol shape factor ∫φ⁴dx/∫φ²dx of the mode (3/4 for a sine).
    pub fn shape_factor(&self) -> f64 {
        self.shape.phi4_integral() / self.shape.phi2_integral()
    }
}

/// The vortex-shedding lift of Eq. 5, (ρU²D/m)·C_L sin(ω_s t + θ) with ω_s = 2π St U/D
/// (St from [`Problem::section`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shedding {
    /// Lift coefficient C_L.
    pub coefficient: f64,
    /// Phase θ, rad.
    pub phase: f64,
}

/// A random buffeting force (ρU²D/m)·C_b(t) of Eq. 5, C_b a Gauss–Markov process.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RandomForce {
    /// RMS of the force coefficient C_b.
    pub rms: f64,
    /// Its correlation time, s.
    pub correlation_time: f64,
}

/// The terms of Eq. 5 beside the self-excited force (all off by default).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Extras {
    /// Constant aerodynamic stiffness H4*: the stiffness becomes ω0²[1 − (ρD²/m)H4*].
    pub h4: f64,
    /// Mean wind speed U, m/s, which the lift and the buffeting scale with (ρU²D); needed
    /// by either, ignored without them.
    pub wind_speed: Option<f64>,
    /// The vortex-shedding lift.
    pub lift: Option<Shedding>,
    /// The buffeting force.
    pub buffeting: Option<RandomForce>,
    /// Seed of every random number (the buffeting, and the noise of an observed record).
    pub seed: u64,
}

impl Extras {
    /// Whether any term is on (the algebra beside the record has none of them).
    pub fn any(&self) -> bool {
        self.h4 != 0.0 || self.lift.is_some() || self.buffeting.is_some()
    }
}

/// A simulation to run: a section (or one bridge mode), its model, its start and its record.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The aerodynamic model.
    pub model: Model,
    /// m (kg/m; for a mode its equivalent mass), ω0 (rad/s), ξ0.
    pub structure: Structure,
    /// The air.
    pub air: Air,
    /// The section: D for A = y/D, St for the lift.
    pub section: Section,
    /// The bridge mode simulated (Eq. 10b), or `None` for a section (Eq. 7/8).
    pub mode: Option<Mode>,
    /// The extras of Eq. 5.
    pub extras: Extras,
    /// A = y/D at t = 0, with ẏ = 0.
    pub initial_amplitude: f64,
    /// The RK4 step, the record's length and what to do outside the model's data.
    pub settings: Settings,
    /// Also integrate with adaptive Dormand–Prince 5(4) and compare ([`Check`]).
    pub check: bool,
    /// Measurement noise added to y in an observed record ([`run_observed`]), as a standard
    /// deviation in A = y/D; the summary is always of the noise-free motion.
    pub noise: f64,
}

impl Problem {
    /// A section of `structure` in `air` with `model`, from amplitude `initial_amplitude`
    /// under `settings`: no mode, no extras, no check, no noise.
    pub fn new(
        model: Model,
        structure: Structure,
        air: Air,
        section: Section,
        initial_amplitude: f64,
        settings: Settings,
    ) -> Self {
        Self {
            model,
            structure,
            air,
            section,
            mode: None,
            extras: Extras::default(),
            initial_amplitude,
            settings,
            check: false,
            noise: 0.0,
        }
    }

    /// The damping level 2mξ0/(ρD²) = Sc·B/(2πD) of Eq. 11 that H1* (or H̄) is set against.
    pub fn damping_level(&self) -> f64 {
        let d = self.section.depth;
        2.0 * self.structure.mass * self.structure.damping / (self.air.density * d * d)
    }
}

/// The record checked against adaptive Dormand–Prince 5(4) (relative tolerance 1e-10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Check {
    /// What the adaptive run found.
    pub adaptive: AdaptiveSummary,
    /// (RK4 − adaptive)/adaptive of the steady amplitude.
    pub relative_difference: f64,
    /// √(Δy² + (Δẏ/ω0)²)/D at the end: the RK4 record's error at its last point.
    pub final_state_difference: f64,
}

/// What a simulation found, beside harmonic balance.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// The RK4 record's summary (steady amplitude = mean A over the last 10 %).
    pub summary: Summary,
    /// The damping level of Eq. 11 ([`Problem::damping_level`]).
    pub level: f64,
    /// Harmonic balance's steady amplitude reached from the initial amplitude (Eq. 11, see
    /// [`reached_amplitude`]; under [`Outside::Hold`] from the start clamped to the model's
    /// domain): `None` when there is none (growth beyond the data, or unbounded).
    pub algebraic_amplitude: Option<f64>,
    /// (steady − algebraic)/algebraic; `None` when the algebraic amplitude is zero or missing.
    pub relative_difference: Option<f64>,
    /// Settling time constant τ = 1/(½ω0(ρD²/m)|dH1*/dA|A) at the algebraic amplitude, s.
    pub time_constant: Option<f64>,
    /// Whether the record settled: |drift| < [`SETTLED_DRIFT`] over at least
    /// [`SETTLED_PERIODS`] periods, in a record of at least [`SETTLED_TIME_CONSTANTS`] τ
    /// (see [`unsettled`]).
    pub settled: bool,
    /// Estimated relative bias of the steady amplitude from RK4's own numerical damping
    /// ξ_num = (ω0h)⁵/144 (its amplitude loss per step is (ω0h)⁶/144): −ξ_num·ω0·τ.
    pub rk4_bias: Option<f64>,
    /// The Dormand–Prince check, when asked for.
    pub check: Option<Check>,
    /// The amplitude range of the model's data (for a mode, of H̄), if it has one.
    pub data_range: Option<(f64, f64)>,
}

/// What can stop a study.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyError {
    /// The model, set-up or record is invalid, or the run left the data or diverged.
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    /// Harmonic balance could not be set up on the model (a defect of the inputs' checks
    /// or of the library).
    #[error(transparent)]
    Algebra(#[from] crate::Error),
}

/// Runs `problem` without keeping the record (see [`run_observed`]).
pub fn run(problem: &Problem) -> Result<Simulation, StudyError> {
    run_observed(problem, u64::MAX, |_, _, _| {})
}

/// Runs `problem`: the harmonic-balance answer for its model (on H̄ for a mode), the RK4
/// record, calling `observe(t, y, ẏ)` (s, m, m/s; y with [`Problem::noise`]) at t = 0 and
/// every `every` steps after, and the Dormand–Prince check when asked for.
pub fn run_observed(
    problem: &Problem,
    every: u64,
    mut observe: impl FnMut(f64, f64, f64),
) -> Result<Simulation, StudyError> {
    if every == 0 {
        return Err(
            SimulationError::Invalid("the record needs a sample every 1 or more steps").into(),
        );
    }
    let p = problem;
    let level = p.damping_level();
    let observer = Observer {
        every,
        observe: &mut observe,
        noise: Gaussian::new(p.extras.seed ^ NOISE_STREAM),
        sigma: p.noise * p.section.depth,
    };
    let (record, (algebraic, tau), data_range) = match (&p.model, &p.mode) {
        (Model::Envelope(e), None) => {
            let alg = algebra(e, p, level)?;
            (sectional(e, p, observer)?, alg, e.data_range())
        }
        (Model::Curve(c), None) => {
            let alg = algebra(c, p, level)?;
            (sectional(c, p, observer)?, alg, c.data_range())
        }
        (Model::Upper(u), None) => {
            let alg = algebra(u, p, level)?;
            (sectional(u, p, observer)?, alg, u.data_range())
        }
        (Model::VanDerPol(v), None) => {
            let alg = algebra(*v, p, level)?;
            (van_der_pol(*v, 1.0, p, observer)?, alg, None)
        }
        (Model::Envelope(e), Some(m)) => {
            let dist = m.shape.distribution();
            // As the bridge assessment: held below the data's smallest amplitude under the
            // hold rule, Eq. 12 as it is otherwise (or without a data range).
            let hbar = match (e.data_range(), m.hold_below_data) {
                (Some((lo, _)), true) => SpanAverage::held_below(e.clone(), lo, &dist),
                _ => SpanAverage::new(e.clone(), &dist),
            };
            let alg = algebra(&hbar, p, level)?;
            (sectional(&hbar, p, observer)?, alg, hbar.data_range())
        }
        (Model::Curve(c), Some(m)) => {
            let hbar = SpanAverage::of_curve(c.clone(), &m.shape.distribution());
            let alg = algebra(&hbar, p, level)?;
            (sectional(&hbar, p, observer)?, alg, hbar.data_range())
        }
        (Model::Upper(u), Some(m)) => {
            let hbar = SpanAverage::of_upper_envelope(u.clone(), &m.shape.distribution());
            let alg = algebra(&hbar, p, level)?;
            (sectional(&hbar, p, observer)?, alg, hbar.data_range())
        }
        (Model::VanDerPol(v), Some(m)) => {
            // The true cubic force with ε·∫φ⁴/∫φ², beside the bridge assessment's algebra
            // on the span-averaged describing function.
            let alg = algebra(SpanAverage::new(*v, &m.shape.distribution()), p, level)?;
            (van_der_pol(*v, m.shape_factor(), p, observer)?, alg, None)
        }
    };
    let (s, adaptive) = record;
    let omega = p.structure.omega;
    let check = adaptive.map(|c| Check {
        adaptive: c,
        relative_difference: (s.steady_amplitude - c.steady_amplitude) / c.steady_amplitude,
        final_state_difference: (s.y - c.y).hypot((s.v - c.v) / omega) / p.section.depth,
    });
    Ok(Simulation {
        level,
        algebraic_amplitude: algebraic,
        relative_difference: algebraic
            .filter(|&a| a > 0.0)
            .map(|a| (s.steady_amplitude - a) / a),
        time_constant: tau,
        settled: unsettled(&s, omega, tau).is_none(),
        rk4_bias: tau.map(|t| -(omega * s.dt).powi(5) / 144.0 * omega * t),
        check,
        data_range,
        summary: s,
    })
}

/// The harmonic-balance amplitude reached from the start (Eq. 11), and the settling time
/// constant there.
fn algebra<M: AeroDamping>(
    model: M,
    p: &Problem,
    level: f64,
) -> crate::Result<(Option<f64>, Option<f64>)> {
    let solver = SteadySolver::new(model)?;
    // Held at its end values outside the data, H1* makes the amplitude flow there as it
    // does at the nearer end: start the algebra from there.
    let (lo, hi) = solver.model().domain();
    let a0 = match p.settings.outside {
        Outside::Hold => p.initial_amplitude.clamp(lo, hi),
        Outside::Stop => p.initial_amplitude,
    };
    let a = reached_amplitude(&solver, level, a0);
    let tau = a.filter(|&a| a > 0.0).and_then(|a| {
        let d = p.section.depth;
        let ratio = p.air.density * d * d / p.structure.mass;
        let rate = 0.5 * p.structure.omega * ratio * solver.model().dh1(a).abs() * a;
        (rate > 0.0).then(|| 1.0 / rate)
    });
    Ok((a, tau))
}

/// The observer of a record: every `every` steps, y with measurement noise.
struct Observer<'a> {
    every: u64,
    observe: &'a mut dyn FnMut(f64, f64, f64),
    noise: Gaussian,
    sigma: f64,
}

/// The RK4 record (and the adaptive check) and what it gives back.
type Record = (Summary, Option<AdaptiveSummary>);

/// The sectional model (or a mode's, with H̄) of `model` with H4* and the forcing.
fn sectional<M: AeroDamping>(
    model: M,
    p: &Problem,
    observer: Observer,
) -> Result<Record, SimulationError> {
    let base = Sectional::new(model, &p.structure, &p.air, p.section.depth)?
        .with_stiffness(p.extras.h4)?;
    match forcing(p)? {
        None => integrate(&base.with_excitation(Quiet), p, observer),
        Some(f) => integrate(&base.with_excitation(f), p, observer),
    }
}

/// Van der Pol's true force, its cubic term scaled by the mode shape factor `shape`.
fn van_der_pol(
    model: VanDerPol,
    shape: f64,
    p: &Problem,
    observer: Observer,
) -> Result<Record, SimulationError> {
    let base = VanDerPolDeck::new(model, &p.structure, &p.air, p.section.depth)?
        .with_mode_shape_factor(shape)?
        .with_stiffness(p.extras.h4)?;
    match forcing(p)? {
        None => integrate(&base.with_excitation(Quiet), p, observer),
        Some(f) => integrate(&base.with_excitation(f), p, observer),
    }
}

/// The lift and buffeting of Eq. 5, or `None` without either.
fn forcing(p: &Problem) -> Result<Option<Forcing>, SimulationError> {
    let x = &p.extras;
    if x.lift.is_none() && x.buffeting.is_none() {
        return Ok(None);
    }
    let Some(u) = x.wind_speed else {
        return Err(SimulationError::Invalid(
            "the forcing of Eq. 5 scales with ρU²D: it needs the wind speed U",
        ));
    };
    let (d, s) = (p.section.depth, &p.structure);
    let mut f = Forcing::new(p.air.density, u, d, s.mass);
    if let Some(lift) = x.lift {
        let Some(st) = p.section.strouhal else {
            return Err(SimulationError::Invalid(
                "the lift's frequency ω_s = 2π St U/D needs the section's Strouhal number",
            ));
        };
        f.lift = Some(Lift {
            coefficient: lift.coefficient,
            omega: std::f64::consts::TAU * st * u / d,
            phase: lift.phase,
        });
    }
    if let Some(b) = x.buffeting {
        let period = std::f64::consts::TAU / s.omega;
        let tau = b.correlation_time;
        let interval = (tau / 10.0).min(period / 32.0).max(p.settings.dt);
        f.buffeting = Some(Buffeting::generate(
            b.rms,
            tau,
            interval,
            p.settings.duration,
            x.seed,
        )?);
    }
    Ok(Some(f))
}

/// The RK4 record of `system` from A0 at rest, observed, then the adaptive check.
fn integrate<S: Oscillator>(
    system: &S,
    p: &Problem,
    mut o: Observer,
) -> Result<Record, SimulationError> {
    let y0 = p.initial_amplitude * p.section.depth;
    let mut next = 0u64;
    let summary = simulate(system, y0, 0.0, &p.settings, |i, t, y, v| {
        if i == next {
            next = next.saturating_add(o.every);
            let y = if o.sigma > 0.0 {
                y + o.sigma * o.noise.sample()
            } else {
                y
            };
            (o.observe)(t, y, v);
        }
    })?;
    if !p.check {
        return Ok((summary, None));
    }
    let tol = Tolerance {
        relative: 1e-10,
        absolute: CHECK_ABSOLUTE * p.section.depth,
    };
    let adaptive = dormand_prince(
        system,
        y0,
        0.0,
        p.settings.duration,
        tol,
        CHECK_MAX_STEPS,
        |_, _, _| {},
    )?;
    Ok((summary, Some(adaptive)))
}
