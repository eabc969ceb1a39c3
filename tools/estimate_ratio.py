#!/usr/bin/env python3
"""How good `tsph check`'s run-time estimate is: for every shipped case, the estimate that
`tsph check` prints ("run time about ...") against the wall time of `tsph run` of the same case
(the whole process: setup, steps, snapshots, end outputs), as a Markdown table for
docs/guide.md ("How long a run takes"). Each run goes into a temporary folder, removed after.

usage: [TSPH=path/to/tsph] python3 tools/estimate_ratio.py [case.toml ...]
  (default: every host/cases/*.toml)
"""
import glob, os, re, shutil, subprocess, sys, tempfile, time

tsph = os.environ.get("TSPH", "target/release/tsph")
cases = sys.argv[1:] or sorted(glob.glob("host/cases/*.toml"))
unit = {"us": 1e-6, "ms": 1e-3, "s": 1.0, "min": 60.0, "h": 3600.0}


def seconds(text):
    m = re.search(r"run time\s+about ([0-9.]+) (us|ms|s|min|h)\b", text)
    return float(m.group(1)) * unit[m.group(2)]


print("| case | estimate [s] | run [s] | run / estimate |")
print("|---|---|---|---|")
for case in cases:
    check = subprocess.run([tsph, "check", case], capture_output=True, text=True, check=True).stdout
    est = seconds(check)
    out = tempfile.mkdtemp(prefix="tsph-estimate-")
    t0 = time.perf_counter()
    subprocess.run([tsph, "run", case, "--out", out, "--force"], capture_output=True, check=True)
    wall = time.perf_counter() - t0
    shutil.rmtree(out, ignore_errors=True)
    name = os.path.basename(case)[:-5]
    print(f"| {name} | {est:.3g} | {wall:.3g} | {wall / est:.2f} |", flush=True)
