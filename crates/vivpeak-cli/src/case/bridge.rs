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
//! name = "mode 1"                # optional (default "mode N"); distinct, not blank
//! omega = 1.245                   # rad/s, or frequency (Hz)
//! mass = 30.70e3                  # equivalent mass per length (kg/m), or modal_mass (kg,
//!                                 # ∫mφ²dx of the shape as the file gives it; of max |φ| = 1
//!                                 # for a girder_mode), or a `mass` column in the shape file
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

use crate::data::read_table;
use crate::diag::positive;
use crate::diag::{InputError, Source};
use serde::Deserialize;
use std::f64::consts::PI;
use std::path::Path;
use toml::Spanned;
use vivpeak::modes::girder::Girder;
use vivpeak::modes::{merged_order, ModeShape, MIN_SHAPE_POINTS, REPEATED_POINT_TOLERANCE};
pub use vivpeak::study::{BelowData, Bridge, BridgeMode, Limit};

/// `[bridge]` as read.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBridge {
    damping: Spanned<Vec<f64>>,
    allowable: Option<Spanned<f64>>,
    allowable_acceleration: Option<Spanned<f64>>,
    below_data: Option<Spanned<super::shapes::BelowDataKey>>,
    mode: Option<Vec<Spanned<RawMode>>>,
    girder: Option<Spanned<RawGirder>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMode {
    name: Option<Spanned<String>>,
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
    stiffness: Spanned<super::shapes::Numbers>,
    mass: Spanned<super::shapes::Numbers>,
    tension: Option<Spanned<f64>>,
    modes: Option<Spanned<i64>>,
    elements: Option<Spanned<i64>>,
}

fn numbers(
    src: &Source,
    v: &Spanned<super::shapes::Numbers>,
    key: &str,
) -> Result<Vec<f64>, InputError> {
    let list = v.get_ref().0.clone();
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
    crate::diag::whole(src, v, key, 1..=max).map(|n| n as usize)
}

/// Warnings for keys of `[bridge]` that say one thing while another acts: a `[bridge.girder]
/// modes` count below a `girder_mode = N` of the `[[bridge.mode]]` entries, which take mode
/// N of the girder whatever the count (the count applies to a girder alone).
pub fn unused_keys(src: &Source, raw: &RawBridge) -> Vec<String> {
    let top = raw
        .mode
        .iter()
        .flatten()
        .filter_map(|m| m.get_ref().girder_mode.as_ref().map(|g| *g.get_ref()))
        .max();
    match (raw.girder.as_ref().and_then(|g| g.get_ref().modes.as_ref()), top) {
        (Some(m), Some(n)) if n > *m.get_ref() => vec![
            src.error(
                Some(m.span()),
                "[bridge.girder] modes",
                format!(
                    "modes = {} is not what is assessed: the [[bridge.mode]] entries take the girder's modes themselves, up to girder_mode = {n}; the count applies to a [bridge.girder] alone",
                    m.get_ref()
                ),
            )
            .0,
        ],
        _ => Vec::new(),
    }
}

/// The warnings of `[bridge] damping`: a ratio above 5 % (the first such one).
pub fn damping_warnings(b: &Bridge) -> Vec<String> {
    b.damping
        .iter()
        .find_map(|&xi| vivpeak::section::check_damping_ratio(xi).ok().flatten())
        .map(|w| format!("[bridge] damping: {w}"))
        .into_iter()
        .collect()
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
    for &xi in d.get_ref() {
        // A percentage typed as a ratio (0.5 for 0.5 %) is refused: it would pass every mode.
        vivpeak::section::check_damping_ratio(xi)
            .map_err(|why| src.error(Some(d.span()), "[bridge] damping", why))?;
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
    let below_data = match raw.below_data.as_ref().map(|v| *v.get_ref()) {
        None | Some(super::shapes::BelowDataKey::Hold) => BelowData::Hold,
        Some(super::shapes::BelowDataKey::Extrapolate) => BelowData::Extrapolate,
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
            let modes = crate::data::parallel_reads(list.len(), |i| {
                load_mode(src, dir, i, &list[i], girder_modes.as_deref())
            })
            .into_iter()
            .collect::<Result<Vec<_>, _>>()?;
            distinct_names(src, list, &modes)?;
            modes
        }
        (_, Some(gm)) => gm
            .iter()
            .take(girder.as_ref().map_or(0, |g| g.1))
            .cloned()
            .enumerate()
            .map(|(i, m)| BridgeMode::from_girder_mode(i + 1, m))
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
        below_data,
    })
}

/// A blank mode name (refused as each mode is read, and by [`distinct_names`] after).
const BLANK_NAME: &str =
    "is empty; give each mode a name of its own (or leave the key out for \"mode N\")";

/// Refuses two modes of the same name ([`vivpeak::study::bridge::name_problem`], at the
/// lines of the case): the name heads a mode's table and keys its rows in the verdict, so
/// two modes of one name were merged into one (the second's rows under the first's
/// frequency and allowable amplitude, and its required damping lost).
fn distinct_names(
    src: &Source,
    raw: &[Spanned<RawMode>],
    modes: &[BridgeMode],
) -> Result<(), InputError> {
    // The name's own line, or the entry's when the name is the default one.
    let at = |k: usize| {
        let r = &raw[k];
        r.get_ref()
            .name
            .as_ref()
            .map_or_else(|| r.span(), |n| n.span())
    };
    match vivpeak::study::bridge::name_problem(modes) {
        None => Ok(()),
        Some(vivpeak::study::bridge::NameProblem::Blank(j)) => {
            Err(src.error(Some(at(j)), "[[bridge.mode]] name", BLANK_NAME))
        }
        Some(vivpeak::study::bridge::NameProblem::Repeated { first, second }) => {
            let line = src.line_of(at(first).start);
            Err(src.error(
                Some(at(second)),
                "[[bridge.mode]] name",
                format!(
                    "\"{}\" is also the name of mode {} (line {line}); give each mode a name of its own",
                    modes[second].name,
                    first + 1
                ),
            ))
        }
    }
}

/// Refuses a mode whose numbers, each positive and finite, overflow in what is computed from
/// them: the Scruton number 4π m ξ0/(ρBD) and its damping level at the largest ξ0, or the
/// acceleration ω²·A·D of an amplitude A up to the deck's depth. (They came out as `inf` or
/// null, a bridge that "passes" on numbers that were never computed.)
pub fn check_magnitudes(
    src: &Source,
    bridge: &Bridge,
    air: &vivpeak::section::Air,
    section: &vivpeak::section::Section,
) -> Result<(), InputError> {
    let top = bridge.damping.iter().copied().fold(0.0, f64::max);
    for m in &bridge.modes {
        let sc = vivpeak::section::scruton(m.mass, top, air, section);
        let key = format!("[[bridge.mode]] {}", m.name);
        if !(sc.is_finite() && section.damping_level(sc).is_finite()) {
            return Err(src.error(
                None,
                &format!("{key}: mass"),
                format!(
                    "an equivalent mass of {} kg/m gives an infinite Scruton number 4πmξ0/(ρBD) at ξ0 = {top}; check its units",
                    vivpeak::study::digits::sig(m.mass, 4)
                ),
            ));
        }
        if !(m.omega * m.omega * section.depth).is_finite() {
            return Err(src.error(
                None,
                &format!("{key}: omega"),
                format!(
                    "ω = {} rad/s overflows the acceleration ω²·A·D; check its units",
                    vivpeak::study::digits::sig(m.omega, 4)
                ),
            ));
        }
    }
    Ok(())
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
        // The girder's own least (per span), so that 0 and 2 are refused in the same words.
        let least = vivpeak::modes::girder::MIN_ELEMENTS_PER_SPAN * girder.spans().len();
        let n = crate::diag::whole(
            src,
            e,
            "[bridge.girder] elements",
            least as i64..=vivpeak::modes::girder::MAX_ELEMENTS as i64,
        )? as usize;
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
    let name = match &m.name {
        // The name heads the mode's table and keys its rows in the verdict.
        Some(n) if n.get_ref().trim().is_empty() => {
            return Err(src.error(Some(n.span()), "[[bridge.mode]] name", BLANK_NAME))
        }
        Some(n) => n.get_ref().clone(),
        None => format!("mode {}", i + 1),
    };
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
        // The modal mass of the shape as the file gives it (an FE export's generalised
        // mass); a girder mode's is that of its shape scaled to max |φ| = 1.
        (None, Some(b)) if m.girder_mode.is_none() => {
            shape.equivalent_mass_of_modal(positive(src, b, &key("modal_mass"))?)
        }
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

/// Reads a mode-shape CSV (columns `x,phi[,mass]`) with errors naming the line.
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
        let largest = |c: &[f64]| c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let apart = |c: &[f64]| (c[r.second] - c[r.first]).abs() / largest(c);
        // The column that differs by more than the tolerance (φ first).
        let (what, col, name) = match mass0 {
            Some(m) if r.in_mass => ("mass", m, "the largest mass"),
            _ => ("phi", phi0, "max |φ|"),
        };
        t.error_at(
            r.second,
            what,
            format!(
                "x = {} is given twice with different {what}: {} on line {} and {} here, {:.2} % of {name} apart, more than the {} % of an export's rounding (4 significant digits); a mode shape is continuous: give each x once, or the same values",
                x0[r.second],
                col[r.first],
                t.lines[r.first],
                col[r.second],
                100.0 * apart(col),
                100.0 * REPEATED_POINT_TOLERANCE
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
