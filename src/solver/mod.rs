//! Direct solvers of the constant-coefficient Poisson and Helmholtz problems of the fluid
//! step (FFT in y, z; tridiagonal in x). No iterative solver is used anywhere.

pub mod dense;
mod spectral;

pub use spectral::{SpectralSolver, XBoundary};
