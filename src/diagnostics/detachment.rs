//! What a backwash lifts, contact by contact: the particles touching the membrane at a
//! stage's start (a surface gap below [`ATTACHED_GAP`], as the deposit counts use), by
//! the surface they touch, and where each of them is at the stage's end. A particle
//! touches
//! - the feed face when its centre lies at x < x0 (the entrance rim included),
//! - a pore's wall when x0 ≤ x ≤ x1,
//! - the permeate face when x > x1 (the exit rim included).
//!
//! At the end each is on the same surface (`kept`), on another one, touching none but
//! still in the box, in the suspension or on other particles only (`detached`), or out
//! of it (`gone`: washed away at the feed end,
//! or passed at the permeate end). The paper leaves particles on both faces after its
//! backwash and none in the pores (§3.3); which surfaces hold their particles is what
//! decides the existence and the effective pore area after it.

use serde::{Deserialize, Serialize};

use super::regions::ATTACHED_GAP;
use crate::geometry::MembraneGeometry;
use crate::particles::Particle;

/// The membrane's surfaces, as the module's head divides them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Surface {
    FeedFace,
    PoreWall,
    PermeateFace,
}

/// The particles touching one surface at the start, and where they are at the end.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SurfaceFate {
    pub touching: usize,
    /// Touching the same surface at the end.
    pub kept: usize,
    pub to_feed_face: usize,
    pub to_pore_wall: usize,
    pub to_permeate_face: usize,
    /// Touching no membrane surface, still in the box: in the suspension, or resting on
    /// other particles only.
    pub detached: usize,
    /// Out of the box (washed away or passed).
    pub gone: usize,
}

/// The particles touching each surface at a stage's start, and their fates at its end.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Detachment {
    pub feed_face: SurfaceFate,
    pub pore_wall: SurfaceFate,
    pub permeate_face: SurfaceFate,
}

fn touched(p: &Particle, m: &MembraneGeometry) -> Option<Surface> {
    let gap = -m.signed_distance(p.position) - p.radius;
    (gap < ATTACHED_GAP).then(|| {
        let x = p.position[0];
        if x < m.x0 {
            Surface::FeedFace
        } else if x <= m.x1 {
            Surface::PoreWall
        } else {
            Surface::PermeateFace
        }
    })
}

/// The fates over a stage of the particles touching the membrane at its start (`start`)
/// by the end (`end`), matched by id.
pub fn detachment(start: &[Particle], end: &[Particle], m: &MembraneGeometry) -> Detachment {
    let mut d = Detachment::default();
    for p in start {
        let Some(from) = touched(p, m) else { continue };
        let fate = match from {
            Surface::FeedFace => &mut d.feed_face,
            Surface::PoreWall => &mut d.pore_wall,
            Surface::PermeateFace => &mut d.permeate_face,
        };
        fate.touching += 1;
        match end.iter().find(|q| q.id == p.id) {
            None => fate.gone += 1,
            Some(q) => match touched(q, m) {
                None => fate.detached += 1,
                Some(to) if to == from => fate.kept += 1,
                Some(Surface::FeedFace) => fate.to_feed_face += 1,
                Some(Surface::PoreWall) => fate.to_pore_wall += 1,
                Some(Surface::PermeateFace) => fate.to_permeate_face += 1,
            },
        }
    }
    d
}

impl SurfaceFate {
    /// "13: 0 kept, 3 to the feed face, 1 detached, 9 gone" (the non-zero moves only).
    pub fn describe(&self) -> String {
        let moves = [
            (self.to_feed_face, "to the feed face"),
            (self.to_pore_wall, "to a pore wall"),
            (self.to_permeate_face, "to the permeate face"),
            (self.detached, "detached"),
            (self.gone, "gone"),
        ];
        let mut parts = vec![format!("{} kept", self.kept)];
        parts.extend(
            moves
                .iter()
                .filter(|(n, _)| *n > 0)
                .map(|(n, what)| format!("{n} {what}")),
        );
        format!("{}: {}", self.touching, parts.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: f64 = 0.05e-6;

    fn particle(id: u64, position: [f64; 3]) -> Particle {
        Particle::new(id, A, 3970.0, position, [0.0; 3])
    }

    /// The membrane of the d/9 runs: faces at 0.6 and 1.0 µm, one pore of radius 0.15 µm
    /// on the axis y = z = 0.2 µm of a 0.4 µm section.
    fn membrane() -> MembraneGeometry {
        MembraneGeometry::new(0.6e-6, 1.0e-6, 0.15e-6, [1, 1], [0.4e-6, 0.4e-6])
    }

    #[test]
    fn each_touching_particle_is_counted_by_its_surface_and_its_fate() {
        let m = membrane();
        let touch = 1e-9; // a gap of 1 nm, inside ATTACHED_GAP
        let start = [
            // On the feed face beside the pore, 0.2 µm off its axis (its radius 0.15).
            particle(1, [0.6e-6 - A - touch, 0.2e-6, 0.0]),
            // On a pore's wall.
            particle(2, [0.8e-6, 0.2e-6 + 0.15e-6 - A - touch, 0.2e-6]),
            // On the permeate face beside the exit.
            particle(3, [1.0e-6 + A + touch, 0.2e-6, 0.38e-6]),
            // Suspended in the feed: not counted.
            particle(4, [0.3e-6, 0.2e-6, 0.2e-6]),
            // On a pore's wall.
            particle(5, [0.7e-6, 0.2e-6, 0.2e-6 - 0.15e-6 + A + touch]),
            // On a pore's wall, and on the feed face.
            particle(6, [0.9e-6, 0.2e-6, 0.2e-6 + 0.15e-6 - A - touch]),
            particle(7, [0.6e-6 - A - touch, 0.02e-6, 0.2e-6]),
        ];
        let end = [
            particle(1, [0.6e-6 - A - touch, 0.25e-6, 0.0]),
            particle(2, [0.6e-6 - A - touch, 0.2e-6, 0.02e-6]),
            particle(4, [0.2e-6, 0.2e-6, 0.2e-6]),
            particle(5, [0.4e-6, 0.2e-6, 0.2e-6]),
            // To the permeate face, and into the pore onto its wall.
            particle(6, [1.0e-6 + A + touch, 0.2e-6, 0.38e-6]),
            particle(7, [0.65e-6, 0.2e-6 - 0.15e-6 + A + touch, 0.2e-6]),
        ];
        let d = detachment(&start, &end, &m);
        let fate = |touching, kept, to_feed_face, detached, gone| SurfaceFate {
            touching,
            kept,
            to_feed_face,
            detached,
            gone,
            ..SurfaceFate::default()
        };
        let feed_face = SurfaceFate {
            to_pore_wall: 1,
            ..fate(2, 1, 0, 0, 0)
        };
        let pore_wall = SurfaceFate {
            to_permeate_face: 1,
            ..fate(3, 0, 1, 1, 0)
        };
        assert_eq!(d.feed_face, feed_face);
        assert_eq!(d.pore_wall, pore_wall);
        assert_eq!(d.permeate_face, fate(1, 0, 0, 0, 1));
        assert_eq!(
            d.pore_wall.describe(),
            "3: 0 kept, 1 to the feed face, 1 to the permeate face, 1 detached"
        );
        // A box emptied by the end (no `particles.csv` row then): every one gone.
        let gone = detachment(&start, &[], &m);
        assert_eq!(gone.pore_wall, fate(3, 0, 0, 0, 3));
    }
}
