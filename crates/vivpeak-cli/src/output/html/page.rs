//! The self-contained HTML page: inline CSS, inline SVG figures, tables; no script, no
//! network, so it opens from disk and prints as it looks. The page is also well-formed XML
//! (every element closed, no named entity but XML's five), so that a checker's tools — and
//! the tests — can parse it as it is.

use super::figure::Figure;
use std::fmt::Write;

/// Escapes text for HTML.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Escaped text with the paper's subscripts and superscripts set as such: H1* as
/// H<sub>1</sub><sup>*</sup>, ξ0 as ξ<sub>0</sub>, ξ_aero, m_eq, P_i, c_i, λ_vdP, f0, ω0.
pub fn markup(s: &str) -> String {
    let mut out = esc(s);
    for (from, to) in [
        ("H1*max", "H<sub>1</sub><sup>*</sup><sub>max</sub>"),
        ("H1*", "H<sub>1</sub><sup>*</sup>"),
        ("ξ_aero", "ξ<sub>aero</sub>"),
        ("ξ_tot", "ξ<sub>tot</sub>"),
        ("ξ0", "ξ<sub>0</sub>"),
        ("m_eq", "m<sub>eq</sub>"),
        ("P_i", "P<sub>i</sub>"),
        ("c_i", "c<sub>i</sub>"),
        ("λ_vdP", "λ<sub>vdP</sub>"),
        ("ω0", "ω<sub>0</sub>"),
        ("f0", "f<sub>0</sub>"),
    ] {
        out = out.replace(from, to);
    }
    out
}

/// A section of the page: a heading and its body (HTML).
pub struct Section {
    /// Heading text.
    pub title: String,
    /// Body HTML.
    pub body: String,
}

/// One cell of a [`rich_table`]: HTML, with a class.
#[derive(Debug, Clone, Default)]
pub struct Cell {
    /// The cell's HTML.
    pub html: String,
    /// Its class ("pass", "fail", …), if any.
    pub class: Option<&'static str>,
}

impl Cell {
    /// A cell of plain text (escaped).
    pub fn text(s: &str) -> Cell {
        Cell {
            html: esc(s),
            class: None,
        }
    }

    /// The same cell with class `c`.
    pub fn with_class(mut self, c: &'static str) -> Cell {
        self.class = Some(c);
        self
    }
}

/// A row of a [`rich_table`], with a class ("extrapolated").
#[derive(Debug, Clone, Default)]
pub struct Row {
    /// Its cells.
    pub cells: Vec<Cell>,
    /// Its class, if any.
    pub class: Option<&'static str>,
}

/// An HTML table of headings (marked up: [`markup`]) and rows.
pub fn rich_table(header: &[&str], rows: &[Row]) -> String {
    let mut t = String::from("<table><thead><tr>");
    for h in header {
        let _ = write!(t, "<th>{}</th>", markup(h));
    }
    t.push_str("</tr></thead><tbody>");
    for r in rows {
        match r.class {
            Some(c) => {
                let _ = write!(t, "<tr class=\"{c}\">");
            }
            None => t.push_str("<tr>"),
        }
        for c in &r.cells {
            match c.class {
                Some(k) => {
                    let _ = write!(t, "<td class=\"{k}\">{}</td>", c.html);
                }
                None => {
                    let _ = write!(t, "<td>{}</td>", c.html);
                }
            }
        }
        t.push_str("</tr>");
    }
    t.push_str("</tbody></table>");
    t
}

/// An HTML table from a header and rows of already-formatted cells (plain text).
pub fn table(header: &[&str], rows: &[Vec<String>]) -> String {
    let rows: Vec<Row> = rows
        .iter()
        .map(|r| Row {
            cells: r.iter().map(|c| Cell::text(c)).collect(),
            class: None,
        })
        .collect();
    rich_table(header, &rows)
}

/// A figure block: the inline SVG, caption and links to its files.
pub fn figure(fig: &Figure, svg: &str) -> String {
    // Drop the XML prolog: inline SVG lives inside HTML.
    let body = svg
        .trim_start()
        .strip_prefix("<?xml")
        .map_or(svg, |rest| rest.split_once("?>").map_or(svg, |(_, b)| b));
    format!(
        "<figure id=\"{id}\" class=\"plot\">{body}<figcaption>{cap} <a href=\"figures/{id}.svg\">SVG</a> · <a href=\"figures/{id}.png\">PNG</a></figcaption></figure>",
        id = esc(&fig.id),
        cap = markup(&fig.caption),
    )
}

/// The page's style sheet.
const STYLE: &str = r#"
body { font-family: "DejaVu Sans", Verdana, sans-serif; margin: 2em auto; max-width: 1000px; color: #222; line-height: 1.45; padding: 0 1em; }
h1 { font-size: 1.6em; margin-bottom: .2em; } h2 { font-size: 1.25em; border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
h3 { font-size: 1.05em; margin: 1.2em 0 .3em; }
p.meta { color: #555; font-size: .9em; margin-top: 0; }
table { border-collapse: collapse; margin: .8em 0; font-size: .9em; }
th, td { border: 1px solid #ccc; padding: .25em .6em; text-align: right; } th { background: #f2f2f2; } td { white-space: nowrap; }
td.name, th.name { text-align: left; }
tr.extrapolated td { background: #fff3cd; font-style: italic; }
tr.extrapolated td:first-child { border-left: 4px solid #e0a000; }
p.footnote, li.footnote { font-size: .85em; color: #444; }
figure.plot { margin: 1.5em 0; } figure.plot svg { max-width: 100%; height: auto; }
figcaption { font-size: .9em; color: #444; }
.warn { background: #fff6e0; border-left: 4px solid #e0a000; padding: .4em .8em; margin: .3em 0; }
ul.warnings { list-style: none; padding-left: 0; } ul.warnings li { background: #fff6e0; border-left: 4px solid #e0a000; padding: .3em .8em; margin: .3em 0; }
.fail { color: #b00000; font-weight: bold; } .pass { color: #006000; font-weight: bold; } .unknown { color: #7a5a00; font-weight: bold; }
td.fail { background: #fdecea; } td.pass { background: #e9f6ec; }
#verdict { padding: .6em 1.2em .8em; margin: 1em 0 1.5em; border-radius: 4px; border: 1px solid #ccc; }
#verdict.verdict-fail { background: #fdecea; border-left: 8px solid #b00000; }
#verdict.verdict-pass { background: #e9f6ec; border-left: 8px solid #006000; }
#verdict.verdict-unknown { background: #f4f4f4; border-left: 8px solid #888; }
#verdict table { background: #fff; } #verdict td:first-child, #verdict th:first-child { text-align: left; }
#verdict h2 { margin-top: .3em; border: none; } #verdict ul { padding-left: 1.2em; } #verdict li { margin: .2em 0; }
#verdict li.lead { font-size: 1.1em; font-weight: bold; list-style: none; margin-left: -1.2em; }
nav a { margin-right: 1em; } code { background: #f4f4f4; padding: 0 .2em; }
pre.echo { background: #f7f7f7; border: 1px solid #ddd; padding: .6em; overflow-x: auto; font-size: .85em; }
"#;

/// The whole page: its title, what comes before the navigation (`head`: provenance,
/// verdict), and its sections.
pub fn page(title: &str, head: &str, sections: &[Section]) -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\" xmlns=\"http://www.w3.org/1999/xhtml\"><head><meta charset=\"utf-8\" /><title>{t}</title>\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\" />\n<style>{STYLE}</style></head><body>\n<h1>{h}</h1>\n{head}\n<nav>",
        t = esc(title),
        h = markup(title),
    );
    for (i, s) in sections.iter().enumerate() {
        let _ = write!(out, "<a href=\"#s{i}\">{}</a>", markup(&s.title));
    }
    out.push_str("</nav>\n");
    for (i, s) in sections.iter().enumerate() {
        let _ = write!(
            out,
            "<h2 id=\"s{i}\">{}</h2>\n{}\n",
            markup(&s.title),
            s.body
        );
    }
    let _ = writeln!(
        out,
        "<p><small>Made by {} — Zhang, Xu &amp; Yu's simplified model for the peak vertical VIV amplitude of bridge decks.</small></p></body></html>",
        esc(&crate::output::provenance::version())
    );
    out
}
