"""Sweeps: local processes by default, a Dask LocalCluster when given one."""

import json

import pytest

import tsph
from conftest import case_path


def amplitudes(values):
    out = []
    for v in values:
        c = tsph.Case.load(case_path("bar_perzyna_n0"))
        c.set("loading.velocity", v)
        out.append(c)
    return out


def test_sweep_local_processes(tmp_path):
    cases = amplitudes([0.5, 1.0])
    bad = tsph.Case.load(case_path("bar_elastic"))
    bad.set("time.dt", 2e-4)
    bad.set("time.allow_unstable", True)  # blows up: its folder is marked incomplete
    rows = tsph.sweep(cases + [bad], out=tmp_path, workers=2)
    assert [r["complete"] for r in rows] == [True, True, False]
    assert "blow-up" in rows[2]["failure"]
    for r, c in zip(rows[:2], cases):
        assert r == {**json.loads((tmp_path / r["folder"].split("/")[-1] / "summary.json").read_text()), "folder": r["folder"]}
    assert rows[0]["folder"].endswith("000-bar_perzyna_n0") and rows[0]["checksum"] != rows[1]["checksum"]
    # The same checksum as one run in this process.
    assert rows[1]["checksum"] == tsph.run(cases[1], out=tmp_path / "one")["checksum"]


def test_sweep_on_a_dask_local_cluster(tmp_path):
    distributed = pytest.importorskip("distributed")
    cases = amplitudes([0.5, 1.0])
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            rows = tsph.sweep({"slow": cases[0], "fast": cases[1]}, out=tmp_path, client=client)
    assert [r["complete"] for r in rows] == [True, True]
    assert rows[0]["folder"].endswith("slow") and (tmp_path / "fast" / "history.csv").exists()
    local = tsph.run(cases[0], out=tmp_path / "local")
    assert rows[0]["checksum"] == local["checksum"]
