"""``python -m hsmc``: a thin command line over the module (the ``hsmc``
binary has every command; this one needs only the package)."""

import argparse
import sys

import numpy as np

import hsmc


def _common(p):
    p.add_argument("--scenario", required=True, help="setpoint, trajectory, square (1, 2, 3), step, figure-eight, gust-hover or custom")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--preset", default="default", help="default or paper")
    p.add_argument("--config", help="TOML file over the preset")
    p.add_argument("--fault", help="rows of the fault suite, comma-separated")
    p.add_argument("--duration", type=float, help="simulated time (s) instead of the scenario's")


def _table(results):
    print("| controller | RMSE x | RMSE y | RMSE z | diverged |")
    print("|---|---|---|---|---|")
    for r in results:
        m = r.metrics
        print(f"| {r.controller} | {m['x']['rmse']:.4f} | {m['y']['rmse']:.4f} | {m['z']['rmse']:.4f} "
              f"| {r.diverged or 'no'} |")


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m hsmc", description=hsmc.__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=hsmc.__version__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="one controller on one scenario")
    _common(p)
    p.add_argument("--controller", required=True, choices=hsmc.CONTROLLERS)
    p.add_argument("--perturb", help="mass=F,inertia=F,drag=F")
    p = sub.add_parser("compare", help="every controller on one scenario")
    _common(p)
    p = sub.add_parser("montecarlo", help="a seeded batch; prints each metric's distribution")
    _common(p)
    p.add_argument("--controller", required=True, choices=hsmc.CONTROLLERS)
    p.add_argument("--runs", type=int, default=100)
    p.add_argument("--perturb", help="mass=F,inertia=F,drag=F")
    p.add_argument("--jobs", type=int)
    p = sub.add_parser("config", help="print the resolved configuration")
    p.add_argument("--preset", default="default")
    p.add_argument("--config")
    p.add_argument("--fault")
    a = parser.parse_args(argv)
    try:
        if a.command == "config":
            import json

            print(json.dumps(hsmc.config(a.preset, a.config, faults=a.fault), indent=2))
            return 0
        kw = dict(seed=a.seed, preset=a.preset, config=a.config, faults=a.fault, duration=a.duration)
        if a.command == "run":
            r = hsmc.run(a.scenario, a.controller, perturb=a.perturb, on_divergence="ignore", **kw)
            _table([r])
            return 2 if r.diverged else 0
        if a.command == "compare":
            results = hsmc.compare(a.scenario, on_divergence="ignore", **kw).values()
            _table(results)
            return 2 if any(r.diverged for r in results) else 0
        mc = hsmc.montecarlo(a.scenario, a.controller, runs=a.runs, perturb=a.perturb, jobs=a.jobs, **kw)
        print("| metric | mean | median | p95 |")
        print("|---|---|---|---|")
        for name in ["rmse_x", "rmse_y", "rmse_z", "rmse_psi"]:
            v = mc[name]
            print(f"| {name} | {v.mean():.4f} | {np.median(v):.4f} | {np.percentile(v, 95):.4f} |")
        print(f"diverged: {int(mc['diverged'].sum())} of {a.runs}")
        return 0
    except (ValueError, TypeError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
