#!/usr/bin/env python3
"""Peer baseline for `tsph bench`: the same TSPH step on the specimen lattice in plain NumPy/SciPy.

The four operators are sparse CSR matrices holding the weights tsph itself uses (written by
`cargo run --release --example dump_operators -- NX NY STEPS FILE`); the step is eq. 32 and 34
of the paper with the corrected operators in difference form, plane-strain elasticity, the
Perzyna source with tsph's rate cap, and the specimen's boundary conditions applied in order
(the mean over the step for the half-step own values, the value at t^{n+1} for the new state).
Each kind of work is one vectorised call over all particles (`csr @ dense`, NumPy element-wise
arithmetic): what a careful SciPy user writes.

    python3 tools/scipy_peer.py check FILE             # state after the dump's steps vs tsph's
    python3 tools/scipy_peer.py time FILE [--steps K]  # particle-steps per second
    python3 tools/scipy_peer.py alternate FILE --tsph BIN [--tsph BIN2] --only specimen_81x161 [--rounds 5]

`alternate` runs `BIN bench --only W --method tsph --json` and the SciPy step in turn, `rounds`
times each, and prints min and median particle-steps per second of each and their ratios.

Requires numpy and scipy (pip install numpy scipy).
"""

import argparse
import json
import statistics
import subprocess
import sys
import time

import numpy as np
import scipy.sparse as sp

# Columns of the unknowns: sxx, syy, szz, sxy, vx, vy, evp (the 2D components of tsph's Fields).
S, V, EVP = [0, 1, 2, 3], [4, 5], 6
# Stress index of the pair (a, b) in 2D: xx 0, yy 1, xy 3.
SIDX = {(0, 0): 0, (1, 1): 1, (0, 1): 3, (1, 0): 3}


def load(path):
    d = {}
    with open(path) as f:
        for line in f:
            name, count, *vals = line.split()
            a = np.array(vals, dtype=np.float64)
            if a.size != int(count):
                sys.exit(f"{path}: `{name}` has {a.size} values, header says {count}")
            d[name] = a
    return d


class Peer:
    def __init__(self, d):
        self.nx, self.ny = int(d["nx"][0]), int(d["ny"][0])
        self.dt = float(d["dt"][0])
        rho, young, lam, g, y0, hard, flu, expo, res = d["material"]
        self.rho, self.lam, self.g = rho, lam, g
        self.y0, self.hard, self.flu, self.expo, self.res = y0, hard, flu, expo, res
        self.nr = len(d["mask"])
        self.nv = len(d["r2v.ptr"]) - 1

        def csr(name, w, nsrc):
            ptr = d[f"{name}.ptr"].astype(np.int64)
            ix = d[f"{name}.index"].astype(np.int64)
            return sp.csr_matrix((w, ix, ptr), shape=(len(ptr) - 1, nsrc))

        self.r2v = csr("r2v", d["r2v.weight"], self.nr)
        self.v2r = csr("v2r", d["v2r.weight"], self.nv)
        self.r2v_g = [csr("r2v_grad", d["r2v_grad.wx"], self.nr), csr("r2v_grad", d["r2v_grad.wy"], self.nr)]
        self.v2r_g = [csr("v2r_grad", d["v2r_grad.wx"], self.nv), csr("v2r_grad", d["v2r_grad.wy"], self.nv)]
        self.r2v_own = np.stack([d["r2v_grad.ownx"], d["r2v_grad.owny"]], axis=1)
        self.v2r_own = np.stack([d["v2r_grad.ownx"], d["v2r_grad.owny"]], axis=1)
        mask = d["mask"].astype(np.int64)
        c = d["conditions"].reshape(-1, 4)
        # (column, particles, value, duration) per condition, in order.
        self.conds = []
        for k, (kind, comp, value, dur) in enumerate(c):
            col = V[int(comp)] if kind == 0 else S[int(comp)]
            self.conds.append((col, np.nonzero(mask & (1 << k))[0], value, dur))
        self.ref = d
        self.reset()

    def reset(self):
        self.step_no = 0
        self.u = np.zeros((self.nr, 7))
        self.disp = np.zeros((self.nr, 2))
        self.apply(self.u, "at", 0.0, 0.0)
        self.src = self.source(self.u)

    @staticmethod
    def value(value, dur, how, t0, t1):
        if dur < 0:
            return value
        if how == "at":
            return value if t1 < dur * (1.0 - 1e-9) else 0.0
        tol = 1e-9 * dur
        dd = dur
        if abs(t1 - dd) <= tol:
            dd = t1
        if abs(t0 - dd) <= tol:
            dd = t0
        on = max(min(dd, t1) - max(t0, 0.0), 0.0)
        return value * on / (t1 - t0)

    def apply(self, u, how, t0, t1):
        for col, idx, value, dur in self.conds:
            u[idx, col] = self.value(value, dur, how, t0, t1)

    def source(self, u):
        """Perzyna source (stress rate 4 components + evp rate), capped as tsph caps it."""
        s = u[:, 0:4]
        p = (s[:, 0] + s[:, 1] + s[:, 2]) / 3.0
        dev = s.copy()
        dev[:, 0:3] -= p[:, None]
        q = 1.5 * (dev[:, 0] ** 2 + dev[:, 1] ** 2 + dev[:, 2] ** 2 + 2.0 * dev[:, 3] ** 2)
        f0 = np.maximum(self.y0 + self.hard * u[:, EVP], self.res)
        if not np.all(f0 > 0):
            raise RuntimeError("yield stress softened to zero")
        f = np.sqrt(q)
        out = np.zeros((u.shape[0], 5))
        yl = f > f0
        if np.any(yl):
            fy, f0y = f[yl], f0[yl]
            x = (fy - f0y) / f0y
            phi = x if self.expo == 1.0 else (np.ones_like(x) if self.expo == 0.0 else x ** self.expo)
            stiff = 3.0 * self.g
            rate = np.minimum(self.flu * phi, (fy - f0y) / (stiff * self.dt))
            out[yl, 4] = rate
            out[yl, 0:4] = (-stiff * rate / fy)[:, None] * dev[yl]
        return out

    def rates(self, own, data, G, o, src):
        """dU/dt at the targets from the sources `data` (difference-form gradients with own
        values `own`), plus the interpolated Perzyna source `src`."""
        cols = [0, 1, 3, 4, 5]  # sxx, syy, sxy, vx, vy: what the rates read
        gr = [o[:, k : k + 1] * own[:, cols] + G[k] @ data[:, cols] for k in range(2)]
        # gr[k][:, c]: d/dx_k of column cols[c].
        gsxx, gsyy, gsxy, gvx, gvy = range(5)
        exx = gr[0][:, gvx]
        eyy = gr[1][:, gvy]
        exy = 0.5 * (gr[1][:, gvx] + gr[0][:, gvy])
        tr = exx + eyy
        r = np.empty((own.shape[0], 7))
        r[:, 0] = self.lam * tr + 2 * self.g * exx + src[:, 0]
        r[:, 1] = self.lam * tr + 2 * self.g * eyy + src[:, 1]
        r[:, 2] = self.lam * tr + src[:, 2]
        r[:, 3] = 2 * self.g * exy + src[:, 3]
        r[:, 4] = (gr[0][:, gsxx] + gr[1][:, gsxy]) / self.rho
        r[:, 5] = (gr[0][:, gsxy] + gr[1][:, gsyy]) / self.rho
        # tsph floors the evp rate at 0 (evp never decreases; NaN is kept): lanes::rates.
        r[:, 6] = np.maximum(src[:, 4], 0.0)
        return r

    def step(self):
        dt, t = self.dt, self.step_no * self.dt
        # Step 1: virtual particles at t^{n+1/2}.
        uv = self.r2v @ self.u
        sv = self.r2v @ self.src
        uv += 0.5 * dt * self.rates(uv, self.u, self.r2v_g, self.r2v_own, sv)
        if not np.all(np.isfinite(uv)):
            raise RuntimeError("non-finite virtual state")
        srcv = self.source(uv)
        # Step 2: real particles at t^{n+1}.
        own = self.v2r @ uv
        sr = self.v2r @ srcv
        self.apply(own, "mean", t, t + dt)
        self.u += dt * self.rates(own, uv, self.v2r_g, self.v2r_own, sr)
        self.disp += dt * own[:, V]
        self.apply(self.u, "at", t, t + dt)
        if not np.all(np.isfinite(self.u)):
            raise RuntimeError("non-finite real state")
        self.src = self.source(self.u)
        self.step_no += 1

    def check(self):
        self.reset()
        n = int(self.ref["steps"][0])
        for _ in range(n):
            self.step()
        names = ["s0", "s1", "s2", "s3", "v0", "v1", "evp"]
        worst = 0.0
        for c, nm in enumerate(names):
            ref = self.ref[f"final.{nm}"]
            scale = max(np.max(np.abs(ref)), 1e-300)
            err = np.max(np.abs(self.u[:, c] - ref)) / scale
            print(f"{nm:>4}: max |peer - tsph| / max |tsph| = {err:.2e}  (max |tsph| {scale:.3e})")
            worst = max(worst, err)
        return worst

    def time(self, steps, batches=5):
        """Fastest of `batches` equal batches, particle-steps per second (as tsph bench)."""
        self.reset()
        self.step()  # warm-up
        best = float("inf")
        per = max(steps // batches, 1)
        for _ in range(batches):
            t0 = time.perf_counter()
            for _ in range(per):
                self.step()
            best = min(best, (time.perf_counter() - t0) / per)
        return self.nr / best


def tsph_rate(binary, only):
    out = subprocess.run([binary, "bench", "--only", only, "--method", "tsph", "--json"], check=True, capture_output=True, text=True).stdout
    w = json.loads(out)["workloads"]
    w = [x for x in w if x["threads"] == 1]
    return w[0]["particle_steps_per_second"], w[0]["checksum"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=["check", "time", "alternate"])
    ap.add_argument("file")
    ap.add_argument("--steps", type=int, default=0, help="steps timed (default: tsph bench's count for the lattice)")
    ap.add_argument("--tsph", action="append", default=[], help="tsph binary (repeat to alternate several)")
    ap.add_argument("--only", default=None, help="tsph bench workload (default specimen_NXxNY, specimen_2d for 21 x 41)")
    ap.add_argument("--rounds", type=int, default=5)
    a = ap.parse_args()
    peer = Peer(load(a.file))
    only = a.only or ("specimen_2d" if (peer.nx, peer.ny) == (21, 41) else f"specimen_{peer.nx}x{peer.ny}")
    steps = a.steps or {"specimen_2d": 2000, "specimen_81x161": 200, "specimen_201x401": 30, "specimen_401x801": 16}.get(only, 100)
    if a.what == "check":
        worst = peer.check()
        print(f"worst {worst:.2e}")
        sys.exit(0 if worst < 1e-8 else 1)
    if a.what == "time":
        r = peer.time(steps)
        print(f"scipy {only}: {r:.3e} particle-steps/s ({1e9 / r:.1f} ns/particle-step)")
        return
    if not a.tsph:
        sys.exit("alternate needs --tsph BIN")
    rates = {b: [] for b in a.tsph}
    rates["scipy"] = []
    sums = {}
    for k in range(a.rounds):
        for b in a.tsph:
            r, c = tsph_rate(b, only)
            rates[b].append(r)
            sums[b] = c
        rates["scipy"].append(peer.time(steps))
        print(f"round {k + 1}: " + ", ".join(f"{n} {v[-1]:.3e}" for n, v in rates.items()), flush=True)
    print(f"\n{only}, particle-steps/s, {a.rounds} rounds alternating")
    print("| program | min | median | max | median / scipy median |")
    print("|---|---|---|---|---|")
    sm = statistics.median(rates["scipy"])
    for n, v in rates.items():
        print(f"| {n} | {min(v):.3e} | {statistics.median(v):.3e} | {max(v):.3e} | {statistics.median(v) / sm:.2f} |")
    for b in a.tsph:
        print(f"checksum {b}: {sums[b]}")


if __name__ == "__main__":
    main()
