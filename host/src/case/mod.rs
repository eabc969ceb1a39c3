//! The case layer: a case file (TOML) with its `--set` overrides, read ([`file`]), its face
//! conditions ([`faces`]) and initial state ([`initial`]), probe references ([`reference`]), validated into a
//! [`setup::Setup`] ([`setup`]); the paper's shipped case files ([`shipped`]); the limits and the
//! lists of valid values of its keys ([`limits`]). Imports nothing of the other host layers.

pub mod faces;
pub mod file;
pub mod initial;
pub mod limits;
pub mod materials;
pub mod reference;
pub mod regions;
pub mod setup;
pub mod shipped;

pub use file::{load, parse, InputError};
