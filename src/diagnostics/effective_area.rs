//! Effective pore area (paper §3.3, Fig. 16): the fraction of the membrane's area through
//! which a pore is still seen open when the retained particles are projected along x onto
//! the pore openings. The paper binarized pictures of the two faces after its backwash and
//! found 0.318 of the membrane open against the porosity 0.441 of the clean dm = 3d
//! membrane.
//!
//! Each retained particle (regions::Region) covers a disc of its radius about its (y, z)
//! in the periodic section. Three fractions of the section's area Ly Lz:
//! - `feed_side`: the openings less the discs of the feed-side deposit (Fig. 16a);
//! - `permeate_side`: less those of the exit deposit (Fig. 16b);
//! - `through`: less those of every retained particle (feed side, pores, exit): the area
//!   a line of sight along x passes without meeting a particle.
//!
//! Counted on square pixels, [`PIXELS_PER_RADIUS`] to a pore radius, by their centres: the
//! error is below the pixels that an edge crosses, its length times the pixel's diagonal
//! (the unit test holds it to that bound).

use serde::{Deserialize, Serialize};

use super::regions::{regions, Region};
use crate::geometry::MembraneGeometry;
use crate::particles::Particle;

/// Pixels to a pore radius.
pub const PIXELS_PER_RADIUS: f64 = 64.0;

/// Open fractions of the membrane's area (module head).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct EffectiveArea {
    pub feed_side: f64,
    pub permeate_side: f64,
    pub through: f64,
}

/// The effective pore area of `membrane` with `particles` about it.
pub fn effective_area(particles: &[Particle], membrane: &MembraneGeometry) -> EffectiveArea {
    let [ly, lz] = membrane.section;
    if membrane.radius <= 0.0 {
        return EffectiveArea::default();
    }
    let s = membrane.radius / PIXELS_PER_RADIUS;
    let (ny, nz) = ((ly / s).ceil() as usize, (lz / s).ceil() as usize);
    let (sy, sz) = (ly / ny as f64, lz / nz as f64);
    // Bit 0: covered by the feed-side deposit; bit 1: by a pore's particles; bit 2: by the
    // exit deposit.
    let mut covered = vec![0u8; ny * nz];
    for (p, region) in particles.iter().zip(regions(particles, membrane)) {
        let bit = match region {
            Region::Deposit => 1,
            Region::Pore => 2,
            Region::ExitDeposit => 4,
            Region::Feed | Region::Permeate => continue,
        };
        let (y, z, a) = (p.position[1], p.position[2], p.radius);
        // Pixel centres (j + ½) s within a of the centre, wrapped periodically.
        let j0 = ((y - a) / sy - 0.5).ceil() as i64;
        let j1 = ((y + a) / sy - 0.5).floor() as i64;
        let k0 = ((z - a) / sz - 0.5).ceil() as i64;
        let k1 = ((z + a) / sz - 0.5).floor() as i64;
        for j in j0..=j1 {
            let dy = (j as f64 + 0.5) * sy - y;
            for k in k0..=k1 {
                let dz = (k as f64 + 0.5) * sz - z;
                if dy * dy + dz * dz < a * a {
                    let (jw, kw) = (j.rem_euclid(ny as i64), k.rem_euclid(nz as i64));
                    covered[jw as usize * nz + kw as usize] |= bit;
                }
            }
        }
    }
    let (mut feed, mut permeate, mut through) = (0usize, 0usize, 0usize);
    for j in 0..ny {
        for k in 0..nz {
            let o = membrane.pore_offset((j as f64 + 0.5) * sy, (k as f64 + 0.5) * sz);
            if o.r >= membrane.radius {
                continue;
            }
            let c = covered[j * nz + k];
            feed += usize::from(c & 1 == 0);
            permeate += usize::from(c & 4 == 0);
            through += usize::from(c == 0);
        }
    }
    let total = (ny * nz) as f64;
    EffectiveArea {
        feed_side: feed as f64 / total,
        permeate_side: permeate as f64 / total,
        through: through as f64 / total,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::existence::lens_area as lens;
    use std::f64::consts::PI;

    #[test]
    fn clean_membrane_is_its_porosity_and_particles_cover_their_discs() {
        // The demo's membrane: one pore of radius 150 nm in a 400 nm section, faces at
        // 600 and 1000 nm; particles of radius 50 nm.
        let (r, a, l) = (150e-9, 50e-9, 400e-9);
        let m = MembraneGeometry::new(600e-9, 1000e-9, r, [1, 1], [l, l]);
        let area = l * l;
        // The pixels an edge crosses bound the error: its length × the pixel's diagonal.
        let pixel = r / PIXELS_PER_RADIUS * 2f64.sqrt();
        let clean = effective_area(&[], &m);
        let porosity = PI * r * r / area;
        assert!((clean.through - porosity).abs() < 2.0 * PI * r * pixel / area);
        assert_eq!(clean.feed_side, clean.through);

        let at = |x: f64, y: f64, z: f64| Particle::new(0, a, 1.0, [x, y, z], [0.0; 3]);
        let c = 200e-9;
        // Over the pore's feed-side rim (its centre 120 nm off the axis, 41 nm before the
        // face: 0.8 nm from the rim circle): the lens. In the pore, on the axis: a whole
        // disc. A suspended one: nothing.
        let d = 120e-9;
        let ps = [
            at(600e-9 - 41e-9, c + d, c),
            at(800e-9, c, c),
            at(300e-9, c, c),
        ];
        let e = effective_area(&ps, &m);
        let tol = (2.0 * PI * (r + 2.0 * a)) * pixel / area;
        let feed = porosity - lens(r, a, d) / area;
        assert!((e.feed_side - feed).abs() < tol, "{e:?} {feed}");
        assert!((e.permeate_side - clean.permeate_side).abs() < 1e-12);
        // The two discs do not overlap (120 nm apart, radii 50): both are lost through.
        let through = porosity - (lens(r, a, d) + PI * a * a) / area;
        assert!((e.through - through).abs() < tol, "{e:?} {through}");

        // Across the periodic edge: a 2 × 2 array (axes at y, z = 200 and 600 nm in an
        // 800 nm section) and a particle of radius 120 nm on the permeate face at y = 0,
        // between two pores' axes 200 nm each side of it, one of them across the edge.
        let m4 = MembraneGeometry::new(600e-9, 1000e-9, r, [2, 2], [2.0 * l, 2.0 * l]);
        let big = 120e-9;
        let p = Particle::new(0, big, 1.0, [1000e-9 + big + 1e-9, 0.0, c], [0.0; 3]);
        let e4 = effective_area(&[p], &m4);
        let area4 = 4.0 * area;
        let clean4 = 4.0 * PI * r * r / area4;
        let open = clean4 - 2.0 * lens(r, big, 200e-9) / area4;
        let tol4 = 2.0 * (2.0 * PI * big) * pixel / area4;
        assert!((e4.permeate_side - open).abs() < tol4, "{e4:?} {open}");
        assert!((e4.feed_side - clean4).abs() < 8.0 * PI * r * pixel / area4);
    }
}
