# mk/v4l2.mk - `qvr stream` tests (owner: v4l2 helper). Included by the top Makefile.
#
#   make test-v4l2        host unit tests of the stream code (YUYV matrix, animations, device
#                         refusals), then the end-to-end test: Debian's kernel booted in QEMU (TCG)
#                         with v4l2loopback; `qvr stream` writes, ffmpeg, GStreamer and v4l2-ctl
#                         read, every frame compared byte for byte with the host's frames.
#   make test-v4l2-infra  the same guest run with tests/v4l2/test-writer.c instead of qvr (checks
#                         the kernel, module, initramfs, 9p chroot and the readers alone).
# The guest (kernel, module, initramfs: tests/v4l2/build-guest.sh) is built once into
# build/v4l2-guest, shared by build/ and build-san/ (it does not depend on SAN). Outside CI, a
# machine that cannot run the guest test prints why and skips it; with CI=true that is a failure.
# Variables: V4L2_FORMATS, V4L2_MODES, V4L2_SIZE, V4L2_FPS, V4L2_NREAD (see run-test.sh).

V4L2_DIR    := $(BUILD)/v4l2
V4L2_GUEST  := build/v4l2-guest
# The animation streamed in the guest: the blobs demo (no symmetry, so every frame of the orbit
# differs), 24 frames per turn (15 degrees per frame, exact in Q16.16, so `qvr render --azimuth`
# can reproduce any frame for the cross-check in run-test.sh).
V4L2_PERIOD := 24
V4L2_WRITER  = $(BUILD)/qvr stream --demo blobs --elevation 20 --animate orbit --period $(V4L2_PERIOD)

.PHONY: test-v4l2 test-v4l2-units test-v4l2-infra

$(V4L2_DIR):
	mkdir -p $@

$(V4L2_DIR)/check-frames: tests/v4l2/check-frames.c | $(V4L2_DIR)
	$(CC) $(HOST_CFLAGS) $< $(HOST_LDFLAGS) -o $@

$(V4L2_DIR)/test-writer: tests/v4l2/test-writer.c host-sim/video/v4l2_out.c host-sim/video/yuv.c \
		host-sim/video/v4l2_out.h host-sim/video/yuv.h | $(V4L2_DIR)
	$(CC) $(HOST_CFLAGS) tests/v4l2/test-writer.c host-sim/video/v4l2_out.c host-sim/video/yuv.c $(HOST_LDFLAGS) -o $@

$(V4L2_DIR)/test_stream_units: tests/v4l2/test_stream_units.c $(HOST_LIB) $(CORE_LIB) \
		$(HOST_HDRS) | $(V4L2_DIR)
	$(CC) $(HOST_CFLAGS) $< $(HOST_LIB) $(CORE_LIB) $(HOST_LDFLAGS) $(HOST_LIBS) -lcmocka -lm -o $@

test-v4l2-units: $(V4L2_DIR)/test_stream_units
	$(V4L2_DIR)/test_stream_units

test-v4l2: test-v4l2-units $(BUILD)/qvr $(V4L2_DIR)/check-frames
	V4L2_GUEST_DIR=$(V4L2_GUEST) V4L2_CHECK_FRAMES=$(V4L2_DIR)/check-frames \
	  V4L2_RENDER_CMD="$(BUILD)/qvr render --demo blobs --elevation 20" tests/v4l2/run-test.sh $(V4L2_DIR) $(V4L2_PERIOD) $(V4L2_WRITER); \
	  rc=$$?; [ $$rc -eq 77 ] && exit 0; exit $$rc

test-v4l2-infra: $(V4L2_DIR)/test-writer $(V4L2_DIR)/check-frames
	V4L2_GUEST_DIR=$(V4L2_GUEST) V4L2_CHECK_FRAMES=$(V4L2_DIR)/check-frames \
	  tests/v4l2/run-test.sh $(V4L2_DIR)/infra $(V4L2_PERIOD) \
	  $(V4L2_DIR)/test-writer --period $(V4L2_PERIOD); rc=$$?; [ $$rc -eq 77 ] && exit 0; exit $$rc

test-build: $(V4L2_DIR)/test_stream_units $(V4L2_DIR)/check-frames

TEST_TARGETS += test-v4l2
