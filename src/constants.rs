//! Physical constants, SI units, CODATA 2018 exact values (SI redefinition of 2019).
//! Material data lives in the scenario, never here.

/// Boltzmann constant k_B, J/K (exact).
pub const BOLTZMANN: f64 = 1.380_649e-23;
/// Avogadro constant N_A, 1/mol (exact).
pub const AVOGADRO: f64 = 6.022_140_76e23;
/// Elementary charge e, C (exact).
pub const ELEMENTARY_CHARGE: f64 = 1.602_176_634e-19;
/// Vacuum permittivity ε0, F/m (CODATA 2018).
pub const VACUUM_PERMITTIVITY: f64 = 8.854_187_812_8e-12;
/// Litres per cubic metre: converts the scenario's ionic strength (mol/L) to mol/m³.
pub const LITRES_PER_CUBIC_METRE: f64 = 1.0e3;
