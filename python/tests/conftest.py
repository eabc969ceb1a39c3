"""Shared paths and helpers of the Python package's tests (run with pytest on the installed wheel)."""

import os
import shutil
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
CASES = REPO / "host" / "cases"


def case_path(name):
    return str(CASES / f"{name}.toml")


@pytest.fixture
def cases():
    return CASES


def tsph_command():
    """The `tsph` command to compare with: $TSPH_BIN, else the workspace's release build, else
    one on PATH (None if there is none)."""
    env = os.environ.get("TSPH_BIN")
    if env:
        return env
    built = REPO / "target" / "release" / "tsph"
    if built.exists():
        return str(built)
    return shutil.which("tsph")


def history_checksum(probes):
    """The `checksum` of summary.json (FNV-1a 64 over the probe samples, row by row, in probe
    order) of a `Run.probes()` dict."""
    import numpy as np

    cols = [v for k, v in probes.items() if k != "t"]
    data = np.column_stack(cols).astype("<f8").tobytes() if cols else b""
    h = 0xCBF29CE484222325
    for b in data:
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return f"{h:016x}"
