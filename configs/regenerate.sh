#!/usr/bin/env bash
# Regenerates configs/tuned-<controller>.toml (and .png) with the defaults of
# `hsmc tune` (objective target, budget 240, training seeds 0..9, search
# seed 1) and configs/tuned.toml, all five in one file (a link to
# crates/hsmc-studies/configs/tuned.toml, which the leaderboard builds in).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p hsmc-cli
for c in ahsmc ihsmc chsmc pid sosmc; do
  ./target/release/hsmc tune --controller "$c" --out "configs/tuned-$c.toml"
done
{
  echo "# All five tuned configurations of configs/tuned-<controller>.toml in one file"
  echo "# (each changes its own controller only); written by configs/regenerate.sh."
  for c in ahsmc ihsmc chsmc pid sosmc; do
    echo
    cat "configs/tuned-$c.toml"
  done
} > configs/tuned.toml
