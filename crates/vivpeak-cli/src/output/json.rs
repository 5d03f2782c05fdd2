//! `vivpeak run --json`: the [`Report`] as one compact JSON object, the bytes of
//! `serde_json::to_writer(report)` (a test holds them equal), written field by field so that
//! the sectional rows are encoded on the pool's threads, piece by piece, as they are
//! computed: a 10^5-value sweep is 28 MB of JSON, most of the run.

use crate::run::Report;
use rayon::prelude::*;
use serde::Serialize;
use std::io::{self, Write};
use vivpeak::study::SectionalRow;

/// Rows encoded by one task (about 1 MB of JSON).
const ROWS_PER_TASK: usize = 4_096;

fn field(w: &mut dyn Write, first: bool, key: &str, value: &impl Serialize) -> io::Result<()> {
    w.write_all(if first { b"{\"" } else { b",\"" })?;
    w.write_all(key.as_bytes())?;
    w.write_all(b"\":")?;
    serde_json::to_writer(&mut *w, value).map_err(io::Error::from)
}

/// Encodes `rows` into `buf` (cleared first) as `,{row},{row}…`.
fn encode(rows: &[SectionalRow], buf: &mut Vec<u8>) -> io::Result<()> {
    buf.clear();
    for r in rows {
        buf.push(b',');
        serde_json::to_writer(&mut *buf, r)?;
    }
    Ok(())
}

/// Writes `report` to `w` as compact JSON (no newline after it).
pub fn write(w: &mut dyn Write, report: &Report) -> io::Result<()> {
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
            let mut bufs: Vec<Vec<u8>> = Vec::new();
            let mut first = true;
            sweep.for_each_chunk(|rows| -> io::Result<()> {
                let tasks = rows.len().div_ceil(ROWS_PER_TASK);
                bufs.resize_with(bufs.len().max(tasks), Vec::new);
                bufs[..tasks]
                    .par_iter_mut()
                    .zip(rows.par_chunks(ROWS_PER_TASK))
                    .try_for_each(|(buf, rows)| encode(rows, buf))?;
                for buf in &bufs[..tasks] {
                    // The first row of all has no comma before it.
                    let skip = usize::from(first && !buf.is_empty());
                    first &= buf.is_empty();
                    w.write_all(&buf[skip..])?;
                }
                Ok(())
            })?;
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
