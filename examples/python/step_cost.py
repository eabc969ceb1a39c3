"""The cost of stepping through Python against the command (docs/python.md, "Cost"): the 81 x 161
specimen, N steps, `tsph run` and `run.step(N)` alternating REPS times, minima; then
`run.fields()` timed. Run from the repository's root after `cargo build --release -p tsph-host`:

    python examples/python/step_cost.py [N] [REPS]
"""

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import tsph

N = int(sys.argv[1]) if len(sys.argv) > 1 else 1000
REPS = int(sys.argv[2]) if len(sys.argv) > 2 else 5
EXE = os.environ.get("TSPH_BIN", "target/release/tsph")
CASE = "host/cases/specimen_2d.toml"
sets = {"geometry.nx": 81, "geometry.ny": 161, "time.dt": 1e-5, "time.end": N * 1e-5, "output.interval": N * 1e-5}
case = tsph.Case.load(CASE)
for k, v in sets.items():
    case.set(k, v)
out = tempfile.mkdtemp()
args = [EXE, "run", CASE, "--out", out, "--force", "--quiet"] + [a for k, v in sets.items() for a in ("--set", f"{k}={v!r}")]
command, python = [], []
for rep in range(REPS):
    subprocess.run(args, check=True, capture_output=True)
    s = json.load(open(os.path.join(out, "summary.json")))
    command.append(s["wall_seconds"])  # the run loop, recording history.csv
    run = tsph.Run(case)
    t0 = time.perf_counter()
    run.step(N)
    python.append(time.perf_counter() - t0)
    print(f"rep {rep}: command {command[-1]:.3f} s, python {python[-1]:.3f} s", flush=True)
ft = []
for _ in range(30):
    t0 = time.perf_counter()
    run.fields()
    ft.append(time.perf_counter() - t0)
print(f"{N} steps of 81 x 161 ({s['n_real']} real particles): command {min(command):.4f} s, python {min(python):.4f} s, ratio {min(python) / min(command):.4f}")
print(f"fields(): min {min(ft) * 1e3:.3f} ms, median {statistics.median(ft) * 1e3:.3f} ms")
