//! Exact solutions for validation: the Riemann problem of an ideal gas, the
//! Sedov-Taylor point explosion, the hydrostatic equilibrium of layered
//! self-gravitating spheres and the Maclaurin spheroids of rotating ones;
//! and the sound speed of standard SPH on a lattice, which the tube tests
//! measure.

pub mod hydrostatic;
pub mod lattice;
pub mod maclaurin;
pub mod riemann;
pub mod sedov;
