//! The fluid fields as a VTK snapshot: velocity (face values averaged to cell centres),
//! pressure perturbation p, total pressure relative to the permeate face p + D (x − Lx),
//! and the solid fraction φ at the cell centres.

use std::path::Path;

use crate::geometry::smoothed_profile;
use crate::grid::Location;
use crate::model::Model;
use crate::output::vtk::{to_vtk_order, write_image_data, CellArray};

/// The membrane's solid fraction φ at the cell centres, in VTK order.
fn membrane_phi(model: &Model) -> Vec<f32> {
    let g = &model.fluid.grid;
    let xi = model.setup.interface_width();
    to_vtk_order(
        g,
        |i, j, k| {
            let s = model
                .membrane
                .signed_distance(g.position(Location::Center, i, j, k));
            [smoothed_profile(s, xi) as f32, 0.0, 0.0]
        },
        1,
    )
}

/// Writes the membrane alone (its φ, `membrane_phi`) to `path`: the static part of a
/// run's `run.pvd`.
pub fn write_membrane(model: &Model, path: &Path) -> std::io::Result<()> {
    write_image_data(
        path,
        &model.fluid.grid,
        &[CellArray {
            name: "membrane_phi",
            components: 1,
            values: membrane_phi(model),
        }],
    )
}

/// Writes the model's fields at the given pressure factor to `path`.
pub fn write_fields(model: &Model, pressure_factor: f64, path: &Path) -> std::io::Result<()> {
    let g = &model.fluid.grid;
    let vel = &model.fluid.velocity;
    let (ny, nz) = (g.ny, g.nz);
    let id = |i: usize, j: usize, k: usize| g.index(i, j, k);
    let velocity = to_vtk_order(
        g,
        |i, j, k| {
            let jp = (j + 1) % ny;
            let kp = (k + 1) % nz;
            [
                (0.5 * (vel.u[id(i, j, k)] + vel.u[id(i + 1, j, k)])) as f32,
                (0.5 * (vel.v[id(i, j, k)] + vel.v[id(i, jp, k)])) as f32,
                (0.5 * (vel.w[id(i, j, k)] + vel.w[id(i, j, kp)])) as f32,
            ]
        },
        3,
    );
    let p = &model.fluid.pressure;
    let pressure = to_vtk_order(g, |i, j, k| [p[id(i, j, k)] as f32, 0.0, 0.0], 1);
    let d = model.setup.scenario.drive.pressure_gradient * pressure_factor;
    let lx = g.lengths()[0];
    let total = to_vtk_order(
        g,
        |i, j, k| {
            let x = g.position(Location::Center, i, j, k)[0];
            [(p[id(i, j, k)] + d * (x - lx)) as f32, 0.0, 0.0]
        },
        1,
    );
    let phi = membrane_phi(model);
    write_image_data(
        path,
        g,
        &[
            CellArray {
                name: "velocity",
                components: 3,
                values: velocity,
            },
            CellArray {
                name: "pressure",
                components: 1,
                values: pressure,
            },
            CellArray {
                name: "pressure_total",
                components: 1,
                values: total,
            },
            CellArray {
                name: "phi",
                components: 1,
                values: phi,
            },
        ],
    )
}
