//! shatter: smoothed particle hydrodynamics for collisions of planetesimals,
//! after Maindl, Dvorak, Speith & Schäfer (2015), *The role of material
//! strength in collisions*.
//!
//! Layout by concept: [`kernel`], [`neighbour`], [`eos`], [`hydro`] (the
//! paper's Sect. 2.2), [`solid`] (Sect. 2.1), [`integrate`], [`sim`] (one run's state),
//! [`scenario`] (files and set-ups), [`run`] and [`output`] (I/O),
//! [`analytic`] (exact solutions used for validation).

pub mod analytic;
pub mod bench;
pub mod bodies;
pub mod checkpoint;
pub mod correction;
pub mod eos;
pub mod figures;
pub mod fragments;
pub mod gravity;
#[cfg(feature = "gui")]
pub mod gui;
pub mod hydro;
pub mod integrate;
pub mod kernel;
pub mod material;
pub mod math;
pub mod model;
pub mod neighbour;
pub mod outcome;
pub mod output;
pub mod particles;
pub mod plot;
pub mod quote;
pub mod record;
pub mod run;
pub mod scenario;
pub mod sim;
pub mod solid;
pub mod stream;
pub mod sweep;
pub mod tomltext;
pub mod validation;

/// Scenarios shipped inside the binary, by name.
pub const EMBEDDED_SCENARIOS: &[(&str, &str)] = &[
    ("demo", include_str!("../scenarios/maindl2015/demo.toml")),
    (
        "maindl2015",
        include_str!("../scenarios/maindl2015/base.toml"),
    ),
    ("live", include_str!("../scenarios/maindl2015/live.toml")),
    ("sod", include_str!("../scenarios/validation/sod.toml")),
    ("sedov", include_str!("../scenarios/validation/sedov.toml")),
    ("toro3", include_str!("../scenarios/validation/toro3.toml")),
];

/// An error and its sources as one line, `outer: inner: ...`, as the
/// command line prints them: for the messages the workbench shows and a
/// sweep's catalog stores, where the source would otherwise be lost.
pub fn error_chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut src = e.source();
    while let Some(c) = src {
        s.push_str(": ");
        s.push_str(&c.to_string());
        src = c.source();
    }
    s
}
