#!/usr/bin/env bash
# run-targets.sh LABEL MAKE [MAKE-ARGS...] -- TARGET... : what `make test` runs. Builds every
# program first (make -j2 all test-build: the machine has 2 cores), then runs each test target on
# its own, so that one failure does not hide the others, and closes with a summary line per
# target and its time. Exit status 1 if the build or any target failed.
set -uo pipefail
label=$1; shift
mk=()
while [ $# -gt 0 ] && [ "$1" != -- ]; do mk+=("$1"); shift; done
shift
start=$(date +%s)
now() { echo $(( $(date +%s) - start )); }
printf '\n=== %s: building (make -j2 all test-build) (t=%ss)\n' "$label" "$(now)"
if ! "${mk[@]}" -j2 all test-build; then
    echo "$label: FAIL: the build failed"
    exit 1
fi
summary=()
failed=0
for t in "$@"; do
    printf '\n=== %s: make %s (t=%ss)\n' "$label" "$t" "$(now)"
    t0=$(date +%s)
    if "${mk[@]}" "$t"; then
        summary+=("PASS  $label  $t  $(( $(date +%s) - t0 ))s")
    else
        summary+=("FAIL  $label  $t  $(( $(date +%s) - t0 ))s")
        failed=$((failed + 1))
    fi
done
printf '\n=== %s: summary (t=%ss)\n' "$label" "$(now)"
printf '  %s\n' "${summary[@]}"
echo "$label: $(( ${#summary[@]} - failed )) passed, $failed failed"
[ "$failed" -eq 0 ]
