//! The self-contained HTML page: inline CSS, inline SVG figures, tables; no script, no
//! network, so it opens from disk and prints as it looks.

use super::figure::Figure;
use std::fmt::Write;

/// Escapes text for HTML.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A section of the page: a heading and its body (HTML).
pub struct Section {
    /// Heading text.
    pub title: String,
    /// Body HTML.
    pub body: String,
}

/// An HTML table from a header and rows of already-formatted cells.
pub fn table(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut t = String::from("<table><thead><tr>");
    for h in header {
        let _ = write!(t, "<th>{}</th>", esc(h));
    }
    t.push_str("</tr></thead><tbody>");
    for r in rows {
        t.push_str("<tr>");
        for c in r {
            let _ = write!(t, "<td>{}</td>", esc(c));
        }
        t.push_str("</tr>");
    }
    t.push_str("</tbody></table>");
    t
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
        cap = esc(&fig.caption),
    )
}

/// The whole page.
pub fn page(title: &str, intro: &str, sections: &[Section]) -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{t}</title>
<meta name="viewport" content="width=device-width, initial-scale=1">
<style>
body {{ font-family: "DejaVu Sans", Verdana, sans-serif; margin: 2em auto; max-width: 980px; color: #222; line-height: 1.45; }}
h1 {{ font-size: 1.6em; margin-bottom: .2em; }} h2 {{ font-size: 1.25em; border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }}
table {{ border-collapse: collapse; margin: .8em 0; font-size: .9em; }}
th, td {{ border: 1px solid #ccc; padding: .25em .6em; text-align: right; }} th {{ background: #f2f2f2; }}
figure.plot {{ margin: 1.5em 0; }} figure.plot svg {{ max-width: 100%; height: auto; }}
figcaption {{ font-size: .9em; color: #444; }} .warn {{ background: #fff6e0; border-left: 4px solid #e0a000; padding: .4em .8em; margin: .3em 0; }}
.fail {{ color: #b00000; font-weight: bold; }} .pass {{ color: #006000; }}
nav a {{ margin-right: 1em; }} code {{ background: #f4f4f4; padding: 0 .2em; }}
</style></head><body>
<h1>{t}</h1>
{intro}
<nav>"#,
        t = esc(title),
    );
    for (i, s) in sections.iter().enumerate() {
        let _ = write!(out, "<a href=\"#s{i}\">{}</a>", esc(&s.title));
    }
    out.push_str("</nav>\n");
    for (i, s) in sections.iter().enumerate() {
        let _ = write!(out, "<h2 id=\"s{i}\">{}</h2>\n{}\n", esc(&s.title), s.body);
    }
    out.push_str("<p><small>Made by vivpeak ");
    out.push_str(env!("CARGO_PKG_VERSION"));
    out.push_str(" — Zhang, Xu &amp; Yu's simplified model for the peak vertical VIV amplitude of bridge decks.</small></p></body></html>\n");
    out
}
