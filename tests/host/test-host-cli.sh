#!/usr/bin/env bash
# tests/host/test-host-cli.sh QVR OUTDIR - the host program's threads, refinement, timing and
# option checks (make test-host; make SAN=1 test-host runs it on the sanitizer build).
#  1. --threads 1, 2 and 3 give byte-identical PNG and --raw16 files: ml41 and blobs, uniform,
#     cell and preint (preint only if the core accepts it), with and without --refine 2, at sizes
#     and strip heights that do not divide into the workers' chunks; qvr stream --dump-dir too.
#  2. --repeat N with --stats / --stats-json prints the median time, setup time,
#     pixels_interpolated and threads keys (values not checked: no timing assertions).
#  3. every bad value of a new option, --refine-levels without --refine, and the options qvr
#     reference and qvr stream refuse: exit status 2, exactly one line on stderr, no output file.
set -uo pipefail
qvr=${1:?usage: test-host-cli.sh QVR OUTDIR}
out=${2:?}
rm -rf "$out"
mkdir -p "$out"
fail=0
checks=0
bad() { echo "test-host: FAIL: $*"; fail=1; }

# ---- 1. the image does not depend on the thread count --------------------------------------
same_for_threads() { # name, options...
    local name=$1; shift
    local t ref=""
    for t in 1 2 3; do
        if ! "$qvr" render "$@" --threads "$t" -o "$out/$name-t$t.png" --raw16 "$out/$name-t$t.rgba" \
                >"$out/$name-t$t.log" 2>&1; then
            if [ "$t" = 1 ] && [[ " $* " == *" preint "* ]]; then
                echo "test-host: SKIP $name: the core refuses preint yet: $(head -1 "$out/$name-t1.log")"
                return
            fi
            bad "$name --threads $t: qvr render failed: $(head -1 "$out/$name-t$t.log")"; return
        fi
        checks=$((checks + 1))
        if [ -n "$ref" ]; then
            cmp -s "$out/$name-t1.png" "$out/$name-t$t.png" || bad "$name: PNG --threads $t differs from --threads 1"
            cmp -s "$out/$name-t1.rgba" "$out/$name-t$t.rgba" || bad "$name: raw16 --threads $t differs from --threads 1"
        fi
        ref=1
    done
}
n_scenes=0
for demo in ml41 blobs; do
    for integ in uniform cell preint; do
        for refine in "" "--refine 2"; do
            for geom in "--size 64x64" "--size 67x53 --strip-rows 5 --perspective --fov 40"; do
                n_scenes=$((n_scenes + 1))
                # shellcheck disable=SC2086 # word splitting of the option groups is intended
                same_for_threads "$demo-$integ${refine:+-refine}-$n_scenes" --demo $demo --integrate $integ \
                    $refine $geom --azimuth 30 --elevation 20
            done
        done
    done
done
# deeper refinement, a tall image that gives each worker several chunks, and rgb565 with dither
same_for_threads "ml41-refine-l5" --demo ml41 --refine 4 --refine-levels 5 --size 40x200 --azimuth 70
same_for_threads "blobs-rgb565-dither" --demo blobs --format rgb565 --dither --size 50x130 --refine 1

for t in 1 2; do
    mkdir -p "$out/stream-t$t"
    if ! "$qvr" stream --demo blobs --size 48x36 --refine 2 --frames 3 --threads "$t" \
            --dump-dir "$out/stream-t$t" >"$out/stream-t$t.log" 2>&1; then
        bad "qvr stream --threads $t failed: $(head -1 "$out/stream-t$t.log")"
    fi
done
diff -r "$out/stream-t1" "$out/stream-t2" >/dev/null || bad "qvr stream: frames of --threads 2 differ from --threads 1"
grep -q "threads 2" "$out/stream-t2.log" || bad "qvr stream summary does not name the thread count"
checks=$((checks + 1))

# ---- 2. --repeat and the timing keys ---------------------------------------------------------
if "$qvr" render --demo ml41 --size 32x32 --repeat 3 --threads 2 --refine 2 --stats >"$out/repeat.txt" 2>&1; then
    for key in "render ms median" "setup ms" "pixels_interpolated" "threads 2"; do
        grep -Eq "^$key( |$)" "$out/repeat.txt" || bad "--repeat --stats: no '$key' line"
    done
else
    bad "--repeat 3 --stats failed: $(head -1 "$out/repeat.txt")"
fi
if "$qvr" render --demo ml41 --size 32x32 --repeat 2 --threads 1 --stats-json >"$out/repeat.json" 2>&1; then
    for key in '"render_ms_median":[0-9.]+' '"setup_ms":[0-9.]+' '"pixels_interpolated":[0-9]+' '"threads":1[,}]'; do
        grep -Eq "$key" "$out/repeat.json" || bad "--stats-json: no $key in $(cat "$out/repeat.json")"
    done
else
    bad "--repeat 2 --stats-json failed: $(head -1 "$out/repeat.json")"
fi
default_threads=$(getconf _NPROCESSORS_ONLN)
"$qvr" render --demo ml41 --size 16x16 --stats | grep -qx "threads $default_threads" ||
    bad "the default --threads is not the $default_threads online CPUs"
checks=$((checks + 3))

# ---- 3. refusals: exit 2, one line, no output file --------------------------------------------
refused() { # command, option words... (what must be refused)
    local o="$out/refused.png" r="$out/refused.rgba" d="$out/refused-dir"
    rm -rf "$o" "$r" "$d"; mkdir -p "$d"
    local extra=(-o "$o" --raw16 "$r")
    [ "$1" = stream ] && extra=(--dump-dir "$d" --frames 1 --size 16x16)
    "$qvr" "$@" "${extra[@]}" >"$out/refused.out" 2>"$out/refused.err"
    local rc=$?
    checks=$((checks + 1))
    local lines
    lines=$(wc -l <"$out/refused.err")
    if [ $rc -ne 2 ]; then bad "qvr $*: exit status $rc, expected 2"; fi
    if [ "$lines" -ne 1 ]; then bad "qvr $*: $lines lines on stderr, expected 1: $(cat "$out/refused.err")"; fi
    if [ -e "$o" ] || [ -e "$r" ] || [ -n "$(ls -A "$d")" ]; then bad "qvr $*: left an output file"; fi
    # the line names the option (its first word)
    local opt
    for opt in "$@"; do [[ $opt == --* ]] && break; done
    opt=${opt%%=*}
    grep -q -- "${opt}" "$out/refused.err" || bad "qvr $*: the message does not name $opt: $(cat "$out/refused.err")"
}
for cmd in render stream; do
    refused $cmd --refine -1
    refused $cmd --refine 256
    refused $cmd --refine 1e400
    refused $cmd --refine abc
    refused $cmd --refine 1 --refine-levels 0
    refused $cmd --refine 1 --refine-levels 7
    refused $cmd --refine 1 --refine-levels 2.5
    refused $cmd --refine-levels 2
    refused $cmd --refine-levels 2 --refine 0
    refused $cmd --threads 0
    refused $cmd --threads 257
    refused $cmd --threads -1
    refused $cmd --threads two
    refused $cmd --integrate preintegrated
    refused $cmd --integrate=
done
refused render --refine=1e-9
refused render --repeat 0
refused render --repeat 100001
refused render --repeat 1.5
refused stream --repeat 2
refused reference --threads 1
refused reference --repeat 1
refused reference --refine 0
refused reference --refine 2
refused reference --refine 1 --refine-levels 3
refused reference --integrate preint
# a view height the core would refuse (above 1024 bounding radii), --threads 3: status 2, one
# line naming the limit, no hang, no file (the CLI refuses it before the workers start)
rm -f "$out/refused.png"
timeout 60 "$qvr" render --demo ml41 --view-height 1000000 --threads 3 -o "$out/refused.png" 2>"$out/refused.err"
rc=$?
[ $rc -eq 2 ] && [ "$(wc -l <"$out/refused.err")" -eq 1 ] && [ ! -e "$out/refused.png" ] &&
    grep -q 'at most 1024 R' "$out/refused.err" ||
    bad "a camera the core refuses, --threads 3: exit $rc, $(cat "$out/refused.err")"
checks=$((checks + 1))
# the reference still takes --integrate uniform and cell (it integrates exactly either way)
"$qvr" reference --demo blobs --size 8x8 --integrate cell -o "$out/ref-cell.png" >/dev/null 2>&1 ||
    bad "qvr reference --integrate cell refused"

if [ $fail -ne 0 ]; then echo "test-host: FAIL (outputs in $out)"; exit 1; fi
echo "test-host: passed ($checks checks: thread-count invariance on $((n_scenes + 2)) scenes and a stream, --repeat keys, refusals)"
