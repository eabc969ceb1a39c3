//! The VTU snapshots' precision (`output.vtu_precision`): `Float32` arrays by default, each value
//! the nearest `f32` to the one `fields.csv` holds (the CSV keeps full precision), `Float64` on
//! request, bit for bit the CSV's; cell indices `Int32`. Read back here from the file's own
//! layout (the binary arrays decompressed with zlib); CI reads them with meshio too
//! (`.ci/vtu_check.py`).

use std::collections::HashMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;

fn case(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("cases").join(name)
}

fn run(name: &str, set: &[&str]) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tsph-vtu-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    let mut c = Command::new(env!("CARGO_BIN_EXE_tsph"));
    c.arg("run").arg(case("specimen_2d.toml")).arg("--out").arg(&d).arg("--quiet");
    for s in set {
        c.args(["--set", s]);
    }
    let o = c.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    d
}

/// `fields.csv` by column.
fn csv(dir: &Path) -> HashMap<String, Vec<f64>> {
    let text = std::fs::read_to_string(dir.join("fields.csv")).unwrap();
    let mut lines = text.lines();
    let names: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut cols: HashMap<String, Vec<f64>> = names.iter().map(|n| (n.clone(), Vec::new())).collect();
    for l in lines {
        for (n, v) in names.iter().zip(l.split(',')) {
            cols.get_mut(n).unwrap().push(v.parse().unwrap());
        }
    }
    cols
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
/// rounds it; returns the float types the arrays have.
fn compare(dir: &Path, round: fn(f64) -> f64) -> Vec<String> {
    let c = csv(dir);
    let mut types = Vec::new();
    for (name, ty, v) in arrays(dir) {
        let pairs: Vec<(&str, usize, usize)> = match name.as_str() {
            "Points" => vec![("X", 3, 0), ("Y", 3, 1)],
            "velocity" => vec![("vx", 3, 0), ("vy", 3, 1)],
            "evp" | "sxx" | "syy" | "szz" | "sxy" => vec![(name.as_str(), 1, 0)],
            "connectivity" => {
                assert_eq!(ty, "Int32");
                // The first quad of the 21 x 41 lattice: particles 0, 1, 22, 21.
                assert_eq!(v[..4], [0.0, 1.0, 22.0, 21.0]);
                continue;
            }
            _ => continue,
        };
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

#[test]
fn snapshots_are_float32_by_default_each_value_the_csv_rounded() {
    let d = run("f32", &[]);
    let types = compare(&d, |x| x as f32 as f64);
    assert_eq!(types.len(), 7);
    assert!(types.iter().all(|t| t == "Float32"), "{types:?}");
    // The rounding is visible: some stress differs from its f64 value (else the test proves nothing).
    let c = csv(&d);
    assert!(c["syy"].iter().any(|&x| x as f32 as f64 != x));
}

#[test]
fn vtu_precision_f64_keeps_the_csv_bit_for_bit() {
    let d = run("f64", &["output.vtu_precision=f64"]);
    let types = compare(&d, |x| x);
    assert!(types.iter().all(|t| t == "Float64"), "{types:?}");
}

#[test]
fn a_bad_vtu_precision_is_refused() {
    let o = Command::new(env!("CARGO_BIN_EXE_tsph"))
        .arg("run")
        .arg(case("specimen_2d.toml"))
        .args(["--out", "/nonexistent/never-written", "--set", "output.vtu_precision=double"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("output.vtu_precision") && e.contains("\"f32\" or \"f64\""), "{e}");
}
