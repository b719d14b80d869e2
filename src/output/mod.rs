//! What a run writes (DESIGN.md §6): `scenario.toml`, `timeseries.csv`, `summary.json`,
//! VTK snapshots of the fields with a `.pvd` collection; the particles (`particles.csv`,
//! `.vtp` points); PNG plots; which build made the run ([`provenance`]).

pub mod fields;
pub mod particles;
pub mod plot;
pub mod provenance;
pub mod timeseries;
pub mod vtk;
