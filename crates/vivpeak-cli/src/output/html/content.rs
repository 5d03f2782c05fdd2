//! What the report page says, in the order a checker reads it: the provenance line and the
//! verdict first (with each mode's summary), then the inputs and assumptions, the warnings
//! (like ones grouped), the models, the designer's tables with every extrapolated row
//! flagged, the figures, and the files written — and the CSV tables beside it.

use super::page::{esc, markup, rich_table, Cell, Row, Section};
use crate::case::Case;
use crate::output::text::{allowable_by, footnote, mode_outcome, MARK};
use crate::run::Report;
use crate::table::num;
use std::fmt::Write;
use std::path::{Path, PathBuf};
use vivpeak::study::digits::{percent_at_least, sig, sig_at_least};
use vivpeak::study::{ModeRow, Verdict};

/// The class of a verdict: "pass", "fail" or "unknown".
fn class(passes: Option<bool>) -> &'static str {
    match passes {
        Some(true) => "pass",
        Some(false) => "fail",
        None => "unknown",
    }
}

/// The † of a row beyond the envelope's data (counted in `flagged`), or nothing.
fn mark(extrapolated: bool, flagged: &mut usize) -> String {
    if extrapolated {
        *flagged += 1;
        format!(" {MARK}")
    } else {
        String::new()
    }
}

/// What comes before the page's navigation: the provenance line, the description and the
/// verdict (`id="verdict"`, before any figure).
pub fn head(case: &Case, report: &Report) -> String {
    let mut s = format!(
        "<p class=\"meta\">Case <code>{}</code> · {} · {}</p>",
        esc(&case.path.display().to_string()),
        esc(&crate::output::provenance::version()),
        esc(&crate::output::provenance::date())
    );
    if let Some(d) = &report.inputs.description {
        let _ = write!(s, "<p>{}</p>", markup(d));
    }
    s.push_str(&verdict_html(report, &report.verdict.get()));
    s
}

/// The verdict block: its statements, each mode's summary, the count of warnings.
fn verdict_html(report: &Report, v: &Verdict) -> String {
    let warnings = report.warnings.all().len();
    let cls = if v.modes.is_empty() {
        "unknown"
    } else {
        class(v.passes)
    };
    let mut s = format!("<section id=\"verdict\" class=\"verdict-{cls}\"><h2>Verdict</h2><ul>");
    for (i, line) in v.summary.iter().enumerate() {
        if i == 0 && !v.modes.is_empty() {
            let _ = write!(s, "<li class=\"lead {cls}\">{}</li>", markup(line));
        } else {
            let _ = write!(s, "<li>{}</li>", markup(line));
        }
    }
    match warnings {
        0 => s.push_str("<li>no warnings</li>"),
        n => {
            let _ = write!(
                s,
                "<li>{n} warning{}: see <a href=\"#warnings\">Warnings</a></li>",
                if n == 1 { "" } else { "s" }
            );
        }
    }
    s.push_str("</ul>");
    if !v.modes.is_empty() {
        s.push_str(&mode_summary(v));
    }
    s.push_str("</section>");
    s
}

/// One row per mode: f, m_eq, the allowable amplitude and its rule, the lock-in speeds, the
/// damping required and the outcome, coloured.
fn mode_summary(v: &Verdict) -> String {
    let rows: Vec<Row> = v
        .modes
        .iter()
        .map(|m| {
            let outcome = mode_outcome(m);
            let governing = v.governing_mode.as_deref() == Some(m.name.as_str());
            Row {
                cells: vec![
                    Cell::text(&format!(
                        "{}{}",
                        m.name,
                        if governing { " (governing)" } else { "" }
                    ))
                    .with_class("name"),
                    Cell::text(&num(Some(m.frequency_hz), 4)),
                    Cell::text(&num(Some(m.mass), 5)),
                    Cell::text(&num(Some(m.allowable_m), 4)),
                    Cell::text(
                        &m.u_lock_in
                            .map(|[a, b]| format!("{} – {}", num(Some(a), 4), num(Some(b), 4)))
                            .unwrap_or("—".into()),
                    ),
                    Cell::text(&m.damping_required.map_or("—".into(), |x| {
                        format!(
                            "{}{}",
                            // Rounded up, as the verdict's "needs ξ0 ≥": it passes when used.
                            sig_at_least(100.0 * x),
                            if m.damping_required_extrapolated {
                                format!(" {MARK}")
                            } else {
                                String::new()
                            }
                        )
                    })),
                    Cell::text(&num(m.amax_m_largest, 4)),
                    Cell::text(&format!("{} / {}", m.extrapolated_rows, m.rows)),
                    Cell {
                        html: markup(&outcome),
                        class: Some(class(m.passes)),
                    },
                ],
                class: None,
            }
        })
        .collect();
    let rules: Vec<String> = {
        let mut r: Vec<String> = v
            .modes
            .iter()
            .map(|m| allowable_by(m.allowable_rule))
            .collect();
        r.dedup();
        r
    };
    let note = format!(
        "Allowable amplitude {}; lock-in U: the wind speeds of the family's reduced speeds (or ±20 % about the Strouhal speed); ξ0 required: the damping ratio that brings the envelope model's peak to the allowable amplitude{}; largest peak: the largest of the envelope model's known peaks over the ξ0 assessed (a peak not known, above or below the data or unbounded, is left out: see the mode's table); rows {MARK}: rows beyond the envelope's data.",
        rules.join("; "),
        if v.modes.iter().any(|m| m.damping_required_extrapolated) {
            format!(" ({MARK}: from the envelope beyond its data)")
        } else {
            String::new()
        }
    );
    format!(
        "{}<p class=\"footnote\">{}</p>",
        rich_table(
            &[
                "mode",
                "f [Hz]",
                "m_eq [kg/m]",
                "allowable [m]",
                "lock-in U [m/s]",
                "ξ0 required [%]",
                "largest peak [m]",
                &format!("rows {MARK}"),
                "result",
            ],
            &rows,
        ),
        markup(&note)
    )
}

/// Warnings that say the same of different modes, as one: "mode 1, mode 2: … up to 2.20 to
/// 10.93 % …" (the numbers that differ given as their range).
pub fn group_warnings(warnings: &[String], modes: &[&str]) -> Vec<String> {
    // (names, the text's pieces: words and numbers) of each group, in order.
    let mut groups: Vec<(Vec<String>, Vec<Vec<String>>, String)> = Vec::new();
    for w in warnings {
        let (name, rest) = match w.split_once(": ") {
            Some((n, r)) if modes.contains(&n) => (Some(n.to_string()), r),
            _ => (None, w.as_str()),
        };
        let tokens = split_numbers(rest);
        let key: String = tokens
            .iter()
            .map(|t| if is_number(t) { "#" } else { t.as_str() })
            .collect();
        match (name, groups.iter_mut().find(|g| g.2 == key)) {
            (Some(n), Some(g)) if !g.0.is_empty() => {
                g.0.push(n);
                g.1.push(tokens);
            }
            (name, _) => groups.push((name.into_iter().collect(), vec![tokens], key)),
        }
    }
    groups
        .into_iter()
        .map(|(names, texts, _)| {
            let first = &texts[0];
            let body: String = (0..first.len())
                .map(|i| {
                    let all: Vec<&String> = texts.iter().map(|t| &t[i]).collect();
                    if !is_number(all[0]) || all.iter().all(|t| *t == all[0]) {
                        return all[0].clone();
                    }
                    let v = |t: &&String| t.parse::<f64>().unwrap_or(0.0);
                    let lo = all
                        .iter()
                        .min_by(|a, b| v(a).total_cmp(&v(b)))
                        .unwrap_or(&all[0]);
                    let hi = all
                        .iter()
                        .max_by(|a, b| v(a).total_cmp(&v(b)))
                        .unwrap_or(&all[0]);
                    format!("{lo} to {hi}")
                })
                .collect();
            if names.is_empty() {
                body
            } else {
                format!("{}: {body}", names.join(", "))
            }
        })
        .collect()
}

fn is_number(t: &str) -> bool {
    t.chars().next().is_some_and(|c| c.is_ascii_digit()) && t.parse::<f64>().is_ok()
}

/// `s` as pieces: runs of digits (with a decimal point) and the text between them.
fn split_numbers(s: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    let mut cur = String::new();
    let mut in_num = false;
    let chars: Vec<char> = s.chars().collect();
    for (i, &c) in chars.iter().enumerate() {
        let digit = c.is_ascii_digit()
            || (c == '.' && in_num && chars.get(i + 1).is_some_and(|n| n.is_ascii_digit()));
        if digit != in_num && !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
        in_num = digit;
        cur.push(c);
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// The page's sections before the records, the simulation and the files.
pub fn sections(case: &Case, report: &Report, figures: &[String]) -> Vec<Section> {
    let mut out = vec![Section {
        title: "Inputs and assumptions".into(),
        body: inputs_html(case, report),
    }];
    let warnings = report.warnings.all();
    if !warnings.is_empty() {
        let names: Vec<&str> = report
            .modes
            .iter()
            .flatten()
            .map(|r| r.name.as_str())
            .collect();
        let mut body = String::from("<ul class=\"warnings\" id=\"warnings\">");
        for w in group_warnings(&warnings, &names) {
            let _ = write!(body, "<li>{}</li>", markup(&w));
        }
        body.push_str("</ul>");
        out.push(Section {
            title: format!("Warnings ({})", warnings.len()),
            body,
        });
    }
    let models = models_html(report);
    if !models.is_empty() {
        out.push(Section {
            title: "Aerodynamic models".into(),
            body: models,
        });
    }
    let modes = report.modes.as_deref().unwrap_or_default();
    if !modes.is_empty() {
        out.push(Section {
            title: "Bridge modes: the designer's numbers".into(),
            body: modes_html(report, modes),
        });
    }
    if let Some(sweep) = &report.sectional {
        out.push(Section {
            title: "Peak amplitudes of the rigid section".into(),
            body: sweep_html(report, sweep),
        });
    }
    if let Some(rows) = &report.comparison {
        // Every row is in comparison.csv; the page shows at most MAX_TABLE_ROWS of them.
        let step = rows
            .len()
            .div_ceil(crate::output::text::MAX_TABLE_ROWS)
            .max(1);
        let cells: Vec<Vec<String>> = rows
            .iter()
            .step_by(step)
            .map(crate::output::text::comparison_cells)
            .collect();
        let mut body = super::page::table(&crate::output::text::COMPARISON_HEADER, &cells);
        if step > 1 {
            let _ = write!(body, "<p>Every {step}th of {} measured peaks; all are in <a href=\"comparison.csv\">comparison.csv</a>.</p>", rows.len());
        }
        out.push(Section {
            title: "Measured peaks against the models".into(),
            body,
        });
    }
    if !figures.is_empty() {
        out.push(Section {
            title: "Figures".into(),
            body: figures.join("\n"),
        });
    }
    out
}

/// The sources of H1* with their notes, the assumptions, and the case file as read.
fn inputs_html(case: &Case, report: &Report) -> String {
    let inputs = &report.inputs;
    let mut s = String::from("<ul>");
    for src in &inputs.sources {
        let cls = match src.nature {
            crate::output::provenance::Nature::Synthetic => " class=\"fail\"",
            _ => "",
        };
        let _ = write!(
            s,
            "<li>{}{}: <span{cls}>{}</span>{}</li>",
            markup(&src.what),
            src.file
                .as_ref()
                .map(|f| format!(" <code>{}</code>", esc(f)))
                .unwrap_or_default(),
            esc(src.nature.word()),
            src.note
                .as_ref()
                .map(|(p, first)| format!(
                    " — its note <code>{}</code>: “{}”",
                    esc(&Path::new(p)
                        .file_name()
                        .map_or(p.clone(), |n| n.to_string_lossy().into_owned())),
                    markup(first)
                ))
                .unwrap_or_default()
        );
    }
    for a in &inputs.assumptions {
        let _ = write!(s, "<li>{}</li>", markup(a));
    }
    s.push_str("</ul>");
    let text = &case.about.text;
    let _ = write!(
        s,
        "<details><summary>The case file as read ({} lines)</summary><pre class=\"echo\">{}</pre></details>",
        text.lines().count(),
        esc(text)
    );
    s
}

/// The envelope and van der Pol models in words and a table.
fn models_html(report: &Report) -> String {
    let mut models = String::new();
    if report.envelope.as_ref().is_some_and(|e| e.p0.is_none()) {
        let _ = write!(
            models,
            "<p>Envelope H1*max(A): the upper boundary of the {} data points, interpolated monotonically (fit = \"none\": no Eq. 12; held below the data, undefined above it).</p>",
            report.points.len()
        );
    }
    if let Some((e, p0)) = report.envelope.as_ref().and_then(|e| e.p0.map(|p| (e, p))) {
        let mut rows = vec![vec!["P0".to_string(), num(Some(p0), 6), String::new()]];
        for (i, t) in e.terms.iter().enumerate() {
            rows.push(vec![
                format!("term {}", i + 1),
                num(Some(t.p), 6),
                num(Some(t.c), 6),
            ]);
        }
        let _ = write!(
            models,
            "<p>{} (Eq. 12), {}.</p>{}",
            markup("Envelope H1*max(A) = P0 + Σ P_i exp(−A/c_i)"),
            if e.origin == "fit" {
                format!("fitted to {} points", report.points.len())
            } else {
                "given in the case file".into()
            },
            super::page::table(&["", "P", "c"], &rows)
        );
        if let (Some(r), Some(ra), Some(rel)) =
            (e.rmse, e.amplitude_range, e.max_relative_amplitude)
        {
            let _ = write!(
                models,
                "<p>RMS residual in H1* {}; RMS error of the predicted amplitudes {}; data amplitudes {} to {}.</p>",
                num(Some(r), 4),
                esc(&crate::output::text::amplitude_error(e.rms_amplitude, rel)),
                num(Some(ra[0]), 4),
                num(Some(ra[1]), 4)
            );
        }
    }
    if let Some(reach) = crate::output::text::data_reach(report) {
        let _ = write!(
            models,
            "<p>{}</p>",
            markup(&format!("The envelope: {reach}."))
        );
    }
    if let Some(v) = &report.vdp {
        let _ = write!(
            models,
            "<p>{}</p>",
            markup(&format!(
                "Van der Pol: H1* = h0 (1 − εA²/4) with h0 = {}, ε = {}{}.",
                num(Some(v.h0), 6),
                num(Some(v.epsilon), 6),
                if v.origin == "case" {
                    " (given in the case file)"
                } else {
                    " (fitted to the same points)"
                }
            ))
        );
    }
    models
}

/// The designer's table of each mode: one row per damping ratio, extrapolated rows flagged.
fn modes_html(report: &Report, modes: &[ModeRow]) -> String {
    let depth = report.section[1];
    let verdict = report.verdict.base();
    let mut names: Vec<&str> = Vec::new();
    for r in modes {
        if !names.contains(&r.name.as_str()) {
            names.push(&r.name);
        }
    }
    let mut out = String::new();
    for name in names {
        let mine: Vec<&ModeRow> = modes.iter().filter(|r| r.name == name).collect();
        let m = mine[0];
        let has_df = mine.iter().any(|r| r.df_tail.is_some());
        let v = verdict.modes.iter().find(|v| v.name == name);
        let _ = write!(
            out,
            "<h3>{}</h3><p>{}</p>",
            esc(name),
            markup(&format!(
                "f = {} Hz (ω = {} rad/s), m_eq = {} kg/m; shape: {} ({} points), λ_vdP = {}; allowable {} m {}; lock-in U ≈ {} m/s; {}{}",
                num(Some(m.frequency_hz), 4),
                num(Some(m.omega), 4),
                num(Some(m.mass), 5),
                m.shape_source,
                m.shape_points,
                num(Some(m.lambda_vdp_closed_form), 5),
                num(Some(m.allowable_m), 4),
                allowable_by(m.allowable_rule),
                m.u_lock_in
                    .map(|[a, b]| format!("{} to {}", num(Some(a), 4), num(Some(b), 4)))
                    .unwrap_or("—".into()),
                m.damping_required
                    .map(|x| format!("needs ξ0 ≥ {}: ", percent_at_least(x)))
                    .unwrap_or_default(),
                v.map(mode_outcome).unwrap_or_default()
            ))
        );
        let mut head = vec!["ξ0 [%]", "Sc", "A envelope", "A rigid", "λ"];
        if has_df {
            head.extend(["A DF", "λ DF"]);
        }
        head.extend([
            "A van der Pol",
            "peak y [m]",
            "y DF [m]",
            "acceleration [m/s²]",
            "U at peak [m/s]",
            "check",
        ]);
        let mut flagged = 0;
        let digits = vivpeak::study::digits::distinct_digits(
            &mine.iter().map(|r| 100.0 * r.damping).collect::<Vec<_>>(),
        );
        let rows: Vec<Row> = mine
            .iter()
            .map(|r| {
                let mark = mark(r.extrapolated, &mut flagged);
                let mut cells = vec![
                    Cell::text(&format!("{}{mark}", sig(100.0 * r.damping, digits))),
                    Cell::text(&num(Some(r.scruton), 4)),
                    Cell::text(&match r.tail {
                        vivpeak::response::Tail::BelowRange { .. } => "< data".to_string(),
                        _ => num(r.amax, 4),
                    }),
                    Cell::text(&num(r.amax_rigid, 4)),
                    Cell::text(&num(r.lambda, 4)),
                ];
                if has_df {
                    cells.push(Cell::text(&match r.df_tail {
                        Some(vivpeak::response::Tail::BelowRange { .. }) => "< data".to_string(),
                        _ => num(r.amax_df, 4),
                    }));
                    cells.push(Cell::text(&num(r.lambda_df, 4)));
                }
                cells.extend([
                    Cell::text(&num(r.amax_vdp, 4)),
                    Cell::text(&num(r.amax_m, 4)),
                    Cell::text(&num(r.amax_df.map(|a| a * depth), 4)),
                    Cell::text(&num(r.acceleration, 4)),
                    Cell::text(&num(r.u_peak, 4)),
                    match r.passes {
                        Some(true) => Cell::text("pass").with_class("pass"),
                        Some(false) => Cell::text("FAIL").with_class("fail"),
                        None => Cell::text("—"),
                    },
                ]);
                Row {
                    cells,
                    class: r.extrapolated.then_some("extrapolated"),
                }
            })
            .collect();
        out.push_str(&rich_table(&head, &rows));
        if flagged > 0 {
            let _ = write!(
                out,
                "<p class=\"footnote\">{}</p>",
                markup(&footnote(report))
            );
        }
        let df_below =
            |r: &&&ModeRow| matches!(r.df_tail, Some(vivpeak::response::Tail::BelowRange { .. }));
        if has_df && mine.iter().any(|r| r.amax_df.is_none() && !df_below(&r)) {
            out.push_str("<p class=\"footnote\">A DF “—”: the DF peak lies above the family's largest amplitude (not known from the data, nor its wind speed).</p>");
        }
        if has_df && mine.iter().any(|r| df_below(&r)) {
            let _ = write!(
                out,
                "<p class=\"footnote\">{}</p>",
                markup(crate::output::text::DF_BELOW_NOTE)
            );
        }
        if mine
            .iter()
            .any(|r| matches!(r.tail, vivpeak::response::Tail::BelowRange { .. }))
        {
            out.push_str("<p class=\"footnote\">A flexible “&lt; data”: the mode's H̄ is below the damping level down to the envelope's smallest data amplitude: its peak lies below the data, not known (check: pass when even that amplitude × D is within the allowable amplitude).</p>");
        }
    }
    out.push_str(&format!(
        "<p class=\"footnote\">{}</p>",
        markup("A = y/D at the deck's largest deflection; λ = A flexible / A rigid at the same Sc; peak y = A·D; check: y against the allowable amplitude. Every row is in modes.csv.")
    ));
    out
}

/// The sweep's table (thinned to [`crate::output::text::MAX_TABLE_ROWS`] evenly spread
/// rows, the only ones computed for it), extrapolated rows flagged.
fn sweep_html(report: &Report, sweep: &crate::run::SectionalRows) -> String {
    let total = sweep.len();
    let rows: Vec<vivpeak::study::SectionalRow> = sweep
        .thinned(crate::output::text::MAX_TABLE_ROWS)
        .into_iter()
        .map(|(_, r)| r)
        .collect();
    let thinned = rows.len() < total;
    let has_df = rows.iter().any(|r| r.df_tail.is_some());
    let has_band = rows.iter().any(|r| r.amax_low.is_some());
    let mut head = vec!["Sc", "level", "A envelope"];
    if has_band {
        head.extend(["90 % low", "90 % high"]);
    }
    if has_df {
        head.extend(["A DF", "Ur at peak"]);
    }
    head.extend(["A van der Pol", "note"]);
    let mut flagged = 0;
    let cells: Vec<Row> = rows
        .iter()
        .map(|r| {
            let mark = mark(r.extrapolated, &mut flagged);
            let mut c = vec![
                Cell::text(&format!("{}{mark}", num(Some(r.scruton), 4))),
                Cell::text(&num(Some(r.level), 4)),
                Cell::text(&crate::output::text::envelope_cell(r)),
            ];
            if has_band {
                c.push(Cell::text(&num(r.amax_low, 4)));
                c.push(Cell::text(&num(r.amax_high, 4)));
            }
            if has_df {
                c.push(Cell::text(&crate::output::text::df_cell(r)));
                c.push(Cell::text(&num(r.ur_peak, 4)));
            }
            let note = match crate::output::text::sectional_note(r) {
                "" if r.extrapolated => "beyond the data",
                n => n,
            };
            c.push(Cell::text(&num(r.amax_vdp, 4)));
            c.push(Cell::text(note));
            Row {
                cells: c,
                class: r.extrapolated.then_some("extrapolated"),
            }
        })
        .collect();
    let mut body = rich_table(&head, &cells);
    if flagged > 0 {
        let _ = write!(
            body,
            "<p class=\"footnote\">{}</p>",
            markup(&footnote(report))
        );
    }
    for (any, note) in [
        (
            rows.iter()
                .any(|r| matches!(r.tail, vivpeak::response::Tail::BelowRange { .. })),
            crate::output::text::BELOW_DATA_NOTE,
        ),
        (
            rows.iter()
                .any(|r| matches!(r.df_tail, Some(vivpeak::response::Tail::AboveRange { .. }))),
            crate::output::text::DF_ABOVE_NOTE,
        ),
        (
            rows.iter()
                .any(|r| matches!(r.df_tail, Some(vivpeak::response::Tail::BelowRange { .. }))),
            crate::output::text::DF_BELOW_NOTE,
        ),
    ] {
        if any {
            let _ = write!(body, "<p class=\"footnote\">{}</p>", markup(note));
        }
    }
    if thinned {
        let _ = write!(body, "<p>{} of {total} rows, evenly spread; all are in <a href=\"sectional.csv\">sectional.csv</a>.</p>", rows.len());
    }
    body
}

/// The Files section: a link to every file written into `dir` but the page itself.
pub fn files_section(dir: &Path, files: &[PathBuf]) -> Section {
    let about = |name: &str| match name {
        "results.json" => " — everything, the JSON of <code>vivpeak run --json</code>",
        "modes.csv" => " — the designer's table: every mode at every damping ratio",
        "sectional.csv" => " — the peak at every Scruton number of the sweep",
        "comparison.csv" => " — measured peaks against the models",
        "points.csv" => " — the envelope points",
        "series.csv" => " — the simulated record t, y, v (s, m, m/s)",
        "simulation.json" => " — the simulation's numbers",
        _ => "",
    };
    let mut body = String::from("<ul>");
    let mut figures = 0;
    for f in files {
        let rel = f.strip_prefix(dir).unwrap_or(f);
        if rel.starts_with("figures") {
            figures += 1;
            continue;
        }
        let name = rel.to_string_lossy().replace('\\', "/");
        if name == "report.html" {
            continue;
        }
        let _ = write!(
            body,
            "<li><a href=\"{n}\">{n}</a>{}</li>",
            about(&name),
            n = esc(&name)
        );
    }
    body.push_str("</ul>");
    if figures > 0 {
        let _ = write!(
            body,
            "<p>{figures} figure files in <code>figures/</code>: each figure as SVG and PNG, linked under it.</p>"
        );
    }
    Section {
        title: "Files".into(),
        body,
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x}"))
}

/// The designer's table as CSV: one row per mode and damping ratio (ξ0 in %, like the
/// report's tables).
fn modes_csv(rows: &[ModeRow], depth: f64) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let _ = w.write_record([
        "mode",
        "frequency_hz",
        "mass_kg_per_m",
        "damping_percent",
        "scruton",
        "amax",
        "amax_m",
        "amax_df",
        "amax_df_m",
        "amax_vdp",
        "acceleration_m_s2",
        "u_peak_m_s",
        "u_lock_in_low_m_s",
        "u_lock_in_high_m_s",
        "allowable_m",
        "allowable_rule",
        "passes",
        "damping_required_percent",
        "extrapolated",
        // Why a peak cell is empty: "below_range" (below the data), "above_range",
        // "unbounded"; "settles" otherwise (the JSON's keys of the same name).
        "tail",
        "df_tail",
    ]);
    for r in rows {
        let b = |x: Option<bool>| x.map_or(String::new(), |b| b.to_string());
        let _ = w.write_record([
            r.name.clone(),
            format!("{}", r.frequency_hz),
            format!("{}", r.mass),
            format!("{}", 100.0 * r.damping),
            format!("{}", r.scruton),
            opt(r.amax),
            opt(r.amax_m),
            opt(r.amax_df),
            opt(r.amax_df.map(|a| a * depth)),
            opt(r.amax_vdp),
            opt(r.acceleration),
            opt(r.u_peak),
            opt(r.u_lock_in.map(|u| u[0])),
            opt(r.u_lock_in.map(|u| u[1])),
            format!("{}", r.allowable_m),
            r.allowable_rule.to_string(),
            b(r.passes),
            opt(r.damping_required.map(|x| 100.0 * x)),
            r.extrapolated.to_string(),
            vivpeak::study::tail_name(r.tail).to_string(),
            r.df_tail
                .map_or(String::new(), |t| vivpeak::study::tail_name(t).to_string()),
        ]);
    }
    w.into_inner()
        .map(|v| String::from_utf8_lossy(&v).into_owned())
        .unwrap_or_default()
}

/// The results as CSV tables: (file name, text), but for `sectional.csv` (streamed by
/// [`super::write`]).
pub fn csv_tables(report: &Report) -> Vec<(&'static str, String)> {
    let mut out = Vec::new();
    if let Some(rows) = report.modes.as_deref().filter(|r| !r.is_empty()) {
        out.push(("modes.csv", modes_csv(rows, report.section[1])));
    }
    if let Some(rows) = &report.comparison {
        let mut s = String::from("scruton,ur,measured,amax,error,amax_vdp,error_vdp\n");
        for r in rows {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{}",
                r.scruton,
                opt(r.ur),
                r.measured,
                opt(r.amax),
                opt(r.error),
                opt(r.amax_vdp),
                opt(r.error_vdp)
            );
        }
        out.push(("comparison.csv", s));
    }
    let mut s = String::from("amplitude,h1,source,ur,scruton\n");
    for p in &report.points {
        let _ = writeln!(
            s,
            "{},{},{},{},{}",
            p.amplitude,
            p.h1,
            p.source,
            opt(p.ur),
            opt(p.scruton)
        );
    }
    out.push(("points.csv", s));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warnings_that_differ_only_in_their_mode_and_numbers_are_one() {
        let w = vec![
            "mode 1: at the DF peaks up to 2.20 % of ∫φ² lies below".to_string(),
            "mode 2: at the DF peaks up to 10.93 % of ∫φ² lies below".to_string(),
            "mode 3: at the DF peaks up to 6.55 % of ∫φ² lies below".to_string(),
            "something else entirely".to_string(),
        ];
        let g = group_warnings(&w, &["mode 1", "mode 2", "mode 3"]);
        assert_eq!(
            g,
            vec![
                "mode 1, mode 2, mode 3: at the DF peaks up to 2.20 to 10.93 % of ∫φ² lies below",
                "something else entirely"
            ]
        );
        assert_eq!(split_numbers("a 1.5 b 2"), vec!["a ", "1.5", " b ", "2"]);
    }
}
