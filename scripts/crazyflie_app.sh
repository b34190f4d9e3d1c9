#!/usr/bin/env bash
# The Crazyflie out-of-tree controller app (firmware/crazyflie) without a
# firmware checkout: its glue compiled against the firmware's interface
# headers (../shared/reference/crazyflie, or $HSMC_SHARED_DIR/reference/
# crazyflie) with the host's gcc and with arm-none-eabi-gcc for the
# Cortex-M4F; the host test of the glue on a simulated Crazyflie flight;
# the flight loop's static library built for thumbv7em-none-eabihf and
# linked with the glue. Without the headers it says so and stops (exit 0),
# unless HSMC_REQUIRE_SHARED=1 (CI). Needs what scripts/on_chip.sh needs
# (scripts/chip_packages.sh installs it as root), and target/release/hsmc
# (cargo build --release -p hsmc-cli).
set -euo pipefail
cd "$(dirname "$0")/.."
shared=${HSMC_SHARED_DIR:-../shared}
cf=$shared/reference/crazyflie
if [ ! -f "$cf/src/modules/interface/controller/controller.h" ]; then
    echo "crazyflie_app.sh: the firmware's interface headers are not in $cf (docs/firmware.md)" >&2
    [ "${HSMC_REQUIRE_SHARED:-0}" = 1 ] && exit 1
    exit 0
fi
scripts/chip_packages.sh
out=$PWD/target/crazyflie
mkdir -p "$out"
includes=(-I firmware/crazyflie/src -I "$cf/src/modules/interface" -I "$cf/src/modules/interface/controller"
    -I "$cf/src/hal/interface" -I "$cf/src/utils/interface/lighthouse")
cflags=(-std=c11 -O2 -Wall -Wextra -Werror -DCONFIG_CONTROLLER_OOT)
glue=firmware/crazyflie/src/hsmc_controller.c

# The host: the flight loop's library, the glue and its test.
cargo build --release -q --manifest-path firmware/crazyflie/rust/Cargo.toml --target-dir "$out/host"
hsmc=${CARGO_TARGET_DIR:-target}/release/hsmc
"$hsmc" run --airframe crazyflie --gains paper --scenario square --controller ahsmc \
    --out "$out/flight.csv" > /dev/null
cc "${cflags[@]}" "${includes[@]}" firmware/crazyflie/test/glue_test.c "$glue" \
    "$out/host/release/libhsmc_crazyflie.a" -lm -o "$out/glue_test"
"$out/glue_test" "$out/flight.csv"

# The chip: the glue for the Cortex-M4F, the library for thumbv7em (Debian's
# rustc, as scripts/on_chip.sh builds the image), linked with the glue and
# a stub of the firmware's PID to find what either leaves undefined.
arm=(-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard)
arm-none-eabi-gcc "${arm[@]}" "${cflags[@]}" "${includes[@]}" -c "$glue" -o "$out/hsmc_controller.o"
(cd firmware/crazyflie/rust && RUSTC=/usr/bin/rustc RUSTC_BOOTSTRAP=1 cargo build --release -q --locked \
    --ignore-rust-version --target thumbv7em-none-eabihf -Zbuild-std=core --target-dir "$out/chip")
lib=$out/chip/thumbv7em-none-eabihf/release/libhsmc_crazyflie.a
printf '%s\n' '#include "controller.h"' \
    'void controllerPidInit(void) {}' \
    'void controllerPid(control_t *c, const setpoint_t *s, const sensorData_t *d, const state_t *t, const stabilizerStep_t k) { (void)c; (void)s; (void)d; (void)t; (void)k; }' \
    > "$out/pid_stub.c"
arm-none-eabi-gcc "${arm[@]}" "${cflags[@]}" "${includes[@]}" -nostartfiles --specs=nosys.specs \
    -Wl,--gc-sections -Wl,-z,noexecstack -Wl,-e,controllerOutOfTree -Wl,--undefined=controllerOutOfTreeInit \
    -Wl,--undefined=controllerOutOfTreeTest "$out/hsmc_controller.o" "$out/pid_stub.c" "$lib" -lm \
    -o "$out/hsmc_controller.elf"
echo "crazyflie_app.sh: the glue and the flight loop link for the Cortex-M4F:"
arm-none-eabi-size "$out/hsmc_controller.elf"
