//! Exact solutions for validation: the Riemann problem of an ideal gas, the
//! Sedov-Taylor point explosion, the hydrostatic equilibrium of layered
//! self-gravitating spheres and the Maclaurin spheroids of rotating ones.

pub mod hydrostatic;
pub mod maclaurin;
pub mod riemann;
pub mod sedov;
