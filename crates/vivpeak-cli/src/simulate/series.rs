//! The series file `t,y,v` (s, m, m/s) of `vivpeak simulate --out`.

use crate::diag::InputError;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A series file being written: rows go to a temporary file beside the target, renamed
/// over it only when the whole record is done.
pub(super) struct SeriesWriter {
    tmp: PathBuf,
    target: PathBuf,
    out: std::io::BufWriter<std::fs::File>,
    rows: u64,
    error: Option<std::io::Error>,
}

impl SeriesWriter {
    pub(super) fn create(target: &Path) -> Result<Self, InputError> {
        let name = target
            .file_name()
            .ok_or_else(|| InputError(format!("{}: not a file name", target.display())))?;
        let dir = target.parent().filter(|p| !p.as_os_str().is_empty());
        let tmp_name = format!(".{}.tmp{}", name.to_string_lossy(), std::process::id());
        let tmp = dir.map_or_else(|| PathBuf::from(&tmp_name), |d| d.join(&tmp_name));
        let file = std::fs::File::create(&tmp).map_err(|e| {
            InputError(format!(
                "{}: cannot write the series: {e}",
                target.display()
            ))
        })?;
        let mut out = std::io::BufWriter::with_capacity(1 << 16, file);
        let error = out.write_all(b"t,y,v\n").err();
        Ok(Self {
            tmp,
            target: target.to_path_buf(),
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
        let fail = |e: std::io::Error, tmp: &Path, target: &Path| {
            let _ = std::fs::remove_file(tmp);
            InputError(format!(
                "{}: cannot write the series: {e}",
                target.display()
            ))
        };
        if let Some(e) = self.error.take() {
            return Err(fail(e, &self.tmp, &self.target));
        }
        if let Err(e) = self.out.flush().and_then(|_| self.out.get_ref().sync_all()) {
            return Err(fail(e, &self.tmp, &self.target));
        }
        std::fs::rename(&self.tmp, &self.target).map_err(|e| fail(e, &self.tmp, &self.target))?;
        Ok(self.rows)
    }

    pub(super) fn abandon(self) {
        let _ = std::fs::remove_file(&self.tmp);
    }
}
