"""Runs, comparisons and Monte Carlo batches, as the CLI flies them."""

import warnings

import numpy as np

from . import _args, _native

#: Columns that hold a flag (0 or 1) and the filter's update status code.
FLAG_COLUMNS = ("thrust_clamped", "rotor_saturated")
CODE_COLUMNS = ("ekf_update",)
_META = ("metrics", "diverged", "controller", "scenario", "seed")


class DivergenceWarning(UserWarning):
    """A run stopped early: the state left the configured bounds."""


class DivergenceError(RuntimeError):
    """Raised instead of the warning with ``on_divergence="raise"``; the
    partial run is in ``.result``."""

    def __init__(self, message, result):
        super().__init__(message)
        self.result = result


class RunResult(dict):
    """One run: a dict from CSV column name to a float64 array (the columns
    of ``hsmc run --out``, in order; NaN for an empty cell), so that
    ``pandas.DataFrame(result)`` works, plus:

    - ``.metrics``: the metrics (dict, as ``hsmc run --metrics`` writes);
    - ``.diverged``: the divergence message, or None;
    - ``.controller``, ``.scenario``, ``.seed``;
    - ``.to_pandas()``: a DataFrame with the flag columns as bool.

    ``result["metrics"]`` (and the other attribute names) still index."""

    def __init__(self, raw):
        super().__init__(raw["columns"])
        self.metrics = raw["metrics"]
        self.diverged = raw["diverged"]
        self.controller = raw["controller"]
        self.scenario = raw["scenario"]
        self.seed = raw["seed"]

    def __getitem__(self, key):
        if key in _META and not dict.__contains__(self, key):
            return getattr(self, key)
        return dict.__getitem__(self, key)

    @property
    def columns(self):
        """The column names, in the CSV's order."""
        return list(self.keys())

    def to_pandas(self):
        """The log as a pandas DataFrame indexed by row: float64 columns,
        ``thrust_clamped`` and ``rotor_saturated`` as bool, ``ekf_update``
        as int8 (needs pandas)."""
        import pandas as pd

        data = {}
        for name, col in self.items():
            if name in FLAG_COLUMNS:
                data[name] = col.astype(bool)
            elif name in CODE_COLUMNS:
                data[name] = col.astype(np.int8)
            else:
                data[name] = col
        return pd.DataFrame(data)

    def __repr__(self):
        state = f"diverged: {self.diverged}" if self.diverged else "finished"
        return (f"RunResult({self.controller} on {self.scenario}, seed {self.seed}, "
                f"{len(self.get('t', []))} rows, {state})")


def _on_divergence(result, mode):
    if mode not in ("warn", "ignore", "raise"):
        raise ValueError(f"on_divergence: must be 'warn', 'ignore' or 'raise' (got {mode!r})")
    if result.diverged is None or mode == "ignore":
        return result
    message = (f"{result.controller} on {result.scenario}: {result.diverged} "
               "(the arrays hold the run up to that point)")
    if mode == "raise":
        raise DivergenceError(message, result)
    warnings.warn(message, DivergenceWarning, stacklevel=3)
    return result


def run(scenario, controller, seed=1, preset="default", config=None, *, faults=None,
        perturb=None, duration=None, airframe=None, plant=None, sensors=None, estimator=None, on_divergence="warn"):
    """One closed-loop run, as ``hsmc run --scenario S --controller C``.

    Parameters
    ----------
    scenario : str
        ``"setpoint"``, ``"trajectory"``, ``"square"`` (or ``"1"``, ``"2"``,
        ``"3"``), the real-vehicle ``"step"`` (1 m), ``"figure-eight"`` and
        ``"gust-hover"`` (hover through three gusts), or ``"custom"`` (the ``[custom_reference]`` of ``config``).
    controller : str
        One of ``hsmc.CONTROLLERS``: ``"ahsmc"``, ``"ihsmc"``, ``"chsmc"``,
        ``"pid"``, ``"sosmc"``, ``"se3"``, ``"mellinger"``, ``"cf-pid"``,
        ``"indi"``, ``"px4"``.
    seed : int
        Seed of the measurement noise and disturbances (0 to 2**64 - 1).
    preset : str
        ``"default"`` (the corrected model) or ``"paper"`` (how the
        published figures were made).
    config : path, TOML string or dict, optional
        Settings over the preset, as ``--config`` (``hsmc.config()`` shows
        every key). A ``str`` with a newline or ``=`` is TOML text, any
        other ``str`` or ``os.PathLike`` a file; a dict is nested as the
        TOML (``{"vehicle": {"mass": 2.5}}``).
    faults : str or list of str, optional
        Rows of the fault suite to fly (``hsmc.FAULT_ROWS``), as
        ``--fault``: their faults and sensor, gate, torque and plant
        settings over the configuration.
    perturb : str, optional
        The plant's mass, inertia and drag scaled by U(1 - f, 1 + f)
        drawn from the seed, as ``--perturb "mass=0.2,inertia=0.3"``.
    duration : float, optional
        Simulated time (s) instead of the scenario's, as ``--duration``.
    airframe : str, optional
        ``"paper"``, ``"crazyflie"`` or ``"hummingbird"`` (``hsmc.AIRFRAMES``),
        as ``--airframe``: the airframe's nominal vehicle, rotors and fleet
        variation over the configuration.
    plant : str, optional
        ``"paper"`` or ``"rigid-body"``, as ``--plant``.
    sensors : str, optional
        ``"paper"``, ``"mocap"`` or ``"gps"``, as ``--sensors``: the IMU
        with motion capture, or with GPS, barometer and magnetometer, read
        by the IMU EKF (they need ``plant="rigid-body"``).
    estimator : str, optional
        ``"paper"`` or ``"imu"``, as ``--estimator``.
    on_divergence : {"warn", "ignore", "raise"}
        What a run that diverged does: a ``DivergenceWarning`` with the
        CLI's message (default), nothing, or ``DivergenceError``.

    Returns
    -------
    RunResult
        Column name -> float64 array (``t`` in s, ``x, y, z`` in m,
        angles in rad, ``fz`` in N, torques in N·m, rotor speeds in rad/s),
        with ``.metrics``, ``.diverged`` and ``.to_pandas()``.

    Examples
    --------
    >>> r = hsmc.run("square", "ahsmc", seed=3, faults="gust")
    >>> r.metrics["x"]["rmse"] > 0
    True
    """
    src = _args.source(preset, config, faults, duration, airframe, plant, sensors, estimator)
    raw = _native.run(_args.text(scenario, "scenario"), _args.text(controller, "controller"),
                      _args.integer(seed, "seed"), src, _perturb(perturb))
    return _on_divergence(RunResult(raw), on_divergence)


def compare(scenario, seed=1, preset="default", config=None, controllers=None, *, faults=None,
            perturb=None, duration=None, airframe=None, plant=None, sensors=None, estimator=None, on_divergence="warn"):
    """The default list of controllers (``hsmc.PAPER_VEHICLE_CONTROLLERS``
    on the paper's vehicle, all of ``hsmc.CONTROLLERS`` on a real airframe)
    or those named in ``controllers``, on one scenario with one seed, in
    parallel: a dict from controller name to its ``RunResult``. The other
    parameters are those of ``run``.

    Examples
    --------
    >>> c = hsmc.compare("setpoint")
    >>> sorted(c) == sorted(hsmc.PAPER_VEHICLE_CONTROLLERS)
    True
    """
    src = _args.source(preset, config, faults, duration, airframe, plant, sensors, estimator)
    chosen = None if controllers is None else _args.names(controllers, "controllers")
    raw = _native.compare(_args.text(scenario, "scenario"), _args.integer(seed, "seed"), src,
                          _perturb(perturb), chosen)
    return {name: _on_divergence(RunResult(r), on_divergence) for name, r in raw.items()}


def _perturb(perturb):
    return None if perturb is None else _args.text(perturb, "perturb")


def _progress_hook(progress, total):
    """A callable of the runs just finished, from ``progress``: an object
    with ``update(n)`` (a tqdm bar) or a callable ``f(done, total)``."""
    if progress is None:
        return None
    if hasattr(progress, "update"):
        return progress.update
    if callable(progress):
        done = [0]

        def hook(n):
            done[0] += n
            progress(done[0], total)

        return hook
    raise TypeError(f"progress: expected a tqdm bar or a callable (got {type(progress).__name__})")


def montecarlo(scenario, controller, runs=100, seed=1, preset="default", config=None,
               perturb=None, jobs=None, *, faults=None, duration=None, airframe=None, plant=None, sensors=None, estimator=None,
               progress=None, start=0):
    """A Monte Carlo batch, as ``hsmc montecarlo``: runs with the seeds
    ``seed .. seed + runs - 1`` on all cores (or ``jobs`` threads), the GIL
    released; the results equal the CLI's bit for bit.

    Parameters
    ----------
    runs : int
        Number of runs, 1 to 10**7 (``hsmc.MAX_RUNS``); ``seed + runs - 1``
        at most 2**64 - 1.
    start : int
        Index of the first run: the runs ``start .. start + runs - 1`` of
        one batch (seeds ``seed + start ..``, the plant drawn per index), so
        that parts of a batch flown apart, concatenated in order, equal the
        whole batch; ``start + runs`` at most ``hsmc.MAX_RUNS``.
    jobs : int, optional
        Worker threads (1 to 256); all cores by default.
    progress : tqdm bar or callable, optional
        Told of the finished runs after every 256: ``bar.update(n)`` (e.g.
        ``tqdm(total=runs)``) or ``progress(done, total)``.
    scenario, controller, preset, config, perturb, faults, duration
        As in ``run``.

    Returns
    -------
    dict of numpy arrays
        One entry per run, in index order, for each column of the summary
        CSV: ``index``, ``seed``, ``rmse_x/y/z`` (m), ``rmse_psi`` (rad),
        ``final_*``, ``max_abs_s``, ``diverged`` (bool), ``diverged_at``
        (s, NaN if none), the plant's ``mass``, ``ixx``, ``iyy``, ``izz``,
        ``drag_*``. ``pandas.DataFrame(result)`` takes it as it is.

    Ctrl-C stops the batch within 256 runs (``KeyboardInterrupt``).

    Examples
    --------
    >>> mc = hsmc.montecarlo("square", "ahsmc", runs=8, perturb="mass=0.2")
    >>> mc["rmse_x"].shape
    (8,)
    """
    runs = _args.integer(runs, "runs", 1, _native.MAX_RUNS)
    seed = _args.integer(seed, "seed")
    start = _args.integer(start, "start", 0, _native.MAX_RUNS - 1)
    if jobs is not None:
        jobs = _args.integer(jobs, "jobs", 1, 256)
    src = _args.source(preset, config, faults, duration, airframe, plant, sensors, estimator)
    return _native.montecarlo(_args.text(scenario, "scenario"), _args.text(controller, "controller"),
                              runs, seed, src, _perturb(perturb), jobs,
                              _progress_hook(progress, runs), start)
