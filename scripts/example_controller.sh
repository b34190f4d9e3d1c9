#!/usr/bin/env bash
# The controller table is the only list of controllers: with the
# `example-controller` feature its sixth entry, `example`
# (crates/hsmc-core/src/controllers/example_pd.rs), builds the whole
# workspace and flies through every command. Builds the CLI in the quick
# `smoke` profile; each check fails the script if `example` is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo check --workspace --all-targets --features hsmc-core/example-controller
cargo build --profile smoke -p hsmc-cli --features example-controller
hsmc="$PWD/target/smoke/hsmc"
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
"$hsmc" leaderboard --runs 2 --scenarios setpoint --out-dir "$out/lb" > /dev/null
expect "$out/lb/leaderboard.md" "Example-PD"
test -s "$out/lb/leaderboard.png"
echo "example controller: run, compare, montecarlo, faults, tune and leaderboard fly it"
