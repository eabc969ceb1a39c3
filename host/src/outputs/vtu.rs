//! VTU snapshots (VTK XML unstructured grid) of every geometry: the real particles as points
//! (reference positions, with the displacement as a vector to warp by) and the lattice cells as
//! lines (1D, `dims[1] == 1`), quads (2D) or hexahedra (3D, `nz > 1`); in a body that is not the
//! whole box, only the particles and cells that exist (no node outside the body). Binary (`output.vtu =
//! "binary"`, the default: each array zlib-compressed and appended raw) or ASCII; float arrays
//! `Float32` unless `output.vtu_precision = "f64"` (see `Floats`); and the `.pvd` collection of
//! a run's snapshots.

use crate::error::{io, RunError};
use crate::outputs::write::write_atomic;
use crate::case::setup::Setup;
use crate::outputs::snapshot::Snapshot;
use crate::outputs::svg::esc;
use std::fmt::Write;
use std::path::Path;

/// Names of the stress components in the layout `xx, yy, zz, xy, yz, zx` (the first four in 1D
/// and 2D, all six in 3D).
pub const STRESS: [&str; 6] = ["sxx", "syy", "szz", "sxy", "syz", "szx"];

/// The VTU snapshot of `sn` in the case's encoding (`output.vtu`) and precision
/// (`output.vtu_precision`).
pub fn bytes(s: &Setup, sn: &Snapshot) -> Vec<u8> {
    if s.vtu_ascii {
        ascii(sn, s.vtu_f64).into_bytes()
    } else {
        binary(sn, s.vtu_f64)
    }
}

/// Writes `DIR/<case>.pvd`, the ParaView collection of the VTU snapshots.
pub fn write_pvd(s: &Setup, out: &Path, vtu: &[(f64, String)]) -> Result<(), RunError> {
    let mut o = String::new();
    let _ = writeln!(o, r#"<?xml version="1.0"?>"#);
    let _ = writeln!(o, r#"<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">"#);
    let _ = writeln!(o, "<Collection>");
    for (t, f) in vtu {
        let _ = writeln!(o, r#"<DataSet timestep="{t:e}" group="" part="0" file="{}"/>"#, esc(f));
    }
    let _ = writeln!(o, "</Collection></VTKFile>");
    let p = out.join(format!("{}.pvd", s.name));
    write_atomic(&p, o.as_bytes()).map_err(io(&p))
}

/// One float array of a snapshot: its values as `f64`, written as `Float32` (each value rounded
/// to the nearest `f32`) unless `full` asks for `Float64` or a value lies outside `f32`'s finite
/// range (then the whole array is `Float64`, so no value turns into an infinity on disk).
struct Floats {
    f32: bool,
    values: Vec<f64>,
}

impl Floats {
    fn new(values: Vec<f64>, full: bool) -> Self {
        let f32 = !full && values.iter().all(|&x| (x as f32).is_finite());
        Floats { f32, values }
    }

    fn vtk_type(&self) -> &'static str {
        if self.f32 {
            "Float32"
        } else {
            "Float64"
        }
    }

    fn bytes(&self) -> Vec<u8> {
        if self.f32 {
            self.values.iter().flat_map(|&x| (x as f32).to_le_bytes()).collect()
        } else {
            self.values.iter().flat_map(|&x| x.to_le_bytes()).collect()
        }
    }

    /// Shortest round-trip decimals of the values as written, `per_line` to a line.
    fn ascii(&self, o: &mut String, per_line: usize) {
        for (k, &x) in self.values.iter().enumerate() {
            let sep = if (k + 1) % per_line.max(1) == 0 { '\n' } else { ' ' };
            let _ = if self.f32 { write!(o, "{:e}{sep}", x as f32) } else { write!(o, "{x:e}{sep}") };
        }
    }
}

/// The corners of every lattice cell in VTK's order, with the corners per cell and the VTK cell
/// type: lines (type 3) in 1D, quads (type 9, counter-clockwise) in 2D, hexahedra (type 12: the
/// bottom face counter-clockwise, then the top face) in 3D.
fn lattice_cells(nx: usize, ny: usize, nz: usize) -> (Vec<usize>, usize, u8) {
    let cx = nx.saturating_sub(1);
    let (cy, cz) = (ny.saturating_sub(1), nz.saturating_sub(1));
    if nz > 1 {
        let idx = |i: usize, j: usize, k: usize| i + nx * (j + ny * k);
        let mut c = Vec::with_capacity(8 * cx * cy * cz);
        for k in 0..cz {
            for j in 0..cy {
                for i in 0..cx {
                    c.extend([
                        idx(i, j, k),
                        idx(i + 1, j, k),
                        idx(i + 1, j + 1, k),
                        idx(i, j + 1, k),
                        idx(i, j, k + 1),
                        idx(i + 1, j, k + 1),
                        idx(i + 1, j + 1, k + 1),
                        idx(i, j + 1, k + 1),
                    ]);
                }
            }
        }
        (c, 8, 12)
    } else if ny == 1 {
        ((0..cx).flat_map(|i| [i, i + 1]).collect(), 2, 3)
    } else {
        let mut c = Vec::with_capacity(4 * cx * cy);
        for j in 0..cy {
            for i in 0..cx {
                let a = i + nx * j;
                c.extend([a, a + 1, a + 1 + nx, a + nx]);
            }
        }
        (c, 4, 9)
    }
}

/// The cells of a body that is not the whole box: of the lattice cells `all` (`per_cell` corners
/// each, in lattice order), those that exist, their corners renumbered to the points that exist
/// (a cell with a corner that does not exist, which the lattice never makes, is left out).
fn body_cells(s: &Snapshot, all: &[usize], per_cell: usize) -> Vec<usize> {
    let mut new = vec![usize::MAX; s.reference.len()];
    let mut k = 0;
    for (i, slot) in new.iter_mut().enumerate() {
        if s.exists(i) {
            *slot = k;
            k += 1;
        }
    }
    all.chunks(per_cell)
        .enumerate()
        .filter(|(c, corners)| s.cell_exists(*c) && corners.iter().all(|&q| new[q] != usize::MAX))
        .flat_map(|(_, corners)| corners.iter().map(|&q| new[q]))
        .collect()
}

/// The arrays of a snapshot's VTU: the lattice cells and, as 3-component vectors (z = 0 below
/// 3D) or scalars, the points (reference positions), `velocity`, `displacement`, `evp` and the
/// stresses (`sxx`, `syy`, `szz`, `sxy`; in 3D also `syz`, `szx`), `von_mises`, `pressure` and
/// the total strain ([`crate::outputs::strain::push_vtu_arrays`]); for a body of several
/// materials also `material`, each particle's material index.
///
/// In a body that is not the whole box the points are the real particles that exist
/// ([`Snapshot::exists`], in lattice order) and the cells the lattice cells that do (the virtual
/// particles, [`Snapshot::cell_exists`]: every corner of such a cell exists), their corners
/// renumbered; the whole box's VTU is every lattice node and cell, as before.
/// The point arrays of a snapshot's VTU, in the file's order, by name with their components per
/// particle, and their values for every real particle's lattice slot (lattice order, `k` values
/// per slot; the VTU holds the rows of the particles that exist, [`Snapshot::exists`]):
/// `velocity` and `displacement` (3 components, zero beyond the case's dimension), `evp`, the
/// stress components of [`STRESS`] (four in 1D and 2D, six in 3D), `von_mises`, `pressure`, the
/// total strain components (once the snapshot has them, [`crate::outputs::strain`]) and, for a
/// body of several materials, `material` (the index into `tsph check`'s list of materials).
pub fn point_arrays(s: &Snapshot) -> Vec<(&'static str, usize, Vec<f64>)> {
    let n = s.reference.len();
    let three = s.nz > 1;
    let z = |v: &[f64], i: usize| v.get(i).copied().unwrap_or(0.0);
    let vec3 = |f: &dyn Fn(usize) -> [f64; 3]| (0..n).flat_map(f).collect::<Vec<f64>>();
    let scalar = |f: &dyn Fn(usize) -> f64| (0..n).map(f).collect::<Vec<f64>>();
    let mut a = vec![
        ("velocity", 3, vec3(&|i| {
            let v = s.fields[i].v;
            [v[0], v[1], if three { v[2] } else { 0.0 }]
        })),
        ("displacement", 3, vec3(&|i| [s.disp[i][0], s.disp[i][1], z(&s.z_disp, i)])),
        ("evp", 1, scalar(&|i| s.fields[i].evp)),
    ];
    for (c, name) in STRESS.iter().enumerate().take(if three { 6 } else { 4 }) {
        a.push((name, 1, scalar(&|i| s.fields[i].s[c])));
    }
    crate::outputs::strain::push_vtu_arrays(s, &mut |name, v| a.push((name, 1, v)));
    if !s.material.is_empty() {
        a.push(("material", 1, scalar(&|i| f64::from(s.material.get(i).copied().unwrap_or(0)))));
    }
    a
}

struct VtuArrays {
    /// Points written.
    points_n: usize,
    cells: usize,
    per_cell: usize,
    cell_type: u8,
    /// Corner indices of every cell, in VTK's order.
    connectivity: Vec<usize>,
    points: Floats,
    point_data: Vec<(&'static str, usize, Floats)>,
}

impl VtuArrays {
    fn of(s: &Snapshot, full: bool) -> Self {
        let [nx, ny] = s.dims;
        let (mut connectivity, per_cell, cell_type) = lattice_cells(nx, ny, s.nz);
        // The particles that exist (all of them for the whole box).
        let ids: Vec<usize> = (0..s.reference.len()).filter(|&i| s.exists(i)).collect();
        if !(s.present.is_empty() && s.cells.is_empty()) {
            connectivity = body_cells(s, &connectivity, per_cell);
        }
        let vec3 = |f: &dyn Fn(usize) -> [f64; 3]| Floats::new(ids.iter().flat_map(|&i| f(i)).collect(), full);
        let z = |v: &[f64], i: usize| v.get(i).copied().unwrap_or(0.0);
        // Every array of every lattice slot, kept for the particles written.
        let point_data = point_arrays(s)
            .into_iter()
            .map(|(name, k, v)| (name, k, Floats::new(ids.iter().flat_map(|&i| v.get(k * i..k * (i + 1)).unwrap_or(&[]).iter().copied()).collect(), full)))
            .collect();
        let points = vec3(&|i| [s.reference[i][0], s.reference[i][1], z(&s.z_reference, i)]);
        VtuArrays { points_n: ids.len(), cells: connectivity.len() / per_cell, per_cell, cell_type, connectivity, points, point_data }
    }

    /// `Int32` for the cells' indices and offsets while they fit, else `Int64`.
    fn int32(&self) -> bool {
        self.per_cell * self.cells <= i32::MAX as usize && self.connectivity.iter().all(|&q| q <= i32::MAX as usize)
    }
}

/// The VTU of a snapshot, ASCII (`output.vtu = "ascii"`): the arrays of [`binary`] as text,
/// shortest round-trip decimals.
pub fn ascii(s: &Snapshot, full: bool) -> String {
    let a = VtuArrays::of(s, full);
    let n = a.points_n;
    let int = if a.int32() { "Int32" } else { "Int64" };
    let mut o = String::with_capacity(200 * n);
    let _ = writeln!(o, r#"<?xml version="1.0"?>"#);
    let _ = writeln!(o, r#"<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian">"#);
    let _ = writeln!(o, "<UnstructuredGrid>");
    let _ = writeln!(o, r#"<FieldData><DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" format="ascii">{:e}</DataArray></FieldData>"#, s.t);
    let _ = writeln!(o, r#"<Piece NumberOfPoints="{n}" NumberOfCells="{}">"#, a.cells);
    let _ = writeln!(o, r#"<Points><DataArray type="{}" NumberOfComponents="3" format="ascii">"#, a.points.vtk_type());
    a.points.ascii(&mut o, 3);
    let _ = writeln!(o, "</DataArray></Points>");
    let _ = writeln!(o, "<Cells>");
    let _ = writeln!(o, r#"<DataArray type="{int}" Name="connectivity" format="ascii">"#);
    for cell in a.connectivity.chunks(a.per_cell) {
        for (k, q) in cell.iter().enumerate() {
            let _ = write!(o, "{}{q}", if k > 0 { " " } else { "" });
        }
        o.push('\n');
    }
    let _ = writeln!(o, "</DataArray>");
    let _ = writeln!(o, r#"<DataArray type="{int}" Name="offsets" format="ascii">"#);
    for c in 0..a.cells {
        let _ = writeln!(o, "{}", a.per_cell * (c + 1));
    }
    let _ = writeln!(o, "</DataArray>");
    let _ = writeln!(o, r#"<DataArray type="UInt8" Name="types" format="ascii">"#);
    for _ in 0..a.cells {
        let _ = writeln!(o, "{}", a.cell_type);
    }
    let _ = writeln!(o, "</DataArray></Cells>");
    let _ = writeln!(o, r#"<PointData Scalars="evp" Vectors="velocity">"#);
    for (name, nc, f) in &a.point_data {
        let comps = if *nc > 1 { format!(r#" NumberOfComponents="{nc}""#) } else { String::new() };
        let _ = writeln!(o, r#"<DataArray type="{}" Name="{name}"{comps} format="ascii">"#, f.vtk_type());
        f.ascii(&mut o, *nc);
        let _ = writeln!(o, "</DataArray>");
    }
    let _ = writeln!(o, "</PointData>");
    let _ = writeln!(o, "</Piece></UnstructuredGrid></VTKFile>");
    o
}

/// The VTU of a snapshot in binary form: the arrays appended raw after the XML header, each one
/// zlib-compressed as one block (VTK's `vtkZLibDataCompressor`, `header_type` `UInt64`: block
/// count 1, uncompressed size twice, compressed size, then the deflate stream). ParaView and
/// meshio read it natively. Float arrays are `Float32` (the values of `fields.csv` rounded to the
/// nearest `f32`) unless `full`, then bit for bit those of `fields.csv`; cell indices are `Int32`
/// while they fit.
pub fn binary(s: &Snapshot, full: bool) -> Vec<u8> {
    use flate2::{write::ZlibEncoder, Compression};
    use std::io::Write as _;
    let a = VtuArrays::of(s, full);
    let n = a.points_n;
    let int32 = a.int32();
    let ints = |it: &mut dyn Iterator<Item = usize>| -> Vec<u8> {
        if int32 {
            it.flat_map(|q| (q as i32).to_le_bytes()).collect()
        } else {
            it.flat_map(|q| (q as i64).to_le_bytes()).collect()
        }
    };
    let int = if int32 { "Int32" } else { "Int64" };
    let mut arrays: Vec<(&str, &str, usize, Vec<u8>)> = vec![
        ("Points", a.points.vtk_type(), 3, a.points.bytes()),
        ("connectivity", int, 1, ints(&mut a.connectivity.iter().copied())),
        ("offsets", int, 1, ints(&mut (0..a.cells).map(|c| a.per_cell * (c + 1)))),
        ("types", "UInt8", 1, vec![a.cell_type; a.cells]),
    ];
    for (name, nc, f) in &a.point_data {
        arrays.push((name, f.vtk_type(), *nc, f.bytes()));
    }
    let mut blob = Vec::new();
    let mut offsets = Vec::new();
    for (_, _, _, raw) in &arrays {
        offsets.push(blob.len());
        let mut z = ZlibEncoder::new(Vec::new(), Compression::default());
        let _ = z.write_all(raw);
        let packed = z.finish().unwrap_or_default();
        for h in [1u64, raw.len() as u64, raw.len() as u64, packed.len() as u64] {
            blob.extend_from_slice(&h.to_le_bytes());
        }
        blob.extend_from_slice(&packed);
    }
    let da = |k: usize| {
        let (name, ty, nc, _) = &arrays[k];
        let comps = if *nc > 1 { format!(r#" NumberOfComponents="{nc}""#) } else { String::new() };
        let name = if *name == "Points" { String::new() } else { format!(r#" Name="{name}""#) };
        format!(r#"<DataArray type="{ty}"{name}{comps} format="appended" offset="{}"/>"#, offsets[k])
    };
    let mut o = String::new();
    let _ = writeln!(o, r#"<?xml version="1.0"?>"#);
    let _ = writeln!(o, r#"<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64" compressor="vtkZLibDataCompressor">"#);
    let _ = writeln!(o, "<UnstructuredGrid>");
    let _ = writeln!(o, r#"<FieldData><DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" format="ascii">{:e}</DataArray></FieldData>"#, s.t);
    let _ = writeln!(o, r#"<Piece NumberOfPoints="{n}" NumberOfCells="{}">"#, a.cells);
    let _ = writeln!(o, "<Points>{}</Points>", da(0));
    let _ = writeln!(o, "<Cells>{}{}{}</Cells>", da(1), da(2), da(3));
    let _ = writeln!(o, r#"<PointData Scalars="evp" Vectors="velocity">"#);
    for k in 4..arrays.len() {
        let _ = writeln!(o, "{}", da(k));
    }
    let _ = writeln!(o, "</PointData>");
    let _ = writeln!(o, "</Piece></UnstructuredGrid>");
    let _ = write!(o, r#"<AppendedData encoding="raw">"#);
    o.push('_');
    let mut b = o.into_bytes();
    b.extend_from_slice(&blob);
    b.extend_from_slice(b"\n</AppendedData>\n</VTKFile>\n");
    b
}
#[cfg(test)]
mod tests {
    use super::Floats;

    /// A value beyond `f32`'s range (3.4e38) would be an infinity on disk: the whole array is
    /// then written as `Float64`. Values in range are rounded to the nearest `f32`.
    #[test]
    fn float32_unless_a_value_does_not_fit() {
        let a = Floats::new(vec![0.1, -2.5e5, 1e-50], false);
        assert_eq!(a.vtk_type(), "Float32");
        assert_eq!(a.bytes()[..4], 0.1f32.to_le_bytes());
        assert_eq!(a.bytes()[8..], 0.0f32.to_le_bytes()); // underflow rounds to zero, finite
        let b = Floats::new(vec![0.1, 1e39], false);
        assert_eq!((b.vtk_type(), b.bytes().len()), ("Float64", 16));
        assert_eq!(Floats::new(vec![0.1], true).vtk_type(), "Float64");
        let mut o = String::new();
        a.ascii(&mut o, 3);
        assert_eq!(o, "1e-1 -2.5e5 0e0\n");
    }
}

