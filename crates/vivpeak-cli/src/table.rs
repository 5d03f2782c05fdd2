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
                out.extend(std::iter::repeat_n(' ', pad + 1));
                out.push_str(c);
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
                fixed(x, decimals).unwrap_or_else(|| format!("{x:.decimals$}"))
            }
        }
    }
}

/// `format!("{x:.decimals$}")` for a number whose digits fit an f64's exact integers, done
/// by scaling and rounding (several times faster than the exact formatter, which dominated
/// the text tables of a bridge run); `None` near a rounding tie, where the scaled product's
/// own rounding could decide the last digit (the caller then uses the exact formatter).
fn fixed(x: f64, decimals: usize) -> Option<String> {
    // 10^d is exact in an f64 for d ≤ 22; the product is within half an ulp of |x|·10^d.
    const POW10: [f64; 16] = [
        1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
    ];
    let scale = *POW10.get(decimals)?;
    let m = x.abs() * scale;
    if !(m < 1e15) {
        return None;
    }
    // |m| < 1e15 has an ulp of at most 1/8, so the product's error is far below this margin
    // unless m is huge; the margin is relative to the ulp to stay sound there.
    let frac = m - m.floor();
    let margin = (m * 4.0 * f64::EPSILON).max(1e-9);
    if (frac - 0.5).abs() <= margin {
        return None;
    }
    let r = m.round() as u64;
    let p = 10u64.pow(decimals as u32);
    let (int, fr) = (r / p, r % p);
    let mut out = String::with_capacity(24);
    if x.is_sign_negative() {
        out.push('-');
    }
    let _ = write!(out, "{int}");
    if decimals > 0 {
        let _ = write!(out, ".{fr:0decimals$}");
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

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

/// A relative error as a signed percentage.
pub fn pct(v: Option<f64>) -> String {
    v.map_or("—".into(), |e| format!("{:+.1} %", 100.0 * e))
}
