//! Permeate flux J: the flow rate through the membrane's mid-plane over the section Ly·Lz,
//! and each pore's own flux: the flow through its lattice cell over that cell's area
//! (paper Fig. 2; the lattice cell includes whatever leaks through the solid's interface).
//! By incompressibility every x-plane carries the same total flow to round-off.

use crate::geometry::MembraneGeometry;
use crate::grid::{Grid, Location};

pub struct FluxProbe {
    /// x-face plane index nearest the membrane's mid-plane.
    pub plane: usize,
    /// Pore of each point of the plane.
    pore_of_point: Vec<usize>,
    pores: usize,
    /// Area of the section Ly·Lz, m².
    pub area: f64,
}

impl FluxProbe {
    pub fn new(g: &Grid, membrane: &MembraneGeometry) -> Self {
        let xm = 0.5 * (membrane.x0 + membrane.x1);
        let plane = ((xm / g.h).round() as usize).min(g.nx);
        let mut pore_of_point = Vec::with_capacity(g.plane_len());
        for j in 0..g.ny {
            for k in 0..g.nz {
                let p = g.position(Location::FaceX, plane, j, k);
                pore_of_point.push(membrane.pore_offset(p[1], p[2]).pore);
            }
        }
        let [_, ly, lz] = g.lengths();
        FluxProbe {
            plane,
            pore_of_point,
            pores: membrane.pore_count(),
            area: ly * lz,
        }
    }

    /// (total flux, flux of each pore), m/s, from the x-face velocity u.
    pub fn measure(&self, g: &Grid, u: &[f64]) -> (f64, Vec<f64>) {
        let plane = &u[self.plane * g.plane_len()..(self.plane + 1) * g.plane_len()];
        let mut per_pore = vec![0.0; self.pores];
        for (v, &p) in plane.iter().zip(&self.pore_of_point) {
            per_pore[p] += v;
        }
        let cell_area = g.h * g.h;
        let share = self.area / self.pores as f64;
        let total = per_pore.iter().sum::<f64>() * cell_area / self.area;
        per_pore.iter_mut().for_each(|q| *q *= cell_area / share);
        (total, per_pore)
    }

    /// Fraction of the mid-plane's flow carried where φ > 1/2 (inside the solid): the
    /// leakage of the diffuse, once-per-step forced wall.
    pub fn solid_leakage(&self, g: &Grid, u: &[f64], phi_u: &[f64]) -> f64 {
        let range = self.plane * g.plane_len()..(self.plane + 1) * g.plane_len();
        let (u, phi) = (&u[range.clone()], &phi_u[range]);
        let total: f64 = u.iter().sum();
        let solid: f64 = u
            .iter()
            .zip(phi)
            .filter(|(_, &p)| p > 0.5)
            .map(|(v, _)| v)
            .sum();
        solid / total
    }

    /// Open fraction of the mid-plane as built: the mean of 1 − φ over it.
    pub fn porosity(&self, g: &Grid, phi_u: &[f64]) -> f64 {
        let plane = &phi_u[self.plane * g.plane_len()..(self.plane + 1) * g.plane_len()];
        plane.iter().map(|p| 1.0 - p).sum::<f64>() / plane.len() as f64
    }
}
