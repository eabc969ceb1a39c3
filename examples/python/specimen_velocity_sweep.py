"""A sweep of the 2D specimen's load velocity on a Dask LocalCluster: band angle and first-yield
time against the velocity (docs/python.md). Run from the repository's root:

    pip install ./python dask distributed matplotlib
    python examples/python/specimen_velocity_sweep.py
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from distributed import Client, LocalCluster

import tsph

if __name__ == "__main__":
    velocities = [0.6, 0.8, 1.0, 1.2, 1.4]
    cases = {}
    for v in velocities:
        c = tsph.Case.load("host/cases/specimen_2d.toml")
        c.set("loading.velocity", v)
        cases[f"v{v:g}"] = c
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster, Client(cluster) as client:
        rows = tsph.sweep(cases, out="out/specimen_velocity", client=client, force=True)
    angle = [r["band"]["angle_deg"] if r.get("band") else float("nan") for r in rows]
    first = [r["first_yield_time"] * 1e3 if r.get("first_yield_time") else float("nan") for r in rows]
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.5))
    a.plot(velocities, angle, "o-")
    a.set_xlabel("load velocity [m/s]")
    a.set_ylabel("band angle [deg]")
    b.plot(velocities, first, "o-")
    b.set_xlabel("load velocity [m/s]")
    b.set_ylabel("first yield [ms]")
    fig.tight_layout()
    fig.savefig("out/specimen_velocity/sweep.png", dpi=120)
    for v, r in zip(velocities, rows):
        print(f"v = {v:4.2f} m/s: complete {r['complete']}, first yield {r['first_yield_time']}, band angle {r.get('band', {}).get('angle_deg')}")
