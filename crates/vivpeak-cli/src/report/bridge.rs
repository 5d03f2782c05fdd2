//! Figures of the flexible-bridge job, read from the report's JSON rows (`"modes"`, the
//! contract of the bridge issue), so that they follow the contract rather than a Rust type:
//! peak amplitude and mode-shape correction factor against ξ0 for each mode and model
//! (paper Figs. 13 and 14).

use super::figure::{Figure, Series, Style};
use serde_json::Value;

fn f(v: &Value, key: &str) -> Option<f64> {
    v.get(key).and_then(Value::as_f64)
}

/// The mode names in order of first appearance.
fn mode_names(rows: &[Value]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for r in rows {
        if let Some(n) = r.get("name").and_then(Value::as_str) {
            if !names.iter().any(|m| m == n) {
                names.push(n.to_string());
            }
        }
    }
    names
}

/// (ξ0 in %, value of `key`) for the rows of one mode.
fn curve(rows: &[Value], mode: &str, key: &str) -> Vec<(f64, f64)> {
    rows.iter()
        .filter(|r| r.get("name").and_then(Value::as_str) == Some(mode))
        .filter_map(|r| Some((100.0 * f(r, "damping")?, f(r, key)?)))
        .collect()
}

/// Peak amplitude (m) against the damping ratio for every mode: envelope model, DF model
/// and van der Pol where the rows have them.
pub fn peak_figure(rows: &[Value], depth: f64) -> Option<Figure> {
    if rows.is_empty() {
        return None;
    }
    let mut series = Vec::new();
    for m in mode_names(rows) {
        for (key, label, style) in [
            ("amax", "envelope", Style::Line),
            ("amax_df", "DF", Style::Dashed),
            ("amax_vdp", "van der Pol", Style::Markers),
        ] {
            let pts: Vec<(f64, f64)> = curve(rows, &m, key)
                .into_iter()
                .map(|(x, a)| (x, a * depth))
                .collect();
            if !pts.is_empty() {
                series.push(Series::new(format!("{m}, {label}"), pts, style));
            }
        }
    }
    Some(Figure {
        id: "modes-peak".into(),
        title: "Peak amplitude of each vertical mode".into(),
        caption: "Peak VIV amplitude at the mode's antinode against the mechanical damping ratio, for the envelope model (Eq. 10b with H1*max), the describing-function model (maximum over Ur) and van der Pol (cf. the paper's Figs. 13a and 14a).".into(),
        x_label: "damping ratio ξ0 [%]".into(),
        y_label: "peak amplitude ymax [m]".into(),
        x_log: false,
        series,
    })
}

/// The mode-shape correction factor λ = Amax(flexible)/Amax(rigid) against ξ0.
pub fn lambda_figure(rows: &[Value]) -> Option<Figure> {
    if rows.is_empty() {
        return None;
    }
    let mut series = Vec::new();
    for m in mode_names(rows) {
        for (key, label, style) in [
            ("lambda", "envelope", Style::Line),
            ("lambda_df", "DF", Style::Dashed),
            ("lambda_vdp", "van der Pol", Style::Markers),
        ] {
            let pts = curve(rows, &m, key);
            if !pts.is_empty() {
                series.push(Series::new(format!("{m}, {label}"), pts, style));
            }
        }
    }
    Some(Figure {
        id: "modes-lambda".into(),
        title: "Mode-shape correction factor".into(),
        caption: "λ = Amax of the flexible deck over Amax of a rigid deck at the same Scruton number, for each model; van der Pol's is √(∫φ²/∫φ⁴), independent of ξ0 (cf. the paper's Figs. 13b and 14b).".into(),
        x_label: "damping ratio ξ0 [%]".into(),
        y_label: "correction factor λ [–]".into(),
        x_log: false,
        series,
    })
}
