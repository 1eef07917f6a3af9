# mk/stress.mk - the randomized numerical-stability campaign (issue 6; owner: stress helper).
#
#   make stress                 >= 100,000 seeded random scenes + the fixed tests (README:
#                               tests/stress/README.md); STRESS_COUNT, STRESS_SEED, STRESS_JOBS
#   make stress SEED=N          replays scene N and prints it, every pixel and every check
#                               (BOX=N, LEAP=N: the scenes of the box and leap tests)
#   make test-stress            a short fixed-seed subset (part of `make test`)
#   make stress-san             the campaign (smaller) built with ASan + UBSan
#   make stress-determinism     the campaign's images hashed at -O0, -O2, -O3 and under the
#                               sanitizers; the hashes must agree
#   make stress-growth          error growth vs ray length, samples, opacity and step:
#                               build/stress/growth.{dat,md,png}

STRESS_DIR    := $(BUILD)/stress
STRESS_SRCS   := $(wildcard tests/stress/*.c)
STRESS_HDRS   := $(wildcard tests/stress/*.h) $(wildcard src/*.h) host-sim/ref/reference.h
STRESS_CFLAGS := $(HOST_CFLAGS) -Itests/stress
STRESS_COUNT  ?= 100000
STRESS_SEED   ?= 1
STRESS_JOBS   ?= 2
STRESS_SAN_COUNT ?= 3000
STRESS_DET_COUNT ?= 3000
STRESS_TEST_COUNT ?= 1500
SEED ?=
# Invariants of open core bugs, reported as KNOWN (not counted) by `make test-stress` so that
# `make test` stays usable until they are fixed; `make stress` counts everything. Keys:
# tests/stress/README.md ("Known core bugs"). Delete a key when its bug is fixed.
STRESS_KNOWN ?=

.PHONY: stress test-stress stress-san stress-determinism stress-growth

$(STRESS_DIR) $(STRESS_DIR)/O0 $(STRESS_DIR)/O2 $(STRESS_DIR)/O3 $(STRESS_DIR)/san:
	mkdir -p $@

$(STRESS_DIR)/stress: $(STRESS_SRCS) host-sim/ref/reference.c $(CORE_LIB) $(STRESS_HDRS) | $(STRESS_DIR)
	$(CC) $(STRESS_CFLAGS) $(STRESS_SRCS) host-sim/ref/reference.c $(CORE_LIB) $(HOST_LDFLAGS) -lm -o $@

# Build variants for the determinism check: the core and the harness compiled again with other
# optimisation levels / sanitizers (independent of SAN=1 and of the main build's flags).
STRESS_SANFLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
stress_strip = $(filter-out -O% -fsanitize% -fno-sanitize% -fno-omit-frame-pointer,$(1))
# $(1) variant dir, $(2) extra flags
define STRESS_VARIANT
$(STRESS_DIR)/$(1)/stress: $(CORE_SRCS) $(STRESS_SRCS) host-sim/ref/reference.c $(STRESS_HDRS) | $(STRESS_DIR)/$(1)
	@set -e; for f in $(CORE_SRCS); do \
	  $(CC) $$(call stress_strip,$(CORE_CFLAGS)) $(2) -c $$$$f -o $(STRESS_DIR)/$(1)/core_$$$$(basename $$$$f .c).o; done
	$(CC) $$(call stress_strip,$(STRESS_CFLAGS)) $(2) $(STRESS_SRCS) host-sim/ref/reference.c \
	  $(patsubst src/%.c,$(STRESS_DIR)/$(1)/core_%.o,$(CORE_SRCS)) $(2) -lm -o $$@
endef
$(eval $(call STRESS_VARIANT,O0,-O0))
$(eval $(call STRESS_VARIANT,O2,-O2))
$(eval $(call STRESS_VARIANT,O3,-O3))
$(eval $(call STRESS_VARIANT,san,-O1 $(STRESS_SANFLAGS)))

BOX ?=
LEAP ?=
ifneq ($(SEED),)
stress: $(STRESS_DIR)/stress
	$(STRESS_DIR)/stress --replay $(SEED)
else ifneq ($(BOX),)
stress: $(STRESS_DIR)/stress
	$(STRESS_DIR)/stress --replay-box $(BOX)
else ifneq ($(LEAP),)
stress: $(STRESS_DIR)/stress
	$(STRESS_DIR)/stress --replay-leap $(LEAP)
else
stress: $(STRESS_DIR)/stress
	$(STRESS_DIR)/stress --count $(STRESS_COUNT) --seed $(STRESS_SEED) --jobs $(STRESS_JOBS)
endif

test-stress: $(STRESS_DIR)/stress $(STRESS_DIR)/O0/stress $(STRESS_DIR)/O3/stress $(STRESS_DIR)/san/stress
	$(STRESS_DIR)/stress --count $(STRESS_TEST_COUNT) --seed 20261212 --jobs $(STRESS_JOBS) --quick \
	  $(if $(STRESS_KNOWN),--known $(STRESS_KNOWN))
	@$(MAKE) --no-print-directory stress-determinism STRESS_DET_COUNT=300

stress-san: $(STRESS_DIR)/san/stress
	ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  $(STRESS_DIR)/san/stress --count $(STRESS_SAN_COUNT) --seed $(STRESS_SEED) --jobs $(STRESS_JOBS) --quick \
	  $(if $(STRESS_KNOWN),--known $(STRESS_KNOWN))

# The images of the first STRESS_DET_COUNT scenes, hashed by each build; all hashes must agree.
stress-determinism: $(STRESS_DIR)/stress $(STRESS_DIR)/O0/stress $(STRESS_DIR)/O2/stress $(STRESS_DIR)/O3/stress $(STRESS_DIR)/san/stress
	@set -e; rm -f $(STRESS_DIR)/hashes.txt; \
	for b in stress O0/stress O2/stress O3/stress san/stress; do \
	  h=$$($(STRESS_DIR)/$$b --hash --count $(STRESS_DET_COUNT) --seed $(STRESS_SEED) --jobs $(STRESS_JOBS) | awk '/^stress-hash/ {print $$2}'); \
	  echo "$$h $$b" >> $(STRESS_DIR)/hashes.txt; echo "stress-determinism: $$b: $$h"; \
	done; \
	if [ $$(awk '{print $$1}' $(STRESS_DIR)/hashes.txt | sort -u | wc -l) -eq 1 ] && \
	   ! grep -q '^ ' $(STRESS_DIR)/hashes.txt; then \
	  echo "stress-determinism: PASS: $(STRESS_DET_COUNT) scenes, identical images at -O0, -O2, -O3 and ASan+UBSan"; \
	else echo "stress-determinism: FAIL: the builds disagree"; exit 1; fi

stress-growth: $(STRESS_DIR)/stress
	$(STRESS_DIR)/stress --growth $(STRESS_DIR)
	gnuplot -e "dir='$(STRESS_DIR)'" tests/stress/growth.gp
	@echo "stress-growth: wrote $(STRESS_DIR)/growth.md, growth.dat, growth.png"

TEST_TARGETS += test-stress
