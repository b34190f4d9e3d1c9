#!/usr/bin/env bash
# The invariants of docs/architecture.md that a grep can check (the others
# have tests; the document names each check). Prints every breach and
# exits 1 if there is one.
set -uo pipefail
cd "$(dirname "$0")/.."
fail=0
breach() { echo "invariant: $1" >&2; fail=1; }
library="crates/hsmc-core/src crates/hsmc-chip/src firmware/crazyflie/rust/src firmware/stm32f405/src crates/hsmc-sim/src crates/hsmc-studies/src crates/hsmc-report/src crates/hsmc-ffi/src crates/hsmc-py/src"

# 1. No include_str!/include_bytes! reaching outside its crate (cargo
#    package ships one crate's folder only).
while IFS=: read -r file _ path; do
    crate=$(echo "$file" | cut -d/ -f1-2)
    target=$(realpath -m "$(dirname "$file")/$path")
    case "$target" in
        "$(realpath "$crate")"/*) ;;
        *) breach "$file includes $path, outside $crate" ;;
    esac
done < <(grep -rnoE 'include_(str|bytes)!\("[^"]+"' crates --include=*.rs | sed -E 's/include_(str|bytes)!\("//; s/"$//')

# 2. No Result<_, String> in library code (the CLI's flag parsers are clap's).
if grep -rnE 'Result<[^;{]*, *String>' $library --include=*.rs; then
    breach "Result<_, String> in library code (above)"
fi

# 3. Code and docs describe the present: no numbers of past work items
#    (history is in CHANGELOG.md).
if grep -rniE '\b(issue|session|work period) #?[0-9]+' crates docs README.md BENCHMARKS.md \
    --include=*.rs --include=*.md --include=*.toml --include=*.py --include=*.pyi --include=*.h; then
    breach "a past work item's number (above)"
fi

# 4. Every crate inherits the workspace's rust-version (hsmc-py, outside
#    the workspace, states the same one).
want=$(grep -E '^rust-version' Cargo.toml | cut -d'"' -f2)
for toml in crates/*/Cargo.toml; do
    grep -qE '^rust-version(\.workspace)? *= *(true|"'"$want"'")' "$toml" \
        || breach "$toml does not inherit rust-version $want"
done

# 5. Only the estimator stage knows the filter order: FilterInput's
#    variants appear in its module, the flight loop that picks the correct
#    order, and the configuration that reads and checks it.
allowed="crates/hsmc-core/src/estimator.rs crates/hsmc-core/src/flight.rs crates/hsmc-sim/src/config/validate.rs crates/hsmc-sim/src/config/presets.rs crates/hsmc-sim/src/flight.rs crates/hsmc-sim/src/config/mod.rs"
for f in $(grep -rlE 'FilterInput::(Previous|Current)' $library --include=*.rs); do
    case " $allowed " in
        *" $f "*) ;;
        *) breach "$f branches on the filter order (only the estimator stage may)" ;;
    esac
done

# 6. One list of controllers: no match over ControllerKind's variants
#    outside the core's table (a new entry would not compile there).
if grep -rnE 'ControllerKind::(Ahsmc|Ihsmc|Chsmc|Pid|Sosmc) *=>' $library --include=*.rs \
    | grep -v 'crates/hsmc-core/src/controllers/registry.rs'; then
    breach "a match over the controllers outside the table (above)"
fi

# 6b. One list of sensors and suites: no match over the IMU EKF's suites
#    outside the sensor table (hsmc-sim/src/sensors/table.rs).
if grep -rnE 'SensorSuite::(Mocap|Gps)[A-Za-z]* *=>' $library --include=*.rs \
    | grep -v 'crates/hsmc-sim/src/sensors/table.rs'; then
    breach "a match over the sensor suites outside the table (above)"
fi

# 6c. One list of airframes: no match over the real airframes outside the
#    airframe table (hsmc-core/src/rigid_body/airframes.rs).
if grep -rnE 'AirframeName::(Crazyflie|Hummingbird)[A-Za-z]* *=>' $library --include=*.rs \
    | grep -v 'crates/hsmc-core/src/rigid_body/airframes.rs'; then
    breach "a match over the airframes outside the table (above)"
fi

# 7. No two modules of a crate import each other, directly or round a
#    longer cycle (scripts/module_cycles.py lists the imports).
python3 scripts/module_cycles.py > /dev/null || { python3 scripts/module_cycles.py | grep cycle: >&2; breach "modules that import each other (above)"; }

# 8. The C interface steps a plant without the studies' machinery: no
#    rayon, CMA-ES, progress bars or plotting in its dependency tree.
if cargo tree -p hsmc-ffi -e normal --prefix none 2>/dev/null | grep -E '^(rayon|cmaes|indicatif|plotters|hsmc-studies) '; then
    breach "hsmc-ffi depends on the studies' machinery (above)"
fi

# 9. Outputs are written through hsmc_sim::output::set (checked against
#    the inputs, replaced as a set, folders created there): no other file
#    of the library or the CLI creates a file or a folder (test modules,
#    after #[cfg(test)], aside; the partial and lock files of a batch are
#    its own; shared.rs appends a skipped test's name to the test script's
#    list).
creates='fs::write\(|File::create\(|\.create\(true\)|Writer::from_path\(|create_dir(_all)?\(|File::options\('
for f in $(grep -rlE "$creates" $library crates/hsmc-cli/src --include=*.rs); do
    case "$f" in
        crates/hsmc-sim/src/output/set.rs|crates/hsmc-sim/src/montecarlo/partial.rs|crates/hsmc-sim/src/shared.rs) continue ;;
    esac
    if sed '/#\[cfg(test)\]/,$d' "$f" | grep -nE "$creates"; then
        breach "$f creates a file outside the output set (above)"
    fi
done

if [ "$fail" -eq 0 ]; then echo "invariants: all hold"; fi
exit "$fail"
