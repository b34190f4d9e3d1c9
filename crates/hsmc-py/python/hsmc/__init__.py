"""hsmc: hierarchical sliding-mode control of a quadrotor with an EKF.

The simulator, controllers and estimator of Nguyen & La, "A Class of
Hierarchical Sliding Mode Control based on Extended Kalman filter for
Quadrotor UAVs", in Rust, from Python: the same runs as the ``hsmc``
command line, bit for bit, with numpy arrays.

Runs
    ``run``          one controller on one scenario (``RunResult``)
    ``compare``      every controller on one scenario
    ``montecarlo``   a seeded batch on all cores (Ctrl-C, progress bars)
Studies (the CLI's tables, as text; ``hsmc.distributed`` runs them on Dask)
    ``faults``       the fault suite (``hsmc faults``)
    ``leaderboard``  paper vs tuned gains, with intervals and ranks
    ``tune``         CMA-ES over a controller's gains (``hsmc tune``)
    ``evaluate``     one tuning candidate's cost, as ``tune`` scores it
    ``merge``        shards (``shard=(i, k)``) into the whole batch
Flight loop
    ``FlightController``  EKF and controller for a plant of your own
    ``ImuFlightController``  the same on an IMU and aiding sensors
    ``Plant``             the simulator's plant for a controller of your own
    ``Controller``        one controller alone, true state in, wrench out
    ``RigidBody``         a rigid-body quadrotor (rotor speeds, aerodynamics)
    ``reference``         a scenario's reference and its derivatives
Configuration
    ``config``       the resolved configuration as a dict
    every function takes ``config`` as a TOML file path, TOML text or a
    dict, and ``faults=`` (rows of ``FAULT_ROWS``), ``perturb=``,
    ``duration=`` as the CLI's ``--fault``, ``--perturb``, ``--duration``.

Units are SI throughout (m, s, rad, N, N·m). Bad input raises
``ValueError`` (``TypeError`` for a wrong type) with one line that names
the argument. ``python -m hsmc --help`` is a thin command line.

Example::

    import hsmc
    r = hsmc.run("square", "ahsmc", seed=1)
    r.metrics["x"]["rmse"]   # m; also y, z, psi and the control effort
    df = r.to_pandas()       # needs pandas
"""

from . import _native
from ._loop import Controller, FlightController, ImuFlightController, Plant, config, reference
from ._rigid import AIRFRAMES, RigidBody
from ._run import DivergenceError, DivergenceWarning, RunResult, compare, montecarlo, run
from ._studies import evaluate, faults, leaderboard, merge, tune, tune_space

__version__ = _native.__version__

#: The controllers, in the controller table's order.
CONTROLLERS = list(_native.CONTROLLERS)
#: Those the default lists (``compare``, ``faults``) fly on the paper's
#: vehicle; on a real airframe they fly all of ``CONTROLLERS``.
PAPER_VEHICLE_CONTROLLERS = list(_native.PAPER_VEHICLE_CONTROLLERS)
#: The rows of the fault suite (``hsmc faults``), for ``faults=``.
FAULT_ROWS = list(_native.fault_rows())
#: Most runs of one ``montecarlo`` call.
MAX_RUNS = _native.MAX_RUNS


def columns(plant="paper"):
    """The CSV column names of a run on ``plant`` ("paper" or "rigid-body",
    whose own columns come last), in order (the keys of a ``RunResult``)."""
    return list(_native.columns(plant))


__all__ = [
    "AIRFRAMES", "CONTROLLERS", "PAPER_VEHICLE_CONTROLLERS", "FAULT_ROWS", "MAX_RUNS", "DivergenceError",
    "DivergenceWarning", "FlightController", "ImuFlightController", "Plant", "RigidBody", "RunResult", "columns", "compare", "config",
    "evaluate", "faults", "leaderboard", "merge", "montecarlo", "reference", "run", "tune", "tune_space",
]
