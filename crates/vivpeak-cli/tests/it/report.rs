//! Tests of `vivpeak report` and `vivpeak example`: the files are there, the HTML holds every
//! expected figure, each SVG has labelled axes with units and the series it should, no
//! legend box covers a plotted point (computed from the SVG), the page parses with the
//! verdict before the first figure, every extrapolated row is flagged, every local link
//! resolves, and (when Chromium is installed) the page renders without console errors,
//! its screenshots kept for review.

use crate::util::Dir;
use std::path::{Path, PathBuf};

/// The texts of an SVG document, trimmed.
fn svg_texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).expect("SVG parses as XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .collect()
}

/// The axis labels (x, y) of a plotters SVG: the y label is the rotated one.
fn axis_labels(svg: &str) -> (String, String) {
    let doc = roxmltree::Document::parse(svg).unwrap();
    let labelled: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter(|n| n.text().is_some_and(|t| t.contains('[')))
        .collect();
    let y = labelled.iter().find(|n| {
        n.attribute("transform")
            .is_some_and(|t| t.contains("rotate"))
    });
    let x = labelled.iter().find(|n| n.attribute("transform").is_none());
    (
        x.and_then(|n| n.text()).unwrap_or("").trim().to_string(),
        y.and_then(|n| n.text()).unwrap_or("").trim().to_string(),
    )
}

/// The legend entries of a figure: every text but the tick numbers, the axis labels (with a
/// unit in brackets) and the title (the first text).
fn legend(svg: &str) -> Vec<String> {
    svg_texts(svg)
        .into_iter()
        .filter(|t| !t.is_empty() && t.parse::<f64>().is_err() && !t.contains('['))
        .skip(1)
        .collect()
}

fn read_svg(dir: &Path, id: &str) -> String {
    std::fs::read_to_string(dir.join("figures").join(format!("{id}.svg")))
        .unwrap_or_else(|e| panic!("{id}.svg: {e}"))
}

/// Checks the axes (label with a unit in brackets) and that `entries` are in the legend
/// (each once); returns the legend.
fn check_figure(dir: &Path, id: &str, x_unit: &str, y_unit: &str, entries: &[&str]) -> Vec<String> {
    let svg = read_svg(dir, id);
    let (x, y) = axis_labels(&svg);
    assert!(x.contains(x_unit), "{id}: x label {x:?}");
    assert!(y.contains(y_unit), "{id}: y label {y:?}");
    let legend = legend(&svg);
    for e in entries {
        assert_eq!(
            legend.iter().filter(|t| t == e).count(),
            1,
            "{id}: legend entry {e:?} in {legend:?}"
        );
    }
    // No literal underscore for a subscript, no "-0" tick, no "10.0" for 10.
    for t in svg_texts(&svg) {
        assert!(!t.contains("ξ_"), "{id}: {t:?}");
        if t.parse::<f64>().is_ok() {
            assert!(
                !t.starts_with("-0") || t.parse::<f64>().unwrap() != 0.0,
                "{id}: tick {t:?}"
            );
        }
    }
    let png = std::fs::read(dir.join("figures").join(format!("{id}.png"))).unwrap();
    assert_eq!(&png[1..4], b"PNG", "{id}.png is a PNG");
    legend
}

/// The points of a `points` attribute.
fn points(s: &str) -> Vec<(f64, f64)> {
    s.split_whitespace()
        .filter_map(|p| {
            let (x, y) = p.split_once(',')?;
            Some((x.parse().ok()?, y.parse().ok()?))
        })
        .collect()
}

/// Legend boxes must not cover plotted data: in the SVG, the legend's box is the one
/// rectangle stroked in its border colour; every plotted line (a polyline in a data colour,
/// or a black one of more than two points: mesh and axes are two-point black or grey lines),
/// marker and band must stay out of it, except the legend's own swatches (entirely inside
/// it, in its swatch column). Returns how many data elements were checked.
fn legend_covers_no_data(svg: &str, id: &str) -> usize {
    let doc = roxmltree::Document::parse(svg).unwrap();
    let num = |n: &roxmltree::Node, a: &str| n.attribute(a).and_then(|v| v.parse::<f64>().ok());
    let boxes: Vec<(f64, f64, f64, f64)> = doc
        .descendants()
        .filter(|n| n.has_tag_name("rect") && n.attribute("stroke") == Some("#B4B4B4"))
        .filter_map(|n| {
            Some((
                num(&n, "x")?,
                num(&n, "y")?,
                num(&n, "x")? + num(&n, "width")?,
                num(&n, "y")? + num(&n, "height")?,
            ))
        })
        .collect();
    assert!(boxes.len() <= 1, "{id}: one legend box, got {boxes:?}");
    let Some(&(x0, y0, x1, y1)) = boxes.first() else {
        return 0;
    };
    let inside = |(x, y): (f64, f64)| x > x0 && x < x1 && y > y0 && y < y1;
    let mut checked = 0;
    for n in doc.descendants() {
        let colour = n
            .attribute("stroke")
            .filter(|c| *c != "none")
            .or(n.attribute("fill"))
            .unwrap_or("none");
        let greyish = matches!(colour, "#000000" | "#EBEBEB" | "#FFFFFF" | "none");
        if n.has_tag_name("polyline") || n.has_tag_name("polygon") {
            let pts = points(n.attribute("points").unwrap_or(""));
            if greyish && pts.len() <= 2 {
                continue;
            }
            checked += 1;
            if pts.iter().all(|&p| inside(p)) {
                continue; // a swatch
            }
            // Along every segment, every pixel.
            for w in pts.windows(2) {
                let (a, b) = (w[0], w[1]);
                let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).max(1);
                for k in 0..=n {
                    let t = k as f64 / n as f64;
                    let p = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
                    assert!(
                        !inside(p),
                        "{id}: the legend box {boxes:?} covers a plotted line at {p:?}"
                    );
                }
            }
            if pts.len() == 1 {
                assert!(!inside(pts[0]), "{id}: legend covers {pts:?}");
            }
        } else if n.has_tag_name("circle") {
            let (Some(cx), Some(cy)) = (num(&n, "cx"), num(&n, "cy")) else {
                continue;
            };
            checked += 1;
            let swatch = inside((cx, cy)) && cx < x0 + 34.0;
            let r = num(&n, "r").unwrap_or(0.0);
            let hits = cx + r > x0 && cx - r < x1 && cy + r > y0 && cy - r < y1;
            assert!(
                swatch || !hits,
                "{id}: the legend box covers a marker at ({cx}, {cy})"
            );
        }
    }
    checked
}

fn case_with_family() -> Dir {
    let d = Dir::valid();
    d.write(
        "case.toml",
        "[section]\nwidth = 0.3\ndepth = 0.075\n[aero]\npeaks = \"peaks.csv\"\nfamily = \"family.csv\"\nterms = 2\n[sectional]\nscruton = [2.0, 10.0, 30.0]\n",
    );
    d
}

#[test]
fn the_report_has_every_figure_with_units_and_series() {
    let d = case_with_family();
    let out = d.run(&["report", "case.toml", "--out", "rep"]);
    assert_eq!(out.code, 0, "{}", out.stderr);
    assert!(out.stdout.contains("report.html"), "{}", out.stdout);
    let rep = d.path("rep");
    for f in [
        "report.html",
        "results.json",
        "sectional.csv",
        "comparison.csv",
        "points.csv",
    ] {
        assert!(rep.join(f).is_file(), "{f}");
    }
    // No bridge: no designer's table.
    assert!(!rep.join("modes.csv").exists());
    check_figure(
        &rep,
        "h1-envelope",
        "A = y/D",
        "H₁*",
        &[
            "H₁*(A, K), 2 curves: Ur = 8 (dark) to 9 (light)",
            "envelope points (fitted)",
            "H₁*max, Eq. 12",
            "envelope beyond its data (extrapolated)",
            "van der Pol, h0(1 − εA²/4)",
            "amplitude range of the envelope's data",
        ],
    );
    check_figure(
        &rep,
        "peak-vs-scruton",
        "Sc",
        "Amax",
        &[
            "measured peaks",
            "envelope model (Eq. 12)",
            "describing-function model",
            "van der Pol model",
            "amplitude range of the envelope's data",
        ],
    );
    // Two reduced speeds are no lock-in curve: no figure of one.
    assert!(!rep.join("figures/lock-in.svg").exists());

    // The HTML holds each figure inline, parseable as SVG, and links its files.
    let html = std::fs::read_to_string(rep.join("report.html")).unwrap();
    for id in ["h1-envelope", "peak-vs-scruton"] {
        let start = html
            .find(&format!("<figure id=\"{id}\""))
            .unwrap_or_else(|| panic!("figure {id} in HTML"));
        let block = &html[start..];
        let svg = &block[block.find("<svg").unwrap()..block.find("</svg>").unwrap() + 6];
        assert!(!svg_texts(svg).is_empty());
        assert!(block.contains(&format!("figures/{id}.png")));
    }
    assert!(
        !html.contains("<script"),
        "no script: opens from disk, no network"
    );
    // The only URLs are the XML namespaces: nothing is fetched from the network.
    assert_eq!(
        html.matches("http").count(),
        html.matches("http://www.w3.org/2000/svg").count()
            + html.matches("http://www.w3.org/1999/xhtml").count()
    );
    // The JSON equals `vivpeak run --json`.
    let run = d.run(&["run", "case.toml", "--json"]);
    let a: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let b: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(rep.join("results.json")).unwrap()).unwrap();
    assert_eq!(a["sectional"], b["sectional"]);
    assert_eq!(a["verdict"], b["verdict"]);
    check_page(&rep, &b);
}

/// The HTML page of a report in `dir` with its results: it parses (as XML: the page is
/// polyglot), the verdict comes before the first figure, there are at least as many flagged
/// rows as extrapolated rows in the results, and every local link resolves (files on disk,
/// anchors on the page).
fn check_page(dir: &Path, results: &serde_json::Value) {
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    let opts = roxmltree::ParsingOptions {
        allow_dtd: true,
        ..Default::default()
    };
    let doc = roxmltree::Document::parse_with_options(&html, opts)
        .unwrap_or_else(|e| panic!("{}: the page does not parse: {e}", dir.display()));
    let verdict = doc
        .descendants()
        .find(|n| n.attribute("id") == Some("verdict"))
        .unwrap_or_else(|| panic!("{}: no element id=verdict", dir.display()));
    if let Some(fig) = doc.descendants().find(|n| n.has_tag_name("figure")) {
        assert!(
            verdict.range().start < fig.range().start,
            "{}: the verdict comes after a figure",
            dir.display()
        );
    }
    let flagged = doc
        .descendants()
        .filter(|n| n.has_tag_name("tr") && n.attribute("class") == Some("extrapolated"))
        .count();
    let count = |key: &str| {
        results[key].as_array().map_or(0, |rows| {
            rows.iter().filter(|r| r["extrapolated"] == true).count()
        })
    };
    let extrapolated = count("modes") + count("sectional");
    assert!(
        flagged >= extrapolated,
        "{}: {flagged} flagged rows for {extrapolated} extrapolated",
        dir.display()
    );
    assert_eq!(
        results["verdict"]["extrapolated_rows"].as_u64(),
        Some(extrapolated as u64)
    );
    let ids: Vec<&str> = doc
        .descendants()
        .filter_map(|n| n.attribute("id"))
        .collect();
    for n in doc.descendants() {
        for link in [n.attribute("href"), n.attribute("src")]
            .into_iter()
            .flatten()
        {
            if let Some(anchor) = link.strip_prefix('#') {
                assert!(ids.contains(&anchor), "{}: no #{anchor}", dir.display());
            } else if !link.contains("://") {
                assert!(
                    dir.join(link).is_file(),
                    "{}: the link {link} has no file",
                    dir.display()
                );
            }
        }
    }
}

/// Runs `vivpeak example` once for the tests that read its reports, in the test target's
/// scratch folder (kept after the run, for a look at the reports).
pub fn examples() -> &'static (PathBuf, crate::util::Output) {
    static ONCE: std::sync::OnceLock<(PathBuf, crate::util::Output)> = std::sync::OnceLock::new();
    ONCE.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("it-examples");
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let out = crate::util::run_in(&dir, &["example", "--out", "ex"]);
        (dir, out)
    })
}

pub fn example_dir() -> PathBuf {
    let (dir, out) = examples();
    assert_eq!(out.code, 0, "{}", out.stderr);
    dir.join("ex")
}

fn results(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap()
}

#[test]
fn example_writes_every_bundled_report_and_an_index() {
    let ex = example_dir();
    let out = &examples().1;
    // It ends with the index as a file:// URL, after each report's verdict and warnings.
    let last = out.stdout.lines().last().unwrap_or("");
    let index = std::fs::canonicalize(ex.join("index.html")).unwrap();
    assert_eq!(
        last,
        format!("open file://{}", index.display()),
        "{}",
        out.stdout
    );
    let index_html = std::fs::read_to_string(ex.join("index.html")).unwrap();
    for e in vivpeak_cli::examples::EXAMPLES.iter().filter(|e| e.runs) {
        assert!(index_html.contains(&format!("{}/report.html", e.name)));
        assert!(ex.join(format!("{}/report.html", e.name)).is_file());
        assert!(ex
            .join(format!("inputs/{}/{}", e.name, e.files[0].0))
            .is_file());
        // Each report's line names it and counts its warnings, as its results do.
        let n = results(&ex.join(e.name))["warnings"]
            .as_array()
            .unwrap()
            .len();
        let words = match n {
            0 => "no warnings".to_string(),
            1 => "1 warning: see the report".to_string(),
            n => format!("{n} warnings: see the report"),
        };
        let at = out
            .stdout
            .find(&format!("{:<16}", e.name))
            .unwrap_or_else(|| panic!("{} in {}", e.name, out.stdout));
        assert!(out.stdout[at..].contains(&words), "{}: {words}", e.name);
        check_page(&ex.join(e.name), &results(&ex.join(e.name)));
    }
    // The simulation example shows its record against harmonic balance.
    check_figure(
        &ex.join("simulate"),
        "simulation-record",
        "t [s]",
        "A = y/D",
        &[
            "displacement y/D",
            "instantaneous amplitude A(t)",
            "steady amplitude, Eq. 11",
        ],
    );
    let sim: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(ex.join("simulate/simulation.json")).unwrap(),
    )
    .unwrap();
    let rel = sim["simulation"]["relative_difference"].as_f64().unwrap();
    assert!(rel.abs() < 0.005, "record against Eq. 11: {rel}");
    // The bridge examples: mode shapes, peaks and λ against ξ0 for each mode and model, the
    // equivalent aerodynamic damping, and the designer's table.
    for bridge in ["cable-stayed", "suspension"] {
        let dir = ex.join(bridge);
        let results = results(&dir);
        let rows = results["modes"].as_array().unwrap();
        let mut modes: Vec<&str> = rows.iter().map(|r| r["name"].as_str().unwrap()).collect();
        modes.dedup();
        let shapes = check_figure(&dir, "mode-shapes", "x [m]", "φ", &[]);
        assert_eq!(shapes.len(), modes.len(), "{shapes:?}");
        let key = [
            "envelope model",
            "envelope beyond its data (extrapolated)",
            "DF model",
            "van der Pol",
        ];
        let mut peak_entries = key.to_vec();
        peak_entries.extend([
            "allowable amplitude",
            "amplitudes within the envelope's data",
        ]);
        let peak = check_figure(&dir, "modes-peak", "ξ₀ [%]", "[m]", &peak_entries);
        // One entry per mode (its colour), then the key to the styles.
        assert_eq!(peak.len(), modes.len() + peak_entries.len(), "{peak:?}");
        check_figure(&dir, "modes-lambda", "ξ₀ [%]", "λ", &key);
        check_figure(
            &dir,
            "aero-damping",
            "A = y/D",
            "ξₐₑᵣₒ [%]",
            &["envelope model, H₁*max", "van der Pol model"],
        );
        let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
        assert!(html.contains("the designer's numbers"));
        assert!(html.contains("ξ<sub>0</sub> required [%]"));
        // The designer's table as CSV: a row per mode and damping ratio.
        let csv = std::fs::read_to_string(dir.join("modes.csv")).unwrap();
        assert_eq!(csv.lines().count(), rows.len() + 1);
        // Its last two columns say why a peak cell is empty, as the JSON's tails do.
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        assert_eq!(header[header.len() - 2..], ["tail", "df_tail"]);
        for (line, row) in csv.lines().skip(1).zip(rows) {
            let cells: Vec<&str> = line.split(',').collect();
            assert_eq!(
                cells[cells.len() - 2],
                row["tail"].as_str().unwrap(),
                "{line}"
            );
            assert_eq!(
                cells[cells.len() - 1],
                row["df_tail"].as_str().unwrap_or(""),
                "{line}"
            );
        }
        // The Files section links only what was written: no sweep, no comparison here.
        assert!(!html.contains("href=\"sectional.csv\""));
        assert!(!html.contains("href=\"comparison.csv\""));
        assert!(html.contains("href=\"modes.csv\""));
    }
    // The identification example: every record with its envelope, and H1* with its bands.
    let idir = ex.join("identification");
    let results_i = results(&idir);
    // The sweep's table carries the peaks' bands as the JSON does (they were left out).
    let csv = std::fs::read_to_string(idir.join("sectional.csv")).unwrap();
    let rows_i = results_i["sectional"].as_array().unwrap();
    assert_eq!(csv.lines().count(), rows_i.len() + 1);
    let mut banded = 0;
    for (line, row) in csv.lines().skip(1).zip(rows_i) {
        let cells: Vec<&str> = line.split(',').collect();
        for (cell, key) in cells[9..].iter().zip(["amax_low", "amax_high"]) {
            match row[key].as_f64() {
                Some(v) => {
                    assert_eq!(cell.parse::<f64>().unwrap(), v, "{key}: {line}");
                    banded += 1;
                }
                None => assert_eq!(*cell, "", "{key}: {line}"),
            }
        }
    }
    assert!(banded > 0);
    let records = results_i["records"].as_array().unwrap();
    for i in 1..=records.len() {
        let legend = check_figure(&idir, &format!("record-{i}"), "t [s]", "y/D", &[]);
        assert_eq!(legend.len(), 3, "{legend:?}");
    }
    let mut urs: Vec<f64> = results_i["identified"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["ur"].as_f64().unwrap())
        .collect();
    urs.dedup();
    // A band and a line per Ur, then the envelope's band and the envelope.
    let ident = check_figure(&idir, "identified-h1", "A = y/D", "H₁*", &[]);
    assert_eq!(ident.len(), 2 * urs.len() + 2, "{ident:?}");
    // Its family has two reduced speeds: no lock-in figure (two points are no curve).
    assert!(!idir.join("figures/lock-in.svg").exists());
    // The synthetic family's own report has the lock-in curves, both branches.
    let lock = check_figure(
        &ex.join("synthetic-b4"),
        "lock-in",
        "Ur",
        "A = y/D",
        &["unstable branch (threshold), dashed"],
    );
    assert_eq!(lock.len(), 5 + 1, "five Sc and the key: {lock:?}");
    // No partial files left behind.
    let partial = walk(&ex)
        .into_iter()
        .filter(|p| p.to_string_lossy().contains("partial"))
        .count();
    assert_eq!(partial, 0);
}

#[test]
fn no_legend_covers_a_plotted_point_in_any_figure_of_any_example() {
    let ex = example_dir();
    let mut figures = 0;
    for f in walk(&ex) {
        if f.extension().is_some_and(|e| e == "svg") {
            let svg = std::fs::read_to_string(&f).unwrap();
            let checked = legend_covers_no_data(&svg, &f.display().to_string());
            assert!(checked > 0, "{}: no data found to check", f.display());
            figures += 1;
        }
    }
    assert!(figures >= 20, "{figures} figures");
}

#[test]
fn the_bridge_reports_say_what_the_terminal_says() {
    let dir = example_dir().join("cable-stayed");
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    let r = results(&dir);
    // The title is the case's, with the provenance line: version (and commit) and date.
    assert!(html.contains(
        "<h1>Cable-stayed bridge of Zhang, Xu &amp; Yu (Table 2): five vertical modes</h1>"
    ));
    assert!(html.contains(&format!("vivpeak {}", env!("CARGO_PKG_VERSION"))));
    assert!(html.contains(" UTC</p>"));
    // The synthetic family, from its source note; the allowable rule.
    assert!(html.contains("<span class=\"fail\">SYNTHETIC</span>"));
    assert!(html.contains("JTG/T 3360-01-2018"));
    // Each mode's f, m_eq and lock-in speeds, and its DF amplitudes in metres.
    for m in r["verdict"]["modes"].as_array().unwrap() {
        let f = m["frequency_hz"].as_f64().unwrap();
        assert!(html.contains(&vivpeak_cli::table::num(Some(f), 4)));
        let [lo, hi] = [0, 1].map(|i| m["u_lock_in"][i].as_f64().unwrap());
        assert!(html.contains(&format!(
            "{} – {}",
            vivpeak_cli::table::num(Some(lo), 4),
            vivpeak_cli::table::num(Some(hi), 4)
        )));
    }
    assert!(html.contains("y DF [m]"));
    // Why the DF curves start late: its peak would exceed the family's largest amplitude.
    assert!(
        html.contains("its curves start at ξ<sub>0</sub> = 0.3 to 0.4 %"),
        "DF range"
    );
    // The case echoed as it was read.
    let case = std::fs::read_to_string(dir.join("../inputs/cable-stayed/case.toml")).unwrap();
    let first = case.lines().find(|l| l.starts_with("spans")).unwrap();
    assert!(html.contains(first));
    // The meaningless extrapolation is not a finding.
    assert!(!html.contains("no VIV above Sc"));
    // The verdict's classes are styled and applied.
    assert!(html.contains("td class=\"fail\""));
    assert!(html.contains(".fail {") && html.contains(".pass {"));
}

#[test]
fn a_bad_case_writes_no_report() {
    let d = Dir::valid();
    d.write(
        "case.toml",
        "[section]\nwidth = 0.3\ndepth = 0\n[aero]\npeaks = \"peaks.csv\"\n",
    );
    let out = d.run(&["report", "case.toml", "--out", "rep"]);
    assert_eq!(out.code, 2);
    assert!(out.stderr.contains("[section] depth"), "{}", out.stderr);
    assert!(!d.path("rep/report.html").exists());
}

#[test]
fn report_and_example_write_to_folders_of_their_own_that_git_ignores() {
    let d = Dir::valid();
    assert_eq!(d.run(&["report", "case.toml"]).code, 0);
    assert!(d.path("vivpeak-report/report.html").is_file());
    assert!(!d.path("vivpeak-examples").exists());
    let ignore = std::fs::read_to_string(crate::util::root().join(".gitignore")).unwrap();
    for folder in ["vivpeak-report/", "vivpeak-examples/"] {
        assert!(
            ignore.lines().any(|l| l.trim() == folder),
            "{folder} in .gitignore"
        );
    }
}

fn walk(p: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(p) {
        for e in rd.flatten() {
            let q = e.path();
            if q.is_dir() {
                out.extend(walk(&q));
            } else {
                out.push(q);
            }
        }
    }
    out
}

fn chromium() -> Option<PathBuf> {
    [
        "/usr/bin/chromium",
        "/usr/bin/chromium-browser",
        "/usr/bin/google-chrome",
    ]
    .iter()
    .map(PathBuf::from)
    .find(|p| p.is_file())
}

/// A screenshot of `url` in a window of `size` by headless Chromium into `shot`; its
/// console messages.
fn screenshot(chrome: &Path, profile: &Path, url: &str, size: &str, shot: &Path) -> Vec<String> {
    let out = std::process::Command::new(chrome)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--window-size={size}"))
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--screenshot={}", shot.display()))
        .arg(url)
        .output()
        .expect("run chromium");
    String::from_utf8_lossy(&out.stderr)
        .lines()
        .filter(|l| l.contains("CONSOLE") || l.contains("Uncaught"))
        .map(str::to_string)
        .collect()
}

#[test]
fn the_report_renders_in_headless_chromium_without_console_errors() {
    let Some(chrome) = chromium() else {
        eprintln!("Chromium is not installed: skipping the rendering test (.ci/run installs it)");
        return;
    };
    let d = case_with_family();
    assert_eq!(d.run(&["report", "case.toml", "--out", "rep"]).code, 0);
    let ex = example_dir();
    let keep = Path::new(env!("CARGO_TARGET_TMPDIR"));
    // The sectional report whole, the cable-stayed report's first screen and its modes-peak.
    let shots = [
        (
            d.path("rep/report.html"),
            "1100,2400",
            "report-screenshot.png",
        ),
        (
            ex.join("cable-stayed/report.html"),
            "1280,800",
            "cable-stayed-first-screen.png",
        ),
        (
            ex.join("cable-stayed/figures/modes-peak.svg"),
            "880,540",
            "cable-stayed-modes-peak.png",
        ),
    ];
    for (page, size, name) in shots {
        let shot = d.path(name);
        let console = screenshot(
            &chrome,
            &d.path("chrome-profile"),
            &format!("file://{}", page.display()),
            size,
            &shot,
        );
        assert!(console.is_empty(), "{name}: console messages: {console:?}");
        let png = std::fs::read(&shot).expect("screenshot written");
        assert!(
            png.len() > 10_000 && &png[1..4] == b"PNG",
            "{name}: screenshot of {} bytes",
            png.len()
        );
        // Kept for people to look at.
        let _ = std::fs::copy(&shot, keep.join(name));
    }
}
