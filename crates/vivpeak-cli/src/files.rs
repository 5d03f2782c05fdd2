//! Writing files an engineer can trust: only regular files, never over an input of the case,
//! never half a file, and a report folder replaced whole or not at all.
//!
//! - [`target`] checks a file to write: a device, FIFO, socket or folder there is refused; a
//!   symbolic link is followed (the link stays, its target is replaced); a file the case
//!   reads is refused by identity (device and inode), whatever path names it.
//! - [`TempFile`] is a uniquely named file beside its target, renamed over it when complete
//!   and removed otherwise — on error, on a panic's unwinding and on SIGINT/SIGTERM/SIGHUP
//!   (every temporary path is registered with [`install_cleanup`]'s handler).
//! - [`StagedDir`] is a report being written: a fresh folder beside the target, swapped in
//!   whole when complete (one `renameat2(RENAME_EXCHANGE)` on Linux, so that a reader sees
//!   the old report or the new one, never a mix); the old one is then removed, stale files
//!   and all. A lock file beside the target keeps a second writer out, with a clear message
//!   (it is removed with the staging folder: the lock gives the message, the private
//!   staging folders keep two writers from mixing even if one slips past it).

use crate::diag::{file_kind, io_cause, InputError};
use std::fs::{File, OpenOptions};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// The marker file of a report folder: a folder holding it may be replaced by a new report.
pub const REPORT_MARKER: &str = ".vivpeak-report";

/// Temporary files and folders to remove if the process is interrupted.
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static SERIAL: AtomicU64 = AtomicU64::new(0);

fn register(p: &Path) {
    if let Ok(mut t) = TEMPORARIES.lock() {
        t.push(p.to_path_buf());
    }
}

fn unregister(p: &Path) {
    if let Ok(mut t) = TEMPORARIES.lock() {
        t.retain(|q| q != p);
    }
}

fn remove_any(p: &Path) {
    if std::fs::remove_file(p).is_err() {
        let _ = std::fs::remove_dir_all(p);
    }
}

/// Installs the handler of SIGINT, SIGTERM and SIGHUP: it removes every temporary file and
/// folder still registered, then ends the process as the signal would have (so the exit
/// status still says which signal it was). Installed once, before the first temporary is
/// named (a run that writes only to standard output makes none, and starts no thread for
/// it); harmless if it fails (the signals then end the process as before, leaving the
/// temporaries).
pub fn install_cleanup() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(install);
}

fn install() {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
            return;
        };
        let _ = std::thread::Builder::new()
            .name("vivpeak-signals".into())
            .spawn(move || {
                if let Some(sig) = signals.forever().next() {
                    // Held till the end: no rename of a temporary into place can start now.
                    let held = TEMPORARIES.lock();
                    if let Ok(t) = &held {
                        t.iter().for_each(|p| remove_any(p));
                    }
                    let _ = signal_hook::low_level::emulate_default_handler(sig);
                    std::process::exit(128 + sig);
                }
            });
    }
}

/// A unique hidden name beside `target`: `.NAME.PID-N.SUFFIX`.
fn sibling(target: &Path, suffix: &str) -> PathBuf {
    // Before anything exists to clean up.
    install_cleanup();
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let n = SERIAL.fetch_add(1, Ordering::Relaxed);
    target.with_file_name(format!(".{name}.{}-{n}.{suffix}", std::process::id()))
}

/// The identity of a file: device and inode (Unix), else its canonical path.
#[derive(Debug, Clone, PartialEq, Eq)]
struct FileId(#[cfg(unix)] (u64, u64), #[cfg(not(unix))] PathBuf);

fn file_id(path: &Path) -> Option<FileId> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let m = std::fs::metadata(path).ok()?;
        Some(FileId((m.dev(), m.ino())))
    }
    #[cfg(not(unix))]
    {
        std::fs::canonicalize(path).ok().map(FileId)
    }
}

/// The files a case reads, which nothing it writes may replace.
#[derive(Debug, Clone, Default)]
pub struct Inputs(Vec<(PathBuf, Option<FileId>, Option<PathBuf>)>);

impl Inputs {
    /// The inputs at `paths` (as the case names them).
    pub fn new<'a>(paths: impl IntoIterator<Item = &'a Path>) -> Self {
        Inputs(
            paths
                .into_iter()
                .map(|p| (p.to_path_buf(), file_id(p), std::fs::canonicalize(p).ok()))
                .collect(),
        )
    }

    /// The input that is the same file as `path`, if any.
    fn same_as(&self, path: &Path) -> Option<&Path> {
        let id = file_id(path)?;
        self.0
            .iter()
            .find(|(_, i, _)| i.as_ref() == Some(&id))
            .map(|(p, _, _)| p.as_path())
    }

    /// An input inside the folder `dir` (canonical), if any.
    fn inside(&self, dir: &Path) -> Option<&Path> {
        self.0
            .iter()
            .find(|(_, _, c)| c.as_deref().is_some_and(|c| c.starts_with(dir)))
            .map(|(p, _, _)| p.as_path())
    }
}

/// Checks that `path` may be written as a file and returns the path to replace: `path`
/// itself, or the target of the symbolic link it is. Refused: anything there that is not a
/// regular file (device, FIFO, socket, folder), a dangling link, and a file the case reads.
pub fn target(path: &Path, inputs: &Inputs) -> Result<PathBuf, InputError> {
    let refuse =
        |why: String| InputError(format!("{}: will not write here: {why}", path.display()));
    let resolved = match std::fs::symlink_metadata(path) {
        Err(_) => path.to_path_buf(),
        Ok(m) if m.file_type().is_symlink() => std::fs::canonicalize(path).map_err(|_| {
            refuse("it is a symbolic link to nothing (a missing file or folder)".into())
        })?,
        Ok(_) => path.to_path_buf(),
    };
    if let Ok(m) = std::fs::metadata(&resolved) {
        if !m.is_file() {
            return Err(refuse(format!(
                "it is {}; vivpeak writes only regular files",
                file_kind(&m)
            )));
        }
        if let Some(input) = inputs.same_as(&resolved) {
            return Err(refuse(format!(
                "it is {}, which the case reads (an output never replaces an input)",
                input.display()
            )));
        }
    }
    Ok(resolved)
}

/// A file being written beside its target, renamed over it by [`TempFile::persist`] when
/// complete, removed if dropped before (and on SIGINT/SIGTERM/SIGHUP).
#[derive(Debug)]
pub struct TempFile {
    path: PathBuf,
    target: PathBuf,
    file: File,
    persisted: bool,
}

impl TempFile {
    /// Creates the temporary file of `target` (which [`target`] checked), in its folder.
    pub fn create(target: &Path) -> Result<Self, InputError> {
        let path = sibling(target, "partial");
        register(&path);
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
            .map_err(|e| {
                unregister(&path);
                match target.parent().filter(|d| !d.as_os_str().is_empty()) {
                    Some(d) if !d.is_dir() => InputError(format!(
                        "{}: cannot write: there is no folder {}",
                        target.display(),
                        d.display()
                    )),
                    _ => write_error(target, &e),
                }
            })?;
        Ok(TempFile {
            path,
            target: target.to_path_buf(),
            file,
            persisted: false,
        })
    }

    /// The open file.
    pub fn file(&mut self) -> &mut File {
        &mut self.file
    }

    /// The target it will replace.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Flushes the file to disk and renames it over its target.
    pub fn persist(mut self) -> Result<(), InputError> {
        self.file
            .sync_all()
            .map_err(|e| write_error(&self.target, &e))?;
        // Under the registry's lock: the signal handler either removes the temporary before
        // this rename or finds it gone, never half of each.
        let held = TEMPORARIES.lock();
        let r = std::fs::rename(&self.path, &self.target);
        drop(held);
        self.persisted = r.is_ok();
        r.map_err(|e| write_error(&self.target, &e))
    }
}

impl std::io::Write for TempFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.file.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if !self.persisted {
            let _ = std::fs::remove_file(&self.path);
        }
        unregister(&self.path);
    }
}

/// The message of a failed write of `path`.
pub fn write_error(path: &Path, e: &std::io::Error) -> InputError {
    InputError(format!("{}: cannot write: {}", path.display(), io_cause(e)))
}

/// Writes `bytes` to `path` whole or not at all (a [`TempFile`] renamed over it), after the
/// checks of [`target`] (no input of the case is in `inputs` here: use [`write_checked`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), InputError> {
    write_checked(path, bytes, &Inputs::default())
}

/// [`write_atomic`], refusing to replace any of `inputs`.
pub fn write_checked(path: &Path, bytes: &[u8], inputs: &Inputs) -> Result<(), InputError> {
    write_streamed(path, inputs, |w| w.write_all(bytes))
}

/// Writes the file `path` by `write` through a buffer, whole or not at all (as
/// [`write_checked`]), for outputs too large to hold in memory (a 10^7-row sweep).
pub fn write_streamed(
    path: &Path,
    inputs: &Inputs,
    write: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>,
) -> Result<(), InputError> {
    use std::io::Write;
    let target = target(path, inputs)?;
    let mut tmp = TempFile::create(&target)?;
    {
        let mut w = std::io::BufWriter::with_capacity(1 << 16, tmp.file());
        write(&mut w)
            .and_then(|()| w.flush())
            .map_err(|e| write_error(&target, &e))?;
    }
    tmp.persist()
}

/// Whether the folder `dir` may be written over by vivpeak: it is empty, holds
/// [`REPORT_MARKER`], or holds every one of `legacy` (what vivpeak wrote there before the
/// marker existed: files, or folders when the name ends with `/`).
pub fn empty_or_ours(dir: &Path, legacy: &[&str]) -> std::io::Result<bool> {
    let empty = std::fs::read_dir(dir)?.next().is_none();
    let has = |n: &str| match n.strip_suffix('/') {
        Some(folder) => dir.join(folder).is_dir(),
        None => dir.join(n).is_file(),
    };
    Ok(empty || dir.join(REPORT_MARKER).is_file() || legacy.iter().all(|n| has(n)))
}

/// A report folder being written: a fresh folder beside the target, swapped in whole by
/// [`StagedDir::commit`], removed if dropped before (and on SIGINT/SIGTERM/SIGHUP).
#[derive(Debug)]
pub struct StagedDir {
    staging: PathBuf,
    target: PathBuf,
    committed: bool,
    lock: Option<File>,
    lock_path: PathBuf,
}

impl StagedDir {
    /// Starts a report into `dir`, which must be new, empty, or an earlier report (it holds
    /// [`REPORT_MARKER`]), and must hold none of `inputs`. Its parent folders are created.
    /// Refuses while another process writes a report into the same folder.
    pub fn begin(dir: &Path, inputs: &Inputs) -> Result<Self, InputError> {
        let refuse = |why: String| {
            InputError(format!(
                "{}: will not write a report here: {why}",
                dir.display()
            ))
        };
        let mut target = dir.to_path_buf();
        if let Ok(m) = std::fs::symlink_metadata(dir) {
            if m.file_type().is_symlink() {
                target = std::fs::canonicalize(dir)
                    .map_err(|_| refuse("it is a symbolic link to nothing".into()))?;
            }
        }
        if target.file_name().is_none() {
            target = std::fs::canonicalize(&target).map_err(|e| refuse(io_cause(&e)))?;
        }
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).map_err(|e| {
            InputError(format!(
                "{}: cannot create: {}",
                parent.display(),
                io_cause(&e)
            ))
        })?;
        if let Ok(m) = std::fs::metadata(&target) {
            if !m.is_dir() {
                return Err(refuse(format!("it is {}, not a folder", file_kind(&m))));
            }
            let canonical = std::fs::canonicalize(&target).map_err(|e| refuse(io_cause(&e)))?;
            if let Some(input) = inputs.inside(&canonical) {
                return Err(refuse(format!(
                    "it holds {}, which the case reads (a report replaces its folder whole; \
                     choose another folder)",
                    input.display()
                )));
            }
            // Reports from before the marker hold their page and results.
            let ours = empty_or_ours(&target, &["report.html", "results.json"])
                .map_err(|e| refuse(io_cause(&e)))?;
            if !ours {
                return Err(refuse(format!(
                    "it is a folder with files that are not a vivpeak report (no {REPORT_MARKER} \
                     in it); a report replaces its folder whole, so choose a new or empty folder"
                )));
            }
        }
        let lock_path = sibling_fixed(&target, "lock");
        let lock = OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(false)
            .open(&lock_path)
            .map_err(|e| write_error(&lock_path, &e))?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(refuse(format!(
                    "another vivpeak is writing a report there now ({} is locked); wait for \
                     it to finish or choose another folder",
                    lock_path.display()
                )))
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(write_error(&lock_path, &e)),
        }
        register(&lock_path);
        let staging = sibling(&target, "new");
        register(&staging);
        std::fs::create_dir(&staging).map_err(|e| {
            unregister(&staging);
            InputError(format!(
                "{}: cannot create: {}",
                staging.display(),
                io_cause(&e)
            ))
        })?;
        let staged = StagedDir {
            staging,
            target,
            committed: false,
            lock: Some(lock),
            lock_path,
        };
        let marker = staged.staging.join(REPORT_MARKER);
        std::fs::write(
            &marker,
            "A report written by vivpeak: `vivpeak report` replaces this folder whole.\n",
        )
        .map_err(|e| write_error(&marker, &e))?;
        Ok(staged)
    }

    /// The folder to write the report into.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The folder the report will be in once committed.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Puts the report in place of the target folder, whole, and removes the old one.
    pub fn commit(mut self) -> Result<(), InputError> {
        let fail = |e: std::io::Error| {
            InputError(format!(
                "{}: cannot put the new report in place: {}",
                self.target.display(),
                io_cause(&e)
            ))
        };
        let held = TEMPORARIES.lock();
        let result = if self.target.exists() {
            swap(&self.staging, &self.target).map_err(fail)
        } else {
            std::fs::rename(&self.staging, &self.target).map_err(fail)
        };
        drop(held);
        if result.is_ok() {
            self.committed = true;
            unregister(&self.staging);
        }
        // After a swap the staging name holds the old report.
        if self.staging.exists() {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
        result
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
        unregister(&self.staging);
        // Removed while still held, then released.
        let _ = std::fs::remove_file(&self.lock_path);
        unregister(&self.lock_path);
        drop(self.lock.take());
    }
}

/// `.NAME.SUFFIX` beside `target` (the same for every process: the lock).
fn sibling_fixed(target: &Path, suffix: &str) -> PathBuf {
    install_cleanup();
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    target.with_file_name(format!(".{name}.{suffix}"))
}

/// Exchanges the folders `a` and `b` in one step where the system can (Linux), else by two
/// renames (the target is then briefly absent, never mixed).
fn swap(a: &Path, b: &Path) -> std::io::Result<()> {
    #[cfg(target_os = "linux")]
    {
        use rustix::fs::{renameat_with, RenameFlags, CWD};
        match renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE) {
            Ok(()) => return Ok(()),
            Err(e) if e == rustix::io::Errno::INVAL || e == rustix::io::Errno::NOSYS => {}
            Err(e) => return Err(e.into()),
        }
    }
    let old = sibling(b, "old");
    std::fs::rename(b, &old)?;
    if let Err(e) = std::fs::rename(a, b) {
        let _ = std::fs::rename(&old, b);
        return Err(e);
    }
    std::fs::rename(&old, a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_device_a_fifo_and_a_folder_are_refused_as_targets() {
        let inputs = Inputs::default();
        let e = target(Path::new("/dev/null"), &inputs).unwrap_err().0;
        assert!(e.contains("a device") && e.contains("/dev/null"), "{e}");
        let dir = tempfile::tempdir().unwrap();
        let e = target(dir.path(), &inputs).unwrap_err().0;
        assert!(e.contains("a folder"), "{e}");
    }

    #[test]
    fn a_symlink_is_followed_and_stays_a_link() {
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real.csv");
        std::fs::write(&real, "old").unwrap();
        let link = dir.path().join("link.csv");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read_to_string(&real).unwrap(), "new");
        // Nothing else is left in the folder.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    }

    #[test]
    fn an_input_is_never_replaced_whatever_path_names_it() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("peaks.csv");
        std::fs::write(&input, "scruton,amplitude\n").unwrap();
        let inputs = Inputs::new([input.as_path()]);
        let other_name = dir.path().join(".").join("peaks.csv");
        let e = write_checked(&other_name, b"x", &inputs).unwrap_err().0;
        assert!(e.contains("which the case reads"), "{e}");
        assert_eq!(
            std::fs::read_to_string(&input).unwrap(),
            "scruton,amplitude\n"
        );
    }

    #[test]
    fn disk_full_names_the_path_and_the_cause() {
        let e = write_error(
            Path::new("out/x.png"),
            &std::io::Error::from_raw_os_error(28),
        )
        .0;
        assert_eq!(e, "out/x.png: cannot write: no space left on device");
    }

    #[test]
    fn a_staged_report_replaces_the_old_one_whole() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("report");
        let s = StagedDir::begin(&out, &Inputs::default()).unwrap();
        std::fs::write(s.path().join("stale.csv"), "old").unwrap();
        s.commit().unwrap();
        assert!(out.join("stale.csv").is_file() && out.join(REPORT_MARKER).is_file());
        let s = StagedDir::begin(&out, &Inputs::default()).unwrap();
        // A second writer meanwhile is refused.
        let e = StagedDir::begin(&out, &Inputs::default()).unwrap_err().0;
        assert!(e.contains("another vivpeak is writing"), "{e}");
        std::fs::write(s.path().join("new.csv"), "new").unwrap();
        s.commit().unwrap();
        assert!(out.join("new.csv").is_file());
        assert!(
            !out.join("stale.csv").exists(),
            "stale files of the old report survive"
        );
        // Only the report is left beside it.
        let names: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, vec!["report".to_string()]);
    }

    #[test]
    fn a_folder_that_is_not_a_report_is_not_replaced() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("notes.txt"), "mine").unwrap();
        let e = StagedDir::begin(dir.path(), &Inputs::default())
            .unwrap_err()
            .0;
        assert!(e.contains("not a vivpeak report"), "{e}");
        let input = dir.path().join("notes.txt");
        std::fs::write(dir.path().join(REPORT_MARKER), "").unwrap();
        let e = StagedDir::begin(dir.path(), &Inputs::new([input.as_path()]))
            .unwrap_err()
            .0;
        assert!(e.contains("which the case reads"), "{e}");
    }

    #[test]
    fn an_abandoned_report_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("r");
        let s = StagedDir::begin(&out, &Inputs::default()).unwrap();
        std::fs::write(s.path().join("a.csv"), "x").unwrap();
        drop(s);
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert!(names.is_empty());
        assert!(!out.exists());
    }
}
