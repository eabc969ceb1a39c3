//! The VTU snapshots' precision (`output.vtu_precision`): `Float32` arrays by default, each value
//! the nearest `f32` to the one `fields.csv` holds (the CSV keeps full precision), `Float64` on
//! request, bit for bit the CSV's; cell indices `Int32`; for the 2D specimen and the 3D block
//! alike (one writer, `host/src/outputs/vtu.rs`). Read back here from the file's own
//! layout (the binary arrays decompressed with zlib); CI reads them with meshio too
//! (`.ci/vtu_check.py`).

use crate::common;

use common::{case, column, tmp, tsph};
use std::collections::HashMap;
use std::io::Read;
use std::path::{Path, PathBuf};

/// Runs the shipped case `file` with `set` into a fresh folder `name`, which it returns.
fn run(file: &str, name: &str, set: &[&str]) -> PathBuf {
    let d = tmp(name);
    common::run(&case(file), &d, set);
    d
}

/// `fields.csv` by column.
fn csv(dir: &Path) -> HashMap<String, Vec<f64>> {
    let (names, rows) = common::csv(&dir.join("fields.csv"));
    names.iter().map(|n| (n.clone(), column(&names, &rows, n))).collect()
}

/// The value of attribute `key` in the XML tag `tag`.
fn attr<'a>(tag: &'a str, key: &str) -> Option<&'a str> {
    let k = format!(" {key}=\"");
    let i = tag.find(&k)? + k.len();
    tag[i..].split('"').next()
}

/// Every `DataArray` of the last snapshot of a binary VTU: name (`Points` for the points), type,
/// and the values as f64 (from the type the file names).
fn arrays(dir: &Path) -> Vec<(String, String, Vec<f64>)> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir.join("vtu")).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    let bytes = std::fs::read(files.last().unwrap()).unwrap();
    let start = bytes.windows(2).position(|w| w == b">_").unwrap() + 2;
    let head = String::from_utf8_lossy(&bytes[..start]).into_owned();
    let data = &bytes[start..];
    let mut out = Vec::new();
    for tag in head.split("<DataArray").skip(1) {
        let tag = tag.split('>').next().unwrap();
        let Some(off) = attr(tag, "offset") else { continue }; // the ASCII TimeValue
        let off: usize = off.parse().unwrap();
        let u = |k: usize| u64::from_le_bytes(data[off + 8 * k..off + 8 * k + 8].try_into().unwrap()) as usize;
        assert_eq!(u(0), 1, "one zlib block per array");
        let mut raw = Vec::new();
        flate2::read::ZlibDecoder::new(&data[off + 32..off + 32 + u(3)]).read_to_end(&mut raw).unwrap();
        assert_eq!(raw.len(), u(1));
        let ty = attr(tag, "type").unwrap().to_string();
        let values: Vec<f64> = match ty.as_str() {
            "Float32" => raw.chunks(4).map(|c| f32::from_le_bytes(c.try_into().unwrap()) as f64).collect(),
            "Float64" => raw.chunks(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect(),
            "Int32" => raw.chunks(4).map(|c| i32::from_le_bytes(c.try_into().unwrap()) as f64).collect(),
            "Int64" => raw.chunks(8).map(|c| i64::from_le_bytes(c.try_into().unwrap()) as f64).collect(),
            _ => raw.iter().map(|&b| b as f64).collect(),
        };
        out.push((attr(tag, "Name").unwrap_or("Points").to_string(), ty, values));
    }
    out
}

/// Checks every field of the last snapshot against `fields.csv`, each CSV value rounded as `round`
/// rounds it, and the first cell's corners against `first_cell`; returns the float types the
/// arrays have.
fn compare(dir: &Path, round: fn(f64) -> f64, first_cell: &[f64]) -> Vec<String> {
    let c = csv(dir);
    let three = c.contains_key("Z");
    let mut types = Vec::new();
    for (name, ty, v) in arrays(dir) {
        let mut pairs: Vec<(&str, usize, usize)> = match name.as_str() {
            "Points" => vec![("X", 3, 0), ("Y", 3, 1)],
            "velocity" => vec![("vx", 3, 0), ("vy", 3, 1)],
            "evp" | "sxx" | "syy" | "szz" | "sxy" | "syz" | "szx" => vec![(name.as_str(), 1, 0)],
            "connectivity" => {
                assert_eq!(ty, "Int32");
                assert_eq!(v[..first_cell.len()], *first_cell);
                continue;
            }
            _ => continue,
        };
        if three && name == "Points" {
            pairs.push(("Z", 3, 2));
        }
        if three && name == "velocity" {
            pairs.push(("vz", 3, 2));
        }
        types.push(ty.clone());
        for (col, stride, k) in pairs {
            let want = &c[col];
            assert_eq!(v.len(), stride * want.len(), "{name}");
            for (i, w) in want.iter().enumerate() {
                assert_eq!(v[stride * i + k].to_bits(), round(*w).to_bits(), "{name} ({col}) at particle {i}: {} vs {w:e}", v[stride * i + k]);
            }
        }
    }
    types
}

/// The first quad of the specimen's 21 x 41 lattice: particles 0, 1, 22, 21 (counter-clockwise).
const QUAD: [f64; 4] = [0.0, 1.0, 22.0, 21.0];
/// The first hexahedron of the block's 11 x 41 x 11 lattice: the quad 0, 1, 12, 11 of the bottom
/// plane, then the same quad one plane up (`+ 11 x 41 = 451`).
const HEX: [f64; 8] = [0.0, 1.0, 12.0, 11.0, 451.0, 452.0, 463.0, 462.0];

/// Runs the shipped case `file` with `set` and checks its last snapshot: every field against
/// `fields.csv` (see [`compare`]), and its `floats` float arrays all of type `ty`. With `Float32`
/// also that the rounding is visible (some stress differs from its f64 value; else the check
/// proves nothing).
fn check(file: &str, tag: &str, set: &[&str], first_cell: &[f64], floats: usize, ty: &str) {
    let d = run(file, tag, set);
    let round: fn(f64) -> f64 = if ty == "Float32" { |x| x as f32 as f64 } else { |x| x };
    let types = compare(&d, round, first_cell);
    assert_eq!(types.len(), floats);
    assert!(types.iter().all(|t| t == ty), "{types:?}");
    if ty == "Float32" {
        assert!(csv(&d)["syy"].iter().any(|&x| x as f32 as f64 != x));
    }
}

#[test]
fn snapshots_are_float32_by_default_each_value_the_csv_rounded() {
    check("specimen_2d.toml", "f32", &[], &QUAD, 7, "Float32");
}

#[test]
fn vtu_precision_f64_keeps_the_csv_bit_for_bit() {
    check("specimen_2d.toml", "f64", &["output.vtu_precision=f64"], &QUAD, 7, "Float64");
}

/// The 3D block through the same writer: hexahedra, all six stresses and the z components
/// (nine float arrays checked), `Float32` by default, `Float64` bit for bit on request.
#[test]
fn a_block_has_the_same_precisions() {
    check("block3d_pulse.toml", "block-f32", &[], &HEX, 9, "Float32");
    check("block3d_pulse.toml", "block-f64", &["output.vtu_precision=f64"], &HEX, 9, "Float64");
}

#[test]
fn a_bad_vtu_precision_is_refused() {
    let spec = case("specimen_2d.toml");
    let o = tsph(&["run", spec.to_str().unwrap(), "--out", "/nonexistent/never-written", "--set", "output.vtu_precision=double"]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("output.vtu_precision") && e.contains("\"f32\" or \"f64\""), "{e}");
}

/// A body that is not the whole box (the plate with a hole): every point array of the VTU has one
/// tuple per point written, the particles of the body; `von_mises`, `pressure` and the strain
/// had one per lattice slot (issue 26), so ParaView read them shifted past the first slot left out.
/// Expected values: `fields.csv` (another writer, one row per particle of the body) and the
/// definitions `sqrt(3 J2)` and `-tr(sigma)/3`; `Float64` arrays, so the strain is the CSV's bit
/// for bit.
#[test]
fn a_body_has_every_array_on_its_particles_only() {
    let d = run("plate_hole.toml", "body", &["geometry.nx=21", "geometry.ny=41", "time.dt=4e-5", "time.end=3e-3", "output.vtu_precision=f64"]);
    let c = csv(&d);
    let n = c["X"].len();
    assert!(n < 21 * 41, "the hole takes particles out: {n}");
    let a = arrays(&d);
    let names: Vec<&str> = a.iter().map(|x| x.0.as_str()).collect();
    for want in ["velocity", "displacement", "evp", "sxx", "syy", "szz", "sxy", "von_mises", "pressure", "exx", "eyy", "ezz", "exy"] {
        assert!(names.contains(&want), "{want} missing: {names:?}");
    }
    for (name, _, v) in &a {
        let comps = match name.as_str() {
            "connectivity" | "offsets" | "types" => continue,
            "Points" | "velocity" | "displacement" => 3,
            _ => 1,
        };
        assert_eq!(v.len(), comps * n, "{name}: {} values for {n} points", v.len());
    }
    let get = |k: &str| &a.iter().find(|x| x.0 == k).unwrap().2;
    for k in ["exx", "eyy", "ezz", "exy"] {
        let (v, w) = (get(k), &c[k]);
        // `ezz` is zero in plane strain; the in-plane components must not be (else this proves
        // nothing).
        assert!(k == "ezz" || w.iter().any(|&x| x != 0.0), "{k} is zero everywhere: the check proves nothing");
        for i in 0..n {
            assert_eq!(v[i].to_bits(), w[i].to_bits(), "{k} at particle {i}: {} vs {}", v[i], w[i]);
        }
    }
    let (vm, p) = (get("von_mises"), get("pressure"));
    for i in 0..n {
        let (xx, yy, zz, xy) = (c["sxx"][i], c["syy"][i], c["szz"][i], c["sxy"][i]);
        let want = (0.5 * ((xx - yy).powi(2) + (yy - zz).powi(2) + (zz - xx).powi(2)) + 3.0 * xy * xy).sqrt();
        let scale = xx.abs() + yy.abs() + zz.abs() + xy.abs() + 1.0;
        assert!((vm[i] - want).abs() <= 1e-12 * scale, "von Mises at particle {i}: {} vs {want}", vm[i]);
        assert!((p[i] + (xx + yy + zz) / 3.0).abs() <= 1e-12 * scale, "pressure at particle {i}");
    }
    let _ = std::fs::remove_dir_all(&d);
}
