#!/bin/sh
# Packages the host program build/qvr needs: libpng for PNG output, Teem for NRRD input,
# nifticlib for NIfTI, GDCM for DICOM, libarchive + libplist for InVesalius .inv3 projects,
# zlib (gzip'd NIfTI through nifticlib's znzlib), json-c and expat for ParaView and 3D Slicer
# transfer-function presets (qvr tf import).
# .ci/run runs apt-get update before this.
# --list prints the package list (for .ci/ensure-packages.sh) and installs nothing.
set -eu
PACKAGES="build-essential pkg-config libpng-dev libteem-dev libnifti2-dev libgdcm-dev libarchive-dev libplist-dev zlib1g-dev libjson-c-dev libexpat1-dev"
if [ "${1:-}" = --list ]; then echo $PACKAGES; exit 0; fi
DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $PACKAGES
