//! Figures of the flexible-bridge job, from the study's typed mode rows
//! ([`vivpeak::study::ModeRow`]): peak amplitude and mode-shape correction factor against ξ0
//! for each mode and model (paper Figs. 13 and 14), the aerodynamic damping (Fig. 15), the
//! shapes (Figs. 11 and 12), and the designer's table.

use super::figure::{Figure, Series, Style};
use vivpeak::study::ModeRow;

/// A number of a mode row.
type Field = fn(&ModeRow) -> Option<f64>;

/// The mode names in order of first appearance.
fn mode_names(rows: &[ModeRow]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for r in rows {
        if !names.contains(&r.name) {
            names.push(r.name.clone());
        }
    }
    names
}

/// (ξ0 in %, `field`) for the rows of one mode.
fn curve(rows: &[ModeRow], mode: &str, field: Field) -> Vec<(f64, f64)> {
    rows.iter()
        .filter(|r| r.name == mode)
        .filter_map(|r| Some((100.0 * r.damping, field(r)?)))
        .collect()
}

/// Peak amplitude (m) against the damping ratio for every mode: envelope model, DF model
/// and van der Pol where the rows have them.
pub fn peak_figure(rows: &[ModeRow], depth: f64) -> Option<Figure> {
    if rows.is_empty() {
        return None;
    }
    let mut series = Vec::new();
    for (k, m) in mode_names(rows).into_iter().enumerate() {
        let fields: [(Field, &str, Style); 3] = [
            (|r| r.amax, "envelope", Style::Line),
            (|r| r.amax_df, "DF", Style::Dashed),
            (|r| r.amax_vdp, "van der Pol", Style::Markers),
        ];
        for (key, label, style) in fields {
            let pts: Vec<(f64, f64)> = curve(rows, &m, key)
                .into_iter()
                .map(|(x, a)| (x, a * depth))
                .collect();
            if !pts.is_empty() {
                series.push(Series::new(format!("{m}, {label}"), pts, style).in_colour(k));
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
pub fn lambda_figure(rows: &[ModeRow]) -> Option<Figure> {
    if rows.is_empty() {
        return None;
    }
    let mut series = Vec::new();
    for (k, m) in mode_names(rows).into_iter().enumerate() {
        let fields: [(Field, &str, Style); 3] = [
            (|r| r.lambda, "envelope", Style::Line),
            (|r| r.lambda_df, "DF", Style::Dashed),
            (|r| r.lambda_vdp, "van der Pol", Style::Markers),
        ];
        for (key, label, style) in fields {
            let pts = curve(rows, &m, key);
            if !pts.is_empty() {
                series.push(Series::new(format!("{m}, {label}"), pts, style).in_colour(k));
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

/// The mode shapes φ(x), normalised to max |φ| = 1 (paper Figs. 11 and 12).
pub fn shapes_figure(bridge: &crate::case::bridge::Bridge) -> Option<Figure> {
    if bridge.modes.is_empty() {
        return None;
    }
    let series = bridge
        .modes
        .iter()
        .map(|m| {
            let (x, phi) = (m.shape.x(), m.shape.phi());
            Series::new(
                format!(
                    "{} ({:.3} Hz)",
                    m.name,
                    m.omega / (2.0 * std::f64::consts::PI)
                ),
                x.iter().copied().zip(phi.iter().copied()).collect(),
                Style::Line,
            )
        })
        .collect();
    Some(Figure {
        id: "mode-shapes".into(),
        title: "Vertical mode shapes".into(),
        caption: "The mode shapes used, normalised to max |φ| = 1 (cf. the paper's Figs. 11 and 12). Shapes from the girder model are first approximations: the paper's finite-element shapes are not published.".into(),
        x_label: "position along the deck x [m]".into(),
        y_label: "mode shape φ [–]".into(),
        x_log: false,
        series,
    })
}

/// The equivalent aerodynamic damping ratio ρD²H(A)/(2m) of the three models for the first
/// mode's equivalent mass (paper Fig. 15): positive values are negative damping (energy in).
pub fn aero_damping_figure(
    case: &crate::case::Case,
    models: &crate::run::Models,
    rows: &[ModeRow],
) -> Option<Figure> {
    use vivpeak::aero::AeroDamping;
    let first = rows.first()?;
    let (mode, mass) = (first.name.clone(), first.mass);
    let scale = case.air.density * case.section.depth * case.section.depth / (2.0 * mass);
    let hi = models
        .points
        .iter()
        .map(|p| p.amplitude)
        .fold(0.0, f64::max)
        .max(0.01)
        * 1.2;
    let grid: Vec<f64> = (1..=300).map(|i| hi * i as f64 / 300.0).collect();
    // Clip to the data's H1* range widened by half of it: Eq. 12 may shoot off below the
    // smallest data amplitude and flatten everything else.
    let hmax = models
        .points
        .iter()
        .map(|p| p.h1)
        .fold(f64::NEG_INFINITY, f64::max);
    let hmin = models
        .points
        .iter()
        .map(|p| p.h1)
        .fold(f64::INFINITY, f64::min);
    let margin = 0.5 * (hmax - hmin).abs().max(1.0);
    let sample = |m: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> {
        grid.iter()
            .map(|&a| (a, m(a)))
            .filter(|p| {
                p.1.is_finite()
                    && (!hmax.is_finite() || (p.1 <= hmax + margin && p.1 >= hmin - margin))
            })
            .map(|(a, h)| (a, 100.0 * scale * h))
            .collect()
    };
    let mut series = Vec::new();
    if let Some((e, _)) = &models.envelope {
        series.push(Series::new(
            "envelope model, H1*max",
            sample(&|a| e.h1(a)),
            Style::Line,
        ));
    }
    if let Some(fam) = &models.family {
        // The curves at the Ur of the DF peaks of this mode at its lowest and highest damping.
        let mut urs: Vec<f64> = rows
            .iter()
            .filter(|r| r.name == mode)
            .filter_map(|r| r.ur_peak)
            .collect();
        urs.dedup();
        let picks: Vec<f64> = match (urs.first(), urs.last()) {
            (Some(&a), Some(&b)) if a != b => vec![a, b],
            (Some(&a), _) => vec![a],
            _ => fam.curves().iter().take(2).map(|c| c.ur()).collect(),
        };
        for ur in picks {
            if let Some(c) = fam.curves().iter().find(|c| c.ur() == ur) {
                series.push(Series::new(
                    format!("DF model, Ur = {ur}"),
                    sample(&|a| c.h1(a)),
                    Style::Dashed,
                ));
            }
        }
    }
    if let Some((v, _)) = &models.vdp {
        series.push(Series::new(
            "van der Pol model",
            sample(&|a| v.h1(a)),
            Style::Thin,
        ));
    }
    if series.is_empty() {
        return None;
    }
    Some(Figure {
        id: "aero-damping".into(),
        title: format!("Equivalent aerodynamic damping ratio, {mode}"),
        caption: format!(
            "−ξ_aero = ρD²H1*(A)/(2m) with the equivalent mass of {mode} (m = {mass:.0} kg/m): the negative aerodynamic damping each model feeds in at amplitude A (cf. the paper's Fig. 15)."
        ),
        x_label: "amplitude A = y/D [–]".into(),
        y_label: "−ξ_aero [%]".into(),
        x_log: false,
        series,
    })
}

/// A per-mode summary table in HTML: the numbers a designer checks at every damping ratio.
pub fn summary_html(rows: &[ModeRow]) -> String {
    use crate::table::num;
    let mut out = String::new();
    for m in mode_names(rows) {
        let cells: Vec<Vec<String>> = rows
            .iter()
            .filter(|r| r.name == m)
            .map(|r| {
                let pass = match r.passes {
                    Some(true) => "pass".to_string(),
                    Some(false) => "FAIL".to_string(),
                    None => "—".to_string(),
                };
                vec![
                    num(Some(100.0 * r.damping), 3),
                    num(Some(r.scruton), 4),
                    num(r.amax_m, 4),
                    num(r.acceleration, 4),
                    num(r.u_peak, 4),
                    num(Some(r.allowable_m), 4),
                    pass,
                    num(r.damping_required.map(|x| 100.0 * x), 3),
                ]
            })
            .collect();
        out.push_str(&format!("<h3>{}</h3>", super::page::esc(&m)));
        out.push_str(&super::page::table(
            &[
                "ξ0 [%]",
                "Sc",
                "peak y [m]",
                "acceleration [m/s²]",
                "U at peak [m/s]",
                "allowable [m]",
                "check",
                "ξ0 required [%]",
            ],
            &cells,
        ));
    }
    out
}
