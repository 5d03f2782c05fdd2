//! `[simulate] mode = "..."` with `damping = ξ0`: the single-mode flexible deck (Eq. 10b) of
//! one `[bridge]` mode, integrated in time.
//!
//! The generalised coordinate q of the mode (max|φ| = 1, so the antinode amplitude is a·D)
//! obeys the sectional equation with H1* replaced by the span average H̄(a) and m by the
//! mode's equivalent mass m_eq; Sc comes from m_eq and ξ0. H̄ is built exactly as the
//! `[bridge]` job builds it (same constructors, same `below_data` hold rule for the
//! envelope; tabulated curves are always held below their data), so the record's steady
//! amplitude is set beside the bridge job's own algebra. Van der Pol runs with its true
//! cubic force, ε scaled by ∫φ⁴/∫φ².
//!
//! The mode's ω and m_eq are used. `mass`, `omega` or `frequency` in `[simulate]` may be
//! left out; when given they must agree with the mode's within [`AGREE`] (a check that the
//! user simulates the mode they think), else the case is refused.
//!
//! The simulation itself is the library's ([`vivpeak::simulate::study`], with a
//! [`vivpeak::simulate::study::Mode`]); this module finds the mode and checks the keys.

use super::simulate::{validate, RawSimulate, SimulateSpec};
use crate::case::bridge::{Bridge, BridgeMode};
use crate::diag::{did_you_mean, finite, InputError, Source};
use toml::Spanned;
use vivpeak::section::{scruton, Air, Section};
use vivpeak::simulate::study::Mode;

/// Largest relative difference accepted between `[simulate] mass`/`omega`/`frequency` and
/// the mode's own values (they are printed rounded elsewhere, e.g. by the bridge tables).
pub const AGREE: f64 = 1e-3;

/// The bridge mode a `[simulate]` table runs.
#[derive(Debug, Clone)]
pub struct SimMode {
    /// Its name in `[bridge]`.
    pub name: String,
    /// The mode (ω, m_eq, shape with max|φ| = 1).
    pub mode: BridgeMode,
    /// `[bridge] below_data = "hold"`: the envelope is held at its value at the data's
    /// smallest amplitude below it, as in the bridge job.
    pub hold_envelope: bool,
}

impl SimMode {
    /// The mode as the library simulates it (Eq. 10b).
    pub fn library(&self) -> Mode {
        Mode {
            shape: self.mode.shape.clone(),
            hold_below_data: self.hold_envelope,
        }
    }
}

/// Validates a `[simulate]` table with `mode` (and `damping`) against the case's `bridge`.
pub(super) fn validate_mode(
    src: &Source,
    raw: &RawSimulate,
    air: &Air,
    section: &Section,
    bridge: Option<&Bridge>,
) -> Result<SimulateSpec, InputError> {
    let key = |k: &str| format!("[simulate] {k}");
    let m = raw.mode.as_ref().expect("called with a mode");
    let name = m.get_ref().as_str().trim().to_string();
    if name.is_empty() {
        return Err(src.error(
            Some(m.span()),
            &key("mode"),
            "must name a mode, e.g. \"mode 1\"",
        ));
    }
    let d = raw.damping.as_ref().ok_or_else(|| {
        src.error(
            Some(m.span()),
            &key("mode"),
            "a mode needs `damping` (its damping ratio ξ0) as well",
        )
    })?;
    let xi = finite(src, d, &key("damping"))?;
    vivpeak::section::check_damping_ratio(xi)
        .map_err(|why| src.error(Some(d.span()), &key("damping"), why))?;
    let Some(bridge) = bridge else {
        return Err(src.error(
            Some(m.span()),
            &key("mode"),
            format!("the case has no [bridge] to take the mode \"{name}\" from: add [[bridge.mode]] entries or a [bridge.girder], or simulate a section with `scruton`"),
        ));
    };
    let names: Vec<&str> = bridge.modes.iter().map(|b| b.name.as_str()).collect();
    let Some(mode) = bridge.modes.iter().find(|b| b.name == name) else {
        let hint = did_you_mean(&name, names.iter().copied())
            .map(|n| format!(" did you mean \"{n}\"?"))
            .unwrap_or_default();
        let list: Vec<String> = names.iter().map(|n| format!("\"{n}\"")).collect();
        return Err(src.error(
            Some(m.span()),
            &key("mode"),
            format!(
                "[bridge] has no mode named \"{name}\";{hint} (its modes: {})",
                list.join(", ")
            ),
        ));
    };
    // The mode's own ω and m_eq; the keys of [simulate], when given, only have to agree.
    let agree = |v: &Option<Spanned<f64>>, k: &str, scale: f64, want: f64, unit: &str| {
        let Some(v) = v else { return Ok(()) };
        let x = finite(src, v, &key(k))? * scale;
        if (x - want).abs() <= AGREE * want.abs() {
            Ok(())
        } else {
            Err(src.error(
                Some(v.span()),
                &key(k),
                format!(
                    "{} {unit} disagrees with the mode \"{name}\" of [bridge] ({} {unit}); leave `{k}` out (the mode's value is used) or make it agree within {} %",
                    x / scale,
                    want / scale,
                    100.0 * AGREE
                ),
            ))
        }
    };
    agree(&raw.mass, "mass", 1.0, mode.mass, "kg/m")?;
    agree(&raw.omega, "omega", 1.0, mode.omega, "rad/s")?;
    agree(
        &raw.frequency,
        "frequency",
        std::f64::consts::TAU,
        mode.omega,
        "Hz",
    )?;
    // Every other key is validated as for a section of mass m_eq, frequency ω and the
    // mode's Scruton number (values placed at the `mode` key, for the line of any error).
    let at = |x: f64| Some(Spanned::new(m.span(), x));
    let mut r = raw.clone();
    r.mode = None;
    r.damping = None;
    r.scruton = at(scruton(mode.mass, xi, air, section));
    r.mass = at(mode.mass);
    r.omega = at(mode.omega);
    r.frequency = None;
    let mut spec = validate(src, &r, air, section, Some(bridge))?;
    spec.damping = xi;
    spec.mode = Some(SimMode {
        name,
        mode: mode.clone(),
        hold_envelope: bridge.below_data == crate::case::bridge::BelowData::Hold,
    });
    Ok(spec)
}
