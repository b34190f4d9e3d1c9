#!/usr/bin/env bash
# Regenerates docs/real-vehicle/: the nominal leaderboard (100 held-out
# seeds, 100..199, each drawing its own flight) of every controller with
# its paper and its tuned gains on the paper's three scenarios (the paper
# vehicle's six controllers: the firmware's and PX4's fly the real-vehicle
# scenarios below), for the
# Crazyflie and the Hummingbird on the rigid-body plant and on the paper's
# plant, and for the paper's vehicle on the rigid-body plant; then the
# real-vehicle scenarios (the 1 m step, the figure eight and the gust
# hover) on the IMU EKF, nominal and under the fault suite sized per
# airframe. docs/real-vehicle.md quotes them.
# With --tune it first retunes every controller per airframe
# (configs/regenerate-airframes.sh, 40 min on 2 cores) and rebuilds, so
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
    # (the paper's vehicle ranks the paper's five, as its own leaderboard)
    six=$([ "$a" = paper ] || echo "--controllers paper-vehicle")
    # shellcheck disable=SC2086 # $six is one option and its value, or nothing
    "$HSMC" leaderboard --airframe "$a" --plant "$p" --conditions nominal \
      --scenarios setpoint,trajectory,square $six \
      --out-dir "docs/real-vehicle/$a-$p" > /dev/null
  done
done
# The same on the IMU EKF with each sensor suite (the rigid body only:
# the IMU reads its specific force).
for a in crazyflie hummingbird; do
  for s in mocap gps; do
    "$HSMC" leaderboard --airframe "$a" --plant rigid-body --sensors "$s" \
      --scenarios setpoint,trajectory,square --controllers paper-vehicle --conditions nominal \
      --out-dir "docs/real-vehicle/$a-rigid-body-$s" > /dev/null
  done
done
# The scenarios a real vehicle flies (a real airframe's default: the 1 m
# step, the figure eight and the gust hover), with the IMU EKF: all ten
# controllers, the firmware's and PX4's among them (docs/real-vehicle.md
# "The controllers real drones fly").
for a in crazyflie hummingbird; do
  for s in mocap gps; do
    "$HSMC" leaderboard --airframe "$a" --plant rigid-body --sensors "$s" \
      --conditions nominal --out-dir "docs/real-vehicle/$a-real-scenarios-$s" > /dev/null
  done
done
# The IMU EKF's own sensor faults (docs/robustness.md), 20 held-out seeds
# per cell, next to the nominal flights of the same seeds.
for a in crazyflie hummingbird; do
  for s in mocap gps; do
    own=$([ "$s" = gps ] && echo gps_glitch || echo mocap_dropout)
    "$HSMC" leaderboard --airframe "$a" --plant rigid-body --sensors "$s" --runs 20 \
      --scenarios setpoint,trajectory,square --controllers paper-vehicle \
      --conditions "nominal,gyro_bias,accel_saturation,$own" \
      --out-dir "docs/real-vehicle/$a-rigid-body-$s-faults" > /dev/null
  done
done
# The fault suite sized for each airframe (docs/robustness.md, "Sized per
# vehicle") on the real-vehicle scenarios, all ten controllers, 20
# held-out seeds per cell: the leaderboard under every row (RMSE and
# lost flights with 95 % intervals, next to the nominal flights of the
# same seeds) and the suite's held / degraded / lost classification, on
# the rigid body with the paper's EKF (full-state measurement) and with
# the IMU EKF (motion capture, GPS) (docs/real-vehicle.md "Under the fault
# suite").
for a in crazyflie hummingbird; do
  for s in paper mocap gps; do
    dir="docs/real-vehicle/$a-real-scenarios-$([ "$s" = paper ] || echo "$s-")faults"
    sensors=$([ "$s" = paper ] || echo "--sensors $s")
    # shellcheck disable=SC2086 # $sensors is one option and its value, or nothing
    "$HSMC" leaderboard --airframe "$a" --plant rigid-body $sensors --runs 20 \
      --conditions all --out-dir "$dir" > /dev/null
    # The heat maps below are these folders' figures: the leaderboard's
    # bar charts of every condition would add 3.7 MB a folder.
    rm -f "$dir"/leaderboard*.png
    for sc in step figure-eight gust-hover; do
      # shellcheck disable=SC2086
      "$HSMC" faults --airframe "$a" --plant rigid-body $sensors --runs 20 --seed 100 \
        --scenario "$sc" --out-dir "$dir" > "$dir/faults_$sc.md"
    done
  done
done
# Their summary: every controller's flights held, degraded, lost and
# diverged per airframe and estimator, and per row.
python3 scripts/fault_summary.py docs/real-vehicle
