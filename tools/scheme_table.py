#!/usr/bin/env python3
"""Measures a shock-capturing scheme on the tests of docs/shock-capturing.md (issue 25).

Usage: tools/scheme_table.py LIMITER [energy1d|energy2d|energy3d|fronts|order|ricker|plane] ...
Each test runs `target/release/tsph run` with `--set scheme.limiter=LIMITER` and prints one line.
Energy: change of kinetic + elastic energy from the end of a 4 ms `sin^2` load (4.04 ms) to
38 / 76 / 152 ms after it, free faces (and the largest value on the way). Fronts: the paper's bar
(`host/cases/bar_elastic.toml`), L1 / overshoot / undershoot of `sigma_L` from summary.json.
Ricker: a 4 m bar, 200 Hz, 20 / 40 / 80 particles per wavelength, C = 0.5, stress at x = 2 m
against the load delayed by 2 m / c. Plane wave: `host/cases/plane_wave_2d.toml` at C 0.37 / 0.99.
"""
import csv, json, math, os, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "target/release/tsph")
MAT = '[material]\ndensity = 2000.0\nyoung = 8.0e7\npoisson = 0.25\nmodel = "elastic"\n'


def sin2():
    p = 4e-3
    ts = [p * k / 14 for k in range(15)] + [1.01 * p]
    vs = [math.sin(math.pi * k / 14) ** 2 for k in range(15)] + [0.0]
    return '{ shape = "table", t = [%s], value = [%s] }' % (", ".join("%e" % t for t in ts), ", ".join("%e" % v for v in vs))


def run(text, lim, sets, name):
    d = tempfile.mkdtemp(prefix=name + "_", dir="/tmp/exp")
    f = os.path.join(d, name + ".toml")
    open(f, "w").write(text)
    out = os.path.join(d, "out")
    cmd = [BIN, "run", f, "--out", out, "--set", "scheme.limiter=" + lim] + sum([["--set", s] for s in sets], [])
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(" ".join(cmd) + "\n" + r.stderr)
    return out


def rows(path):
    with open(path) as fh:
        rd = csv.reader(fh)
        names = next(rd)
        return names, [[float(x) for x in r] for r in rd]


def energy(text, lim, ends, name, extra=()):
    res = []
    out = run(text, lim, ["time.end=%e" % (4.04e-3 + max(ends)), "output.interval=1.0"] + list(extra), name)
    names, rs = rows(os.path.join(out, "energy.csv"))
    t, ke, el = names.index("t"), names.index("kinetic"), names.index("elastic")
    after = [r for r in rs if r[t] > 4.04e-3 + 1e-9]
    e0 = after[0][ke] + after[0][el]
    top = -1e9
    for end in sorted(ends):
        sel = [r for r in after if r[t] <= 4.04e-3 + end + 1e-9]
        e1 = sel[-1][ke] + sel[-1][el]
        top = max([top] + [(r[ke] + r[el] - e0) / e0 for r in sel])
        res.append("%g ms %+.2f %% (max %+.2f %%)" % (end * 1e3, 100 * (e1 - e0) / e0, 100 * top))
    return res


def square(n):
    s = '[case]\nkind = "specimen2d"\n[geometry]\nwidth = 0.4\nheight = 0.4\nnx = %d\nny = %d\n' % (n, n) + MAT
    for f in ["x-", "x+", "y-"]:
        s += '[[boundary]]\nface = "%s"\ntype = "free"\n' % f
    s += '[[boundary]]\nface = "y+"\ntype = "traction"\nnormal = -1e5\ntime = %s\n' % sin2()
    return s + "[time]\ndt = %e\nend = 0.08\n[output]\ninterval = 1.0\n" % (4e-4 / (n - 1))


def cube(n):
    s = '[case]\nkind = "block3d"\n[geometry]\nwidth = 0.4\nheight = 0.4\ndepth = 0.4\nnx = %d\nny = %d\nnz = %d\n' % (n, n, n) + MAT
    for f in ["x-", "x+", "y-", "z-", "z+"]:
        s += '[[boundary]]\nface = "%s"\ntype = "free"\n' % f
    s += '[[boundary]]\nface = "y+"\ntype = "traction"\nnormal = -1e5\ntime = %s\n' % sin2()
    return s + "[time]\ndt = %e\nend = 0.08\n[output]\ninterval = 1.0\n" % (4e-4 / (n - 1))


def bar1d(courant):
    s = '[case]\nkind = "bar1d"\n[geometry]\nlength = 1.0\nparticles = 100\n[material]\ndensity = 2000.0\nyoung = 8.0e7\nmodel = "elastic"\n'
    s += '[[boundary]]\nface = "x-"\ntype = "traction"\nnormal = -1e5\ntime = %s\n[[boundary]]\nface = "x+"\ntype = "free"\n' % sin2()
    return s + "[time]\ndt = %e\nend = 0.1\n" % (courant / 99 / 200)


def front(lim, courant, particles=100):
    text = open(os.path.join(ROOT, "host/cases/bar_elastic.toml")).read()
    out = run(text, lim, ["time.dt=%r" % (courant / (particles - 1) / 200), "geometry.particles=%d" % particles], "bar_%g_%d" % (courant, particles))
    m = json.load(open(os.path.join(out, "summary.json")))["metrics"]["sigma_L"]
    return m["l1"], m["overshoot"], m["undershoot"]


def ricker(lim, ppw):
    f0, c, delay = 200.0, 200.0, 1.5 / 200.0
    dx = c / f0 / ppw
    n = round(4.0 / dx) + 1
    text = ('[case]\nkind = "bar1d"\n[geometry]\nlength = 4.0\nparticles = %d\n[material]\ndensity = 2000.0\nyoung = 8.0e7\nmodel = "elastic"\n' % n
            + '[[boundary]]\nface = "x-"\ntype = "traction"\nnormal = -1e5\ntime = { shape = "ricker", frequency = %r, delay = %e }\n' % (f0, delay)
            + '[[boundary]]\nface = "x+"\ntype = "absorbing"\n[time]\ndt = %e\nend = %e\n[[probe]]\nname = "s_mid"\nfield = "sigma"\nx = 2.0\n' % (0.5 * dx / c, delay + 2.0 / c + 1.5 / f0))
    out = run(text, lim, [], "ricker_%d" % ppw)
    names, rs = rows(os.path.join(out, "history.csv"))
    it, js = names.index("t"), names.index("s_mid")

    def exact(t):
        a = (math.pi * f0 * (t - 2.0 / c - delay)) ** 2
        return -1e5 * (1 - 2 * a) * math.exp(-a)
    num = sum(abs(r[js] - exact(r[it])) for r in rs)
    den = sum(abs(exact(r[it])) for r in rs)
    peak = min(r[js] for r in rs) / -1e5 - 1
    return num / den, peak


def plane(lim, courant, nx=21, ny=41):
    """L1 / overshoot / undershoot of `syy_bottom` against the doubled P pulse (2 ms, as shipped)."""
    text = open(os.path.join(ROOT, "host/cases/plane_wave_2d.toml")).read()
    m = 8e7 * 0.7 / (1.3 * 0.4)
    cp = math.sqrt(m / 2000.0)
    dt = courant / (ny - 1) / cp
    out = run(text, lim, ["time.dt=%r" % dt, "geometry.nx=%d" % nx, "geometry.ny=%d" % ny], "plane_%g" % courant)
    names, rs = rows(os.path.join(out, "history.csv"))
    it, js = names.index("t"), names.index("syy_bottom")
    peak = -2 * 2000.0 * cp

    def ex(t):
        return peak if 1 / cp < t < 1 / cp + 2e-3 else 0.0
    num = den = 0.0
    ymin = ymax = 0.0
    for r in rs:
        e = 0.5 * (ex(r[it] - 1e-12) + ex(r[it] + 1e-12))
        num += abs(r[js] - e)
        den += abs(e)
        ymin, ymax = min(ymin, r[js]), max(ymax, r[js])
    return "L1 %.4f over %.3g under %.3g" % (num / den, max(0, peak - ymin) / -peak, max(0, ymax) / -peak)


def dt_of(text):
    for line in text.splitlines():
        if line.strip().startswith("dt"):
            return line.split("=")[1].split("#")[0].strip()


def main():
    lim = sys.argv[1]
    for what in sys.argv[2:]:
        if what == "energy1d":
            for c in [0.5, 0.99]:
                print(lim, "1D bar C %g:" % c, energy(bar1d(c), lim, [0.096], "e1d_%g" % c), flush=True)
        elif what == "energy2d":
            print(lim, "2D square 21:", energy(square(21), lim, [0.038, 0.076, 0.152], "e2d"), flush=True)
        elif what == "energy3d":
            print(lim, "3D cube 21:", energy(cube(21), lim, [0.038, 0.076, 0.152], "e3d"), flush=True)
        elif what == "energy3d76":
            print(lim, "3D cube 21:", energy(cube(21), lim, [0.038, 0.076], "e3d"), flush=True)
        elif what == "fronts":
            for c in [0.15, 0.3, 0.5, 0.7, 0.9, 0.99, 1.0]:
                print(lim, "bar C %g: L1 %.4g over %.4g under %.4g" % ((c,) + front(lim, c)), flush=True)
        elif what == "order":
            l = [front(lim, 0.5, n)[0] for n in [100, 199, 397]]
            print(lim, "bar order C 0.5: L1 %s order %.2f / %.2f" % (l, math.log2(l[0] / l[1]), math.log2(l[1] / l[2])), flush=True)
        elif what == "ricker":
            r = [ricker(lim, p) for p in [20, 40, 80]]
            print(lim, "Ricker: L1 %s order %.2f / %.2f peaks %s" % (["%.4g" % x[0] for x in r], math.log2(r[0][0] / r[1][0]), math.log2(r[1][0] / r[2][0]),
                                                                     ["%+.3f %%" % (100 * x[1]) for x in r]), flush=True)
        elif what == "plane":
            for c in [0.37, 0.99]:
                print(lim, "plane wave C %g:" % c, plane(lim, c), flush=True)


if __name__ == "__main__":
    main()
