//! CSV inputs: numeric tables with named columns, read with errors that name the file, the
//! line and the column.

use crate::diag::{did_you_mean, file_kind, io_cause, shown, InputError};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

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

/// Largest case file read (10 MiB): a case is a page of keys; anything larger is a mistake.
pub const MAX_CASE_BYTES: u64 = 10 << 20;
/// Largest data file read (1 GiB): a CSV of 10^7 rows is far below it.
pub const MAX_DATA_BYTES: u64 = 1 << 30;

thread_local! {
    /// The files read by [`read_text`] while [`collect_reads`] runs on this thread.
    static READS: std::cell::RefCell<Option<Vec<PathBuf>>> = const { std::cell::RefCell::new(None) };
}

/// Runs `f` and returns what it returned with every file [`read_text`] read meanwhile on
/// this thread: the inputs of a case, found where they are read, so that none is missed.
///
/// Only this thread's reads are seen. Work that reads files on other threads must collect
/// them there and hand them back with [`parallel_reads`] (the shapes of a bridge's modes are
/// read side by side; their files were missed at random before).
pub fn collect_reads<T>(f: impl FnOnce() -> T) -> (T, Vec<PathBuf>) {
    let before = READS.with(|r| r.replace(Some(Vec::new())));
    let out = f();
    let read = READS.with(|r| r.replace(before)).unwrap_or_default();
    (out, read)
}

/// `f(i)` for every `i < n` on the pool's threads, in order, each task's files recorded as
/// if it had run on this thread (in the order of `i`, whichever thread ran it).
pub fn parallel_reads<T: Send>(n: usize, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
    use rayon::prelude::*;
    let collecting = READS.with(|r| r.borrow().is_some());
    let done: Vec<(T, Vec<PathBuf>)> = (0..n)
        .into_par_iter()
        .with_max_len(1)
        .map(|i| collect_reads(|| f(i)))
        .collect();
    done.into_iter()
        .map(|(t, read)| {
            if collecting {
                READS.with(|r| {
                    if let Some(r) = r.borrow_mut().as_mut() {
                        r.extend(read);
                    }
                });
            }
            t
        })
        .collect()
}

fn mib(n: u64) -> String {
    format!("{:.1} MiB", n as f64 / (1u64 << 20) as f64)
}

/// Reads a UTF-8 text file of at most `limit` bytes, with a clear error for a missing file,
/// anything that is not a regular file (a FIFO would block, a device never end), a file over
/// the limit, and bytes that are not UTF-8.
pub fn read_text(path: &Path, what: &str, limit: u64) -> Result<String, InputError> {
    use std::io::Read;
    let fail = |why: String| InputError(format!("{}: cannot read {what}: {why}", path.display()));
    // Checked before opening: opening a FIFO blocks until a writer comes.
    let m = std::fs::metadata(path).map_err(|e| fail(io_cause(&e)))?;
    if !m.is_file() {
        return Err(fail(format!("it is {}, not a regular file", file_kind(&m))));
    }
    let file = std::fs::File::open(path).map_err(|e| fail(io_cause(&e)))?;
    let m = file.metadata().map_err(|e| fail(io_cause(&e)))?;
    let too_big = |n: u64| {
        fail(format!(
            "it is {}, more than the {} a {what} may be",
            mib(n),
            mib(limit)
        ))
    };
    if !m.is_file() {
        return Err(fail(format!("it is {}, not a regular file", file_kind(&m))));
    }
    if m.len() > limit {
        return Err(too_big(m.len()));
    }
    let mut bytes = Vec::with_capacity(m.len() as usize);
    // Bounded even if the file grows while it is read.
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| fail(io_cause(&e)))?;
    if bytes.len() as u64 > limit {
        return Err(too_big(bytes.len() as u64));
    }
    READS.with(|r| {
        if let Some(r) = r.borrow_mut().as_mut() {
            r.push(path.to_path_buf());
        }
    });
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
    let text = read_text(path, what, MAX_DATA_BYTES)?;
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
    let Some(header_line) = text
        .lines()
        .position(|l| !l.trim_start().starts_with('#') && !l.trim().is_empty())
        .map(|i| i + 1)
    else {
        return Err(InputError(format!(
            "{}: {what} has only comments and blank lines; expected a header line `{}` and \
             data rows",
            path.display(),
            required.join(",")
        )));
    };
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
    let headers_shown: Vec<String> = headers.iter().map(|h| shown(h)).collect();
    let known: Vec<&str> = required.iter().chain(optional).copied().collect();
    for h in &headers {
        if !known.contains(&h.as_str()) {
            // A header of known names joined by another separator: the file is not comma
            // separated (a spreadsheet's export in a locale with decimal commas, or TSV).
            let other = [(';', "semicolons"), ('\t', "tabs"), (' ', "spaces")]
                .into_iter()
                .find(|(c, _)| {
                    let parts: Vec<&str> = h.split(*c).filter(|p| !p.is_empty()).collect();
                    parts.len() > 1 && parts.iter().all(|p| known.contains(&p.trim()))
                });
            let hint = match other {
                Some((_, name)) => format!(
                    ": its values are separated by {name}; the file must be comma-separated, with a point as the decimal mark"
                ),
                None => did_you_mean(h, known.iter().copied())
                    .map(|b| format!(", did you mean `{b}`?"))
                    .unwrap_or_default(),
            };
            return Err(InputError(format!(
                "{}: line {header_line}: unknown column `{}`{hint} (expected columns: {}{})",
                path.display(),
                shown(h),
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
                "{}: line {header_line}: column `{}` appears twice",
                path.display(),
                shown(h)
            )));
        }
    }
    for r in required {
        if !headers.iter().any(|h| h == r) {
            return Err(InputError(format!(
                "{}: line {header_line}: missing column `{r}` (found: {}; expected: {})",
                path.display(),
                headers_shown.join(","),
                required.join(",")
            )));
        }
    }
    let (values, lines) = csv_rows(reader, &text, path, &headers)?;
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

/// The data rows through the csv reader (after its header), with errors naming the line.
fn csv_rows(
    mut reader: csv::Reader<&[u8]>,
    text: &str,
    path: &Path,
    headers: &[String],
) -> Result<Rows, InputError> {
    // Columns in header order; one byte record reused for every row (no allocation per
    // line, and no UTF-8 check per record: the text was checked whole).
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); headers.len()];
    let mut lines = Vec::new();
    let mut record = csv::ByteRecord::new();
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
        let more = reader.read_byte_record(&mut record).map_err(|e| {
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
            // The fields are slices of the UTF-8 text, cut at ASCII commas: UTF-8 too.
            let field = std::str::from_utf8(field).unwrap_or_default().trim();
            let v: f64 = field.parse().map_err(|_| {
                InputError(format!(
                    "{}: line {line}: column `{h}`: '{}' is not a number",
                    path.display(),
                    shown(field)
                ))
            })?;
            if !v.is_finite() {
                return Err(InputError(format!(
                    "{}: line {line}: column `{h}`: '{}' is not a finite number",
                    path.display(),
                    shown(field)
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
    fn lines_are_file_lines_through_the_csv_reader_too() {
        // Rows and errors name the lines of the file, comments, blank lines and carriage
        // returns counted as a reader of the file would count them.
        let f = "# c\r\nx,phi\r\n# c\r\n\r\n0,1\r\n1,2\r\n";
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
}
