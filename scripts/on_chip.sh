#!/usr/bin/env bash
# hsmc-chip's flights on an emulated STM32F405 (QEMU's netduinoplus2, the
# Crazyflie 2.x's processor) and on the host: the two must print the same
# text, to the bit (the trajectories' samples and the digest of every
# period). Then the chip's budget: flash and RAM (arm-none-eabi-size), and
# each flight loop's peak stack and instructions per period.
#
# Needs Debian's rustc-web and rust-web-src (a rustc whose core can be
# built for thumbv7em-none-eabihf offline), gcc-arm-none-eabi (its GNU ld
# links the image) and qemu-system-arm; run as root, it installs them with
# apt-get when they are missing (scripts/chip_packages.sh). The host's own
# toolchain builds the host side. Writes into target/chip/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/chip_packages.sh
out=$PWD/target/chip
mkdir -p "$out"
# The image: Debian's rustc builds core for the chip (build-std, hence
# RUSTC_BOOTSTRAP); its 1.85 is older than the workspace's rust-version,
# which the host's crates need and the chip's do not.
(cd firmware/stm32f405 && RUSTC=/usr/bin/rustc RUSTC_BOOTSTRAP=1 CARGO_TARGET_DIR="$out/build" \
    cargo build --release --locked --ignore-rust-version -q)
elf=$out/build/thumbv7em-none-eabihf/release/hsmc-stm32f405
timeout 900 qemu-system-arm -machine netduinoplus2 -nographic -monitor none \
    -semihosting-config enable=on,target=native -icount shift=0 -kernel "$elf" > "$out/chip.txt" \
    || { echo "on_chip.sh: the image failed in QEMU (exit $?); its output is in $out/chip.txt" >&2; exit 1; }
# The host's side with the workspace's features, as scripts/test.sh builds
# it (no second build of the shared crates).
cargo build --release -q --workspace --exclude hsmc-py --example flights
"${CARGO_TARGET_DIR:-target}/release/examples/flights" > "$out/host.txt"
grep -E '^(flight|row|digest|final|stopped) ' "$out/chip.txt" > "$out/chip-flights.txt" || true
if ! cmp -s "$out/host.txt" "$out/chip-flights.txt"; then
    echo "on_chip.sh: the chip and the host differ:" >&2
    diff "$out/host.txt" "$out/chip-flights.txt" | head -8 >&2 || true
    python3 scripts/chip_difference.py "$out/host.txt" "$out/chip-flights.txt" >&2
    exit 1
fi
echo "on_chip.sh: the chip and the host agree to the bit ($(grep -c '^digest' "$out/host.txt") flights, $(grep -c '^row' "$out/host.txt") sampled rows)"
arm-none-eabi-size "$elf"
grep -E '^(calibration|state|budget) ' "$out/chip.txt"
