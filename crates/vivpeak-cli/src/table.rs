//! Aligned plain-text tables for the terminal.

use std::fmt::Write;

/// A table of strings with a header, printed with right-aligned columns.
///
/// The cells are kept back to back in one buffer (a bridge's tables have thousands of
/// numbers; a `String` each was a third of the time of printing them).
#[derive(Debug, Default, Clone)]
pub struct Table {
    header: Vec<String>,
    /// Every body cell's text, back to back.
    text: String,
    /// (end offset in `text`, width in characters) of each body cell, row after row.
    cells: Vec<(usize, usize)>,
    /// The number of cells in `cells` at the end of each row.
    rows: Vec<usize>,
}

impl Table {
    /// A table with these column headings.
    pub fn new<S: Into<String>>(header: impl IntoIterator<Item = S>) -> Self {
        Self {
            header: header.into_iter().map(Into::into).collect(),
            ..Self::default()
        }
    }

    /// Adds a row (as many cells as headings).
    pub fn row(&mut self, cells: Vec<String>) {
        for c in &cells {
            self.cell(c);
        }
        self.end_row();
    }

    /// Adds a cell to the row being built (see [`Self::end_row`]).
    pub fn cell(&mut self, c: &str) {
        self.text.push_str(c);
        self.close_cell(c.len());
    }

    /// Adds [`num`]`(v, digits)` as a cell, formatted straight into the table.
    pub fn num(&mut self, v: Option<f64>, digits: usize) {
        let start = self.text.len();
        push_num(&mut self.text, v, digits);
        self.close_cell(self.text.len() - start);
    }

    fn close_cell(&mut self, bytes: usize) {
        let end = self.text.len();
        let c = &self.text[end - bytes..];
        let width = if c.is_ascii() {
            bytes
        } else {
            c.chars().count()
        };
        self.cells.push((end, width));
    }

    /// Ends the row whose cells were added by [`Self::cell`] and [`Self::num`].
    pub fn end_row(&mut self) {
        self.rows.push(self.cells.len());
    }

    /// The body rows as (cell text, width) lists.
    fn body(&self) -> impl Iterator<Item = impl Iterator<Item = (&str, usize)>> {
        let mut first = 0;
        self.rows.iter().map(move |&end| {
            let row = &self.cells[first..end];
            let mut start = if first == 0 {
                0
            } else {
                self.cells[first - 1].0
            };
            first = end;
            row.iter().map(move |&(e, w)| {
                let c = &self.text[start..e];
                start = e;
                (c, w)
            })
        })
    }

    /// Renders the table, indented by two spaces, with a rule under the header.
    pub fn render(&self, out: &mut String) {
        let n = self.header.len();
        let mut w: Vec<usize> = self.header.iter().map(|h| h.chars().count()).collect();
        for r in self.body() {
            for (i, (_, cw)) in r.enumerate().take(n) {
                w[i] = w[i].max(cw);
            }
        }
        out.reserve(self.text.len() + self.cells.len() * 4 + 256);
        let line = |cells: &mut dyn Iterator<Item = (&str, usize)>, out: &mut String| {
            out.push(' ');
            for (i, (c, cw)) in cells.enumerate().take(n) {
                out.extend(std::iter::repeat_n(' ', w[i] - cw + 1));
                out.push_str(c);
            }
            out.push('\n');
        };
        line(
            &mut self.header.iter().map(|h| (h.as_str(), h.chars().count())),
            out,
        );
        let rule: Vec<String> = w.iter().map(|&k| "-".repeat(k)).collect();
        line(&mut rule.iter().map(|r| (r.as_str(), r.len())), out);
        for mut r in self.body() {
            line(&mut r, out);
        }
    }
}

/// A number with `digits` significant digits, or "—" for none.
pub fn num(v: Option<f64>, digits: usize) -> String {
    let mut out = String::new();
    push_num(&mut out, v, digits);
    out
}

/// [`num`], appended to `out`.
pub fn push_num(out: &mut String, v: Option<f64>, digits: usize) {
    match v {
        None => out.push('—'),
        Some(0.0) => out.push('0'),
        Some(x) if !x.is_finite() => {
            let _ = write!(out, "{x}");
        }
        Some(x) => {
            let mag = x.abs().log10().floor() as i32;
            if !(-4..6).contains(&mag) {
                let _ = write!(out, "{:.*e}", digits.saturating_sub(1), x);
            } else {
                let decimals = (digits as i32 - 1 - mag).max(0) as usize;
                let _ = write!(out, "{x:.decimals$}");
            }
        }
    }
}

/// A relative error as a signed percentage.
pub fn pct(v: Option<f64>) -> String {
    v.map_or("—".into(), |e| {
        // A wild value (an unsettled record of a nonsense case) in powers of ten, not 300
        // digits.
        if (100.0 * e).abs() >= 1e5 {
            format!("{:+.2e} %", 100.0 * e)
        } else {
            format!("{:+.1} %", 100.0 * e)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_render_as_the_strings_they_were_given() {
        let mut t = Table::new(["a", "bé", "c"]);
        t.row(vec!["1".into(), "—".into(), "xyz".into()]);
        t.num(Some(12.345678), 4);
        t.cell("é");
        t.num(None, 4);
        t.end_row();
        t.row(vec!["only".into()]);
        let mut out = String::new();
        t.render(&mut out);
        let want = "      a bé   c\n  ----- -- ---\n      1  — xyz\n  12.35  é   —\n   only\n";
        assert_eq!(out, want);
    }

    #[test]
    fn numbers_have_their_significant_digits() {
        // Ties round half to even on the exact binary value, as std formats them.
        assert_eq!(num(Some(0.125), 2), "0.12");
        assert_eq!(num(Some(2.5), 1), "2");
        assert_eq!(num(Some(1.5e7), 3), "1.50e7");
        assert_eq!(num(Some(-3.2e-5), 2), "-3.2e-5");
        assert_eq!(num(Some(-0.00012345), 4), format!("{:.7}", -0.00012345));
        assert_eq!(num(Some(1234.5678), 4), "1235");
        assert_eq!(num(Some(0.0), 4), "0");
        assert_eq!(num(None, 4), "—");
    }
}
