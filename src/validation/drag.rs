//! `drag`: Stokes flow through a simple-cubic array of fixed spheres. One sphere is held
//! at the centre of a fully periodic box of side L (the array's unit cell), the fluid is
//! driven along x by a uniform body force, and the dimensionless drag
//! `K = F / (6π μ a U)` is compared with Hasimoto (1959) as extended by Sangani & Acrivos
//! (1982) ([`crate::references::simple_cubic_drag`]), which Zick & Homsy (1982) confirm.
//! F is the force the coupling gives the sphere (the momentum the forcing took from the
//! fluid plus the drive's share on the sphere's volume, the analogue of the mean pressure
//! gradient's); U is the superficial velocity, the mean of u over the whole box, sphere
//! included (where u is held at 0).
//!
//! The mean flow settles on the Darcy time ρk/μ (k = L³/(6πaK), ~1200 steps at L = 8d),
//! far slower than the flow around the sphere (L²/(4π²ν), ~40 steps). So every
//! [`REBALANCE_STEPS`] the drive is reset to the drag just measured (the force balance of
//! the steady state): the mean flow then stops drifting within a few resets. The run ends
//! when K changes by less than [`SETTLED`] over a reset and the drive balances the drag.

use super::{Options, Row};
use crate::config::{load_scenario, setup::Setup, Scenario};
use crate::coupling::profile::{meets_own_image, profile_reach};
use crate::coupling::Coupling;
use crate::fluid::{FluidSolver, RigidForcing};
use crate::grid::{Grid, Location};
use crate::particles::{Interactions, Motion, Particle, ParticleSystem, Terms};
use crate::references::simple_cubic_drag;
use crate::vec3::V3;

/// Steps between drive resets (and between the convergence checks).
pub const REBALANCE_STEPS: u64 = 20;
/// Relative change of the measured quantity over one check that counts as settled.
pub const SETTLED: f64 = 1e-5;
/// Steps allowed before giving up.
pub const MAX_STEPS: u64 = 4000;
/// Superficial velocity of the runs, m/s (particle Reynolds number 1e-4: Stokes flow).
pub const MEAN_VELOCITY: f64 = 1e-3;

/// A fully periodic cube with one held sphere at its centre, at the paper's fluid,
/// particle and numerics (`clean-dm3`), resolution `cpd` cells per diameter.
pub struct PeriodicBox {
    pub scenario: Scenario,
    pub fluid: FluidSolver,
    pub coupling: Coupling,
    pub bodies: RigidForcing,
    /// Side L, m.
    pub side: f64,
}

impl PeriodicBox {
    pub fn new(cpd: u32, box_diameters: f64) -> anyhow::Result<Self> {
        PeriodicBox::with_sets(cpd, box_diameters, &[])
    }

    /// As [`PeriodicBox::new`] with more scenario settings (`key=value`).
    pub fn with_sets(cpd: u32, box_diameters: f64, sets: &[String]) -> anyhow::Result<Self> {
        PeriodicBox::lattice(cpd, box_diameters, 1, sets)
    }

    /// `per_side`³ held spheres on a simple-cubic lattice of spacing `box_diameters`, in a
    /// periodic box `per_side` spacings wide. One sphere suffices for the array's drag as
    /// long as its profile does not reach its own image; in a smaller cell it would (the
    /// profile keeps the nearest image's φ only, where the neighbours' tails add up), so
    /// a dense array needs distinct neighbours.
    pub fn lattice(
        cpd: u32,
        box_diameters: f64,
        per_side: usize,
        sets: &[String],
    ) -> anyhow::Result<Self> {
        anyhow::ensure!(
            per_side >= 1,
            "a lattice needs at least one sphere per side"
        );
        // The spacing in whole cells, as asked to the nearest cell.
        let n = (box_diameters * f64::from(cpd)).round() as usize;
        anyhow::ensure!(
            n >= 4 && n.is_multiple_of(2),
            "--box {box_diameters} at --resolution {cpd} gives {n} cells per side: \
             expected an even count of at least 4"
        );
        let m = per_side as f64;
        let mut fractions = Vec::new();
        for i in 0..per_side {
            for j in 0..per_side {
                for k in 0..per_side {
                    fractions.push([i, j, k].map(|q| (q as f64 + 0.5) / m));
                }
            }
        }
        PeriodicBox::spheres(
            cpd,
            (n * per_side) as f64 / f64::from(cpd),
            &fractions,
            sets,
        )
    }

    /// Held spheres of the scenario's diameter at `fractions` of a periodic cube
    /// `side_diameters` diameters wide (each coordinate in [0, 1)). The side must be an
    /// even count of cells at `cpd`, so that the same arrangement is the same geometry on
    /// every grid.
    pub fn spheres(
        cpd: u32,
        side_diameters: f64,
        fractions: &[V3],
        sets: &[String],
    ) -> anyhow::Result<Self> {
        anyhow::ensure!(
            !fractions.is_empty(),
            "a periodic box needs at least one sphere"
        );
        let own = [format!("numerics.cells_per_diameter={cpd}")];
        let s = load_scenario("clean-dm3", &super::with_settings(sets, &own))?;
        let setup = Setup::new(s.clone());
        let d = s.particles.diameter;
        let exact = side_diameters * f64::from(cpd);
        let cells = exact.round() as usize;
        anyhow::ensure!(
            cells >= 4 && cells.is_multiple_of(2) && (exact - cells as f64).abs() < 1e-6,
            "a box of {side_diameters} diameters at {cpd} cells per diameter is {exact} cells \
             wide: expected a whole, even count of at least 4"
        );
        let h = setup.scales.h;
        let side = cells as f64 * h;
        let grid = Grid::periodic(cells, cells, cells, h);
        let params = setup.fluid_params();
        let spheres = fractions
            .iter()
            .enumerate()
            .map(|(id, f)| {
                let mut sphere = Particle::new(
                    id as u64,
                    0.5 * d,
                    s.particles.density,
                    f.map(|q| q * side),
                    [0.0; 3],
                );
                sphere.motion = Motion::Held;
                sphere
            })
            .collect();
        let mut interactions = Interactions::from_scenario(&s);
        interactions.terms = Terms::CONTACT_ONLY;
        let system = ParticleSystem::new(
            spheres,
            interactions,
            None,
            [side; 3],
            s.numerics.particle_integrator,
            s.numerics.particle_safety(),
        );
        let bodies = RigidForcing::none(&grid);
        let coupling = Coupling::new(&grid, system, &bodies, setup.interface_width());
        Ok(PeriodicBox {
            fluid: FluidSolver::new(grid, params),
            coupling,
            bodies,
            side,
            scenario: s,
        })
    }

    pub fn step(&mut self, accel_x: f64) {
        self.coupling.step(&mut self.fluid, &self.bodies, accel_x);
    }

    pub fn sphere(&self) -> &Particle {
        &self.coupling.system.particles[0]
    }

    pub fn sphere_mut(&mut self) -> &mut Particle {
        &mut self.coupling.system.particles[0]
    }

    /// Mean of u over the box (the distinct x-faces), m/s.
    pub fn mean_u(&self) -> f64 {
        let g = &self.fluid.grid;
        let len = g.distinct_planes(Location::FaceX) * g.plane_len();
        self.fluid.velocity.u[..len].iter().sum::<f64>() / len as f64
    }

    /// Σ (1 − φ) h³ over the distinct x-faces plus the spheres' shares ∫ w dV, m³: what a
    /// unit body acceleration drives, per unit density (the box's volume, as the shares
    /// add up to φ).
    pub fn driven_volume(&self) -> f64 {
        let g = &self.fluid.grid;
        let len = g.distinct_planes(Location::FaceX) * g.plane_len();
        let fluid: f64 = self.coupling.forcing.phi[0][..len]
            .iter()
            .map(|p| 1.0 - p)
            .sum();
        let spheres = self.coupling.system.particles.len();
        let shares: f64 = (0..spheres)
            .map(|l| self.coupling.profiles.share_volume(g, l, 0))
            .sum();
        fluid * g.h.powi(3) + shares
    }

    /// The spheres' mean force along x, N.
    pub fn mean_force_x(&self) -> f64 {
        let spheres = &self.coupling.system.particles;
        spheres.iter().map(|p| p.external_force[0]).sum::<f64>() / spheres.len() as f64
    }

    pub fn viscosity(&self) -> f64 {
        self.scenario.fluid.viscosity
    }
}

/// The measured array drag.
#[derive(Debug, Clone, Copy)]
pub struct ArrayDrag {
    /// K = F / (6πμaU).
    pub k: f64,
    /// Solid fraction (4/3)πa³/L³.
    pub concentration: f64,
    pub steps: u64,
    pub settled: bool,
}

/// Runs the array at `cpd` cells per diameter, box side `box_diameters` diameters: one
/// sphere in the unit cell, or the fewest per side whose box keeps each sphere's profile
/// off its own image ([`lattice_per_side`]).
pub fn array_drag(cpd: u32, box_diameters: f64, sets: &[String]) -> anyhow::Result<ArrayDrag> {
    let per_side = lattice_per_side(cpd, box_diameters, sets)?;
    lattice_drag(cpd, box_diameters, per_side, sets)
}

/// The fewest spheres per side (1 … 4) of a box in which no sphere's profile meets its own
/// periodic image ([`meets_own_image`], the profile's own test): where it would, the
/// profile keeps only the nearest image's φ.
pub fn lattice_per_side(cpd: u32, box_diameters: f64, sets: &[String]) -> anyhow::Result<usize> {
    let own = [format!("numerics.cells_per_diameter={cpd}")];
    let s = load_scenario("clean-dm3", &super::with_settings(sets, &own))?;
    let setup = Setup::new(s.clone());
    let h = setup.scales.h;
    let reach = profile_reach(0.5 * s.particles.diameter, setup.interface_width());
    // The unit cell as built: whole cells.
    let spacing = (box_diameters * f64::from(cpd)).round() * h;
    (1..=4)
        .find(|&m| !meets_own_image(reach, h, m as f64 * spacing))
        .ok_or_else(|| {
            anyhow::anyhow!(
                "--box {box_diameters}: expected a box side in particle diameters wide enough \
                 that a lattice of at most 4³ spheres keeps each profile off its own image \
                 (e.g. 4 or 8)"
            )
        })
}

/// As [`array_drag`] with `per_side`³ spheres (spacing `box_diameters`): K from their
/// mean force.
pub fn lattice_drag(
    cpd: u32,
    box_diameters: f64,
    per_side: usize,
    sets: &[String],
) -> anyhow::Result<ArrayDrag> {
    let mut b = PeriodicBox::lattice(cpd, box_diameters, per_side, sets)?;
    Ok(held_drag(&mut b))
}

/// K = F/(6πμaU) of the held spheres of a periodic box from their mean force, U the mean
/// of u over the box: the drive is reset to the measured drag every [`REBALANCE_STEPS`]
/// until K settles (module docs).
pub fn held_drag(b: &mut PeriodicBox) -> ArrayDrag {
    let a = b.sphere().radius;
    let rho = b.scenario.fluid.density;
    let stokes = 6.0 * std::f64::consts::PI * b.viscosity() * a;
    let spheres = b.coupling.system.particles.len() as f64;
    let volume = b.side.powi(3) / spheres;
    // Start from the uniform stream and the drive of an isolated sphere (K = 1): the
    // resets then find the array's balance.
    b.fluid
        .velocity
        .u
        .iter_mut()
        .for_each(|u| *u = MEAN_VELOCITY);
    // The drive acts on the fluid weighted by 1 − φ and on each sphere's share of the
    // rest: the momentum it puts in per unit acceleration is ρ (Σ (1 − φ) h³ + Σ ∫ w dV).
    b.step(0.0);
    let driven = rho * b.driven_volume();
    let mut accel = spheres * stokes * MEAN_VELOCITY / driven;
    let mut last_k = f64::NAN;
    let mut steps = 0;
    let mut settled = false;
    while steps < MAX_STEPS {
        for _ in 0..REBALANCE_STEPS {
            b.step(accel);
        }
        steps += REBALANCE_STEPS;
        let force = b.mean_force_x();
        let k = force / (stokes * b.mean_u());
        let total = force * spheres;
        let balance = total / (driven * accel) - 1.0;
        if ((k - last_k) / k).abs() < SETTLED && balance.abs() < 10.0 * SETTLED {
            settled = true;
            last_k = k;
            break;
        }
        last_k = k;
        accel = total / driven;
    }
    ArrayDrag {
        k: last_k,
        concentration: crate::particles::system::sphere_volume(a) / volume,
        steps,
        settled,
    }
}

/// The dense array's box side, diameters: L = 4d/3, c = 0.221, the gap between
/// neighbours d/3 (2, 3 and 4 cells at d/6, d/9, d/12). A deposit's packing (c ≈ 0.5) is
/// denser still; this is the densest box at which the Hasimoto/Sangani–Acrivos series is
/// still within 1 % of Zick & Homsy (0.8 % low at c = 0.216).
pub const DENSE_BOX: f64 = 4.0 / 3.0;
/// The resolutions (cells per diameter) the dense array is extrapolated from.
pub const DENSE_RESOLUTIONS: [u32; 3] = [6, 9, 12];

/// Richardson extrapolation with the observed order: K∞ and p of `K(h) = K∞ − C h^p`
/// through three points with h decreasing. None unless the three converge monotonically
/// with an order in [0.25, 8].
pub fn extrapolate(h: [f64; 3], k: [f64; 3]) -> Option<(f64, f64)> {
    let (d1, d2) = (k[1] - k[0], k[2] - k[1]);
    let finite = k.iter().chain(&h).all(|x| x.is_finite());
    let ordered = h[0] > h[1] && h[1] > h[2] && h[2] > 0.0;
    if !(finite && ordered) || d1 * d2 <= 0.0 {
        return None;
    }
    let ratio = d1 / d2;
    // (h0^p − h1^p)/(h1^p − h2^p) grows with p; bisect for the observed ratio.
    let f = |p: f64| (h[0].powf(p) - h[1].powf(p)) / (h[1].powf(p) - h[2].powf(p)) - ratio;
    let (mut lo, mut hi) = (0.25, 8.0);
    if f(lo) > 0.0 || f(hi) < 0.0 {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let p = 0.5 * (lo + hi);
    let c = d1 / (h[0].powf(p) - h[1].powf(p));
    Some((k[2] + c * h[2].powf(p), p))
}

/// K∞ and the order from three runs `(cpd, K)` with cpd increasing ([`extrapolate`] in
/// h = 1/cpd); None unless all settled.
pub fn extrapolate_runs(runs: &[(u32, ArrayDrag)]) -> Option<(f64, f64)> {
    if runs.len() != 3 || !runs.iter().all(|(_, r)| r.settled) {
        return None;
    }
    let h = [0, 1, 2].map(|i| 1.0 / f64::from(runs[i].0));
    extrapolate(h, [0, 1, 2].map(|i| runs[i].1.k))
}

/// The dense array at each of [`DENSE_RESOLUTIONS`].
pub fn dense_array_drags(sets: &[String]) -> anyhow::Result<Vec<(u32, ArrayDrag)>> {
    DENSE_RESOLUTIONS
        .iter()
        .map(|&cpd| Ok((cpd, array_drag(cpd, DENSE_BOX, sets)?)))
        .collect()
}

/// The box sides (diameters) of `drag` and `torque`: `--box L`, else 4d and 8d.
pub fn box_sides(options: &Options) -> Vec<f64> {
    match options.box_diameters {
        Some(l) => vec![l],
        None => vec![4.0, 8.0],
    }
}

/// Tolerance on K at 9 cells per diameter (the 5 %: the smoothed profile's
/// interface of one cell leaves the sphere's hydrodynamic radius uncertain by a few % of a).
const DRAG_TOLERANCE: f64 = 0.05;

pub fn run(options: &Options) -> anyhow::Result<Vec<Row>> {
    let cpd = options.resolution.unwrap_or(9);
    let boxes = box_sides(options);
    let mut rows = Vec::new();
    for &l in &boxes {
        let r = array_drag(cpd, l, &options.sets)?;
        rows.push(Row::new(
            "drag",
            format!(
                "K, SC array L = {l}d (c = {:.2e}), d/{cpd}{}",
                r.concentration,
                if r.settled { "" } else { " NOT SETTLED" }
            ),
            if r.settled { r.k } else { f64::NAN },
            simple_cubic_drag(r.concentration),
            DRAG_TOLERANCE,
            "Hasimoto/Sangani–Acrivos; interface of one cell",
        ));
    }
    if options.box_diameters.is_none() {
        // Convergence at L = 4d: the error at d/12 against the one at d/6.
        let coarse = array_drag(6, 4.0, &options.sets)?;
        let fine = array_drag(12, 4.0, &options.sets)?;
        let reference = simple_cubic_drag(coarse.concentration);
        let (e6, e12) = (coarse.k / reference - 1.0, fine.k / reference - 1.0);
        rows.push(Row::new(
            "drag",
            format!(
                "|K error| d/12 over d/6, L = 4d ({:+.2} % / {:+.2} %)",
                100.0 * e12,
                100.0 * e6
            ),
            (e12 / e6).abs(),
            0.0,
            1.0 - 1e-9,
            "converges with resolution: below 1",
        ));
        rows.extend(dense_rows(&dense_array_drags(&options.sets)?));
    }
    // At L = 4d whatever --box says: a dense box needs several spheres, whose positions
    // in their cells differ.
    let l = 4.0;
    let drags = subcell_drags(cpd, l, &options.sets)?;
    let (lo, hi) = k_range(&drags);
    rows.push(Row::new(
        "drag",
        format!("K spread, 6 sub-cell positions (K {lo:.5} … {hi:.5}), L = {l}d, d/{cpd}"),
        spread(&drags),
        0.0,
        SUBCELL_SPREAD_TOLERANCE,
        "the flow does not depend on where the array sits: the grid's ripple on a moving sphere",
    ));
    Ok(rows)
}

/// The dense array's rows: K at d/9 (its resolution error, large at this packing), and K
/// extrapolated from d/6, d/9 and d/12 with the observed order, against the series.
fn dense_rows(runs: &[(u32, ArrayDrag)]) -> Vec<Row> {
    let mut rows = Vec::new();
    let c = runs[0].1.concentration;
    let reference = simple_cubic_drag(c);
    let label = |r: &ArrayDrag| if r.settled { "" } else { " NOT SETTLED" };
    for (cpd, r) in runs.iter().filter(|(cpd, _)| *cpd == 9) {
        rows.push(Row::new(
            "drag",
            format!(
                "K, dense SC array L = 4d/3 (c = {c:.3}), d/{cpd}{}",
                label(r)
            ),
            if r.settled { r.k } else { f64::NAN },
            reference,
            DENSE_TOLERANCE,
            "gaps of 3 cells: the error goes as h² (next row); a deposit is denser still",
        ));
    }
    let (k_inf, order) = extrapolate_runs(runs).unwrap_or((f64::NAN, f64::NAN));
    let errors: Vec<String> = runs
        .iter()
        .map(|(cpd, r)| format!("d/{cpd} {:+.1} %", 100.0 * (r.k / reference - 1.0)))
        .collect();
    rows.push(Row::new(
        "drag",
        format!(
            "K, dense array extrapolated (order {order:.2}; {})",
            errors.join(", ")
        ),
        k_inf,
        reference,
        EXTRAPOLATED_TOLERANCE,
        "series 0.8 % below Zick & Homsy at c = 0.216, plus the extrapolation's remainder",
    ));
    rows
}

/// Where the sphere's centre sits in its cell, in cells from the box's centre: on it,
/// along x, across a face diagonal and a body diagonal.
pub const SUBCELL_OFFSETS: [V3; 6] = [
    [0.0, 0.0, 0.0],
    [0.25, 0.0, 0.0],
    [0.5, 0.0, 0.0],
    [0.5, 0.5, 0.0],
    [0.5, 0.5, 0.5],
    [0.25, 0.25, 0.25],
];

/// K of the one-sphere array (side `box_diameters`, which must keep the profile off its
/// own image) with the sphere's centre at each of [`SUBCELL_OFFSETS`]. Stokes flow past an
/// array does not depend on where the array sits, so the spread of these is the grid's:
/// the ripple in the force on a sphere that moves across the cells.
pub fn subcell_drags(
    cpd: u32,
    box_diameters: f64,
    sets: &[String],
) -> anyhow::Result<Vec<ArrayDrag>> {
    anyhow::ensure!(
        lattice_per_side(cpd, box_diameters, sets)? == 1,
        "--box {box_diameters}: the sub-cell scan needs a box in which one sphere's profile \
         keeps off its own image"
    );
    let cells = box_diameters * f64::from(cpd);
    SUBCELL_OFFSETS
        .iter()
        .map(|off| {
            let at = off.map(|o| 0.5 + o / cells);
            let mut b = PeriodicBox::spheres(cpd, box_diameters, &[at], sets)?;
            Ok(held_drag(&mut b))
        })
        .collect()
}

/// (max − min)/mean of the settled drags' K; NaN if one did not settle.
pub fn spread(drags: &[ArrayDrag]) -> f64 {
    if drags.iter().any(|r| !r.settled) {
        return f64::NAN;
    }
    let (lo, hi) = k_range(drags);
    let mean = drags.iter().map(|r| r.k).sum::<f64>() / drags.len() as f64;
    (hi - lo) / mean
}

/// The smallest and largest K of the drags.
pub fn k_range(drags: &[ArrayDrag]) -> (f64, f64) {
    drags
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
            (lo.min(r.k), hi.max(r.k))
        })
}

/// The sub-cell spread: 1 %, a fifth of the drag's own tolerance, so that the ripple a
/// moving sphere feels stays well inside what the array's K is checked to.
pub const SUBCELL_SPREAD_TOLERANCE: f64 = 0.01;

/// The dense array at d/9 (its resolution error, measured −10.1 %; a guard on its size).
const DENSE_TOLERANCE: f64 = 0.20;
/// The extrapolated dense-array K: the series' 1 % at this c and the extrapolation's own.
pub const EXTRAPOLATED_TOLERANCE: f64 = 0.03;

#[cfg(test)]
mod tests {
    use super::*;

    fn drag(k: f64, settled: bool) -> ArrayDrag {
        ArrayDrag {
            k,
            concentration: 0.01,
            steps: 100,
            settled,
        }
    }

    #[test]
    fn spread_is_the_range_over_the_mean_and_needs_every_run_settled() {
        let s = spread(&[drag(1.0, true), drag(1.02, true), drag(0.99, true)]);
        assert!((s - 0.03 / (3.01 / 3.0)).abs() < 1e-12, "{s}");
        assert!(spread(&[drag(1.0, true), drag(1.0, false)]).is_nan());
    }

    /// A synthetic K∞ − C h^p is recovered from three points, and a non-monotonic triple
    /// is refused.
    #[test]
    fn extrapolation_recovers_limit_and_order() {
        let h = [1.0 / 6.0, 1.0 / 9.0, 1.0 / 12.0];
        let k = h.map(|h: f64| 7.5 - 80.0 * h.powf(1.8));
        let (k_inf, p) = extrapolate(h, k).unwrap();
        assert!((k_inf - 7.5).abs() < 1e-9, "{k_inf}");
        assert!((p - 1.8).abs() < 1e-9, "{p}");
        assert!(extrapolate(h, [5.0, 6.0, 5.5]).is_none());
        assert!(extrapolate([1.0, 2.0, 3.0], k).is_none());
        assert!(extrapolate(h, [5.0, f64::NAN, 5.5]).is_none());
    }
}
