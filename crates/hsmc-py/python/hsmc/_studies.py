"""The studies, as the CLI runs them: the fault suite, the leaderboard and
the tuning, and one tuning candidate's evaluation. Their results are plain
dicts, lists and strings (they pickle), and the tables are the text the
CLI writes, byte for byte."""

import json
import os

from . import _args, _native

SCENARIOS = ("setpoint", "trajectory", "square")


def _shard(shard):
    if shard is None:
        return (1, 1)
    try:
        i, k = shard
    except (TypeError, ValueError):
        raise TypeError(f"shard: expected a pair (i, k) (got {shard!r})") from None
    # The CLI's cap (hsmc_studies::shard::MAX_SHARDS).
    k = _args.integer(k, "shard", 1, 100_000)
    i = _args.integer(i, "shard", 1, k)
    return (i, k)


def _jobs(jobs):
    return None if jobs is None else _args.integer(jobs, "jobs", 1, 256)


def _result(merged):
    out = dict(merged)
    out["cells"] = json.loads(merged["json"])
    return out


def merge(shards):
    """The shards of one batch (the texts ``faults(..., shard=)`` or
    ``leaderboard(..., shard=)`` return, or the CLI's shard files' texts),
    merged into what one call returns; refused (``ValueError``) if they are
    of different batches, or one is missing or given twice."""
    texts = [_args.text(s, "shards") for s in shards]
    return _result(_native.merge(texts))


def faults(scenario, controller=None, runs=20, seed=1, preset="default", config=None, *,
           airframe=None, plant=None, sensors=None, jobs=None, shard=None):
    """The fault suite, as ``hsmc faults --scenario S``: every row of
    ``hsmc.FAULT_ROWS`` alone over the seeds ``seed .. seed + runs - 1``,
    each run classified against the fault-free run of its seed.

    Parameters
    ----------
    controller : str, optional
        Only this controller (all by default).
    shard : (i, k), optional
        Fly only shard ``i`` of ``k`` of the cells (round robin) and return
        the shard file's text, as ``--shard i/k``; ``hsmc.merge`` of all
        ``k`` equals the whole suite.
    scenario, preset, config, airframe, plant, sensors, jobs
        As in ``run`` and ``montecarlo``.

    Returns
    -------
    dict
        ``csv`` and ``json``: the texts ``hsmc faults --out-dir`` writes
        (faults_S.csv, faults_S.json); ``text``: the table it prints;
        ``cells``: the JSON's cells as dicts. With ``shard``: a str.
    """
    runs = _args.integer(runs, "runs", 1, 100_000)
    seed = _args.integer(seed, "seed")
    src = _args.source(preset, config, None, None, airframe, plant, sensors, None)
    text = _native.faults_shard(_args.text(scenario, "scenario"),
                                None if controller is None else _args.text(controller, "controller"),
                                runs, seed, src, _shard(shard), _jobs(jobs))
    return text if shard is not None else merge([text])


def _tuned(tuned):
    """(TOML text, the name the document cites), or None for the built-in."""
    if tuned is None:
        return None
    if isinstance(tuned, tuple) and len(tuned) == 2:
        return (_args.text(tuned[0], "tuned"), _args.text(tuned[1], "tuned"))
    if _args.is_path(tuned):
        return (_args.read_text(tuned, "tuned"), os.fspath(tuned))
    return (_args.text(tuned, "tuned"), "tuned gains (TOML text)")


def leaderboard(runs=100, seed=100, scenarios=None, conditions=None, *, controllers=None,
                airframe=None, plant=None, sensors=None, tuned=None, jobs=None, shard=None):
    """The leaderboard, as ``hsmc leaderboard``: every controller with the
    paper's gains and with its tuned gains on the seeds ``seed .. seed +
    runs - 1``, nominal and under every condition, with 95 % intervals and
    ranks.

    Parameters
    ----------
    scenarios : str or list of str, optional
        By default the paper's three on the paper's vehicle, ``"step"``,
        ``"figure-eight"`` and ``"gust-hover"`` on a real airframe.
    conditions : str or list of str
        Condition names (``"nominal"`` and the rows of the fault suite) or
        ``"all"``; by default all on the paper's vehicle and the nominal one
        on a real airframe (on its rigid body unless ``plant`` says otherwise).
    controllers : str or list of str, optional
        Controller names or ``"paper-vehicle"`` (the paper vehicle's six);
        by default the paper's five on the paper's vehicle, all ten on a
        real airframe.
    tuned : path, TOML text or (TOML text, name), optional
        The tuned gains (the built-in ones by default), as ``--tuned``; the
        document names the path (or ``name``).
    shard : (i, k), optional
        As in ``faults``.
    airframe, plant, sensors, jobs
        As in ``run``.

    Returns
    -------
    dict
        ``csv`` and ``json``: leaderboard.csv and leaderboard.json as
        ``hsmc leaderboard --out-dir`` writes them; ``text``: the markdown
        document (leaderboard.md); ``cells``: the JSON's cells. With
        ``shard``: a str.
    """
    runs = _args.integer(runs, "runs", 1, 1_000_000)
    seed = _args.integer(seed, "seed")
    names = None if scenarios is None else _args.names(scenarios, "scenarios")
    conds = None if conditions is None else ",".join(_args.names(conditions, "conditions"))
    ctrls = None if controllers is None else ",".join(_args.names(controllers, "controllers"))
    text = _native.leaderboard_shard(
        runs, seed, names, conds, ctrls,
        None if airframe is None else _args.text(airframe, "airframe"),
        None if plant is None else _args.text(plant, "plant"),
        None if sensors is None else _args.text(sensors, "sensors"),
        _tuned(tuned), _shard(shard), _jobs(jobs))
    return text if shard is not None else merge([text])


def tune_space(controller, preset="default", config=None, *, airframe=None, plant=None):
    """The gains ``tune`` searches for ``controller``, in order: a list of
    (name, paper value, lower, upper)."""
    src = _args.source(preset, config, None, None, airframe, plant, None, None)
    return _native.tune_space(_args.text(controller, "controller"), src)


def _gains(controller, gains, src):
    space = _native.tune_space(controller, src)
    if isinstance(gains, dict):
        names = [g[0] for g in space]
        unknown = sorted(set(gains) - set(names))
        if unknown:
            raise ValueError(f"gains: '{unknown[0]}' is not a gain of {controller} ({', '.join(names)})")
        return [float(gains.get(name, paper)) for name, paper, _, _ in space]
    return list(_args.array(gains, "gains", len(space)))


#: Most training seeds of one evaluation, as ``--seeds A..B``.
MAX_SEEDS = 10_000


def _scenarios(scenarios):
    names = _args.names(scenarios, "scenarios")
    if not names:
        raise ValueError("scenarios: none given (setpoint, trajectory, square, step, figure-eight, gust-hover)")
    return names


def _seeds(seeds):
    try:
        n = len(seeds)
    except TypeError:
        n = None
    if n is not None and n > MAX_SEEDS:
        raise ValueError(f"seeds: at most {MAX_SEEDS} (got {n})")
    try:
        out = [_args.integer(s, "seeds") for s in seeds]
    except TypeError as e:
        if "seeds" in str(e):
            raise
        raise TypeError(f"seeds: expected a sequence of integers (got {type(seeds).__name__})") from None
    if not out:
        raise ValueError("seeds: none given")
    return out


def evaluate(controller, gains, scenarios=SCENARIOS, seeds=range(10), objective="target",
             preset="default", config=None, *, airframe=None, plant=None, jobs=None):
    """One tuning candidate, as ``hsmc tune`` scores it: ``controller``
    with ``gains`` on every scenario and seed.

    Parameters
    ----------
    gains : dict or sequence of float
        By name (``hsmc.tune_space`` lists them; a gain left out keeps its
        paper value) or every gain in ``tune_space`` order.
    objective : str
        ``"target"``, ``"rmse"``, ``"itae"`` or ``"effort-weighted"``.

    Returns
    -------
    dict
        ``cost`` (what the search minimises), ``objective``, ``rmse`` (x, y,
        z in m, psi in rad), ``effort`` (N²), ``limit_share``,
        ``fz_variation`` (N/s), ``diverged`` and ``runs``.
    """
    controller = _args.text(controller, "controller")
    src = _args.source(preset, config, None, None, airframe, plant, None, None)
    return _native.evaluate(controller, _gains(controller, gains, src),
                            _scenarios(scenarios), _seeds(seeds),
                            _args.text(objective, "objective"), src, _jobs(jobs))


def _vehicle(config, airframe, plant):
    """The flags after --preset in the tuned TOML's header, as the CLI's."""
    v = ""
    if airframe is not None:
        v += f" --airframe {airframe}"
    if plant is not None:
        v += f" --plant {plant}"
    if _args.is_path(config):
        v += f" --config {os.fspath(config)}"
    elif config is not None:
        v += " --config (a TOML text or dict)"
    return v


def tune(controller, scenarios=SCENARIOS, objective="target", budget=240, seeds=range(10), seed=1,
         preset="default", config=None, *, airframe=None, plant=None, jobs=None, _evaluate_batch=None):
    """CMA-ES over ``controller``'s gains, as ``hsmc tune``: the same
    search for the same ``seed``, the same tuned TOML.

    Parameters
    ----------
    seeds : range or sequence of int
        The training seeds, consecutive (``--seeds A..B``).
    budget : int
        CMA-ES candidate evaluations (10 to 100000), ``len(history)``; the
        start and the best point found are scored besides.

    Returns
    -------
    dict
        ``toml``: the text ``hsmc tune --out F.toml`` writes;
        ``convergence_csv``: F.convergence.csv; ``gains`` (name -> value),
        ``before`` and ``after`` (as ``evaluate`` returns), ``history``
        (every evaluation's cost), ``summary``.
    """
    controller = _args.text(controller, "controller")
    budget = _args.integer(budget, "budget", 10, 100_000)
    src = _args.source(preset, config, None, None, airframe, plant, None, None)
    return _native.tune(controller, _scenarios(scenarios),
                        _args.text(objective, "objective"), budget, _seeds(seeds),
                        _args.integer(seed, "seed"), src, _vehicle(config, airframe, plant),
                        _evaluate_batch, _jobs(jobs))
