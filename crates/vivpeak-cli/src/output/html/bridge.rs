//! Figures of the flexible-bridge job, from the study's typed mode rows
//! ([`vivpeak::study::ModeRow`]): peak amplitude and mode-shape correction factor against ξ0
//! for each mode and model (paper Figs. 13 and 14), the aerodynamic damping (Fig. 15), the
//! shapes (Figs. 11 and 12), and the designer's table.

use super::figure::{
    mode_colour, split_inside, Colour, Entry, Figure, Series, Shade, Style, Swatch, DF, ENVELOPE,
    VAN_DER_POL,
};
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

/// (ξ0 in %, `field`, extrapolated) for the rows of one mode.
fn curve(rows: &[ModeRow], mode: &str, field: Field) -> Vec<(f64, f64, bool)> {
    rows.iter()
        .filter(|r| r.name == mode)
        .filter_map(|r| Some((100.0 * r.damping, field(r)?, r.extrapolated)))
        .collect()
}

/// The key to the line styles of the bridge figures (colour = mode, style = model).
fn style_key(extrapolated: bool, allowable: bool) -> Vec<Entry> {
    let grey = Colour::Rgb(60, 60, 60);
    let mut out = vec![Entry {
        text: "envelope model".into(),
        swatch: Swatch::Series(grey, Style::Line),
    }];
    if extrapolated {
        out.push(Entry {
            text: "envelope beyond its data (extrapolated)".into(),
            swatch: Swatch::Series(grey, Style::Dashed),
        });
    }
    out.push(Entry {
        text: "DF model".into(),
        swatch: Swatch::Series(grey, Style::LineMarkers),
    });
    out.push(Entry {
        text: "van der Pol".into(),
        swatch: Swatch::Series(grey, Style::Markers),
    });
    if allowable {
        out.push(Entry {
            text: "allowable amplitude".into(),
            swatch: Swatch::Series(grey, Style::Dotted),
        });
    }
    out
}

/// The series of one mode and quantity: the envelope model (solid, dashed where
/// extrapolated), the DF model and van der Pol, scaled by `scale`, in colour `c`.
fn mode_series(
    rows: &[ModeRow],
    mode: &str,
    fields: [Field; 3],
    scale: f64,
    c: Colour,
) -> Vec<Series> {
    let mut out = Vec::new();
    let env = curve(rows, mode, fields[0]);
    let pts: Vec<(f64, f64)> = env.iter().map(|p| (p.0, p.1 * scale)).collect();
    let (inside, beyond) = split_inside(&pts, |q| env.iter().any(|p| p.0 == q.0 && !p.2));
    if !inside.is_empty() {
        out.push(
            Series::with_breaks(format!("{mode}, envelope"), inside, Style::Line)
                .coloured(c)
                .unlisted(),
        );
    }
    if !beyond.is_empty() {
        out.push(
            Series::with_breaks(
                format!("{mode}, envelope beyond its data"),
                beyond,
                Style::Dashed,
            )
            .coloured(c)
            .unlisted(),
        );
    }
    for (field, label, style) in [
        (fields[1], "DF", Style::LineMarkers),
        (fields[2], "van der Pol", Style::Markers),
    ] {
        let pts: Vec<(f64, f64)> = curve(rows, mode, field)
            .into_iter()
            .map(|p| (p.0, p.1 * scale))
            .collect();
        if !pts.is_empty() {
            out.push(
                Series::new(format!("{mode}, {label}"), pts, style)
                    .coloured(c)
                    .unlisted(),
            );
        }
    }
    out
}

/// The legend entry of a mode: its colour, name and frequency.
fn mode_entry(rows: &[ModeRow], mode: &str, c: Colour) -> Entry {
    let f = rows
        .iter()
        .find(|r| r.name == mode)
        .map_or(0.0, |r| r.frequency_hz);
    Entry {
        text: format!("{mode} ({} Hz)", vivpeak::study::digits::sig(f, 3)),
        swatch: Swatch::Series(c, Style::Line),
    }
}

/// Peak amplitude (m) against the damping ratio for every mode: envelope model, DF model
/// and van der Pol where the rows have them, each mode's allowable amplitude, the y axis
/// from 0, and the amplitudes within the envelope's data (`range`, A = y/D) shaded.
pub fn peak_figure(rows: &[ModeRow], depth: f64, range: Option<[f64; 2]>) -> Option<Figure> {
    if rows.is_empty() {
        return None;
    }
    let (x0, x1) = rows
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
            (a.min(100.0 * r.damping), b.max(100.0 * r.damping))
        });
    let mut series = Vec::new();
    let mut legend = Vec::new();
    for (k, m) in mode_names(rows).into_iter().enumerate() {
        let c = mode_colour(k);
        series.extend(mode_series(
            rows,
            &m,
            [|r| r.amax, |r| r.amax_df, |r| r.amax_vdp],
            depth,
            c,
        ));
        if let Some(r) = rows.iter().find(|r| r.name == m) {
            series.push(
                Series::new(
                    format!("{m}, allowable"),
                    vec![(x0, r.allowable_m), (x1, r.allowable_m)],
                    Style::Dotted,
                )
                .coloured(c)
                .unlisted(),
            );
        }
        legend.push(mode_entry(rows, &m, c));
    }
    legend.extend(style_key(rows.iter().any(|r| r.extrapolated), true));
    let shades: Vec<Shade> = range
        .map(|[lo, hi]| Shade::Y(lo * depth, hi * depth))
        .into_iter()
        .collect();
    Some(Figure {
        id: "modes-peak".into(),
        title: "Peak amplitude of each vertical mode".into(),
        caption: "Peak VIV amplitude at the mode's antinode against the mechanical damping ratio, for the envelope model (Eq. 10b with H1*max; dashed where the antinode amplitude lies beyond the envelope's data, whose range is shaded), the describing-function model (maximum over Ur) and van der Pol, with each mode's allowable amplitude dotted in its colour (cf. the paper's Figs. 13a and 14a).".into(),
        x_label: "damping ratio ξ0 [%]".into(),
        y_label: "peak amplitude ymax [m]".into(),
        series,
        y_from_zero: true,
        shade_label: (!shades.is_empty()).then(|| "amplitudes within the envelope's data".to_string()),
        shades,
        legend,
        ..Default::default()
    })
}

/// The mode-shape correction factor λ = Amax(flexible)/Amax(rigid) against ξ0.
pub fn lambda_figure(rows: &[ModeRow]) -> Option<Figure> {
    if rows.is_empty() {
        return None;
    }
    let mut series = Vec::new();
    let mut legend = Vec::new();
    for (k, m) in mode_names(rows).into_iter().enumerate() {
        let c = mode_colour(k);
        series.extend(mode_series(
            rows,
            &m,
            [|r| r.lambda, |r| r.lambda_df, |r| r.lambda_vdp],
            1.0,
            c,
        ));
        legend.push(mode_entry(rows, &m, c));
    }
    legend.extend(style_key(rows.iter().any(|r| r.extrapolated), false));
    Some(Figure {
        id: "modes-lambda".into(),
        title: "Mode-shape correction factor".into(),
        caption: "λ = Amax of the flexible deck over Amax of a rigid deck at the same Scruton number, for each model (the envelope dashed where its answer lies beyond its data); van der Pol's is √(∫φ²/∫φ⁴), independent of ξ0 (cf. the paper's Figs. 13b and 14b).".into(),
        x_label: "damping ratio ξ0 [%]".into(),
        y_label: "correction factor λ [–]".into(),
        series,
        legend,
        ..Default::default()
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
        .enumerate()
        .map(|(k, m)| {
            let (x, phi) = (m.shape.x(), m.shape.phi());
            Series::new(
                format!(
                    "{} ({} Hz)",
                    m.name,
                    vivpeak::study::digits::sig(m.omega / (2.0 * std::f64::consts::PI), 3)
                ),
                x.iter().copied().zip(phi.iter().copied()).collect(),
                Style::Line,
            )
            .coloured(mode_colour(k))
        })
        .collect();
    Some(Figure {
        id: "mode-shapes".into(),
        title: "Vertical mode shapes".into(),
        caption: "The mode shapes used, normalised to max |φ| = 1 (cf. the paper's Figs. 11 and 12). Shapes from the girder model are first approximations: the paper's finite-element shapes are not published.".into(),
        x_label: "position along the deck x [m]".into(),
        y_label: "mode shape φ [–]".into(),
        series,
        ..Default::default()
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
    let mut shades = Vec::new();
    if let Some((e, _)) = &models.envelope {
        let range = e.data_range();
        let (inside, beyond) = split_inside(&sample(&|a| e.h1(a)), |p| {
            range.is_none_or(|(l, h)| p.0 >= l && p.0 <= h)
        });
        if !inside.is_empty() {
            series.push(
                Series::with_breaks("envelope model, H1*max", inside, Style::Line)
                    .coloured(ENVELOPE),
            );
        }
        if !beyond.is_empty() {
            series.push(
                Series::with_breaks(
                    "envelope beyond its data (extrapolated)",
                    beyond,
                    Style::Dashed,
                )
                .coloured(ENVELOPE),
            );
        }
        if let Some((l, h)) = range {
            shades.push(Shade::X(l, h));
        }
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
        // The model's blue, darker for the second curve.
        let blues = [DF, Colour::Rgb(16, 60, 110)];
        for (k, ur) in picks.into_iter().enumerate() {
            if let Some(c) = fam.curves().iter().find(|c| c.ur() == ur) {
                series.push(
                    Series::new(
                        format!("DF model, Ur = {ur}"),
                        sample(&|a| c.h1(a)),
                        if k == 0 {
                            Style::Line
                        } else {
                            Style::LineMarkers
                        },
                    )
                    .coloured(blues[k % 2]),
                );
            }
        }
    }
    if let Some((v, _)) = &models.vdp {
        series.push(
            Series::new("van der Pol model", sample(&|a| v.h1(a)), Style::Thin)
                .coloured(VAN_DER_POL),
        );
    }
    if series.is_empty() {
        return None;
    }
    Some(Figure {
        id: "aero-damping".into(),
        title: format!("Equivalent aerodynamic damping ratio, {mode}"),
        caption: format!(
            "−ξ_aero = ρD²H1*(A)/(2m_eq) with the equivalent mass of {mode} (m_eq = {mass:.0} kg/m): the negative aerodynamic damping each model feeds in at amplitude A, the envelope dashed beyond the amplitude range of its data (shaded) (cf. the paper's Fig. 15)."
        ),
        x_label: "amplitude A = y/D [–]".into(),
        y_label: "−ξ_aero [%]".into(),
        series,
        shade_label: (!shades.is_empty()).then(|| super::sectional::DATA_RANGE.to_string()),
        shades,
        ..Default::default()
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
                    // Rounded up, as the verdict's "needs ξ0 ≥": it passes when used.
                    r.damping_required.map_or("—".into(), |x| {
                        vivpeak::study::digits::sig_at_least(100.0 * x)
                    }),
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
