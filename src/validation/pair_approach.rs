//! `pair-approach`: two equal spheres driven towards each other at constant, opposite
//! forces along their line of centres, each pinned at surface gaps δ from 1a down to
//! 0.05a, as in `wall-approach` (same box, no wall). By symmetry the mid-plane has no
//! normal velocity and no shear stress, so each sphere's drag is Brenner's for a sphere
//! approaching a free surface at δ/2 ([`crate::references::brenner_free_surface_drag`]).
//!
//! The lubrication law's offset ε and cutoff h_c were fitted and chosen on the wall alone
//! (`wall-approach`); this case checks them, unchanged, on a particle pair (R_eff = a/2,
//! the closing rate 2U): nothing here is fitted.

use super::wall_approach::{approach_rows, approach_target, Target};
use super::{Options, Row};
use crate::references::brenner_free_surface_drag;

/// Surface gaps over the radius, widest first.
pub const PAIR_GAPS: [f64; 6] = [1.0, 0.5, 0.3, 0.2, 0.1, 0.05];

pub fn run(options: &Options) -> anyhow::Result<Vec<Row>> {
    let cpd = options.resolution.unwrap_or(9);
    let grid = approach_target(Target::Pair, cpd, false, &PAIR_GAPS, &options.sets)?;
    let lub = approach_target(Target::Pair, cpd, true, &PAIR_GAPS, &options.sets)?;
    // The wall's tolerance (10 % at δ ≥ 0.1a); the free surface at half the gap.
    Ok(approach_rows(
        "pair-approach",
        cpd,
        &grid,
        &lub,
        |gap| brenner_free_surface_drag(0.5 * gap),
        &[],
        "Brenner 1961 free surface; ε, h_c from the wall",
    ))
}
