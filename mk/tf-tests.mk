# mk/tf-tests.mk - the transfer-function side of the host (owner: tf). Included by the top
# Makefile.
#
#   make test-tf         tests/host/test_tf.c: the preset database (the first six presets' points
#                        unchanged, every preset converts), the curve conversion, Levoy's
#                        iso-surface opacity (tf2d_from_iso), tf2d_volume_gmag_max, tf2d_load;
#                        tests/host/test-host-tf.sh: qvr tf list/show (show | parse = the preset,
#                        for every preset, u8 and u16), qvr tf import of the ParaView and Slicer
#                        samples in tests/data/tf/ (the expected points, the notes), broken files
#                        (exit 2, one line, no output), 2D TF files and their refusals
#   make SAN=1 test-tf   the same on the ASan+UBSan build

.PHONY: test-tf

$(BUILD)/tests/host/test_tf: tests/host/test_tf.c $(HOST_LIB) $(CORE_LIB) $(HOST_HDRS)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) -Wconversion -Wno-sign-conversion $< $(HOST_LIB) $(CORE_LIB) $(HOST_LDFLAGS) $(HOST_LIBS) -o $@

test-tf: $(BUILD)/qvr $(BUILD)/tests/host/test_tf
	@$(BUILD)/tests/host/test_tf tests/data/tf/iso-and-rect.tf2d
	@bash tests/host/test-host-tf.sh $(BUILD)/qvr $(BUILD)/tests/host/test_tf $(BUILD)/tests/host/tf

TEST_TARGETS += test-tf
