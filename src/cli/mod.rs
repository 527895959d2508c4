//! The binary's commands that are more than a call into the library (the
//! library is `src/lib.rs`; nothing here is part of it).

pub mod bench;
pub mod eos;
pub mod gui;
pub mod plot;
pub mod sweep;
