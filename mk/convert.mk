# mk/convert.mk - `qvr convert` and `qvr export-c` (owner: H3). Included by the top Makefile.
#
#   make test-convert        tests/io/test-convert.sh: round trips, box and tent resampling
#                            against exact rational computations, the removed tools/vol2c's
#                            --downsample on brainsmall.den, the port test volumes of
#                            mk/ports.mk against tools/vol2c's, crop auto, export-c compiled with
#                            -Wall -Wextra -pedantic and its min-max blocks against qvr_init,
#                            and the refusals (exit 2, one line, no output)
#   make SAN=1 test-convert  the same on the ASan+UBSan build (build-san/qvr; the C programs the
#                            test compiles get the sanitizer flags too)

.PHONY: test-convert

# The port volumes (mk/ports.mk: $(TGT_VOL)/VOL.c from qvr export-c) are compared with what the
# removed tools/vol2c made of the same inputs.
# mk/ports.mk's TGT_VOL (that fragment is read after this one, and prerequisites are expanded
# as the rule is read).
CONVERT_PORT_VOL := $(BUILD)/targets/vol
CONVERT_PORT_VOLS := $(foreach v,ml41 ml41u16 brain64,$(CONVERT_PORT_VOL)/$(v).c)
test-convert: $(BUILD)/qvr $(CORE_LIB) $(CONVERT_PORT_VOLS) $(CONVERT_PORT_VOL)/ml41.raw
	@bash tests/io/test-convert.sh $(BUILD)/qvr $(BUILD)/tests/convert "$(CC)" "$(SANFLAGS)" \
	  $(CORE_LIB) $(CONVERT_PORT_VOL)

TEST_TARGETS += test-convert
