//! Exact solutions for validation: the Riemann problem of an ideal gas and
//! the Sedov-Taylor point explosion.

pub mod riemann;
pub mod sedov;
