#!/usr/bin/env bash
# Packages the V4L2 end-to-end test needs (owner: v4l2 helper). Run by .ci/run after
# apt-get update.
#   qemu-system-x86   boots Debian's kernel (TCG; /dev/kvm is not usable for this here)
#   busybox-static    the guest's init and tools (static: the guest has no libc before 9p)
#   linux-headers-amd64  the headers v4l2loopback is built against; the kernel image of the same
#                     ABI is fetched by tests/v4l2/build-guest.sh with apt-get download (not
#                     installed: that would pull udev and upgrade systemd)
#   kmod              modinfo, to collect module dependencies for the initramfs
#   cpio              packs the initramfs
#   ffmpeg, gstreamer1.0-tools + -plugins-base + -plugins-good (v4l2src), v4l-utils (v4l2-ctl):
#                     the three readers run inside the guest (from the host's / over 9p)
#   build-essential   make and cc for the kernel module (kbuild)
#   libcmocka-dev     the stream unit tests
# --list prints the package list (for .ci/ensure-packages.sh) and installs nothing.
set -euo pipefail
PACKAGES="qemu-system-x86 busybox-static linux-headers-amd64 kmod cpio \
    ffmpeg gstreamer1.0-tools gstreamer1.0-plugins-base gstreamer1.0-plugins-good v4l-utils \
    build-essential libcmocka-dev"
if [ "${1:-}" = --list ]; then echo $PACKAGES; exit 0; fi
export DEBIAN_FRONTEND=noninteractive
apt-get install -y --no-install-recommends $PACKAGES
