# mk/io-readers-lib.mk - the library readers on real files (owner: H1). Included by the Makefile.
#
#   make test-readers-lib   tests/io/test-readers-lib.sh: NIfTI (nifticlib), DICOM (GDCM) and
#                           InVesalius .inv3 (libarchive + libplist) files from Debian packages
#                           (fetched into build/data by tests/data/fetch-deb.sh; QVR_DATA moves
#                           it) read with build/tests/io/read_source and compared with what
#                           nibabel, pydicom and tarfile+plistlib+numpy established
#                           (tests/io/expected-lib/, written by tools/io/expect_lib.py)
#   make SAN=1 test-readers-lib   the same on the ASan+UBSan build

.PHONY: test-readers-lib

test-readers-lib: $(BUILD)/tests/io/read_source
	@bash tests/io/test-readers-lib.sh $(BUILD)/tests/io/read_source $(BUILD)/tests/io/readers-lib

TEST_TARGETS += test-readers-lib
