# mk/tests.mk - the test suite (owner: tests helper). Included by the top Makefile.
#
#   make test-unit      cmocka unit tests: fixed-point primitives, tables, DDA, compositing
#   make test-render    fixed-point core against the double-precision reference
#   make test-golden    small scene set rendered by $(BUILD)/qvr, byte-compared with tests/golden/
#   make update-golden  re-render tests/golden/ (then review and commit the diff)
#   make SAN=1 ...      the same under ASan+UBSan, built into build-san/
#

TEST_DIR    := $(BUILD)/tests
TEST_CFLAGS := $(HOST_CFLAGS) -Itests
TEST_LIBS   := -lcmocka -lm
TEST_HDRS   := mk/tests.mk tests/test_common.h $(wildcard src/*.h) $(HOST_HDRS)
# Real data (never committed): fetched by tests/data/fetch-brainsmall.sh, shared by build and
# build-san (it is data, not a build product).
TEST_DATA   := build/data
BRAINSMALL  := $(TEST_DATA)/brainsmall.den

.PHONY: test-build test-unit test-render test-golden update-golden test-tables test-data

$(TEST_DIR) $(TEST_DIR)/core-m0:
	mkdir -p $@

TEST_UNIT_BINS :=
TEST_UNIT_DEPS :=

# ---- test_fixed --------------------------------------------------------------------------
# The inline primitives are tested always; the out-of-line ones once the core's .c files exist.
# tests/test_fixed.c is compiled a second time with -DQVR_HAVE_MUL64=0 (the Cortex-M0 path) into
# m0_* wrappers, and the core is built a second time the same way with its qvr_* symbols renamed
# m0_qvr_* (and ASan's __odr_asan.qvr_* markers alike), so one program can require
# bit-identical results from both paths.
# Known core bugs: a -DQVR_TEST_KNOWN_BUG_* define here (see the test sources) reports that bug
# as SKIPPED / KNOWN CORE BUG instead of failing, so `make test` stays usable until the core is
# fixed; none is needed at present.
FIXED_CORE_DEFS :=
ifneq ($(strip $(CORE_SRCS)),)
FIXED_CORE_DEFS += -DQVR_TEST_HAVE_CORE -DQVR_TEST_HAVE_M0_CORE
FIXED_CORE_LIBS := $(CORE_LIB) $(TEST_DIR)/libqvr_m0.a
endif
CORE_M0_OBJS := $(patsubst src/%.c,$(TEST_DIR)/core-m0/%.o,$(CORE_SRCS))

$(TEST_DIR)/core-m0/%.o: src/%.c $(wildcard src/*.h) | $(TEST_DIR)/core-m0
	$(CC) $(CORE_CFLAGS) -DQVR_HAVE_MUL64=0 -c $< -o $@

$(TEST_DIR)/libqvr_m0.a: $(CORE_M0_OBJS) mk/tests.mk
	rm -f $@ $@.tmp && ar rcs $@.tmp $(CORE_M0_OBJS)
	nm -g --defined-only $@.tmp | awk 'NF == 3 && $$3 ~ /^qvr/ { print $$3, "m0_" $$3 } NF == 3 && $$3 ~ /^__odr_asan[.]qvr/ { n = $$3; sub(/[.]qvr/, ".m0_qvr", n); print $$3, n }' | sort -u > $@.syms
	objcopy --redefine-syms=$@.syms $@.tmp $@ && rm -f $@.tmp

$(TEST_DIR)/test_fixed_m0shim.o: tests/test_fixed.c $(TEST_HDRS) | $(TEST_DIR)
	$(CC) $(TEST_CFLAGS) -DQVR_HAVE_MUL64=0 -DQVR_TEST_M0_SHIM -c $< -o $@

$(TEST_DIR)/test_fixed: tests/test_fixed.c $(TEST_DIR)/test_fixed_m0shim.o $(FIXED_CORE_LIBS) $(TEST_HDRS) | $(TEST_DIR)
	$(CC) $(TEST_CFLAGS) $(FIXED_CORE_DEFS) $< $(TEST_DIR)/test_fixed_m0shim.o $(FIXED_CORE_LIBS) $(HOST_LDFLAGS) $(TEST_LIBS) -o $@

TEST_UNIT_BINS += $(TEST_DIR)/test_fixed

# ---- tests of core internals that link the core library ------------------------------------
$(TEST_DIR)/test_dda: tests/test_dda.c $(CORE_LIB) $(TEST_HDRS) | $(TEST_DIR)
	$(CC) $(TEST_CFLAGS) $< $(CORE_LIB) $(HOST_LDFLAGS) $(TEST_LIBS) -o $@
TEST_UNIT_BINS += $(TEST_DIR)/test_dda

# ---- tests through the public API -----------------------------------------------------------
# Known core bugs (as for test_fixed): -DQVR_TEST_KNOWN_BUG_SABELLA_RHO or _CELL_LOW_DENSITY
# would print "KNOWN CORE BUG" instead of failing; both bugs are fixed, so none is set.
COMPOSITE_KNOWN_BUGS :=
$(TEST_DIR)/test_composite: tests/test_composite.c tests/test_render_util.h $(CORE_LIB) $(TEST_HDRS) | $(TEST_DIR)
	$(CC) $(TEST_CFLAGS) $(COMPOSITE_KNOWN_BUGS) $< $(CORE_LIB) $(HOST_LDFLAGS) $(TEST_LIBS) -o $@
TEST_UNIT_BINS += $(TEST_DIR)/test_composite

# ---- fixed point against the double reference (host-sim/ref/reference.c) ------------------
$(TEST_DIR)/test_render: tests/test_render.c tests/test_render_util.h $(HOST_LIB) $(CORE_LIB) $(TEST_HDRS) | $(TEST_DIR)
	$(CC) $(TEST_CFLAGS) $< $(HOST_LIB) $(CORE_LIB) $(HOST_LDFLAGS) $(HOST_LIBS) $(TEST_LIBS) -o $@

test-data:
	@bash tests/data/fetch-brainsmall.sh $(TEST_DATA)

test-render: $(TEST_DIR)/test_render test-data
	QVR_BRAINSMALL=$(BRAINSMALL) $(TEST_DIR)/test_render
	@echo "test-render: passed"
TEST_TARGETS += test-render

# ---- golden images: tests/golden.sh renders a small scene set with $(BUILD)/qvr -------------
test-golden: $(BUILD)/qvr
	@bash tests/golden.sh check $(BUILD)/qvr $(TEST_DIR)/golden

# Re-renders tests/golden/ after an intended change of the core's output; review, then commit.
update-golden: $(BUILD)/qvr
	@bash tests/golden.sh update $(BUILD)/qvr $(TEST_DIR)/golden
TEST_TARGETS += test-golden

# ---- generated tables: tools/gen_tables must reproduce src/qvr_tables.c byte for byte ------
$(TEST_DIR)/gen_tables: tools/gen_tables.c | $(TEST_DIR)
	$(CC) $(HOST_CFLAGS) $< $(HOST_LDFLAGS) -lm -o $@

test-tables: $(TEST_DIR)/gen_tables
	@$(TEST_DIR)/gen_tables > $(TEST_DIR)/qvr_tables.c.gen
	@if cmp -s $(TEST_DIR)/qvr_tables.c.gen src/qvr_tables.c; then \
	  echo "test-tables: tools/gen_tables output equals src/qvr_tables.c"; \
	else \
	  echo "test-tables: FAIL: src/qvr_tables.c differs from tools/gen_tables output:"; \
	  diff -u src/qvr_tables.c $(TEST_DIR)/qvr_tables.c.gen | head -20; exit 1; \
	fi
TEST_UNIT_DEPS += test-tables

# ---- the double reference's own tests ---------------------------------------------------------
$(TEST_DIR)/test_reference: tests/test_reference.c host-sim/ref/reference.c $(TEST_HDRS) | $(TEST_DIR)
	$(CC) $(HOST_CFLAGS) tests/test_reference.c host-sim/ref/reference.c $(HOST_LDFLAGS) -lcmocka -lm -o $@
TEST_UNIT_BINS += $(TEST_DIR)/test_reference

# Builds every test program without running anything (CI runs it with -j2 first).
test-build: $(TEST_UNIT_BINS) $(TEST_DIR)/test_render $(TEST_DIR)/gen_tables

test-unit: $(TEST_UNIT_BINS) $(TEST_UNIT_DEPS)
	@set -e; for t in $(TEST_UNIT_BINS); do echo "== $$t"; $$t; done
	@echo "test-unit: passed ($(notdir $(TEST_UNIT_BINS)) $(TEST_UNIT_DEPS))"

TEST_TARGETS += test-unit

# The list of test targets (for .ci/run, which runs and times them one by one).
.PHONY: print-test-targets
print-test-targets:
	@echo $(TEST_TARGETS)
