#!/usr/bin/env bash
# The controller table is the only list of controllers, the sensor table
# the only list of aiding sensors and suites, the airframe table the only
# list of airframes: with the `example-controller` feature the controller
# table's seventh entry, `example`
# (crates/hsmc-core/src/controllers/example_pd.rs), with `example-sensor` a
# downward range finder (crates/hsmc-sim/src/sensors/range.rs) flown by the
# suite `gps-range`, and with `example-airframe` the Hummingbird with a
# payload (crates/hsmc-core/src/rigid_body/airframes/example.rs), build the
# whole workspace and fly through every command of the CLI, the
# C interface (its program flies every controller name the library lists;
# its IMU flight controller takes the suite's settings) and the Python
# module. One build for the three entries.
# Builds in the `release` profile, as scripts/test.sh does; each check fails the
# script if `example` is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
features=hsmc-core/example-controller,hsmc-sim/example-sensor,hsmc-sim/example-airframe
cargo check --release --workspace --all-targets --features "$features"
cargo build --release -p hsmc-cli --features example-controller,example-sensor,example-airframe
hsmc="$PWD/target/release/hsmc"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
expect() { # expect FILE PATTERN: FILE holds PATTERN
    grep -q -- "$2" "$1" || { echo "example entries: '$2' not in $1" >&2; exit 1; }
}
"$hsmc" run --scenario setpoint --controller example --out "$out/run.csv" > "$out/run.txt"
expect "$out/run.txt" "| Example-PD |.*| ok |"
"$hsmc" compare --scenario square > "$out/compare.txt"
expect "$out/compare.txt" "| Example-PD |"
"$hsmc" montecarlo --scenario setpoint --controller example --runs 8 --out "$out/mc.csv" > /dev/null
expect "$out/mc.csv" "^setpoint,example,"
"$hsmc" faults --scenario setpoint --runs 2 --out-dir "$out/faults" > "$out/faults.txt"
expect "$out/faults.txt" "| Example-PD |"
"$hsmc" tune --controller example --objective rmse --budget 10 --out "$out/tuned.toml" > /dev/null
expect "$out/tuned.toml" "per_controller.example.controllers.example"
# The paper vehicle's leaderboard ranks the paper's five; a real airframe ranks the table.
"$hsmc" leaderboard --runs 2 --scenarios setpoint --airframe hummingbird --plant rigid-body --out-dir "$out/lb" > /dev/null
expect "$out/lb/leaderboard.md" "Example-PD"
test -s "$out/lb/leaderboard.png"
# The range finder: run, montecarlo, faults and the leaderboard fly the
# suite on the Hummingbird (its fault rows include GPS's glitch).
real=(--plant rigid-body --airframe hummingbird --sensors gps-range)
"$hsmc" run --scenario square --controller ahsmc "${real[@]}" --out "$out/range.csv" > "$out/range.txt"
expect "$out/range.txt" "gps-range sensors"
expect "$out/range.txt" "| AHSMC-EKF |.*| ok |"
"$hsmc" montecarlo --scenario setpoint --controller se3 --runs 4 "${real[@]}" --out "$out/range_mc.csv" > /dev/null
expect "$out/range_mc.csv" "^setpoint,se3,"
"$hsmc" faults --scenario setpoint --runs 2 "${real[@]}" --out-dir "$out/range_faults" > "$out/range_faults.txt"
expect "$out/range_faults.txt" "gps_glitch"
"$hsmc" leaderboard --runs 2 --scenarios setpoint "${real[@]}" --out-dir "$out/range_lb" > /dev/null
expect "$out/range_lb/leaderboard.md" "GPS, range finder and magnetometer"
# A bad setting of the new section is named.
printf '[sensors.range]\nmax_tilt = 2.0\n' > "$out/bad.toml"
if "$hsmc" run --scenario setpoint --controller se3 --config "$out/bad.toml" "${real[@]}" --out "$out/bad.csv" 2> "$out/bad.txt"; then
    echo "example entries: a range finder tilted beyond π/2 was accepted" >&2; exit 1
fi
expect "$out/bad.txt" "sensors.range.max_tilt"
# The payload airframe: a rigid body on the Hummingbird's tuned gains,
# 0.65 kg in the run's heading, through run, montecarlo, faults and the
# leaderboard.
payload=(--airframe hummingbird-payload)
"$hsmc" run --scenario square --controller se3 "${payload[@]}" --out "$out/payload.csv" > "$out/payload.txt"
expect "$out/payload.txt" "hummingbird-payload"
expect "$out/payload.txt" "| SE3-EKF |.*| ok |"
"$hsmc" montecarlo --scenario setpoint --controller ahsmc --runs 4 "${payload[@]}" --out "$out/payload_mc.csv" > /dev/null
expect "$out/payload_mc.csv" "^setpoint,ahsmc,"
"$hsmc" faults --scenario setpoint --runs 2 "${payload[@]}" --out-dir "$out/payload_faults" > "$out/payload_faults.txt"
expect "$out/payload_faults.txt" "| SE3-EKF |"
"$hsmc" leaderboard --runs 2 --scenarios setpoint "${payload[@]}" --out-dir "$out/payload_lb" > /dev/null
expect "$out/payload_lb/leaderboard.md" "hummingbird-payload"
cargo test --release -p hsmc-ffi --features example-controller,example-sensor,example-airframe --test c_closed_loop \
    -- --nocapture > "$out/c.txt" 2>&1 || { cat "$out/c.txt"; exit 1; }
expect "$out/c.txt" "^example: final position error"
expect "$out/c.txt" "^imu suite gps-range: z 1.0000 m"
expect "$out/c.txt" "^airframe hummingbird-payload: final position error"
python3 -m venv target/pyenv
target/pyenv/bin/python -m pip install --quiet --disable-pip-version-check numpy
MATURIN_PEP517_ARGS="--features example-controller,example-sensor,example-airframe" \
    target/pyenv/bin/python -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps ./crates/hsmc-py
target/pyenv/bin/python - > "$out/py.txt" <<'PY'
import numpy as np
import hsmc
r = hsmc.run("setpoint", "example")
assert r["diverged"] is None and r["controller"] == "example", r["diverged"]
assert "example" in hsmc.compare("setpoint", controllers=["pid", "example"])
mc = hsmc.montecarlo("setpoint", "example", runs=4, jobs=1)
assert len(mc["seed"]) == 4 and not mc["diverged"].any()
fc = hsmc.FlightController("example")
print("python: example flies run, compare, montecarlo; FlightController", fc.update_status)
real = dict(plant="rigid-body", airframe="hummingbird", sensors="gps-range")
r = hsmc.run("square", "ahsmc", **real)
assert r["diverged"] is None, r["diverged"]
err = np.sqrt(np.mean((r["z_hat"] - r["z"]) ** 2))
mc = hsmc.montecarlo("setpoint", "se3", runs=2, jobs=1, **real)
assert not mc["diverged"].any()
imu = hsmc.ImuFlightController("se3", airframe="hummingbird", sensors="gps-range")
print(f"python: gps-range flies run (height estimate rms {err:.3f} m), montecarlo; ImuFlightController")
assert "hummingbird-payload" in hsmc.AIRFRAMES
r = hsmc.run("square", "se3", airframe="hummingbird-payload")
assert r["diverged"] is None, r["diverged"]
heavy = hsmc.run("setpoint", "se3", airframe="hummingbird-payload")
light = hsmc.run("setpoint", "se3", airframe="hummingbird")
# Hover thrust is m g: 0.65 kg against 0.5 kg at the end of the set point.
ratio = heavy["fz"][-1] / light["fz"][-1]
assert abs(ratio - 0.65 / 0.5) < 0.02, ratio
mc = hsmc.montecarlo("setpoint", "se3", runs=2, jobs=1, airframe="hummingbird-payload")
assert not mc["diverged"].any()
body = hsmc.RigidBody("hummingbird-payload")
print(f"python: hummingbird-payload flies run (hover thrust {ratio:.3f} x the Hummingbird's), montecarlo; RigidBody")
PY
expect "$out/py.txt" "^python: example flies"
expect "$out/py.txt" "^python: gps-range flies"
expect "$out/py.txt" "^python: hummingbird-payload flies"
echo "example entries: run, compare, montecarlo, faults, tune, leaderboard, C and Python fly the example controller, the range finder and the payload airframe"
