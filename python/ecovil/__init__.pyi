# Type stubs of the ecovil package (python/ecovil/__init__.py); tests/python checks that every
# function here has the parameters of the real one.
import os
from typing import Any, Callable, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

from ._ecovil import Simulation as _NativeSimulation
from ._ecovil import ConfigError as ConfigError
from ._ecovil import SimulationActiveError as SimulationActiveError
from ._ecovil import data_dir as data_dir
from ._ecovil import version as version

__version__: str
__all__: list[str]

_Path = Union[str, os.PathLike[str]]
# A table: a pandas DataFrame, or a dict of column name -> list (numpy arrays for trajectories).
Table = Any
Overrides = Union[Mapping[str, Any], Sequence[str], str]

def plan(signals: Sequence[Mapping[str, Any]], state: Mapping[str, float],
         tuning: Optional[Mapping[str, float]] = ..., stop_sign_m: float = ...,
         leader: Optional[Mapping[str, float]] = ..., sample_s: float = ...) -> dict[str, Any]: ...
def run_scenario(scenario_file: _Path, out_dir: _Path = ..., seed: Optional[int] = ...,
                 ego_controller: Optional[str] = ..., v2i_range_m: Optional[float] = ...,
                 automated_ids: Optional[Sequence[int]] = ..., plot: bool = ...,
                 pandas: Optional[bool] = ..., no_automated: bool = ...,
                 overrides: Overrides = ...,
                 automated_controller: Optional[str] = ...) -> dict[str, Any]: ...
def read_table(path: _Path, pandas: Optional[bool] = ..., numpy: bool = ...) -> Table: ...
def load_run(run_dir: _Path, pandas: Optional[bool] = ...) -> dict[str, Any]: ...
def load_sweep(sweep_dir: _Path, pandas: Optional[bool] = ..., runs: bool = ...) -> dict[str, Any]: ...

# The Python ego controller: view {t_s, step_s, ego, leader, signals, speed_limit_mps, stop_sign_m}
# -> acceleration [m/s^2].
EgoController = Callable[[dict[str, Any]], float]

class Simulation(_NativeSimulation):
    result: Optional[dict[str, Any]]
    def __init__(self, scenario_file: _Path, out_dir: _Path = ..., seed: Optional[int] = ...,
                 ego_controller: Optional[str] = ..., v2i_range_m: Optional[float] = ...,
                 automated_ids: Optional[Sequence[int]] = ..., plot: bool = ...,
                 no_automated: bool = ..., overrides: Overrides = ...,
                 automated_controller: Optional[str] = ..., pandas: Optional[bool] = ...) -> None: ...
    def finish(self) -> dict[str, Any]: ...
    def run(self) -> dict[str, Any]: ...
    def set_ego_controller(self, controller: Optional[EgoController]) -> None: ...
    def __enter__(self) -> "Simulation": ...
    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> bool: ...
