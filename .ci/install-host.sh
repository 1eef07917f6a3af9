#!/bin/sh
# Packages the host program build/qvr needs (libpng for PNG output, Teem for NRRD input).
# .ci/run runs apt-get update before this.
# --list prints the package list (for .ci/ensure-packages.sh) and installs nothing.
set -eu
PACKAGES="build-essential pkg-config libpng-dev libteem-dev"
if [ "${1:-}" = --list ]; then echo $PACKAGES; exit 0; fi
DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $PACKAGES
