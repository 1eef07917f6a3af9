#!/usr/bin/env bash
# Packages the test suite needs (owner: tests helper). Run by .ci/run after apt-get update.
# cmocka: the unit-test framework; binutils: nm/objcopy for the MUL64=0 core copy in
# test_fixed; libpng/Teem: test_render links the host library; dpkg-dev is not needed
# (apt-get download + dpkg-deb, from apt and dpkg, fetch the MRI volume).
# clang + libclang-rt-14-dev: the libFuzzer harnesses of tests/fuzz/ (make test-fuzz: libFuzzer,
# ASan and UBSan runtimes for clang 14); python3: tests/fuzz/make-seeds.py and the bad-input
# cases' make-cases.sh scripts.
# --list prints the package list (for .ci/ensure-packages.sh) and installs nothing.
set -euo pipefail
PACKAGES="build-essential pkg-config libcmocka-dev binutils ca-certificates libpng-dev libteem-dev clang libclang-rt-14-dev python3"
if [ "${1:-}" = --list ]; then echo $PACKAGES; exit 0; fi
export DEBIAN_FRONTEND=noninteractive
apt-get install -y --no-install-recommends $PACKAGES
