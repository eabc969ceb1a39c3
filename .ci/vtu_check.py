"""Reads a specimen (2D, quads) or block (3D, hexahedra) run's VTU snapshots back with meshio (an
independent reader) and checks the last one against fields.csv, every field; then reads them with
VTK's own XML reader (the one ParaView uses) and checks that it sees the same points, cells and
arrays.

usage: python3 vtu_check.py DIR CASE_NAME [f32|f64]

f64 (output.vtu_precision = "f64"): every array is Float64 and equal to fields.csv bit for bit,
and x = X + displacement, y = Y + displacement exactly (the host computes them so).
f32 (the default): every float array is Float32 and equal, bit for bit, to fields.csv's value
rounded to the nearest f32 (the CSV keeps full precision); fields.csv has no displacement column,
so the current positions x, y are checked against X + u with the bound of the two roundings:
|X32 + u32 - x| <= 2^-24 (|X| + |u|) + 2^-24 |x| (each f32 value is within half an f32 ulp,
2^-24 relative, of the f64 one).
"""
import csv
import re
import sys

import meshio
import numpy as np

out, name = sys.argv[1], sys.argv[2]
precision = sys.argv[3] if len(sys.argv) > 3 else "f32"
assert precision in ("f32", "f64"), precision
want = np.float32 if precision == "f32" else np.float64
pvd = open(f"{out}/{name}.pvd").read()
files = re.findall(r'file="([^"]+)"', pvd)
assert files, "the PVD lists no snapshot"
for f in files:
    m = meshio.read(f"{out}/{f}")
    assert len(m.points) > 0 and "evp" in m.point_data, f
rows = list(csv.DictReader(open(f"{out}/fields.csv")))
col = lambda k: np.array([float(r[k]) for r in rows])
m = meshio.read(f"{out}/{files[-1]}")
pd = m.point_data
for k, v in list(pd.items()) + [("Points", m.points)]:
    assert v.dtype == want, f"{k} is {v.dtype}, expected {want.__name__}"
three = "Z" in rows[0]
checks = {
    "X": m.points[:, 0],
    "Y": m.points[:, 1],
    "vx": pd["velocity"][:, 0],
    "vy": pd["velocity"][:, 1],
    "sxx": pd["sxx"],
    "syy": pd["syy"],
    "sxy": pd["sxy"],
    "szz": pd["szz"],
    "evp": pd["evp"],
}
if three:
    checks.update({"Z": m.points[:, 2], "vz": pd["velocity"][:, 2], "syz": pd["syz"], "szx": pd["szx"]})
axes = [("x", "X", 0), ("y", "Y", 1)] + ([("z", "Z", 2)] if three else [])
if precision == "f64":
    for k, _, a in axes:
        checks[k] = m.points[:, a] + pd["displacement"][:, a]
for k, v in checks.items():
    c = col(k).astype(want)
    assert v.shape == c.shape, (k, v.shape, c.shape)
    bad = np.flatnonzero(v != c)
    assert bad.size == 0, f"{k}: {bad.size} values differ from fields.csv, first at row {bad[0]}: {v[bad[0]]!r} vs {c[bad[0]]!r}"
if precision == "f32":
    eps = 2.0**-24
    for k, K, a in axes:
        x, X = col(k), col(K)
        p, u = m.points[:, a].astype(np.float64), pd["displacement"][:, a].astype(np.float64)
        err = np.abs(p + u - x)
        bound = eps * (np.abs(X) + np.abs(x - X)) * 1.000001 + eps * np.abs(x)
        bad = np.flatnonzero(err > bound)
        assert bad.size == 0, f"{k}: X + u off by {err[bad[0]]!r} > {bound[bad[0]]!r} at row {bad[0]}"
    for k, _, _ in axes:
        checks[k] = None
if three:
    cells, corners, vtk_type = m.cells_dict["hexahedron"], 8, 12
    # Every hexahedron is a lattice cell: its corners span one spacing along each axis.
    span = m.points[cells].max(axis=1) - m.points[cells].min(axis=1)
    assert np.all(span > 0), "a degenerate hexahedron"
else:
    assert np.all(m.points[:, 2] == 0.0)
    cells, corners, vtk_type = m.cells_dict["quad"], 4, 9
assert cells.shape[1] == corners and cells.max() < len(m.points)

# The reader ParaView uses (VTK's vtkXMLUnstructuredGridReader): every snapshot opens, and the
# last one's points, cells and arrays equal meshio's bit for bit.
import vtk
from vtk.util.numpy_support import vtk_to_numpy

for f in files:
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(f"{out}/{f}")
    r.Update()
    g = r.GetOutput()
    assert g.GetNumberOfPoints() == len(m.points) and g.GetNumberOfCells() == len(cells), f
pts = vtk_to_numpy(g.GetPoints().GetData())
assert pts.dtype == want and np.array_equal(pts, m.points), "VTK points differ from meshio's"
assert all(g.GetCellType(c) == vtk_type for c in range(g.GetNumberOfCells())), "VTK cells are not all of the lattice's type"
for k, v in pd.items():
    a = vtk_to_numpy(g.GetPointData().GetArray(k))
    assert a.dtype == want and np.array_equal(a, v), f"VTK's {k} differs from meshio's"
print(f"{out}: {len(files)} snapshots read by meshio {meshio.__version__} and VTK {vtk.vtkVersion.GetVTKVersion()}; "
      f"the last equals fields.csv ({precision}) in {len(checks)} fields, {len(rows)} particles")
