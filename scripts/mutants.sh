#!/usr/bin/env bash
# Mutation testing (cargo-mutants) of hsmc-core, hsmc-sim, hsmc-studies and hsmc-ffi on the
# fast `mutants` profile (no LTO, 16 codegen units, incremental: a mutant
# rebuilds in seconds). Hours for everything, so not in CI; for maintainers.
#
#   scripts/mutants.sh GROUP [-- CARGO-MUTANTS FLAGS]
#
# GROUP is one module with the tests that check it (each mutant runs only
# those, so a score is a lower bound), or `all` (every mutant of the three
# crates against all their tests). A group of hsmc-sim also runs the
# golden test of hsmc-studies (--test-package):
#   faults       hsmc-sim src/faults/          lib, tests/faults.rs, hsmc-studies tests/golden.rs
#   suite        hsmc-studies src/suite.rs     lib, tests/golden.rs
#   leaderboard  hsmc-studies src/leaderboard/ lib, tests/leaderboard.rs
#   tune         hsmc-studies src/tune/        lib, tests/tune.rs
#   floor        hsmc-studies src/floor.rs     lib
#   metrics      hsmc-sim src/metrics.rs       lib, hsmc-studies tests/golden.rs
#   flight       hsmc-core src/flight.rs   lib, tests/flight_api.rs
#   ffi          hsmc-ffi                  all its tests (the C program too)
#   rigid-body   hsmc-core src/rigid_body/     lib and tests of hsmc-core but lanes.rs
#   ins          hsmc-core src/ins/            the same
#   flight-imu   hsmc-core src/flight_imu.rs   the same
#   mixer        hsmc-core src/mixer.rs        the same
#   se3          hsmc-core src/controllers/se3.rs  the same
#   onboard      hsmc-sim src/sim/onboard.rs   lib, tests/rigid_body.rs, tests/ekf_consistency.rs
#   sensors      hsmc-sim src/sensors/         lib, tests/rigid_body.rs, tests/ekf_consistency.rs
#   fleet        hsmc-sim src/fleet.rs         lib, tests/rigid_body.rs
#   shard        hsmc-studies src/shard.rs, src/merged.rs  lib, hsmc-cli tests/shards.rs
#   page         hsmc-report src/page/         lib, tests/page.rs
#   ulog         hsmc-cli src/ulog.rs          bin, tests/estimate.rs
# The hsmc-core groups run hsmc-core's own tests only: the flight tests
# of hsmc-sim catch more, but a module's own tests should pin its values.
# Results in mutants.out/GROUP/mutants.out/ (caught.txt, missed.txt,
# unviable.txt, timeout.txt, outcomes.json). After a fix, `scripts/mutants.sh GROUP -- --iterate`
# skips the mutants already caught (with `--shard` it then samples anew
# from the rest, mostly mutants not yet run). Installs cargo-mutants from
# the crate registry if it is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
group=${1:-}
[ $# -gt 0 ] && shift
[ "${1:-}" = "--" ] && shift
command -v cargo-mutants >/dev/null || cargo install --locked cargo-mutants
# The copy cargo-mutants builds in is elsewhere: name the shared folder.
HSMC_SHARED_DIR="$(cd .. && pwd)/shared"
export HSMC_SHARED_DIR
# cargo-mutants' replacements of a returned nalgebra vector or matrix
# (`Vector3::new()`, `::from(0.0)`, `::from_iter([1.0])`) do not build or
# panic on their length: left out, as unviable noise that costs a build each.
common=(--profile mutants --copy-vcs true --output "mutants.out/$group"
  --exclude-re '(Vector|Matrix|Quaternion|Unit)[A-Za-z0-9]*(<[^>]*>)?::(new|from|from_iter)\((\)|\[?-?[01]\.0\]?\))')
# The test targets go to every cargo call (-C), so that a mutant's build
# compiles only the test binaries that run.
tests() { for t in "$@"; do printf -- '--cargo-arg=%s\n' "$t"; done; }
# The published table's test re-simulates 1000 runs (30 s at this profile)
# and checks none of these modules.
skip_slow=$(for t in -- --skip published::; do printf -- '--cargo-test-arg=%s\n' "$t"; done)
# hsmc-core's tests but the SIMD lanes' (they recompile every generic
# function at three lane widths for each mutant, and test the lanes equal
# to scalar runs, not values).
core_tests=$(tests --lib --test=flight_api --test=flight_imu --test=moving_yaw --test=stack --test=equations_doc)
case "$group" in
  faults)      args=(-p hsmc-sim --test-package hsmc-sim --test-package hsmc-studies -f 'crates/hsmc-sim/src/faults/*.rs' $(tests --lib --test=faults --test=golden) $skip_slow) ;;
  suite)       args=(-p hsmc-studies -f crates/hsmc-studies/src/suite.rs $(tests --lib --test=golden) $skip_slow) ;;
  leaderboard) args=(-p hsmc-studies -f 'crates/hsmc-studies/src/leaderboard/*.rs' $(tests --lib --test=leaderboard) $skip_slow) ;;
  tune)        args=(-p hsmc-studies -f 'crates/hsmc-studies/src/tune/*.rs' $(tests --lib --test=tune) $skip_slow) ;;
  floor)       args=(-p hsmc-studies -f crates/hsmc-studies/src/floor.rs $(tests --lib) $skip_slow) ;;
  metrics)     args=(-p hsmc-sim --test-package hsmc-sim --test-package hsmc-studies -f crates/hsmc-sim/src/metrics.rs $(tests --lib --test=golden) $skip_slow) ;;
  flight)      args=(-p hsmc-core -f crates/hsmc-core/src/flight.rs $(tests --lib --test=flight_api)) ;;
  ffi)         args=(-p hsmc-ffi) ;;
  rigid-body)  args=(-p hsmc-core -f 'crates/hsmc-core/src/rigid_body/*.rs' $core_tests) ;;
  ins)         args=(-p hsmc-core -f 'crates/hsmc-core/src/ins/*.rs' $core_tests) ;;
  flight-imu)  args=(-p hsmc-core -f crates/hsmc-core/src/flight_imu.rs $core_tests) ;;
  mixer)       args=(-p hsmc-core -f crates/hsmc-core/src/mixer.rs $core_tests) ;;
  se3)         args=(-p hsmc-core -f crates/hsmc-core/src/controllers/se3.rs $core_tests) ;;
  onboard)     args=(-p hsmc-sim -f crates/hsmc-sim/src/sim/onboard.rs $(tests --lib --test=rigid_body --test=ekf_consistency)) ;;
  sensors)     args=(-p hsmc-sim -f 'crates/hsmc-sim/src/sensors/*.rs' $(tests --lib --test=rigid_body --test=ekf_consistency)) ;;
  fleet)       args=(-p hsmc-sim -f crates/hsmc-sim/src/fleet.rs $(tests --lib --test=rigid_body)) ;;
  shard)       args=(-p hsmc-studies --test-package hsmc-studies --test-package hsmc-cli -f crates/hsmc-studies/src/shard.rs -f crates/hsmc-studies/src/merged.rs $(tests --lib --test=shards)) ;;
  page)        args=(-p hsmc-report -f 'crates/hsmc-report/src/page/*.rs' $(tests --lib --test=page)) ;;
  ulog)        args=(-p hsmc-cli -f crates/hsmc-cli/src/ulog.rs $(tests --bins --test=estimate)) ;;
  all)         args=(-p hsmc-core -p hsmc-sim -p hsmc-studies -p hsmc-ffi) ;;
  *) echo "usage: scripts/mutants.sh GROUP|all [-- FLAGS] (groups: see the top of this script)" >&2; exit 2 ;;
esac
mkdir -p "mutants.out/$group"
exec cargo mutants "${common[@]}" "${args[@]}" "$@"
