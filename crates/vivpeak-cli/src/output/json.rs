//! `vivpeak run --json`: the [`Report`] as one compact JSON object, its sectional rows
//! computed and written piece by piece as serde asks for them ([`crate::run::SectionalRows`]'s
//! `Serialize`), so that a 10^7-value sweep is written in bounded memory.
//!
//! (Encoding the pieces on several threads, each into a buffer of its own, was measured and
//! dropped: on the 2-core machine the run got slower, 40 → 47 ms for 10^5 rows, not faster.)

use crate::run::Report;
use std::io::{self, Write};

/// Writes `report` to `w` as compact JSON (no newline after it). `w` should be buffered:
/// serde writes a row in many small pieces (and a `&mut dyn Write` here would make each a
/// dynamic call: 40 → 62 ms for 10^5 rows).
pub fn write<W: Write>(w: &mut W, report: &Report) -> io::Result<()> {
    serde_json::to_writer(w, report).map_err(io::Error::from)
}
