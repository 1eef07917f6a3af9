# qvr top-level Makefile. `make` builds build/qvr; `make demo`; `make test`; `make bench`.
# Each area adds its rules in mk/<area>.mk; test targets append themselves to TEST_TARGETS.

CC      ?= cc
BUILD   ?= build
OPT     ?= -O2
WARN    := -Wall -Wextra -Wshadow -Wconversion -Wno-sign-conversion -Werror=implicit-function-declaration
# SAN=1 builds everything with ASan and UBSan (the suite runs this way in CI too).
ifeq ($(SAN),1)
  SANFLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
  BUILD    := build-san
  # Leaks inside Debian's libraries on bad input (Teem, OpenJPEG through GDCM; each named in the
  # file) are suppressed without a line on stderr; slow unwinding shows those libraries' callers.
  export LSAN_OPTIONS := $(if $(LSAN_OPTIONS),$(LSAN_OPTIONS):)suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0
  export ASAN_OPTIONS := $(if $(ASAN_OPTIONS),$(ASAN_OPTIONS):)fast_unwind_on_malloc=0
endif
CORE_CFLAGS := -std=c99 $(OPT) -g $(WARN) -ffreestanding -fno-builtin -Isrc $(SANFLAGS)
HOST_CFLAGS := -std=c11 $(OPT) -g -Wall -Wextra -Wshadow -D_GNU_SOURCE -Isrc -Ihost-sim $(SANFLAGS)
HOST_LDFLAGS := $(SANFLAGS)

TEST_TARGETS :=

# `make demo` and `make test` first make sure the Debian packages they need are installed
# (.ci/ensure-packages.sh: one dpkg-query when they are; as root it installs the missing ones,
# otherwise it prints the apt-get line to run). Checked while the Makefile is read, before the
# fragments below ask pkg-config, so that nothing is built half-configured. QVR_NO_ENSURE=1 skips it.
ENSURE_SET := $(if $(filter test,$(MAKECMDGOALS)),all,$(if $(filter demo,$(MAKECMDGOALS)),host))
ifneq ($(ENSURE_SET),)
ifneq ($(QVR_NO_ENSURE),1)
  ifneq ($(shell bash .ci/ensure-packages.sh $(ENSURE_SET) >&2; echo $$?),0)
    $(error the Debian packages for make $(filter demo test,$(MAKECMDGOALS)) are missing (see above; QVR_NO_ENSURE=1 skips this check))
  endif
endif
endif

.PHONY: all demo test test-all-in-one bench clean
all: $(BUILD)/qvr

include mk/core.mk
include mk/host.mk
# Every other area's fragment (tests, ports, v4l2, bench, stress, host tests, io, fuzz, ...):
# each appends its test targets to TEST_TARGETS.
include $(filter-out mk/core.mk mk/host.mk,$(sort $(wildcard mk/*.mk)))

# The test command the README names and CI runs: builds everything, then runs every target of
# TEST_TARGETS on its own and prints a summary (tests/run-targets.sh). The packages were checked
# (and installed) while this Makefile was read. `make test-all-in-one` is the plain dependency
# form (make -k stops nothing, but prints no summary).
# Two lanes share the two cores: TEST_LANE_A (the cross-built, QEMU-run, fuzzing and benchmark
# targets, whose build products no other target touches) beside the rest; TEST_LANES=1 runs
# them all in one lane, in order.
TEST_LANE_A ?= test-targets test-integer-only test-matrix test-v4l2 test-fuzz bench-smoke
test:
	@TEST_LANE_A="$(TEST_LANE_A)" bash tests/run-targets.sh "make $(if $(filter 1,$(SAN)),SAN=1 )test" \
	  $(MAKE) --no-print-directory $(if $(filter 1,$(SAN)),SAN=1) QVR_NO_ENSURE=1 -- $(TEST_TARGETS)

test-all-in-one: $(TEST_TARGETS)
	@echo "make test-all-in-one: all test targets passed ($(TEST_TARGETS))"

clean:
	rm -rf build build-san demo.png
