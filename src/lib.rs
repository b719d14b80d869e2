//! # foulsim
//!
//! Particle-resolved simulation of fouling and backwash in dead-end microfiltration, after
//! Ando, Akamatsu, Nakao & Fujita, J. Membrane Sci. 392–393 (2012) 48–57.
//!
//! The fluid obeys the incompressible Navier–Stokes equations on the whole domain, rigid
//! bodies included, driven by a uniform pressure gradient D:
//!
//! ```text
//! ρ (∂v/∂t + v·∇v) = −∇p + μ ∇²v + ∇·S − D + ρ φ (v_p − v)/Δt,    ∇·v = 0
//! ```
//!
//! with the bodies (membrane, particles) entering through their smoothed profile φ and rigid
//! velocity v_p (smoothed-profile method, two-step pressure p = p* + p').
//!
//! Units: SI everywhere, in the scenario, in memory and in the outputs (the one exception
//! is `fluid.ionic_strength` in mol/L, as the paper gives it).
//!
//! Module map:
//! - [`config`]: scenario TOML, validation, derived numbers ([`config::setup`]).
//! - [`grid`], [`operators`]: the staggered grid and its stencils.
//! - [`solver`]: direct FFT–tridiagonal Poisson/Helmholtz solvers.
//! - [`geometry`]: the membrane's signed distance and the smoothed profile.
//! - [`fluid`]: the fluid step (advection, CN viscosity, forcing, projections).
//! - [`model`]: fluid + bodies; [`simulation`]: stages, diagnostics, output schedule.
//! - [`diagnostics`], [`output`]: flux, steadiness; CSV, JSON, VTK.
//! - [`validation`]: the physics checks of `foulsim validate`; [`references`]: closed forms.
//! - [`particles`]: contacts, DLVO, lubrication, neighbour search, Newton–Euler.
//! - [`coupling`]: particles in the fluid (smoothed profiles, momentum exchange).
//! - [`bench`]: `foulsim bench`; [`compare`]: `foulsim compare` (flux curves of two groups
//!   of runs and where they cross); [`deposit_resistance`]: `foulsim deposit-resistance`
//!   (a run's deposit held still on finer grids).

pub mod bench;
pub mod compare;
pub mod config;
pub mod constants;
pub mod coupling;
pub mod deposit_resistance;
pub mod diagnostics;
pub mod fluid;
pub mod geometry;
pub mod grid;
pub mod model;
pub mod operators;
pub mod output;
pub mod particles;
pub mod references;
pub mod report;
pub mod simulation;
pub mod solver;
pub mod validation;
pub mod vec3;
