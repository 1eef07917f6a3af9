# mk/bench.mk - the bench (owner: bench helper). Included by the top Makefile.
#
#   make bench        qvr against VTK's fixed-point ray caster and VolPack, time per frame against
#                     error on seven scenes (one sparse: cthead-bone) and three image sizes, plus
#                     the scaling runs; writes build/bench/results.csv (contract), scaling.csv,
#                     stats.csv, prep.csv, skipped.csv, build/bench/plot-<scene>.png, bar.txt and
#                     the README table between the bench markers, and prints the bar (qvr against
#                     VTK and VolPack at equal error: "bar: N of M met") last. About 5 minutes;
#                     the peers are optional (a missing one is reported), and so is every new
#                     qvr setting (one the core refuses is reported and skipped).
#                     qvr's rows include splatting (qvr-splat-gauss/-cone/-band1, qvr-hsplat-e2/-e8),
#                     against the same reference, in the plots and their own table; and shading
#                     (issue 12: qvr-shade-fly/-pre next to VTK ShadeOn, vtk-fp-shade, and
#                     VolPack's lookup shading, volpack-shade, against the shaded reference), in
#                     the plots and their own table; and Sabella's quantities (issue 13: qvr render
#                     --method sabella --map mdi, the records' render, qvr remap --time of the same
#                     frame, the re-map's time over the render's; build/bench/sabella.csv and its
#                     own table; the re-mapped image must equal the render's byte for byte);
#                     BENCH_README=- leaves README.md alone (the tables stay in build/bench/);
#                     BENCH_PARTS="base shade sabella scaling" and BENCH_SCENES="..." pick parts
#                     and scenes for development (tools/bench/run_bench.sh).
#   make bench-smoke  a tiny version (ml41 and blobs at 64x64, one frame, no timing assertions)
#                     with the peer-alignment test, the two-thread = one-thread image check and
#                     one splatting row with the hsplat(lod_error 0) = flat splat check, and the
#                     shaded rows (three qvr settings, both peers), and the Sabella rows (ml41 and
#                     blobs at 64x64, with the re-map = render check); part of `make test`.
# Both run the qvr program too (Sabella's rows: qvr render and qvr remap).
# qvr-bench links with -pthread (its threads=N settings).
# Packages: .ci/install-bench.sh. Code and details: tools/bench/.

BENCH_DIR    := $(BUILD)/bench
BENCH_CFLAGS := $(HOST_CFLAGS) -Itools/bench
BENCH_COMMON := tools/bench/bench_common.c
BENCH_HDRS   := tools/bench/bench_common.h $(wildcard src/*.h) $(HOST_HDRS)
# VolPack is optional: its harness is built only where its header is installed.
BENCH_VOLPACK := $(if $(wildcard /usr/include/volpack.h),$(BENCH_DIR)/volpack-bench)
BENCH_TOOLS  := $(BENCH_DIR)/qvr-bench $(BENCH_DIR)/volconv $(BENCH_VOLPACK)

.PHONY: bench bench-smoke bench-tools

$(BENCH_DIR):
	mkdir -p $@

$(BENCH_DIR)/qvr-bench: tools/bench/qvr_bench.c $(BENCH_COMMON) $(BENCH_HDRS) $(HOST_LIB) $(CORE_LIB) | $(BENCH_DIR)
	$(CC) $(BENCH_CFLAGS) -pthread $(HOST_LDFLAGS) tools/bench/qvr_bench.c $(BENCH_COMMON) $(HOST_LIB) $(CORE_LIB) \
	  $(HOST_LIBS) -o $@

$(BENCH_DIR)/volpack-bench: tools/bench/volpack_bench.c $(BENCH_COMMON) tools/bench/bench_common.h | $(BENCH_DIR)
	$(CC) $(BENCH_CFLAGS) $(HOST_LDFLAGS) tools/bench/volpack_bench.c $(BENCH_COMMON) -lvolpack -lm -o $@

$(BENCH_DIR)/volconv: tools/bench/volconv.c | $(BENCH_DIR)
	$(CC) $(BENCH_CFLAGS) $(HOST_LDFLAGS) tools/bench/volconv.c -lz -lm -o $@

bench-tools: $(BENCH_TOOLS)

bench: $(BENCH_TOOLS) $(BUILD)/qvr
	tools/bench/run_bench.sh full $(BUILD)

bench-smoke: $(BENCH_TOOLS) $(BUILD)/qvr
	tools/bench/run_bench.sh smoke $(BUILD)

TEST_TARGETS += bench-smoke
