# mk/io-readers.mk - tests of the hand-written volume readers (owner: H2). Included by the top
# Makefile.
#
#   make test-readers   tests/io/test-readers.sh: NRRD (Teem), MetaImage, VTK legacy and VolPack
#                       den files (real ones from Debian packages, fetched by
#                       tests/data/fetch-deb.sh, and synthetic ones from
#                       tools/io/make_reader_cases.py) read by build/tests/io/read_source and
#                       compared with tests/io/expected/ (established by
#                       tools/io/expect_readers.py with VTK and numpy); format detection,
#                       orientation and `qvr info` (text, --json, percentiles, refusals)

.PHONY: test-readers

test-readers: $(BUILD)/tests/io/read_source $(BUILD)/qvr
	@bash tests/io/test-readers.sh $(BUILD)/tests/io/read_source $(BUILD)/qvr $(BUILD)/tests/io/readers

TEST_TARGETS += test-readers
