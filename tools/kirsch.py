#!/usr/bin/env python3
"""The plate with a hole (Kirsch) benchmark of docs/validation.md, "Plate with a hole".

Quarter model of a plate with a circular hole of radius a = 10 mm at the origin: symmetry faces
x = 0 and y = 0, a uniaxial traction of 1 MPa on y = W ramped over RISE, the face x = W free, the
hole's rim free; elastic aluminium (E = 70 GPa, nu = 0.33, rho = 2700 kg/m3), plane strain, C = 0.5,
mass-proportional damping of rate ALPHA (dynamic relaxation) to END. Prints sigma_yy / sigma_0 on
the ligament y = 0 at r/a = 1, 1.5, 2, 3 against Kirsch's infinite-plate field
sigma_yy(r, 0) / sigma_0 = (2 + a^2/r^2 + 3 a^4/r^4) / 2, and Heywood's finite-width
concentration factor Kt = (2 + (1 - d/D)^3) / (1 - d/D) (d = 2a the hole's diameter, D = 2W the
plate's full width).

usage: [TSPH=path/to/tsph] [WA=8] [RISE=40e-6] [END=160e-6] python3 tools/kirsch.py N [ALPHA]
  N      spacings per radius (10, 20, ...); WA: the half-width W in radii.
"""
import subprocess, sys, csv, json, math, os, tempfile
n = int(sys.argv[1]); a = 0.01; W = float(os.environ.get("WA", "8")) * a
dx = a / n; N = int(round(W / dx)) + 1
E, nu, rho = 70e9, 0.33, 2700.0
cp = math.sqrt(E * (1 - nu) / ((1 + nu) * (1 - 2 * nu) * rho))
dt = 0.5 * dx / cp
alpha = float(sys.argv[2]) if len(sys.argv) > 2 else 2.0e5
rise, end = float(os.environ.get("RISE", "40e-6")), float(os.environ.get("END", "160e-6"))
text = f'''[case]
kind = "specimen2d"
name = "kirsch_{n}"
[geometry]
width = {W}
height = {W}
nx = {N}
ny = {N}
[material]
density = {rho}
young = {E}
poisson = {nu}
model = "elastic"
[[region]]
name = "plate"
kind = "box"
min = [0.0, 0.0]
max = [{W}, {W}]
[[region]]
name = "hole"
kind = "ball"
center = [0.0, 0.0]
radius = {a}
[[region]]
name = "quarter"
kind = "difference"
of = ["plate", "hole"]
[body]
region = "quarter"
[[boundary]]
face = "x-"
type = "symmetry"
[[boundary]]
face = "y-"
type = "symmetry"
[[boundary]]
face = "y+"
type = "traction"
normal = 1.0e6
time = {{ shape = "ramp", rise = {rise} }}
[damping]
rate = {alpha}
[time]
dt = {dt}
end = {end}
[output]
interval = {end}
'''
tag = f"{n}_{os.environ.get('WA', '8')}"
work = os.environ.get('WORK', tempfile.gettempdir())
f = os.path.join(work, f'kirsch_{tag}.toml'); open(f, 'w').write(text)
out = os.path.join(work, f'kirsch_{tag}')
subprocess.run(['rm', '-rf', out])
r = subprocess.run([os.environ.get('TSPH', os.path.join(os.path.dirname(__file__), '..', 'target', 'release', 'tsph')), 'run', f, '--out', out, '--quiet'], capture_output=True, text=True)
print(r.stderr[-500:])
rows = list(csv.DictReader(open(out + '/fields.csv')))
def at(x, y):
    best = min(rows, key=lambda q: (float(q['X']) - x) ** 2 + (float(q['Y']) - y) ** 2)
    return best
s0 = 1.0e6
for ra in [1.0, 1.5, 2.0, 3.0]:
    q = at(ra * a, 0.0)
    print(f"r/a {ra}: node X={float(q['X'])/a:.3f}a  syy/s0 = {float(q['syy'])/s0:.4f}  kirsch_inf = {0.5*(2+ra**-2+3*ra**-4):.4f}")
dD = 2 * a / (2 * W)
print(f"Heywood Kt (d/D = {dD:.4f}): {(2 + (1 - dD) ** 3) / (1 - dD):.4f}")
q = at(0.0, a)
print(f"top of hole (0, a): sxx/s0 = {float(q['sxx'])/s0:.4f} (kirsch -1)")
q = at(W, W)
print("far corner syy/s0", float(q['syy'])/s0)
vmax = max(abs(float(q['vy'])) + abs(float(q['vx'])) for q in rows)
print("max |v|", vmax, "energy err", json.load(open(out + '/summary.json')).get('energy_balance_error'))
