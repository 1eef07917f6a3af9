# mk/sabella-tests.mk - accuracy and consistency tests of Sabella's per-ray quantities and the
# HSV colour mapping (issue 13). Included by the top Makefile.
#
#   make test-sabella  tests/test_sabella.c: the core's quantity records (QVR_PIXEL_SABELLA_Q) of
#                      blobs, blobs16, ml41 and brainsmall against the double yardstick
#                      (host-sim/ref/sabella_ref.c, ref_sabella_quantities) within per-ray
#                      bounds, front to back against back to front, a Gaussian blob's closed
#                      forms, HSV -> RGB against double, re-map equals render byte for byte,
#                      early termination, argument checks. Prints the figures as lines starting
#                      "fig". Environment: QVR_BRAINSMALL=path (default build/data/brainsmall.den).
#   make SAN=1 test-sabella  the same on the ASan+UBSan build
# The program links the host code it needs directly (the two references, the demo volumes)
# rather than $(HOST_LIB), so that it does not depend on the CLI.

SABELLA_TEST_DIR  := $(BUILD)/tests/sabella
SABELLA_TEST_SRCS := host-sim/ref/sabella_ref.c host-sim/ref/reference.c host-sim/io/demo_volumes.c
SABELLA_TEST_HDRS := mk/sabella-tests.mk tests/test_common.h tests/test_render_util.h tests/test_volumes.h \
                     host-sim/ref/sabella_ref.h host-sim/ref/reference.h host-sim/io/demo_volumes.h \
                     host-sim/io/volume_io.h $(wildcard src/*.h)

.PHONY: test-sabella

$(SABELLA_TEST_DIR)/test_sabella: tests/test_sabella.c $(SABELLA_TEST_SRCS) $(SABELLA_TEST_HDRS) $(CORE_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) -Itests tests/test_sabella.c $(SABELLA_TEST_SRCS) $(CORE_LIB) \
	  $(HOST_LDFLAGS) -lcmocka -lm -o $@

# brainsmall comes from test-data (mk/tests.mk), as for test-shade.
test-sabella: $(SABELLA_TEST_DIR)/test_sabella test-data
	@QVR_BRAINSMALL=$(BRAINSMALL) $(SABELLA_TEST_DIR)/test_sabella
	@echo "test-sabella: passed"

test-build: $(SABELLA_TEST_DIR)/test_sabella

TEST_TARGETS += test-sabella
