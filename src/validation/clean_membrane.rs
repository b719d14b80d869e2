//! `clean-membrane`: the paper's clean membranes (dm = 2.5d, 3d, 3.6d; 2 × 2 pores in
//! 8d × 8d, 4d thick, ΔP = 320 kPa) against the Dagan–Weinbaum–Pfeffer finite-pore
//! formula for isolated pores. The array's pores interact — their orifice (Sampson)
//! resistance falls as the porosity rises — so the reference is an estimate within a few
//! percent; docs/validation.md gives the measured difference per resolution.

use super::{settle, Options, Row};
use crate::config::{load_scenario, setup::Setup};
use crate::model::Model;

/// DWP neglects pore–pore interaction (porosity 0.31–0.64): 10 %, the bound.
pub const FLUX_TOLERANCE: f64 = 0.10;
/// Steps allowed to reach steady flow.
const MAX_STEPS: u64 = 5000;

/// (measured J0, DWP flux, porosity as built, steady, max relative divergence).
pub fn membrane_flux(scenario: &str, cpd: u32) -> anyhow::Result<(f64, f64, f64, bool, f64)> {
    let s = load_scenario(scenario, &[format!("numerics.cells_per_diameter={cpd}")])?;
    let setup = Setup::new(s);
    let reference = setup.scales.flux_estimate;
    let mut model = Model::new(setup);
    let porosity = model.porosity();
    let (j, steady, div) = settle(&mut model, MAX_STEPS);
    Ok((j, reference, porosity, steady, div))
}

pub fn run(options: &Options) -> anyhow::Result<Vec<Row>> {
    let cpd = options.resolution.unwrap_or(9);
    let mut rows = Vec::new();
    for name in ["clean-dm2.5", "clean-dm3", "clean-dm3.6"] {
        let (j, reference, _, steady, _) = membrane_flux(name, cpd)?;
        rows.push(Row::new(
            "clean-membrane",
            format!(
                "{name} J0, d/{cpd}{}",
                if steady { "" } else { " (NOT steady)" }
            ),
            j,
            reference,
            FLUX_TOLERANCE,
            "DWP for isolated pores; the array interacts",
        ));
    }
    Ok(rows)
}
