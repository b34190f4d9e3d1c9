# hsmc's controller as a Crazyflie out-of-tree controller app. Build it in
# a checkout of the Crazyflie firmware (with its submodules and toolchain,
# and a Rust toolchain with the thumbv7em-none-eabihf target):
#
#   make CRAZYFLIE_BASE=/path/to/crazyflie-firmware
#   make CRAZYFLIE_BASE=/path/to/crazyflie-firmware cload
#
# docs/firmware.md says what runs and what was tested.
CRAZYFLIE_BASE ?= ../../../crazyflie-firmware

# The app layer and the out-of-tree controller on (app-config).
OOT_CONFIG := $(PWD)/app-config

include $(CRAZYFLIE_BASE)/tools/make/oot.mk
