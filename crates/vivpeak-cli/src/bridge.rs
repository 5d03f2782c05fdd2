//! The `[bridge]` job: peak VIV amplitude of each vertical mode of a flexible deck through
//! its mode shape (Eq. 10b) with the envelope, DF and van der Pol models, and the numbers a
//! designer checks (amplitude in metres, acceleration, wind speeds, allowable amplitude,
//! damping needed).
//!
//! Case-file keys (a contract: add, never rename):
//! ```toml
//! [bridge]
//! damping = [0.001, 0.002]        # mechanical damping ratios ξ0
//! below_data = "hold"             # or "extrapolate": Eq. 12 below its data's smallest A
//! allowable = 0.2                 # optional, m; or allowable_acceleration (m/s²);
//!                                 # default JTG/T 3360-01-2018: 0.04/f m (f in Hz)
//! [[bridge.mode]]
//! name = "mode 1"
//! omega = 1.245                   # rad/s, or frequency (Hz)
//! mass = 30.70e3                  # equivalent mass per length (kg/m), or modal_mass (kg),
//!                                 # or a `mass` column in the shape file
//! shape = "mode1.csv"             # columns x,phi[,mass]; or girder_mode = N (a mode of
//!                                 # [bridge.girder], with this entry's omega and mass)
//! [bridge.girder]                 # alone: the tool computes the modes, ω and m included
//! spans = [300.0, 1088.0, 300.0]
//! stiffness = 2.0e12              # EI (N m²), one value or one per span
//! mass = 30.0e3                   # kg/m, one value or one per span
//! tension = 0.0                   # N, optional
//! modes = 3
//! elements = 200                  # optional, over the whole girder
//! ```

use crate::case::Case;
use crate::data::read_table;
use crate::diag::positive;
use crate::diag::{InputError, Source};
use crate::pool::{parallel, threads};
use crate::run::Models;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::f64::consts::PI;
use std::path::Path;
use std::sync::OnceLock;
use toml::Spanned;
use vivpeak::aero::AeroDamping;
use vivpeak::modes::girder::Girder;
use vivpeak::modes::{merged_order, ModeShape, SpanAverage, SpanDistribution, MIN_SHAPE_POINTS};
use vivpeak::response::flexible::{
    correction_factor, describing_function_flexible, df_solvers, required_level, span_solver,
};
use vivpeak::response::rigid::family_solvers;
use vivpeak::response::{Peak, SteadySolver, Tail};
use vivpeak::section::scruton;

/// `[bridge]` as read.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBridge {
    damping: Spanned<Vec<f64>>,
    allowable: Option<Spanned<f64>>,
    allowable_acceleration: Option<Spanned<f64>>,
    below_data: Option<Spanned<String>>,
    mode: Option<Vec<Spanned<RawMode>>>,
    girder: Option<Spanned<RawGirder>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMode {
    name: Option<String>,
    omega: Option<Spanned<f64>>,
    frequency: Option<Spanned<f64>>,
    mass: Option<Spanned<f64>>,
    modal_mass: Option<Spanned<f64>>,
    shape: Option<Spanned<String>>,
    girder_mode: Option<Spanned<i64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGirder {
    spans: Spanned<Vec<f64>>,
    stiffness: Spanned<toml::Value>,
    mass: Spanned<toml::Value>,
    tension: Option<Spanned<f64>>,
    modes: Option<Spanned<i64>>,
    elements: Option<Spanned<i64>>,
}

/// The allowable amplitude of a mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Limit {
    /// JTG/T 3360-01-2018: 0.04/f metres, f in Hz.
    Code,
    /// A limit in metres.
    Metres(f64),
    /// A limit on the peak acceleration, m/s² (amplitude = limit/ω²).
    Acceleration(f64),
}

impl Limit {
    /// The allowable amplitude in metres of a mode of circular frequency `omega`.
    pub fn metres(&self, omega: f64) -> f64 {
        match *self {
            Limit::Code => 0.04 / (omega / (2.0 * PI)),
            Limit::Metres(m) => m,
            Limit::Acceleration(acc) => acc / (omega * omega),
        }
    }

    fn name(&self) -> &'static str {
        match self {
            Limit::Code => "JTG/T 3360-01-2018 (0.04/f m)",
            Limit::Metres(_) => "allowable (m)",
            Limit::Acceleration(_) => "allowable_acceleration (m/s²)",
        }
    }
}

/// One vertical mode of the bridge, validated.
#[derive(Debug, Clone)]
pub struct BridgeMode {
    /// Its name.
    pub name: String,
    /// Circular frequency ω (rad/s).
    pub omega: f64,
    /// Equivalent mass per unit length m_eq = M / ∫φ² (kg/m).
    pub mass: f64,
    /// The shape, max |φ| = 1.
    pub shape: ModeShape,
    /// Where the shape came from (file, or girder mode).
    pub source: String,
}

/// `[bridge]`, validated.
#[derive(Debug, Clone)]
pub struct Bridge {
    /// Mechanical damping ratios ξ0.
    pub damping: Vec<f64>,
    /// The allowable amplitude.
    pub limit: Limit,
    /// The modes.
    pub modes: Vec<BridgeMode>,
    /// Below the envelope's data range, hold H1*max at its value at the lowest data
    /// amplitude (`below_data = "hold"`, the default) or use Eq. 12 as it is ("extrapolate").
    pub hold_envelope: bool,
}

fn numbers(src: &Source, v: &Spanned<toml::Value>, key: &str) -> Result<Vec<f64>, InputError> {
    let num = |x: &toml::Value| match x {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    };
    let list = match v.get_ref() {
        toml::Value::Array(a) => a.iter().map(num).collect::<Option<Vec<f64>>>(),
        x => num(x).map(|f| vec![f]),
    }
    .ok_or_else(|| {
        src.error(
            Some(v.span()),
            key,
            "must be a number or a list of numbers (one per span)",
        )
    })?;
    if list.is_empty() {
        return Err(src.error(Some(v.span()), key, "the list is empty"));
    }
    if let Some(b) = list.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
        return Err(src.error(
            Some(v.span()),
            key,
            format!("values must be positive, got {b}"),
        ));
    }
    Ok(list)
}

fn count(src: &Source, v: &Spanned<i64>, key: &str, max: i64) -> Result<usize, InputError> {
    let n = *v.get_ref();
    if n < 1 || n > max {
        return Err(src.error(
            Some(v.span()),
            key,
            format!("must be a whole number from 1 to {max}, got {n}"),
        ));
    }
    Ok(n as usize)
}

/// Validates `[bridge]`; shape files are read relative to `dir`.
pub fn load(src: &Source, dir: &Path, raw: &RawBridge) -> Result<Bridge, InputError> {
    let d = &raw.damping;
    if d.get_ref().is_empty() {
        return Err(src.error(
            Some(d.span()),
            "[bridge] damping",
            "the list of damping ratios is empty",
        ));
    }
    if let Some(b) = d
        .get_ref()
        .iter()
        .find(|x| !(x.is_finite() && **x > 0.0 && **x < 1.0))
    {
        return Err(src.error(
            Some(d.span()),
            "[bridge] damping",
            format!("damping ratios must lie between 0 and 1 (e.g. 0.003 for 0.3 %), got {b}"),
        ));
    }
    let limit = match (&raw.allowable, &raw.allowable_acceleration) {
        (Some(_), Some(b)) => {
            return Err(src.error(
                Some(b.span()),
                "[bridge] allowable_acceleration",
                "give either allowable (m) or allowable_acceleration (m/s²), not both",
            ))
        }
        (Some(a), None) => Limit::Metres(positive(src, a, "[bridge] allowable")?),
        (None, Some(b)) => {
            Limit::Acceleration(positive(src, b, "[bridge] allowable_acceleration")?)
        }
        (None, None) => Limit::Code,
    };
    let hold_envelope = match &raw.below_data {
        None => true,
        Some(v) => match v.get_ref().as_str() {
            "hold" => true,
            "extrapolate" => false,
            other => {
                return Err(src.error(
                    Some(v.span()),
                    "[bridge] below_data",
                    format!("must be \"hold\" or \"extrapolate\", got \"{other}\""),
                ))
            }
        },
    };
    let girder = raw
        .girder
        .as_ref()
        .map(|g| load_girder(src, g))
        .transpose()?;
    // The girder's modes, solved once for every entry that takes a shape from it.
    let wanted = raw
        .mode
        .iter()
        .flatten()
        .filter_map(|m| m.get_ref().girder_mode.as_ref().map(|g| *g.get_ref()))
        .filter(|&n| (1..=50).contains(&n))
        .max()
        .unwrap_or(0) as usize;
    let girder_modes = match &girder {
        Some((g, n, span)) => Some(
            g.modes((*n).max(wanted))
                .map_err(|e| src.error(Some(span.clone()), "[bridge.girder]", e))?,
        ),
        None => None,
    };
    let modes = match (&raw.mode, &girder_modes) {
        (Some(list), _) if !list.is_empty() => {
            // Reading and checking the shapes (CSV files of thousands of points) is spread
            // over the cores; the first error in case order is the one reported, as it
            // would be one mode at a time.
            let load = |i: usize| load_mode(src, dir, i, &list[i], girder_modes.as_deref());
            parallel(list.len(), threads(), load)
                .into_iter()
                .collect::<Result<Vec<_>, _>>()?
        }
        (_, Some(gm)) => gm
            .iter()
            .take(girder.as_ref().map_or(0, |g| g.1))
            .cloned()
            .enumerate()
            .map(|(i, m)| BridgeMode {
                name: format!("mode {}", i + 1),
                omega: m.omega,
                mass: m.shape.equivalent_mass().expect("girder shapes carry mass"),
                shape: m.shape,
                source: format!("girder mode {}", i + 1),
            })
            .collect(),
        _ => {
            return Err(src.error(
                None,
                "[bridge]",
                "no modes: give [[bridge.mode]] entries or a [bridge.girder]",
            ))
        }
    };
    Ok(Bridge {
        damping: d.get_ref().clone(),
        limit,
        modes,
        hold_envelope,
    })
}

type GirderSpec = (Girder, usize, std::ops::Range<usize>);

fn load_girder(src: &Source, g: &Spanned<RawGirder>) -> Result<GirderSpec, InputError> {
    let span = g.span();
    let g = g.get_ref();
    let spans = g.spans.get_ref().clone();
    if spans.is_empty() {
        return Err(src.error(
            Some(g.spans.span()),
            "[bridge.girder] spans",
            "needs at least one span length (m)",
        ));
    }
    if let Some(b) = spans.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
        return Err(src.error(
            Some(g.spans.span()),
            "[bridge.girder] spans",
            format!("span lengths must be positive, got {b}"),
        ));
    }
    let ei = numbers(src, &g.stiffness, "[bridge.girder] stiffness")?;
    let mass = numbers(src, &g.mass, "[bridge.girder] mass")?;
    for (v, key, list) in [
        (&g.stiffness, "[bridge.girder] stiffness", &ei),
        (&g.mass, "[bridge.girder] mass", &mass),
    ] {
        if list.len() != 1 && list.len() != spans.len() {
            return Err(src.error(
                Some(v.span()),
                key,
                format!(
                    "has {} values for {} spans; give one value or one per span",
                    list.len(),
                    spans.len()
                ),
            ));
        }
    }
    let tension = match &g.tension {
        Some(t) if !(t.get_ref().is_finite() && *t.get_ref() >= 0.0) => {
            return Err(src.error(
                Some(t.span()),
                "[bridge.girder] tension",
                format!(
                    "must be zero or a positive tension in N, got {}",
                    t.get_ref()
                ),
            ))
        }
        Some(t) => *t.get_ref(),
        None => 0.0,
    };
    let mut girder = Girder::new(spans, &ei, &mass, tension)
        .map_err(|e| src.error(Some(span.clone()), "[bridge.girder]", e))?;
    if let Some(e) = &g.elements {
        let n = count(
            src,
            e,
            "[bridge.girder] elements",
            vivpeak::modes::girder::MAX_ELEMENTS as i64,
        )?;
        girder = girder
            .with_elements(n)
            .map_err(|err| src.error(Some(e.span()), "[bridge.girder] elements", err))?;
    }
    let n = match &g.modes {
        Some(m) => count(src, m, "[bridge.girder] modes", 50)?,
        None => 5,
    };
    Ok((girder, n, span))
}

fn load_mode(
    src: &Source,
    dir: &Path,
    i: usize,
    m: &Spanned<RawMode>,
    girder: Option<&[vivpeak::modes::girder::GirderMode]>,
) -> Result<BridgeMode, InputError> {
    let span = Some(m.span());
    let m = m.get_ref();
    let name = m.name.clone().unwrap_or_else(|| format!("mode {}", i + 1));
    let key = |k: &str| format!("[[bridge.mode]] {name}: {k}");
    let omega = match (&m.omega, &m.frequency) {
        (Some(_), Some(f)) => {
            return Err(src.error(
                Some(f.span()),
                &key("frequency"),
                "give either omega (rad/s) or frequency (Hz), not both",
            ))
        }
        (Some(o), None) => positive(src, o, &key("omega"))?,
        (None, Some(f)) => 2.0 * PI * positive(src, f, &key("frequency"))?,
        (None, None) => match (&m.girder_mode, girder) {
            (Some(_), Some(_)) => f64::NAN, // from the girder below
            _ => {
                return Err(src.error(
                    span,
                    &key("omega"),
                    "missing: give omega (rad/s) or frequency (Hz)",
                ))
            }
        },
    };
    let (shape, source, girder_omega) = match (&m.shape, &m.girder_mode) {
        (Some(_), Some(g)) => {
            return Err(src.error(
                Some(g.span()),
                &key("girder_mode"),
                "give either shape (a CSV file) or girder_mode, not both",
            ))
        }
        (Some(file), None) => {
            let path = dir.join(file.get_ref());
            (load_shape(&path)?, path.display().to_string(), None)
        }
        (None, Some(g)) => {
            let Some(modes) = girder else {
                return Err(src.error(
                    Some(g.span()),
                    &key("girder_mode"),
                    "needs a [bridge.girder] table to take the mode from",
                ));
            };
            let n = count(src, g, &key("girder_mode"), 50)?;
            let gm = modes[n - 1].clone();
            (gm.shape, format!("girder mode {n}"), Some(gm.omega))
        }
        (None, None) => {
            return Err(src.error(
                span,
                &key("shape"),
                "missing: give shape = \"file.csv\" (columns x,phi[,mass]) or girder_mode = N",
            ))
        }
    };
    let omega = if omega.is_nan() {
        girder_omega.expect("girder mode")
    } else {
        omega
    };
    let column = m.girder_mode.is_none() && shape.mass().is_some();
    let mass = match (&m.mass, &m.modal_mass) {
        (Some(_), Some(b)) => {
            return Err(src.error(
                Some(b.span()),
                &key("modal_mass"),
                "give either mass (kg/m, equivalent) or modal_mass (kg), not both",
            ))
        }
        (Some(a), None) if column => {
            return Err(src.error(
                Some(a.span()),
                &key("mass"),
                "the shape file has a mass column too; give the mass in one place",
            ))
        }
        (Some(a), None) => positive(src, a, &key("mass"))?,
        (None, Some(b)) => positive(src, b, &key("modal_mass"))? / shape.phi2_integral(),
        (None, None) => shape.equivalent_mass().ok_or_else(|| {
            src.error(
                span,
                &key("mass"),
                "missing: give mass (equivalent kg/m), modal_mass (kg) or a mass column in the shape file",
            )
        })?,
    };
    Ok(BridgeMode {
        name,
        omega,
        mass,
        shape,
        source,
    })
}

/// Reads a mode-shape CSV (columns x,phi[,mass]) with errors naming the line.
pub fn load_shape(path: &Path) -> Result<ModeShape, InputError> {
    let t = read_table(path, "mode-shape file", &["x", "phi"], &["mass"])?;
    if t.len() < MIN_SHAPE_POINTS {
        return Err(InputError(format!(
            "{}: the mode shape has {} point(s); it needs at least {MIN_SHAPE_POINTS}",
            path.display(),
            t.len()
        )));
    }
    // FE programs write nodes in their own order, from either end, and a node shared by two
    // elements twice: rows are sorted by x, and a repeated x is one point when its φ (and
    // mass) agree; a repeated x with another φ is a discontinuous shape.
    let (x0, phi0, mass0) = (t.column("x"), t.column("phi"), t.optional("mass"));
    let rows = merged_order(x0, phi0, mass0).map_err(|r| {
        let what = if mass0.is_some_and(|m| m[r.first] != m[r.second]) {
            "mass"
        } else {
            "phi"
        };
        t.error_at(
            r.second,
            what,
            format!(
                "x = {} is given twice (also on line {}) with different values; a mode shape is continuous: give each x once, or the same values",
                x0[r.second], t.lines[r.first]
            ),
        )
    })?;
    if rows.len() < MIN_SHAPE_POINTS {
        return Err(InputError(format!(
            "{}: the mode shape has {} distinct point(s); it needs at least {MIN_SHAPE_POINTS}",
            path.display(),
            rows.len()
        )));
    }
    let pick = |c: &[f64]| -> Vec<f64> { rows.iter().map(|&i| c[i]).collect() };
    let (x, phi) = (pick(x0), pick(phi0));
    let mass = mass0.map(pick);
    if phi.iter().all(|&p| p == 0.0) {
        return Err(InputError(format!(
            "{}: column `phi` is zero everywhere; a mode shape needs some deflection",
            path.display()
        )));
    }
    if let Some(m) = mass0 {
        if let Some(i) = m.iter().position(|&v| v <= 0.0) {
            return Err(t.error_at(i, "mass", format!("{} must be positive (kg/m)", m[i])));
        }
    }
    let shape =
        ModeShape::new(x, phi).map_err(|e| InputError(format!("{}: {e}", path.display())))?;
    match mass {
        Some(m) => shape
            .with_mass(m)
            .map_err(|e| InputError(format!("{}: {e}", path.display()))),
        None => Ok(shape),
    }
}

/// One mode at one damping ratio (`"modes"` rows of the JSON).
#[derive(Debug, Clone, Serialize)]
pub struct ModeJson {
    /// Name of the mode.
    pub name: String,
    /// Circular frequency ω, rad/s.
    pub omega: f64,
    /// f = ω/2π, Hz.
    pub frequency_hz: f64,
    /// Mechanical damping ratio ξ0.
    pub damping: f64,
    /// Sc = 4π m_eq ξ0/(ρBD) of the mode.
    pub scruton: f64,
    /// Envelope model, flexible deck (Eq. 10b): peak A = y/D (null without an envelope or
    /// when unbounded).
    pub amax: Option<f64>,
    /// Envelope model, rigid deck at the same Sc (Eq. 10a).
    pub amax_rigid: Option<f64>,
    /// λ = amax / amax_rigid.
    pub lambda: Option<f64>,
    /// Envelope model, flexible, with H1*max held at its value at the data's smallest
    /// amplitude below it (null when the envelope has no data range).
    pub amax_hold: Option<f64>,
    /// Envelope model, flexible, with Eq. 12 used below its data as it is.
    pub amax_extrapolate: Option<f64>,
    /// Which of the two `amax` is: "hold", "extrapolate" or "none (no data range)".
    pub below_data_rule: &'static str,
    /// DF model, flexible deck (null without a family).
    pub amax_df: Option<f64>,
    /// λ of the DF model (flexible DF / rigid DF).
    pub lambda_df: Option<f64>,
    /// Van der Pol, flexible deck.
    pub amax_vdp: Option<f64>,
    /// λ of van der Pol (√(∫φ²/∫φ⁴) whenever there is VIV).
    pub lambda_vdp: Option<f64>,
    /// Peak amplitude in metres, amax · D.
    pub amax_m: Option<f64>,
    /// Peak acceleration ω² · amax · D, m/s².
    pub acceleration: Option<f64>,
    /// Wind speed of the peak, m/s (see `u_peak_source`).
    pub u_peak: Option<f64>,
    /// Allowable amplitude, m.
    pub allowable_m: f64,
    /// amax_m ≤ allowable_m.
    pub passes: Option<bool>,
    /// Damping ratio that brings the envelope model's peak down to the allowable amplitude.
    pub damping_required: Option<f64>,
    /// Equivalent mass per unit length of the mode, kg/m.
    pub mass: f64,
    /// Damping level Sc·B/(2πD) = 2 m_eq ξ0/(ρD²).
    pub level: f64,
    /// Rigid DF peak at the same Sc.
    pub amax_rigid_df: Option<f64>,
    /// Rigid van der Pol peak.
    pub amax_rigid_vdp: Option<f64>,
    /// Ur of the flexible DF peak.
    pub ur_peak: Option<f64>,
    /// "df" (the Ur of the DF peak), "strouhal" (1/St) or null.
    pub u_peak_source: Option<&'static str>,
    /// Lock-in wind-speed range [lo, hi], m/s: the family's Ur range, or ±20 % around the
    /// Strouhal speed.
    pub u_lock_in: Option<[f64; 2]>,
    /// The limit used: code default, metres or acceleration.
    pub allowable_rule: &'static str,
    /// The envelope answer is outside the amplitude range of the data.
    pub extrapolated: bool,
    /// "settles", "above_range" or "unbounded" (envelope model).
    pub tail: &'static str,
    /// Share of ∫φ² where the local amplitude amax·|φ| is below the data's smallest amplitude.
    pub below_data_share: Option<f64>,
    /// What Eq. 12 below its data adds to H̄ at amax (against holding it at its value there).
    pub below_data_excess: Option<f64>,
    /// Where the shape came from.
    pub shape_source: String,
    /// Points of the shape, and λ_vdP in closed form √(∫φ²/∫φ⁴).
    pub shape_points: usize,
    /// √(∫φ²/∫φ⁴) of the shape.
    pub lambda_vdp_closed_form: f64,
}

fn settled(p: &vivpeak::response::Peak) -> Option<f64> {
    p.settled().filter(|a| a.is_finite())
}

fn tail_name(t: Tail) -> &'static str {
    match t {
        Tail::Settles => "settles",
        Tail::AboveRange { .. } => "above_range",
        Tail::Unbounded => "unbounded",
    }
}

/// Largest change of |φ| between neighbouring points that are near a node (|φ| < 0.1 at
/// one of them, or φ changing sign between them) before a shape counts as coarse there
/// (about 30 points a half wave; the corpus found answers off by up to 2 % with
/// `below_data = "extrapolate"` at 0.1).
const COARSE_NODE_STEP: f64 = 0.05;

/// The largest |Δφ| between neighbouring points near a node (see [`COARSE_NODE_STEP`]).
fn coarsest_step_near_nodes(phi: &[f64]) -> f64 {
    phi.windows(2)
        .filter(|w| w[0].abs().min(w[1].abs()) < 0.1 || w[0] * w[1] < 0.0)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f64::max)
}

/// The rigid-deck peaks at one damping level (envelope, DF, van der Pol).
#[derive(Debug, Clone, Copy)]
struct RigidPeaks {
    envelope: Option<Peak>,
    df: Option<Peak>,
    vdp: Option<Peak>,
}

/// Computes the `[bridge]` job of `case` with the case's models.
///
/// The modes are independent: they are computed on a few threads (at most one per mode and
/// per available core), each mode's rows and warnings kept in the order of the case.
pub fn run_bridge(
    case: &Case,
    models: &Models,
    warnings: &mut Vec<String>,
) -> Result<Option<Vec<ModeJson>>, InputError> {
    let Some(bridge) = case.bridge.as_ref() else {
        return Ok(None);
    };
    let env = models.envelope.as_ref().map(|(e, _)| e);
    let vdp = models.vdp.as_ref().map(|v| v.0);
    let n = bridge.modes.len();
    let threads = threads();
    // The rigid answers depend on the damping level only, which modes of the same mass and
    // damping ratios share: each distinct level is solved once.
    let mut levels: Vec<u64> = bridge
        .modes
        .iter()
        .flat_map(|m| {
            bridge.damping.iter().map(|&xi| {
                let sc = scruton(m.mass, xi, &case.air, &case.section);
                case.section.damping_level(sc).to_bits()
            })
        })
        .collect();
    levels.sort_unstable();
    levels.dedup();
    // The tables of every mode (the bulk of the work), one task per mode and model, the
    // largest first, and the rigid deck's solvers and peaks as one more task; then each
    // mode's damping ratios.
    let dists: Vec<OnceLock<SpanDistribution>> = (0..n).map(|_| OnceLock::new()).collect();
    let dist = |i: usize| dists[i].get_or_init(|| bridge.modes[i].shape.distribution());
    let lo = env.and_then(|e| e.data_range()).map(|r| r.0);
    let mut built = parallel(3 * n + 1, threads, |t| {
        if t == n {
            let rigid = (|| {
                Ok(RigidSolvers {
                    envelope: env.map(SteadySolver::new).transpose()?,
                    df: models.family.as_ref().map(family_solvers).transpose()?,
                    vdp: vdp.map(SteadySolver::new).transpose()?,
                })
            })();
            return Built::Rigid(rigid.map(|rigid| {
                levels
                    .iter()
                    .map(|&l| (l, rigid.peaks(f64::from_bits(l))))
                    .collect()
            }));
        }
        let (kind, i) = if t < n {
            (0, t)
        } else {
            ((t - 1) / n, (t - 1) % n)
        };
        match kind {
            0 => Built::Df(
                models
                    .family
                    .as_ref()
                    .map(|f| df_solvers(f, dist(i)))
                    .transpose(),
            ),
            1 => Built::Env((|| {
                let Some(e) = env else {
                    return Ok(Box::new((None, None)));
                };
                // Eq. 12 gives the table held below its data and the one as it is; the
                // measured boundary (fit = "none") only the held one.
                let (held, plain) = SpanAverage::of_envelope_model(e, lo, dist(i));
                let held = SteadySolver::new(held)?;
                let plain = plain.map(SteadySolver::new).transpose()?;
                Ok(Box::new(match plain {
                    Some(plain) if !bridge.hold_envelope => (Some(plain), Some(held)),
                    plain => (Some(held), plain),
                }))
            })()),
            _ => Built::Vdp(
                vdp.map(|v| span_solver(v, dist(i)))
                    .transpose()
                    .map(Box::new),
            ),
        }
    })
    .into_iter();
    let mut tables: Vec<ModeTables> = (0..n)
        .map(|_| ModeTables {
            df: None,
            env: None,
            other_env: None,
            vdp: None,
        })
        .collect();
    let mut rigid_peaks = HashMap::new();
    for t in 0..3 * n + 1 {
        let i = if t < n { t } else { (t + n - 1) % n };
        let m = &mut tables[i];
        let err = |e| crate::diag::internal(&case.path, e);
        match built.next().expect("one result per task") {
            Built::Rigid(r) => rigid_peaks = r.map_err(err)?,
            Built::Df(x) => m.df = x.map_err(err)?,
            Built::Env(pair) => (m.env, m.other_env) = *pair.map_err(err)?,
            Built::Vdp(x) => m.vdp = *x.map_err(err)?,
        }
    }
    let results: Vec<Result<ModeResult, InputError>> = parallel(n, threads, |i| {
        bridge_mode(
            case,
            models,
            bridge,
            &bridge.modes[i],
            &tables[i],
            &rigid_peaks,
        )
    });
    let mut rows = Vec::new();
    for result in results {
        let (r, w) = result?;
        rows.extend(r);
        warnings.extend(w);
    }
    Ok(Some(rows))
}

/// The rigid-deck solvers of the case's models.
struct RigidSolvers<'m> {
    envelope: Option<SteadySolver<&'m vivpeak::aero::EnvelopeModel>>,
    df: Option<Vec<SteadySolver<vivpeak::aero::Curve>>>,
    vdp: Option<SteadySolver<vivpeak::aero::VanDerPol>>,
}

impl RigidSolvers<'_> {
    fn peaks(&self, level: f64) -> RigidPeaks {
        RigidPeaks {
            envelope: self.envelope.as_ref().map(|s| s.peak(level)),
            // Rigid DF: only the peak of each curve is needed here.
            df: self.df.as_ref().map(|s| {
                vivpeak::response::rigid::largest_peak(s, level).map_or(
                    Peak {
                        amplitude: 0.0,
                        tail: Tail::Settles,
                        extrapolated: false,
                    },
                    |b| b.1,
                )
            }),
            vdp: self.vdp.as_ref().map(|s| s.peak(level)),
        }
    }
}

type EnvSolver<'m> = SteadySolver<SpanAverage<&'m vivpeak::aero::EnvelopeModel>>;

/// The span-average tables of one mode, as solvers.
struct ModeTables<'m> {
    df: Option<Vec<SteadySolver<SpanAverage<vivpeak::aero::Curve>>>>,
    env: Option<EnvSolver<'m>>,
    other_env: Option<EnvSolver<'m>>,
    vdp: Option<SteadySolver<SpanAverage<vivpeak::aero::VanDerPol>>>,
}

/// One task's tables (or the rigid peaks by damping level); an error is a table whose
/// values are not finite (an internal error).
enum Built<'m> {
    Rigid(vivpeak::error::Result<HashMap<u64, RigidPeaks>>),
    Df(vivpeak::error::Result<Option<Vec<SteadySolver<SpanAverage<vivpeak::aero::Curve>>>>>),
    Env(vivpeak::error::Result<Box<(Option<EnvSolver<'m>>, Option<EnvSolver<'m>>)>>),
    Vdp(vivpeak::error::Result<Box<Option<SteadySolver<SpanAverage<vivpeak::aero::VanDerPol>>>>>),
}

/// The rows of one mode and its warnings.
type ModeResult = (Vec<ModeJson>, Vec<String>);

/// One mode at every damping ratio: its span-average tables (built once), then the peaks.
fn bridge_mode(
    case: &Case,
    models: &Models,
    bridge: &Bridge,
    mode: &BridgeMode,
    tables: &ModeTables,
    rigid: &HashMap<u64, RigidPeaks>,
) -> Result<ModeResult, InputError> {
    let (air, section) = (&case.air, &case.section);
    let d = section.depth;
    let env = models.envelope.as_ref().map(|(e, _)| e);
    let mut rows = Vec::with_capacity(bridge.damping.len());
    let mut warnings = Vec::new();
    let lo = env.and_then(|e| e.data_range()).map(|r| r.0);
    let (flex_env, other_env) = (&tables.env, &tables.other_env);
    // The measured boundary (fit = "none") is not defined below its data: always held.
    let hold = bridge.hold_envelope || env.is_some_and(|e| e.eq12().is_none());
    let (flex_df, flex_vdp) = (&tables.df, &tables.vdp);
    let f = mode.omega / (2.0 * PI);
    let lambda_vdp_closed_form = mode.shape.vdp_correction();
    let allowable = bridge.limit.metres(mode.omega);
    let lock_in = match (&models.family, section.strouhal) {
        (Some(fam), _) => {
            let (lo, hi) = fam.ur_range();
            Some([lo * f * d, hi * f * d])
        }
        (None, Some(st)) => Some([0.8 * f * d / st, 1.2 * f * d / st]),
        _ => None,
    };
    let req_level = match flex_env.as_ref() {
        Some(s) => {
            required_level(s, allowable / d).map_err(|e| crate::diag::internal(&case.path, e))?
        }
        None => None,
    };
    // A level at or below 0 needs no damping at all: the section's own aerodynamic damping
    // already keeps the peak below the limit (the level is finite here, so max is safe).
    let damping_required =
        req_level.map(|h| (h * air.density * d * d / (2.0 * mode.mass)).max(0.0));
    let mut held_share: f64 = 0.0;
    let mut excess_worst: Option<(f64, f64, f64)> = None;
    for &xi in &bridge.damping {
        let sc = scruton(mode.mass, xi, air, section);
        let level = section.damping_level(sc);
        let pe = flex_env.as_ref().map(|s| s.peak(level));
        let rigid = rigid[&level.to_bits()];
        let pr = rigid.envelope;
        let df = flex_df
            .as_ref()
            .map(|s| describing_function_flexible(s, level));
        let dfr = rigid.df;
        let pv = flex_vdp.as_ref().map(|s| s.peak(level));
        let rv = rigid.vdp;
        let amax = pe.as_ref().and_then(settled);
        let amax_other = other_env.as_ref().and_then(|s| settled(&s.peak(level)));
        let (amax_hold, amax_extrapolate) = match (lo, hold) {
            (None, _) => (None, amax),
            (Some(_), true) => (amax, amax_other),
            (Some(_), false) => (amax_other, amax),
        };
        let (u_peak, source) = match (df.and_then(|x| x.ur_peak), section.strouhal) {
            (Some(ur), _) => (Some(ur * f * d), Some("df")),
            (None, Some(st)) => (Some(f * d / st), Some("strouhal")),
            _ => (None, None),
        };
        if let (Some(s), Some(x)) = (&flex_df, df) {
            if let Some(a) = settled(&x.peak) {
                let best = s
                    .iter()
                    .find(|c| Some(c.model().model().ur()) == x.ur_peak)
                    .map_or(0.0, |c| c.model().below_data_share(a));
                held_share = held_share.max(best);
            }
        }
        let (share, excess) = match (&flex_env, amax) {
            (Some(s), Some(a)) => {
                let ex = s.model().below_data_excess(a);
                let hb = s.model().h1(a);
                if ex.abs() > 0.0 && excess_worst.is_none_or(|w| ex.abs() / hb.abs() > w.0) {
                    excess_worst = Some((ex.abs() / hb.abs().max(1e-300), xi, ex));
                }
                (Some(s.model().below_data_share(a)), Some(ex))
            }
            _ => (None, None),
        };
        rows.push(ModeJson {
            name: mode.name.clone(),
            omega: mode.omega,
            frequency_hz: f,
            damping: xi,
            scruton: sc,
            amax,
            amax_rigid: pr.as_ref().and_then(settled),
            amax_hold,
            amax_extrapolate,
            below_data_rule: match (lo, hold) {
                (None, _) => "none (no data range)",
                (Some(_), true) => "hold",
                (Some(_), false) => "extrapolate",
            },
            lambda: match (&pe, &pr) {
                (Some(a), Some(b)) => correction_factor(a, b),
                _ => None,
            },
            amax_df: df.as_ref().and_then(|x| settled(&x.peak)),
            lambda_df: match (&df, &dfr) {
                (Some(a), Some(b)) => correction_factor(&a.peak, b),
                _ => None,
            },
            amax_vdp: pv.as_ref().and_then(settled),
            lambda_vdp: match (&pv, &rv) {
                (Some(a), Some(b)) => correction_factor(a, b),
                _ => None,
            },
            amax_m: amax.map(|a| a * d),
            acceleration: amax.map(|a| mode.omega * mode.omega * a * d),
            u_peak,
            allowable_m: allowable,
            passes: amax.map(|a| a * d <= allowable),
            damping_required,
            mass: mode.mass,
            level,
            amax_rigid_df: dfr.as_ref().and_then(settled),
            amax_rigid_vdp: rv.as_ref().and_then(settled),
            ur_peak: df.and_then(|x| x.ur_peak),
            u_peak_source: source,
            u_lock_in: lock_in,
            allowable_rule: bridge.limit.name(),
            extrapolated: pe.is_some_and(|p| p.extrapolated),
            tail: pe.map_or("settles", |p| tail_name(p.tail)),
            below_data_share: share,
            below_data_excess: excess,
            shape_source: mode.source.clone(),
            shape_points: mode.shape.x().len(),
            lambda_vdp_closed_form,
        });
    }
    // The span averages are sums over the shape's own points: near a node, where H(a|φ|)
    // is steepest (Eq. 12's first term), a coarse export does not resolve it.
    let step = coarsest_step_near_nodes(mode.shape.phi());
    if step > COARSE_NODE_STEP {
        warnings.push(format!(
            "{}: the mode shape is coarse near its nodes (|φ| changes by up to {step:.3} between neighbouring points where |φ| < 0.1): H̄ is summed over the given points, which do not resolve H1* there; under below_data = \"hold\" the effect is below 1e-3, with \"extrapolate\" up to a few per cent: give more points near the nodes",
            mode.name
        ));
    }
    if held_share > 0.0 {
        warnings.push(format!(
            "{}: at the DF peaks up to {:.2} % of ∫φ² lies below the family's smallest amplitude; there H1* is held at its value at that amplitude",
            mode.name,
            100.0 * held_share
        ));
    }
    if let Some((rel, xi, ex)) = excess_worst {
        if rel > 1e-3 {
            warnings.push(format!(
                "{}: near the mode's nodes the local amplitude is below the envelope's data; Eq. 12 extrapolated there adds ΔH̄ = {ex:.4} ({:.1} % of H̄) at ξ0 = {xi}",
                mode.name,
                100.0 * rel
            ));
        }
    }
    Ok((rows, warnings))
}
