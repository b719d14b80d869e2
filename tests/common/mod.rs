//! Helpers shared by the integration tests that drive the `foulsim` binary.
#![allow(dead_code)] // each test crate uses its own subset

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A test's scratch directory: removed when it goes out of scope, kept (and named on
/// stderr) when that happens in a failing test, for a look at what the run left. A helper
/// that makes its own returns it with its numbers, so that it lives to the test's end.
pub struct ScratchDir(PathBuf);

impl Drop for ScratchDir {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("kept for inspection: {}", self.0.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

impl std::ops::Deref for ScratchDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for ScratchDir {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<OsStr> for ScratchDir {
    fn as_ref(&self) -> &OsStr {
        self.0.as_os_str()
    }
}

/// An empty scratch directory for one test, not yet created. Its name carries the process
/// id, so a directory kept by a failed run stays until removed by hand (or until the id
/// comes round again).
pub fn fresh_dir(tag: &str) -> ScratchDir {
    let dir = std::env::temp_dir().join(format!("foulsim-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    ScratchDir(dir)
}

/// `foulsim args… --out dir`, without judging the outcome.
pub fn foulsim(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_foulsim"))
        .args(args)
        .arg("--out")
        .arg(dir)
        .output()
        .unwrap()
}

/// `foulsim args… --out dir`, which must succeed.
pub fn foulsim_ok(args: &[&str], dir: &Path) -> Output {
    let out = foulsim(args, dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// `foulsim args…` (no `--out`: `resume`, `branch`, `report`), which must succeed.
pub fn foulsim_succeeds(args: &[&OsStr]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_foulsim"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// `foulsim args… --out dir`, which must fail: its stderr.
pub fn foulsim_fails(args: &[&str], dir: &Path) -> String {
    let out = foulsim(args, dir);
    assert!(!out.status.success(), "expected {args:?} to fail");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A short clean dm = 3d run at d/4 (64 × 32 × 32) with two particles and two snapshots.
pub const TWO_PARTICLE_RUN: &[&str] = &[
    "run",
    "clean-dm3",
    "--set",
    "numerics.cells_per_diameter=4",
    "--set",
    "stage.0.duration=2e-8",
    "--set",
    "output.snapshot_every=1e-8",
    "--set",
    "particles.initial=[{position=[3e-7,2.3e-7,2.1e-7]},{position=[3e-7,6e-7,6e-7],velocity=[0.1,0,0]}]",
];
