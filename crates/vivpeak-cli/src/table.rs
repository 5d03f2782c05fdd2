//! Aligned plain-text tables for the terminal.

use std::fmt::Write;

/// A table of strings with a header, printed with right-aligned columns.
#[derive(Debug, Default, Clone)]
pub struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these column headings.
    pub fn new<S: Into<String>>(header: impl IntoIterator<Item = S>) -> Self {
        Self {
            header: header.into_iter().map(Into::into).collect(),
            rows: Vec::new(),
        }
    }

    /// Adds a row (as many cells as headings).
    pub fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells);
    }

    /// Renders the table, indented by two spaces, with a rule under the header.
    pub fn render(&self, out: &mut String) {
        let n = self.header.len();
        let mut w: Vec<usize> = self.header.iter().map(|h| h.chars().count()).collect();
        for r in &self.rows {
            for (i, c) in r.iter().enumerate().take(n) {
                w[i] = w[i].max(c.chars().count());
            }
        }
        let line = |cells: &[String], out: &mut String| {
            out.push(' ');
            for (i, c) in cells.iter().enumerate().take(n) {
                let pad = w[i] - c.chars().count();
                let _ = write!(out, " {}{}", " ".repeat(pad), c);
            }
            out.push('\n');
        };
        line(&self.header, out);
        let rule: Vec<String> = w.iter().map(|&k| "-".repeat(k)).collect();
        line(&rule, out);
        for r in &self.rows {
            line(r, out);
        }
    }
}

/// A number with `digits` significant digits, or "—" for none.
pub fn num(v: Option<f64>, digits: usize) -> String {
    match v {
        None => "—".into(),
        Some(0.0) => "0".into(),
        Some(x) if !x.is_finite() => format!("{x}"),
        Some(x) => {
            let mag = x.abs().log10().floor() as i32;
            if !(-4..6).contains(&mag) {
                format!("{:.*e}", digits.saturating_sub(1), x)
            } else {
                let decimals = (digits as i32 - 1 - mag).max(0) as usize;
                format!("{x:.decimals$}")
            }
        }
    }
}

/// A relative error as a signed percentage.
pub fn pct(v: Option<f64>) -> String {
    v.map_or("—".into(), |e| format!("{:+.1} %", 100.0 * e))
}
