"""Bit identity: `tsph.run` and the `tsph run` command give the same checksums (and the same
files) on the paper's four cases."""

import json
import subprocess

import pytest

import tsph
from conftest import case_path, tsph_command

PAPER = ["bar_elastic", "bar_perzyna_n0", "bar_perzyna_n2", "specimen_2d"]


@pytest.mark.parametrize("name", PAPER)
def test_tsph_run_is_the_command(name, tmp_path):
    exe = tsph_command()
    if exe is None:
        pytest.skip("no tsph command: build it (cargo build --release -p tsph-host) or set TSPH_BIN")
    cmd_dir, py_dir = tmp_path / "command", tmp_path / "python"
    subprocess.run([exe, "run", case_path(name), "--out", str(cmd_dir), "--quiet"], check=True, capture_output=True)
    s = tsph.run(tsph.Case.load(case_path(name)), out=py_dir)
    c = json.loads((cmd_dir / "summary.json").read_text())
    p = json.loads((py_dir / "summary.json").read_text())
    assert s == p
    assert p["checksum"] == c["checksum"] and p["complete"] and c["complete"]
    for k in ("case_hash", "steps", "max_speed", "first_yield_time", "energy_balance_error", "metrics", "band"):
        assert p.get(k) == c.get(k), k
    # The same files, byte for byte (summary.json differs in its wall time only).
    files = sorted(f.relative_to(cmd_dir) for f in cmd_dir.rglob("*") if f.is_file())
    assert files == sorted(f.relative_to(py_dir) for f in py_dir.rglob("*") if f.is_file())
    for f in files:
        if f.name not in ("summary.json", "tsph.lock"):
            assert (cmd_dir / f).read_bytes() == (py_dir / f).read_bytes(), f


def test_sets_are_the_commands_overrides(tmp_path):
    exe = tsph_command()
    if exe is None:
        pytest.skip("no tsph command")
    subprocess.run([exe, "run", case_path("bar_perzyna_n2"), "--out", str(tmp_path / "c"), "--quiet",
                    "--set", "material.fluidity=5.0", "--set", "geometry.particles=60"], check=True, capture_output=True)
    case = tsph.Case.load(case_path("bar_perzyna_n2"))
    case.set("material.fluidity", 5.0)
    case.set("geometry.particles", 60)
    s = tsph.run(case, out=tmp_path / "p")
    c = json.loads((tmp_path / "c" / "summary.json").read_text())
    assert (s["checksum"], s["case_hash"]) == (c["checksum"], c["case_hash"])


@pytest.mark.parametrize("sets", [["time.dt=-1.0"], ["material.young=-5.0"], ["probe.x=3.0"]])
def test_case_errors_are_the_commands(sets):
    exe = tsph_command()
    if exe is None:
        pytest.skip("no tsph command")
    args = [exe, "check", case_path("bar_elastic")]
    for s in sets:
        args += ["--set", s]
    r = subprocess.run(args, capture_output=True, text=True)
    case = tsph.Case.load(case_path("bar_elastic"))
    if r.returncode == 2 and "probe" not in sets[0]:
        for s in sets:
            k, v = s.split("=")
            case.set(k, float(v))
        with pytest.raises(tsph.CaseError) as e:
            case.check()
        assert r.stderr.strip() == f"error: {e.value}"
    else:
        # `probe` is an array of tables: the command refuses the key itself.
        assert r.returncode == 2 and "array of tables" in r.stderr.replace("arrays of tables", "array of tables")
        with pytest.raises(tsph.CaseError) as e:
            case.set("probe.x", 3.0)
        assert e.value.key == "probe.x" and "probe[0].x" in e.value.message
