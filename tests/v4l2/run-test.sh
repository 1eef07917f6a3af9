#!/bin/sh
# run-test.sh BUILDDIR PERIOD WRITER... - the end-to-end V4L2 loopback test (make test-v4l2).
#
#  1. builds the guest (build-guest.sh: Debian kernel, v4l2loopback, initramfs) in BUILDDIR/guest;
#  2. writes, on the host and without any device, the frames of one animation period in every
#     format: `WRITER --dump-dir DIR --pix FMT --size WxH --frames PERIOD`;
#  3. boots the guest (run-guest.sh), which runs guest-main.sh: for exclusive_caps=1 and 0 and each
#     format, `WRITER --device /dev/video0 ...` streams while ffmpeg (-f v4l2), GStreamer
#     (v4l2src) and v4l2-ctl (--stream-mmap) each capture NREAD frames; the same with
#     --io mmap for ERRFMT; plus the error paths (busy, rmmod mid-stream, --frames) and, on the
#     vivid test driver, not-an-output, EBUSY and a device unbound mid-stream;
#  4. checks, on the host, every captured frame byte for byte against the host's frames
#     (check-frames) and every status line against its expectation.
# WRITER is the writer command without device options, e.g. "build/qvr stream --demo ml41
# --animate orbit --period 24" (its frame k must be its dumped frame k mod PERIOD).
#
# Exit 0: passed. 1: failed. 77: cannot run here (the reason is printed); when CI=true a
# "cannot run" is a failure (exit 1), since CI must run this test.
set -u
[ $# -ge 3 ] || { echo "usage: run-test.sh BUILDDIR PERIOD WRITER..." >&2; exit 2; }
HERE=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$1"
BUILD=$(cd "$1" && pwd)
PERIOD=$2
shift 2
WRITER="$*"
FORMATS=${V4L2_FORMATS:-"yuyv rgb24 grey rgb565"}
MODES=${V4L2_MODES:-"1 0"}
SIZE=${V4L2_SIZE:-64x48}
FPS=${V4L2_FPS:-15}
NREAD=${V4L2_NREAD:-8}
ERRFMT=${V4L2_ERRFMT:-yuyv}
GUEST_TIMEOUT=${V4L2_GUEST_TIMEOUT:-600}
T0=$(date +%s)

cannot_run() {
    if [ "${CI:-}" = "true" ]; then
        echo "test-v4l2: FAIL: the test cannot run in CI: $*" >&2
        exit 1
    fi
    echo "test-v4l2: SKIPPED: cannot run here: $*" >&2
    exit 77
}

for tool in qemu-system-x86_64 ffmpeg gst-launch-1.0 gst-inspect-1.0 v4l2-ctl timeout md5sum; do
    command -v "$tool" >/dev/null 2>&1 || cannot_run "'$tool' not found (run .ci/install-v4l2.sh)"
done
gst-inspect-1.0 v4l2src >/dev/null 2>&1 || cannot_run "GStreamer has no v4l2src (gstreamer1.0-plugins-good)"

GUEST=${V4L2_GUEST_DIR:-$BUILD/guest}
CHECK=${V4L2_CHECK_FRAMES:-$BUILD/check-frames}
"$HERE/build-guest.sh" "$GUEST"
rc=$?
[ $rc -eq 77 ] && cannot_run "the guest could not be built (reason above)"
[ $rc -eq 0 ] || { echo "test-v4l2: FAIL: building the guest failed" >&2; exit 1; }

# GStreamer's plugin registry, built once on the host; the guest reads it (the shared root is read
# only and a rescan of all plugins at each start costs seconds under TCG).
GST_REGISTRY="$BUILD/gst-registry.bin"
GST_REGISTRY="$GST_REGISTRY" gst-inspect-1.0 v4l2src >/dev/null 2>&1

W=${SIZE%x*}
H=${SIZE#*x}
bpp() { case $1 in yuyv) echo 2;; rgb24) echo 3;; grey) echo 1;; rgb565) echo 2;; esac; }

echo "test-v4l2: host frames: $WRITER --dump-dir ... --size $SIZE --frames $PERIOD"
REF="$BUILD/ref"
rm -rf "$REF"
for fmt in $FORMATS; do
    mkdir -p "$REF/$fmt"
    $WRITER --dump-dir "$REF/$fmt" --pix "$fmt" --size "$SIZE" --frames "$PERIOD" || {
        echo "test-v4l2: FAIL: the writer could not dump the host frames for $fmt" >&2; exit 1; }
done

# The host frames are `qvr render`'s frames: for a few frame indices whose azimuth is a whole
# number of degrees, `V4L2_RENDER_CMD --azimuth A --format rgb888|gray8` must give, pixel for
# pixel, the dumped rgb24 and grey frames (the PNG decoded by ffmpeg). yuyv and rgb565 frames are
# made by the same code from the same core output (yuv.c, unit-tested).
if [ -n "${V4L2_RENDER_CMD:-}" ]; then
    for k in 0 $((PERIOD / 3)) $((PERIOD - 1)); do
        [ $((k * 360 % PERIOD)) -eq 0 ] || continue
        az=$((k * 360 / PERIOD))
        for pair in rgb888:rgb24:rgb24 gray8:grey:gray; do
            cfmt=${pair%%:*}; rest=${pair#*:}; sfmt=${rest%%:*}; ffmt=${rest#*:}
            case " $FORMATS " in *" $sfmt "*) ;; *) continue;; esac
            x="$BUILD/render-$k-$cfmt"
            $V4L2_RENDER_CMD --azimuth "$az" --size "$SIZE" --format "$cfmt" -o "$x.png" &&
                ffmpeg -nostdin -loglevel error -y -i "$x.png" -f rawvideo -pix_fmt "$ffmt" "$x.raw" || {
                echo "test-v4l2: FAIL: could not render frame $k with qvr render" >&2; exit 1; }
            f=$(printf '%s/%s/frame-%04d.%s' "$REF" "$sfmt" "$k" "$sfmt")
            if cmp -s "$x.raw" "$f"; then
                echo "  ok   qvr render --azimuth $az --format $cfmt equals streamed frame $k ($sfmt)"
            else
                echo "test-v4l2: FAIL: qvr render --azimuth $az --format $cfmt differs from frame $k of the stream ($f)" >&2
                exit 1
            fi
        done
    done
fi

RES="$BUILD/run"
rm -rf "$RES"
mkdir -p "$RES"
# Absolute path for the writer's program, so it resolves inside the chroot.
set -- $WRITER
prog=$1
shift
case $prog in /*) ;; *) prog=$(cd "$(dirname "$prog")" && pwd)/$(basename "$prog");; esac
cat >"$RES/guest.conf" <<EOF
RES='$RES'
WRITER='$prog $*'
FORMATS='$FORMATS'
MODES='$MODES'
SIZE='$SIZE'
FPS='$FPS'
NREAD='$NREAD'
ERRFMT='$ERRFMT'
GST_REGISTRY='$GST_REGISTRY'
FORCE_RMMOD='${V4L2_FORCE_RMMOD:-}'
EOF
echo "test-v4l2: booting the guest (TCG; formats: $FORMATS; exclusive_caps: $MODES; $NREAD frames per reader)"
TB=$(date +%s)
"$HERE/run-guest.sh" "$GUEST" "$RES" "$HERE/guest-main.sh" "$GUEST_TIMEOUT" >"$RES/console.txt" 2>&1
grc=$?
TG=$(( $(date +%s) - TB ))
grep -e '^guest' "$RES/console.txt" | sed 's/^/  /'
[ $grc -eq 77 ] && cannot_run "$(tail -n 1 "$RES/console.txt")"
if [ $grc -ne 0 ]; then
    echo "test-v4l2: FAIL: the guest run failed (status $grc); console: $RES/console.log" >&2
    tail -n 30 "$RES/console.txt" >&2
    exit 1
fi

fails=0
checked=0
frames=0
fail() { echo "test-v4l2: FAIL: $*"; fails=$((fails + 1)); }
# expect NAME RC: the status line NAME must exist and have exit status RC ("nz" = non-zero).
expect() {
    line=$(grep -e "^$1 " "$RES/status" | head -n 1)
    [ -n "$line" ] || { fail "$1: not run (no status line)"; return; }
    got=$(echo "$line" | cut -d' ' -f2)
    if [ "$2" = nz ]; then
        [ "$got" != 0 ] || fail "$1: succeeded but must fail"
    else
        [ "$got" = "$2" ] || fail "$1: exit status $got, expected $2 (see $RES/log)"
    fi
}

for mode in $MODES; do
    expect "modprobe-exclusive_caps=$mode" 0
    for fmt in $FORMATS; do
        tag=$mode-$fmt
        fb=$(( W * $(bpp $fmt) * H ))
        expect "format-$tag" 0
        for reader in ffmpeg gst v4l2ctl; do
            expect "read-$tag-$reader" 0
            out=$("$CHECK" "$REF/$fmt" "$fmt" "$PERIOD" "$fb" "$NREAD" "$RES/out/$tag-$reader.raw")
            echo "  $out"
            case $out in ok*) checked=$((checked + 1)); frames=$((frames + NREAD));; *) fails=$((fails + 1));; esac
        done
        expect "writer-$tag" 0
        if [ "$fmt" = "$ERRFMT" ]; then
            expect "busy-second-writer-$mode" nz
            echo "  busy device (exclusive_caps=$mode), second writer said: $(head -n 1 "$RES/log/busy-$mode.log")"
            expect "rmmod-while-streaming-$mode" nz
            expect "writer-alive-after-rmmod-$mode" 0
            expect "read-$tag-after-rmmod-v4l2ctl" 0
            out=$("$CHECK" "$REF/$fmt" "$fmt" "$PERIOD" "$fb" "$NREAD" "$RES/out/$tag-after-rmmod-v4l2ctl.raw")
            echo "  after a refused rmmod: $out"
            case $out in ok*) checked=$((checked + 1)); frames=$((frames + NREAD));; *) fails=$((fails + 1));; esac
            expect "writer-$tag-mmap" 0
            for reader in v4l2ctl ffmpeg; do
                expect "read-$tag-mmap-$reader" 0
                out=$("$CHECK" "$REF/$fmt" "$fmt" "$PERIOD" "$fb" "$NREAD" "$RES/out/$tag-mmap-$reader.raw")
                echo "  --io mmap: $out"
                case $out in ok*) checked=$((checked + 1)); frames=$((frames + NREAD));; *) fails=$((fails + 1));; esac
            done
        fi
    done
    case " $FORMATS " in *" $ERRFMT "*)
        expect "frames-limit-$mode" 0
        grep -q "^qvr stream: 5 frames written\|^test-writer: 5 frames written" "$RES/log/frames-limit-$mode.log" ||
            fail "frames-limit-$mode: the writer did not report 5 frames written (see $RES/log/frames-limit-$mode.log)"
        echo "  --frames 5 --fps 1000 --late stretch: $(grep 'frames written' "$RES/log/frames-limit-$mode.log")";;
    esac
    expect "rmmod-idle-exclusive_caps=$mode" 0
done
if [ -n "${V4L2_FORCE_RMMOD:-}" ]; then
    expect "rmmod-force" 0
    line=$(grep -e '^writer-after-force-rmmod ' "$RES/status" | tail -n 1)
    case $line in
        "writer-after-force-rmmod 0"|"writer-after-force-rmmod still-running"|"")
            fail "writer after rmmod -f: '$line' (it must stop with a non-zero status)";;
    esac
    grep -q "gone" "$RES/log/writer-force-rmmod.log" ||
        fail "writer after rmmod -f did not report the device as gone (see $RES/log/writer-force-rmmod.log)"
    echo "  device removed mid-stream (rmmod -f), the writer said: $(tail -n 2 "$RES/log/writer-force-rmmod.log" | tr '\n' ' ')"
fi

# expect_msg NAME TEXT: NAME must have failed (non-zero) and said TEXT.
expect_msg() {
    expect "$1" nz
    if grep -q "$2" "$RES/log/$1.log" 2>/dev/null; then
        echo "  $1: $(grep "$2" "$RES/log/$1.log" | head -n 1)"
    else
        fail "$1: expected a message containing '$2' (see $RES/log/$1.log)"
    fi
}
expect "modprobe-vivid" 0
expect_msg vivid-not-output "not a video output device"
expect_msg vivid-busy "busy"
expect "vivid-streaming-before-unbind" 0
expect "vivid-unbind" 0
expect_msg vivid-gone "gone"
echo "  vivid-gone summary: $(grep 'frames written' "$RES/log/vivid-gone.log" | head -n 1)"

T=$(( $(date +%s) - T0 ))
if [ $fails -ne 0 ]; then
    echo "test-v4l2: FAIL: $fails problem(s); logs in $RES"
    exit 1
fi
echo "test-v4l2: PASS: $checked captures ($frames frames) byte-identical to the host's frames;" \
     "formats: $FORMATS; exclusive_caps: $MODES; readers: ffmpeg, GStreamer v4l2src, v4l2-ctl;" \
     "guest ${TG} s, total ${T} s"
exit 0
