//! Records the git commit the binary is built from (`VIVPEAK_COMMIT`, empty outside a git
//! checkout), for the report's provenance line. "+modified" marks uncommitted changes to
//! tracked files.

use std::path::PathBuf;
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    // The sources: an edit can make a clean tree modified (and the crate is rebuilt anyway).
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed=../vivpeak/src");
    let commit = git(&["rev-parse", "--short=12", "HEAD"]);
    if let (Some(dir), Some(common)) = (
        git(&["rev-parse", "--absolute-git-dir"]),
        git(&["rev-parse", "--git-common-dir"]),
    ) {
        let dir = PathBuf::from(dir);
        let common = if PathBuf::from(&common).is_absolute() {
            PathBuf::from(common)
        } else {
            std::env::current_dir().unwrap_or_default().join(common)
        };
        // A new commit moves HEAD or the branch it names (only files that exist: a missing
        // one would rerun this script on every build).
        let mut watch = vec![dir.join("HEAD")];
        if let Some(r) = git(&["symbolic-ref", "-q", "HEAD"]) {
            watch.push(common.join(r));
        }
        watch.push(common.join("packed-refs"));
        for p in watch.into_iter().filter(|p| p.is_file()) {
            println!("cargo:rerun-if-changed={}", p.display());
        }
    }
    let modified =
        git(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
    let value = match commit {
        Some(c) if modified => format!("{c}+modified"),
        Some(c) => c,
        None => String::new(),
    };
    println!("cargo:rustc-env=VIVPEAK_COMMIT={value}");
}
