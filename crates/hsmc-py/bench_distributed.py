"""The overhead of hsmc.distributed on a local cluster of two worker
processes (one thread each) against the plain calls on the same two cores
(BENCHMARKS.md, "On a Dask cluster").

Run: target/pyenv/bin/python crates/hsmc-py/bench_distributed.py
(needs the package's `distributed` extra); `--default-leaderboard` times
only the default leaderboard (100 seeds per cell), plain and in 32 shards.
"""

import argparse
import json

from dask.distributed import Client, LocalCluster

import hsmc
import hsmc.distributed as hd
from bench import best


def default_leaderboard(client):
    plain = best(lambda: hsmc.leaderboard(), 1)
    sharded = best(lambda: hd.leaderboard(client, tasks=32, jobs=1), 1)
    print(f"default leaderboard: plain {plain:.1f} s, 32 shards {sharded:.1f} s "
          f"({100 * (sharded / plain - 1):+.1f} %)")


def main():
    args = argparse.ArgumentParser()
    args.add_argument("--default-leaderboard", action="store_true")
    full = args.parse_args().default_leaderboard
    cpu = open("/proc/cpuinfo").read().split("model name")[1].split(":")[1].splitlines()[0].strip()
    print(f"cpu: {cpu}")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None, silence_logs=50) as cluster, Client(cluster) as client:
        # Warm the workers (the module imported, the first task's start-up).
        hd.montecarlo(client, "setpoint", "ahsmc", runs=4, task_runs=2, jobs=1)
        if full:
            return default_leaderboard(client)
        runs = 4000
        kw = dict(runs=runs, seed=1, perturb="mass=0.2")
        plain = best(lambda: hsmc.montecarlo("setpoint", "ahsmc", **kw), 3)
        print(f"montecarlo setpoint ahsmc, {runs} runs: plain {runs / plain:.0f} runs/s ({plain:.2f} s)")
        print("| runs per task | tasks | runs/s | overhead |")
        print("|---|---|---|---|")
        for task_runs in [10, 25, 50, 100, 250, 500, 2000]:
            t = best(lambda: hd.montecarlo(client, "setpoint", "ahsmc", task_runs=task_runs,
                                           jobs=1, **kw), 3)
            print(f"| {task_runs} | {-(-runs // task_runs)} | {runs / t:.0f} | {100 * (t / plain - 1):+.1f} % |")
        lb = dict(runs=10, seed=100)
        plain = best(lambda: hsmc.leaderboard(**lb), 1)
        cells = json.loads(hsmc.leaderboard(shard=(1, 100_000), **lb))["cells"]
        print(f"leaderboard, {cells} cells of 10 seeds: plain {plain:.1f} s")
        print("| tasks | cells per task | wall time | overhead |")
        print("|---|---|---|---|")
        for tasks in [2, 8, 32, 128, 512]:
            t = best(lambda: hd.leaderboard(client, tasks=tasks, jobs=1, **lb), 1)
            print(f"| {tasks} | {cells / tasks:.1f} | {t:.1f} s | {100 * (t / plain - 1):+.1f} % |")


if __name__ == "__main__":
    main()
