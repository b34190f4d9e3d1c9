"""Times hsmc from Python next to the CLI (BENCHMARKS.md, "Python").

Run: HSMC_BIN=target/release/hsmc target/pyenv/bin/python crates/hsmc-py/bench.py
"""

import os
import subprocess
import tempfile
import time

import hsmc

BIN = os.environ.get("HSMC_BIN", "target/release/hsmc")


def best(f, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main():
    print(f"cpu: {open('/proc/cpuinfo').read().split('model name')[1].split(':')[1].splitlines()[0].strip()}")
    for scenario in ["trajectory", "square"]:
        py = best(lambda: hsmc.run(scenario, "ahsmc", seed=1), 10)
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "r.csv")
            cli_csv = best(lambda: subprocess.run(
                [BIN, "run", "--scenario", scenario, "--controller", "ahsmc", "--out", out],
                check=True, capture_output=True), 5)
            cli = best(lambda: subprocess.run(
                [BIN, "run", "--scenario", scenario, "--controller", "ahsmc"],
                check=True, capture_output=True), 5)
        print(f"{scenario} (60 s, AHSMC-EKF): hsmc.run {py * 1e3:.1f} ms (6001 rows as numpy arrays); "
              f"hsmc run {cli * 1e3:.1f} ms without --out, {cli_csv * 1e3:.1f} ms with the CSV (process included)")
    runs = 2000
    for jobs in [1, None]:
        t = best(lambda: hsmc.montecarlo("square", "ahsmc", runs=runs, seed=1, jobs=jobs), 3)
        print(f"hsmc.montecarlo square ahsmc {runs} runs, jobs={jobs or 'all'}: {runs / t:.0f} runs/s")
    with tempfile.TemporaryDirectory() as d:
        for jobs in ["1", None]:
            args = [BIN, "montecarlo", "--scenario", "square", "--controller", "ahsmc",
                    "--runs", str(runs), "--out", os.path.join(d, "mc.csv")]
            if jobs:
                args += ["--jobs", jobs]
            t = best(lambda: subprocess.run(args, check=True, capture_output=True), 3)
            print(f"hsmc montecarlo square ahsmc {runs} runs, jobs={jobs or 'all'}: {runs / t:.0f} runs/s")


if __name__ == "__main__":
    main()
