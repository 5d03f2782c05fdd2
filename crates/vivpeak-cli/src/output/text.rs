//! The human-readable rendering of a [`Report`]: aligned tables on stdout, warnings apart.

use crate::run::Report;
use crate::table::{num, pct, Table};
use std::fmt::Write;
use vivpeak::response::Tail;

/// Largest number of Scruton rows printed in full; longer sweeps are thinned for the terminal
/// (the JSON always has every row).
pub const MAX_TABLE_ROWS: usize = 60;

/// Column headings of the measured-against-models table.
pub const COMPARISON_HEADER: [&str; 7] = [
    "Sc",
    "Ur",
    "A measured",
    "A envelope",
    "error",
    "A van der Pol",
    "error",
];

/// One row of the measured-against-models table.
pub fn comparison_cells(r: &vivpeak::study::Comparison) -> Vec<String> {
    vec![
        num(Some(r.scruton), 4),
        num(r.ur, 4),
        num(Some(r.measured), 4),
        num(r.amax, 4),
        pct(r.error),
        num(r.amax_vdp, 4),
        pct(r.error_vdp),
    ]
}

/// The RMS amplitude error of a fit and its largest relative error, in words.
pub fn amplitude_error(rms: Option<f64>, largest: f64) -> String {
    if largest.is_finite() {
        format!(
            "{} (largest {})",
            num(rms, 3),
            pct(Some(largest)).trim_start_matches('+')
        )
    } else {
        "unbounded: some data lie below the fit's limit P0".to_string()
    }
}

/// Renders `report` as text.
pub fn render(report: &Report) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "vivpeak — {}\nsection B = {} m, D = {} m (B/D = {})\n",
        report.case,
        num(Some(report.section[0]), 4),
        num(Some(report.section[1]), 4),
        num(Some(report.section[0] / report.section[1]), 4)
    );
    if let Some(e) = &report.envelope {
        let how = match (e.origin, e.criterion) {
            ("fit", Some("AICc")) => format!(
                "fitted to {} points, n = {} chosen by AICc ({})",
                report.points.len(),
                e.terms.len(),
                e.aicc
                    .iter()
                    .map(|a| format!("n={}: {:.2}", a.n, a.value))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            ("fit", _) => format!(
                "fitted to {} points, n = {}",
                report.points.len(),
                e.terms.len()
            ),
            _ => "given in the case file".to_string(),
        };
        if let Some(p0) = e.p0 {
            let how = if e.fit == "one-sided" {
                format!("{how}, one-sided: nowhere below the data")
            } else {
                how
            };
            let _ = writeln!(
                out,
                "Envelope H1*max(A) = P0 + Σ P_i exp(−A/c_i)   (Eq. 12, {how})"
            );
            let mut t = Table::new(["term", "P", "c"]);
            t.row(vec!["0".into(), num(Some(p0), 6), "".into()]);
            for (i, term) in e.terms.iter().enumerate() {
                t.row(vec![
                    (i + 1).to_string(),
                    num(Some(term.p), 6),
                    num(Some(term.c), 6),
                ]);
            }
            t.render(&mut out);
        } else {
            let _ = writeln!(
                out,
                "Envelope H1*max(A): the upper boundary of the {} data points, interpolated monotonically (fit = \"none\": no Eq. 12; held below the data, undefined above it)",
                report.points.len()
            );
        }
        let _ = writeln!(
            out,
            "  H1*max(0) = {}: no VIV above Sc = {}",
            num(Some(e.h1_at_zero), 5),
            num(
                Some(
                    e.h1_at_zero * 2.0 * std::f64::consts::PI * report.section[1]
                        / report.section[0]
                ),
                5
            )
        );
        if let (Some(rmse), Some(ra), Some(rel)) =
            (e.rmse, e.amplitude_range, e.max_relative_amplitude)
        {
            let _ = writeln!(
                out,
                "  RMS residual in H1* {}; RMS amplitude error {}; data amplitudes A = {} to {}",
                num(Some(rmse), 4),
                amplitude_error(e.rms_amplitude, rel),
                num(Some(ra[0]), 4),
                num(Some(ra[1]), 4)
            );
        }
        out.push('\n');
    }
    if let Some(v) = &report.vdp {
        let _ = writeln!(
            out,
            "Van der Pol H1*(A) = h0 (1 − ε A²/4): h0 = {}, ε = {}{}\n",
            num(Some(v.h0), 6),
            num(Some(v.epsilon), 6),
            v.rmse
                .map_or(" (given in the case file)".into(), |r| format!(
                    " (fitted to the same points; RMS residual in H1* {})",
                    num(Some(r), 4)
                ))
        );
    }
    if let Some(rows) = &report.identified {
        render_identified(report, rows, &mut out);
    }
    if let Some(rows) = &report.comparison {
        let _ = writeln!(out, "Measured peak amplitudes against the models");
        let mut t = Table::new(COMPARISON_HEADER);
        for r in rows {
            t.row(comparison_cells(r));
        }
        t.render(&mut out);
        let worst = |f: fn(&vivpeak::study::Comparison) -> Option<f64>| {
            let errs: Vec<f64> = rows.iter().filter_map(f).collect();
            (!errs.is_empty()).then(|| {
                let max = errs.iter().map(|e| e.abs()).fold(0.0, f64::max);
                let rms = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt();
                (max, rms)
            })
        };
        if let Some((max, rms)) = worst(|r| r.error) {
            let _ = writeln!(
                out,
                "  envelope model: largest error {:.1} %, RMS {:.1} %",
                100.0 * max,
                100.0 * rms
            );
        }
        if let Some((max, rms)) = worst(|r| r.error_vdp) {
            let _ = writeln!(
                out,
                "  van der Pol:    largest error {:.1} %, RMS {:.1} %",
                100.0 * max,
                100.0 * rms
            );
        }
        out.push('\n');
    }
    if let Some(sweep) = &report.sectional {
        // The rows are streamed: the table keeps the ones it shows, and learns which
        // columns it needs from all of them.
        let n = sweep.len();
        let step = n.div_ceil(MAX_TABLE_ROWS).max(1);
        let parts = sweep.map_chunks(|first, rows| {
            let mut shown = Vec::new();
            let (mut has_df, mut has_band) = (false, false);
            for (j, r) in rows.iter().enumerate() {
                has_df |= r.amax_df.is_some() || r.lock_in.is_some();
                has_band |= r.amax_low.is_some() || r.amax_high.is_some();
                let at = first + j;
                if at % step == 0 || at + 1 == n {
                    shown.push(r.clone());
                }
            }
            (shown, has_df, has_band)
        });
        let (mut shown, mut has_df, mut has_band) = (Vec::new(), false, false);
        for (s, df, band) in parts {
            shown.extend(s);
            has_df |= df;
            has_band |= band;
        }
        let _ = writeln!(
            out,
            "Peak amplitude A = y/D of the rigid section (Eq. 11: H1*max(A) = Sc·B/(2πD))"
        );
        let mut head = vec!["Sc", "level", "A envelope"];
        if has_df {
            head.extend(["A DF", "Ur at peak"]);
        }
        if has_band {
            head.extend(["90 % low", "90 % high"]);
        }
        head.extend(["A van der Pol", "note"]);
        let mut t = Table::new(head);
        for r in &shown {
            let mut cells = vec![
                num(Some(r.scruton), 4),
                num(Some(r.level), 4),
                num(r.amax, 4),
            ];
            if has_df {
                cells.extend([num(r.amax_df, 4), num(r.ur_peak, 4)]);
            }
            if has_band {
                cells.extend([num(r.amax_low, 4), num(r.amax_high, 4)]);
            }
            let note = match (r.tail, r.extrapolated) {
                (Tail::Unbounded, _) => "unbounded growth",
                (Tail::AboveRange { .. }, _) => "above data",
                (_, true) => "extrapolated",
                _ if r.amax == Some(0.0) => "no VIV",
                _ => "",
            };
            cells.extend([num(r.amax_vdp, 4), note.to_string()]);
            t.row(cells);
        }
        t.render(&mut out);
        if step > 1 {
            let _ = writeln!(
                out,
                "  (every {step}th of {} rows shown; --json gives them all)",
                n
            );
        }
        out.push('\n');
        if has_df && n <= MAX_LOCK_IN_COLUMNS {
            render_lock_in(&shown, &mut out);
        }
    }
    out.push_str(&render_modes(report));
    out
}

/// Renders the `[bridge]` rows of `report` (one table per mode), or nothing without them.
pub fn render_modes(report: &Report) -> String {
    let mut out = String::new();
    let Some(rows) = &report.modes else {
        return out;
    };
    let mut names: Vec<&str> = Vec::new();
    for r in rows {
        if !names.contains(&r.name.as_str()) {
            names.push(&r.name);
        }
    }
    // Each mode's table is formatted on its own thread (hundreds of rows of numbers each),
    // then joined in case order.
    use rayon::prelude::*;
    let tables: Vec<String> = names.par_iter().map(|n| render_mode(n, rows)).collect();
    for t in tables {
        out.push_str(&t);
    }
    out
}

/// The text table of the mode called `name`.
fn render_mode(name: &str, rows: &[vivpeak::study::ModeRow]) -> String {
    let mut out = String::new();
    {
        let mode: Vec<&vivpeak::study::ModeRow> = rows.iter().filter(|r| r.name == name).collect();
        let m = mode[0];
        let _ = writeln!(
            out,
            "Mode \"{name}\": ω = {} rad/s (f = {} Hz), m_eq = {} kg/m, shape {} ({} points, λ_vdP = √(∫φ²/∫φ⁴) = {})",
            num(Some(m.omega), 4),
            num(Some(m.frequency_hz), 4),
            num(Some(m.mass), 5),
            m.shape_source,
            m.shape_points,
            num(Some(m.lambda_vdp_closed_form), 5)
        );
        let has_df = mode.iter().any(|r| r.amax_df.is_some());
        let mut head = vec!["ξ0", "Sc", "A flex", "A rigid", "λ"];
        if has_df {
            head.extend(["A DF", "λ DF", "env/DF"]);
        }
        head.extend([
            "A vdP",
            "λ vdP",
            "y (m)",
            "acc (m/s²)",
            "U peak",
            "allow (m)",
            "pass",
            "ξ needed",
        ]);
        let mut t = Table::new(head);
        for r in &mode {
            for v in [
                Some(r.damping),
                Some(r.scruton),
                r.amax,
                r.amax_rigid,
                r.lambda,
            ] {
                t.num(v, 4);
            }
            if has_df {
                t.num(r.amax_df, 4);
                t.num(r.lambda_df, 4);
                match (r.amax, r.amax_df) {
                    (Some(a), Some(b)) if b > 0.0 => t.cell(&pct(Some(a / b - 1.0))),
                    _ => t.cell("—"),
                }
            }
            for v in [
                r.amax_vdp,
                r.lambda_vdp,
                r.amax_m,
                r.acceleration,
                r.u_peak,
                Some(r.allowable_m),
            ] {
                t.num(v, 4);
            }
            t.cell(match r.passes {
                Some(true) => "yes",
                Some(false) => "NO",
                None => "—",
            });
            t.num(r.damping_required, 4);
            t.end_row();
        }
        t.render(&mut out);
        let src = match m.u_peak_source {
            Some("df") => "U peak = Ur of the DF peak × f D",
            Some(_) => "U peak = f D / St (no family: Strouhal estimate)",
            None => "no wind speed: give a family or [section] strouhal",
        };
        let lock = m
            .u_lock_in
            .map(|[a, b]| {
                format!(
                    "; lock-in U ≈ {} to {} m/s",
                    num(Some(a), 4),
                    num(Some(b), 4)
                )
            })
            .unwrap_or_default();
        if has_df && mode.iter().any(|r| r.amax_df.is_none()) {
            let _ = writeln!(
                out,
                "  A DF \"—\": the DF peak lies above the family's largest amplitude (not known from the data)"
            );
        }
        let _ = writeln!(
            out,
            "  A = y/D at the deck's largest deflection; λ = A flexible / A rigid at the same Sc; allowable: {}; {src}{lock}\n",
            m.allowable_rule
        );
    }
    out
}

/// Largest number of Scruton numbers for which the lock-in curves are tabulated in text.
pub const MAX_LOCK_IN_COLUMNS: usize = 8;

/// The DF model's lock-in curves: the stable steady amplitudes at every Ur (rows) for each Sc
/// (columns); two branches where there is hysteresis, separated by "/".
fn render_lock_in(rows: &[vivpeak::study::SectionalRow], out: &mut String) {
    let Some(first) = rows.first().and_then(|r| r.lock_in.as_ref()) else {
        return;
    };
    let _ = writeln!(
        out,
        "Lock-in curves of the DF model: stable steady amplitudes A at each Ur"
    );
    let mut head = vec!["Ur".to_string()];
    head.extend(
        rows.iter()
            .map(|r| format!("Sc {}", num(Some(r.scruton), 3))),
    );
    let mut t = Table::new(head);
    for (k, curve) in first.iter().enumerate() {
        let mut cells = vec![num(Some(curve.ur), 4)];
        for r in rows {
            let cell = r
                .lock_in
                .as_ref()
                .and_then(|l| l.get(k))
                .map_or("—".to_string(), |l| {
                    let stable: Vec<String> = l
                        .states
                        .iter()
                        .filter(|s| s.stable)
                        .map(|s| num(Some(s.amplitude), 3))
                        .collect();
                    match (stable.is_empty(), l.tail) {
                        (_, Tail::AboveRange { .. }) => "> data".to_string(),
                        (_, Tail::Unbounded) => "unbounded".to_string(),
                        (true, _) => "0".to_string(),
                        (false, _) => stable.join("/"),
                    }
                });
            cells.push(cell);
        }
        t.row(cells);
    }
    t.render(out);
    out.push('\n');
}

/// The text table of the identified curves (part of `vivpeak run`'s output).
fn render_identified(
    report: &crate::run::Report,
    rows: &[vivpeak::study::IdentifiedRow],
    out: &mut String,
) {
    use crate::table::{num, Table};
    use std::fmt::Write;
    let _ = writeln!(
        out,
        "H1*(A) identified from records (Sec. 4: H1* = 2m[ξ0(A) − ξ_tot(A)]/(ρD²), ξ_tot = −(dA/dt)/(ω0 A))"
    );
    if let Some(recs) = &report.records {
        let mut t = Table::new(["record", "Ur", "kind", "A from", "A to", "settles at"]);
        for r in recs {
            t.row(vec![
                r.file.clone(),
                num(Some(r.ur), 4),
                r.kind.to_string(),
                num(Some(r.amplitude_range[0]), 4),
                num(Some(r.amplitude_range[1]), 4),
                num(r.steady_amplitude, 4),
            ]);
        }
        t.render(out);
    }
    let mut t = Table::new(["Ur", "A", "H1*", "90 % low", "90 % high", "source"]);
    for r in rows {
        t.row(vec![
            num(Some(r.ur), 4),
            num(Some(r.amplitude), 4),
            num(Some(r.h1), 5),
            num(r.h1_low, 5),
            num(r.h1_high, 5),
            r.source.clone(),
        ]);
    }
    t.render(out);
    out.push('\n');
}
