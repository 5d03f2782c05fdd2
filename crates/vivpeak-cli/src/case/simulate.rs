//! The `[simulate]` table: its TOML schema ([`RawSimulate`]) and its checks, into a
//! [`SimulateSpec`] and from it the library's [`Problem`].

use super::simulate_mode as mode;
use crate::diag::{finite, InputError, Source};
use serde::Deserialize;
use toml::Spanned;
use vivpeak::section::{damping_for_scruton, Air, Section, Structure};
use vivpeak::simulate::study::{Extras, Model, Problem, RandomForce, Shedding};
use vivpeak::simulate::{Outside, Settings};

/// Default RK4 steps per natural period (ω0h = 0.098: RK4's numerical damping ≈ 10⁻⁸, far
/// below any structural damping).
pub const STEPS_PER_PERIOD: f64 = 64.0;
/// Coarsest step accepted: RK4 needs ω0h ≤ 2.8 for stability and much less for accuracy.
pub const MIN_STEPS_PER_PERIOD: f64 = 8.0;
/// Most RK4 steps one `vivpeak simulate` may take: about 30 s at the measured 6.5 M steps
/// a second (an hour of a 1 Hz mode at 64 steps a period is 230 400 steps).
pub const MAX_STEPS: f64 = 2e8;
/// Most rows of a series file.
pub const MAX_ROWS: f64 = 2e7;

/// `[simulate]` as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSimulate {
    pub(super) scruton: Option<Spanned<f64>>,
    pub(super) mode: Option<Spanned<String>>,
    pub(super) damping: Option<Spanned<f64>>,
    pub(super) mass: Option<Spanned<f64>>,
    pub(super) omega: Option<Spanned<f64>>,
    pub(super) frequency: Option<Spanned<f64>>,
    pub(super) initial_amplitude: Spanned<f64>,
    pub(super) duration: Spanned<f64>,
    pub(super) dt: Option<Spanned<f64>>,
    pub(super) model: Option<Spanned<String>>,
    pub(super) outside: Option<Spanned<String>>,
    pub(super) output_interval: Option<Spanned<f64>>,
    pub(super) noise: Option<Spanned<f64>>,
    pub(super) lift: Option<Spanned<f64>>,
    pub(super) lift_phase: Option<Spanned<f64>>,
    pub(super) wind_speed: Option<Spanned<f64>>,
    pub(super) ur: Option<Spanned<f64>>,
    pub(super) h4: Option<Spanned<f64>>,
    pub(super) buffeting: Option<Spanned<f64>>,
    pub(super) buffeting_time: Option<Spanned<f64>>,
    pub(super) seed: Option<Spanned<i64>>,
    pub(super) check: Option<Spanned<bool>>,
    pub(super) kernel: Option<Spanned<String>>,
}

/// The `kernel` key as written: accepted and ignored. It chose how Eq. 12 was evaluated in
/// the time integration while there was a tabulated kernel beside the exact one; since that
/// was removed (issue 12) every model runs exactly (Eq. 12 with its exponentials at every
/// RK4 stage) whatever the key says, and `"tabulated"` is no longer refused for other
/// models. The key stays because case files are a contract.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KernelChoice {
    /// `"auto"` (the default).
    Auto,
    /// `"tabulated"`: formerly Eq. 12 from a table in A²; now the exact model.
    Tabulated,
    /// `"exact"`.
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
    /// The `kernel` key (ignored: see [`KernelChoice`]).
    pub kernel: KernelChoice,
    /// Air density, kg/m³.
    pub density: f64,
    /// Depth D, m.
    pub depth: f64,
    /// The `[bridge]` mode simulated (Eq. 10b), or `None` for a section.
    pub mode: Option<mode::SimMode>,
}

fn check(
    src: &Source,
    v: &Spanned<f64>,
    key: &str,
    ok: impl Fn(f64) -> bool,
    need: &str,
) -> Result<f64, InputError> {
    let x = finite(src, v, key)?;
    if ok(x) {
        Ok(x)
    } else {
        Err(src.error(Some(v.span()), key, format!("{need}, got {x}")))
    }
}

/// Validates `[simulate]` (`raw`) of a case whose air and section are known.
pub fn validate(
    src: &Source,
    raw: &RawSimulate,
    air: &Air,
    section: &Section,
    bridge: Option<&crate::case::bridge::Bridge>,
) -> Result<SimulateSpec, InputError> {
    let key = |k: &str| format!("[simulate] {k}");
    let positive = |v: &Spanned<f64>, k: &str| {
        check(src, v, &key(k), |x| x > 0.0, "must be a positive number")
    };
    let non_negative = |v: &Spanned<f64>, k: &str| {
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
            let s = m.get_ref().as_str().trim();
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
        Some(v) => match v.get_ref().as_str() {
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
            finite(src, c, &key("lift"))?,
            p.as_ref()
                .map(|p| finite(src, p, &key("lift_phase")))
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
        .map(|v| finite(src, v, &key("h4")))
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
        Some(v) => match u64::try_from(*v.get_ref()) {
            Ok(i) => i,
            Err(_) => {
                return Err(src.error(
                    Some(v.span()),
                    &key("seed"),
                    format!(
                        "must be a whole number, zero or positive, got {}",
                        v.get_ref()
                    ),
                ))
            }
        },
    };
    let check = raw.check.as_ref().is_some_and(|v| *v.get_ref());
    let kernel = match &raw.kernel {
        None => KernelChoice::Auto,
        Some(v) => match v.get_ref().as_str().trim() {
            "auto" => KernelChoice::Auto,
            "tabulated" => KernelChoice::Tabulated,
            "exact" => KernelChoice::Exact,
            other => {
                return Err(src.error(
                    Some(v.span()),
                    &key("kernel"),
                    format!("must be \"auto\", \"tabulated\" or \"exact\" (all three run the exact model now; the key is kept for old case files), got \"{other}\""),
                ))
            }
        },
    };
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
        density: air.density,
        depth: section.depth,
        mode: None,
    })
}

impl SimulateSpec {
    /// The library's problem for `model` (chosen from the case) on `structure` (m, ω0, ξ0
    /// of this spec) in the case's `air` and `section`.
    pub fn problem(
        &self,
        model: Model,
        structure: Structure,
        air: &Air,
        section: &Section,
    ) -> Problem {
        let mut p = Problem::new(
            model,
            structure,
            *air,
            *section,
            self.initial_amplitude,
            Settings {
                dt: self.dt,
                duration: self.duration,
                outside: self.outside,
            },
        );
        p.mode = self.mode.as_ref().map(|m| m.library());
        p.extras = Extras {
            h4: self.h4,
            wind_speed: self.wind_speed,
            lift: self
                .lift
                .map(|(coefficient, phase)| Shedding { coefficient, phase }),
            buffeting: self.buffeting.map(|(rms, correlation_time)| RandomForce {
                rms,
                correlation_time,
            }),
            seed: self.seed,
        };
        p.check = self.check;
        p.noise = self.noise;
        p
    }
}
