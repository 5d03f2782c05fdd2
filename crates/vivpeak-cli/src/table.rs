//! Aligned plain-text tables for the terminal.

use std::fmt::Write;

/// The width of the terminal the text output is laid out for: every table and paragraph
/// fits in it (a wider table is split into parts, its key columns repeated).
pub const WIDTH: usize = 100;

/// A table of strings with a header, printed with right-aligned columns.
///
/// The cells are kept back to back in one buffer (a bridge's tables have thousands of
/// numbers; a `String` each was a third of the time of printing them).
#[derive(Debug, Default, Clone)]
pub struct Table {
    header: Vec<String>,
    /// Leading columns repeated in every part when the table is split to fit a width.
    keep: usize,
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
            keep: 1,
            ..Self::default()
        }
    }

    /// The same table with its first `n` columns repeated in every part when it is split
    /// (default 1: the first column names the row).
    pub fn keep(mut self, n: usize) -> Self {
        self.keep = n;
        self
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

    /// Renders the table, indented by two spaces, with a rule under the header, in parts
    /// of at most [`WIDTH`] columns (see [`Self::render_width`]).
    pub fn render(&self, out: &mut String) {
        self.render_width(out, Some(WIDTH));
    }

    /// Renders the table within `width` columns: when its lines are wider, its columns are
    /// split into parts printed one under the other, each beginning with the key columns
    /// (see [`Self::keep`]). `None`: one part however wide.
    pub fn render_width(&self, out: &mut String, width: Option<usize>) {
        let n = self.header.len();
        let mut w: Vec<usize> = self.header.iter().map(|h| h.chars().count()).collect();
        for r in self.body() {
            for (i, (_, cw)) in r.enumerate().take(n) {
                w[i] = w[i].max(cw);
            }
        }
        let line_width = |cols: &[usize]| 1 + cols.iter().map(|&i| w[i] + 1).sum::<usize>();
        let all: Vec<usize> = (0..n).collect();
        let key: Vec<usize> = (0..self.keep.min(n)).collect();
        // The columns in parts of lines at most `limit` wide, greedily.
        let split = |limit: usize| {
            let mut parts = Vec::new();
            let mut cur = key.clone();
            for i in key.len()..n {
                cur.push(i);
                if line_width(&cur) > limit && cur.len() > key.len() + 1 {
                    cur.pop();
                    parts.push(std::mem::replace(&mut cur, key.clone()));
                    cur.push(i);
                }
            }
            parts.push(cur);
            parts
        };
        let parts: Vec<Vec<usize>> = match width {
            Some(width) if line_width(&all) > width && n > self.keep => {
                // As few parts as the width allows, as even as they can be: the narrowest
                // limit that needs no more parts than the width does.
                let k = split(width).len();
                let (mut lo, mut hi) = (line_width(&key), width);
                while lo < hi {
                    let mid = (lo + hi) / 2;
                    if split(mid).len() <= k {
                        hi = mid;
                    } else {
                        lo = mid + 1;
                    }
                }
                split(hi)
            }
            _ => vec![all],
        };
        if parts.len() == 1 {
            self.render_columns(out, &w);
            return;
        }
        // A table of the part's columns, rendered whole.
        for (k, cols) in parts.iter().enumerate() {
            if k > 0 {
                out.push('\n');
            }
            let mut part = Table::new(cols.iter().map(|&i| self.header[i].clone()));
            for row in self.body() {
                let cells: Vec<&str> = row.map(|(c, _)| c).collect();
                for &i in cols {
                    part.cell(cells.get(i).copied().unwrap_or(""));
                }
                part.end_row();
            }
            let pw: Vec<usize> = cols.iter().map(|&i| w[i]).collect();
            part.render_columns(out, &pw);
        }
    }

    /// Renders the table with column widths `w`.
    fn render_columns(&self, out: &mut String, w: &[usize]) {
        let n = self.header.len();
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

/// `text` wrapped into lines of at most `width` characters (broken at spaces; a word longer
/// than a line stands alone), the first line begun by `first`, the others by `rest`; each
/// line ends with a newline.
pub fn wrap(out: &mut String, text: &str, width: usize, first: &str, rest: &str) {
    let mut line = String::from(first);
    let mut len = first.chars().count();
    let mut empty = true;
    for word in text.split(' ').filter(|w| !w.is_empty()) {
        let wl = word.chars().count();
        if !empty && len + 1 + wl > width {
            out.push_str(&line);
            out.push('\n');
            line = String::from(rest);
            len = rest.chars().count();
            empty = true;
        }
        if !empty {
            line.push(' ');
            len += 1;
        }
        line.push_str(word);
        len += wl;
        empty = false;
    }
    out.push_str(&line);
    out.push('\n');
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
            return format!("{:+.2e} %", 100.0 * e);
        }
        let s = format!("{:+.1} %", 100.0 * e);
        // No signed zero: "+0.0 %" and "-0.0 %" are both "0.0 %".
        if s == "+0.0 %" || s == "-0.0 %" {
            "0.0 %".into()
        } else {
            s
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
    fn a_wide_table_is_split_into_parts_that_fit_with_the_key_column_repeated() {
        let mut t = Table::new(["key", "aaaaaaaaaa", "bbbbbbbbbb", "cccccccccc"]);
        t.row(vec!["1".into(), "x".into(), "y".into(), "z".into()]);
        let mut out = String::new();
        t.render_width(&mut out, Some(30));
        let want = "  key aaaaaaaaaa bbbbbbbbbb\n  --- ---------- ----------\n    1          x          y\n\n  key cccccccccc\n  --- ----------\n    1          z\n";
        assert_eq!(out, want);
        assert!(out.lines().all(|l| l.chars().count() <= 30));
        // The parts are as even as the width allows: 1 + 3 columns of 11 in 40 columns
        // are split 2 + 2, not 3 + 1.
        let mut t4 = Table::new([
            "key",
            "aaaaaaaaaa",
            "bbbbbbbbbb",
            "cccccccccc",
            "dddddddddd",
        ]);
        t4.row(vec![
            "1".into(),
            "x".into(),
            "y".into(),
            "z".into(),
            "w".into(),
        ]);
        let mut even = String::new();
        t4.render_width(&mut even, Some(40));
        assert_eq!(
            even.lines().next(),
            Some("  key aaaaaaaaaa bbbbbbbbbb"),
            "{even}"
        );
        // Unbounded: one part.
        let mut wide = String::new();
        t.render_width(&mut wide, None);
        assert_eq!(wide.lines().count(), 3);
    }

    #[test]
    fn text_wraps_at_spaces_within_the_width() {
        let mut out = String::new();
        wrap(&mut out, "one two three four five", 12, "- ", "  ");
        assert_eq!(out, "- one two\n  three four\n  five\n");
        let mut long = String::new();
        wrap(&mut long, "averyveryverylongword x", 8, "", "");
        assert_eq!(long, "averyveryverylongword\nx\n");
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
        assert_eq!(pct(Some(-0.00001)), "0.0 %");
        assert_eq!(pct(Some(0.03)), "+3.0 %");
    }
}
