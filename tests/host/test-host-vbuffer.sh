#!/usr/bin/env bash
# tests/host/test-host-vbuffer.sh QVR OUTDIR - the V-buffer in the host program (issue 14; make
# test-host, and make SAN=1 test-host on the sanitizer build):
#  1. its defining property: `qvr render --method vbuffer OPTS` writes the same bytes as `qvr
#     render --method raycast --integrate cell OPTS` (the -o PNG and the --raw16 RGBA16 file,
#     compared with cmp), over the demo volumes ml41, blobs (u8), blobs16 (u16), ml128 and the
#     real MRI head brainsmall; orthographic and perspective views (oblique, axis-aligned, the eye
#     inside the volume), front to back and back to front, --ert default, 0.5 and 1 (never
#     early), --no-leap, rgb888, rgb565 with and without --dither, gray8 and RGBA16, a
#     background, --unit-distance, --strip-rows, --threads 1 and 2, --vbuffer-rows 1, 3, 7, the
#     height and none (a worker's whole rows), image sizes down to 1x1;
#  2. its --stats-json: pixel_tests, fallback_rays and bands are there (and not in the ray
#     caster's), and sane against the ray caster's counters for the same scene (below);
#     the text --stats names what each counter means for the V-buffer; with --vbuffer-rows the
#     counters are the same for --threads 1 and 2 (render_pool.c aligns the chunks to bands);
#  3. qvr stream --dump-dir: the V-buffer's frames are the cell-scheme ray caster's;
#  4. qvr reference of a vbuffer scene is the reference of the raycast --integrate cell scene
#     (the exact emission-absorption integral; --vbuffer-rows, --order, --no-leap change nothing);
#  5. refusals (--integrate uniform|preint, --step, shading, scattering, 2D TFs, Sabella,
#     splatting and refinement options, bad --vbuffer-rows, --vbuffer-rows with another method):
#     exit status 2, one line on stderr naming the option, nothing on stdout, an existing
#     output untouched and no new file (render, reference, stream).
# Environment: QVR_BRAINSMALL=path (default build/data/brainsmall.den; absent and not asked for:
# its scenes are skipped with a line).
set -uo pipefail
qvr=${1:?usage: test-host-vbuffer.sh QVR OUTDIR}
out=${2:?usage: test-host-vbuffer.sh QVR OUTDIR}
rm -rf "$out"
mkdir -p "$out"
fail=0
checks=0
bad() { echo "test-host-vbuffer: FAIL: $*"; fail=1; }

brain_path=${QVR_BRAINSMALL:-build/data/brainsmall.den}
brain=()
if [ -f "$brain_path" ]; then
    # shellcheck disable=SC2054 # the commas are the option's, not array separators
    brain=(--volume "$brain_path" --dims 128,128,84 --type u8 --offset 62 --tf mri)
elif [ -n "${QVR_BRAINSMALL:-}" ]; then
    bad "QVR_BRAINSMALL=$QVR_BRAINSMALL is missing: run tests/data/fetch-brainsmall.sh"
else
    echo "test-host-vbuffer: brainsmall: $brain_path not found (tests/data/fetch-brainsmall.sh): its scenes skipped"
fi

json_of() { # key, JSON file -> the integer value ("" if absent)
    grep -o "\"$1\":[0-9]*" "$2" | head -1 | cut -d: -f2
}

# ---- 1, 2. the V-buffer's image is the cell-scheme ray caster's ----------------------------------
# same NAME "VBUFFER-ONLY WORDS" SCENE WORDS...: renders the scene with both methods (-o PNG in the
# scene's --format, --raw16, --stats-json), requires the same bytes, then checks the V-buffer's
# counters against the ray caster's and the options given.
n_same=0
same() {
    local name=$1 vb=()
    read -r -a vb <<<"$2"
    shift 2
    local d="$out/same/$name"
    mkdir -p "$d"
    local -a vcmd=(render --method vbuffer "${vb[@]}" "$@")
    local -a rcmd=(render --method raycast --integrate cell "$@")
    if ! "$qvr" "${vcmd[@]}" -o "$d/v.png" --raw16 "$d/v.rgba" --stats-json >"$d/v.json" 2>"$d/v.err"; then
        bad "$name: qvr ${vcmd[*]} failed: $(head -1 "$d/v.err")"; return
    fi
    if ! "$qvr" "${rcmd[@]}" -o "$d/r.png" --raw16 "$d/r.rgba" --stats-json >"$d/r.json" 2>"$d/r.err"; then
        bad "$name: qvr ${rcmd[*]} failed: $(head -1 "$d/r.err")"; return
    fi
    n_same=$((n_same + 1))
    checks=$((checks + 2))
    # a difference is a core bug: the line gives the command lines to reproduce it
    cmp -s "$d/v.png" "$d/r.png" ||
        bad "$name: the PNG differs: qvr ${vcmd[*]} -o v.png  against  qvr ${rcmd[*]} -o r.png"
    cmp -s "$d/v.rgba" "$d/r.rgba" ||
        bad "$name: the raw16 image differs: qvr ${vcmd[*]} --raw16 v.rgba  against  qvr ${rcmd[*]} --raw16 r.rgba"

    # the options given, for the counters' expectations
    local w=61 h=47 threads="" rows="" persp=0 leap=1 early=1 a prev=""
    for a in "$@" "${vb[@]}"; do
        case $prev in
            --size) w=${a%x*}; h=${a#*x} ;;
            --threads) threads=$a ;;
            --vbuffer-rows) rows=$a ;;
            --ert) [ "$a" = 1 ] && early=0 ;;
            --order) [ "$a" = b2f ] && early=0 ;;
        esac
        case $a in
            --perspective) persp=1 ;;
            --no-leap) leap=0 ;;
        esac
        prev=$a
    done
    local key v r
    checks=$((checks + 1))
    for key in pixel_tests fallback_rays bands samples cells_visited rays_cast; do
        [ -n "$(json_of $key "$d/v.json")" ] || bad "$name: --stats-json has no $key: $(cat "$d/v.json")"
    done
    for key in pixel_tests fallback_rays; do
        [ -z "$(json_of $key "$d/r.json")" ] || bad "$name: the ray caster's --stats-json has the V-buffer's $key"
    done
    local samples tests cells fallback bands_n
    samples=$(json_of samples "$d/v.json")
    tests=$(json_of pixel_tests "$d/v.json")
    cells=$(json_of cells_visited "$d/v.json")
    fallback=$(json_of fallback_rays "$d/v.json")
    bands_n=$(json_of bands "$d/v.json")
    [ "${samples:-0}" -gt 0 ] || bad "$name: samples (pixel-segments integrated) is ${samples:-absent}: every scene here draws something"
    [ "${cells:-0}" -gt 0 ] || bad "$name: cells_visited (cells projected) is ${cells:-absent}"
    # a pixel-segment is integrated only for a (cell, pixel) pair that was examined
    [ "${tests:-0}" -ge "${samples:-1}" ] || bad "$name: pixel_tests $tests < samples $samples"
    # every pixel's ray is set up the same way (a fallback ray is cast as a ray, and counted)
    for key in rays_cast pixels_skipped rays_terminated_early; do
        v=$(json_of $key "$d/v.json")
        r=$(json_of $key "$d/r.json")
        [ "$v" = "$r" ] || bad "$name: $key $v, the ray caster's $r: qvr ${vcmd[*]} --stats-json"
    done
    # the same segments, in another order; the ray caster also counts zero-length segments
    # (a ray through a cell's edge or corner, which add nothing), so only at most as many
    r=$(json_of samples "$d/r.json")
    [ "${samples:-0}" -le "${r:-0}" ] || bad "$name: samples $samples, above the ray caster's $r"
    # orthographic rays all follow the cell order; perspective rays fall back only where they
    # graze one of the three axis planes through the eye, each of which projects to a line across
    # the image: at most W + H pixels per plane
    if [ $persp = 0 ]; then
        [ "$fallback" = 0 ] || bad "$name: fallback_rays $fallback in an orthographic view"
    else
        [ "${fallback:-0}" -le $((3 * (w + h))) ] || bad "$name: fallback_rays $fallback > 3 (W + H)"
    fi
    [ $leap = 1 ] || [ "$(json_of blocks_leapt "$d/v.json")" = 0 ] ||
        bad "$name: --no-leap, yet blocks_leapt $(json_of blocks_leapt "$d/v.json")"
    [ $early = 1 ] || [ "$(json_of rays_terminated_early "$d/v.json")" = 0 ] ||
        bad "$name: --ert 1 or b2f never stops early, yet rays_terminated_early $(json_of rays_terminated_early "$d/v.json")"
    # one worker: one chunk of the whole height, cut into bands of --vbuffer-rows
    if [ "$threads" = 1 ]; then
        local want=1
        [ -n "$rows" ] && want=$(((h + rows - 1) / rows))
        [ "$bands_n" = "$want" ] || bad "$name: bands $bands_n, expected $want (H $h, --vbuffer-rows ${rows:-none}, one worker)"
    fi
}

# the volumes: name, scene words (into sw), a distance inside the volume (world units: below its
# bounding radius R, ml41 R = 34.6, blobs 55.4, ml128 110, brainsmall 98.3)
scenes=(ml41 blobs blobs16)
set_scene() {
    case $1 in
        ml41) sw=(--demo ml41) ;;
        blobs) sw=(--demo blobs --tf gray-ramp) ;;
        blobs16) sw=(--demo blobs16) ;;
        brain) sw=("${brain[@]}") ;;
    esac
}
declare -A inside=([ml41]=12 [blobs]=20 [blobs16]=25 [brain]=30)
[ ${#brain[@]} -gt 0 ] && scenes+=(brain)
views=("ortho:--azimuth 30 --elevation 20"
       "axis:--azimuth 0 --elevation 0"
       "top:--azimuth 90 --elevation 90"
       "persp:--perspective --fov 40 --azimuth -50 --elevation 35"
       "persp-axis:--perspective --azimuth 0 --elevation 0")
for sc in "${scenes[@]}"; do
    set_scene "$sc"
    for vw in "${views[@]}"; do
        vn=${vw%%:*}
        read -r -a vo <<<"${vw#*:}"
        same "$sc-$vn-f2b" "" "${sw[@]}" "${vo[@]}" --size 61x47 --threads 1
        same "$sc-$vn-b2f-rows7-t2-565d" "--vbuffer-rows 7" "${sw[@]}" "${vo[@]}" --size 61x47 \
            --order b2f --threads 2 --format rgb565 --dither
    done
    same "$sc-ert1-rows1-gray8" "--vbuffer-rows 1" "${sw[@]}" --azimuth 30 --elevation 20 --size 61x47 \
        --ert 1 --format gray8 --threads 1
    same "$sc-ert05-noleap-t2-strips" "" "${sw[@]}" --perspective --azimuth 200 --elevation -25 \
        --size 61x47 --ert 0.5 --no-leap --threads 2 --strip-rows 5
    same "$sc-b2f-noleap-rowsH-565" "--vbuffer-rows 47" "${sw[@]}" --azimuth 120 --elevation 10 \
        --size 61x47 --order b2f --no-leap --format rgb565 --threads 1
    same "$sc-bg-unit-rows3-t2" "--vbuffer-rows 3" "${sw[@]}" --perspective --fov 60 --azimuth 75 \
        --elevation 50 --size 61x47 --background 0.2,0.4,0.6 --unit-distance 2.5 --threads 2
    same "$sc-eye-inside" "" "${sw[@]}" --perspective --fov 70 --distance "${inside[$sc]}" \
        --azimuth 10 --elevation 5 --size 41x31 --threads 1
    same "$sc-eye-inside-b2f-rows7" "--vbuffer-rows 7" "${sw[@]}" --perspective --fov 70 \
        --distance "${inside[$sc]}" --azimuth 10 --elevation 5 --size 41x31 --order b2f --threads 2
done
# sizes: one pixel, one row, a tall thin image in bands, a larger image and volume
same "ml41-1x1" "" --demo ml41 --size 1x1 --azimuth 30 --elevation 20 --threads 1
same "ml41-1x1-persp-rows1" "--vbuffer-rows 1" --demo ml41 --size 1x1 --perspective --threads 2
# (one row of the default view height, the volume's diameter, is one pixel of it: a view height
# of 1.2 world units makes the row a strip through the middle of ml41, 69 units across)
same "ml41-64x1" "" --demo ml41 --size 64x1 --view-height 1.2 --azimuth 10 --elevation 40 --threads 2
same "blobs16-5x200-rows7-t2" "--vbuffer-rows 7" --demo blobs16 --size 5x200 --azimuth 33 \
    --elevation -12 --threads 2 --format gray8
same "ml128-160x120-t2" "" --demo ml128 --size 160x120 --azimuth 25 --elevation 30 --threads 2
same "ml128-persp-b2f-rows16" "--vbuffer-rows 16" --demo ml128 --size 120x90 --perspective --fov 50 \
    --azimuth -140 --elevation 15 --order b2f --threads 2 --format rgb565 --dither

# the text --stats names what each counter means for the V-buffer
"$qvr" render --demo ml41 --method vbuffer --size 32x24 --threads 1 --stats >"$out/stats.txt" 2>&1 ||
    bad "qvr render --method vbuffer --stats: $(head -1 "$out/stats.txt")"
for line in '^samples [0-9]+ \(pixel-segments integrated\)$' '^cells_visited [0-9]+ \(cells projected\)$' \
    '^pixel_tests [0-9]+ \(\(cell, pixel\) pairs examined\)$' '^fallback_rays [0-9]+ \(' '^bands 1 \(' \
    '^rays_cast [0-9]+ \(' '^blocks_leapt [0-9]+ \(' '^rays_terminated_early [0-9]+ \(' '^threads 1$'; do
    checks=$((checks + 1))
    grep -Eq "$line" "$out/stats.txt" || bad "--method vbuffer --stats: no line /$line/: $(tr '\n' '|' <"$out/stats.txt")"
done
# ... and the ray caster's text is as before
"$qvr" render --demo ml41 --integrate cell --size 32x24 --stats >"$out/stats-rc.txt" 2>&1
grep -Eq '^(pixel_tests|fallback_rays|bands) |\(cells projected\)' "$out/stats-rc.txt" &&
    bad "--method raycast --stats prints the V-buffer's lines: $(tr '\n' '|' <"$out/stats-rc.txt")"
checks=$((checks + 1))

# with --vbuffer-rows the bands do not depend on the workers: neither do the counters
for rows in 1 7 16; do
    for t in 1 2; do
        "$qvr" render --demo ml41 --method vbuffer --size 50x40 --perspective --azimuth 40 --elevation 25 \
            --vbuffer-rows $rows --threads $t --stats-json >"$out/bands-$rows-t$t.json" 2>&1 ||
            bad "--vbuffer-rows $rows --threads $t: $(head -1 "$out/bands-$rows-t$t.json")"
    done
    checks=$((checks + 1))
    # the counters, without threads and the times
    a=$(sed 's/,"threads".*//' "$out/bands-$rows-t1.json")
    b=$(sed 's/,"threads".*//' "$out/bands-$rows-t2.json")
    [ -n "$a" ] && [ "$a" = "$b" ] || bad "--vbuffer-rows $rows: counters differ between --threads 1 ($a) and 2 ($b)"
    [ "$(json_of bands "$out/bands-$rows-t1.json")" = $(((40 + rows - 1) / rows)) ] ||
        bad "--vbuffer-rows $rows: bands $(json_of bands "$out/bands-$rows-t1.json"), expected $(((40 + rows - 1) / rows))"
done

# ---- 3. qvr stream: the same frames ----------------------------------------------------------------
for pix in rgb24 rgb565 grey; do
    d="$out/stream-$pix"
    mkdir -p "$d/v" "$d/r"
    common=(--demo blobs16 --size 40x30 --frames 4 --period 4 --pix "$pix" --threads 2 --perspective)
    if "$qvr" stream --method vbuffer --vbuffer-rows 5 "${common[@]}" --dump-dir "$d/v" >"$d/v.log" 2>&1 &&
       "$qvr" stream --method raycast --integrate cell "${common[@]}" --dump-dir "$d/r" >"$d/r.log" 2>&1; then
        n=0
        for f in "$d"/r/frame-*; do
            n=$((n + 1))
            checks=$((checks + 1))
            cmp -s "$f" "$d/v/$(basename "$f")" ||
                bad "qvr stream --pix $pix: $(basename "$f") of --method vbuffer differs from raycast --integrate cell"
        done
        [ $n = 4 ] && [ "$(ls "$d/v" | wc -l)" = 4 ] || bad "qvr stream --pix $pix --frames 4: $n and $(ls "$d/v" | wc -l) frames"
    else
        bad "qvr stream --method vbuffer --pix $pix: $(head -1 "$d/v.log") $(head -1 "$d/r.log")"
    fi
done

# ---- 4. qvr reference ------------------------------------------------------------------------------
d="$out/reference"
mkdir -p "$d"
ref_scene=(--demo ml41 --size 24x18 --azimuth 30 --elevation 20 --perspective)
if "$qvr" reference --method vbuffer "${ref_scene[@]}" --vbuffer-rows 4 --order b2f --no-leap \
        -o "$d/v.png" --raw16 "$d/v.rgba" --stats-json >"$d/v.json" 2>"$d/v.err" &&
   "$qvr" reference --method raycast --integrate cell "${ref_scene[@]}" -o "$d/r.png" --raw16 "$d/r.rgba" \
        --stats-json >"$d/r.json" 2>"$d/r.err"; then
    checks=$((checks + 3))
    cmp -s "$d/v.png" "$d/r.png" && cmp -s "$d/v.rgba" "$d/r.rgba" ||
        bad "qvr reference --method vbuffer differs from qvr reference --method raycast --integrate cell"
    grep -q '"evaluations":[1-9]' "$d/v.json" || bad "qvr reference --method vbuffer --stats-json: $(cat "$d/v.json")"
    # the core's V-buffer image against the reference: the figure (the accuracy bounds of the cell
    # scheme are test-render's; the V-buffer gives the cell ray caster's bytes, section 1)
    "$qvr" render --method vbuffer "${ref_scene[@]}" --raw16 "$d/core.rgba" >/dev/null 2>&1 &&
        "$qvr" compare "$d/core.rgba" "$d/v.rgba" --size 24x18 >"$d/cmp.txt" 2>&1 ||
        bad "qvr compare of the V-buffer against its reference: $(cat "$d/cmp.txt")"
    echo "test-host-vbuffer: fig vbuffer vs reference, ml41 24x18 perspective: $(grep '^all' "$d/cmp.txt" | tr -s ' ')"
else
    bad "qvr reference --method vbuffer: $(head -1 "$d/v.err") $(head -1 "$d/r.err")"
fi

# ---- 5. refusals -------------------------------------------------------------------------------------
# refuse CMD "EXPECTED TEXT" WORDS...: qvr CMD --demo ml41 --size 61x47 WORDS must exit 2 with one line
# on stderr holding the text, nothing on stdout; an existing -o file keeps its bytes, no --raw16 file
# appears (qvr stream: its --dump-dir stays empty).
printf 'an existing output: not to be destroyed\n' >"$out/keep.orig"
refuse() {
    local cmd=$1 want=$2
    shift 2
    local d="$out/refused"
    rm -rf "$d"
    mkdir -p "$d/frames"
    cp "$out/keep.orig" "$d/keep.png"
    local -a extra=(-o "$d/keep.png" --raw16 "$d/new.rgba")
    [ "$cmd" = stream ] && extra=(--dump-dir "$d/frames" --frames 1)
    "$qvr" "$cmd" --demo ml41 --size 61x47 "${extra[@]}" "$@" >"$d/stdout" 2>"$d/stderr"
    local rc=$?
    checks=$((checks + 1))
    [ $rc -eq 2 ] || bad "qvr $cmd $*: exit status $rc, expected 2"
    [ "$(wc -l <"$d/stderr")" -eq 1 ] || bad "qvr $cmd $*: stderr is not one line: $(tr '\n' '|' <"$d/stderr")"
    [ -s "$d/stdout" ] && bad "qvr $cmd $*: wrote to stdout"
    grep -qF -- "qvr $cmd: " "$d/stderr" && grep -qF -- "$want" "$d/stderr" ||
        bad "qvr $cmd $*: the message lacks '$want': $(cat "$d/stderr")"
    cmp -s "$d/keep.png" "$out/keep.orig" || bad "qvr $cmd $*: changed the existing -o file"
    local f left=""
    for f in "$d"/* "$d"/.[!.]*; do
        [ -e "$f" ] || continue
        case ${f##*/} in keep.png | frames | stdout | stderr) ;; *) left+=" ${f##*/}" ;; esac
    done
    [ -z "$left" ] || bad "qvr $cmd $*: left files: $left"
    [ -z "$(ls -A "$d/frames")" ] || bad "qvr $cmd $*: wrote frames"
}
for cmd in render reference stream; do
    refuse $cmd "--integrate uniform does not apply to --method vbuffer" --method vbuffer --integrate uniform
    refuse $cmd "--integrate preint does not apply to --method vbuffer" --method vbuffer --integrate preint
    refuse $cmd "--integrate uniform does not apply to --method vbuffer" --integrate uniform --method vbuffer
    refuse $cmd "--step does not apply to --method vbuffer" --method vbuffer --step 0.5
    refuse $cmd "--step does not apply to --method vbuffer" --method vbuffer --integrate cell --step 1
    refuse $cmd "--shade does not apply to --method vbuffer" --method vbuffer --shade
    refuse $cmd "--scatter does not apply to --method vbuffer" --method vbuffer --scatter
    refuse $cmd "--light does not apply to --method vbuffer" --method vbuffer --light 10,20
    refuse $cmd "--iso does not apply to --method vbuffer" --method vbuffer --iso 100
    refuse $cmd "--tf2d does not apply to --method vbuffer" --method vbuffer --tf2d "$out/absent.tf2d"
    refuse $cmd "--map does not apply to --method vbuffer" --method vbuffer --map mdi
    refuse $cmd "--gamma does not apply to --method vbuffer" --method vbuffer --gamma 2
    refuse $cmd "--exposure does not apply to --method vbuffer" --method vbuffer --exposure 2
    refuse $cmd "--kernel does not apply to --method vbuffer" --method vbuffer --kernel cone
    refuse $cmd "--splat-rows does not apply to --method vbuffer" --method vbuffer --splat-rows 4
    refuse $cmd "--lod-error does not apply to --method vbuffer" --method vbuffer --lod-error 4
    refuse $cmd "--ert does not apply to --order b2f" --method vbuffer --order b2f --ert 0.5
    refuse $cmd "--vbuffer-rows 0: expected an integer in 1..height" --method vbuffer --vbuffer-rows 0
    refuse $cmd "--vbuffer-rows x: expected an integer in 1..height" --method vbuffer --vbuffer-rows x
    refuse $cmd "--vbuffer-rows 48 is taller than the image (47 rows" --method vbuffer --vbuffer-rows 48
    refuse $cmd "--vbuffer-rows is given twice" --method vbuffer --vbuffer-rows 2 --vbuffer-rows 2
    refuse $cmd "--vbuffer-rows needs a value" --method vbuffer --vbuffer-rows
    refuse $cmd "--vbuffer-rows does not apply to --method raycast" --vbuffer-rows 4
    refuse $cmd "--vbuffer-rows does not apply to --method splat" --method splat --vbuffer-rows 4
    refuse $cmd "--vbuffer-rows does not apply to --method mip" --method mip --vbuffer-rows 4
    refuse $cmd "--method vbuf: expected one of raycast, sabella, mip, splat, hsplat, vbuffer" --method vbuf
done
refuse render "--refine does not apply to --method vbuffer" --method vbuffer --refine 2
refuse stream "--refine does not apply to --method vbuffer" --method vbuffer --refine 2
refuse render "--save-quantities does not apply to --method vbuffer" --method vbuffer --save-quantities "$out/refused/q.qvrq"
refuse reference "--threads does not apply to qvr reference" --method vbuffer --threads 2

# qvr help lists the method and its option (into files: grep -q ends a pipe early)
"$qvr" help render >"$out/help-render.txt"
"$qvr" help reference >"$out/help-reference.txt"
grep -q -- '--vbuffer-rows N' "$out/help-render.txt" || bad "qvr help render does not list --vbuffer-rows"
grep -q 'vbuffer (the V-buffer' "$out/help-render.txt" || bad "qvr help render does not describe --method vbuffer"
tr '\n' ' ' <"$out/help-reference.txt" >"$out/help-reference.flat"
grep -q -- '--method vbuffer that of a V-buffer *scene' "$out/help-reference.flat" ||
    bad "qvr help reference does not say what it does with vbuffer scenes"
checks=$((checks + 3))

if [ $fail -ne 0 ]; then
    echo "test-host-vbuffer: FAIL ($checks checks)"
    exit 1
fi
echo "test-host-vbuffer: passed ($checks checks: $n_same scenes byte-identical to the cell-scheme ray caster, PNG and raw16; the counters; qvr stream and qvr reference; every refusal)"
