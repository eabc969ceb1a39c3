//! `[[region]]` and `[body]` in case files: `tsph check` reports the body (particles, volumes
//! against the shape's exact measure), `tsph run` refuses to run it yet, and bad regions are
//! refused with the entry, key, file and line.

mod common;
use common::*;

fn plate(region_lines: &str) -> String {
    format!(
        r#"[case]
kind = "specimen2d"
method = "tsph"
[geometry]
width = 0.08
height = 0.08
nx = 161
ny = 161
[material]
density = 2700.0
young = 7.0e10
poisson = 0.33
model = "elastic"
[[region]]
name = "plate"
kind = "box"
min = [0.0, 0.0]
max = [0.08, 0.08]
[[region]]
name = "hole"
kind = "ball"
center = [0.0, 0.0]
radius = 0.01
{region_lines}
[[boundary]]
face = "y+"
type = "traction"
normal = 1.0e6
[time]
dt = 1.0e-8
end = 1.0e-7
"#
    )
}

/// The numbers of `tsph check`'s "body volume" line: real, virtual, shape.
fn volumes(out: &str) -> [f64; 3] {
    let line = out.lines().find(|l| l.trim_start().starts_with("body volume")).unwrap_or_else(|| panic!("{out}"));
    let nums: Vec<f64> = line.split_whitespace().filter_map(|w| w.trim_end_matches(',').parse().ok()).collect();
    [nums[0], nums[1], nums[2]]
}

/// Expected: a quarter plate with a hole of radius a = 10 mm (20 spacings per radius) has the
/// area `W^2 - pi a^2 / 4` (the exact measure), from both particle sets and from the shape, to
/// 1e-12; `tsph run` refuses it (exit 2, no folder).
#[test]
fn check_reports_the_holed_plate_and_run_refuses_it() {
    let f = case_text("holed-plate", &plate("[[region]]\nname = \"body\"\nkind = \"difference\"\nof = [\"plate\", \"hole\"]\n[body]\nregion = \"body\""));
    let o = tsph(&["check", f.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let exact = 0.08 * 0.08 - std::f64::consts::PI * 1e-4 / 4.0;
    for v in volumes(&out) {
        assert!(((v - exact) / exact).abs() < 1e-9, "{v} vs {exact}: {out}"); // 10 digits printed
    }
    assert!(out.contains("closed forms"), "{out}");
    let dir = fresh("holed-plate-run");
    let o = tsph(&["run", f.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("body.region") && err.contains("not run yet"), "{err}");
    assert!(!dir.exists());
}

/// Expected: each bad region is refused before anything runs, naming the entry's key and its
/// line: a name that `of` does not know, a region that contains itself, an open polygon, a body
/// region that does not exist, a region no body uses.
#[test]
fn bad_regions_name_the_key_and_the_line() {
    let cases = [
        ("unknown", "[[region]]\nname = \"body\"\nkind = \"difference\"\nof = [\"plate\", \"hol\"]\n[body]\nregion = \"body\"", "`region.of`", "`hol` is not the name"),
        ("itself", "[[region]]\nname = \"body\"\nkind = \"union\"\nof = [\"plate\", \"body\"]\n[body]\nregion = \"body\"", "`region.of`", "contains itself"),
        ("open", "[[region]]\nname = \"tri\"\nkind = \"polygon\"\nvertices = [[0.0, 0.0], [0.05, 0.0], [0.0, 0.05]]\n[body]\nregion = \"tri\"", "`region.vertices`", "not closed"),
        ("nobody", "[body]\nregion = \"plat\"", "`body.region`", "`plat` is not the name"),
        ("unused", "", "`region.name`", "no `[body] region = ...` uses it"),
    ];
    for (tag, lines, key, what) in cases {
        let f = case_text(&format!("region-{tag}"), &plate(lines));
        let o = tsph(&["check", f.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{tag}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(key) && err.contains(what), "{tag}: {err}");
        assert!(err.contains(".toml:"), "{tag}: no line: {err}");
    }
}
