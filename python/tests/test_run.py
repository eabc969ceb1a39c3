"""Runs stepped from Python: a bar, a specimen, a 3D block; fields, probes, energy; the same
history as `tsph.run` writes."""

import json

import numpy as np
import pytest

import tsph
from conftest import case_path, history_checksum


def test_bar_steps_probes_energy_and_fields(tmp_path):
    c = tsph.Case.load(case_path("bar_elastic"))
    run = tsph.Run(c)
    assert (run.steps, run.time, run.total_steps, run.dt) == (0, 0.0, 240, 5e-5)
    assert run.step(40) == 40
    assert run.time == pytest.approx(2e-3)
    f = run.fields()
    assert f["positions"].shape == (100, 1) and f["stress"].shape == (100, 6)
    assert f["grid"] == (100,) and f["t"] == pytest.approx(2e-3)
    # sxx at x = 0.2 m, 2 ms in: the 1 m/s push, -rho c v = -4e5 Pa (the host's doc example).
    i = int(np.argmin(abs(f["positions"][:, 0] - 0.2)))
    assert f["sxx"][i] == pytest.approx(-4e5, rel=0.1)
    assert np.array_equal(f["sxx"], f["stress"][:, 0])
    assert np.allclose(f["deformed"], f["positions"] + f["displacement"])
    assert run.run_to(6e-3) == 80 and run.steps == 120
    assert run.run_to_end() == 120 and run.step(5) == 0
    p = run.probes()
    assert list(p) == ["t", "sigma_L", "v_mid"] and p["t"].shape == (241,)
    e = run.energy()
    assert list(e) == ["t", "kinetic", "elastic", "dissipated", "work", "balance"]
    assert e["t"].shape == (241,) and e["work"][-1] > 0
    # The same history (and so the same checksum) as the run into a folder.
    s = tsph.run(c, out=tmp_path / "bar")
    assert s["complete"] and history_checksum(p) == s["checksum"]
    assert json.loads((tmp_path / "bar" / "summary.json").read_text())["checksum"] == s["checksum"]
    run.close()
    with pytest.raises(ValueError):
        run.step(1)


def test_specimen_fields_on_the_lattice():
    c = tsph.Case.load(case_path("specimen_2d"))
    run = tsph.Run(c)
    run.run_to(5e-3)
    f = run.fields()
    n = 21 * 41
    for k in ("positions", "displacement", "velocity"):
        assert f[k].shape == (n, 2) and f[k].dtype == np.float64
    assert f["grid"] == (41, 21)
    evp = f["evp"].reshape(f["grid"])
    y = f["positions"][:, 1].reshape(f["grid"])
    assert np.all(y[:, 0] == y[:, -1])  # rows of constant y
    assert evp.max() > 0  # yielded by 5 ms (first yield at about 4 ms)
    assert set(f) >= {"sxx", "syy", "szz", "sxy", "evp", "stress", "deformed"}
    assert "syz" not in f


def test_block_3d_small():
    c = tsph.Case.load(case_path("block3d_pulse"))
    for k, v in {"geometry.nx": 5, "geometry.ny": 11, "geometry.nz": 5, "geometry.width": 0.4, "geometry.depth": 0.4,
                 "time.dt": 1e-4, "time.end": 2e-3, "output.plane_z": 0.2}.items():
        c.set(k, v)
    c.set("probe[0].x", 0.2)
    c.set("probe[0].z", 0.2)
    c.set("probe[1].x", 0.2)
    c.set("probe[1].z", 0.2)
    run = tsph.Run(c)
    run.run_to_end()
    f = run.fields()
    assert f["positions"].shape == (5 * 11 * 5, 3) and f["grid"] == (5, 11, 5)
    assert {"syz", "szx"} <= set(f)
    # The pulse pushes the top face down: it moves down, the bottom is still.
    z = f["displacement"][:, 1].reshape(f["grid"])
    assert z[:, -1, :].mean() < 0 and np.all(z[:, 0, :] == 0)
    assert list(run.probes()) == ["t", "syy_bottom", "vy_mid", "bottom_traction"]


def test_newmark_has_no_fields():
    c = tsph.Case.load(case_path("bar_elastic"))
    c.set("case.method", "newmark")
    c.set("scheme.limiter", "none")
    run = tsph.Run(c)
    run.step(10)
    assert run.energy() is None
    with pytest.raises(ValueError):
        run.fields()
    assert run.probes()["t"].shape == (11,)


def test_numerical_failure_raises_run_error():
    c = tsph.Case.load(case_path("bar_elastic"))
    c.set("time.dt", 2e-4)  # Courant 4: unstable, allowed
    c.set("time.allow_unstable", True)
    run = tsph.Run(c)
    with pytest.raises(tsph.RunError) as e:
        run.run_to_end()
    assert "blow-up" in str(e.value)
    assert 0 < run.steps < run.total_steps


def _vtu_point_data(path):
    """The point arrays of an ASCII VTU (`output.vtu = "ascii"`), read from the file's own text:
    {name: (n, components) float64 array}, and its points."""
    import re

    text = open(path).read()
    n = int(re.search(r'NumberOfPoints="(\d+)"', text).group(1))
    pts = re.search(r'<Points><DataArray[^>]*>(.*?)</DataArray>', text, re.S).group(1)
    pd = re.search(r"<PointData[^>]*>(.*?)</PointData>", text, re.S).group(1)
    arrays = {}
    for m in re.finditer(r'<DataArray type="\w+" Name="(\w+)"(?: NumberOfComponents="(\d)")? format="ascii">(.*?)</DataArray>', pd, re.S):
        k = int(m.group(2) or 1)
        arrays[m.group(1)] = np.array(m.group(3).split(), dtype=np.float64).reshape(n, k)
    return np.array(pts.split(), dtype=np.float64).reshape(n, 3), arrays


@pytest.mark.parametrize(
    "name, overrides",
    [
        # A body with a hole (slots left out: `present`), 2D strain, von Mises, pressure.
        ("plate_hole", {"geometry.nx": 21, "geometry.ny": 41, "time.dt": 4e-5, "time.end": 3e-3}),
        # A bar of two materials: the 1D `strain` and `material`.
        ("two_material_bar", {}),
    ],
)
def test_fields_hold_every_array_of_the_vtu(tmp_path, name, overrides):
    """`run.fields()` holds every array the run's VTU snapshots hold, by the same names, equal to
    the VTU's values. Expected values: the last snapshot of `tsph.run` of the same case, read back
    from its ASCII file (f64, shortest round-trip decimals: exact), not from the package."""
    c = tsph.Case.load(case_path(name))
    for k, v in overrides.items():
        c.set(k, v)
    c.set("output.vtu", "ascii")
    c.set("output.vtu_precision", "f64")
    s = tsph.run(c, out=tmp_path / name)
    assert s["complete"]
    last = sorted((tmp_path / name / "vtu").glob("*.vtu"))[-1]
    points, arrays = _vtu_point_data(last)
    run = tsph.Run(c)
    run.run_to_end()
    f = run.fields()
    keep = f["present"]
    assert keep.dtype == np.bool_ and keep.shape == (f["positions"].shape[0],)
    assert keep.sum() == points.shape[0]
    if name == "plate_hole":
        assert not keep.all()  # the hole
    d = f["positions"].shape[1]
    assert np.array_equal(points[:, :d], f["positions"][keep])
    missing = set(arrays) - set(f)
    assert not missing, f"in the VTU, not in fields(): {missing}"
    for k, v in arrays.items():
        got = np.asarray(f[k], dtype=np.float64)[keep].reshape(v.shape[0], -1)
        if k in ("velocity", "displacement"):  # D columns in fields(), 3 in the VTU
            assert np.all(v[:, got.shape[1]:] == 0)
            v = v[:, : got.shape[1]]
        assert np.array_equal(got, v), k
    assert {"von_mises", "pressure"} <= set(arrays)
    assert ("strain" if d == 1 else "exx") in arrays
    if name == "two_material_bar":
        assert "material" in arrays and f["material"].dtype == np.uint8 and len(set(f["material"])) > 1
    assert np.any(arrays["strain" if d == 1 else "exx"] != 0)
