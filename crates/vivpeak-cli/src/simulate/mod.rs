//! `vivpeak simulate`: the `[simulate]` table of a case file ([`crate::case::simulate`]), and the job that
//! integrates it in time through the library ([`vivpeak::simulate::study`]) and sets the
//! record's steady amplitude beside the harmonic-balance one ([`render()`]).
//!
//! The keys are a contract shared with other tools: add, never rename. Contract keys:
//! `scruton` (or `mode` + `damping`), `mass`, `omega` (or `frequency`), `initial_amplitude`,
//! `duration`. Optional: `dt`, `model`, `outside`, `output_interval`, `noise`, `lift`,
//! `lift_phase`, `wind_speed`, `ur`, `h4`, `buffeting`, `buffeting_time`, `seed`, `check`,
//! `kernel` (accepted and ignored: see [`KernelChoice`]).

use crate::case::Case;
use crate::diag::InputError;
use crate::run::Models;
use std::path::Path;
use vivpeak::aero::UpperEnvelope;
use vivpeak::section::Structure;
use vivpeak::simulate::study::{self, Model, StudyError};

pub mod render;
mod series;

pub use crate::case::simulate::{
    validate, KernelChoice, ModelChoice, RawSimulate, SimulateSpec, MAX_ROWS, MAX_STEPS,
    MIN_STEPS_PER_PERIOD, STEPS_PER_PERIOD,
};
pub use render::{render, CheckJson, OutsideJson, SimulationJson, SimulationReport};
pub use study::SETTLED_DRIFT;

use series::SeriesWriter;

/// The model of `spec` among the case's `models`, and its name for the report.
fn choose(spec: &SimulateSpec, models: &Models) -> Result<(Model, String), InputError> {
    let at = &spec.model_at;
    let envelope = || {
        models
            .envelope
            .as_ref()
            .map(|(e, _)| match e {
                vivpeak::aero::EnvelopeModel::Eq12(e) => Model::Envelope(e.clone()),
                // fit = "none": the measured boundary is one monotone curve.
                vivpeak::aero::EnvelopeModel::Boundary(c) => Model::Curve(c.clone()),
            })
            .map(|c| (c, "envelope".to_string()))
    };
    let vdp = || {
        models
            .vdp
            .as_ref()
            .map(|(v, _)| (Model::VanDerPol(*v), "vdp".to_string()))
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
            .map(|f| (Model::Upper(UpperEnvelope::new(f.clone())), "upper".to_string()))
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
                .map(|c| (Model::Curve(c.clone()), format!("ur:{}", c.ur())))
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
    let models = crate::run::models(case)?;
    let (model, name) = choose(spec, &models)?;
    let structure = Structure::new(spec.mass, spec.omega, spec.damping)
        .map_err(|e| InputError(format!("{}: [simulate]: {e}", case.path.display())))?;
    let problem = spec.problem(model, structure, &case.air, &case.section);
    let level = problem.damping_level();
    let mut warnings = Vec::new();
    if let Model::VanDerPol(v) = &problem.model {
        if v.h0 > level && v.epsilon <= 0.0 {
            warnings.push(format!("the van der Pol model has ε = {} ≤ 0: it has no limit cycle, the response grows without bound", v.epsilon));
        }
    }
    let every = ((spec.output_interval / spec.dt).round() as u64).max(1);
    let inputs = crate::files::Inputs::new(case.inputs.iter().map(std::path::PathBuf::as_path));
    let mut writer = out.map(|p| SeriesWriter::create(p, &inputs)).transpose()?;
    let result = match writer.as_mut() {
        Some(w) => study::run_observed(&problem, every, |t, y, v| w.row(t, y, v)),
        None => study::run(&problem),
    };
    let sim = match result {
        Ok(sim) => sim,
        Err(e) => {
            if let Some(w) = writer {
                w.abandon();
            }
            return Err(match e {
                StudyError::Simulation(e) => {
                    InputError(format!("{}: model \"{name}\": {e}", spec.model_at))
                }
                StudyError::Algebra(e) => crate::diag::internal(&case.path, e),
            });
        }
    };
    let rows = writer.map(SeriesWriter::finish).transpose()?;
    let s = &sim.summary;
    let tau = sim.time_constant;
    if let Some(b) = sim.rk4_bias.filter(|b| b.abs() > 1e-3) {
        warnings.push(format!(
            "RK4's numerical damping biases the steady amplitude by about {} at dt = {:.3e} s: use a smaller dt",
            crate::table::pct(Some(b.abs())).trim_start_matches('+'),
            s.dt
        ));
    }
    if let Some(why) = vivpeak::simulate::study::unsettled(s, problem.structure.omega, tau) {
        let hint = tau
            .filter(|_| !why.contains('τ'))
            .map(|t| {
                format!(" (the settling time constant near the steady amplitude is ≈ {t:.3e} s)")
            })
            .unwrap_or_default();
        warnings.push(format!(
            "the record has not settled: {why}; lengthen duration{hint}"
        ));
    }
    let data_range = sim.data_range;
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
    let extras = problem.extras.any() || spec.noise > 0.0;
    if extras {
        warnings.push("forcing, buffeting, H4* or noise are on: the algebraic amplitude beside the record ignores them".to_string());
    }
    if sim.algebraic_amplitude.is_none() {
        warnings.push("harmonic balance gives no steady amplitude from this start (growth beyond the model's data, or without bound)".to_string());
    }
    Ok(SimulationReport {
        case: case.path.display().to_string(),
        simulation: SimulationJson {
            steady_amplitude: s.steady_amplitude,
            steps: s.steps,
            duration: s.duration,
            dt: s.dt,
            model: name,
            // The only kernel since the tabulated one was removed (issue 12).
            kernel: "exact".to_string(),
            table_error: None,
            algebraic_amplitude: sim.algebraic_amplitude,
            relative_difference: sim.relative_difference,
            drift: s.drift,
            settled: sim.settled,
            time_constant: tau,
            rk4_bias: sim.rk4_bias,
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
            check: sim.check.map(|c| CheckJson {
                steady_amplitude: c.adaptive.steady_amplitude,
                relative_difference: c.relative_difference,
                final_state_difference: c.final_state_difference,
                accepted: c.adaptive.accepted,
                rejected: c.adaptive.rejected,
            }),
            mode: spec.mode.as_ref().map(|m| m.name.clone()),
        },
        warnings,
    })
}
