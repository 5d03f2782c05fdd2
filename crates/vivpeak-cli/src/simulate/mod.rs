//! `vivpeak simulate`: the `[simulate]` table of a case file, and the job that integrates it
//! in time (library [`vivpeak::simulate`]) and sets the record's steady amplitude beside the
//! harmonic-balance one.
//!
//! The keys are a contract shared with other tools: add, never rename. Contract keys:
//! `scruton` (or `mode` + `damping`), `mass`, `omega` (or `frequency`), `initial_amplitude`,
//! `duration`. Optional: `dt`, `model`, `outside`, `output_interval`, `noise`, `lift`,
//! `lift_phase`, `wind_speed`, `ur`, `h4`, `buffeting`, `buffeting_time`, `seed`, `check`,
//! `kernel`.

use crate::case::Case;
use crate::diag::{InputError, Source};
use crate::run::Models;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use toml::Spanned;
use vivpeak::aero::{AeroDamping, Curve, UpperEnvelope, VanDerPol};
use vivpeak::response::SteadySolver;
use vivpeak::section::{damping_for_scruton, Air, Section, Structure};
use vivpeak::simulate::{
    dormand_prince, reached_amplitude, simulate, simulate_tabulated, AdaptiveSummary, Buffeting,
    CachedEnvelope, Excitation, Forcing, Gaussian, Lift, Oscillator, Outside, Quiet, Sectional,
    Settings, SimulationError, Summary, TabulatedEnvelope, Tolerance, VanDerPolDeck,
};

/// Default RK4 steps per natural period (ω0h = 0.098: RK4's numerical damping ≈ 10⁻⁸, far
/// below any structural damping).
pub const STEPS_PER_PERIOD: f64 = 64.0;
/// Coarsest step accepted: RK4 needs ω0h ≤ 2.8 for stability and much less for accuracy.
pub const MIN_STEPS_PER_PERIOD: f64 = 8.0;
/// Most RK4 steps one `vivpeak simulate` may take.
pub const MAX_STEPS: f64 = 2e9;
/// Most rows of a series file.
pub const MAX_ROWS: f64 = 2e7;
/// Relative drift of the mean amplitude over the last 10 % above which a record is "not settled".
pub const SETTLED_DRIFT: f64 = 1e-3;

#[path = "simulate_mode.rs"]
pub mod mode;

/// `[simulate]` as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSimulate {
    scruton: Option<Spanned<toml::Value>>,
    mode: Option<Spanned<toml::Value>>,
    damping: Option<Spanned<toml::Value>>,
    mass: Option<Spanned<toml::Value>>,
    omega: Option<Spanned<toml::Value>>,
    frequency: Option<Spanned<toml::Value>>,
    initial_amplitude: Spanned<toml::Value>,
    duration: Spanned<toml::Value>,
    dt: Option<Spanned<toml::Value>>,
    model: Option<Spanned<toml::Value>>,
    outside: Option<Spanned<toml::Value>>,
    output_interval: Option<Spanned<toml::Value>>,
    noise: Option<Spanned<toml::Value>>,
    lift: Option<Spanned<toml::Value>>,
    lift_phase: Option<Spanned<toml::Value>>,
    wind_speed: Option<Spanned<toml::Value>>,
    ur: Option<Spanned<toml::Value>>,
    h4: Option<Spanned<toml::Value>>,
    buffeting: Option<Spanned<toml::Value>>,
    buffeting_time: Option<Spanned<toml::Value>>,
    seed: Option<Spanned<toml::Value>>,
    check: Option<Spanned<toml::Value>>,
    kernel: Option<Spanned<toml::Value>>,
}

/// How the Eq. 12 envelope is evaluated in the time integration (`kernel`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KernelChoice {
    /// `"auto"` (default): the tabulated kernel when the model is the envelope and its
    /// table's error is below 1e-9 of the H1* scale, else the exact model.
    Auto,
    /// `"tabulated"`: the tabulated kernel, or an error when it does not apply.
    Tabulated,
    /// `"exact"`: the model as it is (for the envelope, its exponentials to rounding).
    Exact,
}

/// Which aerodynamic model drives the simulation (`model`).
#[derive(Debug, Clone, PartialEq)]
pub enum ModelChoice {
    /// The case's default: the envelope if it has one, else van der Pol.
    Default,
    /// The Eq. 12 envelope (`"envelope"`).
    Envelope,
    /// Van der Pol with its true nonlinear force (`"vdp"`).
    VanDerPol,
    /// One curve of the case's family (`"ur:8.14"`).
    Curve(f64),
    /// The exact upper boundary of the case's family, H1*max(A) of Eq. 9 (`"upper"`).
    Upper,
}

/// A validated `[simulate]` table (sectional; a mode is refused until bridge modes exist).
#[derive(Debug, Clone)]
pub struct SimulateSpec {
    /// Scruton number Sc = 4πmξ0/(ρBD).
    pub scruton: f64,
    /// Mass per unit span m, kg/m.
    pub mass: f64,
    /// Natural circular frequency ω0, rad/s.
    pub omega: f64,
    /// Damping ratio ξ0 from Sc.
    pub damping: f64,
    /// A = y/D at t = 0 (ẏ = 0).
    pub initial_amplitude: f64,
    /// Record length, s.
    pub duration: f64,
    /// RK4 step, s.
    pub dt: f64,
    /// The model asked for.
    pub model: ModelChoice,
    /// `file: line N: [simulate] model` (or the table), for errors found when the model is built.
    pub model_at: String,
    /// Behaviour outside the model's amplitude range.
    pub outside: Outside,
    /// Time between rows of the series file, s.
    pub output_interval: f64,
    /// Measurement noise on y, as a standard deviation in A = y/D.
    pub noise: f64,
    /// Forcing coefficient C_L and phase θ (Eq. 5).
    pub lift: Option<(f64, f64)>,
    /// Strouhal number for the forcing frequency ω_s = 2π St U/D.
    pub strouhal: Option<f64>,
    /// Mean wind speed U (m/s), when needed and known (`wind_speed`, or `ur` × f0 D).
    pub wind_speed: Option<f64>,
    /// Aerodynamic stiffness H4* (Eq. 5), constant.
    pub h4: f64,
    /// Buffeting RMS coefficient and correlation time (s).
    pub buffeting: Option<(f64, f64)>,
    /// Seed of the random numbers (buffeting, noise).
    pub seed: u64,
    /// Check the RK4 record against an adaptive Dormand–Prince 5(4) run (`check = true`).
    pub check: bool,
    /// How Eq. 12 is evaluated (`kernel`).
    pub kernel: KernelChoice,
    /// `file: line N: [simulate] kernel` (or the table), for errors found when it is used.
    pub kernel_at: String,
    /// Air density, kg/m³.
    pub density: f64,
    /// Depth D, m.
    pub depth: f64,
    /// The `[bridge]` mode simulated (Eq. 10b), or `None` for a section.
    pub mode: Option<mode::SimMode>,
}

fn number(src: &Source, v: &Spanned<toml::Value>, key: &str) -> Result<f64, InputError> {
    match v.get_ref() {
        toml::Value::Float(f) if f.is_finite() => Ok(*f),
        toml::Value::Integer(i) => Ok(*i as f64),
        other => Err(src.error(
            Some(v.span()),
            key,
            format!("must be a finite number, got {other}"),
        )),
    }
}

fn check(
    src: &Source,
    v: &Spanned<toml::Value>,
    key: &str,
    ok: impl Fn(f64) -> bool,
    need: &str,
) -> Result<f64, InputError> {
    let x = number(src, v, key)?;
    if ok(x) {
        Ok(x)
    } else {
        Err(src.error(Some(v.span()), key, format!("{need}, got {x}")))
    }
}

fn text<'a>(src: &Source, v: &'a Spanned<toml::Value>, key: &str) -> Result<&'a str, InputError> {
    v.get_ref().as_str().ok_or_else(|| {
        src.error(
            Some(v.span()),
            key,
            format!("must be a string, got {}", v.get_ref()),
        )
    })
}

/// Validates `[simulate]` (`raw`) of a case whose air and section are known.
pub fn validate(
    src: &Source,
    raw: &RawSimulate,
    air: &Air,
    section: &Section,
    bridge: Option<&crate::bridge::Bridge>,
) -> Result<SimulateSpec, InputError> {
    let key = |k: &str| format!("[simulate] {k}");
    let positive = |v: &Spanned<toml::Value>, k: &str| {
        check(src, v, &key(k), |x| x > 0.0, "must be a positive number")
    };
    let non_negative = |v: &Spanned<toml::Value>, k: &str| {
        check(src, v, &key(k), |x| x >= 0.0, "must be zero or positive")
    };
    // Sectional (scruton) or one mode of the bridge (mode + damping).
    let scruton = match (&raw.scruton, &raw.mode, &raw.damping) {
        (Some(sc), None, None) => positive(sc, "scruton")?,
        (Some(sc), Some(_), _) | (Some(sc), _, Some(_)) => {
            return Err(src.error(
                Some(sc.span()),
                &key("scruton"),
                "give either scruton (a section) or mode and damping (a bridge mode), not both",
            ))
        }
        (None, Some(_), _) => return mode::validate_mode(src, raw, air, section, bridge),
        (None, None, Some(d)) => {
            return Err(src.error(
                Some(d.span()),
                &key("damping"),
                "damping goes with `mode`; for a section give `scruton` instead",
            ))
        }
        (None, None, None) => {
            return Err(src.error(
                None,
                "[simulate]",
                "missing key `scruton` (a section) or `mode` and `damping` (a bridge mode)",
            ))
        }
    };
    let mass = match &raw.mass {
        Some(m) => positive(m, "mass")?,
        None => return Err(src.error(None, "[simulate]", "missing key `mass` (kg/m)")),
    };
    let omega = match (&raw.omega, &raw.frequency) {
        (Some(w), None) => positive(w, "omega")?,
        (None, Some(f)) => positive(f, "frequency")? * std::f64::consts::TAU,
        (Some(w), Some(_)) => {
            return Err(src.error(
                Some(w.span()),
                &key("omega"),
                "give either omega (rad/s) or frequency (Hz), not both",
            ))
        }
        (None, None) => {
            return Err(src.error(
                None,
                "[simulate]",
                "missing key `omega` (rad/s) or `frequency` (Hz)",
            ))
        }
    };
    let period = std::f64::consts::TAU / omega;
    let initial_amplitude = check(
        src,
        &raw.initial_amplitude,
        &key("initial_amplitude"),
        |x| x > 0.0 && x <= 10.0,
        "must be an amplitude A = y/D above 0 (exact rest stays at rest) and at most 10",
    )?;
    let duration = positive(&raw.duration, "duration")?;
    let dt = match &raw.dt {
        None => period / STEPS_PER_PERIOD,
        Some(v) => {
            let dt = positive(v, "dt")?;
            if dt > period / MIN_STEPS_PER_PERIOD {
                return Err(src.error(
                    Some(v.span()),
                    &key("dt"),
                    format!(
                        "{dt} s is too coarse: RK4 needs at least {MIN_STEPS_PER_PERIOD} steps per natural period (2π/ω0 = {period:.6} s), i.e. dt <= {:.6} s (default {:.6} s)",
                        period / MIN_STEPS_PER_PERIOD,
                        period / STEPS_PER_PERIOD
                    ),
                ));
            }
            dt
        }
    };
    let model_at = match &raw.model {
        Some(m) => src.error(Some(m.span()), &key("model"), "").0,
        None => src.error(None, "[simulate]", "").0,
    };
    let model_at = model_at.trim_end_matches(": ").to_string();
    let model = match &raw.model {
        None => ModelChoice::Default,
        Some(m) => {
            let s = text(src, m, &key("model"))?.trim();
            match s {
                "envelope" => ModelChoice::Envelope,
                "vdp" => ModelChoice::VanDerPol,
                "upper" => ModelChoice::Upper,
                _ => match s.strip_prefix("ur:").map(|u| u.trim().parse::<f64>()) {
                    Some(Ok(u)) if u.is_finite() && u > 0.0 => ModelChoice::Curve(u),
                    _ => {
                        return Err(src.error(
                            Some(m.span()),
                            &key("model"),
                            format!("must be \"envelope\", \"vdp\", \"upper\" (the family's upper boundary) or \"ur:<reduced speed of a family curve>\" (e.g. \"ur:8.14\"), got \"{s}\""),
                        ))
                    }
                },
            }
        }
    };
    let outside = match &raw.outside {
        None => Outside::Stop,
        Some(v) => match text(src, v, &key("outside"))? {
            "stop" => Outside::Stop,
            "hold" => Outside::Hold,
            other => {
                return Err(src.error(
                    Some(v.span()),
                    &key("outside"),
                    format!("must be \"stop\" or \"hold\", got \"{other}\""),
                ))
            }
        },
    };
    let output_interval = match &raw.output_interval {
        None => dt,
        Some(v) => {
            let x = positive(v, "output_interval")?;
            if x < dt * (1.0 - 1e-9) {
                return Err(src.error(
                    Some(v.span()),
                    &key("output_interval"),
                    format!("{x} s is shorter than the time step dt = {dt:.6} s"),
                ));
            }
            x
        }
    };
    // A whole number of steps between rows: shorten the step to fit the interval.
    let dt = output_interval / (output_interval / dt * (1.0 - 1e-12)).ceil().max(1.0);
    let steps = (duration / dt).ceil();
    if steps > MAX_STEPS {
        return Err(src.error(
            Some(raw.duration.span()),
            &key("duration"),
            format!("{duration} s at dt = {dt:.3e} s needs {steps:.3e} steps, more than the {MAX_STEPS:.0e} allowed: shorten the record or lengthen dt"),
        ));
    }
    let rows = duration / output_interval;
    // Without output_interval the row count matters only with --out (checked by `run`).
    if raw.output_interval.is_some() && rows > MAX_ROWS {
        return Err(src.error(
            raw.output_interval.as_ref().map(|v| v.span()),
            &key("output_interval"),
            format!("the series would have {rows:.3e} rows, more than {MAX_ROWS:.0e}: set a longer output_interval (s)"),
        ));
    }
    let noise = raw
        .noise
        .as_ref()
        .map(|v| non_negative(v, "noise"))
        .transpose()?
        .unwrap_or(0.0);
    let lift = match (&raw.lift, &raw.lift_phase) {
        (Some(c), p) => Some((
            number(src, c, &key("lift"))?,
            p.as_ref()
                .map(|p| number(src, p, &key("lift_phase")))
                .transpose()?
                .unwrap_or(0.0),
        )),
        (None, Some(p)) => {
            return Err(src.error(
                Some(p.span()),
                &key("lift_phase"),
                "goes with `lift` (the forcing coefficient C_L of Eq. 5)",
            ))
        }
        (None, None) => None,
    };
    let h4 = raw
        .h4
        .as_ref()
        .map(|v| number(src, v, &key("h4")))
        .transpose()?
        .unwrap_or(0.0);
    let ratio = air.density * section.depth * section.depth / mass;
    if 1.0 - ratio * h4 <= 0.0 {
        return Err(src.error(
            raw.h4.as_ref().map(|v| v.span()),
            &key("h4"),
            format!("H4* = {h4} leaves no stiffness: ω0²(1 − ρD²H4*/m) must stay positive, i.e. H4* < {:.4}", 1.0 / ratio),
        ));
    }
    let buffeting = match (&raw.buffeting, &raw.buffeting_time) {
        (Some(b), Some(t)) => Some((
            non_negative(b, "buffeting")?,
            positive(t, "buffeting_time")?,
        )),
        (Some(b), None) => {
            return Err(src.error(
                Some(b.span()),
                &key("buffeting"),
                "needs `buffeting_time`, the correlation time (s) of the random force",
            ))
        }
        (None, Some(t)) => {
            return Err(src.error(
                Some(t.span()),
                &key("buffeting_time"),
                "goes with `buffeting` (the RMS of the random force coefficient)",
            ))
        }
        (None, None) => None,
    };
    let f0 = omega / std::f64::consts::TAU;
    let wind_speed = match (&raw.wind_speed, &raw.ur) {
        (Some(u), None) => Some(positive(u, "wind_speed")?),
        (None, Some(r)) => Some(section.wind_speed(positive(r, "ur")?, f0)),
        (Some(u), Some(_)) => {
            return Err(src.error(
                Some(u.span()),
                &key("wind_speed"),
                "give either wind_speed (m/s) or ur, not both",
            ))
        }
        (None, None) => match model {
            ModelChoice::Curve(ur) => Some(section.wind_speed(ur, f0)),
            _ => None,
        },
    };
    let forced = lift.is_some() || buffeting.is_some();
    if forced && wind_speed.is_none() {
        let at = raw
            .lift
            .as_ref()
            .or(raw.buffeting.as_ref())
            .map(|v| v.span());
        return Err(src.error(
            at,
            &key(if lift.is_some() { "lift" } else { "buffeting" }),
            "the forcing of Eq. 5 scales with ρU²D: give `wind_speed` (m/s) or `ur` (or a model \"ur:<Ur>\")",
        ));
    }
    if lift.is_some() && section.strouhal.is_none() {
        return Err(src.error(
            raw.lift.as_ref().map(|v| v.span()),
            &key("lift"),
            "the forcing frequency ω_s = 2π St U/D needs `strouhal` in [section]",
        ));
    }
    let seed = match &raw.seed {
        None => 0,
        Some(v) => match v.get_ref() {
            toml::Value::Integer(i) if *i >= 0 => *i as u64,
            other => {
                return Err(src.error(
                    Some(v.span()),
                    &key("seed"),
                    format!("must be a whole number, zero or positive, got {other}"),
                ))
            }
        },
    };
    let check = match &raw.check {
        None => false,
        Some(v) => v.get_ref().as_bool().ok_or_else(|| {
            src.error(
                Some(v.span()),
                &key("check"),
                format!("must be true or false, got {}", v.get_ref()),
            )
        })?,
    };
    let kernel = match &raw.kernel {
        None => KernelChoice::Auto,
        Some(v) => match text(src, v, &key("kernel"))?.trim() {
            "auto" => KernelChoice::Auto,
            "tabulated" => KernelChoice::Tabulated,
            "exact" => KernelChoice::Exact,
            other => {
                return Err(src.error(
                    Some(v.span()),
                    &key("kernel"),
                    format!("must be \"auto\", \"tabulated\" (Eq. 12 from a table in A², the fast path) or \"exact\", got \"{other}\""),
                ))
            }
        },
    };
    let kernel_at = match &raw.kernel {
        Some(k) => src.error(Some(k.span()), &key("kernel"), "").0,
        None => src.error(None, "[simulate]", "").0,
    };
    let kernel_at = kernel_at.trim_end_matches(": ").to_string();
    let damping = damping_for_scruton(scruton, mass, air, section);
    if damping >= 1.0 {
        return Err(src.error(
            raw.scruton.as_ref().map(|v| v.span()),
            &key("scruton"),
            format!("Sc = {scruton} at m = {mass} kg/m means a damping ratio ξ0 = {damping:.3} >= 1: check scruton and mass"),
        ));
    }
    Ok(SimulateSpec {
        scruton,
        mass,
        omega,
        damping,
        initial_amplitude,
        duration,
        dt,
        model,
        model_at,
        outside,
        output_interval,
        noise,
        lift,
        strouhal: section.strouhal,
        wind_speed,
        h4,
        buffeting,
        seed,
        check,
        kernel,
        kernel_at,
        density: air.density,
        depth: section.depth,
        mode: None,
    })
}

/// Where the amplitude left the model's range (under `outside = "hold"`).
#[derive(Debug, Clone, Serialize)]
pub struct OutsideJson {
    /// Time of the first step outside, s.
    pub first_time: f64,
    /// A there.
    pub first_amplitude: f64,
    /// Total time outside, s.
    pub time_outside: f64,
}

/// What `vivpeak simulate` computes (`"simulation"` in the JSON).
#[derive(Debug, Clone, Serialize)]
pub struct SimulationJson {
    /// Mean A over the last 10 % of the record.
    pub steady_amplitude: f64,
    /// RK4 steps taken.
    pub steps: u64,
    /// Record length, s.
    pub duration: f64,
    /// RK4 step used, s.
    pub dt: f64,
    /// "envelope", "vdp" or "ur:<Ur>".
    pub model: String,
    /// How the model was evaluated: "tabulated" (Eq. 12 from its table in A², the fast
    /// single-trajectory kernel) or "exact".
    pub kernel: String,
    /// With "tabulated", the table's largest error found, relative to the H1* scale
    /// |P0| + Σ|P_i|; else null.
    pub table_error: Option<f64>,
    /// Harmonic balance's steady amplitude reached from the initial amplitude (Eq. 11):
    /// null when there is none (growth beyond the data, or unbounded).
    pub algebraic_amplitude: Option<f64>,
    /// (steady − algebraic)/algebraic; null when either is zero or missing.
    pub relative_difference: Option<f64>,
    /// Relative change of the mean amplitude between the halves of the last 10 %.
    pub drift: f64,
    /// |drift| below 1e-3.
    pub settled: bool,
    /// Settling time constant 1/(½ω0(ρD²/m)|dH1*/dA|A) at the algebraic amplitude, s.
    pub time_constant: Option<f64>,
    /// Estimated relative bias of the record's steady amplitude from RK4's own numerical
    /// damping ξ_num = (ω0h)⁵/144 (its amplitude loss per step is (ω0h)⁶/144): −ξ_num·ω0·τ.
    pub rk4_bias: Option<f64>,
    /// A at t = 0.
    pub initial_amplitude: f64,
    /// A at the end.
    pub final_amplitude: f64,
    /// Largest A of the record.
    pub max_amplitude: f64,
    /// Sc.
    pub scruton: f64,
    /// ξ0.
    pub damping: f64,
    /// The damping level Sc·B/(2πD) (Eq. 11).
    pub level: f64,
    /// m, kg/m.
    pub mass: f64,
    /// ω0, rad/s.
    pub omega: f64,
    /// Time outside the model's range, if any.
    pub outside: Option<OutsideJson>,
    /// Whether forcing, buffeting, H4* or noise were on (the algebraic amplitude has none).
    pub extras: bool,
    /// Seed of the random numbers.
    pub seed: u64,
    /// The series file written, if any.
    pub series: Option<String>,
    /// Rows in it.
    pub samples: Option<u64>,
    /// The adaptive Dormand–Prince check of the record (`check = true`), else null.
    pub check: Option<CheckJson>,
    /// The `[bridge]` mode simulated (Eq. 10b: A is the antinode amplitude over D, mass
    /// and omega are the mode's), or null for a section.
    pub mode: Option<String>,
}

/// The same record by adaptive Dormand–Prince 5(4) (relative tolerance 1e-10).
#[derive(Debug, Clone, Serialize)]
pub struct CheckJson {
    /// Its steady amplitude (time average of A over the last 10 %).
    pub steady_amplitude: f64,
    /// (RK4 − adaptive)/adaptive of the steady amplitude.
    pub relative_difference: f64,
    /// √(Δy² + (Δẏ/ω0)²)/D at the end: the RK4 record's error at its last point.
    pub final_state_difference: f64,
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps.
    pub rejected: u64,
}

/// The report of `vivpeak simulate` (the JSON contract: add keys, never rename).
#[derive(Debug, Clone, Serialize)]
pub struct SimulationReport {
    /// The case file.
    pub case: String,
    /// The simulation.
    pub simulation: SimulationJson,
    /// Warnings for the user.
    pub warnings: Vec<String>,
}

/// A series file being written: rows go to a temporary file beside the target, renamed
/// over it only when the whole record is done.
struct SeriesWriter {
    tmp: PathBuf,
    target: PathBuf,
    out: std::io::BufWriter<std::fs::File>,
    rows: u64,
    error: Option<std::io::Error>,
}

impl SeriesWriter {
    fn create(target: &Path) -> Result<Self, InputError> {
        let name = target
            .file_name()
            .ok_or_else(|| InputError(format!("{}: not a file name", target.display())))?;
        let dir = target.parent().filter(|p| !p.as_os_str().is_empty());
        let tmp_name = format!(".{}.tmp{}", name.to_string_lossy(), std::process::id());
        let tmp = dir.map_or_else(|| PathBuf::from(&tmp_name), |d| d.join(&tmp_name));
        let file = std::fs::File::create(&tmp).map_err(|e| {
            InputError(format!(
                "{}: cannot write the series: {e}",
                target.display()
            ))
        })?;
        let mut out = std::io::BufWriter::with_capacity(1 << 16, file);
        let error = out.write_all(b"t,y,v\n").err();
        Ok(Self {
            tmp,
            target: target.to_path_buf(),
            out,
            rows: 0,
            error,
        })
    }

    #[inline]
    fn row(&mut self, t: f64, y: f64, v: f64) {
        if self.error.is_none() {
            self.error = writeln!(self.out, "{t},{y},{v}").err();
            self.rows += 1;
        }
    }

    fn finish(mut self) -> Result<u64, InputError> {
        let fail = |e: std::io::Error, tmp: &Path, target: &Path| {
            let _ = std::fs::remove_file(tmp);
            InputError(format!(
                "{}: cannot write the series: {e}",
                target.display()
            ))
        };
        if let Some(e) = self.error.take() {
            return Err(fail(e, &self.tmp, &self.target));
        }
        if let Err(e) = self.out.flush().and_then(|_| self.out.get_ref().sync_all()) {
            return Err(fail(e, &self.tmp, &self.target));
        }
        std::fs::rename(&self.tmp, &self.target).map_err(|e| fail(e, &self.tmp, &self.target))?;
        Ok(self.rows)
    }

    fn abandon(self) {
        let _ = std::fs::remove_file(&self.tmp);
    }
}

/// The model chosen, built.
enum Chosen {
    Envelope(vivpeak::aero::Envelope),
    VanDerPol(VanDerPol),
    Curve(Curve),
    Upper(UpperEnvelope),
}

fn choose(spec: &SimulateSpec, models: &Models) -> Result<(Chosen, String), InputError> {
    let at = &spec.model_at;
    let envelope = || {
        models
            .envelope
            .as_ref()
            .map(|(e, _)| match e {
                vivpeak::aero::EnvelopeModel::Eq12(e) => Chosen::Envelope(e.clone()),
                // fit = "none": the measured boundary is one monotone curve.
                vivpeak::aero::EnvelopeModel::Boundary(c) => Chosen::Curve(c.clone()),
            })
            .map(|c| (c, "envelope".to_string()))
    };
    let vdp = || {
        models
            .vdp
            .as_ref()
            .map(|(v, _)| (Chosen::VanDerPol(*v), "vdp".to_string()))
    };
    match &spec.model {
        ModelChoice::Default => envelope().or_else(vdp).ok_or_else(|| {
            InputError(format!("{at}: the case gives no envelope and no van der Pol model to simulate: add [aero] data or [aero.envelope]"))
        }),
        ModelChoice::Envelope => envelope().ok_or_else(|| {
            InputError(format!("{at}: model \"envelope\": the case has no envelope (give [aero] data to fit, or [aero.envelope])"))
        }),
        ModelChoice::VanDerPol => vdp().ok_or_else(|| {
            InputError(format!("{at}: model \"vdp\": the case has no van der Pol model (give [aero.vdp], or data to fit it to)"))
        }),
        ModelChoice::Upper => models
            .family
            .as_ref()
            .map(|f| (Chosen::Upper(UpperEnvelope::new(f.clone())), "upper".to_string()))
            .ok_or_else(|| {
                InputError(format!("{at}: model \"upper\": the case has no family of H1*(A) curves (give [aero] family or steady)"))
            }),
        ModelChoice::Curve(ur) => {
            let fam = models.family.as_ref().ok_or_else(|| {
                InputError(format!("{at}: model \"ur:{ur}\": the case has no family of H1*(A) curves (give [aero] family or steady)"))
            })?;
            fam.curves()
                .iter()
                .find(|c| (c.ur() - ur).abs() <= 1e-9 * ur.abs().max(1.0))
                .map(|c| (Chosen::Curve(c.clone()), format!("ur:{}", c.ur())))
                .ok_or_else(|| {
                    let have: Vec<String> = fam.curves().iter().map(|c| c.ur().to_string()).collect();
                    InputError(format!(
                        "{at}: model \"ur:{ur}\": the family has no curve at Ur = {ur} (it has Ur = {})",
                        have.join(", ")
                    ))
                })
        }
    }
}

/// What one run gives back, before it is put into the report.
struct Outcome {
    summary: Summary,
    rows: Option<u64>,
    check: Option<AdaptiveSummary>,
}

/// An RK4 driver: (system, y0, settings, every, observe) → summary, with observe called at
/// step 0 and every `every` steps.
type Observer<'a> = &'a mut dyn FnMut(u64, f64, f64, f64);

/// The generic driver ([`simulate`]), observing every `every`-th step.
fn generic<S: Oscillator>(
    s: &S,
    y0: f64,
    settings: &Settings,
    every: u64,
    observe: Observer,
) -> Result<Summary, SimulationError> {
    simulate(s, y0, 0.0, settings, |i, t, y, v| {
        if i % every == 0 {
            observe(i, t, y, v)
        }
    })
}

/// The tabulated single-trajectory kernel ([`simulate_tabulated`]).
fn tabulated<E: Excitation>(
    s: &Sectional<TabulatedEnvelope, E>,
    y0: f64,
    settings: &Settings,
    every: u64,
    observe: Observer,
) -> Result<Summary, SimulationError> {
    simulate_tabulated(s, y0, 0.0, settings, every, observe)
}

fn integrate<S: Oscillator>(
    system: &S,
    spec: &SimulateSpec,
    out: Option<&Path>,
    driver: impl FnOnce(&S, f64, &Settings, u64, Observer) -> Result<Summary, SimulationError>,
) -> Result<Result<Outcome, SimulationError>, InputError> {
    let settings = Settings {
        dt: spec.dt,
        duration: spec.duration,
        outside: spec.outside,
    };
    let y0 = spec.initial_amplitude * spec.depth;
    let every = ((spec.output_interval / spec.dt).round() as u64).max(1);
    let mut writer = out.map(SeriesWriter::create).transpose()?;
    // A noise stream of its own, so that adding noise does not change the buffeting.
    let mut noise = Gaussian::new(spec.seed ^ 0x6E6F_6973_65AA_5500);
    let sigma = spec.noise * spec.depth;
    // Without a series nothing is observed: the drivers then skip the observer.
    let every = if writer.is_some() { every } else { u64::MAX };
    let result = driver(system, y0, &settings, every, &mut |_, t, y, v| {
        if let Some(w) = writer.as_mut() {
            let y = if sigma > 0.0 {
                y + sigma * noise.sample()
            } else {
                y
            };
            w.row(t, y, v);
        }
    });
    let checked = result.and_then(|summary| {
        if !spec.check {
            return Ok((summary, None));
        }
        let tol = Tolerance {
            relative: 1e-10,
            absolute: 1e-12 * spec.depth,
        };
        dormand_prince(
            system,
            y0,
            0.0,
            spec.duration,
            tol,
            1_000_000_000,
            |_, _, _| {},
        )
        .map(|c| (summary, Some(c)))
    });
    match checked {
        Ok((summary, check)) => Ok(Ok(Outcome {
            summary,
            rows: writer.map(SeriesWriter::finish).transpose()?,
            check,
        })),
        Err(e) => {
            if let Some(w) = writer {
                w.abandon();
            }
            Ok(Err(e))
        }
    }
}

fn excitation(spec: &SimulateSpec) -> Result<Option<Forcing>, SimulationError> {
    let Some(u) = spec.wind_speed else {
        return Ok(None);
    };
    if spec.lift.is_none() && spec.buffeting.is_none() {
        return Ok(None);
    }
    let mut f = Forcing::new(spec.density, u, spec.depth, spec.mass);
    if let (Some((c, phase)), Some(st)) = (spec.lift, spec.strouhal) {
        f.lift = Some(Lift {
            coefficient: c,
            omega: std::f64::consts::TAU * st * u / spec.depth,
            phase,
        });
    }
    if let Some((rms, tau)) = spec.buffeting {
        let period = std::f64::consts::TAU / spec.omega;
        let interval = (tau / 10.0).min(period / 32.0).max(spec.dt);
        f.buffeting = Some(Buffeting::generate(
            rms,
            tau,
            interval,
            spec.duration,
            spec.seed,
        )?);
    }
    Ok(Some(f))
}

fn run_model<M: AeroDamping>(
    model: M,
    structure: &Structure,
    spec: &SimulateSpec,
    air: &Air,
    out: Option<&Path>,
) -> Result<Result<Outcome, SimulationError>, InputError> {
    let base = match Sectional::new(model, structure, air, spec.depth)
        .and_then(|s| s.with_stiffness(spec.h4))
    {
        Ok(s) => s,
        Err(e) => return Ok(Err(e)),
    };
    match excitation(spec) {
        Ok(None) => integrate(&base.with_excitation(Quiet), spec, out, generic),
        Ok(Some(f)) => integrate(&base.with_excitation(f), spec, out, generic),
        Err(e) => Ok(Err(e)),
    }
}

/// [`run_model`] for the tabulated envelope, through its own kernel.
fn run_tabulated(
    model: TabulatedEnvelope,
    structure: &Structure,
    spec: &SimulateSpec,
    air: &Air,
    out: Option<&Path>,
) -> Result<Result<Outcome, SimulationError>, InputError> {
    let base = match Sectional::new(model, structure, air, spec.depth)
        .and_then(|s| s.with_stiffness(spec.h4))
    {
        Ok(s) => s,
        Err(e) => return Ok(Err(e)),
    };
    match excitation(spec) {
        Ok(None) => integrate(&base.with_excitation(Quiet), spec, out, tabulated),
        Ok(Some(f)) => integrate(&base.with_excitation(f), spec, out, tabulated),
        Err(e) => Ok(Err(e)),
    }
}

fn run_vdp(
    model: VanDerPol,
    structure: &Structure,
    spec: &SimulateSpec,
    air: &Air,
    out: Option<&Path>,
) -> Result<Result<Outcome, SimulationError>, InputError> {
    let base = match VanDerPolDeck::new(model, structure, air, spec.depth)
        .and_then(|s| s.with_mode_shape_factor(mode::shape_factor(spec)))
        .and_then(|s| s.with_stiffness(spec.h4))
    {
        Ok(s) => s,
        Err(e) => return Ok(Err(e)),
    };
    match excitation(spec) {
        Ok(None) => integrate(&base.with_excitation(Quiet), spec, out, generic),
        Ok(Some(f)) => integrate(&base.with_excitation(f), spec, out, generic),
        Err(e) => Ok(Err(e)),
    }
}

/// The harmonic-balance amplitude reached from `a0`, and the settling time constant there.
fn algebra<M: AeroDamping>(
    model: M,
    spec: &SimulateSpec,
    level: f64,
) -> vivpeak::error::Result<(Option<f64>, Option<f64>)> {
    let solver = SteadySolver::new(model)?;
    // Held at its end values outside the data, H1* makes the amplitude flow there as it
    // does at the nearer end: start the algebra from there.
    let (lo, hi) = solver.model().domain();
    let a0 = match spec.outside {
        Outside::Hold => spec.initial_amplitude.clamp(lo, hi),
        Outside::Stop => spec.initial_amplitude,
    };
    let a = reached_amplitude(&solver, level, a0);
    let tau = a.filter(|&a| a > 0.0).and_then(|a| {
        let ratio = spec.density * spec.depth * spec.depth / spec.mass;
        let rate = 0.5 * spec.omega * ratio * solver.model().dh1(a).abs() * a;
        (rate > 0.0).then(|| 1.0 / rate)
    });
    Ok((a, tau))
}

/// Runs the `[simulate]` job of `case`, writing the series to `out` when given.
pub fn run(case: &Case, out: Option<&Path>) -> Result<SimulationReport, InputError> {
    let spec = case.simulate.as_ref().ok_or_else(|| {
        InputError(format!(
            "{}: [simulate]: missing table; `vivpeak simulate` needs scruton, mass, omega (or frequency), initial_amplitude and duration",
            case.path.display()
        ))
    })?;
    let rows = spec.duration / spec.output_interval;
    if out.is_some() && rows > MAX_ROWS {
        return Err(InputError(format!(
            "{}: [simulate]: the series would have {rows:.3e} rows, more than {MAX_ROWS:.0e}: set output_interval (s) to sample it less often",
            case.path.display()
        )));
    }
    let models = Models::build(case)?;
    let (chosen, name) = choose(spec, &models)?;
    let structure = Structure::new(spec.mass, spec.omega, spec.damping)
        .map_err(|e| InputError(format!("{}: [simulate]: {e}", case.path.display())))?;
    let level = case.section.damping_level(spec.scruton);
    let mut warnings = Vec::new();
    let kernel_refused = |why: String| {
        InputError(format!(
            "{}: kernel \"tabulated\": {why}; use kernel = \"exact\" (or \"auto\")",
            spec.kernel_at
        ))
    };
    if spec.kernel == KernelChoice::Tabulated && !matches!(chosen, Chosen::Envelope(_)) {
        return Err(kernel_refused(format!(
            "only the Eq. 12 envelope has a tabulated kernel, the model is \"{name}\""
        )));
    }
    let mut kernel = "exact";
    let mut table_error = None;
    let (result, (algebraic, tau), data_range) = match chosen {
        c if spec.mode.is_some() => {
            mode::run_mode(c, case, spec, &structure, level, out, &mut warnings)?
        }
        Chosen::Envelope(e) => {
            let (c, air) = (&structure, &case.air);
            // The fast path: Eq. 12 from a table in A², when its error is below 1e-9 of the
            // H1* scale (see vivpeak::simulate::tabulated).
            let table = match spec.kernel {
                KernelChoice::Exact => None,
                _ => TabulatedEnvelope::new(e.clone()),
            };
            let accurate = table.as_ref().is_some_and(|t| t.is_accurate());
            if spec.kernel == KernelChoice::Tabulated && !accurate {
                return Err(kernel_refused(match &table {
                    None => "the envelope has no exponential terms to tabulate".to_string(),
                    Some(t) => format!(
                        "the table of this envelope errs by {:.2e} of its H1* scale, above the 1e-9 bound",
                        t.max_error()
                    ),
                }));
            }
            if let Some(t) = table.filter(|_| accurate) {
                kernel = "tabulated";
                table_error = Some(t.max_error());
                let run = run_tabulated(t, c, spec, air, out)?;
                (
                    run,
                    algebra(&e, spec, level).map_err(|e| crate::diag::internal(&case.path, e))?,
                    e.data_range(),
                )
            } else {
                // Eq. 12 with its exponentials taken from the last ones computed (the same
                // H1* to rounding, faster), for the usual one to three terms.
                let run =
                    match e.terms().len() {
                        1 => CachedEnvelope::<1>::new(e.clone())
                            .map(|m| run_model(m, c, spec, air, out)),
                        2 => CachedEnvelope::<2>::new(e.clone())
                            .map(|m| run_model(m, c, spec, air, out)),
                        3 => CachedEnvelope::<3>::new(e.clone())
                            .map(|m| run_model(m, c, spec, air, out)),
                        _ => None,
                    }
                    .unwrap_or_else(|| run_model(&e, c, spec, air, out))?;
                (
                    run,
                    algebra(&e, spec, level).map_err(|e| crate::diag::internal(&case.path, e))?,
                    e.data_range(),
                )
            }
        }
        Chosen::Upper(u) => (
            run_model(&u, &structure, spec, &case.air, out)?,
            algebra(&u, spec, level).map_err(|e| crate::diag::internal(&case.path, e))?,
            u.data_range(),
        ),
        Chosen::Curve(c) => (
            run_model(&c, &structure, spec, &case.air, out)?,
            algebra(&c, spec, level).map_err(|e| crate::diag::internal(&case.path, e))?,
            c.data_range(),
        ),
        Chosen::VanDerPol(v) => {
            if v.h0 > level && v.epsilon <= 0.0 {
                warnings.push(format!("the van der Pol model has ε = {} ≤ 0: it has no limit cycle, the response grows without bound", v.epsilon));
            }
            (
                run_vdp(v, &structure, spec, &case.air, out)?,
                algebra(v, spec, level).map_err(|e| crate::diag::internal(&case.path, e))?,
                None,
            )
        }
    };
    let Outcome {
        summary: s,
        rows,
        check,
    } = result.map_err(|e| InputError(format!("{}: model \"{name}\": {e}", spec.model_at)))?;
    let settled = s.drift.abs() < SETTLED_DRIFT;
    let rk4_bias = tau.map(|t| -(spec.omega * s.dt).powi(5) / 144.0 * spec.omega * t);
    if let Some(b) = rk4_bias.filter(|b| b.abs() > 1e-3) {
        warnings.push(format!(
            "RK4's numerical damping biases the steady amplitude by about {:.2} % at dt = {:.3e} s: use a smaller dt",
            100.0 * b,
            s.dt
        ));
    }
    if !settled {
        let hint = tau
            .map(|t| {
                format!(" (the settling time constant near the steady amplitude is ≈ {t:.3} s)")
            })
            .unwrap_or_default();
        warnings.push(format!(
            "the record has not settled: its mean amplitude changed by {:.3} % over its last 10 %; lengthen duration{hint}",
            100.0 * s.drift
        ));
    }
    if let Some(x) = &s.outside {
        warnings.push(format!(
            "the amplitude left the model's range [{:.5}, {:.5}] at t = {:.4} s (A = {:.5}) and stayed outside for {:.4} s in all: H1* was held at its end value there",
            data_range.map_or(0.0, |r| r.0),
            data_range.map_or(f64::INFINITY, |r| r.1),
            x.first_time, x.first_amplitude, x.time_outside
        ));
    }
    if let Some((lo, hi)) = data_range {
        if s.steady_amplitude > hi || s.steady_amplitude < lo {
            warnings.push(format!(
                "the steady amplitude {:.5} lies outside the amplitude range [{lo:.5}, {hi:.5}] of the model's data: an extrapolation",
                s.steady_amplitude
            ));
        }
    }
    let extras =
        spec.lift.is_some() || spec.buffeting.is_some() || spec.h4 != 0.0 || spec.noise > 0.0;
    if extras {
        warnings.push("forcing, buffeting, H4* or noise are on: the algebraic amplitude beside the record ignores them".to_string());
    }
    if algebraic.is_none() {
        warnings.push("harmonic balance gives no steady amplitude from this start (growth beyond the model's data, or without bound)".to_string());
    }
    let relative_difference = algebraic
        .filter(|&a| a > 0.0)
        .map(|a| (s.steady_amplitude - a) / a);
    Ok(SimulationReport {
        case: case.path.display().to_string(),
        simulation: SimulationJson {
            steady_amplitude: s.steady_amplitude,
            steps: s.steps,
            duration: s.duration,
            dt: s.dt,
            model: name,
            kernel: kernel.to_string(),
            table_error,
            algebraic_amplitude: algebraic,
            relative_difference,
            drift: s.drift,
            settled,
            time_constant: tau,
            rk4_bias,
            initial_amplitude: spec.initial_amplitude,
            final_amplitude: s.final_amplitude,
            max_amplitude: s.max_amplitude,
            scruton: spec.scruton,
            damping: spec.damping,
            level,
            mass: spec.mass,
            omega: spec.omega,
            outside: s.outside.map(|x| OutsideJson {
                first_time: x.first_time,
                first_amplitude: x.first_amplitude,
                time_outside: x.time_outside,
            }),
            extras,
            seed: spec.seed,
            series: rows.and(out.map(|p| p.display().to_string())),
            samples: rows,
            check: check.map(|c| CheckJson {
                steady_amplitude: c.steady_amplitude,
                relative_difference: (s.steady_amplitude - c.steady_amplitude) / c.steady_amplitude,
                final_state_difference: (s.y - c.y).hypot((s.v - c.v) / spec.omega) / spec.depth,
                accepted: c.accepted,
                rejected: c.rejected,
            }),
            mode: spec.mode.as_ref().map(|m| m.name.clone()),
        },
        warnings,
    })
}

/// Renders the report as text.
pub fn render(r: &SimulationReport) -> String {
    use crate::table::{num, pct, Table};
    let s = &r.simulation;
    let mut t = Table::new(["quantity", "value"]);
    let mut row = |k: &str, v: String| t.row(vec![k.to_string(), v]);
    row("model", s.model.clone());
    row(
        "kernel",
        match s.table_error {
            Some(e) => format!("{} (table error {e:.1e})", s.kernel),
            None => s.kernel.clone(),
        },
    );
    row("Scruton number Sc", num(Some(s.scruton), 4));
    row("damping ratio ξ0", num(Some(s.damping), 4));
    row("damping level Sc·B/(2πD)", num(Some(s.level), 4));
    row("initial amplitude A0", num(Some(s.initial_amplitude), 5));
    row(
        "steady amplitude (record)",
        num(Some(s.steady_amplitude), 6),
    );
    row("steady amplitude (algebra)", num(s.algebraic_amplitude, 6));
    row(
        "difference",
        s.relative_difference
            .map_or_else(|| pct(None), |d| format!("{d:+.2e}")),
    );
    row(
        "settled (drift)",
        format!("{} ({:.2e})", if s.settled { "yes" } else { "no" }, s.drift),
    );
    row("time constant, s", num(s.time_constant, 4));
    row("max amplitude", num(Some(s.max_amplitude), 5));
    row("duration, s", num(Some(s.duration), 4));
    row("steps (dt, s)", format!("{} ({:.4e})", s.steps, s.dt));
    if let Some(c) = &s.check {
        row(
            "adaptive DP5(4) check",
            format!(
                "{} ({} steps): RK4 differs by {:.2e}",
                num(Some(c.steady_amplitude), 6),
                c.accepted,
                c.relative_difference
            ),
        );
    }
    if let Some(m) = &s.mode {
        row("bridge mode (A at its antinode)", m.clone());
    }
    if let Some(p) = &s.series {
        row("series", format!("{p} ({} rows)", s.samples.unwrap_or(0)));
    }
    let mut out = format!("vivpeak simulate — {}\n\n", r.case);
    t.render(&mut out);
    out
}
