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
endif
CORE_CFLAGS := -std=c99 $(OPT) -g $(WARN) -ffreestanding -fno-builtin -Isrc $(SANFLAGS)
HOST_CFLAGS := -std=c11 $(OPT) -g -Wall -Wextra -Wshadow -D_GNU_SOURCE -Isrc -Ihost-sim $(SANFLAGS)
HOST_LDFLAGS := $(SANFLAGS)

TEST_TARGETS :=

.PHONY: all demo test bench clean
all: $(BUILD)/qvr

include mk/core.mk
include $(wildcard mk/host.mk)
include $(wildcard mk/tests.mk)
include $(wildcard mk/ports.mk)
include $(wildcard mk/v4l2.mk)
include $(wildcard mk/bench.mk)
include $(wildcard mk/stress.mk)

# The test command the README names and CI runs.
test: $(TEST_TARGETS)
	@echo "make test: all test targets passed ($(TEST_TARGETS))"

clean:
	rm -rf build build-san demo.png
