# mk/shade-tests.mk - accuracy tests of shading, scattering, 2D TFs and Sabella's exposure
# (issue 12). Included by the top Makefile.
#
#   make test-shade   tests/test_shade.c: the reference's lit path against closed forms; the
#                     core's gradient (qvr__gradient_at) against the operator in double and the
#                     analytic gradient of the blobs field; the core's Blinn-Phong colour
#                     (qvr__shade_color) against double; whole frames of ml41, blobs and
#                     brainsmall against ref_render (host-sim/ref/reference.c) with their max
#                     error and PSNR. Prints the figures as lines starting "fig".
#                     Environment: QVR_BRAINSMALL=path (default build/data/brainsmall.den).
#   make SAN=1 test-shade  the same on the ASan+UBSan build
# The program links the host code it needs directly (the double reference, the demo volumes)
# rather than $(HOST_LIB), so that it does not depend on the CLI; it includes src/qvr_internal.h
# for the two core internals it unit-tests.

SHADE_TEST_DIR  := $(BUILD)/tests/shade
SHADE_TEST_SRCS := host-sim/ref/reference.c host-sim/io/demo_volumes.c
SHADE_TEST_HDRS := mk/shade-tests.mk tests/test_common.h tests/test_render_util.h tests/test_volumes.h \
                   host-sim/ref/reference.h host-sim/io/demo_volumes.h host-sim/io/volume_io.h \
                   $(wildcard src/*.h)

.PHONY: test-shade

$(SHADE_TEST_DIR)/test_shade: tests/test_shade.c $(SHADE_TEST_SRCS) $(SHADE_TEST_HDRS) $(CORE_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) -Itests tests/test_shade.c $(SHADE_TEST_SRCS) $(CORE_LIB) \
	  $(HOST_LDFLAGS) -lcmocka -lm -o $@

# brainsmall comes from test-data (mk/tests.mk), as for test-render; $(BRAINSMALL) is defined
# there and expanded when the recipe runs.
test-shade: $(SHADE_TEST_DIR)/test_shade test-data
	@QVR_BRAINSMALL=$(BRAINSMALL) $(SHADE_TEST_DIR)/test_shade
	@echo "test-shade: passed"

test-build: $(SHADE_TEST_DIR)/test_shade

TEST_TARGETS += test-shade
