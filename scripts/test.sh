#!/usr/bin/env bash
# The project's tests: Rust (unit, integration, the C program against the
# C interface), the Python bindings against the CLI, then the tables'
# example entries (a controller, an aiding sensor, an airframe) through
# every front end. Needs cargo, a C compiler and python3
# (with venv) and Debian's chromium with chromium-driver; fetches crates and
# Python packages (numpy, scipy, pandas, matplotlib, selenium, dask, maturin)
# from the package registries on first use; run as root, it installs
# chromium and chromium-driver with apt-get when they are missing.
# Everything builds in the `release` profile into `target/`, as the
# README's main command, maturin and the C library do: no crate is
# compiled twice (crates/workspace-hack keeps the features the same).
#
# The tests that read data from outside the project (the published curves,
# the PX4 log: ../shared, or the folder HSMC_SHARED_DIR names) are skipped
# where it is not, and named at the end; HSMC_REQUIRE_SHARED=1 (CI) makes
# them fail instead.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p target
export HSMC_SKIPPED_FILE="$PWD/target/skipped-shared.txt"
rm -f "$HSMC_SKIPPED_FILE"
skipped_summary() {
    [ -s "$HSMC_SKIPPED_FILE" ] || return 0
    n=$(wc -l < "$HSMC_SKIPPED_FILE")
    echo "$n tests skipped: the data from outside the project is not here ($(cut -f2 "$HSMC_SKIPPED_FILE" | sort -u | paste -sd, -) under ${HSMC_SHARED_DIR:-../shared}); docs/reproduce.md says how to get it:"
    cut -f1 "$HSMC_SKIPPED_FILE" | sed 's/^/  skipped: /'
}
trap skipped_summary EXIT
if ! command -v chromium >/dev/null || ! command -v chromedriver >/dev/null; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        export DEBIAN_FRONTEND=noninteractive
        apt-get install -y -q chromium chromium-driver >/dev/null \
            || { apt-get update -q >/dev/null && apt-get install -y -q chromium chromium-driver >/dev/null; }
    fi
fi
# The workspace's tests, the core's SIMD lanes among them (hsmc-sim asks
# for hsmc-core's `simd`). The Python module is tested from Python below.
cargo test --workspace --exclude hsmc-py --release
# The Python module against the CLI the Rust tests built (target/release/hsmc).
python3 -m venv target/pyenv
target/pyenv/bin/python -m pip install --quiet --disable-pip-version-check numpy scipy pandas matplotlib selenium==4.51.0
# Dask for hsmc.distributed's tests on a local two-process cluster (the
# package's `distributed` extra); HSMC_REQUIRE_DASK makes them fail, not
# skip, without it.
target/pyenv/bin/python -m pip install --quiet --disable-pip-version-check dask==2026.11.0 distributed==2026.11.0
# RotorPy's multirotor for the rigid-body plant's comparison (it needs only
# numpy and scipy; its other dependencies are for its own simulator).
target/pyenv/bin/python -m pip install --quiet --disable-pip-version-check --no-deps rotorpy==3.0.0
target/pyenv/bin/python -m pip install --quiet --disable-pip-version-check ./crates/hsmc-py
HSMC_BIN="$PWD/target/release/hsmc" HSMC_REQUIRE_DASK=1 target/pyenv/bin/python -m unittest discover -s crates/hsmc-py/tests -v
# The walk-through docs/python.md, block by block, as a notebook runs it.
target/pyenv/bin/python scripts/python_doc.py --out target/python-doc
# The converter of the published MATLAB figures (scripts/fig_to_csv.py) and
# the interactive report in headless Chromium (Debian's chromium and
# chromium-driver: .ci/run installs them).
command -v chromium >/dev/null && command -v chromedriver >/dev/null \
    || { echo "the report's browser test needs Debian's chromium and chromium-driver (as root: apt-get install chromium chromium-driver)" >&2; exit 1; }
HSMC_BIN="$PWD/target/release/hsmc" target/pyenv/bin/python -m unittest discover -s scripts/tests -v
# The example entries behind their features fly through every command
# (last: it rebuilds target/release/hsmc with the features).
scripts/example_entries.sh
