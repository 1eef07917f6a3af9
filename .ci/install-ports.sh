#!/usr/bin/env bash
# install-ports.sh (owner: ports helper): what make test-targets, test-integer-only, test-matrix,
# size and bench-targets need on a fresh Debian 12. --no-install-recommends matters: without it
# gcc-arm-none-eabi pulls in about 1.5 GB of libstdc++/newlib; the freestanding core and the
# ports need only gcc's own headers and libgcc.
# --list prints the package list (for .ci/ensure-packages.sh) and installs nothing.
set -euo pipefail
PACKAGES="gcc make binutils \
    gcc-arm-none-eabi binutils-arm-none-eabi \
    gcc-riscv64-unknown-elf \
    qemu-system-arm qemu-system-misc qemu-user \
    gcc-aarch64-linux-gnu libc6-dev-arm64-cross \
    gcc-arm-linux-gnueabihf libc6-dev-armhf-cross \
    gcc-s390x-linux-gnu libc6-dev-s390x-cross \
    gcc-powerpc-linux-gnu libc6-dev-powerpc-cross"
if [ "${1:-}" = --list ]; then echo $PACKAGES; exit 0; fi
export DEBIAN_FRONTEND=noninteractive
apt-get install -y --no-install-recommends $PACKAGES
# The real test volume (brainsmall.den) is fetched at build time by tests/targets/fetch_brainsmall.sh
# with apt-get download + dpkg-deb -x (never committed, never installed).
