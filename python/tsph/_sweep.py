"""``tsph.sweep``: many runs, each into its own folder, in parallel processes or on Dask."""

import json
import os
from pathlib import Path


def _run_one(case, folder, force):
    """Runs one case into ``folder`` (in a worker process) and returns its summary dict: that of
    a complete run, or the ``summary.json`` the failed run left (``complete`` false, its
    ``failure``), or, for a case that could not start, a summary saying why."""
    from . import CaseError, RunError, run

    try:
        s = run(case, out=folder, force=force)
    except (RunError, CaseError) as e:
        p = Path(folder) / "summary.json"
        s = None
        if p.exists():
            try:
                s = json.loads(p.read_text())
            except ValueError:
                s = None
        if s is None:
            s = {"complete": False, "failure": str(e)}
            if isinstance(e, CaseError):
                s["error"] = {"key": e.key, "file": e.file, "line": e.line, "message": e.message}
    s["folder"] = str(folder)
    return s


def _name(case):
    from . import CaseError

    try:
        return case.name
    except CaseError:
        return "case"  # its run fails with the case's error, in its summary


def sweep(cases, out, client=None, workers=None, force=False):
    """Runs many cases in parallel, each as ``tsph.run`` does into its own folder under ``out``.

    ``cases``: a list of :class:`Case` (folders ``out/000-NAME``, ``out/001-NAME``, ...), or a
    dict ``{folder_name: Case}``.

    ``client``: a Dask ``distributed.Client`` to run them on (a ``LocalCluster`` on one machine, a
    cluster beyond it; the workers need ``tsph`` installed and ``out`` on a file system they
    share); by default local processes (``concurrent.futures.ProcessPoolExecutor``, ``workers``
    of them, default the CPU count). Each run is one process's: the solver runs serially within
    it, so the runs' results do not depend on where they ran.

    Each folder is complete or marked incomplete exactly as the command leaves it. Returns the
    runs' summaries (the dicts of their ``summary.json``, with ``folder`` added), in the order of
    ``cases``; a failed run's summary has ``complete`` false and its ``failure``. ``force=True``
    replaces earlier runs' outputs. Pass the list to ``pandas.DataFrame`` for a table.
    """
    if isinstance(cases, dict):
        names, items = list(cases.keys()), list(cases.values())
    else:
        items = list(cases)
        names = [f"{i:03d}-{_name(c)}" for i, c in enumerate(items)]
    if len(set(names)) != len(names):
        raise ValueError("two runs of the sweep would share a folder")
    root = Path(out)
    root.mkdir(parents=True, exist_ok=True)
    folders = [str(root / n) for n in names]
    if not items:
        return []
    if client is not None:
        futures = client.map(_run_one, items, folders, [force] * len(items), pure=False)
        return client.gather(futures)
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    n = workers or min(len(items), os.cpu_count() or 1)
    # spawn: a fresh interpreter per worker (no fork of a process that holds threads).
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=n, mp_context=ctx) as ex:
        return list(ex.map(_run_one, items, folders, [force] * len(items)))
