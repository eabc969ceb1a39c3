//! A traction on part of a face acts as the traction times the patch's area: each particle's
//! share of the face is clipped to the patch (`tsph::boundary::Condition::share`).

use crate::common;
use common::*;

/// The plate of the issue: aluminium, 0.2 m x 0.05 m on a 1 mm lattice, fixed at the bottom, a
/// constant traction `t` on `range` of the top. Returns the reaction probe's force on the top
/// after one step (N per metre of thickness).
fn top_force_2d(tag: &str, t: f64, range: [f64; 2]) -> f64 {
    let text = format!(
        r#"
[case]
kind = "specimen2d"
method = "tsph"
[geometry]
width = 0.2
height = 0.05
nx = 201
ny = 51
[material]
density = 2700.0
young = 7.0e10
poisson = 0.33
model = "elastic"
[[boundary]]
face = "y-"
type = "fixed"
[[boundary]]
face = "y+"
type = "traction"
normal = {t:e}
range = [{}, {}]
[time]
dt = 8.0e-8
end = 8.0e-8
[[probe]]
name = "load"
field = "force"
face = "y+"
"#,
        range[0], range[1]
    );
    let f = case_text(tag, &text);
    let (_, names, rows) = run_history(&f, tag, &[]);
    *column(&names, &rows, "load").last().unwrap()
}

/// Expected: force = traction x patch width, exactly (to round-off): 50 MPa on 20 mm is -1.00e6
/// N/m (it was -1.05e6: 21 particles with a full share each), and on a patch whose ends fall
/// inside cells (17.5 mm) -8.75e5 N/m.
#[test]
fn a_patch_load_in_2d_is_pressure_times_width() {
    let f = top_force_2d("patch2d", -5e7, [0.09, 0.11]);
    assert!((f + 1.0e6).abs() < 1e-6 * 1.0e6, "{f}");
    let f = top_force_2d("patch2d-off", -5e7, [0.0912, 0.1087]);
    assert!((f + 5e7 * 0.0175).abs() < 1e-6 * 5e7 * 0.0175, "{f}");
}

/// Expected: a 100 MPa traction on a 15 mm square patch of the top of a 50 mm aluminium cube
/// (21^3) is a force of 100 MPa x (15 mm)^2 = 22.5 kN, to round-off (it was 36 % more), for a
/// patch on the lattice lines and for one whose edges cut cells.
#[test]
fn a_patch_load_in_3d_is_pressure_times_area() {
    for (tag, lo, hi) in [("patch3d", 0.0175, 0.0325), ("patch3d-off", 0.0163, 0.0313)] {
        let text = format!(
            r#"
[case]
kind = "block3d"
method = "tsph"
[geometry]
width = 0.05
height = 0.05
depth = 0.05
nx = 21
ny = 21
nz = 21
[material]
density = 2700.0
young = 7.0e10
poisson = 0.33
model = "elastic"
[[boundary]]
face = "y-"
type = "fixed"
[[boundary]]
face = "y+"
type = "traction"
normal = -1.0e8
range = [[{lo}, {hi}], [{lo}, {hi}]]
[time]
dt = 1.0e-7
end = 1.0e-7
[[probe]]
name = "load"
field = "force"
face = "y+"
"#
        );
        let f = case_text(tag, &text);
        let (_, names, rows) = run_history(&f, tag, &[]);
        let force = *column(&names, &rows, "load").last().unwrap();
        let exact = -1.0e8 * (hi - lo) * (hi - lo);
        assert!(((force - exact) / exact).abs() < 1e-9, "{tag}: {force} vs {exact}");
    }
}
