//! `vivpeak run --json`: the [`Report`] as one compact JSON object, the bytes of
//! `serde_json::to_writer(report)` (a test holds them equal), written field by field so that
//! the sectional rows are computed and encoded together on the pool's threads, in runs of
//! 1 024 rows that stay in cache ([`crate::run::SectionalRows::map_chunks`]), 16 384 rows
//! at a time: a 10^5-value sweep is 28 MB of JSON, most of the run.
//!
//! A sectional row is written by `row`, field by field with its keys as they are, its
//! numbers by serde_json's own formatter: serde's derived path escaped every key of every
//! row afresh, a third of the run.

use crate::run::Report;
use serde::Serialize;
use serde_json::ser::{CompactFormatter, Formatter};
use std::io::{self, Write};
use std::ops::Range;
use vivpeak::response::SteadyState;
use vivpeak::study::{tail_name, LockIn, SectionalRow};

/// A number as serde_json writes it (null when not finite, which no result is).
fn num(buf: &mut Vec<u8>, x: f64) {
    if x.is_finite() {
        // Writing into a Vec cannot fail.
        let _ = CompactFormatter.write_f64(buf, x);
    } else {
        buf.extend_from_slice(b"null");
    }
}

fn opt(buf: &mut Vec<u8>, x: Option<f64>) {
    match x {
        Some(x) => num(buf, x),
        None => buf.extend_from_slice(b"null"),
    }
}

/// `states` as a JSON list; `known` is a number already written into `buf` (its value and
/// the range of its bytes), copied instead of formatted again when a state has that value:
/// a row's peak is one of its steady states, the same number twice in most rows.
fn states(buf: &mut Vec<u8>, states: &[SteadyState], known: Option<(f64, Range<usize>)>) {
    buf.push(b'[');
    for (i, s) in states.iter().enumerate() {
        if i > 0 {
            buf.push(b',');
        }
        buf.extend_from_slice(b"{\"amplitude\":");
        match &known {
            Some((v, at)) if v.to_bits() == s.amplitude.to_bits() => {
                buf.extend_from_within(at.clone())
            }
            _ => num(buf, s.amplitude),
        }
        buf.extend_from_slice(if s.stable {
            b",\"stable\":true}"
        } else {
            b",\"stable\":false}"
        });
    }
    buf.push(b']');
}

fn lock_in(buf: &mut Vec<u8>, rows: &[LockIn]) {
    buf.push(b'[');
    for (i, l) in rows.iter().enumerate() {
        if i > 0 {
            buf.push(b',');
        }
        buf.extend_from_slice(b"{\"ur\":");
        num(buf, l.ur);
        buf.extend_from_slice(b",\"states\":");
        states(buf, &l.states, None);
        buf.extend_from_slice(b",\"peak\":");
        opt(buf, l.peak);
        buf.extend_from_slice(b",\"tail\":\"");
        buf.extend_from_slice(tail_name(l.tail).as_bytes());
        buf.extend_from_slice(b"\"}");
    }
    buf.push(b']');
}

/// One sectional row, the bytes of its derived `Serialize` (the keys of the contract, in
/// the order of the struct; the tail names need no escaping).
fn row(buf: &mut Vec<u8>, r: &SectionalRow) {
    buf.extend_from_slice(b"{\"scruton\":");
    num(buf, r.scruton);
    buf.extend_from_slice(b",\"level\":");
    num(buf, r.level);
    buf.extend_from_slice(b",\"amax\":");
    let at = buf.len();
    opt(buf, r.amax);
    let amax = r.amax.map(|v| (v, at..buf.len()));
    buf.extend_from_slice(b",\"amax_low\":");
    opt(buf, r.amax_low);
    buf.extend_from_slice(b",\"amax_high\":");
    opt(buf, r.amax_high);
    buf.extend_from_slice(b",\"amax_df\":");
    opt(buf, r.amax_df);
    buf.extend_from_slice(b",\"ur_peak\":");
    opt(buf, r.ur_peak);
    buf.extend_from_slice(b",\"amax_vdp\":");
    opt(buf, r.amax_vdp);
    buf.extend_from_slice(if r.extrapolated {
        b",\"extrapolated\":true,\"steady\":"
    } else {
        b",\"extrapolated\":false,\"steady\":"
    });
    states(buf, &r.steady, amax);
    buf.extend_from_slice(b",\"tail\":\"");
    buf.extend_from_slice(tail_name(r.tail).as_bytes());
    buf.extend_from_slice(b"\",\"lock_in\":");
    match &r.lock_in {
        Some(l) => lock_in(buf, l),
        None => buf.extend_from_slice(b"null"),
    }
    buf.extend_from_slice(b",\"df_tail\":");
    match r.df_tail {
        Some(t) => {
            buf.push(b'"');
            buf.extend_from_slice(tail_name(t).as_bytes());
            buf.push(b'"');
        }
        None => buf.extend_from_slice(b"null"),
    }
    buf.extend_from_slice(b",\"df_bracket\":");
    match r.df_bracket {
        Some([lo, hi]) => {
            buf.push(b'[');
            num(buf, lo);
            buf.push(b',');
            num(buf, hi);
            buf.push(b']');
        }
        None => buf.extend_from_slice(b"null"),
    }
    buf.push(b'}');
}

fn field<W: Write + ?Sized>(
    w: &mut W,
    first: bool,
    key: &str,
    value: &impl Serialize,
) -> io::Result<()> {
    w.write_all(if first { b"{\"" } else { b",\"" })?;
    w.write_all(key.as_bytes())?;
    w.write_all(b"\":")?;
    serde_json::to_writer(&mut *w, value).map_err(io::Error::from)
}

/// `rows` as `,{row},{row}…`, into `buf` (cleared first).
fn encode(rows: &[SectionalRow], mut buf: Vec<u8>) -> Vec<u8> {
    buf.clear();
    buf.reserve(300 * rows.len());
    for r in rows {
        buf.push(b',');
        row(&mut buf, r);
    }
    buf
}

/// Writes `report` to `w` as compact JSON (no newline after it).
pub fn write<W: Write + ?Sized>(w: &mut W, report: &Report) -> io::Result<()> {
    field(w, true, "case", &report.case)?;
    field(w, false, "section", &report.section)?;
    field(w, false, "envelope", &report.envelope)?;
    field(w, false, "vdp", &report.vdp)?;
    field(w, false, "points", &report.points)?;
    w.write_all(b",\"sectional\":")?;
    match &report.sectional {
        None => w.write_all(b"null")?,
        Some(sweep) => {
            w.write_all(b"[")?;
            let mut first = true;
            // The buffers go back to a pool once written: new ones for every run of rows
            // were fresh pages to fault in, 5 000 of them for 10^5 rows.
            let pool: std::sync::Mutex<Vec<Vec<u8>>> = std::sync::Mutex::new(Vec::new());
            let take = || {
                pool.lock()
                    .ok()
                    .and_then(|mut p| p.pop())
                    .unwrap_or_default()
            };
            sweep.map_waves(
                |_, rows| encode(rows, take()),
                |bufs| {
                    for buf in bufs {
                        // The first row of all has no comma before it.
                        let skip = usize::from(first && !buf.is_empty());
                        first &= buf.is_empty();
                        w.write_all(&buf[skip..])?;
                        if let Ok(mut p) = pool.lock() {
                            p.push(buf);
                        }
                    }
                    Ok::<(), io::Error>(())
                },
            )?;
            w.write_all(b"]")?;
        }
    }
    field(w, false, "comparison", &report.comparison)?;
    field(w, false, "modes", &report.modes)?;
    field(w, false, "identified", &report.identified)?;
    field(w, false, "records", &report.records)?;
    field(w, false, "envelope_band", &report.envelope_band)?;
    field(w, false, "warnings", &report.warnings)?;
    field(w, false, "verdict", &report.verdict)?;
    w.write_all(b"}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use vivpeak::response::Tail;

    /// Rows with every shape a field can take, written by [`row`] and by serde.
    #[test]
    fn a_row_is_written_as_serde_writes_it() {
        let state = |a: f64, stable| SteadyState {
            amplitude: a,
            stable,
        };
        let tails = [
            Tail::Settles,
            Tail::AboveRange { hi: 0.07 },
            Tail::Unbounded,
            Tail::BelowRange { lo: 0.01 },
        ];
        let values = [
            None,
            Some(0.0),
            Some(1e-300),
            Some(0.1 + 0.2),
            Some(-2.5e7),
            Some(1e21),
        ];
        for (i, tail) in tails.iter().enumerate() {
            for (j, v) in values.iter().enumerate() {
                let mut steady: vivpeak::response::rigid::States = (0..(i + j) % 3)
                    .map(|k| state(0.01 * (k + 1) as f64, k % 2 == 0))
                    .collect();
                // The peak among the states, as in most rows (its bytes are copied).
                if let Some(x) = v.filter(|_| i != 1) {
                    steady.push(state(x, true));
                }
                let lock_in = (j % 2 == 1).then(|| {
                    vec![
                        LockIn {
                            ur: 8.14,
                            states: steady.clone(),
                            peak: *v,
                            tail: *tail,
                        },
                        LockIn {
                            ur: 9.0,
                            states: Default::default(),
                            peak: None,
                            tail: Tail::Unbounded,
                        },
                    ]
                });
                let r = SectionalRow {
                    scruton: 0.5 + j as f64 / 3.0,
                    level: 1.0 / 3.0,
                    amax: *v,
                    amax_low: v.map(|x| x / 2.0),
                    amax_high: v.map(|x| x * 2.0),
                    amax_df: values[(j + 1) % values.len()],
                    ur_peak: Some(8.555),
                    amax_vdp: values[(j + 2) % values.len()],
                    extrapolated: j % 2 == 0,
                    steady,
                    tail: *tail,
                    lock_in,
                    df_tail: (j % 3 != 0).then_some(tails[(i + j) % tails.len()]),
                    df_bracket: (j % 2 == 1).then_some([0.0123, 0.05]),
                };
                let mut mine = Vec::new();
                row(&mut mine, &r);
                let theirs = serde_json::to_vec(&r).unwrap();
                assert_eq!(
                    String::from_utf8(mine).unwrap(),
                    String::from_utf8(theirs).unwrap()
                );
            }
        }
    }
}
