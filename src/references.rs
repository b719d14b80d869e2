//! Closed-form references the validation compares with. Each cites its source.

use std::f64::consts::PI;

/// Hagen–Poiseuille flow rate through a circular pipe of radius a under pressure
/// gradient G (Pa/m): Q = π a⁴ G / (8 μ), m³/s.
pub fn hagen_poiseuille_flow(gradient: f64, viscosity: f64, radius: f64) -> f64 {
    PI * radius.powi(4) * gradient / (8.0 * viscosity)
}

/// Dagan, Weinbaum & Pfeffer (J. Fluid Mech. 115 (1982) 505) finite-length pore in a wall
/// of thickness L: ΔP = Q μ (3/a³ + 8L/(π a⁴)) — Sampson's orifice resistance plus the
/// Poiseuille resistance, within 1 % of their exact solution for every L/a. Returns the
/// flux N Q / A (m/s) of N such pores over the area A, each pore taken as isolated.
pub fn dagan_membrane_flux(
    pressure_drop: f64,
    viscosity: f64,
    radius: f64,
    length: f64,
    pores: usize,
    area: f64,
) -> f64 {
    let resistance = 3.0 / radius.powi(3) + 8.0 * length / (PI * radius.powi(4));
    pores as f64 * pressure_drop / (viscosity * resistance) / area
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_membrane_flux() {
        // dm = 3d: 3/a³ = 8.889e20, 8L/(πa⁴) = 2.012e21 → Q = 1.103e-13 m³/s per pore,
        // J = 4 Q / (0.8 µm)² = 0.689 m/s.
        let j = dagan_membrane_flux(320e3, 1e-3, 150e-9, 400e-9, 4, 0.64e-12);
        assert!((j - 0.6894).abs() < 1e-3, "{j}");
        // L → 0 leaves Sampson's orifice: Q = ΔP a³ / (3 μ).
        let q0 = dagan_membrane_flux(1.0, 1.0, 1.0, 0.0, 1, 1.0);
        assert!((q0 - 1.0 / 3.0).abs() < 1e-15);
        assert!((hagen_poiseuille_flow(8.0, 1.0, 1.0) - PI).abs() < 1e-15);
    }
}
