#!/usr/bin/env bash
# Debian's packages the chip's scripts need (scripts/on_chip.sh,
# scripts/crazyflie_app.sh): rustc-web and rust-web-src (a rustc whose core
# builds for thumbv7em-none-eabihf offline), gcc-arm-none-eabi (GNU ld and
# the C compiler for the Cortex-M4F) and qemu-system-arm. Installed with
# apt-get when missing and run as root; otherwise it names them and fails.
set -euo pipefail
packages=(rustc-web rust-web-src gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm)
missing=()
for p in "${packages[@]}"; do
    dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y -q "${missing[@]}" >/dev/null \
        || { apt-get update -q >/dev/null && apt-get install -y -q "${missing[@]}" >/dev/null; }
else
    echo "the chip's scripts need Debian's ${missing[*]} (as root: apt-get install ${missing[*]})" >&2
    exit 1
fi
