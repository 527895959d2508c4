//! The integration tests, one module per subject, built as one test binary.
//!
//! The solver is generic over dimension and model, so every test crate that
//! steps a simulation compiles and optimises its own copy of it; one binary
//! compiles and links it once, and libtest spreads all the tests over the
//! cores instead of running the crates one after another. Run a subject with
//! `cargo test --profile ci --test suite collision::`.

mod common;

mod analytic;
mod bad_input;
mod bench;
mod collision;
mod conservation;
mod determinism;
mod eos;
mod fuzz;
mod gravity;
mod gravity_scenes;
mod gui;
mod hard_cases;
mod hydro;
mod hydrostatic;
mod kernels;
mod lone_target;
mod maclaurin;
mod neighbours;
mod outcomes;
mod plot;
mod record;
mod resume;
mod sedov;
mod sod;
mod solid;
mod sweep;
mod table4;
mod table5;
