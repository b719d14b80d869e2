//! Particle counts by region (DESIGN.md §5). A particle is *attached* when it lies within
//! [`ATTACHED_GAP`] of the membrane's surface, or of a particle that is attached (a chain
//! of near-contacts to the membrane or to a particle in a pore, found by a breadth-first
//! search). With the membrane's faces at x0 (feed) and x1 (permeate), a particle whose
//! centre lies
//! - at x0 ≤ x ≤ x1 is in a pore;
//! - at x < x0 is in the feed-side deposit when attached, otherwise in the feed;
//! - at x > x1 is in the exit deposit (on the permeate face, around the pore exits) when
//!   attached, otherwise on the permeate side (suspended, on its way out).

use serde::{Deserialize, Serialize};

use crate::geometry::MembraneGeometry;
use crate::particles::neighbours::separation;
use crate::particles::Particle;
use crate::vec3::norm;

/// Surface gap below which two bodies count as touching for the deposit, m: 5 nm, a tenth
/// of the radius and a sixth of the Debye length, inside the range where the contact and
/// DLVO forces hold a deposited particle.
pub const ATTACHED_GAP: f64 = 5e-9;

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RegionCounts {
    pub feed: usize,
    pub deposit: usize,
    pub pore: usize,
    pub permeate: usize,
    pub exit_deposit: usize,
}

/// Where a particle is (the rule of the module's head).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Region {
    Feed,
    Deposit,
    Pore,
    Permeate,
    ExitDeposit,
}

/// The region of each particle, in order.
pub fn regions(particles: &[Particle], membrane: &MembraneGeometry) -> Vec<Region> {
    let n = particles.len();
    let mut attached = vec![false; n];
    let mut queue = Vec::new();
    for (i, p) in particles.iter().enumerate() {
        // Pore particles seed the search too: a plug in a pore holds the feed-side
        // particles that rest on it.
        let gap = -membrane.signed_distance(p.position) - p.radius;
        let in_pore = (membrane.x0..=membrane.x1).contains(&p.position[0]);
        if gap < ATTACHED_GAP || in_pore {
            attached[i] = true;
            queue.push(i);
        }
    }
    while let Some(i) = queue.pop() {
        for j in 0..n {
            if attached[j] {
                continue;
            }
            let (a, b) = (&particles[i], &particles[j]);
            let gap =
                norm(separation(a.position, b.position, membrane.section)) - a.radius - b.radius;
            if gap < ATTACHED_GAP {
                attached[j] = true;
                queue.push(j);
            }
        }
    }
    particles
        .iter()
        .zip(&attached)
        .map(|(p, &att)| {
            let x = p.position[0];
            match (x > membrane.x1, x >= membrane.x0, att) {
                (true, _, true) => Region::ExitDeposit,
                (true, _, false) => Region::Permeate,
                (false, true, _) => Region::Pore,
                (false, false, true) => Region::Deposit,
                (false, false, false) => Region::Feed,
            }
        })
        .collect()
}

/// Counts the particles by region.
pub fn region_counts(particles: &[Particle], membrane: &MembraneGeometry) -> RegionCounts {
    let mut c = RegionCounts::default();
    for r in regions(particles, membrane) {
        match r {
            Region::Feed => c.feed += 1,
            Region::Deposit => c.deposit += 1,
            Region::Pore => c.pore += 1,
            Region::Permeate => c.permeate += 1,
            Region::ExitDeposit => c.exit_deposit += 1,
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_on_the_membrane_is_deposit_free_particle_is_feed() {
        let m = MembraneGeometry::new(600e-9, 1000e-9, 150e-9, [2, 2], [800e-9, 800e-9]);
        let a = 50e-9;
        let at = |x: f64, y: f64| Particle::new(0, a, 1.0, [x, y, 0.0], [0.0; 3]);
        let ps = vec![
            at(600e-9 - a - 1e-9, 0.0),       // on the face, off the pores
            at(600e-9 - 3.0 * a - 3e-9, 0.0), // resting on it
            at(300e-9, 0.0),                  // free
            at(800e-9, 200e-9),               // in the slab
            at(1200e-9, 200e-9),              // permeate
            at(1000e-9 + a + 2e-9, 0.0),      // on the permeate face
        ];
        let c = region_counts(&ps, &m);
        assert_eq!(
            c,
            RegionCounts {
                feed: 1,
                deposit: 2,
                pore: 1,
                permeate: 1,
                exit_deposit: 1
            }
        );
    }
}
