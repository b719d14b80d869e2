//! Stamps the build with the git commit it was made from and the compiler that made it
//! (`FOULSIM_STAMP`), so that a run's outputs can name the code that made them:
//! - the short hash, "unknown" outside a git checkout;
//! - "+changes <hash>" when the code (src, scenarios, assets, the manifest, this script)
//!   differs from it, the hash that of the changes, so that two edited builds are one
//!   only where their edits are;
//! - "; code from <hash>" where the last commit that changed the code is an earlier one
//!   (those after it changed only files outside it: docs, tests, benches, CI). A shallow
//!   clone cannot see that commit, so it stamps the commit alone;
//! - "; rustc <release> <commit>, <profile>": builds of the same code by the same compiler
//!   and profile step a run alike, bit for bit.

use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

/// What goes into the binary: an edit of any of these reruns this script.
const CODE: [&str; 6] = [
    "src",
    "scenarios",
    "assets",
    "build.rs",
    "Cargo.toml",
    "Cargo.lock",
];

/// Git's output for `args`, with `input` on its stdin; `None` where git fails.
fn git_with(args: &[&str], input: Option<&[u8]>) -> Option<String> {
    // No optional locks: a plain `git status` refreshes the index, which would make cargo
    // see it changed and run this script again on the next build.
    let mut child = Command::new("git")
        .arg("--no-optional-locks")
        .args(args)
        .stdin(if input.is_some() {
            Stdio::piped()
        } else {
            Stdio::null()
        })
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .ok()?;
    if let Some(bytes) = input {
        child.stdin.take()?.write_all(bytes).ok()?;
    }
    let out = child.wait_with_output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn git(args: &[&str]) -> Option<String> {
    git_with(args, None)
}

fn with_code<'a>(args: &[&'a str]) -> Vec<&'a str> {
    let mut all = args.to_vec();
    all.push("--");
    all.extend(CODE);
    all
}

/// A hash of the code's uncommitted changes: the patch against HEAD (plumbing, so that
/// no user setting changes its text) and each untracked file's content hash. Git hashes
/// it without writing anything to the repository.
fn changes_hash() -> Option<String> {
    let mut text = git(&with_code(&["diff-index", "-p", "--binary", "HEAD"]))?;
    let untracked = git(&with_code(&["ls-files", "--others", "--exclude-standard"]))?;
    for path in untracked.lines().filter(|p| !p.is_empty()) {
        let blob = git(&["hash-object", "--", path])?;
        text += &format!("\nuntracked {path} {blob}");
    }
    let hash = git_with(&["hash-object", "--stdin"], Some(text.as_bytes()))?;
    Some(hash.chars().take(12).collect())
}

/// The compiler's release and commit, and the profile: "rustc 1.95.0 59807616e, release".
fn compiler() -> String {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".to_string());
    let info = Command::new(rustc)
        .arg("-vV")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).to_string())
        .unwrap_or_default();
    let field = |name: &str| {
        info.lines()
            .find_map(|l| l.strip_prefix(name))
            .map(|v| v.trim().to_string())
    };
    let release = field("release:").unwrap_or_else(|| "unknown".to_string());
    let commit: String = field("commit-hash:")
        .unwrap_or_default()
        .chars()
        .take(9)
        .collect();
    let profile = std::env::var("PROFILE").unwrap_or_else(|_| "unknown".to_string());
    match commit.as_str() {
        "" | "unknown" => format!("rustc {release}, {profile}"),
        c => format!("rustc {release} {c}, {profile}"),
    }
}

fn main() {
    let commit = git(&["rev-parse", "--short=12", "HEAD"]);
    let changed = git(&with_code(&[
        "status",
        "--porcelain",
        "--untracked-files=normal",
    ]))
    .is_some_and(|s| !s.is_empty());
    let shallow = git(&["rev-parse", "--is-shallow-repository"]).as_deref() == Some("true");
    // Plumbing (rev-list, not log): no user setting such as log.showSignature prints into it.
    let code = if shallow {
        None
    } else {
        git(&with_code(&["rev-list", "-1", "HEAD"]))
            .filter(|k| !k.is_empty())
            .and_then(|k| git(&["rev-parse", "--short=12", &k]))
    };
    let source = match (commit, code) {
        (Some(c), _) if changed => match changes_hash() {
            Some(h) => format!("{c}+changes {h}"),
            None => format!("{c}+changes"),
        },
        (Some(c), Some(k)) if k != c => format!("{c}; code from {k}"),
        (Some(c), _) => c,
        (None, _) => "unknown".to_string(),
    };
    println!("cargo:rustc-env=FOULSIM_STAMP={source}; {}", compiler());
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
