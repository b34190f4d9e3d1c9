#!/usr/bin/env bash
# The project's tests: Rust (unit, integration, the C program against the
# C interface), then the Python bindings against the CLI. Needs cargo, a C
# compiler and python3 (with venv); fetches crates and Python packages
# (numpy, scipy, maturin) from the package registries on first use.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace --release
# The core in SIMD lanes (4 and 8): each lane bit-identical to the scalar run.
cargo test --release -p hsmc-core --features simd --test lanes
# A sixth controller behind a feature flies through every command.
scripts/example_controller.sh
# The CLI the Python tests compare against (already built by the tests).
cargo build --release -p hsmc-cli
python3 -m venv target/pyenv
export CARGO_TARGET_DIR="$PWD/target/py"
target/pyenv/bin/python -m pip install --quiet --disable-pip-version-check numpy scipy ./crates/hsmc-py
HSMC_BIN="$PWD/target/release/hsmc" target/pyenv/bin/python -m unittest discover -s crates/hsmc-py/tests -v
# The converter of the published MATLAB figures (scripts/fig_to_csv.py).
target/pyenv/bin/python -m unittest discover -s scripts/tests -v
