"""Fit the Perzyna fluidity of the paper's N = 0 bar to its own fixed-end stress curve (the
shipped case's, fluidity 1 /s) by least squares, starting from a coarse sweep (docs/python.md).
Run from the repository's root:

    pip install ./python scipy matplotlib
    python examples/python/fit_fluidity.py
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from scipy.optimize import least_squares

import tsph

CASE = "host/cases/bar_perzyna_n0.toml"


def curve(fluidity):
    """sigma(L, t) of the bar with this fluidity [1/s]."""
    c = tsph.Case.load(CASE)
    c.set("material.fluidity", float(fluidity))
    run = tsph.Run(c)
    run.run_to_end()
    return run.probes()["sigma_L"]


if __name__ == "__main__":
    measured = tsph.Run(CASE)  # the "measurement": the shipped case's own curve
    measured.run_to_end()
    t, target = measured.probes()["t"], measured.probes()["sigma_L"]
    # A coarse sweep over local processes for a starting point.
    guesses = [0.1, 0.3, 3.0, 10.0]
    cases = []
    for g in guesses:
        c = tsph.Case.load(CASE)
        c.set("material.fluidity", g)
        cases.append(c)
    rows = tsph.sweep(cases, out="out/fit_fluidity", force=True)
    start = min(guesses, key=lambda g: np.sum((curve(g) - target) ** 2))
    # Least squares in log(fluidity): positive, and the curve depends on it smoothly.
    fit = least_squares(lambda p: (curve(np.exp(p[0])) - target) / 1e5, x0=[np.log(start)], diff_step=1e-3)
    gamma = float(np.exp(fit.x[0]))
    print(f"sweep: {[(g, r['checksum']) for g, r in zip(guesses, rows)]}")
    print(f"start {start} /s, fitted fluidity {gamma:.6f} /s (true 1), residual {np.sqrt(np.mean((curve(gamma) - target) ** 2)):.3e} Pa")
    plt.plot(t * 1e3, target / 1e6, "k", label="measured (fluidity 1 /s)")
    plt.plot(t * 1e3, curve(start) / 1e6, "--", label=f"start ({start} /s)")
    plt.plot(t * 1e3, curve(gamma) / 1e6, ":", label=f"fit ({gamma:.4f} /s)")
    plt.xlabel("t [ms]")
    plt.ylabel("sigma(L) [MPa]")
    plt.legend()
    plt.tight_layout()
    plt.savefig("out/fit_fluidity/fit.png", dpi=120)
