# Type stubs of the public API (the docstrings are in __init__.py);
# `python -m mypy.stubtest gearsweep` checks them against the module
# (.ci/run).
import os
from typing import Any, Callable, Dict, List, Literal, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import plot as plot
from ._native import GearsweepError as GearsweepError
from ._quantities import QUANTITIES as QUANTITIES
from ._quantities import SHORTHANDS as SHORTHANDS
from ._quantities import short_name as short_name

__version__: str
__all__ = ["config", "simulate", "sweep", "read", "modes", "orbits", "Simulation", "SweepResult",
           "GearsweepError", "InvalidParameterError", "SoftwareAdapterWarning", "SHORTHANDS", "QUANTITIES",
           "AXIS_KEYS", "short_name", "plot"]

_Path = Union[str, "os.PathLike[str]"]
_ConfigArg = Union[Mapping[str, Any], _Path, None]
_Model = Union[str, Sequence[str]]
_AxisValues = Union[Tuple[float, float, float], Sequence[Union[float, str]], float, str, "npt.NDArray[Any]", range]
_Backend = Literal["auto", "gpu", "cpu"]
_Precision = Literal["f64", "f32"]
_Progress = Union[bool, None, Callable[[int, int], Any]]

AXIS_KEYS: Dict[str, Tuple[str, str]]

class InvalidParameterError(GearsweepError, ValueError): ...
class SoftwareAdapterWarning(UserWarning): ...

def config(config: _ConfigArg = ...) -> Dict[str, Any]: ...

class Simulation:
    STATE: Tuple[str, ...]
    data: Dict[str, "npt.NDArray[Any]"]
    summary: Dict[str, Any]
    spectrum_order: "npt.NDArray[np.float64]"
    spectrum_um: "npt.NDArray[np.float64]"
    config: Optional[Dict[str, Any]]
    provenance: Optional[Dict[str, str]]
    start_state: Optional["npt.NDArray[np.float64]"]
    def __init__(self, raw: Dict[str, Any]) -> None: ...
    def __getattr__(self, name: str) -> "npt.NDArray[Any]": ...
    @property
    def time(self) -> "npt.NDArray[np.float64]": ...
    @property
    def state(self) -> "npt.NDArray[np.float64]": ...
    @property
    def q(self) -> "npt.NDArray[np.float64]": ...
    @property
    def q_rate(self) -> "npt.NDArray[np.float64]": ...
    @property
    def poincare_q_um(self) -> "npt.NDArray[np.float64]": ...
    @property
    def poincare_rate_m_per_s(self) -> "npt.NDArray[np.float64]": ...
    def __len__(self) -> int: ...
    def to_pandas(self) -> Any: ...
    def to_xarray(self) -> Any: ...

class SweepResult:
    SCALARS_SKIPPED: Tuple[str, ...]
    grid: Dict[str, Any]
    flat: Dict[str, "npt.NDArray[Any]"]
    attractors: List[Dict[str, Any]]
    checks: List[Dict[str, Any]]
    order_step: float
    config: Optional[Dict[str, Any]]
    provenance: Dict[str, str]
    notices: List[str]
    status: str
    out: Optional[str]
    models: List[str]
    keys: Dict[str, str]
    axes: Dict[str, "npt.NDArray[Any]"]
    words: Dict[str, List[str]]
    listed: bool
    dims: Tuple[str, ...]
    shape: Tuple[int, ...]
    coords: Dict[str, "npt.NDArray[Any]"]
    complete: bool
    def __init__(self, raw: Dict[str, Any]) -> None: ...
    def __len__(self) -> int: ...
    def column(self, name: str) -> "npt.NDArray[Any]": ...
    def __getattr__(self, name: str) -> "npt.NDArray[Any]": ...
    @property
    def check_passed(self) -> bool: ...
    def simulate(self, i: int, *, cycles: Optional[int] = ..., transient: Optional[int] = ...,
                 lyapunov: bool = ..., precision: _Precision = ..., out: Optional[_Path] = ...) -> Simulation: ...
    def basins(self, point: int = ...) -> Tuple["npt.NDArray[Any]", List[str], "npt.NDArray[np.float64]"]: ...
    def to_pandas(self) -> Any: ...
    def to_xarray(self) -> Any: ...

def simulate(model: Optional[str] = ..., speed: Optional[float] = ..., config: _ConfigArg = ..., *,
             ra: Optional[float] = ..., dim: Optional[float] = ..., cycles: Optional[int] = ...,
             transient: Optional[int] = ..., steps_per_cycle: Optional[int] = ...,
             precision: _Precision = ..., lyapunov: bool = ..., out: Optional[_Path] = ...,
             initial_state: Optional[Union[Sequence[float], "npt.NDArray[Any]"]] = ...) -> Simulation: ...

def sweep(axes: Optional[Mapping[str, _AxisValues]] = ..., model: _Model = ..., backend: _Backend = ..., *,
          initial: Optional[int] = ..., initial_seed: Optional[int] = ..., initial_grid: Optional[str] = ...,
          initial_over: Optional[str] = ..., continuation: Optional[Literal["up", "down", "both"]] = ...,
          continuation_axis: Optional[str] = ..., check: int = ..., out: Optional[_Path] = ...,
          config: _ConfigArg = ..., poincare: int = ..., lyapunov: bool = ..., spectrum: bool = ...,
          cycles: Optional[int] = ..., transient: Optional[int] = ..., steps_per_cycle: Optional[int] = ...,
          chunk: Optional[int] = ..., dispatch_cycles: int = ..., progress: _Progress = ...,
          points: Optional[Sequence[Mapping[str, Union[float, str]]]] = ...,
          precision: Literal["auto", "f32", "f64"] = ...) -> SweepResult: ...

def modes(model: _Model = ..., config: _ConfigArg = ..., *, orders: Sequence[float] = ...,
          speed_range: Tuple[float, float] = ...) -> List[Dict[str, Any]]: ...

def orbits(speeds: Union[float, Sequence[float]], model: _Model = ..., config: _ConfigArg = ..., *,
           periods: Sequence[int] = ..., tolerance: float = ..., perturbation: float = ...,
           iterations: int = ..., locate: Optional[float] = ..., transient: Optional[int] = ...,
           steps_per_cycle: Optional[int] = ..., backend: _Backend = ...,
           continue_range: Optional[Tuple[float, float]] = ..., step: float = ..., max_points: int = ...,
           switch: bool = ...) -> Dict[str, Any]: ...

def read(path: _Path) -> Union[Simulation, SweepResult, Dict[str, Simulation]]: ...
