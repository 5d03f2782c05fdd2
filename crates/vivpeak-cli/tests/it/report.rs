//! Tests of `vivpeak report` and `vivpeak example`: the files are there, the HTML holds every
//! expected figure, each SVG has labelled axes with units and the right number of series, and
//! (when Chromium is installed) the page renders without console errors.

use crate::util::Dir;
use std::path::Path;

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

fn check_figure(dir: &Path, id: &str, x_unit: &str, y_unit: &str, series: &[&str]) {
    let texts = check_figure_count(dir, id, x_unit, y_unit, series.len());
    for s in series {
        assert_eq!(
            texts.iter().filter(|t| t == s).count(),
            1,
            "{id}: legend entry {s:?} in {texts:?}"
        );
    }
}

/// Checks the axes (label with a unit in brackets) and the number of legend entries of a
/// figure; returns its texts.
fn check_figure_count(
    dir: &Path,
    id: &str,
    x_unit: &str,
    y_unit: &str,
    n_series: usize,
) -> Vec<String> {
    let svg = std::fs::read_to_string(dir.join("figures").join(format!("{id}.svg"))).unwrap();
    let (x, y) = axis_labels(&svg);
    assert!(x.contains(x_unit), "{id}: x label {x:?}");
    assert!(y.contains(y_unit), "{id}: y label {y:?}");
    let texts = svg_texts(&svg);
    // No other legend entries: every text is a label, a tick number, the title or a series.
    let legend_like: Vec<&String> = texts
        .iter()
        .filter(|t| !t.is_empty() && t.parse::<f64>().is_err() && !t.contains('['))
        .collect();
    assert_eq!(
        legend_like.len(),
        n_series + 1,
        "{id}: title + series, got {legend_like:?}"
    );
    let png = std::fs::read(dir.join("figures").join(format!("{id}.png"))).unwrap();
    assert_eq!(&png[1..4], b"PNG", "{id}.png is a PNG");
    texts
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
    check_figure(
        &rep,
        "h1-envelope",
        "A = y/D",
        "H1*",
        &[
            "H1*(A, K), 2 curves, Ur 8–9",
            "upper boundary of the data",
            "H1*max, Eq. 12",
            "van der Pol, h0(1 − εA²/4)",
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
        ],
    );
    check_figure(
        &rep,
        "lock-in",
        "Ur",
        "A = y/D",
        &["Sc = 2.000", "Sc = 10.000", "Sc = 30.000"],
    );

    // The HTML holds each figure inline, parseable as SVG, and links its files.
    let html = std::fs::read_to_string(rep.join("report.html")).unwrap();
    for id in ["h1-envelope", "peak-vs-scruton", "lock-in"] {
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
    // The only URLs are the SVG namespace: nothing is fetched from the network.
    assert_eq!(
        html.matches("http").count(),
        html.matches("http://www.w3.org/2000/svg").count()
    );
    // The JSON equals `vivpeak run --json`.
    let run = d.run(&["run", "case.toml", "--json"]);
    let a: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let b: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(rep.join("results.json")).unwrap()).unwrap();
    assert_eq!(a["sectional"], b["sectional"]);
}

#[test]
fn example_writes_every_bundled_report_and_an_index() {
    let d = Dir::new();
    let out = d.run(&["example", "--out", "ex"]);
    assert_eq!(out.code, 0, "{}", out.stderr);
    assert!(out.stdout.contains("open ex/index.html"), "{}", out.stdout);
    let index = std::fs::read_to_string(d.path("ex/index.html")).unwrap();
    for ex in vivpeak_cli::examples::EXAMPLES.iter().filter(|e| e.runs) {
        assert!(index.contains(&format!("{}/report.html", ex.name)));
        assert!(d.path(&format!("ex/{}/report.html", ex.name)).is_file());
        assert!(d
            .path(&format!("ex/inputs/{}/{}", ex.name, ex.files[0].0))
            .is_file());
    }
    // The simulation example shows its record against harmonic balance.
    check_figure(
        &d.path("ex/simulate"),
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
        &std::fs::read_to_string(d.path("ex/simulate/simulation.json")).unwrap(),
    )
    .unwrap();
    let rel = sim["simulation"]["relative_difference"].as_f64().unwrap();
    assert!(rel.abs() < 0.005, "record against Eq. 11: {rel}");
    // The bridge examples: mode shapes, peaks and λ against ξ0 for each mode and model, the
    // equivalent aerodynamic damping, and the designer's table.
    for bridge in ["cable-stayed", "suspension"] {
        let dir = d.path(&format!("ex/{bridge}"));
        let results: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap())
                .unwrap();
        let rows = results["modes"].as_array().unwrap();
        let mut modes: Vec<&str> = rows.iter().map(|r| r["name"].as_str().unwrap()).collect();
        modes.dedup();
        check_figure_count(&dir, "mode-shapes", "x [m]", "φ", modes.len());
        let with = |key: &str| {
            modes
                .iter()
                .filter(|m| rows.iter().any(|r| r["name"] == **m && r[key].is_number()))
                .count()
        };
        let peak_series = with("amax") + with("amax_df") + with("amax_vdp");
        check_figure_count(&dir, "modes-peak", "ξ0 [%]", "[m]", peak_series);
        check_figure_count(
            &dir,
            "modes-lambda",
            "ξ0 [%]",
            "λ",
            with("lambda") + with("lambda_df") + with("lambda_vdp"),
        );
        check_figure_count(&dir, "aero-damping", "A = y/D", "ξ_aero [%]", 4);
        let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
        assert!(
            html.contains("the designer&#39;s numbers") || html.contains("the designer's numbers")
        );
        assert!(html.contains("ξ0 required [%]"));
    }
    // The identification example: every record with its envelope, and H1* with its bands.
    let idir = d.path("ex/identification");
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(idir.join("results.json")).unwrap()).unwrap();
    let records = results["records"].as_array().unwrap();
    for i in 1..=records.len() {
        check_figure_count(&idir, &format!("record-{i}"), "t [s]", "y/D", 3);
    }
    let mut urs: Vec<f64> = results["identified"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["ur"].as_f64().unwrap())
        .collect();
    urs.dedup();
    // A band and a line per Ur, then the envelope's band and the envelope.
    check_figure_count(&idir, "identified-h1", "A = y/D", "H1*", 2 * urs.len() + 2);
    // No partial files left behind.
    let partial = walk(&d.path("ex"))
        .into_iter()
        .filter(|p| p.to_string_lossy().contains("partial"))
        .count();
    assert_eq!(partial, 0);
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

fn walk(p: &Path) -> Vec<std::path::PathBuf> {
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

fn chromium() -> Option<std::path::PathBuf> {
    [
        "/usr/bin/chromium",
        "/usr/bin/chromium-browser",
        "/usr/bin/google-chrome",
    ]
    .iter()
    .map(std::path::PathBuf::from)
    .find(|p| p.is_file())
}

#[test]
fn the_report_renders_in_headless_chromium_without_console_errors() {
    let Some(chrome) = chromium() else {
        eprintln!("Chromium is not installed: skipping the rendering test (.ci/run installs it)");
        return;
    };
    let d = case_with_family();
    assert_eq!(d.run(&["report", "case.toml", "--out", "rep"]).code, 0);
    let html = d.path("rep/report.html");
    let shot = d.path("screenshot.png");
    let profile = d.path("chrome-profile");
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
            "--enable-logging=stderr",
            "--v=0",
            "--window-size=1100,2400",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--screenshot={}", shot.display()))
        .arg(format!("file://{}", html.display()))
        .output()
        .expect("run chromium");
    let log = String::from_utf8_lossy(&out.stderr);
    let console: Vec<&str> = log
        .lines()
        .filter(|l| l.contains("CONSOLE") || l.contains("Uncaught"))
        .collect();
    assert!(console.is_empty(), "console messages: {console:?}");
    let png = std::fs::read(&shot).expect("screenshot written");
    assert!(
        png.len() > 10_000 && &png[1..4] == b"PNG",
        "screenshot of {} bytes",
        png.len()
    );
    // Keep a copy for people to look at.
    let keep = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-screenshot.png");
    let _ = std::fs::copy(&shot, keep);
}
