"""Type stubs of the hsmc extension module (Rust, PyO3)."""

from os import PathLike
from typing import Any, Dict, List, Literal, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str
CONTROLLERS: List[str]

Scenario = Literal["setpoint", "trajectory", "square", "1", "2", "3", "custom"]
ControllerName = Literal["ahsmc", "ihsmc", "chsmc", "pid", "sosmc"]
Preset = Literal["default", "paper"]
Path = Union[str, "PathLike[str]"]

def columns() -> List[str]:
    """The CSV column names of a run, in order."""

def run(
    scenario: Scenario,
    controller: ControllerName,
    seed: int = 1,
    preset: Preset = "default",
    config: Optional[Path] = None,
) -> Dict[str, Any]:
    """One closed-loop run, as `hsmc run`: a float64 array per CSV column
    (NaN for an empty cell), plus "metrics" (dict, as `--metrics` writes),
    "diverged" (message or None), "controller", "scenario", "seed".
    Raises ValueError with a one-line message on bad input."""

def compare(
    scenario: Scenario,
    seed: int = 1,
    preset: Preset = "default",
    config: Optional[Path] = None,
    controllers: Optional[Sequence[ControllerName]] = None,
) -> Dict[str, Dict[str, Any]]:
    """Every controller (or those named) on one scenario, run in parallel:
    controller name -> the dict of `run`."""

def montecarlo(
    scenario: Scenario,
    controller: ControllerName,
    runs: int = 100,
    seed: int = 1,
    preset: Preset = "default",
    config: Optional[Path] = None,
    perturb: Optional[str] = None,
    jobs: Optional[int] = None,
) -> Dict[str, npt.NDArray[Any]]:
    """A batch as `hsmc montecarlo` (seeds seed..seed+runs-1), on all cores
    or `jobs` threads with the GIL released: one array per column of the
    summary CSV (index, seed, rmse_*, final_*, max_abs_s, diverged,
    diverged_at, mass, ixx, iyy, izz, drag_*). At most 10**7 runs, and
    seed + runs - 1 at most 2**64 - 1. Ctrl-C stops it within 256 runs
    (KeyboardInterrupt)."""

class FlightController:
    """EKF, controller and actuator limits; one `step` per control period."""

    def __init__(
        self,
        controller: ControllerName,
        preset: Preset = "default",
        config: Optional[Path] = None,
        precision: Literal["f64", "f32"] = "f64",
    ) -> None: ...
    def step(
        self,
        y: npt.NDArray[np.float64],
        position: Sequence[float],
        dt: float,
        velocity: Optional[Sequence[float]] = None,
        acceleration: Optional[Sequence[float]] = None,
        jerk: Optional[Sequence[float]] = None,
        channels: int = 0x0FFF,
    ) -> Dict[str, Any]:
        """Returns {"fz", "torque", "rotor_speed", "saturated",
        "measurement_rejected"}; non-finite measurements are skipped and
        counted, never fused."""
    def reset(self) -> None: ...
    @property
    def estimate(self) -> npt.NDArray[np.float64]: ...
    @property
    def update_status(self) -> Literal["updated", "predicted", "rejected"]: ...
    @property
    def counters(self) -> Dict[str, int]: ...
