#!/bin/sh
# build-guest.sh OUT - builds what the QEMU guest of the V4L2 test boots, into directory OUT:
#   OUT/vmlinuz          Debian's stock kernel, the ABI that linux-headers-amd64 depends on
#   OUT/v4l2loopback.ko  built from Debian's v4l2loopback-dkms source against those headers
#   OUT/initramfs.cpio.gz  busybox-static + videodev, mc, v4l2loopback, vivid, virtio/9p modules and
#                        their modinfo dependencies, modules.dep made by busybox depmod, and init
#   OUT/kv               the kernel version string
# Nothing is installed: the packages are fetched with `apt-get download` and unpacked with
# `dpkg-deb -x` (installing linux-image pulls udev and upgrades systemd).
# Exit 0: built (or already up to date). Exit 77: a prerequisite is missing; the last line of
# stderr says exactly which. Other non-zero: a real failure.
set -eu
OUT=${1:?usage: build-guest.sh OUTDIR}
HERE=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)

skip() { echo "build-guest: cannot build the guest: $*" >&2; exit 77; }

for tool in apt-get dpkg-deb dpkg-query cpio gzip make cc modinfo; do
    command -v "$tool" >/dev/null 2>&1 || skip "'$tool' not found (run .ci/install-v4l2.sh)"
done
[ -x /bin/busybox ] || skip "/bin/busybox missing (package busybox-static)"
# Debian's busybox package is dynamic; the guest has no libc before the 9p mount.
if ldd /bin/busybox >/dev/null 2>&1; then
    skip "/bin/busybox is not statically linked (install busybox-static, not busybox)"
fi

# The kernel ABI comes from the installed linux-headers-amd64 metapackage, so the image we fetch
# matches the headers the module is built against.
HDRPKG=$(dpkg-query -W -f='${Depends}' linux-headers-amd64 2>/dev/null | \
         grep -o 'linux-headers-[0-9][^ ,]*-amd64' | head -n 1) || true
[ -n "$HDRPKG" ] || skip "linux-headers-amd64 is not installed (run .ci/install-v4l2.sh)"
KV=${HDRPKG#linux-headers-}
KDIR=/usr/src/linux-headers-$KV
[ -f "$KDIR/Makefile" ] || skip "$KDIR missing although linux-headers-amd64 is installed"

STAMP="$OUT/stamp"
if [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$KV $(cat "$HERE/init" "$HERE/build-guest.sh" | cksum)" ] && \
   [ -f "$OUT/initramfs.cpio.gz" ] && [ -f "$OUT/vmlinuz" ]; then
    echo "build-guest: up to date (kernel $KV)"
    exit 0
fi

DL="$OUT/dl"
mkdir -p "$DL"
cd "$DL"
fetch() { # fetch PACKAGE: the newest .deb of PACKAGE into $DL (kept between runs)
    if ! ls "$1"_*.deb >/dev/null 2>&1; then
        # apt warns that root downloads unsandboxed; harmless, so filtered.
        apt-get download "$1" 2>&1 | grep -v -e unsandboxed -e '^Get:' -e '^Fetched' >&2 || true
        ls "$1"_*.deb >/dev/null 2>&1 || skip "apt-get download $1 failed (no package source reachable?)"
    fi
}
fetch "linux-image-$KV"
fetch v4l2loopback-dkms

echo "build-guest: unpacking linux-image-$KV"
rm -rf "$OUT/kimg" "$OUT/lbsrc"
dpkg-deb -x linux-image-"$KV"_*.deb "$OUT/kimg"
cp "$OUT/kimg/boot/vmlinuz-$KV" "$OUT/vmlinuz"

echo "build-guest: building v4l2loopback against $KDIR"
mkdir -p "$OUT/lbsrc"
dpkg-deb -x v4l2loopback-dkms_*.deb "$OUT/lbsrc/pkg"
LBDIR=$(ls -d "$OUT"/lbsrc/pkg/usr/src/v4l2loopback-*)
make -s -C "$KDIR" M="$LBDIR" modules >"$OUT/lbsrc/build.log" 2>&1 || {
    cat "$OUT/lbsrc/build.log" >&2; echo "build-guest: v4l2loopback build failed" >&2; exit 1; }
cp "$LBDIR/v4l2loopback.ko" "$OUT/v4l2loopback.ko"
basename "$LBDIR" >"$OUT/v4l2loopback.version"

echo "build-guest: assembling the initramfs"
ROOT="$OUT/initramfs"
rm -rf "$ROOT"
mkdir -p "$ROOT/bin" "$ROOT/dev" "$ROOT/proc" "$ROOT/sys" "$ROOT/host" "$ROOT/results" \
         "$ROOT/tmp" "$ROOT/lib/modules/$KV/extra"
cp /bin/busybox "$ROOT/bin/busybox"
ln -s busybox "$ROOT/bin/sh"
cp "$HERE/init" "$ROOT/init"
chmod 755 "$ROOT/init"
MODSRC="$OUT/kimg/lib/modules/$KV"
cp "$MODSRC/modules.builtin" "$MODSRC/modules.order" "$ROOT/lib/modules/$KV/"
cp "$OUT/v4l2loopback.ko" "$ROOT/lib/modules/$KV/extra/"

# add_module NAME: copies NAME.ko and, recursively, what its modinfo says it depends on.
add_module() {
    name=$1
    f=$(find "$MODSRC/kernel" -name "$name.ko" -o -name "$name.ko.xz" -o -name "$name.ko.zst" | head -n 1)
    if [ -z "$f" ]; then
        # built into the kernel: nothing to copy
        grep -q "/$name.ko\$" "$MODSRC/modules.builtin" && return 0
        # module names use _ and - interchangeably
        alt=$(echo "$name" | tr '_-' '-_')
        f=$(find "$MODSRC/kernel" -name "$alt.ko*" | head -n 1)
        [ -n "$f" ] || { echo "build-guest: module $name not found" >&2; exit 1; }
    fi
    rel=${f#$MODSRC/}
    [ -f "$ROOT/lib/modules/$KV/$rel" ] && return 0
    mkdir -p "$ROOT/lib/modules/$KV/$(dirname "$rel")"
    cp "$f" "$ROOT/lib/modules/$KV/$rel"
    for dep in $(modinfo -F depends "$f" | tr ',' ' '); do add_module "$dep"; done
}
# vivid (the kernel's virtual video test driver) gives a second, independent V4L2 output for the
# error paths v4l2loopback cannot show: a device unbound mid-stream, a busy vb2 queue.
for m in virtio_pci 9pnet_virtio 9p videodev mc vivid; do add_module "$m"; done
for dep in $(modinfo -F depends "$OUT/v4l2loopback.ko" | tr ',' ' '); do add_module "$dep"; done
/bin/busybox depmod -b "$ROOT" "$KV"
[ -s "$ROOT/lib/modules/$KV/modules.dep" ] || { echo "build-guest: depmod wrote no modules.dep" >&2; exit 1; }
echo "$KV" >"$ROOT/kv"

(cd "$ROOT" && find . | LC_ALL=C sort | cpio -o -H newc --quiet) | gzip -1 >"$OUT/initramfs.cpio.gz.tmp"
mv "$OUT/initramfs.cpio.gz.tmp" "$OUT/initramfs.cpio.gz"
echo "$KV" >"$OUT/kv"
rm -rf "$OUT/kimg"   # 400 MB unpacked; vmlinuz and the modules we need are kept
echo "$KV $(cat "$HERE/init" "$HERE/build-guest.sh" | cksum)" >"$STAMP"
echo "build-guest: kernel $KV, $(basename "$LBDIR"), modules: $(cd "$ROOT/lib/modules/$KV" && find . -name '*.ko*' | wc -l)"
