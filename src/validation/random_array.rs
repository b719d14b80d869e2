//! `random-array`: Stokes flow through a random array of fixed spheres, the structure of
//! a deposit rather than a lattice. Equilibrium hard-sphere arrangements of N spheres in a
//! periodic cube ([`hard_spheres`]: random sequential addition, a Monte Carlo compression
//! where that jams, then Metropolis displacement sweeps) are held in the fluid, which is driven along x as in `drag`
//! ([`super::drag::held_drag`]), and the mean dimensionless drag `K = F/(6πμaU)` (F the
//! total force per sphere, U the superficial velocity) is compared with the random-array
//! fits ([`crate::references::random_array_drag`]).
//!
//! One arrangement of a few dozen spheres is one sample of the random array: its K
//! differs from the ensemble mean by a few %, so the check averages several seeds and
//! states the standard error of the mean. The same arrangement is run at d/6, d/9 and
//! d/12 (the cube is 4d wide: 24, 36 and 48 cells) and each seed's K is extrapolated
//! with the observed order ([`super::drag::extrapolate`]).

use rand::{Rng, SeedableRng};

use super::drag::{held_drag, ArrayDrag, PeriodicBox};
use super::{Options, Row};
use crate::diagnostics::statistics::mean_and_error;
use crate::references::{random_array_drag, random_array_drag_hkl, RANDOM_ARRAY_FIT_SPREAD};
use crate::vec3::V3;

/// Side of the periodic cube, diameters (whole and even cells at d/6, d/9, d/12).
pub const SIDE: f64 = 4.0;
/// Resolutions (cells per diameter) each arrangement is run at.
pub const RESOLUTIONS: [u32; 3] = [6, 9, 12];
/// Solid fractions checked: the spheres apart, where d/6 … d/12 converge (three seeds,
/// or `--seed`).
pub const FRACTIONS: [f64; 2] = [0.2, 0.3];
/// A deposit's packings, reported and not checked: at these fractions d/6 … d/12 are not
/// yet in the asymptotic range (the orders come out below 0.6, or the increments do not
/// shrink), so there is no extrapolation to check. One arrangement each (seed 1, or
/// `--seed`).
pub const DEPOSIT_FRACTIONS: [f64; 2] = [0.4, 0.5];
/// Arrangements (seeds 1 … SEEDS) per solid fraction.
pub const SEEDS: u64 = 3;
/// Metropolis sweeps at the full diameter (each sphere tried once per sweep).
pub const SWEEPS: usize = 400;

/// The number of spheres of diameter 1 that fill a fraction `phi` of a cube of `side`.
pub fn count_for(phi: f64, side: f64) -> usize {
    (phi * side.powi(3) / (std::f64::consts::PI / 6.0)).round() as usize
}

/// Squared minimum-image distance between two points of a periodic cube of `side`.
fn distance2(a: V3, b: V3, side: f64) -> f64 {
    (0..3)
        .map(|k| {
            let d = a[k] - b[k];
            let d = d - side * (d / side).round();
            d * d
        })
        .sum()
}

/// Solid fraction up to which random sequential addition places the spheres at their
/// full diameter; denser arrangements start from it with shrunk spheres, which are then
/// grown (it jams near 0.38).
pub const ADDITION_FRACTION: f64 = 0.35;
/// Sweeps allowed for growing the spheres to their diameter.
pub const MAX_GROWTH_SWEEPS: usize = 50_000;

/// `count` non-overlapping spheres of diameter 1 in a periodic cube of `side` diameters,
/// as fractions of the side in [0, 1)³, seeded (the same `seed` gives the same
/// arrangement):
/// 1. random sequential addition, at the full diameter up to [`ADDITION_FRACTION`] and
///    with the diameter shrunk to that fraction above it;
/// 2. Metropolis sweeps of hard-sphere displacements (each sphere tried once per sweep,
///    the step adjusted towards 40 % acceptance). While the spheres are shrunk, after
///    each sweep their diameter grows to the smallest centre distance (never past 1): a
///    Monte Carlo compression;
/// 3. [`SWEEPS`] more at the full diameter, which take the arrangement towards the
///    hard-sphere fluid's structure, the ensemble of the random-array references (past
///    freezing, c = 0.494, its metastable continuation; crystallinity is not checked).
pub fn hard_spheres(count: usize, side: f64, seed: u64) -> anyhow::Result<Vec<V3>> {
    let phi = count as f64 * std::f64::consts::PI / 6.0 / side.powi(3);
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let mut diameter = (ADDITION_FRACTION / phi).cbrt().min(1.0);
    let mut at: Vec<V3> = Vec::with_capacity(count);
    let clear = |at: &[V3], p: V3, skip: usize, diameter: f64| {
        at.iter()
            .enumerate()
            .all(|(j, &q)| j == skip || distance2(p, q, side) >= diameter * diameter)
    };
    let mut tries = 0u64;
    while at.len() < count {
        tries += 1;
        anyhow::ensure!(
            tries < 1_000_000,
            "{count} spheres do not fit in a cube of {side} diameters by random addition"
        );
        let p: V3 = [0; 3].map(|_| rng.random::<f64>() * side);
        if clear(&at, p, usize::MAX, diameter) {
            at.push(p);
        }
    }
    let mut step = 0.2;
    let mut sweep = |at: &mut Vec<V3>, diameter: f64| {
        let mut accepted = 0;
        for i in 0..count {
            let old = at[i];
            let p: V3 = [0, 1, 2]
                .map(|k| (old[k] + step * (2.0 * rng.random::<f64>() - 1.0)).rem_euclid(side));
            if clear(at, p, i, diameter) {
                at[i] = p;
                accepted += 1;
            }
        }
        let rate = accepted as f64 / count as f64;
        step = (step * if rate > 0.4 { 1.1 } else { 0.9 }).clamp(1e-4, 0.5 * side);
    };
    let mut growth = 0;
    while diameter < 1.0 {
        anyhow::ensure!(
            growth < MAX_GROWTH_SWEEPS,
            "{count} spheres in a cube of {side} diameters (solid fraction {phi:.3}) did not \
             grow to their diameter in {MAX_GROWTH_SWEEPS} sweeps (reached {diameter:.4})"
        );
        sweep(&mut at, diameter);
        growth += 1;
        let closest = (0..count)
            .flat_map(|i| (0..i).map(move |j| (i, j)))
            .map(|(i, j)| distance2(at[i], at[j], side))
            .fold(f64::INFINITY, f64::min)
            .sqrt();
        diameter = closest.min(1.0);
    }
    for _ in 0..SWEEPS {
        sweep(&mut at, 1.0);
    }
    Ok(at
        .into_iter()
        .map(|p| p.map(|x| (x / side).rem_euclid(1.0)))
        .collect())
}

/// K of one arrangement (fractions of the cube) at `cpd` cells per diameter.
pub fn arrangement_drag(
    cpd: u32,
    side: f64,
    fractions: &[V3],
    sets: &[String],
) -> anyhow::Result<ArrayDrag> {
    let mut b = PeriodicBox::spheres(cpd, side, fractions, sets)?;
    Ok(held_drag(&mut b))
}

/// One arrangement at each of [`RESOLUTIONS`], and its extrapolation (K∞, order).
#[derive(Debug, Clone)]
pub struct Seeded {
    pub seed: u64,
    pub runs: Vec<(u32, ArrayDrag)>,
    pub extrapolated: Option<(f64, f64)>,
}

/// The arrangement of `seed` at solid fraction `phi` run at `resolutions`, with extra
/// scenario settings `sets`.
pub fn seeded(phi: f64, seed: u64, resolutions: &[u32], sets: &[String]) -> anyhow::Result<Seeded> {
    let fractions = hard_spheres(count_for(phi, SIDE), SIDE, seed)?;
    seeded_arrangement(seed, &fractions, resolutions, sets)
}

/// An arrangement already built (sphere centres as fractions of the side; `seed` names it)
/// run at `resolutions`.
fn seeded_arrangement(
    seed: u64,
    fractions: &[V3],
    resolutions: &[u32],
    sets: &[String],
) -> anyhow::Result<Seeded> {
    let runs = resolutions
        .iter()
        .map(|&cpd| Ok((cpd, arrangement_drag(cpd, SIDE, fractions, sets)?)))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let extrapolated = super::drag::extrapolate_runs(&runs);
    Ok(Seeded {
        seed,
        runs,
        extrapolated,
    })
}

/// The random arrays at d/9 (the paper's resolution): a guard on the size of the
/// resolution error (measured −11 % at c = 0.2 and −14 % at c = 0.3, three seeds), as the
/// dense simple-cubic row of `drag` has.
const RESOLUTION_GUARD: f64 = 0.20;

pub fn run(options: &Options) -> anyhow::Result<Vec<Row>> {
    let seeds = options.seed.map_or(1..=SEEDS, |s| s..=s);
    let mut rows = Vec::new();
    for &phi in &FRACTIONS {
        let all = seeds
            .clone()
            .map(|seed| seeded(phi, seed, &RESOLUTIONS, &options.sets))
            .collect::<anyhow::Result<Vec<_>>>()?;
        rows.extend(rows_of(&all));
    }
    for &phi in &DEPOSIT_FRACTIONS {
        let seed = options.seed.unwrap_or(1);
        // These rows are reported, not checked: an arrangement that this seed's compression
        // cannot build is said and skipped, not fatal to the checked rows above.
        let fractions = match hard_spheres(count_for(phi, SIDE), SIDE, seed) {
            Ok(fractions) => fractions,
            Err(e) => {
                eprintln!("random-array: c = {phi} with seed {seed} not run: {e:#}");
                continue;
            }
        };
        let one = seeded_arrangement(seed, &fractions, &RESOLUTIONS, &options.sets)?;
        rows.extend(reported_rows(&one));
    }
    Ok(rows)
}

/// One arrangement's K at each resolution against [`random_array_drag`], reported with
/// no tolerance: the measurement, not a check (it fails only if the flow does not settle).
pub fn reported_rows(one: &Seeded) -> Vec<Row> {
    one.runs
        .iter()
        .map(|(cpd, r)| {
            let reference = random_array_drag(r.concentration);
            Row::new(
                "random-array",
                format!(
                    "K, random array c = {:.3} (a deposit's packing), d/{cpd}, seed {}{}",
                    r.concentration,
                    one.seed,
                    if r.settled { "" } else { " NOT SETTLED" }
                ),
                if r.settled { r.k } else { f64::NAN },
                reference,
                f64::INFINITY,
                "reported, not checked: no converged extrapolation at this packing",
            )
        })
        .collect()
}

/// The rows of one solid fraction's seeds: the mean K at d/9, and the mean of the seeds'
/// extrapolated K, against [`random_array_drag`] (Hill, Koch & Ladd's fit named beside).
pub fn rows_of(all: &[Seeded]) -> Vec<Row> {
    let c = all[0].runs[0].1.concentration;
    let reference = random_array_drag(c);
    let n = all.len();
    let arrangements = if n == 1 {
        format!("seed {}", all[0].seed)
    } else {
        format!("{n} seeds")
    };
    let mut rows = Vec::new();
    let mean_at = |i: usize| {
        let ks: Vec<f64> = all.iter().map(|s| s.runs[i].1.k).collect();
        let settled = all.iter().all(|s| s.runs[i].1.settled);
        (mean_and_error(&ks), settled)
    };
    let errors: Vec<String> = (0..all[0].runs.len())
        .map(|i| {
            let (k, _) = mean_at(i);
            format!(
                "d/{} {:+.1} %",
                all[0].runs[i].0,
                100.0 * (k.mean / reference - 1.0)
            )
        })
        .collect();
    if let Some(i) = all[0].runs.iter().position(|(cpd, _)| *cpd == 9) {
        let (k, settled) = mean_at(i);
        rows.push(Row::new(
            "random-array",
            format!(
                "K, random array c = {c:.3}, d/9, {arrangements}{}",
                if settled { "" } else { " NOT SETTLED" }
            ),
            if settled { k.mean } else { f64::NAN },
            reference,
            RESOLUTION_GUARD,
            "van der Hoef et al. 2005; a guard on the resolution error (next row checks)",
        ));
    }
    let limits: Vec<f64> = all
        .iter()
        .map(|s| s.extrapolated.map_or(f64::NAN, |(k, _)| k))
        .collect();
    let orders: Vec<String> = all
        .iter()
        .map(|s| {
            s.extrapolated
                .map_or("none".into(), |(_, p)| format!("{p:.2}"))
        })
        .collect();
    // One seed: its value, with no error (`mean_and_error` gives 0 for one value).
    let k_inf = mean_and_error(&limits);
    rows.push(Row::statistical(
        "random-array",
        format!(
            "K, random array c = {c:.3} extrapolated, {arrangements} (orders {}; {}; \
             Hill–Koch–Ladd {:.3})",
            orders.join(", "),
            errors.join(", "),
            random_array_drag_hkl(c)
        ),
        k_inf,
        reference,
        RANDOM_ARRAY_FIT_SPREAD,
        "the published fits' spread, plus two standard errors of the seeds' mean",
    ));
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The arrangement has the asked count, no overlap (minimum image), is the same for
    /// the same seed and different for another.
    #[test]
    fn hard_spheres_do_not_overlap_and_are_seeded() {
        let n = count_for(0.3, SIDE);
        let a = hard_spheres(n, SIDE, 1).unwrap();
        assert_eq!(a.len(), n);
        for i in 0..n {
            assert!(a[i].iter().all(|x| (0.0..1.0).contains(x)));
            for j in 0..i {
                let p = a[i].map(|x| x * SIDE);
                let q = a[j].map(|x| x * SIDE);
                assert!(distance2(p, q, SIDE) >= 1.0 - 1e-12, "{i} {j}");
            }
        }
        assert_eq!(a, hard_spheres(n, SIDE, 1).unwrap());
        assert_ne!(a, hard_spheres(n, SIDE, 2).unwrap());
        assert!(hard_spheres(count_for(0.7, SIDE), SIDE, 1).is_err());
    }

    /// Seed 2's compression cannot build c = 0.4 in the 4d cube (the deposit row that
    /// `run` then skips with a note, keeping the checked rows), while seed 1's can.
    #[test]
    fn a_deposit_arrangement_may_not_fit() {
        let count = count_for(DEPOSIT_FRACTIONS[0], SIDE);
        assert!(hard_spheres(count, SIDE, 1).is_ok());
        let e = hard_spheres(count, SIDE, 2).unwrap_err();
        assert!(e.to_string().contains("do not fit"), "{e}");
    }

    /// One seed's rows: its own extrapolated value with no error bar, so the check's
    /// tolerance is the fits' spread alone.
    #[test]
    fn one_seed_has_no_error_bar() {
        let run = |cpd, k| {
            (
                cpd,
                ArrayDrag {
                    k,
                    concentration: 0.3,
                    steps: 100,
                    settled: true,
                },
            )
        };
        let h = [1.0 / 6.0, 1.0 / 9.0, 1.0 / 12.0];
        let k = h.map(|h: f64| 10.0 - 80.0 * h * h);
        let runs = vec![run(6, k[0]), run(9, k[1]), run(12, k[2])];
        let one = Seeded {
            seed: 2,
            extrapolated: super::super::drag::extrapolate_runs(&runs),
            runs,
        };
        let rows = rows_of(&[one]);
        let last = rows.last().unwrap();
        assert!((last.measured - 10.0).abs() < 1e-9, "{}", last.measured);
        assert_eq!(last.error_bar, 0.0);
        assert!(last.quantity.contains("seed 2"), "{}", last.quantity);
    }
}
