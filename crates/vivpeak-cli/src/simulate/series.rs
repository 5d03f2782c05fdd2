//! The series file `t,y,v` (s, m, m/s) of `vivpeak simulate --out`.

use crate::diag::InputError;
use crate::files::{self, Inputs, TempFile};
use std::io::Write;
use std::path::Path;

/// A series file being written: rows go to a temporary file beside the target, renamed
/// over it only when the whole record is done (and removed otherwise, also on SIGINT and
/// SIGTERM). The target must be a regular file or absent, and not a file the case reads.
pub(super) struct SeriesWriter {
    out: std::io::BufWriter<TempFile>,
    rows: u64,
    error: Option<std::io::Error>,
}

impl SeriesWriter {
    pub(super) fn create(target: &Path, inputs: &Inputs) -> Result<Self, InputError> {
        let target = files::target(target, inputs)?;
        let tmp = TempFile::create(&target)?;
        let mut out = std::io::BufWriter::with_capacity(1 << 16, tmp);
        let error = out.write_all(b"t,y,v\n").err();
        Ok(Self {
            out,
            rows: 0,
            error,
        })
    }

    #[inline]
    pub(super) fn row(&mut self, t: f64, y: f64, v: f64) {
        if self.error.is_none() {
            self.error = writeln!(self.out, "{t},{y},{v}").err();
            self.rows += 1;
        }
    }

    pub(super) fn finish(mut self) -> Result<u64, InputError> {
        let fail = |e: std::io::Error, tmp: &TempFile| files::write_error(tmp.target(), &e);
        if let Some(e) = self.error.take() {
            return Err(fail(e, self.out.get_ref()));
        }
        if let Err(e) = self.out.flush() {
            return Err(fail(e, self.out.get_ref()));
        }
        let tmp = self
            .out
            .into_inner()
            .map_err(|e| InputError(format!("cannot write the series: {}", e.error())))?;
        tmp.persist()?;
        Ok(self.rows)
    }

    /// Drops the unfinished file (its temporary is removed).
    pub(super) fn abandon(self) {}
}
