#!/usr/bin/env bash
# run-targets.sh LABEL MAKE [MAKE-ARGS...] -- TARGET... : what `make test` runs. Builds every
# program first (make -j2 all test-build test-data: the machine has 2 cores), then runs each test target on
# its own, so that one failure does not hide the others, and closes with a summary line per
# target and its time. Exit status 1 if the build or any target failed.
#
# Two lanes: the targets named in TEST_LANE_A (the cross-built and QEMU-run ones, which share
# their build products only among themselves) run one after another beside the others, so the
# two cores are both busy; each target's output is printed whole when it ends (its own log
# file, so the lanes never interleave lines). TEST_LANES=1 runs every target in one lane, in
# order, with its output as it comes.
set -uo pipefail
label=$1; shift
mk=()
while [ $# -gt 0 ] && [ "$1" != -- ]; do mk+=("$1"); shift; done
shift
start=$(date +%s)
now() { echo $(( $(date +%s) - start )); }
# (test-data too: the fetched MRI head, so that no two targets of the lanes fetch it at once)
printf '\n=== %s: building (make -j2 all test-build test-data) (t=%ss)\n' "$label" "$(now)"
if ! "${mk[@]}" -j2 all test-build test-data; then
    echo "$label: FAIL: the build failed"
    exit 1
fi

lane_a=() lane_b=()
for t in "$@"; do
    case " ${TEST_LANE_A:-} " in
    *" $t "*) lane_a+=("$t") ;;
    *) lane_b+=("$t") ;;
    esac
done

logs=$(mktemp -d)
trap 'rm -rf "$logs"' EXIT
if [ "${TEST_LANES:-2}" = 1 ] || [ ${#lane_a[@]} -eq 0 ] || [ ${#lane_b[@]} -eq 0 ]; then
    # one lane, in order, each target's output as it comes
    for t in "$@"; do
        printf '\n=== %s: make %s (t=%ss)\n' "$label" "$t" "$(now)"
        t0=$(date +%s)
        "${mk[@]}" "$t"
        echo "$t $? $(( $(date +%s) - t0 ))" >>"$logs/A.res"
    done
else
    # run_lane NAME TARGET...: each target with its output into its own log, printed whole
    # (under a lock, so the two lanes' logs never mix) when it ends; "TARGET STATUS SECONDS"
    # into NAME.res.
    run_lane() {
        local name=$1 t t0 rc
        shift
        for t in "$@"; do
            t0=$(date +%s)
            "${mk[@]}" "$t" >"$logs/$t.log" 2>&1
            rc=$?
            echo "$t $rc $(( $(date +%s) - t0 ))" >>"$logs/$name.res"
            (
                flock 9
                printf '\n=== %s: make %s (lane %s, ended at t=%ss, %ss)\n' "$label" "$t" "$name" "$(now)" \
                    "$(( $(date +%s) - t0 ))"
                cat "$logs/$t.log"
            ) 9>"$logs/print.lock"
        done
    }
    printf '\n=== %s: two lanes: A = %s; B = the rest (t=%ss)\n' "$label" "${lane_a[*]}" "$(now)"
    run_lane A "${lane_a[@]}" &
    pid_a=$!
    run_lane B "${lane_b[@]}"
    wait "$pid_a"
fi

# the summary, in the targets' order, from the lanes' results
summary=()
failed=0
for t in "$@"; do
    line=$(awk -v t="$t" '$1 == t' "$logs/A.res" "$logs/B.res" 2>/dev/null | tail -n 1)
    if [ -z "$line" ]; then
        summary+=("FAIL  $label  $t  (no result)")
        failed=$((failed + 1))
        continue
    fi
    set -- $line
    if [ "$2" -eq 0 ]; then
        summary+=("PASS  $label  $t  $3s")
    else
        summary+=("FAIL  $label  $t  $3s")
        failed=$((failed + 1))
    fi
done
printf '\n=== %s: summary (t=%ss)\n' "$label" "$(now)"
printf '  %s\n' "${summary[@]}"
echo "$label: $(( ${#summary[@]} - failed )) passed, $failed failed"
[ "$failed" -eq 0 ]
