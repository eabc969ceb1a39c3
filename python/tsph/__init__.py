"""tsph from Python: Taylor-SPH for shock waves in elasto-viscoplastic solids.

The solver and its case files are those of the ``tsph`` command (the same code, the same bits):

- :class:`Case`: a case file, ``Case.load(path)``, ``Case.from_toml(text)``,
  ``Case.from_dict(d)``; ``case.set("material.young", 2e11)``, ``case.set("boundary[0].normal",
  -1e6)``; ``case.check()`` (what ``tsph check`` prints, as a dict).
- :class:`Run`: an open run stepped from Python, ``run.step(n)``, ``run.run_to(t)``,
  ``run.fields()`` (numpy arrays), ``run.probes()``, ``run.energy()``.
- :func:`run`: ``tsph.run(case, out="folder")``, the folder ``tsph run`` writes.
- :func:`sweep`: many runs in parallel, local processes or a Dask ``distributed.Client``.
- :class:`CaseError` (a bad case, with its key, file and line), :class:`RunError` (a failed run).

See docs/python.md.
"""

from ._tsph import Case, CaseError, Run, RunError, __version__, run
from ._sweep import sweep

__all__ = ["Case", "CaseError", "Run", "RunError", "run", "sweep", "__version__"]
