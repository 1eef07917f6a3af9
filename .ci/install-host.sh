#!/bin/sh
# Packages the host program build/qvr needs (libpng for PNG output, Teem for NRRD input).
# .ci/run runs apt-get update before this.
set -eu
DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
    build-essential pkg-config libpng-dev libteem-dev
