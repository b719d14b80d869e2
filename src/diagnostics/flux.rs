//! Permeate flux J: the flow rate through the membrane's mid-plane over the section Ly·Lz,
//! and each pore's own flux: the flow through its lattice cell over that cell's area
//! (paper Fig. 2; the lattice cell includes whatever leaks through the solid's interface).
//! By incompressibility every x-plane carries the same total flow to round-off.
//!
//! Also the inflow through the solid feed face: the mean u_x two cells inside the
//! membrane's feed face, more than two cells from any pore wall, over J. An impermeable
//! wall gives 0; a scheme whose forcing lets flow through the solid (the paper's pressure
//! scheme, docs/numerics.md) makes the face draw fluid, and with it particles, like a
//! permeable surface.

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
    /// x-face plane two cells inside the feed face, and its points away from the pores;
    /// None where the membrane is too thin or the pores leave no such point.
    face: Option<(usize, Vec<usize>)>,
}

/// x-face plane `plane` of an x-face array.
fn row<'a>(g: &Grid, a: &'a [f64], plane: usize) -> &'a [f64] {
    &a[plane * g.plane_len()..(plane + 1) * g.plane_len()]
}

impl FluxProbe {
    pub fn new(g: &Grid, membrane: &MembraneGeometry) -> Self {
        let xm = 0.5 * (membrane.x0 + membrane.x1);
        let plane = ((xm / g.h).round() as usize).min(g.nx);
        // A point's pore offset depends on (y, z) alone: one pass over the plane gives
        // each point's pore and the feed face's points away from the pore walls.
        let mut pore_of_point = Vec::with_capacity(g.plane_len());
        let mut away_from_pores = Vec::new();
        for j in 0..g.ny {
            for k in 0..g.nz {
                let p = g.position(Location::FaceX, plane, j, k);
                let o = membrane.pore_offset(p[1], p[2]);
                if o.r >= membrane.radius + 2.0 * g.h {
                    away_from_pores.push(pore_of_point.len());
                }
                pore_of_point.push(o.pore);
            }
        }
        let face_plane = (membrane.x0 / g.h).round() as usize + 2;
        let face_fits = face_plane <= g.nx && (face_plane as f64 + 1.0) * g.h <= membrane.x1;
        let [_, ly, lz] = g.lengths();
        FluxProbe {
            plane,
            pore_of_point,
            pores: membrane.pore_count(),
            area: ly * lz,
            face: (face_fits && !away_from_pores.is_empty())
                .then_some((face_plane, away_from_pores)),
        }
    }

    /// Mean u_x through the solid feed face away from the pores, over J at the same
    /// plane; NaN where there is no such face (module docs).
    pub fn face_inflow(&self, g: &Grid, u: &[f64]) -> f64 {
        let Some((plane, points)) = &self.face else {
            return f64::NAN;
        };
        let row = row(g, u, *plane);
        let j = row.iter().sum::<f64>() / row.len() as f64;
        let face = points.iter().map(|&i| row[i]).sum::<f64>() / points.len() as f64;
        face / j
    }

    /// (total flux, flux of each pore), m/s, from the x-face velocity u.
    pub fn measure(&self, g: &Grid, u: &[f64]) -> (f64, Vec<f64>) {
        let plane = row(g, u, self.plane);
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
        let (u, phi) = (row(g, u, self.plane), row(g, phi_u, self.plane));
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
        let plane = row(g, phi_u, self.plane);
        plane.iter().map(|p| 1.0 - p).sum::<f64>() / plane.len() as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plug flow of 1 m/s through the pore and `leak` m/s through the solid: the face
    /// inflow is the leak over the plane's mean, and an impermeable wall's is 0.
    #[test]
    fn face_inflow_is_the_solid_faces_share_of_the_flux() {
        let (h, n) = (0.1, 20);
        let g = Grid::new(40, n, n, h);
        let membrane = MembraneGeometry::new(1.5, 2.5, 0.5, [1, 1], [n as f64 * h; 2]);
        let probe = FluxProbe::new(&g, &membrane);
        let field = |leak: f64| -> Vec<f64> {
            let mut u = g.zeros(Location::FaceX);
            for i in 0..=g.nx {
                for j in 0..g.ny {
                    for k in 0..g.nz {
                        let p = g.position(Location::FaceX, i, j, k);
                        let r = membrane.pore_offset(p[1], p[2]).r;
                        u[g.index(i, j, k)] = if r < membrane.radius { 1.0 } else { leak };
                    }
                }
            }
            u
        };
        assert_eq!(probe.face_inflow(&g, &field(0.0)), 0.0);
        let u = field(0.25);
        let row = row(&g, &u, 17);
        let mean = row.iter().sum::<f64>() / row.len() as f64;
        approx::assert_relative_eq!(probe.face_inflow(&g, &u), 0.25 / mean, max_relative = 1e-12);
        // A membrane two cells thick has no plane two cells inside its face.
        let thin = MembraneGeometry::new(1.5, 1.7, 0.5, [1, 1], [n as f64 * h; 2]);
        assert!(FluxProbe::new(&g, &thin).face_inflow(&g, &u).is_nan());
    }
}
