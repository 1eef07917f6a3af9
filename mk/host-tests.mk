# mk/host-tests.mk - tests of the host program build/qvr (owner: host). Included by the top
# Makefile.
#
#   make test-host       tests/host/test-host-cli.sh: --threads 1/2/3 byte-identical (PNG, raw16,
#                        qvr stream frames; uniform, cell, preint, with and without --refine),
#                        the --repeat/--stats timing keys, and every refusal of the new options
#                        (exit 2, one line, no output file)
#   make SAN=1 test-host the same on the ASan+UBSan build (build-san/qvr)

.PHONY: test-host

test-host: $(BUILD)/qvr
	@bash tests/host/test-host-cli.sh $(BUILD)/qvr $(BUILD)/tests/host

TEST_TARGETS += test-host

# ---- the format readers' test driver (tests/io/read_source.c) -----------------------------
$(BUILD)/tests/io/read_source: tests/io/read_source.c $(HOST_LIB) $(CORE_LIB) $(HOST_HDRS)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $< $(HOST_LIB) $(CORE_LIB) $(HOST_LDFLAGS) $(HOST_LIBS) -o $@
