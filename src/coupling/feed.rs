//! The feed (DESIGN.md §2 "Feed"): during a stage with `feed = true`, spheres are born at
//! random (y, z) near the feed face at the rate that keeps the incoming suspension at
//! `particles.concentration`, `c_v Q(t) / V_p` per second with `Q = J L_y L_z`; the
//! fractional remainder is carried to the next step, so the number born over a run is the
//! integral of that rate to within one particle.
//!
//! A newborn's centre sits a radius plus one interface width ξ from the feed face (its
//! smoothed profile then lies inside the domain, and it is a radius clear of the feed
//! end's removal), moving with the inflow, (J, 0, 0). (y, z) is drawn until it is clear of
//! every particle by 1 nm; a birth that finds no room within [`ATTEMPTS`] draws waits in
//! the remainder for the next step. The random numbers of a step come from a stream keyed
//! by (seed, step), so a run resumed from a checkpoint is born the same particles.

use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use super::placement::is_clear;
use crate::config::Scenario;
use crate::fluid::random_stress::splitmix;
use crate::particles::system::sphere_volume;
use crate::particles::{Particle, ParticleSystem};

/// (y, z) draws per birth before it waits for the next step.
const ATTEMPTS: usize = 200;
/// Distinguishes the feed's streams from the random stress's.
const FEED_STREAM: u64 = 0xFEED;

/// The feed's running state (kept in checkpoints).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Feed {
    /// Particles owed but not yet born (fractional remainder and births that found no
    /// room).
    pub owed: f64,
    /// The id the next newborn takes.
    pub next_id: u64,
    /// Born so far.
    pub born: u64,
}

impl Feed {
    /// A feed whose newborns take ids from `next_id` (after the initial particles').
    pub fn new(next_id: u64) -> Self {
        Feed {
            next_id,
            ..Feed::default()
        }
    }

    /// Births of one step of `dt` at flux `flux` (m/s; none while it is not positive),
    /// at fluid step number `step`. Returns how many were born.
    pub fn step(
        &mut self,
        s: &Scenario,
        system: &mut ParticleSystem,
        flux: f64,
        dt: f64,
        step: u64,
        interface_width: f64,
    ) -> usize {
        let p = &s.particles;
        let [_, ly, lz] = s.domain.length;
        let a = 0.5 * p.diameter;
        if flux > 0.0 && p.concentration > 0.0 {
            self.owed += p.concentration * flux * ly * lz * dt / sphere_volume(a);
        }
        let mut born = 0;
        if self.owed < 1.0 {
            return born;
        }
        let x = a + interface_width;
        let mut rng =
            rand_pcg::Pcg64Mcg::seed_from_u64(splitmix(splitmix(s.seed ^ FEED_STREAM) ^ step));
        while self.owed >= 1.0 {
            let mut placed = false;
            for _ in 0..ATTEMPTS {
                let c = [x, ly * rng.random::<f64>(), lz * rng.random::<f64>()];
                if is_clear(c, a, &system.particles, [ly, lz]) {
                    system.add(Particle::new(
                        self.next_id,
                        a,
                        p.density,
                        c,
                        [flux, 0.0, 0.0],
                    ));
                    self.next_id += 1;
                    placed = true;
                    break;
                }
            }
            if !placed {
                break;
            }
            self.owed -= 1.0;
            self.born += 1;
            born += 1;
        }
        born
    }
}
