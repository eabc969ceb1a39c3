//! The paper's case files (and `plate_hole.toml`, the bench's holed plate), built into the binary so that `tsph paper` and `tsph bench` work from
//! any directory (after `cargo install --path host` too). `--cases DIR` reads them from DIR
//! instead.

use crate::case::file::{self as case, InputError, Loaded};
use std::path::Path;

/// The shipped case files: name and text.
pub const CASES: [(&str, &str); 7] = [
    ("bar_elastic.toml", include_str!("../../cases/bar_elastic.toml")),
    ("bar_perzyna_n0.toml", include_str!("../../cases/bar_perzyna_n0.toml")),
    ("bar_perzyna_n2.toml", include_str!("../../cases/bar_perzyna_n2.toml")),
    ("specimen_2d.toml", include_str!("../../cases/specimen_2d.toml")),
    ("plane_wave_2d.toml", include_str!("../../cases/plane_wave_2d.toml")),
    ("block3d_pulse.toml", include_str!("../../cases/block3d_pulse.toml")),
    ("plate_hole.toml", include_str!("../../cases/plate_hole.toml")),
];

/// Loads case `name` from `dir`, or the built-in copy when `dir` is `None`.
pub fn load(dir: Option<&Path>, name: &str, overrides: &[String]) -> Result<Loaded, InputError> {
    if let Some(d) = dir {
        return case::load(&d.join(name), overrides);
    }
    match CASES.iter().find(|(n, _)| *n == name) {
        Some((n, text)) => case::parse(format!("{n} (built in)"), text.to_string(), overrides),
        None => Err(InputError {
            location: name.into(),
            message: "no such built-in case".into(),
        }),
    }
}
