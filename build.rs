//! Stamps the build with the git commit it was made from (`FOULSIM_COMMIT`), so that a
//! run's outputs can name the code that made them: the short hash, "+changes" when the
//! code (src, scenarios, assets, the manifest, this script) differs from it, "unknown"
//! outside a git checkout. Where the last commit that changed the code is an earlier one
//! (those after it changed only files outside it: docs, tests, benches, CI), it follows
//! as "; code from <hash>": builds of the same code, by the same compiler and profile,
//! step a run alike. A shallow clone cannot see that commit, so it stamps the commit alone.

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
    // Plumbing (rev-list, not log): no user setting such as log.showSignature prints into it.
    let mut last = vec!["rev-list", "-1", "HEAD", "--"];
    last.extend(CODE);
    let shallow = git(&["rev-parse", "--is-shallow-repository"]).as_deref() == Some("true");
    let code = if shallow {
        None
    } else {
        git(&last)
            .filter(|k| !k.is_empty())
            .and_then(|k| git(&["rev-parse", "--short=12", &k]))
    };
    let stamp = match (commit, code) {
        (Some(c), _) if changed => format!("{c}+changes"),
        (Some(c), Some(k)) if k != c => format!("{c}; code from {k}"),
        (Some(c), _) => c,
        (None, _) => "unknown".to_string(),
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
