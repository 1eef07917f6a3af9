#!/bin/sh
# run-guest.sh GUESTDIR RESULTSDIR SCRIPT [TIMEOUT_S] - boots the guest built by build-guest.sh in
# QEMU (TCG: /dev/kvm is not usable for this on these machines) with the host's / shared read only
# and RESULTSDIR shared writable, and runs SCRIPT (an absolute host path) in it with busybox sh.
# Extra variables for the script go in RESULTSDIR/guest.conf before the call (this script appends
# GUEST_SCRIPT). The console goes to RESULTSDIR/console.log and to stdout.
# Exit status: the script's exit status inside the guest; 124 if QEMU timed out; 3 if the guest
# ended without reporting one (it crashed or panicked: see console.log).
set -eu
GUEST=${1:?usage: run-guest.sh GUESTDIR RESULTSDIR SCRIPT [TIMEOUT_S]}
RES=${2:?}
SCRIPT=${3:?}
TMO=${4:-300}
command -v qemu-system-x86_64 >/dev/null 2>&1 || { echo "run-guest: qemu-system-x86_64 not found (package qemu-system-x86)" >&2; exit 77; }
RES=$(cd "$RES" && pwd)
echo "GUEST_SCRIPT='$SCRIPT'" >>"$RES/guest.conf"
rm -f "$RES/guest.rc"
# -smp 2 with multi-threaded TCG; -cpu max so the stock kernel finds the instructions it wants.
# panic=-1 and -no-reboot: a guest panic ends QEMU at once instead of hanging until the timeout.
set +e
timeout -k 5 "$TMO" qemu-system-x86_64 \
    -accel tcg,thread=multi -cpu max -smp 2 -m 1024 \
    -machine q35 -nodefaults -no-user-config -no-reboot \
    -display none -monitor none -serial stdio \
    -kernel "$GUEST/vmlinuz" -initrd "$GUEST/initramfs.cpio.gz" \
    -append "console=ttyS0 panic=-1 loglevel=4 quiet" \
    -virtfs local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap \
    -virtfs local,path="$RES",mount_tag=results,security_model=none,multidevs=remap \
    </dev/null 2>&1 | tee "$RES/console.log"
rc=$(cat "$RES/guest.rc" 2>/dev/null) || rc=
qrc=$?
set -e
if [ -z "$rc" ]; then
    if grep -q 'Terminated' "$RES/console.log" 2>/dev/null || [ ! -s "$RES/console.log" ]; then :; fi
    echo "run-guest: the guest reported no exit status (timeout after ${TMO}s, crash or panic; see $RES/console.log)" >&2
    exit 3
fi
exit "$rc"
