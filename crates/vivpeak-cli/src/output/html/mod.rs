//! `vivpeak report`: a self-contained HTML report (inline SVG figures, no network) with every
//! figure also as SVG and PNG, and the results as CSV and JSON.

pub mod bridge;
pub mod figure;
pub mod page;
pub mod records;
pub mod sectional;

use crate::case::Case;
use crate::diag::InputError;
use crate::files::{write_streamed, Inputs, StagedDir};
use crate::run::{Models, Report, SectionalRows};
use crate::table::{num, pct};
use figure::Figure;
use page::{esc, Section};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// What a report run wrote.
#[derive(Debug, Clone)]
pub struct Written {
    /// The HTML page.
    pub html: PathBuf,
    /// Every file written.
    pub files: Vec<PathBuf>,
    /// The warnings of the results, in order.
    pub warnings: Vec<String>,
}

pub use crate::files::write_atomic;

/// The figures of a case, in the order the report shows them.
pub fn figures(case: &Case, models: &Models, report: &Report) -> Vec<Figure> {
    let rows = report.modes.as_deref().unwrap_or_default();
    [
        sectional::h1_figure(models),
        sectional::peak_figure(case, models, report),
        sectional::lock_in_figure(report),
        sectional::identified_figure(report, models),
        bridge::peak_figure(rows, case.section.depth),
        bridge::lambda_figure(rows),
        bridge::aero_damping_figure(case, models, rows),
        case.bridge.as_ref().and_then(bridge::shapes_figure),
    ]
    .into_iter()
    .flatten()
    .collect()
}

/// Writes the report of `case` into `dir` (created if needed). `tick` is called after each
/// step, for a progress bar.
///
/// The report is a transaction: it is written into a fresh folder beside `dir`, which then
/// takes the place of `dir` whole ([`StagedDir`]), so that `dir` holds the old report or the
/// new one, never a mix, and no stale file of the old one. `dir` must be new, empty or an
/// earlier report, and hold no file the case reads.
pub fn write(case: &Case, dir: &Path, tick: impl FnMut(&str)) -> Result<Written, InputError> {
    let inputs = Inputs::new(case.inputs.iter().map(PathBuf::as_path));
    let staged = StagedDir::begin(dir, &inputs)?;
    let written = write_into(case, staged.path(), tick)?;
    let staging = staged.path().to_path_buf();
    staged.commit()?;
    let moved = |p: PathBuf| match p.strip_prefix(&staging) {
        Ok(rel) => dir.join(rel),
        Err(_) => p,
    };
    Ok(Written {
        html: moved(written.html),
        files: written.files.into_iter().map(moved).collect(),
        warnings: written.warnings,
    })
}

/// Writes the report of `case` into the fresh folder `dir`.
fn write_into(case: &Case, dir: &Path, mut tick: impl FnMut(&str)) -> Result<Written, InputError> {
    let models = crate::run::models(case)?;
    let report = crate::run::run_with(case, &models)?;
    tick("computed");
    let fig_dir = dir.join("figures");
    std::fs::create_dir_all(&fig_dir)
        .map_err(|e| InputError(format!("{}: cannot create: {e}", fig_dir.display())))?;
    let mut files = Vec::new();
    let mut blocks = Vec::new();
    for f in &figures(case, &models, &report) {
        blocks.push(emit(f, &fig_dir, &mut files)?);
        tick(&f.id);
    }
    let mut extra_sections = Vec::new();
    if let Some(records) = &report.records {
        let base = case.path.parent().unwrap_or(Path::new(""));
        let mut body = String::new();
        for (i, r) in records.iter().enumerate() {
            let table = crate::data::read_table(&base.join(&r.file), "record", &["t", "y"], &[])?;
            let fig = records::measured_record_figure(
                &format!("record-{}", i + 1),
                &format!("Record {} ({}, Ur = {})", r.file, r.kind, r.ur),
                table.column("t"),
                table.column("y"),
                case.section.depth,
                r.steady_amplitude,
            );
            body.push_str(&emit(&fig, &fig_dir, &mut files)?);
            tick(&fig.id);
        }
        extra_sections.push(Section {
            title: "Wind-tunnel records".into(),
            body,
        });
    }
    if case.simulate.is_some() {
        let (fig, section, mut f) = simulation(case, dir)?;
        let block = emit(&fig, &fig_dir, &mut files)?;
        files.append(&mut f);
        extra_sections.push(Section {
            title: section.title,
            body: format!("{}{block}", section.body),
        });
        tick(&fig.id);
    }
    // Streamed (the bytes of `vivpeak run --json`): a 10^7-row sweep is gigabytes of JSON.
    let json_path = dir.join("results.json");
    write_streamed(&json_path, &Inputs::default(), |w| {
        crate::output::json::write(w, &report)?;
        w.write_all(b"\n")
    })?;
    files.push(json_path);
    if let Some(sweep) = &report.sectional {
        let p = dir.join("sectional.csv");
        write_streamed(&p, &Inputs::default(), |w| sectional_csv(sweep, w))?;
        files.push(p);
    }
    for (name, csv) in csv_tables(&report) {
        let p = dir.join(name);
        write_atomic(&p, csv.as_bytes())?;
        files.push(p);
    }
    let mut all_sections = sections(&report, &blocks);
    let files_section = all_sections.pop();
    all_sections.extend(extra_sections);
    all_sections.extend(files_section);
    let title = format!("vivpeak report — {}", case.path.display());
    let page = page::page(&title, &intro(case, &report), &all_sections);
    let html_path = dir.join("report.html");
    write_atomic(&html_path, page.as_bytes())?;
    files.push(html_path.clone());
    tick("report.html");
    Ok(Written {
        html: html_path,
        files,
        warnings: report.warnings.all(),
    })
}

/// Writes `fig` as SVG and PNG into `fig_dir`, records the files, and returns its HTML block.
fn emit(fig: &Figure, fig_dir: &Path, files: &mut Vec<PathBuf>) -> Result<String, InputError> {
    let fail = |e: String| InputError(format!("figure {}: {e}", fig.id));
    let svg = fig.svg().map_err(fail)?;
    let svg_path = fig_dir.join(format!("{}.svg", fig.id));
    write_atomic(&svg_path, svg.as_bytes())?;
    let png_path = fig_dir.join(format!("{}.png", fig.id));
    write_atomic(&png_path, &fig.png().map_err(fail)?)?;
    files.extend([svg_path, png_path]);
    Ok(page::figure(fig, &svg))
}

/// Runs the case's `[simulate]` table, writing `series.csv` and `simulation.json` into `dir`;
/// returns the record's figure, a section with its numbers, and the files written.
fn simulation(case: &Case, dir: &Path) -> Result<(Figure, Section, Vec<PathBuf>), InputError> {
    let series = dir.join("series.csv");
    let sim = crate::simulate::run(case, Some(&series))?;
    let json_path = dir.join("simulation.json");
    write_atomic(
        &json_path,
        &serde_json::to_vec_pretty(&sim).map_err(|e| InputError(e.to_string()))?,
    )?;
    let table = crate::data::read_table(&series, "series", &["t", "y", "v"], &[])?;
    let s = &sim.simulation;
    let rec = records::Record {
        t: table.column("t"),
        y: table.column("y"),
        v: table.column("v"),
        omega: s.omega,
    };
    let fig = records::record_figure(
        "simulation-record",
        &format!("Simulated record at Sc = {:.4}", s.scruton),
        &rec,
        case.section.depth,
        s.algebraic_amplitude,
    );
    let rows = vec![
        vec!["model".into(), s.model.clone()],
        vec![
            "steady amplitude of the record (mean A over the last 10 %)".into(),
            num(Some(s.steady_amplitude), 5),
        ],
        vec![
            "harmonic balance (Eq. 11)".into(),
            num(s.algebraic_amplitude, 5),
        ],
        vec!["relative difference".into(), pct(s.relative_difference)],
        vec![
            "RK4 steps, step".into(),
            format!("{}, {} s", s.steps, num(Some(s.dt), 4)),
        ],
        vec![
            "settled".into(),
            if s.settled { "yes".into() } else { "no".into() },
        ],
    ];
    let mut body = page::table(&["quantity", "value"], &rows);
    for w in &sim.warnings {
        let _ = write!(body, "<div class=\"warn\">{}</div>", esc(w));
    }
    body.push_str("<p>The record is in <a href=\"series.csv\">series.csv</a> (t, y, v in s, m, m/s), the numbers in <a href=\"simulation.json\">simulation.json</a>.</p>");
    Ok((
        fig,
        Section {
            title: "Time-domain simulation".into(),
            body,
        },
        vec![series, json_path],
    ))
}

fn intro(case: &Case, report: &Report) -> String {
    let mut s = format!(
        "<p>Case <code>{}</code>: section B = {} m, D = {} m (B/D = {}), air density {} kg/m³. Amplitudes are A = y/D; H1* is D-based; Sc = 4πmξ0/(ρBD).</p>",
        esc(&case.path.display().to_string()),
        num(Some(case.section.width), 4),
        num(Some(case.section.depth), 4),
        num(Some(case.section.width / case.section.depth), 4),
        num(Some(case.air.density), 4)
    );
    for w in &report.warnings.all() {
        let _ = write!(s, "<div class=\"warn\">{}</div>", esc(w));
    }
    s
}

fn sections(report: &Report, figures: &[String]) -> Vec<Section> {
    let mut out = Vec::new();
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
            "<p>Envelope H1*max(A) = P0 + Σ P<sub>i</sub> exp(−A/c<sub>i</sub>) (Eq. 12), {}.</p>{}",
            if e.origin == "fit" { format!("fitted to {} points", report.points.len()) } else { "given in the case file".into() },
            page::table(&["", "P", "c"], &rows)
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
    if let Some(v) = &report.vdp {
        let _ = write!(
            models,
            "<p>Van der Pol: H1* = h0 (1 − εA²/4) with h0 = {}, ε = {}.</p>",
            num(Some(v.h0), 6),
            num(Some(v.epsilon), 6)
        );
    }
    if !models.is_empty() {
        out.push(Section {
            title: "Aerodynamic models".into(),
            body: models,
        });
    }
    if !figures.is_empty() {
        out.push(Section {
            title: "Figures".into(),
            body: figures.join("\n"),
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
        let mut body = page::table(&crate::output::text::COMPARISON_HEADER, &cells);
        if step > 1 {
            let _ = write!(body, "<p>Every {step}th of {} measured peaks; all are in <a href=\"comparison.csv\">comparison.csv</a>.</p>", rows.len());
        }
        out.push(Section {
            title: "Measured peaks against the models".into(),
            body,
        });
    }
    let modes = report.modes.as_deref().unwrap_or_default();
    if !modes.is_empty() {
        out.push(Section {
            title: "Bridge modes: the designer's numbers".into(),
            body: bridge::summary_html(modes),
        });
    }
    if let Some(sweep) = &report.sectional {
        let total = sweep.len();
        let rows = sweep.thinned(crate::output::text::MAX_TABLE_ROWS);
        let step = total.div_ceil(crate::output::text::MAX_TABLE_ROWS).max(1);
        let cells: Vec<Vec<String>> = rows
            .iter()
            .map(|(_, r)| {
                vec![
                    num(Some(r.scruton), 4),
                    num(Some(r.level), 4),
                    num(r.amax, 4),
                    num(r.amax_df, 4),
                    num(r.ur_peak, 4),
                    num(r.amax_vdp, 4),
                    if r.extrapolated {
                        "extrapolated".into()
                    } else {
                        String::new()
                    },
                ]
            })
            .collect();
        let mut body = page::table(
            &[
                "Sc",
                "level",
                "A envelope",
                "A DF",
                "Ur at peak",
                "A van der Pol",
                "note",
            ],
            &cells,
        );
        if step > 1 {
            let _ = write!(body, "<p>{} of {total} rows, evenly spread; all are in <a href=\"sectional.csv\">sectional.csv</a>.</p>", rows.len());
        }
        out.push(Section {
            title: "Peak amplitudes of the rigid section".into(),
            body,
        });
    }
    out.push(Section {
        title: "Files".into(),
        body: "<p><a href=\"results.json\">results.json</a> (everything, the JSON of <code>vivpeak run --json</code>), <a href=\"sectional.csv\">sectional.csv</a>, <a href=\"comparison.csv\">comparison.csv</a>, <a href=\"points.csv\">points.csv</a>, and every figure as SVG and PNG in <code>figures/</code>.</p>".into(),
    });
    out
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x}"))
}

/// `sectional.csv`: every row of the sweep, streamed chunk by chunk.
fn sectional_csv(sweep: &SectionalRows, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    w.write_all(b"scruton,level,amax,amax_df,ur_peak,amax_vdp,extrapolated,tail\n")?;
    sweep.for_each_chunk(|rows| {
        for r in rows {
            writeln!(
                w,
                "{},{},{},{},{},{},{},{}",
                r.scruton,
                r.level,
                opt(r.amax),
                opt(r.amax_df),
                opt(r.ur_peak),
                opt(r.amax_vdp),
                r.extrapolated,
                vivpeak::study::tail_name(r.tail)
            )?;
        }
        Ok::<(), std::io::Error>(())
    })?;
    Ok(())
}

/// The results as CSV tables: (file name, text), but for `sectional.csv` (streamed apart).
pub fn csv_tables(report: &Report) -> Vec<(&'static str, String)> {
    let mut out = Vec::new();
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
