#!/usr/bin/env bash
# Packages `make bench` and `make bench-smoke` need (owner: bench). Run by .ci/run after
# apt-get update; also fine to run by hand on a Debian 12 machine.
#  - the peers: VTK 9.1 through Python (python3-vtk9, run with /usr/bin/python3), which only has an
#    X window class here, hence Xvfb and Mesa; VolPack (libvolpack1-dev, which also carries
#    brainsmall.den);
#  - gnuplot (the time-against-error plots), zlib (the NIfTI reader of tools/bench/volconv.c);
#  - the real volumes: the CT head of invesalius-examples and ch2bet.nii.gz of mricron-data
#    (data only; never committed).
set -euo pipefail
PACKAGES="build-essential zlib1g-dev python3-vtk9 xvfb xauth libgl1-mesa-dri libglx-mesa0 \
    libvolpack1-dev gnuplot-nox invesalius-examples mricron-data"
if [ "${1:-}" = --list ]; then echo $PACKAGES; exit 0; fi # for .ci/ensure-packages.sh
export DEBIAN_FRONTEND=noninteractive
apt-get install -y --no-install-recommends $PACKAGES
