//! Stamps the build with the git commit it was made from (`FOULSIM_COMMIT`), so that a
//! run's outputs can name the code that made them: the short hash, "+changes" when the
//! code (src, scenarios, assets, the manifest, this script) differs from it, "unknown"
//! outside a git checkout.

use std::path::Path;
use std::process::Command;

/// What goes into the binary: an edit of any of these reruns this script.
const CODE: [&str; 6] = [
    "src",
    "scenarios",
    "assets",
    "build.rs",
    "Cargo.toml",
    "Cargo.lock",
];

fn git(args: &[&str]) -> Option<String> {
    // No optional locks: a plain `git status` refreshes the index, which would make cargo
    // see it changed and run this script again on the next build.
    let out = Command::new("git")
        .arg("--no-optional-locks")
        .args(args)
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    let commit = git(&["rev-parse", "--short=12", "HEAD"]);
    let mut status = vec!["status", "--porcelain", "--untracked-files=normal", "--"];
    status.extend(CODE);
    let changed = git(&status).is_some_and(|s| !s.is_empty());
    let stamp = match commit {
        Some(c) if changed => format!("{c}+changes"),
        Some(c) => c,
        None => "unknown".to_string(),
    };
    println!("cargo:rustc-env=FOULSIM_COMMIT={stamp}");
    for path in CODE {
        println!("cargo:rerun-if-changed={path}");
    }
    // A commit, a checkout or a staged change restamps. Git names its own files (`.git`
    // may be a file, in a worktree); only those that exist are watched, since cargo takes
    // a missing one as changed on every build.
    for name in ["HEAD", "index", "refs/heads"] {
        if let Some(path) = git(&["rev-parse", "--git-path", name]) {
            if Path::new(&path).exists() {
                println!("cargo:rerun-if-changed={path}");
            }
        }
    }
}
