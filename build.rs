//! Stamps the build with the git commit it was made from (`FOULSIM_COMMIT`), so that a
//! run's outputs can name the code that made them: the short hash, "+changes" when the
//! tracked files differ from it, "unknown" outside a git checkout.

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    let commit = git(&["rev-parse", "--short=12", "HEAD"]);
    let changed =
        git(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
    let stamp = match commit {
        Some(c) if changed => format!("{c}+changes"),
        Some(c) => c,
        None => "unknown".to_string(),
    };
    println!("cargo:rustc-env=FOULSIM_COMMIT={stamp}");
    // A new commit, a checkout or a staged change restamps; an edit of a source file
    // recompiles the crate anyway, and then the stamp says "+changes" once it is rerun.
    for path in [".git/HEAD", ".git/index", ".git/refs/heads"] {
        println!("cargo:rerun-if-changed={path}");
    }
}
