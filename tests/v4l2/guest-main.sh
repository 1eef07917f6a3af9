#!/bin/sh
# guest-main.sh - runs INSIDE the QEMU guest, from the busybox init (outside the chroot: it loads
# and unloads v4l2loopback with the initramfs's modprobe). The consumers and the writer run
# chrooted into the host's / (shared read only over 9p), so they use the host's programs and
# libraries unchanged. Everything it produces goes to /results (the host's $RES):
#   $RES/out/<mode>-<fmt>-<reader>.raw   the bytes each reader captured
#   $RES/status                          one line per check: "<name> <rc> <detail>"
#   $RES/log/*.log                       stderr of every program
# After the v4l2loopback runs come the vivid error paths (see below).
# Pass/fail is decided on the host (check-frames), not here; this script only runs things, each
# under a timeout so that nothing can hang the guest.
# Variables from /results/guest.conf: RES (host path of /results), WRITER (writer command: a
# program path plus arguments, to which --device --pix --size --fps --frames are appended),
# FORMATS, MODES (exclusive_caps values), SIZE (WxH), FPS, NREAD (frames per reader).
. /results/guest.conf
H=/host
W=${SIZE%x*}
HH=${SIZE#*x}
DEV=/dev/video0

mount --bind /dev $H/dev || exit 10
mkdir -p /dev/shm && mount -t tmpfs shm /dev/shm
mount -t proc proc $H/proc || exit 10
mount -t sysfs sysfs $H/sys || exit 10
mkdir -p "$H$RES" 2>/dev/null
mount --bind /results "$H$RES" || exit 10
mkdir -p /results/out /results/log
: >/results/status

# in_root CMD...: runs CMD in the host's root with a neutral environment. HOME and TMPDIR point
# at a tmpfs (the shared root is read only); GST_REGISTRY at the registry the host built, so
# GStreamer does not rescan its plugins at every start.
in_root() {
    chroot $H /usr/bin/env -i PATH=/usr/local/bin:/usr/bin:/bin:/usr/sbin:/sbin HOME=/dev/shm \
        TMPDIR=/dev/shm GST_REGISTRY="$GST_REGISTRY" GST_REGISTRY_UPDATE=no "$@"
}
status() { echo "$*" >>/results/status; echo "guest: [$(cut -d" " -f1 /proc/uptime) s] $*"; }

# wait_format: until v4l2loopback reports a negotiated format (the writer's first frame is in).
wait_format() {
    i=0
    while ! grep -q : /sys/devices/virtual/video4linux/video0/format 2>/dev/null; do
        i=$((i + 1)); [ $i -gt 200 ] && return 1
        sleep 0.1
    done
    return 0
}

start_writer() { # start_writer FMT LOGNAME [EXTRA_ARGS [DEVICE]]: starts the writer in the
                 # background, sets WPID
    # Not through in_root: a backgrounded function is a subshell, and $! would be its pid
    # rather than the writer's. chroot and env exec, so $! is the writer itself.
    chroot $H /usr/bin/env -i PATH=/usr/local/bin:/usr/bin:/bin:/usr/sbin:/sbin HOME=/dev/shm \
        TMPDIR=/dev/shm $WRITER --device "${4:-$DEV}" --pix "$1" --size "$SIZE" --fps "$FPS" \
        --frames 0 ${3:-} >/results/log/"$2".log 2>&1 &
    WPID=$!
}
stop_writer() { # stop_writer NAME: SIGTERM, then records the writer's exit status
    kill -TERM $WPID 2>/dev/null
    i=0
    while kill -0 $WPID 2>/dev/null; do
        i=$((i + 1))
        if [ $i -gt 100 ]; then kill -KILL $WPID; status "$1 hung-after-SIGTERM"; break; fi
        sleep 0.1
    done
    wait $WPID
    status "$1 $?"
}

ffname() { case $1 in yuyv) echo yuyv422;; rgb24) echo rgb24;; grey) echo gray;; rgb565) echo rgb565le;; esac; }
gstname() { case $1 in yuyv) echo YUY2;; rgb24) echo RGB;; grey) echo GRAY8;; rgb565) echo RGB16;; esac; }

for mode in $MODES; do
    # max_buffers stays at its default of 2: with 8, GStreamer's v4l2src fails after 4 frames
    # ("Failed to allocate a buffer", v4l2loopback 0.12.7).
    modprobe v4l2loopback devices=1 video_nr=0 exclusive_caps=$mode card_label=qvr \
        >/results/log/modprobe-$mode.log 2>&1
    status "modprobe-exclusive_caps=$mode $?"
    [ -c $DEV ] || { status "no-device-node-exclusive_caps=$mode 1"; continue; }
    for fmt in $FORMATS; do
        tag=$mode-$fmt
        start_writer "$fmt" "writer-$tag"
        if ! wait_format; then
            status "writer-start-$tag 1 no format negotiated after 20 s"
            stop_writer "writer-$tag"
            continue
        fi
        status "format-$tag 0 $(cat /sys/devices/virtual/video4linux/video0/format)"
        in_root timeout 60 ffmpeg -nostdin -hide_banner -loglevel error -f v4l2 \
            -input_format "$(ffname $fmt)" -video_size "$SIZE" -i $DEV -frames:v "$NREAD" \
            -fps_mode passthrough -c:v rawvideo -f rawvideo -y "$RES/out/$tag-ffmpeg.raw" >/results/log/$tag-ffmpeg.log 2>&1
        status "read-$tag-ffmpeg $?"
        in_root timeout 60 gst-launch-1.0 -q v4l2src device=$DEV num-buffers="$NREAD" ! \
            "video/x-raw,format=$(gstname $fmt),width=$W,height=$HH" ! \
            filesink location="$RES/out/$tag-gst.raw" >/results/log/$tag-gst.log 2>&1
        status "read-$tag-gst $?"
        in_root timeout 60 v4l2-ctl -d $DEV --stream-mmap --stream-count="$NREAD" \
            --stream-to="$RES/out/$tag-v4l2ctl.raw" >/results/log/$tag-v4l2ctl.log 2>&1
        status "read-$tag-v4l2ctl $?"

        if [ "$fmt" = "$ERRFMT" ]; then
            # Busy device: a second writer while the first is streaming must be refused with a
            # message, not mix its frames into the stream (expected: non-zero exit).
            # exclusive_caps=1: the device is capture-only while written, so it is refused
            # whatever the format. exclusive_caps=0: v4l2loopback 0.12.7 offers no way to see
            # that a writer is attached, so the check is with another format: the driver hands
            # back the first writer's format, which must be refused, not written into.
            bfmt=$fmt
            [ "$mode" = 0 ] && { bfmt=grey; [ "$fmt" = grey ] && bfmt=yuyv; }
            in_root timeout 30 $WRITER --device $DEV --pix "$bfmt" --size "$SIZE" --fps "$FPS" \
                --frames 3 >/results/log/busy-$mode.log 2>&1
            status "busy-second-writer-$mode $?"
            # rmmod mid-stream: the open device holds the module, so the kernel must refuse
            # (expected: non-zero), and the stream must go on unharmed (read again after it).
            rmmod v4l2loopback >/results/log/rmmod-busy-$mode.log 2>&1
            status "rmmod-while-streaming-$mode $?"
            kill -0 $WPID 2>/dev/null
            status "writer-alive-after-rmmod-$mode $?"
            in_root timeout 60 v4l2-ctl -d $DEV --stream-mmap --stream-count="$NREAD" \
                --stream-to="$RES/out/$tag-after-rmmod-v4l2ctl.raw" \
                >/results/log/$tag-after-rmmod.log 2>&1
            status "read-$tag-after-rmmod-v4l2ctl $?"
        fi
        stop_writer "writer-$tag"
        if [ "$fmt" = "$ERRFMT" ]; then
            # --frames N ends the stream by itself, with N frames written, whatever the pacing:
            # --fps 1000 is faster than any frame is rendered here, so the frames are late, and
            # --late stretch must still write every one of them.
            in_root timeout 60 $WRITER --device $DEV --pix "$fmt" --size "$SIZE" --fps 1000 \
                --late stretch --frames 5 >/results/log/frames-limit-$mode.log 2>&1
            status "frames-limit-$mode $?"
            # The mmap streaming path (--io mmap) through the same device and readers.
            start_writer "$fmt" "writer-$tag-mmap" "--io mmap"
            if wait_format; then
                in_root timeout 60 v4l2-ctl -d $DEV --stream-mmap --stream-count="$NREAD" \
                    --stream-to="$RES/out/$tag-mmap-v4l2ctl.raw" >/results/log/$tag-mmap-v4l2ctl.log 2>&1
                status "read-$tag-mmap-v4l2ctl $?"
                in_root timeout 60 ffmpeg -nostdin -hide_banner -loglevel error -f v4l2 \
                    -input_format "$(ffname $fmt)" -video_size "$SIZE" -i $DEV -frames:v "$NREAD" \
                    -fps_mode passthrough -c:v rawvideo -f rawvideo -y "$RES/out/$tag-mmap-ffmpeg.raw" \
                    >/results/log/$tag-mmap-ffmpeg.log 2>&1
                status "read-$tag-mmap-ffmpeg $?"
            else
                status "writer-start-$tag-mmap 1 no format negotiated after 20 s"
            fi
            stop_writer "writer-$tag-mmap"
        fi
    done
    rmmod v4l2loopback >/results/log/rmmod-$mode.log 2>&1
    status "rmmod-idle-exclusive_caps=$mode $?"
done

# Error paths on a second driver, vivid (the kernel's virtual video test driver), whose output
# devices are real vb2 drivers: instance 0 has a capture node and an S-Video output (whose size
# the driver forces to the TV standard's), instance 1 an HDMI output. Nodes are found by name.
modprobe vivid n_devs=2 node_types=0x101,0x100 num_inputs=1,1 num_outputs=1,1 \
    input_types=0,0 output_types=0,1 >/results/log/modprobe-vivid.log 2>&1
status "modprobe-vivid $?"
node() { for n in /sys/class/video4linux/video*; do [ "$(cat $n/name)" = "$1" ] && echo /dev/${n##*/}; done; }
VCAP=$(node vivid-000-vid-cap)
VSVID=$(node vivid-000-vid-out)
VHDMI=$(node vivid-001-vid-out)
echo "guest: vivid nodes: capture $VCAP, S-Video out $VSVID, HDMI out $VHDMI"
# A capture device is not an output (expected: refused).
in_root timeout 30 $WRITER --device "${VCAP:-/dev/missing}" --pix "$ERRFMT" --size "$SIZE" \
    --frames 1 >/results/log/vivid-not-output.log 2>&1
status "vivid-not-output $?"
# Busy: v4l2-ctl streams to the HDMI output (mmap), so the vb2 queue belongs to it and VIDIOC_S_FMT
# returns EBUSY for anyone else (expected: refused).
chroot $H /usr/bin/env -i PATH=/usr/bin:/bin HOME=/dev/shm timeout 60 v4l2-ctl \
    -d "${VHDMI:-/dev/missing}" --stream-out-mmap --stream-count=100000 \
    >/results/log/vivid-holder.log 2>&1 &
HPID=$!
sleep 2
in_root timeout 30 $WRITER --device "${VHDMI:-/dev/missing}" --pix "$ERRFMT" --size "$SIZE" \
    --frames 1 >/results/log/vivid-busy.log 2>&1
status "vivid-busy $?"
kill $HPID 2>/dev/null
wait $HPID 2>/dev/null
i=0  # the holder's exit releases the queue
while kill -0 $HPID 2>/dev/null && [ $i -lt 50 ]; do i=$((i + 1)); sleep 0.1; done
# Device gone mid-stream: qvr streams to the HDMI output with mmap buffers (vivid's write() is
# broken on Linux 6.1), then vivid's platform device (vivid.0, which holds both instances) is
# unbound under it; the writer must stop
# with "the device is gone" (expected: exit 1), not hang.
start_writer "$ERRFMT" vivid-gone "--io mmap" "${VHDMI:-/dev/missing}"
sleep 3
kill -0 $WPID 2>/dev/null
status "vivid-streaming-before-unbind $?"
echo vivid.0 >/sys/bus/platform/drivers/vivid/unbind
status "vivid-unbind $?"
i=0
while kill -0 $WPID 2>/dev/null && [ $i -lt 100 ]; do i=$((i + 1)); sleep 0.1; done
if kill -0 $WPID 2>/dev/null; then
    status "vivid-gone still-running-10s-after-unbind"
    kill -KILL $WPID
fi
wait $WPID
status "vivid-gone $?"

# Optional (V4L2_FORCE_RMMOD=1): `rmmod -f` of v4l2loopback under a running writer (Debian's
# kernel has CONFIG_MODULE_FORCE_UNLOAD). Not run by default: the kernel oopses in videodev's
# v4l2_write or v4l2_release on the freed module (use after free), so the writer either reports
# ENODEV and is then killed at close, or dies inside write(): no outcome qvr can control.
if [ -n "${FORCE_RMMOD:-}" ]; then
    modprobe v4l2loopback devices=1 video_nr=0 exclusive_caps=1 card_label=qvr
    start_writer "$ERRFMT" writer-force-rmmod
    if wait_format; then
        rmmod -f v4l2loopback >/results/log/rmmod-force.log 2>&1
        status "rmmod-force $?"
        i=0
        while kill -0 $WPID 2>/dev/null && [ $i -lt 100 ]; do i=$((i + 1)); sleep 0.1; done
        if kill -0 $WPID 2>/dev/null; then
            status "writer-after-force-rmmod still-running"
            kill -KILL $WPID
        fi
        wait $WPID
        status "writer-after-force-rmmod $?"
    fi
fi
sync
exit 0
