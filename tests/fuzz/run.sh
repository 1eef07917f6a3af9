#!/usr/bin/env bash
# tests/fuzz/run.sh MODE FUZZ_DIR SECONDS JOBS HARNESS... - runs the libFuzzer harnesses built by
# mk/fuzz.mk ($FUZZ_DIR/fuzz_<name>).
#
#   MODE fuzz    fuzz each harness SECONDS on a copy of its corpus with JOBS processes (-fork=JOBS,
#                going on after a crash so that one known bug does not end a campaign); print per
#                harness executions, exec/s, coverage, new corpus items and crashes. Exit 1 if a
#                crash was found.
#   MODE test    replay the corpus and tests/fuzz/regress/<name>/, then fuzz SECONDS (one
#                process, stopping at the first crash); exit 1 on any crash, leak, timeout or OOM.
#   MODE replay  the replay only (make SAN=1 test-fuzz).
#
# A harness's inputs: tests/fuzz/corpus/<name>/ (committed text seeds), $FUZZ_DIR/seeds/<name>/
# (binary seeds written by tests/fuzz/make-seeds.py, never committed) and tests/fuzz/regress/<name>/
# (every crash ever found, minimised). Dictionary: tests/fuzz/dict/<name>.dict if present.
# Crashes go to $FUZZ_DIR/crashes/<name>/, logs to $FUZZ_DIR/logs/<name>.{replay,fuzz}.log.
# Limits on every run: -rss_limit_mb=2048 (a loader must refuse a huge claimed size before
# allocating: an OOM is a bug), -timeout=10 (seconds per input).
set -uo pipefail

if [ $# -lt 5 ]; then
    echo "usage: $0 fuzz|test|replay FUZZ_DIR SECONDS JOBS HARNESS..." >&2
    exit 2
fi
MODE=$1 FUZZ_DIR=$2 SECONDS_EACH=$3 JOBS=$4
shift 4
HERE=$(cd "$(dirname "$0")" && pwd)
case $MODE in fuzz|test|replay) ;; *) echo "$0: unknown mode $MODE" >&2; exit 2 ;; esac

# -max_len per harness: room for a header plus a few KB of samples; the option parser's argv and
# TF files need less. DICOM and InVesalius inputs carry more structure (a file meta group, a tar).
max_len() {
    case $1 in
        cli|cli_volume) echo 512 ;;
        tf) echo 2048 ;;
        dicom|inv3) echo 8192 ;;
        *) echo 4096 ;;
    esac
}

mkdir -p "$FUZZ_DIR/logs" "$FUZZ_DIR/tmp"
SEEDS=$FUZZ_DIR/seeds
if ! python3 "$HERE/make-seeds.py" "$SEEDS" > "$FUZZ_DIR/logs/make-seeds.log" 2>&1; then
    echo "fuzz: FAIL: tests/fuzz/make-seeds.py failed:"; cat "$FUZZ_DIR/logs/make-seeds.log"
    exit 1
fi


# The last value of "KEY N" / "KEY: N" on libFuzzer's status lines in a log.
last_stat() {
    grep -aoE "$2:? [0-9]+" "$1" | tail -1 | grep -oE '[0-9]+$'
}

# The first line naming why BIN fails on FILE (a contract check, a sanitizer, libFuzzer), with
# the first frame of the stack in the project's code.
reason() {
    local out
    out=$(ASAN_OPTIONS=fast_unwind_on_malloc=0:detect_leaks=1 "$1" -rss_limit_mb=2048 -timeout=10 "$2" 2>&1)
    local why frame
    why=$(echo "$out" | grep -aE 'qvr-fuzz: CONTRACT|^SUMMARY: |ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error|Assertion|ALARM|out-of-memory|[Tt]imeout' | grep -v 'deadly signal' | head -1 | cut -c1-200)
    frame=$(echo "$out" | grep -aE '^ +#[0-9]+ .* in [a-z_]+ .*(host-sim|src|tests)/' | grep -v 'fuzz_common\|LLVMFuzzer' | head -1 | sed -E 's/.* in ([^ ]+) .*\/(host-sim|src|tests)\//\1 \2\//')
    echo "${why:-no reason found} @ ${frame:-?}"
}

status=0
summary=()
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=0:detect_leaks=1}
# Leaks inside Debian's libraries on bad input (Teem's gzip state, OpenJPEG through GDCM: each
# named in tests/lsan.supp) are not qvr's; slow unwinding lets the suppressions see those
# libraries' frames under zlib's.
export ASAN_OPTIONS=$ASAN_OPTIONS:fast_unwind_on_malloc=0
export LSAN_OPTIONS=${LSAN_OPTIONS:+$LSAN_OPTIONS:}suppressions=$HERE/../lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
for h in "$@"; do
    bin=$FUZZ_DIR/fuzz_$h
    if [ ! -x "$bin" ]; then
        echo "fuzz_$h: FAIL: $bin not built"; status=1; summary+=("fuzz_$h FAIL (not built)"); continue
    fi
    dirs=()
    for d in "$HERE/corpus/$h" "$SEEDS/$h" "$HERE/regress/$h"; do
        [ -d "$d" ] && dirs+=("$d")
    done
    crashes=$FUZZ_DIR/crashes/$h
    mkdir -p "$crashes"
    # The temporary folders of the harness's processes (a crashed process leaves its own).
    export TMPDIR=$FUZZ_DIR/tmp/$h
    rm -rf "$TMPDIR" && mkdir -p "$TMPDIR"
    opts=(-rss_limit_mb=2048 -timeout=10 -max_len="$(max_len "$h")" -artifact_prefix="$crashes/")
    [ -f "$HERE/dict/$h.dict" ] && opts+=(-dict="$HERE/dict/$h.dict")
    line="fuzz_$h:"

    if [ "$MODE" != fuzz ]; then
        mapfile -t files < <(find "${dirs[@]}" -type f ! -name '.*' 2>/dev/null | sort)
        log=$FUZZ_DIR/logs/$h.replay.log
        if [ ${#files[@]} -eq 0 ]; then
            line+=" replay: no inputs;"
        elif "$bin" "${opts[@]}" "${files[@]}" > "$log" 2>&1; then
            line+=" replay: ${#files[@]} inputs ok;"
        else
            bad=$(grep -a '^Running: ' "$log" | tail -1 | sed 's/^Running: //')
            line+=" replay: FAIL on $bad: $(reason "$bin" "$bad") (log $log);"
            status=1
        fi
    fi

    if [ "$MODE" != replay ] && [ "$SECONDS_EACH" -gt 0 ]; then
        work=$FUZZ_DIR/work/$h
        rm -rf "$work" && mkdir -p "$work"
        for d in "${dirs[@]}"; do find "$d" -type f ! -name '.*' -exec cp {} "$work/" \; ; done
        before_items=$(find "$work" -type f | wc -l)
        before_list=$(ls "$crashes" 2>/dev/null)
        log=$FUZZ_DIR/logs/$h.fuzz.log
        if [ "$MODE" = fuzz ]; then
            run=(-fork="$JOBS" -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
        else
            # make test: a fixed seed and a fixed number of runs, so that the same tree gives the
            # same result every time (time-boxed fuzzing finds new inputs at random: that is
            # make fuzz's job); SECONDS still caps the slow harnesses (GDCM).
            run=(-print_final_stats=1 -seed=1 -runs="${FUZZ_TEST_RUNS:-2000}")
        fi
        start=$(date +%s)
        "$bin" "${opts[@]}" "${run[@]}" -max_total_time="$SECONDS_EACH" "$work" > "$log" 2>&1
        rc=$?
        elapsed=$(( $(date +%s) - start ))
        after_items=$(find "$work" -type f | wc -l)
        mapfile -t new_list < <(comm -13 <(echo "$before_list") <(ls "$crashes" 2>/dev/null) | grep -E '^(crash|leak|timeout|oom)-')
        new_crashes=${#new_list[@]}
        execs=$(grep -aoE '^#[0-9]+' "$log" | tail -1 | tr -d '#')
        # exec/s over the whole run (fork mode's status lines print 0 there).
        eps=$(( ${execs:-0} / (elapsed > 0 ? elapsed : 1) ))
        cov=$(last_stat "$log" 'cov')
        ft=$(last_stat "$log" 'ft')
        line+=" ${execs:-0} execs in ${elapsed} s (${eps:-0} exec/s), cov ${cov:-0} ft ${ft:-0},"
        line+=" corpus $before_items -> $after_items (+$((after_items - before_items)) new),"
        if [ "$new_crashes" -gt 0 ] || { [ "$MODE" = test ] && [ $rc -ne 0 ]; }; then
            line+=" crashes $new_crashes: FAIL (inputs in $crashes/, log $log)"
            # Why each crashed (at most 8 replayed), by distinct reason.
            for c in "${new_list[@]:0:8}"; do
                reason "$bin" "$crashes/$c"
            done | sort | uniq -c | sed 's/^/    /' > "$FUZZ_DIR/logs/$h.reasons"
            status=1
        else
            line+=" crashes 0"
        fi
    fi
    echo "$line"
    [ -s "$FUZZ_DIR/logs/$h.reasons" ] && cat "$FUZZ_DIR/logs/$h.reasons"
    rm -f "$FUZZ_DIR/logs/$h.reasons"
    summary+=("$line")
    rm -rf "$TMPDIR"
done

if [ $status -ne 0 ]; then
    echo "fuzz ($MODE): FAIL. Reproduce: \$FUZZ_DIR/fuzz_NAME FILE; minimise: fuzz_NAME -minimize_crash=1" \
         "-runs=20000 FILE; keep the minimised input in tests/fuzz/regress/NAME/."
else
    echo "fuzz ($MODE): passed ($# harnesses)"
fi
exit $status
