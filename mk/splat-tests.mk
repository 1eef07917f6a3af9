# mk/splat-tests.mk - accuracy tests of splatting (issue 11). Included by the top
# Makefile.
#
#   make test-splat   tests/test_splat.c: the core's QVR_METHOD_SPLAT / _HSPLAT against
#                     ref_splat (host-sim/ref/splat_ref.c, the same method in double: the
#                     fixed-point error) and against ref_render (the trilinear ray integral: the
#                     method's approximation); closed forms (one voxel, a constant block), the
#                     hierarchy at lod 0 = the flat splatter, banding and workers, popping.
#                     Prints the figures as lines starting "fig"; a core that refuses the
#                     splatting methods fails.
#                     Environment: QVR_BRAINSMALL=path (default build/data/brainsmall.den).
#   make SAN=1 test-splat  the same on the ASan+UBSan build
# The program links the host code it needs directly (the double references, the demo volumes,
# the TF presets) rather than $(HOST_LIB), so that it does not depend on the CLI.

SPLAT_TEST_DIR  := $(BUILD)/tests/splat
SPLAT_TEST_SRCS := host-sim/ref/splat_ref.c host-sim/ref/reference.c host-sim/io/demo_volumes.c \
                   host-sim/io/tf.c host-sim/tf/presets.c host-sim/common/err_line.c
SPLAT_TEST_HDRS := mk/splat-tests.mk tests/test_common.h tests/test_render_util.h tests/test_volumes.h \
                   host-sim/ref/splat_ref.h host-sim/ref/reference.h host-sim/io/demo_volumes.h \
                   host-sim/io/tf.h host-sim/io/volume_io.h $(wildcard src/*.h)

.PHONY: test-splat

$(SPLAT_TEST_DIR)/test_splat: tests/test_splat.c $(SPLAT_TEST_SRCS) $(SPLAT_TEST_HDRS) $(CORE_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) -Itests -pthread tests/test_splat.c $(SPLAT_TEST_SRCS) $(CORE_LIB) \
	  $(HOST_LDFLAGS) -pthread -lcmocka -lm -o $@

# brainsmall (real MRI data, cases c and d) comes from test-data (mk/tests.mk), as for test-render;
# $(BRAINSMALL) is defined there, after this fragment, and expanded when the recipe runs.
test-splat: $(SPLAT_TEST_DIR)/test_splat test-data
	@QVR_BRAINSMALL=$(BRAINSMALL) $(SPLAT_TEST_DIR)/test_splat
	@echo "test-splat: passed"

test-build: $(SPLAT_TEST_DIR)/test_splat

TEST_TARGETS += test-splat
