#!/usr/bin/env bash
# Fetches the real MRI test volume brainsmall.den (VolPack's example head: a 62-byte header,
# then 128x128x84 u8 voxels) from the Debian package libvolpack1-dev, into DEST (default
# build/data/). Never committed. Idempotent: does nothing when the file is already there.
# Read it with: --volume build/data/brainsmall.den --dims 128,128,84 --type u8 --offset 62
set -euo pipefail
dest=${1:-build/data}
out="$dest/brainsmall.den"
want_size=$((62 + 128 * 128 * 84))
size_of() { stat -c %s "$1" 2>/dev/null || echo 0; }
if [ -f "$out" ] && [ "$(size_of "$out")" -eq "$want_size" ]; then
    exit 0
fi
mkdir -p "$dest"
work=$(mktemp -d "$dest/fetch.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"
if ! apt-get download libvolpack1-dev >apt.log 2>&1; then
    # The package lists may be missing on a fresh machine: refresh them once (needs root).
    if [ "$(id -u)" -eq 0 ] && apt-get update >>apt.log 2>&1 && apt-get download libvolpack1-dev >>apt.log 2>&1; then
        :
    else
        echo "fetch-brainsmall: cannot download the Debian package libvolpack1-dev (apt-get download failed; see below)" >&2
        tail -3 apt.log >&2
        exit 1
    fi
fi
deb=$(ls libvolpack1-dev_*.deb)
dpkg-deb -x "$deb" extracted
src=extracted/usr/share/doc/libvolpack1-dev/examples/brainsmall.den
if [ ! -f "$src" ]; then
    # Debian may compress large docs; accept brainsmall.den.gz too.
    if [ -f "$src.gz" ]; then gunzip "$src.gz"; else
        echo "fetch-brainsmall: $deb has no examples/brainsmall.den" >&2; exit 1
    fi
fi
if [ "$(size_of "$src")" -ne "$want_size" ]; then
    echo "fetch-brainsmall: brainsmall.den has $(size_of "$src") bytes, expected $want_size (62 + 128*128*84)" >&2
    exit 1
fi
cd - >/dev/null
cp "$work/$src" "$out.tmp" && mv "$out.tmp" "$out"
echo "fetch-brainsmall: wrote $out ($want_size bytes, from $deb)"
