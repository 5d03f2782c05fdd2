//! The bundled examples, compiled into the binary so that `vivpeak example` works from any
//! directory: each is a case file with its data and source note.

use crate::diag::InputError;
use crate::output::html::{page as html, write_atomic};
use std::path::{Path, PathBuf};

/// One bundled example.
pub struct Example {
    /// Directory name under `examples/`.
    pub name: &'static str,
    /// One line on what it shows.
    pub about: &'static str,
    /// Its files: (name, contents); the first is the case file when `runs`.
    pub files: &'static [(&'static str, &'static str)],
    /// Whether it is a case to run (otherwise data that other examples use).
    pub runs: bool,
}

macro_rules! file {
    ($dir:literal, $name:literal) => {
        (
            $name,
            include_str!(concat!("../../../examples/", $dir, "/", $name)),
        )
    };
}

/// Every bundled example.
pub const EXAMPLES: &[Example] = &[
    Example {
        name: "marra2015",
        about: "B/D = 4 rectangle, Marra et al. (2015) peak amplitudes at nine Scruton numbers: Eq. 12 fit against van der Pol",
        files: &[file!("marra2015", "case.toml"), file!("marra2015", "peaks.csv"), file!("marra2015", "SOURCE.md")],
        runs: true,
    },
    Example {
        name: "simulate",
        about: "a time-domain record of the same section driven by its Eq. 12 envelope, against the algebraic steady amplitude (uses ../marra2015)",
        files: &[file!("simulate", "case.toml")],
        runs: true,
    },
    Example {
        name: "cable-stayed",
        about: "the paper's cable-stayed bridge (Table 2): five vertical modes, envelope, DF and van der Pol models, designer's numbers (girder-model shapes and a synthetic family: approximations)",
        files: &[file!("cable-stayed", "case.toml"), file!("cable-stayed", "table2.csv"), file!("cable-stayed", "SOURCE.md")],
        runs: true,
    },
    Example {
        name: "suspension",
        about: "the paper's suspension bridge (Table 3), the same way",
        files: &[file!("suspension", "case.toml"), file!("suspension", "table3.csv"), file!("suspension", "SOURCE.md")],
        runs: true,
    },
    Example {
        name: "identification",
        about: "H1*(A, K) identified from decay and grow records (synthetic, 1 % noise), a wind-off decay and steady amplitudes, with 90 % bootstrap bands",
        files: &[
            file!("identification", "case.toml"),
            file!("identification", "decay-8.14.csv"),
            file!("identification", "grow-8.14.csv"),
            file!("identification", "decay-9.00.csv"),
            file!("identification", "wind-off.csv"),
            file!("identification", "steady.csv"),
            file!("identification", "SOURCE.md"),
        ],
        runs: true,
    },
    Example {
        name: "synthetic-b4",
        about: "a SYNTHETIC H1*(A, K) family of the B/D = 4 section whose upper boundary is the Marra envelope (the bridge examples' family): the DF model's lock-in curves against the envelope model on the rigid section",
        files: &[file!("synthetic-b4", "case.toml"), file!("synthetic-b4", "family.csv"), file!("synthetic-b4", "SOURCE.md"), file!("synthetic-b4", "make_family.py")],
        runs: true,
    },
];

/// Makes `dir` the folder of the examples: created if needed; an existing one must be empty
/// or hold earlier examples (their marker, or `index.html` and `inputs/`), so that the
/// inputs and the index written there never replace a user's own files.
pub fn claim(dir: &Path) -> Result<(), InputError> {
    let marker = dir.join(crate::files::REPORT_MARKER);
    if dir.is_dir() {
        let ours = crate::files::empty_or_ours(dir, &["index.html", "inputs/"])
            .map_err(|e| InputError(format!("{}: {}", dir.display(), crate::diag::io_cause(&e))))?;
        if !ours {
            return Err(InputError(format!(
                "{}: will not write the examples here: it is a folder with files that are not \
                 vivpeak's examples; choose a new or empty folder (--out)",
                dir.display()
            )));
        }
    } else if dir.exists() {
        return Err(InputError(format!(
            "{}: will not write the examples here: it is not a folder",
            dir.display()
        )));
    }
    std::fs::create_dir_all(dir).map_err(|e| {
        InputError(format!(
            "{}: cannot create: {}",
            dir.display(),
            crate::diag::io_cause(&e)
        ))
    })?;
    write_atomic(
        &marker,
        b"The bundled examples, written by `vivpeak example`.\n",
    )
}

/// Writes example `ex`'s files into `dir/inputs/<name>/` and returns its case file.
pub fn unpack(ex: &Example, dir: &Path) -> Result<PathBuf, InputError> {
    let d = dir.join("inputs").join(ex.name);
    std::fs::create_dir_all(&d)
        .map_err(|e| InputError(format!("{}: cannot create: {e}", d.display())))?;
    for (name, text) in ex.files {
        write_atomic(&d.join(name), text.as_bytes())?;
    }
    Ok(d.join(ex.files[0].0))
}

/// The index page linking the example reports, each with its verdict's first statement.
pub fn index(done: &[(&Example, crate::output::html::Written)]) -> String {
    let mut body = String::from("<ul>");
    for (ex, written) in done {
        let rel = format!("{}/report.html", ex.name);
        let verdict = written
            .verdict
            .summary
            .first()
            .map(|s| {
                let class = match written.verdict.passes {
                    Some(true) => "pass",
                    Some(false) => "fail",
                    None => "unknown",
                };
                format!("<br /><span class=\"{class}\">{}</span>", html::markup(s))
            })
            .unwrap_or_default();
        body.push_str(&format!(
            "<li><a href=\"{}\">{}</a>: {} (inputs in <code>inputs/{}/</code>){verdict}</li>",
            html::esc(&rel),
            html::esc(&written.title),
            html::esc(ex.about),
            html::esc(ex.name)
        ));
    }
    body.push_str("</ul>");
    html::page(
        "vivpeak — bundled examples",
        "<p>Reports of every example bundled with vivpeak. Each was computed from the inputs next to it; edit them and run <code>vivpeak report inputs/NAME/case.toml --out NAME</code> to redo one.</p>",
        &[html::Section {
            title: "Examples".into(),
            body,
        }],
    )
}

/// What `vivpeak example` prints when done: each report's verdict in brief and its count of
/// warnings, then the index to open as a `file://` URL.
pub fn closing(done: &[(&Example, crate::output::html::Written)], index: &Path) -> String {
    use crate::output::text::{file_url, verdict_brief};
    let width = done.iter().map(|(e, _)| e.name.len()).max().unwrap_or(0) + 2;
    let mut out = String::new();
    for (ex, w) in done {
        verdict_brief(
            &mut out,
            &format!("{:<width$}", ex.name),
            &w.verdict,
            w.warnings.len(),
        );
    }
    out.push_str(&format!("open {}\n", file_url(index)));
    out
}
