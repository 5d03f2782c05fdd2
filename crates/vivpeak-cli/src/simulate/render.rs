//! What `vivpeak simulate` prints: the JSON report (a contract: add keys, never rename)
//! and its text table.

use serde::Serialize;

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
    /// "envelope", "vdp" or `"ur:<Ur>"`.
    pub model: String,
    /// How the model was evaluated: always "exact" now. It was "tabulated" when Eq. 12 ran
    /// from a table in A² (the default for an envelope until the tabulated kernel was
    /// removed, issue 12); the key stays, as the JSON is a contract.
    pub kernel: String,
    /// The tabulated kernel's table error; always null now that there is none (kept, as
    /// the JSON is a contract).
    pub table_error: Option<f64>,
    /// Harmonic balance's steady amplitude reached from the initial amplitude (Eq. 11):
    /// null when there is none (growth beyond the data, or unbounded).
    pub algebraic_amplitude: Option<f64>,
    /// (steady − algebraic)/algebraic; null when either is zero or missing.
    pub relative_difference: Option<f64>,
    /// Relative change of the mean amplitude between the halves of the last 10 %.
    pub drift: f64,
    /// Whether the record settled: |drift| below 1e-3 over at least 5 periods, in a record
    /// of at least 5 settling time constants.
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
    row(
        "damping ratio ξ0 [%]",
        vivpeak::study::digits::sig(100.0 * s.damping, 4),
    );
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
