//! `vivpeak run --json`: the [`Report`] as one compact JSON object, the bytes of
//! `serde_json::to_writer(report)` (a test holds them equal), written field by field so that
//! the sectional rows are computed and encoded together on the pool's threads, in runs of
//! 1 024 rows that stay in cache ([`crate::run::SectionalRows::map_chunks`]), 16 384 rows
//! at a time: a 10^5-value sweep is 28 MB of JSON, most of the run.

use crate::run::Report;
use serde::Serialize;
use std::io::{self, Write};
use vivpeak::study::SectionalRow;

fn field<W: Write>(w: &mut W, first: bool, key: &str, value: &impl Serialize) -> io::Result<()> {
    w.write_all(if first { b"{\"" } else { b",\"" })?;
    w.write_all(key.as_bytes())?;
    w.write_all(b"\":")?;
    serde_json::to_writer(&mut *w, value).map_err(io::Error::from)
}

/// `rows` as `,{row},{row}…`.
fn encode(rows: &[SectionalRow]) -> io::Result<Vec<u8>> {
    let mut buf = Vec::with_capacity(300 * rows.len());
    for r in rows {
        buf.push(b',');
        serde_json::to_writer(&mut buf, r)?;
    }
    Ok(buf)
}

/// Writes `report` to `w` as compact JSON (no newline after it).
pub fn write<W: Write>(w: &mut W, report: &Report) -> io::Result<()> {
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
            sweep.map_waves(
                |_, rows| encode(rows),
                |bufs| {
                    for buf in bufs {
                        let buf = buf?;
                        // The first row of all has no comma before it.
                        let skip = usize::from(first && !buf.is_empty());
                        first &= buf.is_empty();
                        w.write_all(&buf[skip..])?;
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
    w.write_all(b"}")
}
