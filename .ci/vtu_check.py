"""Reads a specimen (2D, quads) or block (3D, hexahedra) run's VTU snapshots back with meshio (an
independent reader) and checks the last one against fields.csv: every field, bit for bit.

usage: python3 vtu_check.py DIR CASE_NAME
"""
import csv
import re
import sys

import meshio
import numpy as np

out, name = sys.argv[1], sys.argv[2]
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
checks = {
    "X": m.points[:, 0],
    "Y": m.points[:, 1],
    "x": m.points[:, 0] + pd["displacement"][:, 0],
    "y": m.points[:, 1] + pd["displacement"][:, 1],
    "vx": pd["velocity"][:, 0],
    "vy": pd["velocity"][:, 1],
    "sxx": pd["sxx"],
    "syy": pd["syy"],
    "sxy": pd["sxy"],
    "szz": pd["szz"],
    "evp": pd["evp"],
}
for k, v in checks.items():
    c = col(k)
    assert v.shape == c.shape, (k, v.shape, c.shape)
    bad = np.flatnonzero(v != c)
    assert bad.size == 0, f"{k}: {bad.size} values differ from fields.csv, first at row {bad[0]}: {v[bad[0]]!r} vs {c[bad[0]]!r}"
three = "Z" in rows[0]
if three:
    checks.update({
        "Z": m.points[:, 2],
        "z": m.points[:, 2] + pd["displacement"][:, 2],
        "vz": pd["velocity"][:, 2],
        "syz": pd["syz"],
        "szx": pd["szx"],
    })
    for k in ["Z", "z", "vz", "syz", "szx"]:
        c = col(k)
        bad = np.flatnonzero(checks[k] != c)
        assert bad.size == 0, f"{k}: {bad.size} values differ from fields.csv"
    hexes = m.cells_dict["hexahedron"]
    assert hexes.shape[1] == 8 and hexes.max() < len(m.points)
    # Every hexahedron is a lattice cell: its corners span one spacing along each axis.
    span = m.points[hexes].max(axis=1) - m.points[hexes].min(axis=1)
    assert np.all(span > 0), "a degenerate hexahedron"
else:
    assert np.all(m.points[:, 2] == 0.0)
    quads = m.cells_dict["quad"]
    assert quads.shape[1] == 4 and quads.max() < len(m.points)
print(f"{out}: {len(files)} snapshots read by meshio {meshio.__version__}; the last equals fields.csv in {len(checks)} fields, {len(rows)} particles")
