#!/usr/bin/env bash
# fetch-deb.sh PKG [DEST] - downloads the Debian package PKG (apt-get download: the package
# only, none of its dependencies, nothing installed) and unpacks it into DEST/debs/PKG (DEST
# default build/data), for the real-file tests; prints that folder on stdout. Never committed.
# Idempotent: a finished unpack (DEST/debs/PKG/.done, holding the .deb's name) is reused.
# A fresh machine without package lists: as root, apt-get update once, then retry.
set -euo pipefail
pkg=${1:?usage: fetch-deb.sh PKG [DEST]}
dest=${2:-build/data}
out="$dest/debs/$pkg"
if [ -f "$out/.done" ]; then
    echo "$out"
    exit 0
fi
mkdir -p "$dest/debs"
work=$(mktemp -d "$dest/debs/.fetch-$pkg.XXXXXX")
trap 'rm -rf "$work"' EXIT
if ! (cd "$work" && apt-get download "$pkg" >apt.log 2>&1); then
    if [ "$(id -u)" -eq 0 ] && apt-get update >>"$work/apt.log" 2>&1 &&
        (cd "$work" && apt-get download "$pkg" >>apt.log 2>&1); then
        :
    else
        echo "fetch-deb: cannot download the Debian package $pkg (apt-get download failed):" \
             "$(tail -1 "$work/apt.log")" >&2
        exit 1
    fi
fi
deb=$(cd "$work" && ls "${pkg}"_*.deb)
dpkg-deb -x "$work/$deb" "$work/root"
rm -rf "$out"
mv "$work/root" "$out"
echo "$deb" > "$out/.done"
echo "$out"
