//! What a run writes (DESIGN.md §6): `scenario.toml`, `timeseries.csv`, `summary.json`,
//! VTK snapshots of the fields with a `.pvd` collection; the particles (`particles.csv`,
//! `.vtp` points); PNG plots; which build made the run ([`provenance`]).

pub mod fields;
pub mod particles;
pub mod plot;
pub mod provenance;
pub mod timeseries;
pub mod vtk;

/// Whether the output file `path` is there. Unlike `Path::exists`, an error in finding
/// out (a permission, a failing disk) is an error naming the file, not "missing": a
/// collection or a branch would otherwise leave the file out without a word.
pub fn is_present(path: &std::path::Path) -> anyhow::Result<bool> {
    use anyhow::Context;
    path.try_exists()
        .with_context(|| format!("finding out whether {} exists", path.display()))
}
