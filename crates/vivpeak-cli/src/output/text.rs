//! The human-readable rendering of a [`Report`]: aligned tables on stdout, laid out for a
//! terminal of [`WIDTH`] columns (a wider table is split into parts, its key columns
//! repeated; `--wide` prints each table whole), the verdict last; warnings apart, on stderr.
//!
//! Damping ratios are printed in per cent, as in the HTML; answers that lie beyond the
//! envelope's data are marked † and explained under their table.

use crate::run::Report;
use crate::table::{num, pct, wrap, Table, WIDTH};
use std::fmt::Write;
use vivpeak::response::Tail;
use vivpeak::study::digits::{percent, percent_at_least, sig};

/// Largest number of Scruton rows printed in full; longer sweeps are thinned for the terminal
/// (the JSON always has every row).
pub const MAX_TABLE_ROWS: usize = 60;

/// The mark of an answer beyond the envelope's data.
pub const MARK: &str = "†";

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

/// What the envelope's data say of the Sc range (Eq. 11), instead of a value of Eq. 12 at
/// A = 0 far below the data stated as a finding.
pub fn data_reach(report: &Report) -> Option<String> {
    let e = report.envelope.as_ref()?;
    let [b, d] = report.section;
    let sc = |h: f64| (h * 2.0 * std::f64::consts::PI * d / b).max(0.0);
    Some(match e.amplitude_range {
        Some([lo, hi]) => {
            let reach = match report.verdict.base().scruton_within_data {
                Some(w) => format!(", Sc = {} to {} by Eq. 11", sig(w[0], 3), sig(w[1], 3)),
                None => "; no Scruton number has its peak within them (Eq. 11)".to_string(),
            };
            if e.fit == "none" {
                format!(
                    "its data span A = {} to {}{reach}; outside them a peak is not known from the data (answers flagged {MARK}): below them H1*max is held at H1*max({}) = {}",
                    sig(lo, 3),
                    sig(hi, 3),
                    sig(lo, 3),
                    sig(e.h1_at_zero, 5)
                )
            } else {
                format!(
                    "its data span A = {} to {}{reach}; outside them the envelope is extrapolated (answers flagged {MARK}): H1*max(0) = {} lies beyond the data, not a finding",
                    sig(lo, 3),
                    sig(hi, 3),
                    sig(e.h1_at_zero, 5)
                )
            }
        }
        None => format!(
            "H1*max(0) = {}: no VIV above Sc = {} (the envelope's data range is not given: unchecked against data)",
            sig(e.h1_at_zero, 5),
            sig(sc(e.h1_at_zero), 5)
        ),
    })
}

/// A paragraph wrapped to the terminal, indented by `indent`.
fn para(out: &mut String, indent: &str, text: &str) {
    wrap(out, text, WIDTH, indent, indent);
}

/// A statement of a list wrapped to the terminal ("  - text", continued under the text).
fn item(out: &mut String, text: &str) {
    wrap(out, text, WIDTH, "  - ", "    ");
}

/// A warning as printed on stderr: "warning: " and the text wrapped to the terminal.
pub fn warning_lines(w: &str) -> String {
    let mut out = String::new();
    wrap(&mut out, w, WIDTH, "warning: ", "         ");
    out
}

/// Renders `report` as text: the body ([`render_body`]) then the verdict
/// ([`render_verdict`]).
pub fn render(report: &Report) -> String {
    let mut out = render_body(report, Some(WIDTH));
    out.push_str(&render_verdict(report, None));
    out
}

/// "N points" of the envelope, with how many of them are only lower bounds of H1*max.
fn points_count(report: &Report) -> String {
    let lower = report
        .points
        .iter()
        .filter(|p| p.kind == "lower_bound")
        .count();
    let n = report.points.len() - lower;
    if lower == 0 {
        format!("{n} points")
    } else {
        format!("{n} points ({lower} more are only lower bounds of H1*max, not fitted)")
    }
}

/// Everything but the verdict, tables split to fit `width` columns (`None`: whole).
pub fn render_body(report: &Report, width: Option<usize>) -> String {
    let mut out = String::new();
    let inputs = &report.inputs;
    para(&mut out, "", &format!("vivpeak — {}", inputs.title));
    para(
        &mut out,
        "",
        &format!(
            "case {}; section B = {} m, D = {} m (B/D = {})",
            report.case,
            num(Some(report.section[0]), 4),
            num(Some(report.section[1]), 4),
            num(Some(report.section[0] / report.section[1]), 4)
        ),
    );
    if let Some(d) = &inputs.description {
        para(&mut out, "", d);
    }
    out.push('\n');
    if !inputs.sources.is_empty() || !inputs.assumptions.is_empty() {
        let _ = writeln!(out, "Inputs and assumptions");
        for s in &inputs.sources {
            item(&mut out, &s.line());
        }
        for a in &inputs.assumptions {
            item(&mut out, a);
        }
        out.push('\n');
    }
    if let Some(e) = &report.envelope {
        let how = match (e.origin, e.criterion) {
            ("fit", Some("AICc")) => format!(
                "fitted to {}, n = {} chosen by the AICc of the amplitude errors ({})",
                points_count(report),
                e.terms.len(),
                e.aicc
                    .iter()
                    .map(|a| format!("n={}: {:.2}", a.n, a.value))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            ("fit", _) => format!("fitted to {}, n = {}", points_count(report), e.terms.len()),
            _ => "given in the case file".to_string(),
        };
        if let Some(p0) = e.p0 {
            let how = if e.fit == "one-sided" {
                format!("{how}, one-sided: nowhere below the data")
            } else {
                how
            };
            para(
                &mut out,
                "",
                &format!("Envelope H1*max(A) = P0 + Σ P_i exp(−A/c_i)   (Eq. 12, {how})"),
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
            t.render_width(&mut out, width);
        } else {
            para(
                &mut out,
                "",
                &format!(
                    "Envelope H1*max(A): the upper boundary of the {} data points, interpolated monotonically (fit = \"none\": no Eq. 12; held below the data, undefined above it)",
                    report.points.len()
                ),
            );
        }
        if let Some(reach) = data_reach(report) {
            para(&mut out, "  ", &reach);
        }
        if let (Some(rmse), Some(ra), Some(rel)) =
            (e.rmse, e.amplitude_range, e.max_relative_amplitude)
        {
            para(
                &mut out,
                "  ",
                &format!(
                    "RMS residual in H1* {}; RMS amplitude error {}; data amplitudes A = {} to {}",
                    num(Some(rmse), 4),
                    amplitude_error(e.rms_amplitude, rel),
                    num(Some(ra[0]), 4),
                    num(Some(ra[1]), 4)
                ),
            );
        }
        out.push('\n');
    }
    if let Some(v) = &report.vdp {
        para(
            &mut out,
            "",
            &format!(
                "Van der Pol H1*(A) = h0 (1 − ε A²/4): h0 = {}, ε = {}{}",
                num(Some(v.h0), 6),
                num(Some(v.epsilon), 6),
                v.rmse
                    .map_or(" (given in the case file)".into(), |r| format!(
                        " (fitted to the same points; RMS residual in H1* {})",
                        num(Some(r), 4)
                    ))
            ),
        );
        out.push('\n');
    }
    if let Some(rows) = &report.identified {
        render_identified(report, rows, &mut out, width);
    }
    if let Some(rows) = &report.comparison {
        let _ = writeln!(out, "Measured peak amplitudes against the models");
        let mut t = Table::new(COMPARISON_HEADER);
        // A monitoring campaign's 10^6 peaks made 66 MB of text: every k-th row here, as in
        // the sweep's table; the errors below are over every row, and --json has them all.
        let step = rows.len().div_ceil(MAX_TABLE_ROWS).max(1);
        for r in rows.iter().step_by(step) {
            t.row(comparison_cells(r));
        }
        t.render_width(&mut out, width);
        if step > 1 {
            let _ = writeln!(
                out,
                "  (every {step}th of {} measured peaks; all are in --json and the report's comparison.csv)",
                rows.len()
            );
        }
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
        render_sweep(report, sweep, &mut out, width);
    }
    out.push_str(&render_modes_width(report, width));
    out
}

/// The sweep's table (thinned to [`MAX_TABLE_ROWS`]) and its lock-in curves.
fn render_sweep(
    report: &Report,
    sweep: &crate::run::SectionalRows,
    out: &mut String,
    width: Option<usize>,
) {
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
    para(
        out,
        "",
        "Peak amplitude A = y/D of the rigid section (Eq. 11: H1*max(A) = Sc·B/(2πD))",
    );
    // The mark's column only when some row has the mark.
    let marked = shown.iter().filter(|r| r.extrapolated).count();
    let mut head = vec!["Sc"];
    if marked > 0 {
        head.push("");
    }
    head.extend(["level", "A envelope"]);
    if has_df {
        head.extend(["A DF", "Ur at peak"]);
    }
    if has_band {
        head.extend(["90 % low", "90 % high"]);
    }
    head.extend(["A van der Pol", "note"]);
    let mut t = Table::new(head).keep(if marked > 0 { 2 } else { 1 });
    for r in &shown {
        let mut cells = vec![num(Some(r.scruton), 4)];
        if marked > 0 {
            cells.push(if r.extrapolated { MARK } else { "" }.to_string());
        }
        cells.extend([num(Some(r.level), 4), envelope_cell(r)]);
        if has_df {
            cells.extend([df_cell(r), num(r.ur_peak, 4)]);
        }
        if has_band {
            cells.extend([num(r.amax_low, 4), num(r.amax_high, 4)]);
        }
        cells.extend([num(r.amax_vdp, 4), sectional_note(r).to_string()]);
        t.row(cells);
    }
    t.render_width(out, width);
    if marked > 0 {
        para(out, "  ", &footnote(report));
    }
    if shown
        .iter()
        .any(|r| matches!(r.tail, Tail::BelowRange { .. }))
    {
        para(out, "  ", BELOW_DATA_NOTE);
    }
    if shown
        .iter()
        .any(|r| matches!(r.df_tail, Some(Tail::AboveRange { .. })))
    {
        para(out, "  ", DF_ABOVE_NOTE);
    }
    if shown
        .iter()
        .any(|r| matches!(r.df_tail, Some(Tail::BelowRange { .. })))
    {
        para(out, "  ", DF_BELOW_NOTE);
    }
    if step > 1 {
        let _ = writeln!(
            out,
            "  (every {step}th of {} rows shown; --json gives them all)",
            n
        );
    }
    out.push('\n');
    if has_df && n <= MAX_LOCK_IN_COLUMNS {
        render_lock_in(&shown, out, width);
    }
}

/// The footnote of the mark: what the data span and what the mark says.
pub fn footnote(report: &Report) -> String {
    let range = report
        .envelope
        .as_ref()
        .and_then(|e| e.amplitude_range)
        .map(|[lo, hi]| format!(" (A = {} to {})", sig(lo, 3), sig(hi, 3)))
        .unwrap_or_default();
    let what = match report.envelope.as_ref().map(|e| e.fit) {
        Some("none") => {
            "the measured boundary (fit = \"none\") does not reach there, or the curve on top ends there"
        }
        _ => "an extrapolation of Eq. 12",
    };
    format!("{MARK} the envelope model's answer lies beyond its data{range}: {what}, not known from the data")
}

/// The sectional table's note on a row: what its envelope answer is when it is no number.
pub fn sectional_note(r: &vivpeak::study::SectionalRow) -> &'static str {
    match r.tail {
        Tail::Unbounded => "unbounded growth",
        Tail::AboveRange { .. } => "above the data",
        Tail::BelowRange { .. } => "below the data",
        _ if r.amax == Some(0.0) => "no VIV",
        _ => "",
    }
}

/// The envelope's peak of a sectional row: "< data" below the data of a model not known
/// there (its JSON `amax` is null).
pub fn envelope_cell(r: &vivpeak::study::SectionalRow) -> String {
    match r.tail {
        Tail::BelowRange { .. } => "< data".into(),
        _ => num(r.amax, 4),
    }
}

/// The DF peak of a sectional row: "> data" when it lies above its curve's data, "< data"
/// when every curve is below the damping level over its data.
pub fn df_cell(r: &vivpeak::study::SectionalRow) -> String {
    match r.df_tail {
        Some(Tail::AboveRange { .. }) => "> data".into(),
        Some(Tail::BelowRange { .. }) => "< data".into(),
        _ => num(r.amax_df, 4),
    }
}

/// The note under a table with an envelope answer below the data.
pub const BELOW_DATA_NOTE: &str = "A envelope \"< data\": the envelope is below the damping level down to the data's smallest amplitude and not known below it: any peak lies below the data, not known (\"no VIV\" would be a guess)";

/// The note under a table with a DF peak below the data.
pub const DF_BELOW_NOTE: &str = "A DF \"< data\": at every Ur the curve is below the damping level over its data: any DF peak lies below the curves' first amplitudes, not known (\"no VIV\" would be a guess)";

/// The note under a sectional table with a DF peak above the data.
pub const DF_ABOVE_NOTE: &str = "A DF \"> data\": some Ur is still excited at the largest amplitude of its curve, so the DF peak lies above the family's data (not known from them)";

/// Renders the `[bridge]` rows of `report` (one table per mode), or nothing without them.
pub fn render_modes(report: &Report) -> String {
    render_modes_width(report, Some(WIDTH))
}

/// [`render_modes`] with tables split to fit `width` columns (`None`: whole).
pub fn render_modes_width(report: &Report, width: Option<usize>) -> String {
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
    let foot = footnote(report);
    let verdict = report.verdict.base();
    // Each mode's table is formatted on its own thread (hundreds of rows of numbers each),
    // then joined in case order.
    use rayon::prelude::*;
    let tables: Vec<String> = names
        .par_iter()
        .map(|n| {
            let v = verdict.modes.iter().find(|m| m.name == *n);
            render_mode(n, rows, v, &foot, width)
        })
        .collect();
    for t in tables {
        out.push_str(&t);
    }
    out
}

/// Where a mode's allowable amplitude comes from, after its value ("by JTG/T …",
/// "(given: allowable)").
pub fn allowable_by(rule: &str) -> String {
    if rule.starts_with("JTG") {
        format!("by {rule}")
    } else {
        format!("(given: {rule})")
    }
}

/// A mode's verdict in words ("FAILS for ξ0 ≤ 1 %", "passes from ξ0 = 0.4 %").
pub fn mode_outcome(v: &vivpeak::study::ModeVerdict) -> String {
    match (v.passes, v.fails_up_to, v.passes_from) {
        (Some(true), _, _) => "passes at every ξ0 assessed".to_string(),
        (Some(false), Some(f), Some(p)) => {
            let (f, p) = vivpeak::study::digits::percent_pair(f, p);
            format!("FAILS for ξ0 ≤ {f}, passes from {p}")
        }
        (Some(false), Some(f), None) if v.not_known_above() => {
            format!("FAILS for ξ0 ≤ {}, not known above", percent(f))
        }
        (Some(false), Some(f), None) => format!("FAILS for ξ0 ≤ {}", percent(f)),
        // None fails, some are not known: all from `p` on pass.
        (None, _, Some(p)) => format!(
            "not known at some ξ0 below {0}, passes from {0}",
            percent(p)
        ),
        _ => "not known at some ξ0".to_string(),
    }
}

/// The text table of the mode called `name`.
fn render_mode(
    name: &str,
    rows: &[vivpeak::study::ModeRow],
    verdict: Option<&vivpeak::study::ModeVerdict>,
    foot: &str,
    width: Option<usize>,
) -> String {
    let mut out = String::new();
    let mode: Vec<&vivpeak::study::ModeRow> = rows.iter().filter(|r| r.name == name).collect();
    let m = mode[0];
    para(
        &mut out,
        "",
        &format!(
            "Mode \"{name}\": f = {} Hz (ω = {} rad/s), m_eq = {} kg/m; shape {} ({} points, λ_vdP = √(∫φ²/∫φ⁴) = {})",
            num(Some(m.frequency_hz), 4),
            num(Some(m.omega), 4),
            num(Some(m.mass), 5),
            m.shape_source,
            m.shape_points,
            num(Some(m.lambda_vdp_closed_form), 5)
        ),
    );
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
    let needs = m
        .damping_required
        .map(|x| format!("; needs ξ0 ≥ {}", percent_at_least(x)))
        .unwrap_or_default();
    let outcome = verdict
        .map(|v| format!(": {}", mode_outcome(v)))
        .unwrap_or_default();
    para(
        &mut out,
        "  ",
        &format!(
            "allowable {} m {}{needs}{lock}{outcome}",
            num(Some(m.allowable_m), 4),
            allowable_by(m.allowable_rule)
        ),
    );
    let has_df = mode.iter().any(|r| r.df_tail.is_some());
    let marked = mode.iter().filter(|r| r.extrapolated).count();
    let mut head = vec!["ξ0 [%]"];
    if marked > 0 {
        head.push("");
    }
    head.extend(["Sc", "A flex", "A rigid", "λ"]);
    if has_df {
        head.extend(["A DF", "λ DF", "env/DF"]);
    }
    head.extend([
        "A vdP",
        "λ vdP",
        "y [m]",
        "acc [m/s²]",
        "U peak [m/s]",
        "check",
    ]);
    let mut t = Table::new(head).keep(if marked > 0 { 2 } else { 1 });
    // Digits enough to tell every row's ξ0 from its neighbours'.
    let digits = vivpeak::study::digits::distinct_digits(
        &mode.iter().map(|r| 100.0 * r.damping).collect::<Vec<_>>(),
    );
    for r in &mode {
        t.cell(&sig(100.0 * r.damping, digits));
        if marked > 0 {
            t.cell(if r.extrapolated { MARK } else { "" });
        }
        t.num(Some(r.scruton), 4);
        match r.tail {
            Tail::BelowRange { .. } => t.cell("< data"),
            _ => t.num(r.amax, 4),
        }
        for v in [r.amax_rigid, r.lambda] {
            t.num(v, 4);
        }
        if has_df {
            match r.df_tail {
                Some(Tail::BelowRange { .. }) => t.cell("< data"),
                _ => t.num(r.amax_df, 4),
            }
            t.num(r.lambda_df, 4);
            match (r.amax, r.amax_df) {
                (Some(a), Some(b)) if b > 0.0 => t.cell(&pct(Some(a / b - 1.0))),
                _ => t.cell("—"),
            }
        }
        for v in [r.amax_vdp, r.lambda_vdp, r.amax_m, r.acceleration, r.u_peak] {
            t.num(v, 4);
        }
        t.cell(match r.passes {
            Some(true) => "pass",
            Some(false) => "FAIL",
            None => "—",
        });
        t.end_row();
    }
    t.render_width(&mut out, width);
    if marked > 0 {
        para(&mut out, "  ", foot);
    }
    // The sources of the mode's rows: a DF peak above the data has no wind speed.
    let has = |s: &str| mode.iter().any(|r| r.u_peak_source == Some(s));
    let src = match (has("df"), has("strouhal")) {
        (true, true) => "U peak = Ur of the DF peak × f D, else f D / St (Strouhal estimate)",
        (true, false) => "U peak = Ur of the DF peak × f D",
        (false, true) => "U peak = f D / St (Strouhal estimate)",
        (false, false) => "no wind speed: give a family or [section] strouhal",
    };
    if mode
        .iter()
        .any(|r| matches!(r.tail, Tail::BelowRange { .. }))
    {
        para(
            &mut out,
            "  ",
            "A flex \"< data\": the mode's H̄ is below the damping level down to the envelope's smallest data amplitude: its peak lies below the data, not known (check: pass when even that amplitude × D is within the allowable amplitude, else \"—\")",
        );
    }
    if has_df
        && mode
            .iter()
            .any(|r| matches!(r.df_tail, Some(Tail::BelowRange { .. })))
    {
        para(&mut out, "  ", DF_BELOW_NOTE);
    }
    if has_df
        && mode
            .iter()
            .any(|r| r.amax_df.is_none() && !matches!(r.df_tail, Some(Tail::BelowRange { .. })))
    {
        para(
            &mut out,
            "  ",
            "A DF \"—\": the DF peak lies above the family's largest amplitude (not known from the data, nor its wind speed)",
        );
    }
    para(
        &mut out,
        "  ",
        &format!(
            "A = y/D at the deck's largest deflection; λ = A flexible / A rigid at the same Sc; check: y against the allowable amplitude; {src}"
        ),
    );
    out.push('\n');
    out
}

/// The verdict, last: its statements and, when `warnings` says how many there were and
/// whether they were printed, a line on them.
pub fn render_verdict(report: &Report, warnings: Option<(usize, bool)>) -> String {
    let v = report.verdict.get();
    let mut out = String::new();
    if v.summary.is_empty() && warnings.is_none_or(|w| w.0 == 0) {
        return out;
    }
    let _ = writeln!(out, "Verdict — {}", report.inputs.title);
    for s in &v.summary {
        item(&mut out, s);
    }
    match warnings {
        Some((0, _)) => item(&mut out, "no warnings"),
        Some((n, true)) => item(
            &mut out,
            &format!(
                "{n} warning{} above (stderr)",
                if n == 1 { "" } else { "s" }
            ),
        ),
        Some((n, false)) => item(
            &mut out,
            &format!(
                "{n} warning{} not printed (--quiet)",
                if n == 1 { "" } else { "s" }
            ),
        ),
        None => {}
    }
    out
}

/// Largest number of Scruton numbers for which the lock-in curves are tabulated in text.
pub const MAX_LOCK_IN_COLUMNS: usize = 8;

/// The DF model's lock-in curves: the stable steady amplitudes at every Ur (rows) for each Sc
/// (columns); two branches where there is hysteresis, separated by "/".
fn render_lock_in(rows: &[vivpeak::study::SectionalRow], out: &mut String, width: Option<usize>) {
    let Some(first) = rows.first().and_then(|r| r.lock_in.as_ref()) else {
        return;
    };
    para(
        out,
        "",
        "Lock-in curves of the DF model: stable steady amplitudes A at each Ur",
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
                        (_, Tail::BelowRange { .. }) => "< data".to_string(),
                        (true, _) => "0".to_string(),
                        (false, _) => stable.join("/"),
                    }
                });
            cells.push(cell);
        }
        t.row(cells);
    }
    t.render_width(out, width);
    let below = rows
        .iter()
        .flat_map(|r| r.lock_in.iter().flatten())
        .any(|l| matches!(l.tail, Tail::BelowRange { .. }));
    if below {
        para(
            out,
            "  ",
            "\"< data\": that Ur's H1* is below the damping level over all its data: no VIV within them, any steady amplitude lies below their smallest",
        );
    }
    out.push('\n');
}

/// The text table of the identified curves (part of `vivpeak run`'s output).
fn render_identified(
    report: &crate::run::Report,
    rows: &[vivpeak::study::IdentifiedRow],
    out: &mut String,
    width: Option<usize>,
) {
    para(
        out,
        "",
        "H1*(A) identified from records (Sec. 4: H1* = 2m[ξ0(A) − ξ_tot(A)]/(ρD²), ξ_tot = −(dA/dt)/(ω0 A))",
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
        t.render_width(out, width);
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
    t.render_width(out, width);
    out.push('\n');
}

/// `path` as a `file://` URL (absolute; bytes outside the unreserved set and `/`
/// percent-encoded), for a terminal that opens links.
pub fn file_url(path: &std::path::Path) -> String {
    let abs = std::fs::canonicalize(path).unwrap_or_else(|_| {
        std::env::current_dir()
            .map(|d| d.join(path))
            .unwrap_or_else(|_| path.to_path_buf())
    });
    let mut url = String::from("file://");
    for b in abs.to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            url.push(b as char);
        } else {
            let _ = write!(url, "%{b:02X}");
        }
    }
    url
}

/// The verdict's first statements in a few lines under `head` (for the closing lines of
/// `report` and `example`): the outcome and the governing mode, or the sweep's reach.
pub fn verdict_brief(out: &mut String, head: &str, v: &vivpeak::study::Verdict, warnings: usize) {
    let pad = " ".repeat(head.chars().count());
    // The outcome and the governing mode (for a sweep alone, its first statement).
    let mut lines: Vec<String> = v.summary.iter().take(1).cloned().collect();
    lines.extend(
        v.summary
            .iter()
            .find(|l| l.starts_with("governing"))
            .cloned(),
    );
    if lines.is_empty() {
        lines.push("no verdict: the case has no [bridge] and no [sectional]".into());
    }
    lines.push(match warnings {
        0 => "no warnings".to_string(),
        1 => "1 warning: see the report".to_string(),
        n => format!("{n} warnings: see the report"),
    });
    for (i, l) in lines.iter().enumerate() {
        wrap(out, l, WIDTH, if i == 0 { head } else { &pad }, &pad);
    }
}

/// What `vivpeak report` prints when done: the verdict in brief and the page to open.
pub fn report_closing(w: &crate::output::html::Written) -> String {
    let mut out = String::new();
    verdict_brief(&mut out, "", &w.verdict, w.warnings.len());
    let _ = writeln!(
        out,
        "wrote {} files; open {}",
        w.files.len(),
        file_url(&w.html)
    );
    out
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_mode_line_says_where_the_mode_is_not_known() {
        let mut v = vivpeak::study::ModeVerdict {
            name: "m1".into(),
            frequency_hz: 1.0,
            mass: 1e4,
            allowable_m: 0.04,
            allowable_rule: "metres",
            u_lock_in: None,
            passes: Some(false),
            fails_up_to: Some(0.005),
            passes_from: None,
            damping_required: None,
            damping_required_extrapolated: false,
            amax_m_largest: Some(0.18),
            rows: 3,
            extrapolated_rows: 0,
            damping_assessed: [0.001, 0.01],
        };
        // Fails up to 0.5 %; at 1 % not known (below the data).
        assert_eq!(
            super::mode_outcome(&v),
            "FAILS for ξ0 ≤ 0.5 %, not known above"
        );
        // Fails at the largest ξ0 assessed: fails at every one.
        v.damping_assessed = [0.001, 0.005];
        assert_eq!(super::mode_outcome(&v), "FAILS for ξ0 ≤ 0.5 %");
        v.passes_from = Some(0.01);
        v.damping_assessed = [0.001, 0.01];
        assert_eq!(
            super::mode_outcome(&v),
            "FAILS for ξ0 ≤ 0.5 %, passes from 1 %"
        );
    }

    #[test]
    fn a_long_warning_wraps_within_100_columns_and_loses_no_word() {
        let w = "the Eq. 12 fit passes below 5 of its 9 points (at most ΔH1* = 0.3735, at A = 0.04642); its predicted amplitude is up to 2.4 % below the data there, so the envelope model is not conservative at those points";
        let lines = super::warning_lines(w);
        assert!(lines.lines().count() > 1);
        assert!(lines.lines().all(|l| l.chars().count() <= super::WIDTH));
        let words: Vec<&str> = lines.split_whitespace().collect();
        assert_eq!(words[0], "warning:");
        assert_eq!(words[1..].join(" "), w);
    }
}
