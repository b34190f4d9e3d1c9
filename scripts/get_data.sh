#!/usr/bin/env bash
# Fetches the data from outside the project that `hsmc reproduce`, the
# report's overlay and a few tests read, into ${HSMC_SHARED_DIR:-../shared}
# (the layout CI has; docs/reproduce.md). Needs git, python3 with numpy and
# scipy, and the network. Nothing it fetches belongs in the repository.
#
# - reference/scenario1/: the authors' published set-point figures
#   (https://github.com/aralab-unr/HSMC-EKF-for-Quadrotor-UAVs, MATLAB .fig
#   files), converted to CSV by scripts/fig_to_csv.py;
# - reference/px4/sample.ulg: the test log of PX4's ULog parser pyulog
#   (https://github.com/PX4/pyulog, test/sample.ulg, BSD-3-Clause).
set -euo pipefail
cd "$(dirname "$0")/.."
dest="${HSMC_SHARED_DIR:-../shared}"
python3 -c "import numpy, scipy" 2>/dev/null \
    || { echo "scripts/fig_to_csv.py needs numpy and scipy: python3 -m pip install numpy scipy" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
git clone -q --depth 1 https://github.com/aralab-unr/HSMC-EKF-for-Quadrotor-UAVs "$tmp/authors"
mkdir -p "$dest/reference/scenario1" "$dest/reference/px4"
python3 scripts/fig_to_csv.py "$tmp/authors/HSMC_Kalman Fillter/setpoint/figure" "$dest/reference/scenario1"
git clone -q --depth 1 https://github.com/PX4/pyulog "$tmp/pyulog"
cp "$tmp/pyulog/test/sample.ulg" "$dest/reference/px4/sample.ulg"
echo "the published set-point curves and the PX4 log are in $dest/reference"
