#!/bin/sh
# fetch_brainsmall.sh DEST - puts the VolPack MRI head brainsmall.den (62-byte header, then
# 128x128x84 u8) at DEST. It is never committed: taken from build/data/ if the test suite already
# fetched it, else from an installed libvolpack1-dev, else downloaded with apt-get download and
# unpacked with dpkg-deb -x into build/data/volpack/.
set -eu
dest=$1
doc=usr/share/doc/libvolpack1-dev/examples/brainsmall.den
mkdir -p "$(dirname "$dest")"
for src in build/data/brainsmall.den "/$doc" "build/data/volpack/$doc"; do
    if [ -s "$src" ]; then
        cp "$src" "$dest.tmp" && mv "$dest.tmp" "$dest"
        exit 0
    fi
done
mkdir -p build/data/volpack
(cd build/data/volpack && apt-get download libvolpack1-dev >/dev/null && dpkg-deb -x libvolpack1-dev_*.deb .) || {
    echo "fetch_brainsmall.sh: cannot fetch libvolpack1-dev (apt-get download failed)" >&2
    exit 1
}
cp "build/data/volpack/$doc" "$dest.tmp" && mv "$dest.tmp" "$dest"
