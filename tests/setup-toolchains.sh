#!/bin/sh
# Install the toolchains the Cortex-M3 export tests use (tests/export/test_export_c_cortex_m3.py),
# on Debian/Ubuntu, only when something is missing. Idempotent and quiet; needs root (or sudo) only
# when it installs. When the tools cannot be installed it says why and exits 0: the tests that need
# them are then skipped with that reason, and the rest of the suite runs. Packages: gcc-arm-none-eabi (cross compiler), libnewlib-arm-none-eabi (C library
# and rdimon.specs for semihosting), qemu-system-arm (the mps2-an385 Cortex-M3 board model).
set -u

give_up() {
    echo "setup-toolchains: $1; the Cortex-M3 tests will be skipped" >&2
    exit 0
}

have_all() {
    command -v arm-none-eabi-gcc >/dev/null 2>&1 &&
        command -v arm-none-eabi-size >/dev/null 2>&1 &&
        command -v qemu-system-arm >/dev/null 2>&1 &&
        [ -f "$(arm-none-eabi-gcc -print-file-name=rdimon.specs)" ]
}

if have_all; then
    exit 0
fi
if ! command -v apt-get >/dev/null 2>&1; then
    give_up "apt-get not found (install gcc-arm-none-eabi, libnewlib-arm-none-eabi and qemu-system-arm by hand)"
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
    SUDO="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq >/dev/null || give_up "apt-get update failed"
$SUDO apt-get install -y -qq --no-install-recommends gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm \
    >/dev/null || give_up "apt-get install failed"
have_all || give_up "installed, but the tools are still not usable"
