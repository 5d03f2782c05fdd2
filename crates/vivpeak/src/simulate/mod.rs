//! Time-domain simulation of vertical VIV: the independent check of the harmonic-balance
//! steady amplitudes of [`crate::response`], and the source of realistic records.
//!
//! Equations (per unit mass; y in m, A = y/D):
//! - **Sectional model** (Eq. 7/8, with the extras of Eq. 5), [`Sectional`]:
//!   ÿ + ω0 [2ξ0 − (ρD²/m) H1*(A)] ẏ + ω0² [1 − (ρD²/m) H4*] y = F_ext(t)/m, with the
//!   instantaneous amplitude A(t) = √(y² + (ẏ/ω0)²)/D, for any [`AeroDamping`] model.
//! - **Single vertical mode of a flexible deck** (Eq. 10b): the same equation for the
//!   generalised coordinate q of a mode normalised to max|φ| = 1, with H1* replaced by its
//!   span average H̄(a) = ∫H1*(a|φ|)φ² dx / ∫φ² dx and m by the mode's equivalent mass
//!   M/∫φ² dx. Build a [`Sectional`] from any `AeroDamping` that evaluates H̄ and a
//!   [`Structure`] holding the equivalent mass: nothing else changes, since
//!   A(x, t) = |φ(x)| a(t) makes the generalised force exactly ρω0D²H̄(a)q̇.
//! - **Van der Pol** (Scanlan), [`VanDerPolDeck`]: the true nonlinear force
//!   ρω0D²·h0(1 − εy²/D²)ẏ (= ρU²D·Y1(1 − εy²/D²)ẏ/U with Y1 = K h0), not its describing
//!   function; on a mode, εy²/D² becomes ε(∫φ⁴/∫φ²)q²/D².
//!
//! Integration is by classical RK4 with a fixed step ([`simulate`], [`integrate::rk4_step`]),
//! the one driver for every model, checked against an adaptive Dormand–Prince 5(4)
//! ([`integrate::dormand_prince`]). The steady amplitude of a record is the mean of A(t) over
//! its last 10 %. [`study`] runs a whole sectional or single-mode simulation (the oscillator
//! for a model, the record, the check, the harmonic-balance comparison) from typed inputs.
//!
//! **Outside a model's data.** A tabulated [`crate::aero::Curve`] gives H1* = −∞ outside its
//! amplitude range, which would make the equation meaningless. The models clamp A to the
//! model's [`AeroDamping::domain`] before evaluating H1* (so the force is always finite),
//! and the driver watches A after every step: with [`Outside::Stop`] (the default) the run
//! ends with [`SimulationError::LeftRange`] at the first step outside; with
//! [`Outside::Hold`] it goes on with H1* held at its end value and reports the time spent
//! outside in [`Summary::outside`].

pub mod excitation;
pub mod integrate;
pub mod study;
#[cfg(test)]
mod tests;

pub use excitation::{Buffeting, Excitation, Forcing, Gaussian, Lift, Quiet};
pub use integrate::{dormand_prince, rk4_step, AdaptiveSummary, Tolerance};

use crate::aero::{AeroDamping, VanDerPol};
use crate::response::SteadySolver;
use crate::section::{Air, Structure};

/// What can go wrong in a simulation. Each variant carries the numbers a user needs.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationError {
    /// A setting or parameter is out of its allowed range.
    #[error("{0}")]
    Invalid(&'static str),
    /// The amplitude left the range on which the model is defined (with [`Outside::Stop`]).
    #[error("at t = {time} s the amplitude A = {amplitude} left the model's range [{}, {}]: H1* is not known there (start inside it, or hold H1* at its end values)", .range.0, .range.1)]
    LeftRange {
        /// Time of the first state outside, s.
        time: f64,
        /// Its amplitude A = y/D.
        amplitude: f64,
        /// The model's amplitude range.
        range: (f64, f64),
    },
    /// The state stopped being finite or the amplitude exceeded [`MAX_AMPLITUDE`] depths:
    /// unbounded growth (or a step far too large).
    #[error(
        "the response diverged at t = {time} s (unbounded growth, or a time step far too large)"
    )]
    Diverged {
        /// Time of the last finite state, s.
        time: f64,
    },
}

/// Amplitudes above this many depths D count as divergence.
pub const MAX_AMPLITUDE: f64 = 1e3;

/// Most steps one fixed-step run may take.
pub const MAX_STEPS: u64 = 10_000_000_000;

/// A second-order system ÿ = f(t, y, ẏ) (per unit mass) with a vibration amplitude.
pub trait Oscillator {
    /// The acceleration ÿ (m/s²) at time `t` (s), displacement `y` (m), velocity `v` (m/s).
    fn accel(&self, t: f64, y: f64, v: f64) -> f64;

    /// The instantaneous amplitude A = √(y² + (ẏ/ω0)²)/D.
    fn amplitude(&self, y: f64, v: f64) -> f64;

    /// The natural circular frequency ω0, rad/s.
    fn omega(&self) -> f64;

    /// The amplitude range on which the model's force is known.
    fn valid_range(&self) -> (f64, f64) {
        (0.0, f64::INFINITY)
    }
}

impl<T: Oscillator + ?Sized> Oscillator for &T {
    #[inline(always)]
    fn accel(&self, t: f64, y: f64, v: f64) -> f64 {
        (**self).accel(t, y, v)
    }
    #[inline(always)]
    fn amplitude(&self, y: f64, v: f64) -> f64 {
        (**self).amplitude(y, v)
    }
    fn omega(&self) -> f64 {
        (**self).omega()
    }
    fn valid_range(&self) -> (f64, f64) {
        (**self).valid_range()
    }
}

/// The constants shared by both models, checked once.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Linear {
    omega: f64,
    inv_omega: f64,
    inv_depth: f64,
    /// 2ξ0ω0.
    c_mech: f64,
    /// (ρD²/m)ω0.
    c_aero: f64,
    /// ω0²[1 − (ρD²/m)H4*].
    stiffness: f64,
    /// ρD²/m.
    ratio: f64,
}

impl Linear {
    fn new(structure: &Structure, air: &Air, depth: f64) -> Result<Self, SimulationError> {
        let ok = |x: f64| x.is_finite() && x > 0.0;
        if !(ok(structure.mass) && ok(structure.omega) && ok(air.density) && ok(depth)) {
            return Err(SimulationError::Invalid(
                "mass, circular frequency, air density and depth must be positive and finite",
            ));
        }
        if !(structure.damping.is_finite() && structure.damping >= 0.0) {
            return Err(SimulationError::Invalid(
                "the damping ratio must be zero or positive and finite",
            ));
        }
        let w = structure.omega;
        let ratio = air.density * depth * depth / structure.mass;
        Ok(Self {
            omega: w,
            inv_omega: 1.0 / w,
            inv_depth: 1.0 / depth,
            c_mech: 2.0 * structure.damping * w,
            c_aero: ratio * w,
            stiffness: w * w,
            ratio,
        })
    }

    fn with_stiffness(mut self, h4: f64) -> Result<Self, SimulationError> {
        let k = self.omega * self.omega * (1.0 - self.ratio * h4);
        if !(h4.is_finite() && k > 0.0) {
            return Err(SimulationError::Invalid(
                "H4* must be finite and leave a positive stiffness ω0²(1 − ρD²H4*/m)",
            ));
        }
        self.stiffness = k;
        Ok(self)
    }

    #[inline(always)]
    fn amplitude(&self, y: f64, v: f64) -> f64 {
        let u = v * self.inv_omega;
        (y * y + u * u).sqrt() * self.inv_depth
    }
}

/// The sectional model (Eq. 7/8) with the stiffness and external terms of Eq. 5; with a
/// span-averaged H̄ and the equivalent mass, the single-mode flexible deck (Eq. 10b).
#[derive(Debug, Clone)]
pub struct Sectional<M, E = Quiet> {
    model: M,
    lin: Linear,
    lo: f64,
    hi: f64,
    level: f64,
    excitation: E,
}

impl<M: AeroDamping> Sectional<M, Quiet> {
    /// The section (or mode) of `structure` (m, ω0, ξ0; for a mode m is the equivalent mass)
    /// in `air`, of depth `depth`, with the aerodynamic model `model` (H1*, or H̄ for a mode).
    pub fn new(
        model: M,
        structure: &Structure,
        air: &Air,
        depth: f64,
    ) -> Result<Self, SimulationError> {
        let lin = Linear::new(structure, air, depth)?;
        let (lo, hi) = model.domain();
        if !(lo.is_finite() && lo >= 0.0 && hi >= lo) {
            return Err(SimulationError::Invalid(
                "the model's amplitude domain must be [lo, hi] with 0 <= lo <= hi",
            ));
        }
        Ok(Self {
            model,
            level: 2.0 * structure.damping / lin.ratio,
            lin,
            lo,
            hi,
            excitation: Quiet,
        })
    }
}

impl<M: AeroDamping, E: Excitation> Sectional<M, E> {
    /// The same model with a constant aerodynamic stiffness H4* (Eq. 5): the stiffness
    /// becomes ω0²[1 − (ρD²/m)H4*] (which must stay positive). A is still measured with ω0.
    pub fn with_stiffness(mut self, h4: f64) -> Result<Self, SimulationError> {
        self.lin = self.lin.with_stiffness(h4)?;
        Ok(self)
    }

    /// The same model driven by `excitation` (forcing and buffeting of Eq. 5).
    pub fn with_excitation<E2: Excitation>(self, excitation: E2) -> Sectional<M, E2> {
        Sectional {
            model: self.model,
            lin: self.lin,
            lo: self.lo,
            hi: self.hi,
            level: self.level,
            excitation,
        }
    }

    /// The aerodynamic model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The damping level 2mξ0/(ρD²) = Sc·B/(2πD) of Eq. 11.
    pub fn damping_level(&self) -> f64 {
        self.level
    }
}

impl<M: AeroDamping, E: Excitation> Oscillator for Sectional<M, E> {
    #[inline(always)]
    fn accel(&self, t: f64, y: f64, v: f64) -> f64 {
        let l = &self.lin;
        // Clamped: outside the data H1* would be −∞ (see the module doc).
        let a = l.amplitude(y, v).clamp(self.lo, self.hi);
        let h = self.model.h1(a);
        -(l.c_mech - l.c_aero * h) * v - l.stiffness * y + self.excitation.at(t)
    }
    #[inline(always)]
    fn amplitude(&self, y: f64, v: f64) -> f64 {
        self.lin.amplitude(y, v)
    }
    fn omega(&self) -> f64 {
        self.lin.omega
    }
    fn valid_range(&self) -> (f64, f64) {
        (self.lo, self.hi)
    }
}

/// Scanlan's van der Pol-type deck with its true nonlinear force
/// ρω0D²·h0(1 − ε s y²/D²)ẏ, where s = 1 for a section and s = ∫φ⁴dx/∫φ²dx for the
/// generalised coordinate of a mode with max|φ| = 1.
#[derive(Debug, Clone)]
pub struct VanDerPolDeck<E = Quiet> {
    model: VanDerPol,
    lin: Linear,
    /// h0(ρD²/m)ω0.
    c_lin: f64,
    /// ε s / D².
    c_cubic: f64,
    shape: f64,
    excitation: E,
}

impl VanDerPolDeck<Quiet> {
    /// A section of `structure` in `air`, of depth `depth`, with the van der Pol model `model`.
    pub fn new(
        model: VanDerPol,
        structure: &Structure,
        air: &Air,
        depth: f64,
    ) -> Result<Self, SimulationError> {
        let lin = Linear::new(structure, air, depth)?;
        Ok(Self {
            model,
            c_lin: model.h0 * lin.c_aero,
            c_cubic: model.epsilon * lin.inv_depth * lin.inv_depth,
            lin,
            shape: 1.0,
            excitation: Quiet,
        })
    }
}

impl<E: Excitation> VanDerPolDeck<E> {
    /// The generalised coordinate of a mode with shape factor s = ∫φ⁴dx/∫φ²dx (max|φ| = 1,
    /// so 0 < s ≤ 1; 3/4 for a sine); `structure` then holds the equivalent mass.
    pub fn with_mode_shape_factor(mut self, s: f64) -> Result<Self, SimulationError> {
        if !(s.is_finite() && s > 0.0 && s <= 1.0 + 1e-12) {
            return Err(SimulationError::Invalid(
                "the mode shape factor ∫φ⁴/∫φ² must lie in (0, 1] for max|φ| = 1",
            ));
        }
        self.c_cubic *= s / self.shape;
        self.shape = s;
        Ok(self)
    }

    /// The same deck with a constant aerodynamic stiffness H4* (Eq. 5).
    pub fn with_stiffness(mut self, h4: f64) -> Result<Self, SimulationError> {
        self.lin = self.lin.with_stiffness(h4)?;
        Ok(self)
    }

    /// The same deck driven by `excitation`.
    pub fn with_excitation<E2: Excitation>(self, excitation: E2) -> VanDerPolDeck<E2> {
        VanDerPolDeck {
            model: self.model,
            lin: self.lin,
            c_lin: self.c_lin,
            c_cubic: self.c_cubic,
            shape: self.shape,
            excitation,
        }
    }

    /// The model.
    pub fn model(&self) -> &VanDerPol {
        &self.model
    }
}

impl<E: Excitation> Oscillator for VanDerPolDeck<E> {
    #[inline(always)]
    fn accel(&self, t: f64, y: f64, v: f64) -> f64 {
        let l = &self.lin;
        -(l.c_mech - self.c_lin * (1.0 - self.c_cubic * y * y)) * v - l.stiffness * y
            + self.excitation.at(t)
    }
    #[inline(always)]
    fn amplitude(&self, y: f64, v: f64) -> f64 {
        self.lin.amplitude(y, v)
    }
    fn omega(&self) -> f64 {
        self.lin.omega
    }
}

/// What to do when the amplitude leaves the model's range (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Outside {
    /// End the run with [`SimulationError::LeftRange`].
    #[default]
    Stop,
    /// Go on with H1* held at its value at the nearer end of the range, and report it.
    Hold,
}

/// Settings of a fixed-step run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Requested step, s; the run uses duration / ⌈duration / dt⌉, so that it ends exactly
    /// at `duration`.
    pub dt: f64,
    /// Length of the record, s.
    pub duration: f64,
    /// Behaviour outside the model's amplitude range.
    pub outside: Outside,
}

impl Settings {
    /// `duration` s with `steps_per_period` RK4 steps per natural period 2π/ω0.
    pub fn per_period(omega: f64, steps_per_period: f64, duration: f64) -> Self {
        Self {
            dt: std::f64::consts::TAU / omega / steps_per_period,
            duration,
            outside: Outside::Stop,
        }
    }
}

/// Time spent outside the model's amplitude range under [`Outside::Hold`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Excursion {
    /// Time of the first step outside, s.
    pub first_time: f64,
    /// Amplitude A there.
    pub first_amplitude: f64,
    /// Total time outside, s.
    pub time_outside: f64,
}

/// What a fixed-step run found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// Mean of A(t) = √(y² + (ẏ/ω0)²)/D over the last 10 % of the steps.
    pub steady_amplitude: f64,
    /// Relative change of the mean amplitude between the two halves of the last 10 %:
    /// far from zero, the record had not settled.
    pub drift: f64,
    /// RK4 steps taken.
    pub steps: u64,
    /// The step used, s.
    pub dt: f64,
    /// The record's length, s.
    pub duration: f64,
    /// A at the end.
    pub final_amplitude: f64,
    /// Largest A of the record.
    pub max_amplitude: f64,
    /// Final displacement, m.
    pub y: f64,
    /// Final velocity, m/s.
    pub v: f64,
    /// Time outside the model's range, if any (only with [`Outside::Hold`]).
    pub outside: Option<Excursion>,
}

/// Integrates `system` from y = `y0`, ẏ = `v0` at t = 0 with fixed-step RK4, calling
/// `observe(step, t, y, ẏ)` at step 0 and after every step (a no-op closure costs nothing).
///
/// A section growing from rest (A = 0.001) settles at the harmonic-balance amplitude of
/// Eq. 11, here the closed form of a one-term Eq. 12:
///
/// ```
/// use vivpeak::aero::{Envelope, Term};
/// use vivpeak::section::{Air, Structure};
/// use vivpeak::simulate::{simulate, Sectional, Settings};
///
/// let env = Envelope::new(-0.5, vec![Term { p: 30.0, c: 0.015 }])?;
/// let (structure, air, depth) = (Structure::new(7.3, 49.5, 0.003)?, Air::new(1.22)?, 0.075);
/// let deck = Sectional::new(&env, &structure, &air, depth).unwrap();
/// let settings = Settings::per_period(49.5, 64.0, 200.0); // 64 steps a period, 200 s
/// let run = simulate(&deck, 0.001 * depth, 0.0, &settings, |_, _, _, _| {}).unwrap();
/// let level = 2.0 * 7.3 * 0.003 / (1.22 * depth * depth); // 2mξ0/(ρD²)
/// let closed = -0.015 * ((level + 0.5) / 30.0).ln();
/// assert!((run.steady_amplitude / closed - 1.0).abs() < 1e-3);
/// # Ok::<(), vivpeak::Error>(())
/// ```
pub fn simulate<S: Oscillator>(
    system: &S,
    y0: f64,
    v0: f64,
    settings: &Settings,
    mut observe: impl FnMut(u64, f64, f64, f64),
) -> Result<Summary, SimulationError> {
    let Settings {
        dt,
        duration,
        outside,
    } = *settings;
    if !(duration.is_finite() && duration > 0.0) {
        return Err(SimulationError::Invalid(
            "duration must be positive and finite",
        ));
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(SimulationError::Invalid(
            "time step must be positive and finite",
        ));
    }
    if !(y0.is_finite() && v0.is_finite()) {
        return Err(SimulationError::Invalid("initial state must be finite"));
    }
    let steps_f = (duration / dt).ceil();
    if steps_f > MAX_STEPS as f64 {
        return Err(SimulationError::Invalid(
            "more than 10 billion steps: lengthen the step or shorten the record",
        ));
    }
    let n = (steps_f as u64).max(10);
    let h = duration / n as f64;
    let (lo, hi) = system.valid_range();
    let (mut y, mut v) = (y0, v0);
    let a0 = system.amplitude(y, v);
    let mut excursion: Option<Excursion> = None;
    // One comparison pair per step on the fast path; the rare cases are sorted out here.
    let fast_hi = hi.min(MAX_AMPLITUDE);
    let mut check = |i: u64, a: f64| -> Result<(), SimulationError> {
        let time = i as f64 * h;
        if a.is_nan() || a > MAX_AMPLITUDE {
            return Err(SimulationError::Diverged { time });
        }
        if a >= lo && a <= hi {
            return Ok(());
        }
        match outside {
            Outside::Stop => Err(SimulationError::LeftRange {
                time,
                amplitude: a,
                range: (lo, hi),
            }),
            Outside::Hold => {
                let e = excursion.get_or_insert(Excursion {
                    first_time: time,
                    first_amplitude: a,
                    time_outside: 0.0,
                });
                e.time_outside += h;
                Ok(())
            }
        }
    };
    if !(a0 >= lo && a0 <= fast_hi) {
        check(0, a0)?;
    }
    observe(0, 0.0, y, v);
    let mut window = Window::new(n, a0);
    for i in 1..=n {
        let t = (i - 1) as f64 * h;
        (y, v) = rk4_step(system, t, y, v, h);
        let a = system.amplitude(y, v);
        if !(a >= lo && a <= fast_hi) {
            check(i, a)?;
        }
        window.add(i, a);
        observe(i, i as f64 * h, y, v);
    }
    Ok(window.summary(h, duration, (y, v), excursion))
}

/// The statistics of a record that make its [`Summary`]: the largest amplitude, and the
/// sums of A over the two halves of the last 10 % of the `n` steps.
#[derive(Debug, Clone, Copy)]
struct Window {
    n: u64,
    /// Steps after `start` are in the window; after `half`, in its second half.
    start: u64,
    half: u64,
    sum1: f64,
    sum2: f64,
    max: f64,
    last: f64,
}

impl Window {
    /// The window of a run of `n` ≥ 10 steps starting at amplitude `a0`.
    fn new(n: u64, a0: f64) -> Self {
        let width = (n / 10).max(2);
        Self {
            n,
            start: n - width,
            half: n - width / 2,
            sum1: 0.0,
            sum2: 0.0,
            max: a0,
            last: a0,
        }
    }

    /// Takes the amplitude `a` after step `i` (1 ..= n).
    #[inline(always)]
    fn add(&mut self, i: u64, a: f64) {
        self.max = self.max.max(a);
        self.last = a;
        if i > self.start {
            if i > self.half {
                self.sum2 += a;
            } else {
                self.sum1 += a;
            }
        }
    }

    /// The summary of the run, of step `h` and length `duration`, ending at `(y, v)`.
    fn summary(
        self,
        h: f64,
        duration: f64,
        (y, v): (f64, f64),
        outside: Option<Excursion>,
    ) -> Summary {
        let (n1, n2) = ((self.half - self.start) as f64, (self.n - self.half) as f64);
        let mean = (self.sum1 + self.sum2) / (n1 + n2);
        let drift = if mean > 0.0 {
            (self.sum2 / n2 - self.sum1 / n1) / mean
        } else {
            0.0
        };
        Summary {
            steady_amplitude: mean,
            drift,
            steps: self.n,
            dt: h,
            duration,
            final_amplitude: self.last,
            max_amplitude: self.max,
            y,
            v,
            outside,
        }
    }
}

/// One sample of a record: time (s), displacement (m), velocity (m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// t, s.
    pub t: f64,
    /// y, m (with measurement noise when asked for).
    pub y: f64,
    /// ẏ, m/s.
    pub v: f64,
}

/// Like [`simulate`], but keeps every `every`-th state as a record, with Gaussian
/// measurement noise of standard deviation `noise` (m) added to the displacement (a
/// displacement sensor's noise; the velocity is the model's). The noise stream is seeded
/// by `seed`; the summary is of the noise-free motion.
pub fn record<S: Oscillator>(
    system: &S,
    y0: f64,
    v0: f64,
    settings: &Settings,
    every: u64,
    noise: f64,
    seed: u64,
) -> Result<(Summary, Vec<Sample>), SimulationError> {
    if every == 0 {
        return Err(SimulationError::Invalid(
            "the record needs a sample every 1 or more steps",
        ));
    }
    if !(noise.is_finite() && noise >= 0.0) {
        return Err(SimulationError::Invalid(
            "measurement noise must be zero or positive and finite",
        ));
    }
    let n = (settings.duration / settings.dt).ceil();
    if n / every as f64 > 1e8 {
        return Err(SimulationError::Invalid(
            "the record would hold more than 100 million samples: sample less often",
        ));
    }
    let mut out = Vec::with_capacity((n / every as f64) as usize + 2);
    let mut g = Gaussian::new(seed);
    let summary = simulate(system, y0, v0, settings, |i, t, y, v| {
        if i % every == 0 {
            let y = if noise > 0.0 {
                y + noise * g.sample()
            } else {
                y
            };
            out.push(Sample { t, y, v });
        }
    })?;
    Ok((summary, out))
}

/// The steady amplitude that harmonic balance predicts a free vibration started at
/// amplitude `a0` reaches, at damping level `level` (Eq. 11): the amplitude flows up while
/// H1*(A) > level and down while H1*(A) < level (dA/dt = ½ω0(ρD²/m)[H1*(A) − level]·A to first
/// order), so it stops at the nearest root in the direction of the flow — or at rest.
/// `None` when there is no such root (growth beyond the model's data or without bound),
/// or when `a0` lies outside the model's domain.
pub fn reached_amplitude<M: AeroDamping>(
    solver: &SteadySolver<M>,
    level: f64,
    a0: f64,
) -> Option<f64> {
    let model = solver.model();
    let (lo, hi) = model.domain();
    if !(a0 >= lo && a0 <= hi) {
        return None;
    }
    let g = model.h1(a0) - level;
    let states = solver.steady_states(level);
    if g > 0.0 {
        states.states.iter().map(|s| s.amplitude).find(|&a| a > a0)
    } else if g < 0.0 {
        Some(
            states
                .states
                .iter()
                .map(|s| s.amplitude)
                .rev()
                .find(|&a| a < a0)
                .unwrap_or(0.0),
        )
    } else {
        Some(a0)
    }
}
