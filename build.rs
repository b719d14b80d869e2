//! Stamps the build with the git commit it was made from and the compiler that made it
//! (`FOULSIM_STAMP`), so that a run's outputs can name the code that made them:
//! - the short hash, "unknown" outside a git checkout;
//! - "+changes <hash>" when the code's files (src, scenarios, assets, the manifest, this
//!   script) on disk differ from the commit's, the hash that of their paths and contents,
//!   so that two edited builds are one only where their files are ("+changes" alone
//!   where git cannot list them);
//! - "; code from <hash>" where the last commit that changed the code is an earlier one
//!   (those after it changed only files outside it: docs, tests, benches, CI). A shallow
//!   clone cannot see that commit, so it stamps the commit alone;
//! - "; rustc <release> <commit>, <profile>, opt-level <n>, <target>" (and a hash of any
//!   RUSTFLAGS): builds of the same code by the same compiler and settings step a run
//!   alike, bit for bit, on machines with the same maths library (not stamped: `exp`,
//!   `sin`, `cos` come from the system's).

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
fn git_raw(args: &[&str], input: Option<&[u8]>) -> Option<String> {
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
        .then(|| String::from_utf8_lossy(&out.stdout).to_string())
}

fn git(args: &[&str]) -> Option<String> {
    git_raw(args, None).map(|s| s.trim().to_string())
}

fn with_code<'a>(args: &[&'a str]) -> Vec<&'a str> {
    let mut all = args.to_vec();
    all.push("--");
    all.extend(CODE);
    all
}

/// NUL-separated names (`-z`: no quoting of unusual ones), as they are.
fn names(z: &str) -> impl Iterator<Item = &str> {
    z.split('\0').filter(|n| !n.is_empty())
}

/// The code's files in HEAD: (path, blob), sorted.
fn code_at_head() -> Option<Vec<(String, String)>> {
    let tree = git_raw(&with_code(&["ls-tree", "-r", "-z", "HEAD"]), None)?;
    let mut files: Vec<_> = names(&tree)
        .filter_map(|e| {
            let (meta, path) = e.split_once('\t')?;
            let blob = meta.split(' ').nth(2)?;
            Some((path.to_string(), blob.to_string()))
        })
        .collect();
    files.sort();
    Some(files)
}

/// The code's files as they are on disk, tracked or new (not ignored): (path, blob as git
/// would store it), sorted. Content alone: what is staged, and file modes, do not count.
fn code_on_disk() -> Option<Vec<(String, String)>> {
    let listed = git_raw(
        &with_code(&[
            "ls-files",
            "-z",
            "--cached",
            "--others",
            "--exclude-standard",
        ]),
        None,
    )?;
    let deleted = git_raw(&with_code(&["ls-files", "-z", "--deleted"]), None)?;
    let deleted: Vec<&str> = names(&deleted).collect();
    let mut paths: Vec<&str> = names(&listed).filter(|p| !deleted.contains(p)).collect();
    paths.sort_unstable();
    paths.dedup();
    if paths.is_empty() {
        return Some(Vec::new());
    }
    let mut args = vec!["hash-object", "--"];
    args.extend(&paths);
    let blobs = git(&args)?;
    let blobs: Vec<&str> = blobs.lines().collect();
    (blobs.len() == paths.len()).then(|| {
        paths
            .iter()
            .zip(blobs)
            .map(|(p, b)| (p.to_string(), b.to_string()))
            .collect()
    })
}

/// Whether the code on disk differs from HEAD's, and if so a hash of its files (path and
/// content), so that the same edits stamp alike wherever they are made. Git hashes it
/// without writing to the repository. `None` where git cannot tell.
fn edits() -> Option<Option<String>> {
    let (head, disk) = (code_at_head()?, code_on_disk()?);
    if head == disk {
        return Some(None);
    }
    let list: String = disk.iter().map(|(p, b)| format!("{b} {p}\n")).collect();
    let hash = git_raw(&["hash-object", "--stdin"], Some(list.as_bytes()))?;
    Some(Some(hash.trim().chars().take(12).collect()))
}

/// The compiler's release and commit, the profile (its base, release or debug, and its
/// opt-level), the target, and a hash of any RUSTFLAGS: "rustc 1.95.0 59807616e,
/// release, opt-level 3, x86_64-unknown-linux-gnu". "rustc unknown" where rustc cannot say.
fn compiler() -> String {
    let var = |name: &str| std::env::var(name).unwrap_or_else(|_| "unknown".to_string());
    let info = Command::new(var("RUSTC"))
        .arg("-vV")
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).to_string())
        .unwrap_or_default();
    let field = |name: &str| {
        info.lines()
            .find_map(|l| l.strip_prefix(name))
            .map(|v| v.trim().to_string())
    };
    let mut rustc = match field("release:") {
        Some(release) => format!("rustc {release}"),
        None => "rustc unknown".to_string(),
    };
    if let Some(c) = field("commit-hash:").filter(|c| c != "unknown") {
        rustc += &format!(" {}", &c[..c.len().min(9)]);
    }
    let mut s = format!(
        "{rustc}, {}, opt-level {}, {}",
        var("PROFILE"),
        var("OPT_LEVEL"),
        var("TARGET")
    );
    let flags = std::env::var("CARGO_ENCODED_RUSTFLAGS").unwrap_or_default();
    if !flags.is_empty() {
        let hash = git_raw(&["hash-object", "--stdin"], Some(flags.as_bytes()))
            .map_or("unknown".to_string(), |h| {
                h.trim().chars().take(8).collect()
            });
        s += &format!(", rustflags {hash}");
    }
    s
}

/// The last commit that changed the code, abbreviated as HEAD is; `None` in a shallow
/// clone, which cannot see it.
fn last_code_commit() -> Option<String> {
    if git(&["rev-parse", "--is-shallow-repository"]).as_deref() == Some("true") {
        return None;
    }
    // Plumbing (rev-list, not log): no user setting such as log.showSignature prints into it.
    git(&with_code(&["rev-list", "-1", "HEAD"]))
        .filter(|k| !k.is_empty())
        .and_then(|k| git(&["rev-parse", "--short=12", &k]))
}

fn main() {
    let source = match git(&["rev-parse", "--short=12", "HEAD"]) {
        None => "unknown".to_string(),
        Some(c) => match edits() {
            // Git could not list the files: taken as edited, without a hash.
            None => format!("{c}+changes"),
            Some(Some(h)) => format!("{c}+changes {h}"),
            Some(None) => match last_code_commit() {
                Some(k) if k != c => format!("{c}; code from {k}"),
                _ => c,
            },
        },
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
