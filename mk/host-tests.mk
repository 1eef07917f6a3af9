# mk/host-tests.mk - tests of the host program build/qvr (owner: host). Included by the top
# Makefile.
#
#   make test-host       tests/host/test-host-cli.sh: --threads 1/2/3 byte-identical (PNG, raw16,
#                        qvr stream frames; uniform, cell, preint, with and without --refine),
#                        the --repeat/--stats timing keys, and every refusal of the new options
#                        (exit 2, one line, no output file); splatting; shading, scattering,
#                        2D TFs (--shade ... --iso: refusals, help, renders, qvr reference and
#                        qvr stream with them) and Sabella's default exposure on the demos;
#                        tests/host/test-host-defects.sh: the option table's refusals (repeats,
#                        options the mode ignores, limits named in messages), per-command help,
#                        outputs named twice, devices/FIFOs/symlinks as outputs, qvr stream's
#                        exit statuses, TF messages, flat volumes;
#                        tests/host/test_options.c: cli_volume_usage is what the table generates;
#                        what cli_make_scene hands the core for the splatting, shading and
#                        Sabella mapping options, and the mapping animations' frames;
#                        tests/host/test-host-sabella.sh: Sabella's quantities and colour
#                        mapping (issue 13): qvr render --map equals --save-quantities + qvr
#                        remap byte for byte (MDI, MCI, ranges, curves, formats, threads 1/2),
#                        qvr reference --save-quantities, qvr remap --info/--time/help, every
#                        refusal of the new options, qvr stream --animate hue|sat|val;
#                        tests/host/test-host-vbuffer.sh: the V-buffer (issue 14): qvr render
#                        --method vbuffer writes the bytes of --method raycast --integrate cell
#                        (PNG and raw16; the demos and brainsmall, ortho and perspective, f2b
#                        and b2f, --ert, --no-leap, every format, u8 and u16, threads 1 and 2,
#                        --vbuffer-rows), its --stats/--stats-json counters, qvr stream and qvr
#                        reference of vbuffer scenes, every refusal of the method's options
#   make SAN=1 test-host the same on the ASan+UBSan build (build-san/qvr)

.PHONY: test-host

$(BUILD)/tests/host/test_options: tests/host/test_options.c $(HOST_LIB) $(CORE_LIB) $(HOST_HDRS)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $< $(HOST_LIB) $(CORE_LIB) $(HOST_LDFLAGS) $(HOST_LIBS) -o $@

# brainsmall (real MRI data, for the V-buffer's scenes) comes from test-data (mk/tests.mk), as for
# test-render; $(BRAINSMALL) is defined there, after this fragment, and expanded when the recipe runs.
test-host: $(BUILD)/qvr $(BUILD)/tests/host/test_options test-data
	@$(BUILD)/tests/host/test_options
	@bash tests/host/test-host-cli.sh $(BUILD)/qvr $(BUILD)/tests/host/cli
	@bash tests/host/test-host-defects.sh $(BUILD)/qvr $(BUILD)/tests/host/defects
	@bash tests/host/test-host-sabella.sh $(BUILD)/qvr $(BUILD)/tests/host/sabella
	@QVR_BRAINSMALL=$(BRAINSMALL) bash tests/host/test-host-vbuffer.sh $(BUILD)/qvr $(BUILD)/tests/host/vbuffer

TEST_TARGETS += test-host

# ---- the format readers' test driver (tests/io/read_source.c) -----------------------------
$(BUILD)/tests/io/read_source: tests/io/read_source.c $(HOST_LIB) $(CORE_LIB) $(HOST_HDRS)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $< $(HOST_LIB) $(CORE_LIB) $(HOST_LDFLAGS) $(HOST_LIBS) -o $@
