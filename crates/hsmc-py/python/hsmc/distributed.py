"""The batch studies on a cluster: each function takes a
``dask.distributed.Client`` (or any ``concurrent.futures.Executor``) first,
then the arguments of the plain call, splits the work into tasks, submits
them and returns exactly what the plain call returns (the tables byte for
byte). Dask resubmits the tasks of a worker that dies; every task depends
on its arguments only, so a rerun task gives the same result.

    from dask.distributed import Client, LocalCluster
    import hsmc, hsmc.distributed as hd

    client = Client(LocalCluster(n_workers=2, processes=True))
    mc = hd.montecarlo(client, "square", "ahsmc", runs=10_000, perturb="mass=0.2")
    lb = hd.leaderboard(client, runs=100, tasks=64)
    open("leaderboard.csv", "w").write(lb["csv"])

A configuration given as a file path is read here and sent as its text:
the workers need not share this machine's file system. docs/distributed.md
says how to run on Slurm and Kubernetes and how to size the tasks.
"""

import numpy as np

from . import _args, _run, _studies

#: Runs per Monte Carlo task by default: about 1.2 s of one core on the
#: set point, twenty times what a task costs to send (docs/distributed.md).
TASK_RUNS = 500
#: Shards of the fault suite and the leaderboard by default.
TASKS = 32


def _text_of(config):
    """A configuration path as its TOML text; anything else as it is."""
    return _args.read_text(config, "config") if _args.is_path(config) else config


def _gather(client, fn, calls):
    """``fn(*args, **kwargs)`` for every (args, kwargs) of ``calls`` on
    ``client``, the results in order."""
    # A Dask client would otherwise hand a repeated call the results still
    # held for an earlier one (the same arguments make the same key).
    fresh = {"pure": False} if type(client).__module__.split(".")[0] == "distributed" else {}
    futures = [client.submit(fn, *args, **kwargs, **fresh) for args, kwargs in calls]
    return [f.result() for f in futures]


def _tasks(tasks):
    """The shard count: a shard with no cells (more shards than cells) is
    flown and merged as empty."""
    return _args.integer(tasks, "tasks", 1, 1_000_000)


def montecarlo(client, scenario, controller, runs=100, seed=1, preset="default", config=None,
               perturb=None, jobs=None, *, task_runs=TASK_RUNS, **kwargs):
    """``hsmc.montecarlo`` in tasks of ``task_runs`` runs (``start=`` of
    each part); the arrays equal the plain call's bit for bit. ``jobs`` is
    each task's threads (all of a worker's cores by default)."""
    runs = _args.integer(runs, "runs", 1, _run._native.MAX_RUNS)
    task_runs = _args.integer(task_runs, "task_runs", 1, _run._native.MAX_RUNS)
    if kwargs.get("progress") is not None:
        raise ValueError("progress: not available on a cluster (Dask's dashboard shows the tasks)")
    kwargs.pop("progress", None)
    kwargs.pop("start", None)
    config = _text_of(config)
    calls = []
    for start in range(0, runs, task_runs):
        n = min(task_runs, runs - start)
        calls.append(((scenario, controller), dict(
            runs=n, seed=seed, preset=preset, config=config, perturb=perturb, jobs=jobs,
            start=start, **kwargs)))
    parts = _gather(client, _run.montecarlo, calls)
    return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}


def faults(client, scenario, controller=None, runs=20, seed=1, preset="default", config=None, *,
           tasks=TASKS, **kwargs):
    """``hsmc.faults`` in ``tasks`` shards."""
    config = _text_of(config)
    k = _tasks(tasks)
    calls = [((scenario, controller, runs, seed, preset, config),
              dict(shard=(i, k), **kwargs)) for i in range(1, k + 1)]
    return _studies.merge(_gather(client, _studies.faults, calls))


def leaderboard(client, runs=100, seed=100, scenarios=None, conditions=None, *,
                tasks=TASKS, tuned=None, **kwargs):
    """``hsmc.leaderboard`` in ``tasks`` shards."""
    # Sent as (text, name): the document still names the file.
    tuned = _studies._tuned(tuned)
    k = _tasks(tasks)
    calls = [((runs, seed, scenarios, conditions), dict(tuned=tuned, shard=(i, k), **kwargs))
             for i in range(1, k + 1)]
    return _studies.merge(_gather(client, _studies.leaderboard, calls))


def evaluate_batch(client, controller, scenarios, seeds, objective, preset, config, **kwargs):
    """A callable that evaluates a list of candidates' gains on
    ``client``, one task per candidate (what ``tune`` hands each
    generation to)."""
    config = _text_of(config)

    def batch(gains_list):
        calls = [((controller, list(g), scenarios, list(seeds), objective, preset, config), kwargs)
                 for g in gains_list]
        return _gather(client, _studies.evaluate, calls)

    return batch


def tune(client, controller, scenarios=_studies.SCENARIOS, objective="target", budget=240,
         seeds=range(10), seed=1, preset="default", config=None, *, airframe=None, plant=None,
         jobs=None):
    """``hsmc.tune`` with each generation's candidates evaluated side by
    side on ``client`` (one task per candidate): the same search, the same
    TOML as ``hsmc tune`` for the same ``seed``."""
    batch = evaluate_batch(client, controller, scenarios, seeds, objective, preset, config,
                           airframe=airframe, plant=plant, jobs=jobs)
    return _studies.tune(controller, scenarios, objective, budget, seeds, seed, preset, config,
                         airframe=airframe, plant=plant, jobs=jobs, _evaluate_batch=batch)
