//! CSV inputs: numeric tables with named columns, read with errors that name the file, the
//! line and the column.

use crate::diag::{did_you_mean, InputError};
use std::collections::HashMap;
use std::path::Path;

/// A numeric table read from CSV: columns by name, and the file line of every row.
#[derive(Debug, Clone)]
pub struct Table {
    /// The file it came from, for messages.
    pub path: std::path::PathBuf,
    columns: HashMap<String, Vec<f64>>,
    /// 1-based file line of each row.
    pub lines: Vec<usize>,
}

impl Table {
    /// The values of column `name` (which the reader checked is present).
    pub fn column(&self, name: &str) -> &[f64] {
        self.columns.get(name).map_or(&[], |v| v.as_slice())
    }

    /// Column `name` if the file has it.
    pub fn optional(&self, name: &str) -> Option<&[f64]> {
        self.columns.get(name).map(|v| v.as_slice())
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.lines.len()
    }

    /// Whether the table has no rows.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }

    /// An error about row `row` (0-based), column `column`.
    pub fn error_at(
        &self,
        row: usize,
        column: &str,
        problem: impl std::fmt::Display,
    ) -> InputError {
        InputError(format!(
            "{}: line {}: column `{column}`: {problem}",
            self.path.display(),
            self.lines.get(row).copied().unwrap_or(0)
        ))
    }
}

/// Reads a UTF-8 text file, with a clear error for a missing file or bytes that are not UTF-8.
pub fn read_text(path: &Path, what: &str) -> Result<String, InputError> {
    let bytes = std::fs::read(path).map_err(|e| {
        let why = match e.kind() {
            std::io::ErrorKind::NotFound => "no such file".to_string(),
            _ => e.to_string(),
        };
        InputError(format!("{}: cannot read {what}: {why}", path.display()))
    })?;
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let line = e.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        InputError(format!(
            "{}: line {line}: {what} is not UTF-8 text (invalid byte at offset {at})",
            path.display()
        ))
    })
}

/// Reads a CSV table that must have the columns `required` and may have `optional` ones
/// (names compared without case or surrounding spaces). Lines starting with `#` are comments.
/// Every value must be a finite number.
pub fn read_table(
    path: &Path,
    what: &str,
    required: &[&str],
    optional: &[&str],
) -> Result<Table, InputError> {
    let text = read_text(path, what)?;
    if text.trim().is_empty() {
        return Err(InputError(format!(
            "{}: {what} is empty; expected a header line `{}` and data rows",
            path.display(),
            required.join(",")
        )));
    }
    // Fields are trimmed here rather than by the reader (`csv::Trim::All` allocates a new
    // record for every row, most of the time of reading a mode shape).
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .flexible(false)
        .from_reader(text.as_bytes());
    let header_line = text
        .lines()
        .position(|l| !l.trim_start().starts_with('#') && !l.trim().is_empty())
        .map_or(1, |i| i + 1);
    let headers: Vec<String> = reader
        .headers()
        .map_err(|e| {
            InputError(format!(
                "{}: line {header_line}: cannot read the header: {e}",
                path.display()
            ))
        })?
        .iter()
        .map(|h| h.trim().to_lowercase())
        .collect();
    let known: Vec<&str> = required.iter().chain(optional).copied().collect();
    for h in &headers {
        if !known.contains(&h.as_str()) {
            let hint = did_you_mean(h, known.iter().copied())
                .map(|b| format!(", did you mean `{b}`?"))
                .unwrap_or_default();
            return Err(InputError(format!(
                "{}: line {header_line}: unknown column `{h}`{hint} (expected columns: {}{})",
                path.display(),
                required.join(","),
                if optional.is_empty() {
                    String::new()
                } else {
                    format!(", optionally {}", optional.join(","))
                }
            )));
        }
    }
    for (i, h) in headers.iter().enumerate() {
        if headers[..i].contains(h) {
            return Err(InputError(format!(
                "{}: line {header_line}: column `{h}` appears twice",
                path.display()
            )));
        }
    }
    for r in required {
        if !headers.iter().any(|h| h == r) {
            return Err(InputError(format!(
                "{}: line {header_line}: missing column `{r}` (found: {}; expected: {})",
                path.display(),
                headers.join(","),
                required.join(",")
            )));
        }
    }
    let (values, lines) = match plain_rows(&text, headers.len()) {
        Some(rows) => rows,
        None => csv_rows(reader, &text, path, &headers)?,
    };
    let columns: HashMap<String, Vec<f64>> = headers.iter().cloned().zip(values).collect();
    if lines.is_empty() {
        return Err(InputError(format!(
            "{}: {what} has a header but no data rows",
            path.display()
        )));
    }
    Ok(Table {
        path: path.to_path_buf(),
        columns,
        lines,
    })
}

/// Columns (in header order) and file lines of the data rows.
type Rows = (Vec<Vec<f64>>, Vec<usize>);

/// The data rows of a plain numeric CSV file read by hand: no quotes, no carriage returns,
/// no byte-order mark, every row `columns` finite numbers. `None` for anything else, which
/// then goes through the csv reader (so its messages are the ones users see); for the files
/// it accepts, it gives what the csv reader gives (a test compares them). Reading a mode
/// shape of a few thousand lines took twice as long through the general reader.
fn plain_rows(text: &str, columns: usize) -> Option<Rows> {
    if text.starts_with('\u{feff}') || text.bytes().any(|b| b == b'"' || b == b'\r') {
        return None;
    }
    let mut values: Vec<Vec<f64>> = (0..columns)
        .map(|_| Vec::with_capacity(text.len() / (8 * columns) + 1))
        .collect();
    let mut lines = Vec::new();
    let mut header = true;
    // Lines and fields are cut by plain byte scans (lines of a few tens of bytes: the
    // general pattern searcher's set-up cost more than the scan).
    let bytes = text.as_bytes();
    let mut start = 0;
    for k in 0.. {
        if start > bytes.len() {
            break;
        }
        let end = bytes[start..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |p| start + p);
        let line = &text[start..end];
        start = end + 1;
        // The csv reader skips empty lines and lines starting with the comment character.
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        if header {
            header = false;
            if line.split(',').count() != columns {
                return None;
            }
            continue;
        }
        let lb = line.as_bytes();
        let mut from = 0;
        for (j, column) in values.iter_mut().enumerate() {
            let to = lb[from..]
                .iter()
                .position(|&b| b == b',')
                .map_or(lb.len(), |p| from + p);
            // As many fields as columns: a comma after each but the last, none after it.
            if (j + 1 < columns) != (to < lb.len()) {
                return None;
            }
            let v = parse_field(&line[from..to])?;
            if !v.is_finite() {
                return None;
            }
            column.push(v);
            from = to + 1;
        }
        lines.push(k + 1);
    }
    Some((values, lines))
}

/// `field.trim().parse::<f64>()`, with the common plain decimals ("-12.5", "0.877311")
/// done by hand: their digits as an integer m < 2^53 over 10^k with k ≤ 22 are both exact
/// in an f64, so one (correctly rounded) division gives the correctly rounded value, the
/// same as the standard parser's (Clinger's fast path). It was the standard parser's
/// general machinery, not the arithmetic, that made it most of a mode shape's reading.
fn parse_field(field: &str) -> Option<f64> {
    const POW10: [f64; 23] = [
        1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
        1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
    ];
    let b = field.trim_ascii().as_bytes();
    let (neg, digits) = match b.first() {
        Some(b'-') => (true, &b[1..]),
        Some(b'+') => (false, &b[1..]),
        _ => (false, b),
    };
    let (mut m, mut count, mut decimals, mut dot) = (0u64, 0usize, 0usize, false);
    let mut simple = !digits.is_empty() && digits.len() <= 19;
    for &c in digits {
        match c {
            b'0'..=b'9' if simple => {
                m = 10 * m + u64::from(c - b'0');
                count += 1;
                decimals += usize::from(dot);
            }
            b'.' if !dot => dot = true,
            _ => simple = false,
        }
    }
    if simple && count > 0 && m <= 1 << 53 && decimals < POW10.len() {
        let v = m as f64 / POW10[decimals];
        return Some(if neg { -v } else { v });
    }
    field.trim().parse().ok()
}

/// The data rows through the csv reader (after its header), with errors naming the line.
fn csv_rows(
    mut reader: csv::Reader<&[u8]>,
    text: &str,
    path: &Path,
    headers: &[String],
) -> Result<Rows, InputError> {
    // Columns in header order; one record reused for every row (no allocation per line).
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); headers.len()];
    let mut lines = Vec::new();
    let mut record = csv::StringRecord::new();
    // The reader's positions are where it began reading a record, before the empty and
    // comment lines it skipped, and its line numbers do not count comment lines: the
    // record's file line is found here from the byte position instead, counted on from
    // the previous record (the records come in order).
    let mut at = (0usize, 1usize);
    let mut line_of = |byte: u64| -> usize {
        let mut byte = (byte as usize).min(text.len());
        if byte < at.0 {
            at = (0, 1);
        }
        let mut line = at.1
            + text.as_bytes()[at.0..byte]
                .iter()
                .filter(|&&b| b == b'\n')
                .count();
        at = (byte, line);
        loop {
            let rest = &text[byte..];
            let Some(end) = rest.find('\n') else { break };
            let l = rest[..end].trim_end_matches('\r');
            if !(l.is_empty() || l.starts_with('#')) {
                break;
            }
            byte += end + 1;
            line += 1;
        }
        line
    };
    loop {
        let more = reader.read_record(&mut record).map_err(|e| {
            let line = e.position().map_or(0, |p| line_of(p.byte()));
            InputError(format!(
                "{}: line {line}: {}",
                path.display(),
                csv_problem(&e)
            ))
        })?;
        if !more {
            break;
        }
        let line = record.position().map_or(0, |p| line_of(p.byte()));
        for ((h, field), column) in headers.iter().zip(record.iter()).zip(values.iter_mut()) {
            let field = field.trim();
            let v: f64 = field.parse().map_err(|_| {
                InputError(format!(
                    "{}: line {line}: column `{h}`: '{field}' is not a number",
                    path.display()
                ))
            })?;
            if !v.is_finite() {
                return Err(InputError(format!(
                    "{}: line {line}: column `{h}`: '{field}' is not a finite number",
                    path.display()
                )));
            }
            column.push(v);
        }
        lines.push(line);
    }
    Ok((values, lines))
}

fn csv_problem(e: &csv::Error) -> String {
    match e.kind() {
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => {
            format!("has {len} fields but the header has {expected_len}")
        }
        _ => e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What the csv reader makes of `text` (header skipped), as `read_table` would.
    fn by_csv(text: &str, columns: usize) -> Option<Rows> {
        let mut reader = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .flexible(false)
            .from_reader(text.as_bytes());
        let headers: Vec<String> = reader.headers().ok()?.iter().map(String::from).collect();
        if headers.len() != columns {
            return None;
        }
        csv_rows(reader, text, Path::new("t.csv"), &headers).ok()
    }

    #[test]
    fn the_plain_reader_reads_what_the_csv_reader_reads() {
        let files = [
            "x,phi\n0,0\n1.5,0.25\n2,1e-3\n",
            "# a comment\n\nx,phi\n# another\n0, 0\n\n 1 ,-2.5E+2\n3,4",
            "x,phi,mass\n0,0,1\n1,0.5,2\n",
            "a\n1\n2\n\n\n3\n",
            "x,phi\n+1.,.5\n-0.0,7\n",
        ];
        for f in files {
            let cols = f
                .lines()
                .find(|l| !l.is_empty() && !l.starts_with('#'))
                .map_or(0, |h| h.split(',').count());
            let plain = plain_rows(f, cols);
            assert!(plain.is_some(), "{f:?}: the plain reader declined");
            assert_eq!(plain, by_csv(f, cols), "{f:?}");
        }
    }

    #[test]
    fn lines_are_file_lines_through_the_csv_reader_too() {
        // Carriage returns send this file through the csv reader; its rows and its errors
        // name the lines of the file, comments and blank lines counted.
        let f = "# c\r\nx,phi\r\n# c\r\n\r\n0,1\r\n1,2\r\n";
        assert_eq!(plain_rows(f, 2), None);
        assert_eq!(by_csv(f, 2).map(|r| r.1), Some(vec![5, 6]));
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.csv");
        std::fs::write(&path, "x,phi\r\n# c\r\n0,1\r\n\r\n1,abc\r\n").unwrap();
        let e = read_table(&path, "t", &["x", "phi"], &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 5: column `phi`: 'abc'"), "{e}");
        std::fs::write(&path, "x,phi\n# c\n0,1\n\n1,abc\n").unwrap();
        let e = read_table(&path, "t", &["x", "phi"], &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 5: column `phi`: 'abc'"), "{e}");
    }

    #[test]
    fn fields_parse_as_the_standard_parser_parses_them() {
        let mut fields: Vec<String> = [
            "0",
            "-0",
            "+1",
            "1.",
            ".5",
            "-.5",
            " 2.25 ",
            "0.877311",
            "-0.003961548",
            "9007199254740992",
            "9007199254740993",
            "1234567890123456789",
            "0.1",
            "0.3",
            "123.456e2",
            "1E-3",
            "12345678901234567890",
            "1.5\u{a0}",
            "inf",
            "NaN",
            ".",
            "-",
            "",
            "1..2",
            "1-2",
            "0x10",
            "١",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        // and many decimals of every length and scale
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        for _ in 0..20_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let digits = 1 + (state % 19) as usize;
            let m = state % 10u64.pow(digits as u32);
            let point = (state >> 40) as usize % (digits + 1);
            let s = format!("{m:0digits$}");
            fields.push(format!("{}.{}", &s[..digits - point], &s[digits - point..]));
        }
        for f in &fields {
            let want = f.trim().parse::<f64>().ok();
            let got = parse_field(f);
            assert_eq!(
                got.map(f64::to_bits),
                want.map(f64::to_bits),
                "{f:?}: {got:?} vs {want:?}"
            );
        }
    }

    #[test]
    fn the_plain_reader_declines_what_it_does_not_handle() {
        for f in [
            "x,phi\n0,0\n1,2,3\n",
            "x,phi\n0\n",
            "x,phi\n0,abc\n",
            "x,phi\n0,inf\n",
            "x,phi\n0,NaN\n",
            "x,phi\n\"0\",1\n",
            "x,phi\r\n0,1\r\n",
            "\u{feff}x,phi\n0,1\n",
            "x,phi\n  # not a comment\n",
            "x,phi\n1,\n",
        ] {
            assert_eq!(plain_rows(f, 2), None, "{f:?}");
        }
    }
}
