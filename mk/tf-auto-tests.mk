# mk/tf-auto-tests.mk - tests of `qvr tf auto` (Kindlmann-Durkin semi-automatic TFs,
# host-sim/tf/tf_auto.c), `--window auto` and the data range of `qvr info`. Included by the top
# Makefile.
#
#   make test-tf-auto        tests/host/test-tf-auto.sh: boundaries found on the blobs demo and
#                            on a synthetic two-material CT phantom (tests/host/tf_auto_phantom.c)
#                            against their closed forms, the TF file, refusals (exit 2, one line,
#                            nothing written), --window auto on a u8 volume of values 10..202,
#                            qvr info's data-range lines
#   make SAN=1 test-tf-auto  the same on the ASan+UBSan build
#
# tests/host/tf_auto_driver.c runs tf_auto_main as `qvr tf auto` does (argv "tf" "auto" ...);
# the script also runs `qvr tf auto` itself once `qvr tf` dispatches to it.

.PHONY: test-tf-auto

$(BUILD)/tests/host/tf_auto_driver: tests/host/tf_auto_driver.c $(HOST_LIB) $(CORE_LIB) $(HOST_HDRS)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $< $(HOST_LIB) $(CORE_LIB) $(HOST_LDFLAGS) $(HOST_LIBS) -o $@

$(BUILD)/tests/host/tf_auto_phantom: tests/host/tf_auto_phantom.c
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $< $(HOST_LDFLAGS) -lm -o $@

test-tf-auto: $(BUILD)/qvr $(BUILD)/tests/host/tf_auto_driver $(BUILD)/tests/host/tf_auto_phantom
	@bash tests/host/test-tf-auto.sh $(BUILD)/qvr $(BUILD)/tests/host/tf_auto_driver \
	  $(BUILD)/tests/host/tf_auto_phantom $(BUILD)/tests/host/tf-auto

TEST_TARGETS += test-tf-auto
