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
                if !push_fixed(out, x, decimals) {
                    let _ = write!(out, "{x:.decimals$}");
                }
            }
        }
    }
}

/// Appends `format!("{x:.decimals$}")` for a number whose digits fit an f64's exact
/// integers, done by scaling and rounding (several times faster than the exact formatter,
/// which dominated the text tables of a bridge run); false, with nothing written, near a
/// rounding tie, where the scaled product's own rounding could decide the last digit (the
/// caller then uses the exact formatter).
fn push_fixed(out: &mut String, x: f64, decimals: usize) -> bool {
    // 10^d is exact in an f64 for d ≤ 22; the product is within half an ulp of |x|·10^d.
    const POW10: [f64; 16] = [
        1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
    ];
    let Some(&scale) = POW10.get(decimals) else {
        return false;
    };
    let m = x.abs() * scale;
    if m.is_nan() || m >= 1e15 {
        return false;
    }
    // The product's error is at most an ulp of m (≤ 1/8 below 1e15): far inside this margin,
    // which is relative to the ulp to stay sound for large m.
    let frac = m - m.floor();
    let margin = (m * 4.0 * f64::EPSILON).max(1e-9);
    if (frac - 0.5).abs() <= margin {
        return false;
    }
    let r = m.round() as u64;
    // The digits of r, least significant first, then written out with the point placed.
    let mut buf = [0u8; 24];
    let mut len = 0;
    let mut v = r;
    while v > 0 || len <= decimals {
        buf[len] = b'0' + (v % 10) as u8;
        v /= 10;
        len += 1;
    }
    if x.is_sign_negative() {
        out.push('-');
    }
    for k in (0..len).rev() {
        out.push(buf[k] as char);
        if k == decimals && decimals > 0 {
            out.push('.');
        }
    }
    true
}

/// A relative error as a signed percentage.
pub fn pct(v: Option<f64>) -> String {
    v.map_or("—".into(), |e| format!("{:+.1} %", 100.0 * e))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixed(x: f64, decimals: usize) -> Option<String> {
        let mut s = String::new();
        push_fixed(&mut s, x, decimals).then_some(s)
    }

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

    /// The fast path must print exactly what the exact formatter prints.
    #[test]
    fn fixed_matches_the_exact_formatter() {
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut fast = 0;
        for _ in 0..60_000 {
            let r = next();
            // Mantissas at every scale from 1e-5 to 1e7, both signs.
            let mag = (r % 13) as i32 - 5;
            let x = (1.0 + (next() >> 11) as f64 / (1u64 << 53) as f64 * 9.0)
                * 10f64.powi(mag)
                * if r & 1 == 0 { 1.0 } else { -1.0 };
            for decimals in 0..10 {
                if let Some(s) = fixed(x, decimals) {
                    fast += 1;
                    assert_eq!(
                        s,
                        format!("{x:.decimals$}"),
                        "x = {x:e}, {decimals} decimals"
                    );
                }
            }
        }
        assert!(
            fast > 570_000,
            "the fast path served only {fast} of 600 000"
        );
    }

    #[test]
    fn ties_and_edges_fall_back_or_match() {
        for (x, d) in [
            (0.125, 2),
            (2.5, 0),
            (-0.0625, 3),
            (9.99995, 4),
            (99999.5, 0),
            (1e14, 3),
            (0.1, 20),
        ] {
            let want = format!("{x:.d$}");
            assert_eq!(
                fixed(x, d).unwrap_or_else(|| want.clone()),
                want,
                "{x} to {d}"
            );
        }
        // Exact ties go to the exact formatter.
        assert_eq!(fixed(0.125, 2), None);
        assert_eq!(fixed(2.5, 0), None);
        assert_eq!(num(Some(-0.00012345), 4), format!("{:.7}", -0.00012345));
        assert_eq!(num(Some(1234.5678), 4), "1235");
        assert_eq!(num(Some(0.0), 4), "0");
        assert_eq!(num(None, 4), "—");
    }
}
