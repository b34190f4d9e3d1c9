#!/usr/bin/env bash
# Regenerates configs/<airframe>/tuned-<controller>.toml (and .png) for the
# real airframes on the rigid-body plant, every controller with the same
# search: objective effort-weighted (the published targets belong to the
# paper's vehicle), budget 240, training seeds 0..9 (each drawing its own
# flight: [fleet]), search seed 1 (the PID from configs/<airframe>/start-pid.toml,
# its paper gains scaled by mass and inertia; the firmware's and PX4's
# controllers on the IMU EKF with motion capture, configs/imu-mocap.toml);
# and configs/<airframe>/tuned.toml, all ten in one file (a link to crates/hsmc-sim/configs/<airframe>/tuned.toml,
# which `hsmc leaderboard --airframe A` builds in).
# HSMC names the binary (default: a release build of this checkout).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -z "${HSMC:-}" ]; then
  cargo build --release -q -p hsmc-cli
  HSMC=./target/release/hsmc
fi
controllers=$("$HSMC" tune --help | sed -n 's/.*One of \(.*\)\./\1/p' | tr -d ',')
for a in crazyflie hummingbird; do
  mkdir -p "configs/$a"
  for c in $controllers; do
    # The PID starts from the paper's gains scaled to the airframe (its
    # gains are forces and torques, not accelerations).
    start=()
    if [ -f "configs/$a/start-$c.toml" ]; then
      start=(--config "configs/$a/start-$c.toml")
    fi
    # The firmware's and PX4's rate loops go unstable through the paper
    # EKF's estimated rates (docs/real-vehicle.md): they are tuned on the
    # IMU EKF with motion capture, the rest of the search the same.
    case $c in
      mellinger | cf-pid | indi | px4) start=(--config configs/imu-mocap.toml) ;;
    esac
    "$HSMC" tune --controller "$c" --airframe "$a" --gains paper --plant rigid-body \
      --objective effort-weighted "${start[@]}" --out "configs/$a/tuned-$c.toml"
  done
  {
    echo "# All ten tuned configurations of configs/$a/tuned-<controller>.toml in one file"
    echo "# (each changes its own controller only); written by configs/regenerate-airframes.sh."
    for c in $controllers; do
      echo
      cat "configs/$a/tuned-$c.toml"
    done
  } > "configs/$a/tuned.toml"
done
