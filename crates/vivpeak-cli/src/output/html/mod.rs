//! `vivpeak report`: a self-contained HTML report (inline SVG figures, no network) with every
//! figure also as SVG and PNG, and the results as CSV and JSON.

pub mod bridge;
pub mod content;
pub mod figure;
pub mod page;
pub mod records;
pub mod sectional;

use crate::case::Case;
use crate::diag::InputError;
use crate::files::{write_streamed, Inputs, StagedDir};
use crate::run::{Models, Report, SectionalRows};
use crate::table::{num, pct};
pub use content::csv_tables;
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
    /// The verdict of the results.
    pub verdict: vivpeak::study::Verdict,
    /// The study's title.
    pub title: String,
}

pub use crate::files::write_atomic;

/// The figures of a case, in the order the report shows them.
pub fn figures(case: &Case, models: &Models, report: &Report) -> Vec<Figure> {
    let rows = report.modes.as_deref().unwrap_or_default();
    [
        sectional::h1_figure(models, sectional::amplitude_used(report)),
        sectional::peak_figure(case, models, report),
        sectional::lock_in_figure(report),
        sectional::identified_figure(report, models),
        bridge::peak_figure(
            rows,
            case.section.depth,
            report.envelope.as_ref().and_then(|e| e.amplitude_range),
        ),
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
        ..written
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
    let mut all_sections = content::sections(case, &report, &blocks);
    all_sections.extend(extra_sections);
    all_sections.push(content::files_section(dir, &files));
    let page = page::page(
        &report.inputs.title,
        &content::head(case, &report),
        &all_sections,
    );
    let html_path = dir.join("report.html");
    write_atomic(&html_path, page.as_bytes())?;
    files.push(html_path.clone());
    tick("report.html");
    Ok(Written {
        html: html_path,
        files,
        warnings: report.warnings.all(),
        verdict: report.verdict.get(),
        title: report.inputs.title.clone(),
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

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x}"))
}

/// `sectional.csv`: every row of the sweep, streamed chunk by chunk.
fn sectional_csv(sweep: &SectionalRows, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    w.write_all(
        b"scruton,level,amax,amax_df,ur_peak,amax_vdp,extrapolated,tail,df_tail,amax_low,amax_high\n",
    )?;
    sweep.for_each_chunk(|rows| {
        for r in rows {
            writeln!(
                w,
                "{},{},{},{},{},{},{},{},{},{},{}",
                r.scruton,
                r.level,
                opt(r.amax),
                opt(r.amax_df),
                opt(r.ur_peak),
                opt(r.amax_vdp),
                r.extrapolated,
                vivpeak::study::tail_name(r.tail),
                r.df_tail.map_or("", vivpeak::study::tail_name),
                opt(r.amax_low),
                opt(r.amax_high)
            )?;
        }
        Ok::<(), std::io::Error>(())
    })?;
    Ok(())
}
