//! Runs the real `vivpeak` binary in a temporary directory.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// A scratch directory with files, and the binary to run in it.
pub struct Dir {
    pub tmp: tempfile::TempDir,
}

/// What a run printed and how it ended.
#[derive(Debug)]
pub struct Output {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

impl Dir {
    pub fn new() -> Self {
        Self {
            tmp: tempfile::tempdir().expect("temp dir"),
        }
    }

    pub fn path(&self, name: &str) -> PathBuf {
        self.tmp.path().join(name)
    }

    pub fn write(&self, name: &str, text: &str) -> &Self {
        self.write_bytes(name, text.as_bytes())
    }

    pub fn write_bytes(&self, name: &str, bytes: &[u8]) -> &Self {
        let p = self.path(name);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent).unwrap();
        }
        std::fs::write(p, bytes).unwrap();
        self
    }

    pub fn run(&self, args: &[&str]) -> Output {
        run_in(self.tmp.path(), args)
    }
}

pub fn run_in(dir: &Path, args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_vivpeak"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run vivpeak");
    Output {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// The warnings of a run's stderr one a line: the terminal output wraps each at 100
/// columns, its continuation lines indented.
pub fn joined(stderr: &str) -> String {
    let mut out = String::new();
    for line in stderr.lines() {
        if line.starts_with("         ") && !out.is_empty() {
            out.pop();
            out.push(' ');
            out.push_str(line.trim_start());
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    out
}

/// Runs the binary in `dir`: (success, stdout, stderr).
pub fn vivpeak(dir: &Path, args: &[&str]) -> (bool, String, String) {
    let out = run_in(dir, args);
    (out.code == 0, out.stdout, out.stderr)
}

/// The workspace root (for the bundled examples).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A valid case with peaks, a family and steady data, to be broken one piece at a time.
pub const CASE: &str = r#"[air]
density = 1.22
[section]
width = 0.3
depth = 0.075
[aero]
peaks = "peaks.csv"
terms = 2
[sectional]
scruton = [2.0, 10.0, 50.0]
"#;

pub const PEAKS: &str = "scruton,amplitude
1.9,0.06545
3.3,0.06079
6.0,0.05083
8.7,0.04642
13.0,0.03862
21.7,0.02950
38.7,0.01975
54.4,0.01415
78.1,0.01100
";

pub const FAMILY: &str = "ur,amplitude,h1
8.0,0.005,30.0
8.0,0.02,12.0
8.0,0.05,-1.0
9.0,0.005,40.0
9.0,0.03,8.0
9.0,0.06,-2.0
";

pub const STEADY: &str = "ur,scruton,amplitude
8.0,5.0,0.050
8.0,20.0,0.030
8.0,60.0,0.012
9.0,3.0,0.062
9.0,10.0,0.045
";

impl Dir {
    /// The valid case and its data files.
    pub fn valid() -> Self {
        let d = Self::new();
        d.write("case.toml", CASE)
            .write("peaks.csv", PEAKS)
            .write("family.csv", FAMILY)
            .write("steady.csv", STEADY);
        d
    }
}
