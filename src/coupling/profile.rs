//! The particles' smoothed profiles on the staggered grid and what the smoothed-profile
//! method does with them (paper §2.1, DESIGN.md §2 "Coupling"):
//!
//! - φ_l = (1 + tanh((a − |r − X_l|)/ξ))/2 on every face within a + 5ξ of the centre
//!   (periodic in y and z; φ = 4.5e-5 there, set to 0 beyond: the membrane's 8ξ tail
//!   would make the shell ~2.5× the work for nothing): stored sparsely, so the cost is
//!   the particle's volume;
//! - the total φ = min(1, φ_membrane + Σ φ_l) and the rigid velocity field
//!   v_p = Σ φ_l (V_l + Ω_l × (r − X_l)) / (φ_membrane + Σ φ_l), written into the dense
//!   arrays of a [`RigidForcing`] (only the faces a particle touches are rewritten);
//! - the momentum the forcing `v ← v + φ (v_p − v)` takes from the fluid, shared out as
//!   w_l = φ_l φ / Σφ per face, so that the shares of all bodies add up to what the fluid
//!   lost (the membrane's share is its reaction).

use crate::fluid::RigidForcing;
use crate::geometry::smoothed_profile;
use crate::grid::{Grid, Location};
use crate::operators::Velocity;
use crate::particles::neighbours::separation;
use crate::particles::Particle;
use crate::vec3::{norm, V3, ZERO};
use rayon::prelude::*;

const LOCATIONS: [Location; 3] = [Location::FaceX, Location::FaceY, Location::FaceZ];
/// A particle's profile is kept within a + this × ξ of its centre.
pub const PARTICLE_PROFILE_REACH: f64 = 5.0;

/// How far from its centre a particle of `radius` keeps its profile, m.
pub fn profile_reach(radius: f64, xi: f64) -> f64 {
    radius + PARTICLE_PROFILE_REACH * xi
}

/// Whether a profile of `reach` (and a cell of spacing `h` either side) spans the periodic
/// length `period`: it would then meet its own image, and visit a face twice.
pub fn meets_own_image(reach: f64, h: f64, period: f64) -> bool {
    2.0 * reach + 2.0 * h > period
}

/// One face inside a particle's profile.
#[derive(Debug, Clone, Copy)]
struct Entry {
    component: u8,
    index: usize,
    phi: f64,
    /// r − X (minimum image), m.
    arm: V3,
    /// φ_l φ / Σφ: this particle's share of the forcing at the face.
    weight: f64,
    /// φ_l / Σφ: this particle's share of v_p at the face.
    share: f64,
}

/// The entries of component `c` in a list ordered by component.
fn component_entries(list: &[Entry], c: usize) -> &[Entry] {
    let c = c as u8;
    let lo = list.partition_point(|e| e.component < c);
    let hi = list.partition_point(|e| e.component <= c);
    &list[lo..hi]
}

/// Component `c` of the rigid velocity V + Ω × arm.
#[inline]
fn rigid_component(v: V3, omega: V3, arm: V3, c: usize) -> f64 {
    let (a, b) = ((c + 1) % 3, (c + 2) % 3);
    v[c] + (omega[a] * arm[b] - omega[b] * arm[a])
}

/// The faces of one particle's profile.
/// `list` is cleared and refilled (its buffer is reused from step to step).
fn profile_entries(g: &Grid, p: &Particle, xi: f64, period: [f64; 2], list: &mut Vec<Entry>) {
    let reach = profile_reach(p.radius, xi);
    // A row whose squared distance is surely past reach² is skipped before the exact
    // test r ≥ reach (the margin keeps rounding from dropping a face the test would keep).
    let skip = reach * reach * (1.0 + 1e-9);
    list.clear();
    let lx = g.lengths()[0];
    for (c, &loc) in LOCATIONS.iter().enumerate() {
        let planes = g.planes(loc);
        // Where this array's point (0, 0, 0) sits, in cells.
        let offset = g.position(loc, 0, 0, 0).map(|o| o / g.h);
        let range = |centre: f64, off: f64| {
            let lo = ((centre - reach) / g.h - off).floor() as i64;
            let hi = ((centre + reach) / g.h - off).ceil() as i64;
            lo..=hi
        };
        // Per axis: the wrapped index and the arm's component, r − X (minimum image).
        let xs: Vec<(usize, f64)> = range(p.position[0], offset[0])
            .filter_map(|ii| {
                // Periodic x wraps onto the distinct planes (the copied last u plane
                // excluded).
                let i = if g.periodic_x {
                    ii.rem_euclid(g.nx as i64)
                } else if ii < 0 || ii >= planes as i64 {
                    return None;
                } else {
                    ii
                } as usize;
                let mut dx = g.position(loc, i, 0, 0)[0] - p.position[0];
                if g.periodic_x {
                    dx -= lx * (dx / lx).round();
                }
                Some((i, dx))
            })
            .collect();
        let axis = |d: usize, n: usize| -> Vec<(usize, f64)> {
            range(p.position[d], offset[d])
                .map(|jj| {
                    let j = jj.rem_euclid(n as i64) as usize;
                    let mut at = [0, 0, 0];
                    at[d] = j;
                    let r = g.position(loc, at[0], at[1], at[2]);
                    (j, separation(r, p.position, period)[d])
                })
                .collect()
        };
        let (ys, zs) = (axis(1, g.ny), axis(2, g.nz));
        for &(i, dx) in &xs {
            for &(j, dy) in &ys {
                let dxy = dx * dx + dy * dy;
                if dxy > skip {
                    continue;
                }
                for &(k, dz) in &zs {
                    let arm = [dx, dy, dz];
                    let r = norm(arm);
                    if r >= reach {
                        continue;
                    }
                    let phi = smoothed_profile(p.radius - r, xi);
                    if phi > 0.0 {
                        list.push(Entry {
                            component: c as u8,
                            index: g.index(i, j, k),
                            phi,
                            arm,
                            weight: 0.0,
                            share: 0.0,
                        });
                    }
                }
            }
        }
    }
    // A reach wider than half the periodic section would visit a face twice.
    let shortest = if g.periodic_x {
        period[0].min(period[1]).min(g.lengths()[0])
    } else {
        period[0].min(period[1])
    };
    if meets_own_image(reach, g.h, shortest) {
        list.sort_by_key(|e| (e.component, e.index));
        list.dedup_by_key(|e| (e.component, e.index));
    }
}

/// The profiles of all particles and the faces they touch.
#[derive(Debug, Clone, Default)]
pub struct ParticleProfiles {
    entries: Vec<Vec<Entry>>,
    /// Unclipped φ_membrane + Σ φ_l on touched faces (dense; reset where touched).
    phi_sum: [Vec<f64>; 3],
    /// Per component, the faces the last build touched.
    touched: [Vec<usize>; 3],
}

impl ParticleProfiles {
    pub fn new(g: &Grid) -> Self {
        ParticleProfiles {
            entries: Vec::new(),
            phi_sum: [
                g.zeros(Location::FaceX),
                g.zeros(Location::FaceY),
                g.zeros(Location::FaceZ),
            ],
            touched: [Vec::new(), Vec::new(), Vec::new()],
        }
    }

    /// ∫ φ_l dV of particle `l` on the grid (its volume as the grid sees it), m³.
    pub fn volume(&self, g: &Grid, l: usize, component: usize) -> f64 {
        self.integral(g, l, component, |e| e.phi)
    }

    /// ∫ w_l dV over the faces of `component` (m³): the volume on which particle `l` takes
    /// its share of what the fluid was kept from (its volume as the grid sees it, shared
    /// where profiles overlap).
    pub fn share_volume(&self, g: &Grid, l: usize, component: usize) -> f64 {
        self.integral(g, l, component, |e| e.weight)
    }

    /// h³ Σ value(entry) over particle `l`'s faces of `component`.
    fn integral(&self, g: &Grid, l: usize, component: usize, value: fn(&Entry) -> f64) -> f64 {
        let h3 = g.h * g.h * g.h;
        self.entries[l]
            .iter()
            .filter(|e| usize::from(e.component) == component)
            .map(value)
            .sum::<f64>()
            * h3
    }

    /// Restores the membrane's forcing on the faces the last build touched, then builds
    /// the particles' profiles and writes φ and v_p into `forcing` (`membrane` holds the
    /// membrane's own φ; `forcing.rigid_velocity` must be allocated). The three velocity
    /// components are separate arrays and each list is ordered by component, so the
    /// scatters run one component per task.
    pub fn build(
        &mut self,
        g: &Grid,
        particles: &[Particle],
        xi: f64,
        membrane: &RigidForcing,
        forcing: &mut RigidForcing,
    ) {
        let [_, ly, lz] = g.lengths();
        self.entries.resize_with(particles.len(), Vec::new);
        self.entries
            .par_iter_mut()
            .zip(particles.par_iter())
            .for_each(|(list, p)| profile_entries(g, p, xi, [ly, lz], list));

        let entries = &self.entries;
        let vp = forcing
            .rigid_velocity
            .as_mut()
            .expect("a particle forcing carries a rigid velocity field")
            .components_mut();
        self.phi_sum
            .par_iter_mut()
            .zip(self.touched.par_iter_mut())
            .zip(forcing.phi.par_iter_mut().zip(vp))
            .enumerate()
            .for_each(|(c, ((sum, touched), (phi, vp)))| {
                // The last build's faces back to the membrane alone.
                let base = &membrane.phi[c];
                for &idx in touched.iter() {
                    phi[idx] = base[idx];
                    vp[idx] = 0.0;
                    sum[idx] = 0.0;
                }
                touched.clear();
                for list in entries {
                    for e in component_entries(list, c) {
                        if sum[e.index] == 0.0 {
                            sum[e.index] = base[e.index];
                            touched.push(e.index);
                        }
                        sum[e.index] += e.phi;
                    }
                }
                for &idx in touched.iter() {
                    phi[idx] = sum[idx].min(1.0);
                }
            });
        let phi_sum = &self.phi_sum;
        self.entries.par_iter_mut().for_each(|list| {
            for e in list.iter_mut() {
                let sum = phi_sum[usize::from(e.component)][e.index];
                e.share = e.phi / sum;
                e.weight = e.share * sum.min(1.0);
            }
        });
        self.set_rigid_velocity(particles, forcing);
    }

    /// Rewrites v_p for the particles' current V and Ω with the profiles as built.
    pub fn set_rigid_velocity(&self, particles: &[Particle], forcing: &mut RigidForcing) {
        let vp = forcing
            .rigid_velocity
            .as_mut()
            .expect("a particle forcing carries a rigid velocity field");
        let comps = vp.components_mut();
        comps
            .into_par_iter()
            .zip(self.touched.par_iter())
            .enumerate()
            .for_each(|(c, (vp, touched))| {
                for &idx in touched {
                    vp[idx] = 0.0;
                }
                for (p, list) in particles.iter().zip(&self.entries) {
                    for e in component_entries(list, c) {
                        let u = rigid_component(p.velocity, p.angular_velocity, e.arm, c);
                        vp[e.index] += e.share * u;
                    }
                }
            });
    }

    /// Adds to `acc[l]` the (momentum, angular momentum) per unit ρ h³ that the forcing
    /// would take from the fluid for particle l now: Σ w (v − v_p) and Σ w arm × (v − v_p).
    pub fn accumulate_exchange(
        &self,
        vel: &Velocity,
        forcing: &RigidForcing,
        acc: &mut [(V3, V3)],
    ) {
        let vp = forcing
            .rigid_velocity
            .as_ref()
            .expect("a particle forcing carries a rigid velocity field");
        let (v, p) = (vel.components(), vp.components());
        self.accumulate(acc, |c, i| v[c][i] - p[c][i]);
    }

    /// Adds to `acc[l]` Σ w factor field (and its moment): the share of an acceleration
    /// field (times a time, per unit ρ h³) that the bodies' interiors were spared.
    pub fn accumulate_field(&self, field: &Velocity, factor: f64, acc: &mut [(V3, V3)]) {
        let f = field.components();
        self.accumulate(acc, |c, i| factor * f[c][i]);
    }

    /// Adds to `acc[l]` Σ w factor value (and its moment) for a `value` uniform in space:
    /// the share of a body acceleration (the drive) that the (1 − φ) weighting kept
    /// from the bodies' interiors.
    pub fn accumulate_uniform(&self, value: V3, factor: f64, acc: &mut [(V3, V3)]) {
        self.accumulate(acc, |c, _| factor * value[c]);
    }

    /// acc[l] += (Σ w value, Σ w arm × value) over particle l's faces, value(component,
    /// index) the component of a vector on that face.
    fn accumulate(&self, acc: &mut [(V3, V3)], value: impl Fn(usize, usize) -> f64 + Sync) {
        self.entries
            .par_iter()
            .zip(acc.par_iter_mut())
            .for_each(|(list, a)| {
                for e in list {
                    // m = w value e_c; arm × m has components a and b only.
                    let c = usize::from(e.component);
                    let (ca, cb) = ((c + 1) % 3, (c + 2) % 3);
                    let m = e.weight * value(c, e.index);
                    a.0[c] += m;
                    a.1[ca] += e.arm[cb] * m;
                    a.1[cb] -= e.arm[ca] * m;
                }
            });
    }

    /// Σ_faces w (ΔV + ΔΩ × arm) for particle `l`: the momentum per unit ρ h³ that the
    /// corrector gives the fluid inside the particle when its velocity changes by ΔV, ΔΩ
    /// (the term of the momentum balance that makes the particle's effective mass M − ρV).
    pub fn rigid_momentum(&self, l: usize, dv: V3, domega: V3) -> V3 {
        let mut m = ZERO;
        for e in &self.entries[l] {
            let c = usize::from(e.component);
            m[c] += e.weight * rigid_component(dv, domega, e.arm, c);
        }
        m
    }

    /// Faces in the profile of particle `l`.
    pub fn len(&self, l: usize) -> usize {
        self.entries[l].len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}
