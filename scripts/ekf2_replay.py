"""The figure of docs/sensors.md's EKF2 replay: hsmc's estimate against
EKF2's on PX4-ECL's ekf_gsf_reset flight (attitude, velocity, position
against time), from the CSV of

    hsmc estimate --replay ../shared/reference/px4-ecl/replay_data/ekf_gsf_reset.csv \
        --reference ../shared/reference/px4-ecl/change_indication/ekf_gsf_reset.csv \
        --config configs/replay/ekf2-replay-test.toml --out replay.csv

Usage: python scripts/ekf2_replay.py replay.csv docs/sensors/ekf2-replay.png
"""

import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

GROUPS = [
    ("roll, pitch (°)", ["roll", "pitch"]),
    ("yaw (°, unwrapped)", ["yaw"]),
    ("velocity (m/s, NED)", ["vn", "ve", "vd"]),
    ("position (m, NED)", ["pn", "pe", "pd"]),
]
COLOURS = ["tab:blue", "tab:orange", "tab:green"]


def unwrap(deg):
    """Degrees without the jumps at ±180."""
    out, shift = [], 0.0
    for i, d in enumerate(deg):
        if i and d + shift - out[-1] > 180.0:
            shift -= 360.0
        elif i and d + shift - out[-1] < -180.0:
            shift += 360.0
        out.append(d + shift)
    return out


def main(src, dst):
    with open(src, newline="") as f:
        rows = list(csv.DictReader(f))
    t = [float(r["t"]) for r in rows]
    fig, axes = plt.subplots(4, 1, figsize=(10, 11), sharex=True)
    for ax, (title, names) in zip(axes, GROUPS):
        for name, c in zip(names, COLOURS):
            ours = [float(r[name]) for r in rows]
            ekf2 = [float(r[name + "_ekf2"]) for r in rows]
            if name == "yaw":
                ours, ekf2 = unwrap(ours), unwrap(ekf2)
            ax.plot(t, ekf2, color=c, lw=3.0, alpha=0.35, label=f"{name} EKF2")
            ax.plot(t, ours, color=c, lw=1.0, label=f"{name} hsmc")
        ax.set_ylabel(title)
        ax.grid(alpha=0.3)
        ax.legend(ncol=6, fontsize=7, loc="lower left")
    axes[0].set_title(
        "PX4-ECL replay ekf_gsf_reset: hsmc's IMU EKF (thin) against EKF2 (wide)"
    )
    axes[-1].set_xlabel("time (s); positions about the first fix, EKF2's height less its origin offset")
    fig.tight_layout()
    fig.savefig(dst, dpi=90)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
