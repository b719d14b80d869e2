//! `clean-membrane`: the paper's clean membranes (dm = 2.5d, 3d, 3.6d; 2 × 2 pores in
//! 8d × 8d, 4d thick, ΔP = 320 kPa) against the Dagan–Weinbaum–Pfeffer finite-pore
//! formula with the first-order interaction of the periodic pore array
//! (`references::interacting_array_flux`, derived from the point-source far field; it
//! raises the isolated-pore flux by 1.6 %, 3.2 % and 6.4 %). The rows also show the
//! isolated-pore value; docs/validation.md gives both errors per resolution.

use super::{settle, Options, Row};
use crate::config::{load_scenario, setup::Setup};
use crate::model::Model;

/// 10 %, the bound. What it must hold: the diffuse wall's resolution error (the
/// endless pore alone is +1.9 % at d/9), DWP's own 1 %, the neglected higher orders of the
/// interaction (≈ 1 % at 3.6d) and the diffuse rounding of the rims.
pub const FLUX_TOLERANCE: f64 = 0.10;
/// Steps allowed to reach steady flow.
const MAX_STEPS: u64 = 5000;

/// A settled clean membrane.
pub struct MembraneFlux {
    /// Steady J0, m/s.
    pub j0: f64,
    /// DWP with the array's pore interaction (the reference), m/s.
    pub reference: f64,
    /// DWP for isolated pores, m/s.
    pub isolated: f64,
    /// Open area fraction as built.
    pub porosity: f64,
    pub steady: bool,
    /// Largest max|∇·v|·h/max|v| after any step.
    pub divergence: f64,
}

/// The clean membrane `scenario`'s steady flux at `cpd`, with extra settings `sets`.
pub fn membrane_flux(scenario: &str, cpd: u32, sets: &[String]) -> anyhow::Result<MembraneFlux> {
    let own = [format!("numerics.cells_per_diameter={cpd}")];
    let s = load_scenario(scenario, &super::with_settings(sets, &own))?;
    let setup = Setup::new(s);
    let (reference, isolated) = (setup.scales.flux_array_estimate, setup.scales.flux_estimate);
    let mut model = Model::new(setup);
    let porosity = model.porosity();
    let (j0, steady, divergence) = settle(&mut model, MAX_STEPS);
    Ok(MembraneFlux {
        j0,
        reference,
        isolated,
        porosity,
        steady,
        divergence,
    })
}

pub fn run(options: &Options) -> anyhow::Result<Vec<Row>> {
    let cpd = options.resolution.unwrap_or(9);
    let mut rows = Vec::new();
    for name in ["clean-dm2.5", "clean-dm3", "clean-dm3.6"] {
        let m = membrane_flux(name, cpd, &options.sets)?;
        rows.push(Row::new(
            "clean-membrane",
            format!(
                "{name} J0, d/{cpd}{}",
                if m.steady { "" } else { " (NOT steady)" }
            ),
            m.j0,
            m.reference,
            FLUX_TOLERANCE,
            &format!(
                "DWP + pore interaction; isolated-pore DWP {:.4} m/s ({:+.1} %)",
                m.isolated,
                100.0 * (m.j0 / m.isolated - 1.0)
            ),
        ));
    }
    Ok(rows)
}
