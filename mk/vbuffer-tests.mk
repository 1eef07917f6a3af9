# mk/vbuffer-tests.mk - tests of the V-buffer (issue 14). Included by the top Makefile.
#
#   make test-vbuffer   tests/test_vbuffer.c: QVR_METHOD_VBUFFER byte for byte against the
#                       cell-scheme ray caster (scenes, orders, ert, leaping, formats, 200 random
#                       cameras, bands, strips, workers), its statistics, its accuracy against
#                       the exact reference, its refusals. Prints the figures as lines "fig".
#                       Environment: QVR_BRAINSMALL=path (default build/data/brainsmall.den).
#   make SAN=1 test-vbuffer  the same on the ASan+UBSan build

VBUFFER_TEST_DIR  := $(BUILD)/tests/vbuffer
VBUFFER_TEST_SRCS := host-sim/ref/reference.c host-sim/io/demo_volumes.c host-sim/io/tf.c \
                     host-sim/tf/presets.c host-sim/common/err_line.c
VBUFFER_TEST_HDRS := mk/vbuffer-tests.mk tests/test_common.h tests/test_render_util.h tests/test_volumes.h \
                     host-sim/ref/reference.h host-sim/io/demo_volumes.h host-sim/io/tf.h \
                     host-sim/io/volume_io.h $(wildcard src/*.h)

.PHONY: test-vbuffer

$(VBUFFER_TEST_DIR)/test_vbuffer: tests/test_vbuffer.c $(VBUFFER_TEST_SRCS) $(VBUFFER_TEST_HDRS) $(CORE_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) -Itests -pthread tests/test_vbuffer.c $(VBUFFER_TEST_SRCS) $(CORE_LIB) \
	  $(HOST_LDFLAGS) -pthread -lcmocka -lm -o $@

test-vbuffer: $(VBUFFER_TEST_DIR)/test_vbuffer test-data
	@QVR_BRAINSMALL=$(BRAINSMALL) $(VBUFFER_TEST_DIR)/test_vbuffer
	@echo "test-vbuffer: passed"

test-build: $(VBUFFER_TEST_DIR)/test_vbuffer

TEST_TARGETS += test-vbuffer
