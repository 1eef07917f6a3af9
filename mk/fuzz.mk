# mk/fuzz.mk - libFuzzer harnesses of the file parsers and option parsers (owner: fuzzing).
# Included by the top Makefile.
#
#   make fuzz            builds every harness tests/fuzz/fuzz_<name>.c and fuzzes each for
#                        FUZZ_SECONDS (default 60) on a copy of its corpus; prints per harness
#                        the executions, exec/s, coverage (cov/ft), new corpus items and crashes
#                        (saved in $(BUILD)/fuzz/crashes/<name>/). FUZZ=name1,name2 picks
#                        harnesses; FUZZ_JOBS=2 fuzzes each with two processes (-fork=2).
#   make test-fuzz       (in make test; FUZZ=name1,name2 picks harnesses as for make fuzz)
#                        replays every corpus and every saved crash
#                        (tests/fuzz/regress/<name>/), then fuzzes each harness for
#                        FUZZ_TEST_RUNS inputs (default 2000) from a fixed seed (-seed=1), so the
#                        same tree gives the same result, capped at FUZZ_TEST_SECONDS (default 5)
#                        for the slow harnesses; fails on any crash, leak, timeout or OOM. Under SAN=1 it
#                        only replays (the fuzz build is sanitized already).
#   make fuzz-build      builds the harnesses only ($(BUILD)/fuzz/fuzz_<name>)
#
# The harnesses are built with clang (Debian's clang 14 and its libclang-rt-14-dev: libFuzzer,
# ASan, UBSan) from their own objects in $(BUILD)/fuzz/obj/, never the gcc objects: every
# host-sim/<room>/*.c and *.cc but cli/main.c, and the core src/*.c, instrumented for coverage
# (-fsanitize=fuzzer-no-link), linked with clang++ (libFuzzer and GDCM are C++) and HOST_LIBS.
# The harness list is every tests/fuzz/fuzz_<name>.c: the file readers (nrrd ... inv3, raw, open),
# the TF parsers (tf: io/tf.c; tf_paraview and tf_slicer: the preset importers tf/import_*.c,
# which need json-c and expat; tf2d: tf/tf2d.c) and the option parsers (cli, cli_volume).
# HOST_LIBS carries every library of HOST_PKGS (mk/host.mk: json-c, expat, ...), so a reader
# with a new library needs nothing here once mk/host.mk names it.

FUZZ_CC      ?= clang
FUZZ_CXX     ?= clang++
FUZZ_DIR     := $(BUILD)/fuzz
FUZZ_OBJDIR  := $(FUZZ_DIR)/obj
FUZZ_SECONDS ?= 60
FUZZ_TEST_SECONDS ?= 5
FUZZ_JOBS    ?= 1
FUZZ         ?=
# -fno-sanitize-recover: UB aborts, so libFuzzer keeps the input like a crash.
FUZZ_SAN     := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
FUZZ_OPT     := -O1 -g
# The host's own flags (HOST_CFLAGS / HOST_CXXFLAGS / HOST_PKG_CFLAGS, which the readers'
# owners extend) without the gcc build's optimisation and sanitizer flags.
FUZZ_HOST_CFLAGS   := $(filter-out $(OPT) $(SANFLAGS) -g,$(HOST_CFLAGS)) $(HOST_PKG_CFLAGS) -pthread \
                      $(FUZZ_OPT) $(FUZZ_SAN) -fsanitize=fuzzer-no-link
# System libraries' headers (-I/usr/include/...: GDCM, nifti) as -isystem: clang's -Wextra
# warns about GDCM's own headers.
FUZZ_SYSTEM_INCLUDES = $(patsubst -I/usr/include/%,-isystem /usr/include/%,$(1))
FUZZ_HOST_CXXFLAGS := $(call FUZZ_SYSTEM_INCLUDES,$(filter-out $(OPT) $(SANFLAGS) -g,$(HOST_CXXFLAGS)) $(HOST_PKG_CFLAGS)) \
                      $(FUZZ_OPT) $(FUZZ_SAN) -fsanitize=fuzzer-no-link
FUZZ_CORE_CFLAGS   := -std=c99 $(FUZZ_OPT) -Wall -ffreestanding -fno-builtin -Isrc $(FUZZ_SAN) \
                      -fsanitize=fuzzer-no-link
FUZZ_HARNESS_CFLAGS := -std=c11 $(FUZZ_OPT) -Wall -Wextra -D_GNU_SOURCE -Isrc -Ihost-sim -Itests/fuzz \
                      $(FUZZ_SAN)

FUZZ_HOST_SRCS := $(filter-out host-sim/cli/main.c,$(HOST_SRCS))
FUZZ_HOST_OBJS := $(patsubst host-sim/%.c,$(FUZZ_OBJDIR)/host/%.o,$(FUZZ_HOST_SRCS)) \
                  $(patsubst host-sim/%.cc,$(FUZZ_OBJDIR)/host/%.o,$(HOST_CXX_SRCS))
FUZZ_CORE_OBJS := $(patsubst src/%.c,$(FUZZ_OBJDIR)/core/%.o,$(CORE_SRCS))
FUZZ_LIB       := $(FUZZ_DIR)/libqvrfuzz.a
FUZZ_NAMES     := $(patsubst tests/fuzz/fuzz_%.c,%,$(filter-out tests/fuzz/fuzz_common.c,$(wildcard tests/fuzz/fuzz_*.c)))
FUZZ_BINS      := $(addprefix $(FUZZ_DIR)/fuzz_,$(FUZZ_NAMES))
FUZZ_HDRS      := $(wildcard tests/fuzz/*.h) $(HOST_HDRS) $(wildcard src/*.h)

$(FUZZ_OBJDIR)/host/%.o: host-sim/%.c $(HOST_HDRS) $(wildcard src/*.h)
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_HOST_CFLAGS) -c $< -o $@

$(FUZZ_OBJDIR)/host/%.o: host-sim/%.cc $(HOST_HDRS)
	@mkdir -p $(dir $@)
	$(FUZZ_CXX) $(FUZZ_HOST_CXXFLAGS) -c $< -o $@

$(FUZZ_OBJDIR)/core/%.o: src/%.c $(wildcard src/*.h)
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_CORE_CFLAGS) -c $< -o $@

$(FUZZ_OBJDIR)/fuzz_common.o: tests/fuzz/fuzz_common.c $(FUZZ_HDRS)
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_HARNESS_CFLAGS) -fsanitize=fuzzer-no-link -c $< -o $@

# One archive: each harness links only the objects it reaches.
$(FUZZ_LIB): $(FUZZ_OBJDIR)/fuzz_common.o $(FUZZ_HOST_OBJS) $(FUZZ_CORE_OBJS)
	rm -f $@ && ar rcs $@ $^

$(FUZZ_OBJDIR)/harness/fuzz_%.o: tests/fuzz/fuzz_%.c $(FUZZ_HDRS)
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_HARNESS_CFLAGS) -fsanitize=fuzzer-no-link -c $< -o $@

# Kept (not an intermediate file to delete): relinking alone after a library change.
.PRECIOUS: $(FUZZ_OBJDIR)/harness/fuzz_%.o
$(FUZZ_DIR)/fuzz_%: $(FUZZ_OBJDIR)/harness/fuzz_%.o $(FUZZ_LIB)
	$(FUZZ_CXX) $(FUZZ_SAN) -fsanitize=fuzzer $< $(FUZZ_LIB) $(HOST_LIBS) -o $@

.PHONY: fuzz fuzz-build test-fuzz
fuzz-build: $(FUZZ_BINS)

fuzz: $(FUZZ_BINS)
	@bash tests/fuzz/run.sh fuzz $(FUZZ_DIR) $(FUZZ_SECONDS) $(FUZZ_JOBS) $(if $(FUZZ),$(subst $(comma), ,$(FUZZ)),$(FUZZ_NAMES))

test-fuzz: $(FUZZ_BINS)
	@bash tests/fuzz/run.sh $(if $(filter 1,$(SAN)),replay,test) $(FUZZ_DIR) $(FUZZ_TEST_SECONDS) 1 $(if $(FUZZ),$(subst $(comma), ,$(FUZZ)),$(FUZZ_NAMES))

comma := ,
TEST_TARGETS += test-fuzz
