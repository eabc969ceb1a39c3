#!/usr/bin/env python3
"""The exact work of a strip load on an elastic half-plane (the energy ledger's reference,
docs/validation.md, "The energy ledger"; host/tests/ledger.rs).

    python3 tools/strip_work.py [HALF_WIDTH_M]      # default 0.01: the 20 mm patch, 10.8669 J/m

Requires numpy and scipy; about 3 minutes.

Work done by a strip pressure P0 sin(pi t / T) (0 < t < T) on |x| < a of an elastic half-plane
(plane strain): W = (1/(2 pi)^2) int int |P^(k, w)|^2 Re[-i w G(k, w)] dk dw, with the surface
compliance G = u_z / P = -p ks^2 / (mu R), R = (2k^2 - ks^2)^2 - 4 k^2 p q (Lamb)."""
import numpy as np, sys
from scipy import integrate, optimize
E, nu, rho = 7.0e10, 0.33, 2700.0
P0, a, T = 5.0e7, float(sys.argv[1]) if len(sys.argv) > 1 else 0.01, 1.0e-5
mu = E / (2 * (1 + nu)); lam = E * nu / ((1 + nu) * (1 - 2 * nu))
cp, cs = np.sqrt((lam + 2 * mu) / rho), np.sqrt(mu / rho)
# slowness form: k = w s; p~ = sqrt(s^2 - 1/cp^2), q~ = sqrt(s^2 - 1/cs^2) (outgoing branch)
def Rt(s):
    s = np.asarray(s, dtype=complex)
    pt = np.sqrt(s * s - 1 / cp**2 - 1e-300j); qt = np.sqrt(s * s - 1 / cs**2 - 1e-300j)
    return (2 * s * s - 1 / cs**2) ** 2 - 4 * s * s * pt * qt, pt
def img(s):  # Im of w G(k, w) = -p~ / (mu cs^2 R~) on the continuous part (s < 1/cs)
    r, pt = Rt(s)
    return np.imag(-pt / (mu * cs**2 * r))
# Rayleigh slowness
f = lambda s: np.real(Rt(s)[0])
sR = optimize.brentq(f, 1 / cs * (1 + 1e-9), 1 / cs * 2)
cR = 1 / sR
dR = (f(sR * (1 + 1e-7)) - f(sR * (1 - 1e-7))) / (2e-7 * sR)
ptR = np.real(Rt(sR)[1])
W_om = np.pi / T
F2 = lambda w: 4 * W_om**2 * np.cos(w * T / 2) ** 2 / (W_om**2 - w**2) ** 2 if abs(w - W_om) > 1e-9 * W_om else T**2 / 4
h = lambda w, s: 4 * P0**2 * np.sin(w * s * a) ** 2 / (w * s) ** 2 * w  # |P(k)|^2 times dk = w ds
def inner(w):
    # body waves: s in (0, 1/cs), kinks at 1/cp
    b1 = integrate.quad(lambda s: h(w, s) * img(s), 0, 1 / cp, limit=400)[0]
    b2 = integrate.quad(lambda s: h(w, s) * img(s), 1 / cp, 1 / cs, limit=400)[0]
    # Rayleigh pole: h(k_R)/w... dk integral of h(k) w ImG delta(k - kR) = h(kR) pi w p~ / (mu cs^2 |R~'|); here h includes dk = w ds
    ray = 4 * P0**2 * np.sin(w * sR * a) ** 2 / (w * sR) ** 2 * np.pi * w * ptR / (mu * cs**2 * abs(dR))
    return b1 + b2, ray
def total(wmax):
    ws = np.linspace(1e-3, wmax, 6001)
    body = np.zeros_like(ws); ray = np.zeros_like(ws)
    for i, w in enumerate(ws):
        b, r = inner(w); body[i] = b * F2(w); ray[i] = r * F2(w)
    c = 4 / (2 * np.pi) ** 2
    return c * integrate.simpson(body, x=ws), c * integrate.simpson(ray, x=ws)
print(f"cp {cp:.1f} cs {cs:.1f} cR {cR:.1f} m/s")
for wm in [40, 80]:
    b, r = total(wm * np.pi / T)
    print(f"wmax {wm} pi/T: body {b:.5f} Rayleigh {r:.5f} total {b + r:.5f} J/m")
