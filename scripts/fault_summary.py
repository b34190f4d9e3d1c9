#!/usr/bin/env python3
"""Summarises the fault suites scripts/real_vehicle.sh flies on the real
airframes (docs/real-vehicle/<airframe>-real-scenarios-[<suite>-]faults/
faults_<scenario>.json) into docs/real-vehicle/fault-summary.md: per
airframe and estimator, each controller's flights held, degraded, lost
and diverged over every fault row and scenario, and per fault row each
controller's share held (mean over the scenarios).

Usage: scripts/fault_summary.py [DOCS_DIR]   (default docs/real-vehicle)
"""
import json
import sys
from pathlib import Path

AIRFRAMES = ["crazyflie", "hummingbird"]
# (directory infix, words)
ESTIMATORS = [
    ("", "paper EKF (full-state measurement)"),
    ("mocap-", "IMU EKF, motion capture"),
    ("gps-", "IMU EKF, GPS"),
]
SCENARIOS = ["step", "figure-eight", "gust-hover"]
LABELS = {
    "ahsmc": "AHSMC", "ihsmc": "IHSMC", "chsmc": "CHSMC", "pid": "PID",
    "sosmc": "SO-SMC", "se3": "SE3", "mellinger": "Mellinger",
    "cf-pid": "CF-PID", "indi": "INDI", "px4": "PX4",
}
HSMC = ["ahsmc", "ihsmc", "chsmc"]


def cells(docs, airframe, infix):
    out = []
    for sc in SCENARIOS:
        path = docs / f"{airframe}-real-scenarios-{infix}faults" / f"faults_{sc}.json"
        out += json.loads(path.read_text())
    return [c for c in out if c["not_applicable"] is None]


def pct(x):
    return f"{100 * x:.0f}"


def summary(docs):
    lines = [
        "# The fault suite on the real airframes, summarised",
        "",
        "Written by scripts/fault_summary.py from the `faults_<scenario>.json` of",
        "docs/real-vehicle/<airframe>-real-scenarios-[<suite>-]faults/",
        "(scripts/real_vehicle.sh): tuned gains, seeds 100..119, the step, the",
        "figure eight and the gust hover, every row of the suite sized for the",
        "airframe (docs/robustness.md). H held, D degraded, L lost, X diverged",
        "(docs/robustness.md, \"The fault suite\"), in % of all the flights of",
        "every row and scenario; a controller that loses flights without a",
        "fault loses them under every row too.",
    ]
    for a in AIRFRAMES:
        for infix, words in ESTIMATORS:
            cs = cells(docs, a, infix)
            kinds = list(dict.fromkeys(c["controller"] for c in cs))
            rows = list(dict.fromkeys(c["fault"] for c in cs))
            lines += ["", f"## {a.capitalize()}, {words}", ""]
            lines += ["| controller | H | D | L | X | rows held on every scenario (≥ 90 %) |",
                      "|---|---|---|---|---|---|"]
            for k in kinds:
                mine = [c for c in cs if c["controller"] == k]
                n = len(mine)
                share = {o: sum(c[o] for c in mine) / n
                         for o in ["held", "degraded", "lost", "diverged"]}
                steady = sum(
                    all(c["held"] >= 0.9 for c in mine if c["fault"] == r) for r in rows)
                lines.append(
                    f"| {LABELS[k]} | {pct(share['held'])} | {pct(share['degraded'])} "
                    f"| {pct(share['lost'])} | {pct(share['diverged'])} | {steady} of {len(rows)} |")
            lines += ["", "Held, % of the flights per row (mean over the three scenarios):", ""]
            lines += ["| row | " + " | ".join(LABELS[k] for k in kinds) + " |",
                      "|---|" + "---|" * len(kinds)]
            for r in rows:
                vals = []
                for k in kinds:
                    mine = [c["held"] for c in cs if c["controller"] == k and c["fault"] == r]
                    vals.append(pct(sum(mine) / len(mine)))
                lines.append(f"| {r} | " + " | ".join(vals) + " |")
    return "\n".join(lines) + "\n"


def main():
    docs = Path(sys.argv[1] if len(sys.argv) > 1 else "docs/real-vehicle")
    (docs / "fault-summary.md").write_text(summary(docs))


if __name__ == "__main__":
    main()
