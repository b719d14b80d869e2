//! Checkpoints (DESIGN.md §6 `checkpoint`): everything a run needs to continue as if it
//! had never stopped — the fluid's velocity and pressures and the noise's draw counter,
//! the particles with their contact springs and Verlet list, the feed, the counters and
//! accumulators of the diagnostics, and the lengths of `timeseries.csv` and
//! `particles.csv` at that moment (a resumed run cuts them back to those and rewrites
//! what came after). Serialised with postcard (compact binary serde: f64 bit patterns
//! round-trip exactly), written to `checkpoint.tmp`, synced, then renamed over
//! `checkpoint`: a kill at any moment leaves the previous checkpoint or the new one whole.

use std::io::Write;
use std::path::Path;

use anyhow::Context;
use serde::{Deserialize, Serialize};

use crate::fluid::FluidState;
use crate::particles::system::ParticleState;

use super::RunState;

/// Bumped whenever the layout changes: an old checkpoint is refused, not misread.
pub const FORMAT: u32 = 3;
pub const FILE: &str = "checkpoint";

/// The checkpoint kept from the end of stage `k` (0-based) of a run that went on past it,
/// for `foulsim branch --after-stage k`: the running `checkpoint` is replaced as the run
/// goes on, this one stays.
pub fn after_stage(k: usize) -> String {
    format!("{FILE}.after-stage-{k}")
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Checkpoint {
    pub format: u32,
    /// The fully resolved scenario, TOML.
    pub scenario: String,
    pub time: f64,
    pub steps: u64,
    pub fluid: FluidState,
    pub particles: Option<ParticleState>,
    pub passed: usize,
    pub washed_away: usize,
    pub run: RunState,
}

impl Checkpoint {
    /// Writes `dir/checkpoint` atomically.
    pub fn write(&self, dir: &Path) -> anyhow::Result<()> {
        let bytes = self.to_bytes()?;
        let tmp = dir.join(format!("{FILE}.tmp"));
        {
            let mut f = std::fs::File::create(&tmp)
                .with_context(|| format!("creating {}", tmp.display()))?;
            f.write_all(&bytes)?;
            f.sync_all()?;
        }
        std::fs::rename(&tmp, dir.join(FILE))
            .with_context(|| format!("renaming {} over {FILE}", tmp.display()))?;
        Ok(())
    }

    /// The bytes of the checkpoint file.
    pub fn to_bytes(&self) -> anyhow::Result<Vec<u8>> {
        postcard::to_allocvec(self).context("serialising the checkpoint")
    }

    /// Keeps a copy of `dir/checkpoint` as `dir/name` (through a temporary file and a
    /// rename, as the checkpoint itself).
    pub fn keep_as(dir: &Path, name: &str) -> anyhow::Result<()> {
        let tmp = dir.join(format!("{name}.tmp"));
        std::fs::copy(dir.join(FILE), &tmp)
            .with_context(|| format!("copying {FILE} to {}", tmp.display()))?;
        std::fs::File::open(&tmp)?.sync_all()?;
        std::fs::rename(&tmp, dir.join(name))
            .with_context(|| format!("renaming {} over {name}", tmp.display()))?;
        Ok(())
    }

    /// Reads `dir/checkpoint`; `None` when there is none.
    pub fn read(dir: &Path) -> anyhow::Result<Option<Checkpoint>> {
        Self::read_file(&dir.join(FILE))
    }

    /// Reads a checkpoint file (`checkpoint`, or a stage's end, [`after_stage`]); `None`
    /// when there is none.
    pub fn read_file(path: &Path) -> anyhow::Result<Option<Checkpoint>> {
        let path = path.to_path_buf();
        let bytes = match std::fs::read(&path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
        };
        // The format number leads the file (`Checkpoint::format`): an older layout is named
        // as such rather than reported as whatever its first unreadable field happens to
        // be, and a file whose number is this one's decodes as this layout or not at all.
        if let Ok((format, _)) = postcard::take_from_bytes::<u32>(&bytes) {
            anyhow::ensure!(
                format == FORMAT,
                "{} has format {format}, this foulsim reads {FORMAT}",
                path.display()
            );
        }
        let c: Checkpoint = postcard::from_bytes(&bytes).with_context(|| {
            format!(
                "{} is not a foulsim checkpoint of format {FORMAT}",
                path.display()
            )
        })?;
        Ok(Some(c))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A checkpoint of another layout is named by its format number, whatever follows it.
    #[test]
    fn an_older_format_is_named_as_such() {
        let dir = std::env::temp_dir().join(format!("foulsim-ckpt-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut bytes = postcard::to_allocvec(&(FORMAT - 1)).unwrap();
        bytes.extend([0xff, 0x07, 0x42]);
        std::fs::write(dir.join(FILE), &bytes).unwrap();
        let err = format!("{:#}", Checkpoint::read(&dir).unwrap_err());
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(
            err.contains(&format!(
                "has format {}, this foulsim reads {FORMAT}",
                FORMAT - 1
            )),
            "{err}"
        );
    }
}
