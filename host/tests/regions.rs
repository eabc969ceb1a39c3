//! `[[region]]` and `[body]` in case files: `tsph check` reports the body (particles, volumes
//! against the shape's exact measure), `tsph run` runs it, the shipped holed specimen yields at
//! its hole's rim first, and bad regions are refused with the entry, key, file and line.

use crate::common;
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
/// 1e-12; `tsph run` runs it, and the particles in the hole (no material) stay exactly at rest.
#[test]
fn check_reports_the_holed_plate_and_run_runs_it() {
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
    let o = tsph(&["run", f.to_str().unwrap(), "--out", dir.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (names, rows) = csv(&dir.join("fields.csv"));
    let (x, y, vy) = (col(&names, "X"), col(&names, "Y"), col(&names, "vy"));
    // `fields.csv` holds the particles of the body only: none of the nodes more than one spacing
    // (0.5 mm) inside the hole (they hold no material), one row per particle `check` counts.
    assert!(rows.iter().all(|r| r[x].hypot(r[y]) >= 0.01 - 0.6e-3), "a row inside the hole");
    let real = out.lines().find(|l| l.trim_start().starts_with("body ")).and_then(|l| l.split_whitespace().nth(1)).and_then(|n| n.parse::<usize>().ok());
    assert_eq!(Some(rows.len()), real, "{out}");
    assert!(rows.len() < 161 * 161);
    assert!(rows.iter().any(|r| r[vy] != 0.0));
}

/// Expected (the stress concentration of a hole, independent of the code): in the shipped
/// `plate_hole` (the paper's specimen with a central hole of radius 0.1 m), the incident
/// compressive wave of `rho c v` = 464 kPa stays below the yield stress in the bulk (the box
/// specimen first yields after the reflection from the fixed bottom, past 4.3 ms) but is
/// concentrated about threefold at the hole's rim where the wave passes it (Kirsch: the hoop
/// stress at `theta = 90` degrees is 3 times the remote uniaxial stress), so the body yields
/// first there: between the wave's arrival at the hole (0.4 m / 232 m/s = 1.7 ms) and 3 ms,
/// with the largest plastic strain at 2.6 ms within two spacings of the rim. The energy ledger
/// closes to 2 % (the box specimen on the same lattice: 0.8 %).
#[test]
fn the_holed_specimen_yields_first_at_the_rim() {
    let dir = fresh("plate-hole");
    let s = run(&case("plate_hole.toml"), &dir, &["time.end=2.6e-3"]);
    let t = s["band"]["first_yield_time"].as_f64().unwrap();
    assert!(t > 1.7e-3 && t < 3e-3, "{t}");
    let (names, rows) = csv(&dir.join("fields.csv"));
    let (x, y, evp) = (col(&names, "X"), col(&names, "Y"), col(&names, "evp"));
    let top = rows.iter().max_by(|a, b| a[evp].total_cmp(&b[evp])).unwrap();
    let r = top[x].hypot(top[y] - 0.5);
    assert!(top[evp] > 0.0 && (r - 0.1).abs() < 2.0 * 0.0125, "max evp {} at r = {r}", top[evp]);
    let e = s["energy_balance_error"].as_f64().unwrap();
    assert!(e.abs() < 0.02, "{e}");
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

/// Expected (the stress concentration of a notch, independent of the code): in the shipped
/// `notched_specimen` (the paper's specimen with a U-notch cut into its free side, its round root
/// of radius 0.03 m centred at (0.35, 0.5) m), the incident wave (464 kPa, below the yield stress
/// in the bulk) is concentrated at the notch's root, so the body yields there first: after the
/// wave reaches the notch (0.47 m / 232 m/s = 2.0 ms) and long before the box specimen yields
/// (past 4.3 ms), with the largest plastic strain at 3 ms within two spacings (25 mm) of the
/// root's apex (0.32, 0.5) m; and the run stays stable to 10 ms.
#[test]
fn the_notched_specimen_yields_first_at_the_root() {
    let dir = fresh("notched");
    let s = run(&case("notched_specimen.toml"), &dir, &["time.end=3e-3"]);
    let t = s["band"]["first_yield_time"].as_f64().unwrap();
    assert!(t > 2.0e-3 && t < 4.3e-3, "{t}");
    let (names, rows) = csv(&dir.join("fields.csv"));
    let (x, y, evp) = (col(&names, "X"), col(&names, "Y"), col(&names, "evp"));
    let top = rows.iter().max_by(|a, b| a[evp].total_cmp(&b[evp])).unwrap();
    let d = (top[x] - 0.32).hypot(top[y] - 0.5);
    assert!(top[evp] > 0.0 && d < 2.0 * 0.0125, "max evp {} at ({}, {})", top[evp], top[x], top[y]);
    let long = fresh("notched-long");
    run(&case("notched_specimen.toml"), &long, &["time.end=10e-3", "output.interval=10e-3"]);
}

/// Expected: the shipped 3D block with a cylindrical hole runs, its particle volumes add up to the
/// box's volume minus the cylinder's (closed forms, `tsph check`), the nodes inside the hole stay
/// at rest, and its energy ledger closes to 3 % while the half-sine load acts (work done equals
/// the energy in the body; the box block under the same load: 2.8 %, the ledger's own error).
#[test]
fn the_block_with_a_hole_runs() {
    let o = tsph(&["check", case("block_hole_3d.toml").to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}");
    let exact = 0.25 * 0.5 * 0.125 - std::f64::consts::PI * 0.05 * 0.05 * 0.125;
    for v in volumes(&out) {
        assert!(((v - exact) / exact).abs() < 1e-9, "{v} vs {exact}: {out}");
    }
    let dir = fresh("block-hole");
    let s = run(&case("block_hole_3d.toml"), &dir, &["time.end=1e-3"]);
    let e = s["energy_balance_error"].as_f64().unwrap();
    assert!(e.abs() < 0.03, "{e}");
    let (names, rows) = csv(&dir.join("fields.csv"));
    let (x, y) = (col(&names, "X"), col(&names, "Y"));
    // No row for the nodes more than a spacing inside the hole (no particle there).
    assert!(rows.iter().all(|r| (r[x] - 0.125).hypot(r[y] - 0.25) >= 0.05 - 0.0125));
    assert!(!rows.is_empty() && rows.len() < 21 * 41 * 11);
}

/// Expected: `tsph check --json` prints one JSON object whose body volumes are the exact measure
/// of the quarter plate with a hole, `W^2 - pi a^2 / 4`, to 1e-12 (full precision, where the text
/// prints 10 digits), from both particle sets and from the shape, with the particle counts the
/// text prints.
#[test]
fn check_json_gives_the_body_volumes_in_full() {
    let f = case_text("holed-plate-json", &plate("[[region]]\nname = \"body\"\nkind = \"difference\"\nof = [\"plate\", \"hole\"]\n[body]\nregion = \"body\""));
    let o = tsph(&["check", "--json", f.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let exact = 0.08 * 0.08 - std::f64::consts::PI * 1e-4 / 4.0;
    let b = &j["body"];
    for k in ["volume_particles", "volume_particles_virtual", "volume_shape"] {
        let v = b[k].as_f64().unwrap();
        assert!(((v - exact) / exact).abs() < 1e-12, "{k}: {v} vs {exact}");
    }
    assert_eq!(b["exact"], true);
    assert!(j["report"]["body"].as_str().unwrap().starts_with(&format!("{} real + {} virtual", b["real"], b["virtual_particles"])), "{j}");
    assert_eq!(j["n_real"], 161 * 161);
}

/// The first match of `key="N"` in `text`, as a number.
fn attr(text: &str, key: &str) -> usize {
    let at = text.find(&format!("{key}=\"")).unwrap_or_else(|| panic!("no {key}")) + key.len() + 2;
    text[at..].split('"').next().unwrap().parse().unwrap()
}

/// Expected (the lattice's own counts, `tsph check --json`): the VTU of a holed plate holds
/// exactly the body's real particles as points and its virtual particles (cells whose corners
/// all exist) as quads, every cell's corners among those points and every point in a cell; a box
/// body's VTU keeps every lattice node (21 x 41 = 861) and cell (800). `body.svg` is written
/// before the run, one path per material (the dots of a row are one dashed line), with the
/// normals asked for, well under 100 kB.
#[test]
fn vtu_and_picture_hold_the_particles_that_exist() {
    let c = case("plate_hole.toml");
    let o = tsph(&["check", "--json", c.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let (real, virt) = (j["body"]["real"].as_u64().unwrap() as usize, j["body"]["virtual_particles"].as_u64().unwrap() as usize);
    assert!(real < 41 * 81 && virt < 40 * 80);
    let dir = fresh("holed-vtu");
    run(&c, &dir, &["time.end=1e-4", "output.interval=1e-4", "output.vtu=ascii", "output.normals=true"]);
    let text = std::fs::read_to_string(dir.join("vtu/plate_hole_000005.vtu")).unwrap();
    let (points, cells) = (attr(&text, "NumberOfPoints"), attr(&text, "NumberOfCells"));
    assert_eq!((points, cells), (real, virt));
    let conn = text.split("Name=\"connectivity\" format=\"ascii\">").nth(1).unwrap().split("</DataArray>").next().unwrap();
    let idx: Vec<usize> = conn.split_whitespace().map(|q| q.parse().unwrap()).collect();
    assert_eq!(idx.len(), 4 * cells);
    let mut used = vec![false; points];
    for &q in &idx {
        used[q] = true; // panics on a corner past the points
    }
    assert!(used.iter().all(|&u| u), "a point in no cell");
    let svg = std::fs::read_to_string(dir.join("body.svg")).unwrap();
    assert!(svg.len() < 100_000, "{} bytes", svg.len());
    assert_eq!(svg.matches("stroke=\"#1f77b4\"").count(), 1, "one path for the one material");
    assert!(svg.contains("outward normal") && svg.contains(&format!("material ({real})")), "{svg}");
    let bx = fresh("box-vtu");
    run(&case("specimen_2d.toml"), &bx, &["time.end=4e-4", "output.interval=4e-4", "output.vtu=ascii"]);
    let text = std::fs::read_to_string(bx.join("vtu/specimen_2d_000010.vtu")).unwrap();
    assert_eq!((attr(&text, "NumberOfPoints"), attr(&text, "NumberOfCells")), (861, 800));
    assert!(bx.join("body.svg").exists());
}

/// A plate of two materials side by side (`left` x < 0.04 m, `right` beyond, each a box region).
fn two_materials(extra: &str) -> String {
    plate(&format!(
        r#"[[region]]
name = "left"
kind = "box"
min = [0.0, 0.0]
max = [0.04, 0.08]
[[region]]
name = "right"
kind = "box"
min = [0.04, 0.0]
max = [0.08, 0.08]
{extra}"#
    ))
    .replace("[material]\ndensity = 2700.0\nyoung = 7.0e10\npoisson = 0.33\nmodel = \"elastic\"\n", "")
    .replace("nx = 161\nny = 161", "nx = 17\nny = 17")
}

const STEEL_ALUMINIUM: &str = "[[material]]\nname = \"steel\"\nmodel = \"elastic\"\ndensity = 7850.0\nyoung = 2.0e11\npoisson = 0.3\nregion = \"left\"\n[[material]]\nname = \"aluminium\"\nmodel = \"elastic\"\ndensity = 2700.0\nyoung = 7.0e10\npoisson = 0.33\nregion = \"right\"\npriority = 1\n";

/// Expected: `tsph check --json` lists every material with its region, its particles and its
/// stability limit: the counts of the materials (interfaces included) add up to the lattice's
/// (17 x 17 = 289 real, 256 virtual), their real volumes to the plate's area 0.08^2 (the
/// Voronoi cells tile it), and each `dt_limit` is `C dx / c` with `c = sqrt(M / rho)`, `M` the
/// plane-strain P-wave modulus (closed form); `dt_limit` of the case is the fastest
/// material's.
#[test]
fn check_lists_each_material_with_its_region_and_limit() {
    let f = case_text("two-materials-2d", &two_materials(STEEL_ALUMINIUM));
    let o = tsph(&["check", "--json", f.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let m = j["materials"].as_array().unwrap();
    assert_eq!((m[0]["name"].as_str(), m[0]["region"].as_str()), (Some("steel"), Some("left")));
    assert_eq!((m[1]["name"].as_str(), m[1]["region"].as_str()), (Some("aluminium"), Some("right")));
    assert!(m.len() > 2 && m[2]["interface_of"].is_array(), "{j}");
    let sum = |k: &str| m.iter().map(|e| e[k].as_f64().unwrap()).sum::<f64>();
    assert_eq!((sum("real"), sum("virtual")), (289.0, 256.0));
    assert!((sum("volume") - 0.0064).abs() < 1e-15, "{}", sum("volume"));
    let dx = 0.08 / 16.0;
    let limit = |rho: f64, e: f64, nu: f64| dx / (p_modulus(e, nu) / rho).sqrt();
    let (steel, al) = (limit(7850.0, 2.0e11, 0.3), limit(2700.0, 7.0e10, 0.33));
    for (e, want) in [(&m[0], steel), (&m[1], al)] {
        let got = e["dt_limit"].as_f64().unwrap();
        assert!((got / want - 1.0).abs() < 1e-12, "{got} vs {want}");
    }
    let case_limit = j["dt_limit"].as_f64().unwrap();
    let fastest = m.iter().map(|e| e["dt_limit"].as_f64().unwrap()).fold(f64::INFINITY, f64::min);
    assert_eq!(case_limit, fastest);
    let text = j["text"].as_str().unwrap();
    assert!(text.contains("steel: ") && text.contains("in region `left`"), "{text}");
}

/// Expected: each kind of bad body or material input is refused before anything runs (exit 2),
/// naming the key: a body whose region holds no particle (two boxes that do not meet), a region
/// entirely outside the lattice, a polygon that crosses itself (a bow tie) or is open, a material
/// whose region the body does not reach, a part of the body that no material's region covers,
/// two materials overlapping with the same priority, and a particle cut off from the rest of
/// the body (a disk of radius 0.003 m at (0.07, 0.07) m, far from the rest: the five nodes whose
/// Voronoi cells it reaches have too few neighbours to span the plane), named with its position:
/// the first of them in lattice order, (0.07, 0.065) m.
#[test]
fn bad_bodies_and_materials_are_refused_with_the_key() {
    let refused = |tag: &str, text: &str, keys: &[&str]| {
        let f = case_text(&format!("bad-{tag}"), text);
        let o = tsph(&["check", f.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{tag}: {err}");
        for k in keys {
            assert!(err.contains(k), "{tag}: no {k:?} in {err}");
        }
        assert!(!err.contains("panicked"), "{tag}: {err}");
    };
    let apart = "[[region]]\nname = \"a\"\nkind = \"box\"\nmin = [0.0, 0.0]\nmax = [0.02, 0.02]\n[[region]]\nname = \"b\"\nkind = \"box\"\nmin = [0.05, 0.05]\nmax = [0.07, 0.07]\n[[region]]\nname = \"none\"\nkind = \"intersection\"\nof = [\"a\", \"b\"]\n[body]\nregion = \"none\"";
    refused("empty", &plate(apart), &["`body.region`", "holds no material inside the lattice's box [0, 0.08] x [0, 0.08] m"]);
    let away = "[[region]]\nname = \"far\"\nkind = \"ball\"\ncenter = [1.0, 1.0]\nradius = 0.01\n[body]\nregion = \"far\"";
    refused("outside", &plate(away), &["`body.region`", "lies entirely outside it"]);
    let bow = "[[region]]\nname = \"bow\"\nkind = \"polygon\"\nvertices = [[0.0, 0.0], [0.08, 0.08], [0.08, 0.0], [0.0, 0.08], [0.0, 0.0]]\n[body]\nregion = \"bow\"";
    refused("bowtie", &plate(bow), &["`region.vertices`", "intersects itself", ".toml:"]);
    let open = "[[region]]\nname = \"tri\"\nkind = \"polygon\"\nvertices = [[0.0, 0.0], [0.08, 0.0], [0.0, 0.08]]\n[body]\nregion = \"tri\"";
    refused("open", &plate(open), &["`region.vertices`", "not closed"]);
    let body = "[[region]]\nname = \"half\"\nkind = \"box\"\nmin = [0.0, 0.0]\nmax = [0.04, 0.08]\n[body]\nregion = \"half\"\n";
    refused("unused-material", &two_materials(&format!("{body}{STEEL_ALUMINIUM}")), &["`material.region` (entry 2 of [[material]])", "no particle"]);
    let gap = STEEL_ALUMINIUM.replace("region = \"right\"", "region = \"far\"") + "[[region]]\nname = \"far\"\nkind = \"box\"\nmin = [0.06, 0.0]\nmax = [0.08, 0.08]\n";
    refused("no-material", &two_materials(&gap), &["`material.region`", "every particle needs a material"]);
    refused("overlap", &two_materials(&STEEL_ALUMINIUM.replace("region = \"left\"", "region = \"plate\"").replace("priority = 1\n", "")), &["`material.priority`", "overlaps `steel`"]);
    let island = "[[region]]\nname = \"half\"\nkind = \"box\"\nmin = [0.0, 0.0]\nmax = [0.04, 0.08]\n[[region]]\nname = \"island\"\nkind = \"ball\"\ncenter = [0.07, 0.07]\nradius = 0.003\n[[region]]\nname = \"body\"\nkind = \"union\"\nof = [\"half\", \"island\"]\n[body]\nregion = \"body\"";
    refused("island", &plate(island).replace("nx = 161\nny = 161", "nx = 17\nny = 17"), &["too few neighbours", "at (x, y) = (7.000000e-2, 6.500000e-2) m", "`body.region`"]);
}

/// The largest errors of the stresses against Lamé's solution (`a` = 10 mm, `b` = 20 mm,
/// `p` = 1 MPa) in `fields.csv` of `dir` (spacing `h`), `[sigma_r over p, sigma_t relative]`:
/// along theta = 0 (the nodes on y = 0), along theta = 45 degrees (the diagonal) up to two
/// spacings from the outer surface, and on the diagonal's last two spacings.
fn lame_errors(dir: &std::path::Path, h: f64) -> [[f64; 2]; 3] {
    let (a, b, p) = (0.01, 0.02, 1.0e6);
    let (aa, bb) = (p * a * a / (b * b - a * a), p * a * a * b * b / (b * b - a * a));
    let (names, rows) = csv(&dir.join("fields.csv"));
    let k: Vec<usize> = ["X", "Y", "sxx", "syy", "sxy"].iter().map(|n| col(&names, n)).collect();
    let mut worst = [[0.0f64; 2]; 3];
    for r in &rows {
        let (x, y, sxx, syy, sxy) = (r[k[0]], r[k[1]], r[k[2]], r[k[3]], r[k[4]]);
        let rr = x.hypot(y);
        if rr < a || rr > b {
            continue;
        }
        let (line, sr, st) = if y.abs() < 1e-6 * h {
            (0, sxx, syy)
        } else if (x - y).abs() < 1e-6 * h {
            (if b - rr < 2.0 * h { 2 } else { 1 }, 0.5 * (sxx + syy) + sxy, 0.5 * (sxx + syy) - sxy)
        } else {
            continue;
        };
        let (er, et) = (aa - bb / (rr * rr), aa + bb / (rr * rr));
        let e = [((sr - er) / p).abs(), ((st - et) / et).abs()];
        for j in 0..2 {
            worst[line][j] = worst[line][j].max(e[j]);
        }
    }
    worst
}

/// Expected (Lamé's thick cylinder under internal pressure, the exact static solution
/// `sigma_r = A - B / r^2`, `sigma_t = A + B / r^2`, `A = p a^2 / (b^2 - a^2)`,
/// `B = p a^2 b^2 / (b^2 - a^2)`): the shipped `thick_cylinder` (a quarter annulus, b = 2a, a
/// pressure ramped on the bore, dynamic relaxation, `[body] traction = "extrapolated"`) settles
/// to it. Measured at 20 spacings across the wall, as shipped, with the default scheme
/// (`smooth`; docs/validation.md, "Thick cylinder"): along theta = 0 the radial stress within
/// 0.90 % of `p` and the hoop stress within 1.55 % at every node, the surface particles
/// included; along the diagonal the radial stress within 1.09 % and the hoop stress within
/// 1.14 % up to two spacings from the outer surface, 0.50 % and 2.5 % at the two nodes there (the
/// staircase of the convex outer surface is coarsest on the diagonal). At 10 spacings (`--set`)
/// 3.5 % / 4.0 % along theta = 0 and 0.93 % / 1.7 % / 3.4 % on the diagonal. (With `monotone`,
/// the default before: 0.76 / 1.66, 1.0 / 1.24, 2.3 / 4.0 at 20; 3.3 / 3.9, 0.8 / 3.0 / 3.7 at
/// 10.) The issue's bound is 2 % at 20 spacings; the test's bounds are the measurements, rounded
/// up, so that a change of the scheme or of the surface treatment shows.
#[test]
fn the_thick_cylinder_settles_to_lame() {
    let dir = fresh("thick-cylinder");
    let s = run(&case("thick_cylinder.toml"), &dir, &[]);
    assert!(s["checksum"].is_string());
    let w = lame_errors(&dir, 5e-4);
    eprintln!("N = 20: {w:?}");
    assert!(w[0][0] < 0.0095 && w[0][1] < 0.016, "theta = 0: {w:?}");
    assert!(w[1][0] < 0.0115 && w[1][1] < 0.012, "diagonal: {w:?}");
    assert!(w[2][0] < 0.0055 && w[2][1] < 0.026, "diagonal near the outer surface: {w:?}");
    let coarse = fresh("thick-cylinder-10");
    let set = ["geometry.width=0.022", "geometry.height=0.022", "geometry.nx=23", "geometry.ny=23", "time.dt=8.0e-8"];
    run(&case("thick_cylinder.toml"), &coarse, &set);
    let w = lame_errors(&coarse, 1e-3);
    eprintln!("N = 10: {w:?}");
    assert!(w[0][0] < 0.036 && w[0][1] < 0.041, "theta = 0: {w:?}");
    assert!(w[1][0].max(w[2][0]) < 0.0095 && w[1][1] < 0.018 && w[2][1] < 0.035, "diagonal: {w:?}");
}
