# Type stubs of the PyO3 extension (python/src/lib.rs); the public API
# wraps it (__init__.py).
from typing import Any, Callable, Dict, List, Optional, Tuple

__all__ = ["GearsweepError", "InvalidParameterError", "__version__", "SOFTWARE_NOTICE", "config_defaults",
           "resolve_config", "axis_keys", "member_job", "simulate", "sweep", "read", "modes_json", "orbits_json"]
__version__: str
SOFTWARE_NOTICE: str

class GearsweepError(Exception): ...
class InvalidParameterError(GearsweepError): ...

def config_defaults() -> str: ...
def resolve_config(config_json: Optional[str] = None, config_path: Optional[str] = None) -> str: ...
def axis_keys() -> List[Tuple[str, str, str]]: ...
def member_job(config_json: str, models: List[str], description: str, index: int) -> Tuple[str, List[float]]: ...
def simulate(config_json: Optional[str] = None, config_path: Optional[str] = None, model: Optional[str] = None,
             speed: Optional[float] = None, ra: Optional[float] = None, dim: Optional[float] = None,
             cycles: Optional[int] = None, transient: Optional[int] = None,
             steps_per_cycle: Optional[int] = None, precision: str = "f64", lyapunov: bool = False,
             out: Optional[str] = None, command_line: str = ..., initial_state: Optional[List[float]] = None,
             start_offsets: Optional[List[float]] = None) -> Dict[str, Any]: ...
def sweep(config_json: Optional[str] = None, config_path: Optional[str] = None, models: List[str] = ...,
          axes: List[Tuple[str, str]] = ..., initial: Optional[int] = None, initial_seed: Optional[int] = None,
          initial_grid: Optional[str] = None, initial_over: Optional[str] = None,
          continuation: Optional[str] = None, continuation_axis: Optional[str] = None, backend: str = ...,
          check: int = 8, out: Optional[str] = None, poincare: int = 100, lyapunov: bool = False,
          spectrum: bool = False, cycles: Optional[int] = None, transient: Optional[int] = None,
          steps_per_cycle: Optional[int] = None, chunk: Optional[int] = None, dispatch_cycles: int = 100,
          progress: Optional[Callable[[int, int], Any]] = None, command_line: str = ...,
          points: Optional[List[List[int]]] = None) -> Dict[str, Any]: ...
def read(path: str) -> Dict[str, Any]: ...
def modes_json(config_json: Optional[str] = None, config_path: Optional[str] = None, models: List[str] = ...,
               orders: List[float] = ..., speed_range: Tuple[float, float] = ...) -> str: ...
def orbits_json(config_json: Optional[str] = None, config_path: Optional[str] = None, models: List[str] = ...,
                speeds: List[float] = ..., periods: List[int] = ..., tolerance: float = ...,
                perturbation: float = ..., iterations: int = ..., locate: Optional[float] = None,
                transient: Optional[int] = None, steps_per_cycle: Optional[int] = None, backend: str = ...,
                continue_range: Optional[Tuple[float, float]] = None, step: float = ...,
                max_points: int = ..., switch: bool = ...) -> str: ...
