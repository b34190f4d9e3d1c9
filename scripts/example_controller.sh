#!/usr/bin/env bash
# The controller table is the only list of controllers: with the
# `example-controller` feature its sixth entry, `example`
# (crates/hsmc-core/src/controllers/example_pd.rs), builds the whole
# workspace and flies through every command of the CLI, the C interface
# (its program flies every name the library lists) and the Python module.
# Builds in the `release` profile, as scripts/test.sh does; each check fails the
# script if `example` is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo check --release --workspace --all-targets --features hsmc-core/example-controller
cargo build --release -p hsmc-cli --features example-controller
hsmc="$PWD/target/release/hsmc"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
expect() { # expect FILE PATTERN: FILE holds PATTERN
    grep -q -- "$2" "$1" || { echo "example controller: '$2' not in $1" >&2; exit 1; }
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
cargo test --release -p hsmc-ffi --features example-controller --test c_closed_loop \
    -- --nocapture > "$out/c.txt" 2>&1 || { cat "$out/c.txt"; exit 1; }
expect "$out/c.txt" "^example: final position error"
python3 -m venv target/pyenv
target/pyenv/bin/python -m pip install --quiet --disable-pip-version-check numpy
MATURIN_PEP517_ARGS="--features example-controller" \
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
PY
expect "$out/py.txt" "^python: example flies"
echo "example controller: run, compare, montecarlo, faults, tune, leaderboard, C and Python fly it"
