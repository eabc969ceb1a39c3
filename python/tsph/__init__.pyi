"""Type stubs of the tsph package (the extension module tsph._tsph and tsph.sweep)."""

from os import PathLike
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Path = Union[str, "PathLike[str]"]
_Value = Union[bool, int, float, str, Sequence[Any], Mapping[str, Any]]
_Array = npt.NDArray[np.float64]

class CaseError(ValueError):
    """A bad case: what `tsph check` or `tsph run` would refuse (exit code 2)."""

    key: Optional[str]
    """The case key it names (`"material.young"`, `"boundary[0].normal"`), or None."""
    file: str
    """The case file, or the label given to `Case.from_toml` / `Case.from_dict`."""
    line: Optional[int]
    """1-based line in `file`, or None (a value set from Python, or no line to point at)."""
    location: str
    """Where, as the command prints it (`file:line`, `--set key`, `set key`)."""
    message: str
    """What is wrong and what would be valid, as the command prints it."""

class RunError(RuntimeError):
    """A run that failed numerically (the run stays at its last good step), or an output that
    could not be written."""

class Case:
    """A tsph case: a case file (TOML) and the values set on it."""

    @staticmethod
    def load(path: _Path) -> Case:
        """Reads a case file, as `tsph run FILE` does."""
    @staticmethod
    def from_toml(text: str, file: str = "case.toml") -> Case:
        """A case from TOML text; `file` labels it in messages (its stem is the default name)."""
    @staticmethod
    def from_dict(d: Mapping[str, Any], file: str = "case.toml") -> Case:
        """A case from a dict of its sections, as the TOML file has them."""
    def set(self, key: str, value: _Value) -> None:
        """Sets `key` (`"material.young"`, `"boundary[0].normal"`, `"probe[2]"`) to `value`."""
    def get(self, key: str) -> Any:
        """The value at `key` with the sets applied (KeyError if the case has none there)."""
    def to_dict(self) -> Dict[str, Any]:
        """The case with its sets applied, as a dict of sections."""
    def to_toml(self) -> str:
        """The case with its sets applied, as TOML text."""
    @property
    def sets(self) -> List[Tuple[str, Any]]:
        """The `(key, value)` pairs set so far, in order."""
    @property
    def file(self) -> str:
        """The file (or label) the case was read from."""
    @property
    def name(self) -> str:
        """The case name: the name of its output files."""
    def copy(self) -> Case:
        """A copy to set other values on."""
    def check(self) -> Dict[str, Any]:
        """Validates the case as `tsph check` does and returns its report as a dict."""

class Run:
    """An open run of a case, stepped from Python (the solver of `tsph run`, the same bits)."""

    def __init__(self, case: Union[Case, _Path]) -> None: ...
    def step(self, n: int) -> int:
        """Takes `n` steps (GIL released, Ctrl-C between steps); returns the steps taken."""
    def run_to(self, t: float) -> int:
        """Steps until time `t` [s], at most to the case's end; returns the steps taken."""
    def run_to_end(self) -> int:
        """Steps to the case's end; returns the steps taken."""
    @property
    def time(self) -> float:
        """The time reached [s]."""
    @property
    def steps(self) -> int:
        """Steps taken."""
    @property
    def total_steps(self) -> int:
        """The case's steps in all."""
    @property
    def dt(self) -> float:
        """The time step [s]."""
    @property
    def name(self) -> str:
        """The case name."""
    @property
    def max_speed(self) -> float:
        """The largest speed reached so far [m/s]."""
    def fields(self) -> Dict[str, Any]:
        """The real particles now as numpy arrays, one row per lattice slot: positions, deformed,
        displacement, velocity (n x D), stress (n x 6), and every array of the VTU snapshots by
        its name there: evp, sxx, syy, szz, sxy (syz, szx in 3D), von_mises, pressure, the total
        strain (`strain` in 1D; exx, eyy, ezz, exy, and eyz, ezx in 3D), material (several
        materials only); `present` (bool: slots in the body), `t` and `grid`."""
    def probes(self) -> Dict[str, _Array]:
        """The probe histories: `t` and one array per probe name."""
    def energy(self) -> Optional[Dict[str, _Array]]:
        """The energy ledger: t, kinetic, elastic, dissipated, work, balance (None for Newmark)."""
    def close(self) -> None:
        """Frees the run's workspace now."""
    def __enter__(self) -> Run: ...
    def __exit__(self, *exc: Any) -> None: ...

def run(case: Union[Case, _Path], out: _Path, force: bool = False, checkpoint_every: Optional[int] = None) -> Dict[str, Any]:
    """Runs `case` into the folder `out` as `tsph run` does; returns summary.json as a dict."""

def sweep(
    cases: Union[Sequence[Case], Mapping[str, Case]],
    out: _Path,
    client: Any = None,
    workers: Optional[int] = None,
    force: bool = False,
) -> List[Dict[str, Any]]:
    """Runs many cases in parallel (local processes, or a Dask `distributed.Client`), each into
    its own folder under `out`; returns their summaries."""
