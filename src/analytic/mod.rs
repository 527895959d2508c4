//! Exact solutions for validation: the Riemann problem of an ideal gas, the
//! Sedov-Taylor point explosion and the hydrostatic equilibrium of layered
//! self-gravitating spheres.

pub mod hydrostatic;
pub mod riemann;
pub mod sedov;
