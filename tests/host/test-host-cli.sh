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
#  4. splatting (--method splat|hsplat): every refusal of its options and of the per-ray options
#     with it (exit 2, one line, existing outputs untouched), the help, qvr reference of a
#     splatting scene (the raycast integral, byte for byte), and renders: PNG size, --stats
#     counters, hsplat at E = 0 equal to splat, --splat-rows bands and threads invariant.
#  5. shading, scattering, 2D TFs and Sabella's exposure (issue 12): every refusal of --shade,
#     --scatter, --light, --light2, --ambient ... --light-grid, --tf2d, --iso, --iso-width,
#     --gmag-max, --exposure (without the model that uses them, with another method or
#     pre-integration, out of range), the help, renders with every option on render, reference
#     and stream (gradients and shadow_samples in --stats), thread invariance, and a readable
#     Sabella picture at the defaults on every demo.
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

# ---- 4. splatting (--method splat|hsplat, issue 11) --------------------------------------------
# 4a. every refusal of a splatting option: exit 2, exactly one line containing $want (a grep -F
#     text), and the outputs that existed before are untouched (an existing -o PNG and --raw16
#     file, or an existing frame in the --dump-dir folder of qvr stream), nothing new written.
splat_refused() { # want, command, option words...
    local want=$1; shift
    local cmd=$1; shift
    local o="$out/keep.png" r="$out/keep.rgba" d="$out/keep-dir"
    rm -rf "$o" "$r" "$d"; mkdir -p "$d"
    printf 'keep png\n' >"$o"; printf 'keep raw\n' >"$r"; printf 'keep frame\n' >"$d/frame-0000.yuyv"
    local extra=(-o "$o" --raw16 "$r")
    [ "$cmd" = stream ] && extra=(--dump-dir "$d" --frames 1)
    "$qvr" "$cmd" --demo blobs --size 16x16 "$@" "${extra[@]}" >"$out/keep.out" 2>"$out/keep.err"
    local rc=$?
    checks=$((checks + 1))
    [ $rc -eq 2 ] || bad "qvr $cmd $*: exit status $rc, expected 2 ($(cat "$out/keep.err"))"
    [ "$(wc -l <"$out/keep.err")" -eq 1 ] || bad "qvr $cmd $*: not one line on stderr: $(cat "$out/keep.err")"
    [ -s "$out/keep.out" ] && bad "qvr $cmd $*: printed on stdout: $(cat "$out/keep.out")"
    grep -qF -- "$want" "$out/keep.err" || bad "qvr $cmd $*: the message lacks '$want': $(cat "$out/keep.err")"
    [ "$(cat "$o")" = "keep png" ] && [ "$(cat "$r")" = "keep raw" ] &&
        [ "$(cat "$d/frame-0000.yuyv")" = "keep frame" ] || bad "qvr $cmd $*: an existing output was changed"
    [ "$(ls -A "$d")" = frame-0000.yuyv ] || bad "qvr $cmd $*: wrote into the --dump-dir folder"
    ls "$out"/keep.png.* "$out"/keep.rgba.* >/dev/null 2>&1 && bad "qvr $cmd $*: left a temporary file"
}
n_splat_refusals=0
for cmd in render reference stream; do
    # a splatting option with a ray-casting method
    splat_refused "--kernel does not apply to --method raycast, which casts rays and splats nothing (it applies to --method splat and hsplat)" $cmd --kernel gauss
    splat_refused "--kernel-radius does not apply to --method sabella" $cmd --method sabella --kernel-radius 2
    splat_refused "--splat-rows does not apply to --method mip" $cmd --method mip --splat-rows 4
    splat_refused "--lod-error does not apply to --method raycast" $cmd --lod-error 4
    splat_refused "--lod-pixels does not apply to --method raycast" $cmd --lod-pixels 2
    # the level of detail is the hierarchy's
    splat_refused "--lod-error does not apply to --method splat, which ignores it (it applies to --method hsplat)" $cmd --method splat --lod-error 4
    splat_refused "--lod-pixels does not apply to --method splat" $cmd --method splat --lod-pixels 2
    # per-ray options with a splatting method
    splat_refused "--step does not apply to --method splat, which splats voxels in object order and casts no rays (it applies to --method raycast, sabella and mip)" $cmd --method splat --step 0.5
    splat_refused "--integrate does not apply to --method hsplat" $cmd --method hsplat --integrate cell
    splat_refused "--integrate does not apply to --method splat" $cmd --method splat --integrate uniform
    splat_refused "--no-leap does not apply to --method splat, which splats voxels in object order and casts no rays" $cmd --method splat --no-leap
    splat_refused "--gamma does not apply to --method splat" $cmd --method splat --gamma 2
    splat_refused "--tau does not apply to --method hsplat" $cmd --method hsplat --tau 2
    # out of range
    splat_refused "--kernel-radius 0.4: expected a number in [0.5, 4]" $cmd --method splat --kernel-radius 0.4
    splat_refused "--kernel-radius 4.5: expected a number in [0.5, 4]" $cmd --method splat --kernel-radius 4.5
    splat_refused "--kernel-radius : expected a number in [0.5, 4]" $cmd --method splat --kernel-radius=
    splat_refused "--kernel box: expected one of gauss, cone" $cmd --method splat --kernel box
    splat_refused "--splat-rows 0: expected an integer in 1..height (at most 4096)" $cmd --method splat --splat-rows 0
    splat_refused "--splat-rows 17 is taller than the image (16 rows; --splat-rows 1..height)" $cmd --method splat --splat-rows 17
    splat_refused "--lod-error 256: expected a number in [0, 255]" $cmd --method hsplat --lod-error 256
    splat_refused "--lod-error -1: expected a number in [0, 255]" $cmd --method hsplat --lod-error -1
    splat_refused "--lod-error 1e-07: quantises to 0" $cmd --method hsplat --lod-error 1e-7
    splat_refused "--lod-pixels 65: expected a number in [0, 64]" $cmd --method hsplat --lod-pixels 65
    splat_refused "--method splatting: expected one of raycast, sabella, mip, splat, hsplat" $cmd --method splatting
    n_splat_refusals=$((n_splat_refusals + 24))
done
for cmd in render stream; do
    splat_refused "--refine does not apply to --method splat, which splats voxels in object order and casts no rays" $cmd --method splat --refine 2
    splat_refused "--refine does not apply to --method hsplat" $cmd --method hsplat --refine 1 --refine-levels 2
    splat_refused "--refine-levels does not apply to --method splat" $cmd --method splat --refine-levels 2
    n_splat_refusals=$((n_splat_refusals + 3))
done
splat_refused "--refine does not apply to qvr reference" reference --method splat --refine 2
n_splat_refusals=$((n_splat_refusals + 1))

# 4b. the help names every option with its range and the methods it applies to
# (continuation lines, indented 25 columns, are joined to their option's line first)
for cmd in render reference stream; do
    "$qvr" help $cmd | awk '/^                         /{sub(/^ +/, " "); printf "%s", $0; next}
        NR > 1 {print ""} {printf "%s", $0} END {print ""}' >"$out/help-$cmd.txt"
    for want in '^  --kernel K ' '^  --kernel-radius R .*\[0\.5, 4\]' '^  --splat-rows N ' \
        '^  --lod-error E .*\[0, 255\]' '^  --lod-pixels P .*\[0, 64\]' 'splat \(the emission-absorption' \
        'hsplat \(hierarchical'; do
        grep -Eq -- "$want" "$out/help-$cmd.txt" || bad "qvr help $cmd: no line matching '$want'"
        checks=$((checks + 1))
    done
done
"$qvr" reference --help | tr '\n' ' ' | grep -q 'splat and *hsplat give the reference of a splatting scene: *the emission-absorption *integral' ||
    bad "qvr reference --help does not say what --method splat|hsplat means there"
# (through a file: grep -q stops reading at the match, and the help's writer would get SIGPIPE)
"$qvr" render --method splat --help >"$out/help-splat.txt"
grep -q -- '^  --lod-error ' "$out/help-splat.txt" || bad "qvr render --method splat --help lacks --lod-error"
checks=$((checks + 2))

# 4c. qvr reference of a splatting scene is the emission-absorption integral: the same bytes as
#     --method raycast, whatever the splatting options (they shape only the core's approximation)
"$qvr" reference --demo blobs --size 24x20 --azimuth 30 -o "$out/ref-ea.png" --raw16 "$out/ref-ea.rgba" 2>"$out/ref.err" ||
    bad "qvr reference (raycast) failed: $(cat "$out/ref.err")"
for opts in "--method splat" "--method splat --kernel cone --kernel-radius 2 --splat-rows 5" \
    "--method hsplat --lod-error 4 --lod-pixels 2"; do
    # shellcheck disable=SC2086
    "$qvr" reference --demo blobs --size 24x20 --azimuth 30 $opts -o "$out/ref-s.png" --raw16 "$out/ref-s.rgba" 2>"$out/ref.err" ||
        bad "qvr reference $opts failed: $(cat "$out/ref.err")"
    cmp -s "$out/ref-ea.png" "$out/ref-s.png" && cmp -s "$out/ref-ea.rgba" "$out/ref-s.rgba" ||
        bad "qvr reference $opts differs from the raycast reference of the same scene"
    checks=$((checks + 1))
done

# 4d. rendering with the core. Before the core implements splatting (src/qvr_splat.c),
#     qvr_init refuses the method with QVR_ERR_PARAM ("... or feature not built"); only that
#     refusal, of the first run, is a skip: any other failure, or that one later, fails.
png_size() { # FILE -> "WxH" from the IHDR chunk
    od -An -j16 -N8 -tu1 "$1" | awk '{printf "%dx%d", $1*16777216+$2*65536+$3*256+$4, $5*16777216+$6*65536+$7*256+$8}'
}
stat_of() { # key, stats file -> value
    awk -v k="$1" '$1 == k { print $2 }' "$2"
}
n_splat_runs=0
"$qvr" render --demo ml41 --method splat --size 40x30 --azimuth 30 --elevation 20 -o "$out/splat.png" \
    --threads 1 --strip-rows 30 --stats >"$out/splat.stats" 2>"$out/splat.err"
rc=$?
if [ $rc -ne 0 ] && grep -qx 'qvr render: the core refused the scene: parameter out of range or feature not built' "$out/splat.err"; then
    echo "test-host: SKIP the splatting renders: the core does not build --method splat yet ($(cat "$out/splat.err"))"
else
    n_splat_runs=1
    checks=$((checks + 1))
    [ $rc -eq 0 ] || bad "qvr render --method splat: exit $rc: $(cat "$out/splat.err")"
    [ "$(png_size "$out/splat.png")" = 40x30 ] || bad "--method splat: the PNG is $(png_size "$out/splat.png"), expected 40x30"
    [ "$(stat_of bands "$out/splat.stats")" = 0 ] && [ "$(stat_of sheets "$out/splat.stats")" = 0 ] &&
        bad "--method splat --stats: bands and sheets 0 for an image that was drawn: are the splatting counters summed over the render pool's chunks (host-sim/render/render_pool.c, stats_add)?"
    [ "$(stat_of splats "$out/splat.stats")" -gt 0 ] 2>/dev/null || bad "--method splat --stats: splats not > 0: $(cat "$out/splat.stats")"
    for key in splat_pixels nodes_visited voxels_skipped sheets bands; do
        grep -Eq "^$key [0-9]+$" "$out/splat.stats" || bad "--method splat --stats: no '$key' line"
    done
    # one worker, one strip of the whole height: the render pool hands the core one chunk of rows
    # (render_pool.c), so the frame is one band
    [ "$(stat_of bands "$out/splat.stats")" = 1 ] || bad "--method splat --threads 1 --strip-rows 30 (no --splat-rows): bands $(stat_of bands "$out/splat.stats"), expected 1"
    grep -q '^set_tf ms' "$out/splat.stats" && bad "--method splat --stats: prints the hierarchy's set_tf ms"
    "$qvr" render --demo ml41 --method hsplat --lod-error 4 --size 40x30 --azimuth 30 --elevation 20 \
        -o "$out/hsplat.png" --stats >"$out/hsplat.stats" 2>"$out/hsplat.err" ||
        bad "qvr render --method hsplat --lod-error 4: $(cat "$out/hsplat.err")"
    [ "$(png_size "$out/hsplat.png")" = 40x30 ] || bad "--method hsplat: the PNG is $(png_size "$out/hsplat.png"), expected 40x30"
    [ "$(stat_of splats "$out/hsplat.stats")" -gt 0 ] 2>/dev/null || bad "--method hsplat --stats: splats not > 0: $(cat "$out/hsplat.stats")"
    for key in 'nodes_visited [0-9]+' 'set_tf ms [0-9.]+' 'mem_required [1-9][0-9]*' 'pyramid_bytes [1-9][0-9]*'; do
        grep -Eq "^$key$" "$out/hsplat.stats" || bad "--method hsplat --stats: no '$key' line: $(cat "$out/hsplat.stats")"
    done
    "$qvr" render --demo ml41 --method hsplat --lod-error 4 --size 40x30 --stats-json >"$out/hsplat.json" 2>&1
    for key in '"splats":[1-9][0-9]*' '"nodes_visited":[0-9]+' '"sheets":[0-9]+' '"set_tf_ms":[0-9.]+' \
        '"mem_required":[1-9][0-9]*' '"pyramid_bytes":[1-9][0-9]*'; do
        grep -Eq "$key" "$out/hsplat.json" || bad "--method hsplat --stats-json: no $key in $(cat "$out/hsplat.json")"
    done
    # the ray caster's statistics do not grow the splatting lines
    "$qvr" render --demo ml41 --size 16x16 --stats | grep -Eq '^(splats|bands|set_tf ms) ' &&
        bad "--method raycast --stats prints splatting lines"
    "$qvr" render --demo ml41 --size 16x16 --stats-json | grep -q '"splats"' &&
        bad "--method raycast --stats-json prints splatting keys"
    checks=$((checks + 4))
    # at --lod-error 0 the hierarchy draws exactly the flat splatter's image (issue 11)
    "$qvr" render --demo blobs --method splat --size 33x27 --perspective -o "$out/flat.png" --raw16 "$out/flat.rgba" 2>/dev/null &&
        "$qvr" render --demo blobs --method hsplat --size 33x27 --perspective -o "$out/hier0.png" --raw16 "$out/hier0.rgba" 2>/dev/null &&
        cmp -s "$out/flat.rgba" "$out/hier0.rgba" || bad "--method hsplat (--lod-error 0) differs from --method splat"
    # bands: more passes, the same bytes
    "$qvr" render --demo blobs --method splat --size 33x27 --perspective --splat-rows 7 --threads 1 --strip-rows 27 --stats \
        --raw16 "$out/band7.rgba" >"$out/band7.stats" 2>&1 && cmp -s "$out/flat.rgba" "$out/band7.rgba" ||
        bad "--splat-rows 7 differs from one pass: $(head -1 "$out/band7.stats")"
    [ "$(stat_of bands "$out/band7.stats")" = 4 ] || bad "--splat-rows 7 on 27 rows in one chunk: bands $(stat_of bands "$out/band7.stats"), expected 4"
    checks=$((checks + 3))
    # the options that apply to the splatters are taken (exit 0, an image), and change the image
    for opts in "--order b2f --kernel cone --kernel-radius 2.5" "--ert 0.5 --unit-distance 2 --fov 50" \
        "--format rgb565 --dither --strip-rows 3 --splat-rows 5" "--tf mri --kernel-radius 0.5"; do
        # shellcheck disable=SC2086
        "$qvr" render --demo blobs --method splat --size 33x27 --perspective $opts -o "$out/opt.png" 2>"$out/opt.err" ||
            bad "--method splat $opts refused: $(cat "$out/opt.err")"
        checks=$((checks + 1))
    done
    "$qvr" render --demo blobs --method splat --size 33x27 --kernel cone --raw16 "$out/cone.rgba" 2>/dev/null
    "$qvr" render --demo blobs --method splat --size 33x27 --raw16 "$out/gauss.rgba" 2>/dev/null
    cmp -s "$out/cone.rgba" "$out/gauss.rgba" && bad "--kernel cone gives the image of --kernel gauss"
    "$qvr" render --demo ml41 --method hsplat --size 33x27 --lod-error 40 --threads 1 --stats --raw16 "$out/lod40.rgba" >"$out/lod40.stats" 2>&1
    "$qvr" render --demo ml41 --method hsplat --size 33x27 --threads 1 --stats --raw16 "$out/lod0.rgba" >"$out/lod0.stats" 2>&1
    [ "$(stat_of splats "$out/lod40.stats")" -lt "$(stat_of splats "$out/lod0.stats")" ] 2>/dev/null ||
        bad "--lod-error 40 does not draw fewer splats than 0: $(stat_of splats "$out/lod40.stats") vs $(stat_of splats "$out/lod0.stats")"
    checks=$((checks + 2))
    # qvr stream takes the same options (and rebuilds the pyramid for each TF of a sweep)
    mkdir -p "$out/stream-hsplat"
    "$qvr" stream --demo blobs --method hsplat --lod-error 4 --kernel cone --size 24x18 --frames 3 \
        --animate tf-sweep --threads 2 --dump-dir "$out/stream-hsplat" >"$out/stream-hsplat.log" 2>&1 ||
        bad "qvr stream --method hsplat: $(head -1 "$out/stream-hsplat.log")"
    [ "$(ls "$out/stream-hsplat" | wc -l)" -eq 3 ] || bad "qvr stream --method hsplat --frames 3 wrote $(ls "$out/stream-hsplat" | wc -l) frames"
    checks=$((checks + 1))
    # the image does not depend on the thread count (section 1's rule) for the splatters either
    same_for_threads "splat-cone" --demo ml41 --method splat --kernel cone --size 45x37 --strip-rows 5
    same_for_threads "hsplat-lod" --demo blobs --method hsplat --lod-error 8 --lod-pixels 2 --size 45x37 --perspective --fov 40
    n_splat_runs=$((n_splat_runs + 2))
fi

# ---- 5. shading, scattering, 2D TFs and Sabella's exposure (issue 12) -------------------------
# 5a. every refusal: exit 2, one line with the expected text, existing outputs untouched, nothing
#     written (splat_refused above). A 2D TF file for the options that need one:
cat >"$out/bone.tf2d" <<'TF2D'
qvr-tf2d 1
gmag-max 60
iso 120 1.5 0.9 0.8 0.7 0.6
TF2D
n_shade_refusals=0
for cmd in render reference stream; do
    # a lighting option without the model that uses it
    splat_refused "--ambient applies only with --shade (a Blinn-Phong term; nothing is lit without it)" $cmd --ambient 0.3
    splat_refused "--diffuse applies only with --shade" $cmd --diffuse 0.5
    splat_refused "--specular applies only with --shade (a Blinn-Phong term; unshaded --scatter" $cmd --scatter --specular 0.5
    splat_refused "--shininess applies only with --shade" $cmd --scatter --shininess 20
    splat_refused "--light applies only with --shade or --scatter" $cmd --light 30,20
    splat_refused "--light2 applies only with --shade or --scatter" $cmd --light2 30,20,world
    splat_refused "--gradient applies only with --shade, --tf2d or --iso" $cmd --gradient sobel
    splat_refused "--normals applies only with --shade, --tf2d or --iso" $cmd --scatter --normals precomputed
    splat_refused "--albedo applies only with --scatter" $cmd --shade --albedo 0.5
    splat_refused "--light-grid applies only with --scatter" $cmd --shade --light-grid 2
    splat_refused "--iso-width applies only with --iso" $cmd --iso-width 2
    splat_refused "--gmag-max applies only with --iso" $cmd --tf2d "$out/bone.tf2d" --gmag-max 20
    # the models are the emission-absorption ray caster's
    splat_refused "--shade does not apply to --method sabella" $cmd --method sabella --shade
    splat_refused "--scatter does not apply to --method mip" $cmd --method mip --scatter
    splat_refused "--shade does not apply to --method splat, which splats voxels in object order and casts no rays (it applies to --method raycast)" $cmd --method splat --shade
    splat_refused "--scatter does not apply to --method hsplat" $cmd --method hsplat --scatter
    splat_refused "--tf2d does not apply to --method mip" $cmd --method mip --tf2d "$out/bone.tf2d"
    splat_refused "--iso does not apply to --method sabella" $cmd --method sabella --iso 100
    splat_refused "--iso does not apply to --method splat" $cmd --method splat --iso 100
    splat_refused "--ambient does not apply to --method mip" $cmd --method mip --ambient 0.2
    # 2D TFs: not pre-integrated, not both, and no 1D TF beside a table
    splat_refused "give either --tf2d or --iso, not both" $cmd --tf2d "$out/bone.tf2d" --iso 100
    splat_refused "--tf does not apply with --tf2d" $cmd --tf mri --tf2d "$out/bone.tf2d"
    # Sabella's exposure
    splat_refused "--exposure does not apply to --method raycast, which ignores it (it applies to --method sabella)" $cmd --exposure 2
    splat_refused "--exposure 2000: expected a number in [1/1024, 1024]" $cmd --method sabella --exposure 2000
    splat_refused "--exposure 0.0001: expected a number in [1/1024, 1024]" $cmd --method sabella --exposure 0.0001
    # ranges
    splat_refused "--ambient 1.5: expected a number in [0, 1]" $cmd --shade --ambient 1.5
    splat_refused "--diffuse -0.1: expected a number in [0, 1]" $cmd --shade --diffuse -0.1
    splat_refused "--specular x: expected a number in [0, 1]" $cmd --shade --specular x
    splat_refused "--shininess 0.5: expected a number in [1, 128]" $cmd --shade --shininess 0.5
    splat_refused "--shininess 129: expected a number in [1, 128]" $cmd --shade --shininess 129
    splat_refused "--albedo 1.01: expected a number in [0, 1]" $cmd --scatter --albedo 1.01
    splat_refused "--light-grid 4: expected an integer in 0..3" $cmd --scatter --light-grid 4
    splat_refused "--light 30,91: expected AZ,EL or AZ,EL,world (AZ in [-32767, 32767], EL in [-90, 90] degrees)" $cmd --shade --light 30,91
    splat_refused "--light 30: expected AZ,EL or AZ,EL,world" $cmd --shade --light 30
    splat_refused "--light 30,20,camera: expected AZ,EL or AZ,EL,world" $cmd --shade --light 30,20,camera
    splat_refused "--light2 1,2,world,x: expected AZ,EL or AZ,EL,world" $cmd --scatter --light2 1,2,world,x
    splat_refused "--gradient prewitt: expected one of central, sobel" $cmd --shade --gradient prewitt
    splat_refused "--normals cached: expected one of on-the-fly, precomputed" $cmd --shade --normals cached
    splat_refused "--iso 300: above the u8 volume's range 0..255" $cmd --iso 300
    splat_refused "--iso 100,50: expected 1..16 values, each in the voxel range (0..255 u8, 0..65535 u16), increasing; 50 follows 100" $cmd --iso 100,50
    splat_refused "--iso 1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17: more than 16 values" $cmd --iso 1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17
    splat_refused "--iso -1: expected 1..16 values" $cmd --iso -1
    splat_refused "--iso 10,: expected 1..16 values" $cmd --iso 10,
    splat_refused "--iso-width 0: expected a number in [1/16, 64]" $cmd --iso 100 --iso-width 0
    splat_refused "--iso-width 65: expected a number in [1/16, 64]" $cmd --iso 100 --iso-width 65
    splat_refused "--gmag-max 0: expected a number in (0, 65536]" $cmd --iso 100 --gmag-max 0
    splat_refused "--gmag-max 0.001: quantises to 0 (UQ24.8); use at least 1/256" $cmd --iso 100 --gmag-max 0.001
    splat_refused "--shade is given twice; give it once" $cmd --shade --shade
    splat_refused "--shade takes no value" $cmd --shade=1
    n_shade_refusals=$((n_shade_refusals + 49))
done
for cmd in render reference; do
    splat_refused "--tf2d does not apply to --integrate preint, which pre-integrates the 1D TF between samples (it applies to --integrate uniform and cell)" $cmd --integrate preint --tf2d "$out/bone.tf2d"
    n_shade_refusals=$((n_shade_refusals + 1))
done
splat_refused "--iso does not apply to --integrate preint" render --integrate preint --iso 100
splat_refused "--iso does not apply to --integrate preint" stream --integrate preint --iso 100
splat_refused "--animate tf-sweep slides the 1D TF, which a 2D TF (--tf2d, --iso) replaces" stream --iso 100 --animate tf-sweep
n_shade_refusals=$((n_shade_refusals + 3))
# an output may not overwrite the --tf2d file
cp "$out/bone.tf2d" "$out/keep.tf2d"
"$qvr" render --demo blobs --size 16x16 --tf2d "$out/keep.tf2d" -o "$out/keep.tf2d" >/dev/null 2>"$out/keep.err"
rc=$?
[ $rc -eq 2 ] && [ "$(wc -l <"$out/keep.err")" -eq 1 ] && cmp -s "$out/bone.tf2d" "$out/keep.tf2d" &&
    grep -qF -- "--tf2d $out/keep.tf2d name the same file" "$out/keep.err" ||
    bad "-o onto the --tf2d file: exit $rc, $(cat "$out/keep.err")"
checks=$((checks + 1))

# 5b. the help lists every new option with its range and default
for cmd in render reference stream; do
    "$qvr" help $cmd | awk '/^                         /{sub(/^ +/, " "); printf "%s", $0; next}
        NR > 1 {print ""} {printf "%s", $0} END {print ""}' >"$out/help-$cmd.txt"
    for want in '^  --shade ' '^  --scatter ' '^  --light AZ,EL\[,world\] .*EL in \[-90, 90\]' \
        '^  --light2 AZ,EL\[,world\] ' '^  --ambient A .*\[0, 1\] \(default 0\.1\)' \
        '^  --diffuse D .*\(default 0\.9\)' '^  --specular S .*\(default 0\.2\)' \
        '^  --shininess N .*\[1, 128\] \(default 10\)' '^  --gradient G .*central, sobel' \
        '^  --normals N .*on-the-fly, precomputed' '^  --albedo A .*\(default 0\.9\)' \
        '^  --light-grid L .*0\.\.3 \(default 0\)' '^  --tf2d FILE ' '^  --iso V\[,V\.\.\.\] ' \
        '^  --iso-width R .*\[1/16, 64\] \(default 1' '^  --gmag-max G ' \
        '^  --exposure E .*\[1/1024, 1024\] \(default tau' '^  --tau T .*\(default ln 10 / G, G the 99th percentile'; do
        grep -Eq -- "$want" "$out/help-$cmd.txt" || bad "qvr help $cmd: no line matching '$want'"
        checks=$((checks + 1))
    done
done

# 5c. the options that apply are accepted and the core renders with them. Before the core has
#     shading (src/qvr_shade.c), qvr_init refuses it with QVR_ERR_PARAM ("... or feature not
#     built"): only that refusal of the first run is a skip.
n_shade_runs=0
"$qvr" render --demo ml41 --shade --size 40x30 -o "$out/shade.png" --raw16 "$out/shade.rgba" --stats \
    >"$out/shade.stats" 2>"$out/shade.err"
rc=$?
if [ $rc -ne 0 ] && grep -q 'feature not built' "$out/shade.err"; then
    echo "test-host: SKIP the shaded renders: the core does not build --shade yet ($(cat "$out/shade.err"))"
else
    n_shade_runs=1
    checks=$((checks + 1))
    [ $rc -eq 0 ] || bad "qvr render --demo ml41 --shade: exit $rc: $(cat "$out/shade.err")"
    [ "$(png_size "$out/shade.png")" = 40x30 ] || bad "--shade: the PNG is $(png_size "$out/shade.png"), expected 40x30"
    [ "$(stat_of gradients "$out/shade.stats")" -gt 0 ] 2>/dev/null || bad "--shade --stats: gradients not > 0: $(cat "$out/shade.stats")"
    [ "$(stat_of shadow_samples "$out/shade.stats")" = 0 ] || bad "--shade without --scatter: shadow_samples not 0: $(cat "$out/shade.stats")"
    "$qvr" render --demo ml41 --size 40x30 --raw16 "$out/flat.rgba" 2>/dev/null
    cmp -s "$out/shade.rgba" "$out/flat.rgba" && bad "--shade gives the unshaded image"
    # no gradient is touched without a model that needs one, and the counters stay out of --stats
    "$qvr" render --demo ml41 --size 16x16 --stats | grep -Eq '^(gradients|shadow_samples) ' &&
        bad "an unshaded --stats prints the gradient counters"
    "$qvr" render --demo ml41 --size 16x16 --stats-json | grep -q '"gradients"' &&
        bad "an unshaded --stats-json prints the gradient counters"
    "$qvr" render --demo ml41 --shade --size 16x16 --stats-json >"$out/shade.json" 2>&1
    grep -Eq '"gradients":[1-9][0-9]*,"shadow_samples":0,' "$out/shade.json" || bad "--shade --stats-json: $(cat "$out/shade.json")"
    "$qvr" render --demo blobs --scatter --size 24x20 --stats -o "$out/scatter.png" >"$out/scatter.stats" 2>&1 ||
        bad "--scatter: $(head -1 "$out/scatter.stats")"
    [ "$(stat_of shadow_samples "$out/scatter.stats")" -gt 0 ] 2>/dev/null || bad "--scatter --stats: shadow_samples not > 0: $(cat "$out/scatter.stats")"
    checks=$((checks + 6))
    # every option in a form it accepts, on render, reference (tiny images: exact integrals are
    # slow) and stream
    for opts in "--shade --light 30,20 --ambient 0.2 --diffuse 0.7 --specular 0.5 --shininess 40" \
        "--shade --light2 -60,10,world --gradient sobel --normals precomputed" \
        "--shade --light 10,-20,world --light2 0,90 --specular 0 --shininess 1" \
        "--scatter --albedo 1 --light-grid 0 --light 45,30,world" \
        "--scatter --shade --albedo 0.5 --light-grid 3 --light2 20,20" \
        "--tf2d $out/bone.tf2d" "--tf2d $out/bone.tf2d --shade --gradient sobel" \
        "--iso 100 --tf ct-bone" "--iso 60,140 --iso-width 2 --gmag-max 40 --normals precomputed" \
        "--iso 128 --integrate cell --shade"; do
        # shellcheck disable=SC2086
        "$qvr" render --demo ml41 --size 24x20 $opts -o "$out/opt.png" 2>"$out/opt.err" ||
            bad "qvr render $opts: $(cat "$out/opt.err")"
        # shellcheck disable=SC2086
        "$qvr" reference --demo ml41 --size 6x5 $opts -o "$out/opt-ref.png" 2>"$out/opt.err" ||
            bad "qvr reference $opts: $(cat "$out/opt.err")"
        rm -rf "$out/stream-opt"; mkdir -p "$out/stream-opt"
        # shellcheck disable=SC2086
        "$qvr" stream --demo ml41 --size 16x12 --frames 2 --dump-dir "$out/stream-opt" $opts \
            >"$out/stream-opt.log" 2>&1 || bad "qvr stream $opts: $(head -1 "$out/stream-opt.log")"
        checks=$((checks + 3))
        n_shade_runs=$((n_shade_runs + 3))
    done
    # qvr reference --shade and --scatter on a tiny image: a lit picture, not the unlit one
    for m in --shade --scatter; do
        "$qvr" reference --demo ml41 --size 8x6 --azimuth 30 $m --raw16 "$out/ref$m.rgba" 2>"$out/ref.err" ||
            bad "qvr reference $m: $(cat "$out/ref.err")"
        checks=$((checks + 1))
    done
    "$qvr" reference --demo ml41 --size 8x6 --azimuth 30 --raw16 "$out/ref-flat.rgba" 2>/dev/null
    cmp -s "$out/ref--shade.rgba" "$out/ref-flat.rgba" && bad "qvr reference --shade gives the unshaded image"
    cmp -s "$out/ref--scatter.rgba" "$out/ref-flat.rgba" && bad "qvr reference --scatter gives the unscattered image"
    # an orbit with a camera light makes the light grid per frame; the frames are the same for any
    # thread count (section 1's rule)
    for t in 1 2; do
        rm -rf "$out/stream-scatter-t$t"; mkdir -p "$out/stream-scatter-t$t"
        "$qvr" stream --demo blobs --scatter --shade --size 24x18 --frames 3 --threads $t \
            --dump-dir "$out/stream-scatter-t$t" >/dev/null 2>&1 || bad "qvr stream --scatter --threads $t failed"
    done
    diff -r "$out/stream-scatter-t1" "$out/stream-scatter-t2" >/dev/null || bad "qvr stream --scatter: --threads 2 differs"
    cmp -s "$out/stream-scatter-t1/frame-0000.yuyv" "$out/stream-scatter-t1/frame-0001.yuyv" &&
        bad "qvr stream --scatter --animate orbit: frames 0 and 1 are the same"
    same_for_threads "shade-sobel" --demo blobs --shade --gradient sobel --size 45x37 --strip-rows 5
    same_for_threads "scatter-world" --demo ml41 --scatter --light 30,40,world --size 45x37 --perspective
    checks=$((checks + 4))
    n_shade_runs=$((n_shade_runs + 6))
fi

# 5d. Sabella at the defaults gives a readable picture (issue 12: solid white before): fewer
#     than 3 % of the covered pixels at 255, and the mean of the covered pixels between 20 and
#     235. The defaults (tau = ln 10 / the 99th percentile of the column integrals, exposure =
#     tau) give 0 % at 255 and means 63..163 on the demos and bench volumes (README); the
#     bounds leave a margin for other views and sizes.
sabella_stats() { # raw16 file -> "covered saturated mean" (covered: alpha >= 1/255)
    od -An -v -tu2 -w8 "$1" | awk '{ if ($4 >= 257) { n++; v = int(($1 * 255 + 32767) / 65535); s += v; if (v >= 255) sat++ } }
        END { printf "%d %d %.1f", n, sat, n ? s / n : 0 }'
}
n_sabella=0
for demo in ml41 ml128 blobs blobs16; do
    if ! "$qvr" render --demo $demo --method sabella --size 64x64 --azimuth 30 --elevation 20 \
            --raw16 "$out/sab-$demo.rgba" 2>"$out/sab.err"; then
        bad "--method sabella --demo $demo: $(cat "$out/sab.err")"; continue
    fi
    read -r n sat mean <<<"$(sabella_stats "$out/sab-$demo.rgba")"
    checks=$((checks + 1))
    n_sabella=$((n_sabella + 1))
    [ "$n" -gt 0 ] && [ $((sat * 100)) -lt $((3 * n)) ] &&
        awk -v m="$mean" 'BEGIN { exit !(m >= 20 && m <= 235) }' ||
        bad "--method sabella --demo $demo at the defaults: $sat of $n covered pixels at 255, mean $mean"
done
# the exposure scales the grey: 4 x tau brightens the picture of exposure = tau (the default)
"$qvr" render --demo ml41 --method sabella --size 32x32 --tau 0.05 --raw16 "$out/sab-e1.rgba" 2>/dev/null
"$qvr" render --demo ml41 --method sabella --size 32x32 --tau 0.05 --exposure 0.2 --raw16 "$out/sab-e4.rgba" 2>/dev/null
read -r _ _ mean1 <<<"$(sabella_stats "$out/sab-e1.rgba")"
read -r _ _ mean4 <<<"$(sabella_stats "$out/sab-e4.rgba")"
awk -v a="$mean1" -v b="$mean4" 'BEGIN { exit !(b > a + 10) }' ||
    bad "--exposure 4 tau does not brighten Sabella's picture (mean $mean1 -> $mean4)"
checks=$((checks + 1))

if [ $fail -ne 0 ]; then echo "test-host: FAIL (outputs in $out)"; exit 1; fi
echo "test-host: passed ($checks checks: thread-count invariance on $((n_scenes + 2)) scenes and a stream, --repeat keys, refusals; splatting: $n_splat_refusals refusals, help, the reference of a splatting scene, $n_splat_runs splatting render groups; shading: $n_shade_refusals refusals, $n_shade_runs renders; Sabella's defaults on $n_sabella demos)"
