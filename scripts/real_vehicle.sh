#!/usr/bin/env bash
# Regenerates docs/real-vehicle/: the nominal leaderboard (100 held-out
# seeds, 100..199, each drawing its own flight) of every controller with
# its paper and its tuned gains, for the Crazyflie and the Hummingbird on
# the rigid-body plant and on the paper's plant, and for the paper's
# vehicle on the rigid-body plant. docs/real-vehicle.md quotes them.
# With --tune it first retunes every controller per airframe
# (configs/regenerate-airframes.sh, 15 min on 2 cores) and rebuilds, so
# that the leaderboards rank the new gains.
# HSMC names the binary (default: a release build of this checkout).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" = "--tune" ]; then
  HSMC=${HSMC:-} configs/regenerate-airframes.sh
  unset HSMC # the built-in tuned gains changed: rebuild
fi
if [ -z "${HSMC:-}" ]; then
  cargo build --release -q -p hsmc-cli
  HSMC=./target/release/hsmc
fi
for a in crazyflie hummingbird paper; do
  for p in rigid-body paper; do
    [ "$a/$p" = paper/paper ] && continue # docs/leaderboard.md
    "$HSMC" leaderboard --airframe "$a" --plant "$p" --conditions nominal \
      --out-dir "docs/real-vehicle/$a-$p" > /dev/null
  done
done
# The same on the IMU EKF with each sensor suite (the rigid body only:
# the IMU reads its specific force).
for a in crazyflie hummingbird; do
  for s in mocap gps; do
    "$HSMC" leaderboard --airframe "$a" --plant rigid-body --sensors "$s" \
      --conditions nominal --out-dir "docs/real-vehicle/$a-rigid-body-$s" > /dev/null
  done
done
# The IMU EKF's own sensor faults (docs/robustness.md), 20 held-out seeds
# per cell, next to the nominal flights of the same seeds.
for a in crazyflie hummingbird; do
  for s in mocap gps; do
    own=$([ "$s" = gps ] && echo gps_glitch || echo mocap_dropout)
    "$HSMC" leaderboard --airframe "$a" --plant rigid-body --sensors "$s" --runs 20 \
      --conditions "nominal,gyro_bias,accel_saturation,$own" \
      --out-dir "docs/real-vehicle/$a-rigid-body-$s-faults" > /dev/null
  done
done
