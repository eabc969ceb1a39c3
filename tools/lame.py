#!/usr/bin/env python3
"""The thick cylinder under internal pressure (Lame) benchmark of docs/validation.md.

Quarter annulus, inner radius a = 10 mm, outer b = B_OVER_A a (default 2), centred at the
origin: symmetry faces x = 0 and y = 0, an internal pressure p = 1 MPa on the bore ramped over
RISE (`[[boundary]] surface = "bore"`, a pressure on a curved surface), the outer surface free;
elastic aluminium (E = 70 GPa, nu = 0.33, rho = 2700 kg/m3), plane strain, Courant number 0.5 of
the P wave, mass-proportional damping of rate ALPHA (dynamic relaxation) to END. Compares the
radial and hoop stress along two radii, theta = 0 (the nodes on the symmetry face y = 0) and
theta = 45 degrees (the nodes on the diagonal), with Lame's solution

    sigma_r = A - B / r^2,  sigma_t = A + B / r^2,  A = p a^2 / (b^2 - a^2),  B = p a^2 b^2 / (b^2 - a^2)

(tension positive: sigma_r = -p at r = a, 0 at r = b). Errors are given over p for sigma_r (it
vanishes at the outer surface) and relative to the local exact value for sigma_t.

usage: [TSPH=path/to/tsph] [B_OVER_A=2] [RISE=20e-6] [END=50e-6] [MARGIN=2] [TRACTION=extrapolated]
       [SETS="key=value ..."] python3 tools/lame.py N [ALPHA]
  N         spacings across the wall (10, 20, 40, ...)
  ALPHA     the damping rate [1/s] (default 7.7e5: twice the breathing mode's angular frequency,
            critical; docs/validation.md)
  MARGIN    spacings of the lattice's box beyond the outer radius (default 2)
  TRACTION  `[body] traction`: `extrapolated` (default, as host/cases/thick_cylinder.toml) or `nodes`
  SETS      extra --set overrides for the run
  CASE      run this case file instead of writing one (its a, b, N must be the arguments')
At N = 20 with the defaults the case is host/cases/thick_cylinder.toml (dt 4.034e-8 s there 4e-8).
"""
import csv, json, math, os, subprocess, sys, tempfile

n = int(sys.argv[1])
alpha = float(sys.argv[2]) if len(sys.argv) > 2 else 7.7e5
a = 0.01
ba = float(os.environ.get("B_OVER_A", "2"))
b = ba * a
dx = (b - a) / n
# The lattice's box reaches MARGIN spacings beyond the outer radius, so that the outer circle
# does not touch the box's faces x = W, y = W (where it is tangent to them: slivers of material
# along those faces).
margin = int(os.environ.get("MARGIN", "2"))
N = int(round(b / dx)) + 1 + margin
W = (N - 1) * dx
E, nu, rho = 70e9, 0.33, 2700.0
cp = math.sqrt(E * (1 - nu) / ((1 + nu) * (1 - 2 * nu) * rho))
dt = 0.5 * dx / cp
p = 1.0e6
traction = os.environ.get("TRACTION", "extrapolated")
rise, end = float(os.environ.get("RISE", "20e-6")), float(os.environ.get("END", "50e-6"))
text = f'''[case]
kind = "specimen2d"
name = "lame_{n}"
[geometry]
width = {W!r}
height = {W!r}
nx = {N}
ny = {N}
[material]
density = {rho}
young = {E}
poisson = {nu}
model = "elastic"
[[region]]
name = "outer"
kind = "ball"
center = [0.0, 0.0]
radius = {b}
[[region]]
name = "bore"
kind = "ball"
center = [0.0, 0.0]
radius = {a}
[[region]]
name = "wall"
kind = "difference"
of = ["outer", "bore"]
[body]
region = "wall"
traction = "{traction}"
[[boundary]]
face = "x-"
type = "symmetry"
[[boundary]]
face = "y-"
type = "symmetry"
[[boundary]]
surface = "bore"
type = "traction"
normal = {-p}
time = {{ shape = "ramp", rise = {rise} }}
[[probe]]
name = "vr_mid"
field = "vx"
x = {1.5 * a}
y = 0.0
[damping]
rate = {alpha}
[time]
dt = {dt!r}
end = {end}
[output]
interval = {end}
'''
tag = f"{n}_{ba:g}_{alpha:g}_{traction}"
work = os.environ.get("WORK", tempfile.gettempdir())
f = os.path.join(work, f"lame_{tag}.toml")
open(f, "w").write(text)
if os.environ.get("CASE"):
    # Evaluate a given case file instead (host/cases/thick_cylinder.toml: N = 20, b/a = 2).
    f = os.environ["CASE"]
    tag += "_case"
out = os.path.join(work, f"lame_{tag}")
subprocess.run(["rm", "-rf", out])
exe = os.environ.get("TSPH", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "target", "release", "tsph"))
extra = os.environ.get("SETS", "").split()
sets = sum((["--set", s] for s in extra), [])
r = subprocess.run([exe, "run", f, "--out", out, "--quiet"] + sets, capture_output=True, text=True)
if r.returncode != 0:
    sys.exit(r.stderr)
rows = list(csv.DictReader(open(os.path.join(out, "fields.csv"))))
A = p * a * a / (b * b - a * a)
B = p * a * a * b * b / (b * b - a * a)
def lame(r):
    return A - B / r ** 2, A + B / r ** 2
def pick(cond):
    return sorted((q for q in rows if cond(float(q["X"]), float(q["Y"]))), key=lambda q: math.hypot(float(q["X"]), float(q["Y"])))
tol = 1e-6 * dx
worst = {}
print(f"N = {n} spacings across the wall ({N} x {N} lattice, dx = {dx:.4g} m), b/a = {ba:g}, alpha = {alpha:g} 1/s, rise {rise:g} s, end {end:g} s, dt = {dt:.4g} s")
for name, cond, rotate in [
    ("theta = 0 (y = 0)", lambda x, y: abs(y) < tol, False),
    ("theta = 45 deg (x = y)", lambda x, y: abs(x - y) < tol, True),
]:
    print(f"{name}:")
    print("  r/a     sigma_r/p  exact    err/p    sigma_t/p  exact    err")
    for q in pick(cond):
        x, y = float(q["X"]), float(q["Y"])
        rr = math.hypot(x, y)
        if rr < a - 0.5 * dx or rr > b + 0.5 * dx:
            continue
        sxx, syy, sxy = float(q["sxx"]), float(q["syy"]), float(q["sxy"])
        if rotate:
            sr, st = 0.5 * (sxx + syy) + sxy, 0.5 * (sxx + syy) - sxy
        else:
            sr, st = sxx, syy
        er, et = lame(rr)
        inside = a <= rr <= b
        e1, e2 = (sr - er) / p, (st - et) / et
        print(f"  {rr / a:6.3f}  {sr / p:+8.4f}  {er / p:+8.4f}  {e1:+7.2%}  {st / p:+8.4f}  {et / p:+8.4f}  {e2:+7.2%}{'' if inside else '  (outside the wall)'}")
        if inside:
            keys = [name]
            if rotate and b - rr >= 2 * dx - tol:
                keys.append(name + ", r <= b - 2 dx")
            for key in keys:
                w = worst.setdefault(key, [0.0, 0.0])
                w[0] = max(w[0], abs(e1))
                w[1] = max(w[1], abs(e2))
for k, (w1, w2) in worst.items():
    print(f"largest error, {k}: sigma_r {w1:.2%} of p, sigma_t {w2:.2%}")
vmax = max(math.hypot(float(q["vx"]), float(q["vy"])) for q in rows)
s = json.load(open(os.path.join(out, "summary.json")))
print(f"largest speed at the end {vmax:.3g} m/s; energy balance error {s.get('energy_balance_error')}")
print(json.dumps({"n": n, "alpha": alpha, "worst": worst, "vmax": vmax}))
