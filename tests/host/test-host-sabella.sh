#!/usr/bin/env bash
# tests/host/test-host-sabella.sh QVR OUTDIR - Sabella's quantities and colour mapping in the host
# program (issue 13; make test-host, and make SAN=1 test-host on the sanitizer build):
#  1. re-map = render, byte for byte: `qvr render --method sabella --map M ... -o A.png --raw16
#     A.rgba` equals `qvr render --method sabella --save-quantities Q.qvrq` + `qvr remap Q.qvrq
#     --map M ... -o B.png --raw16 B.rgba` (both files), for MDI and MCI, default and custom
#     ranges and curves, every PNG format (rgb565 with --dither), a background, cell and
#     pre-integration, back to front, perspective, --quantities-stop-early, --threads 1 and 2;
#     the quantity file itself is the same for any thread count; render --save-quantities with
#     --map writes the same -o as without it; one file re-mapped with another mapping equals a
#     render with that mapping (re-colouring needs no new render).
#  2. qvr reference --save-quantities (origin "reference" in --info), its --map image, and the
#     core's re-map of the reference's records against the reference's double mapping of them.
#  3. qvr remap --info (the header as JSON), --time N (a mean time line; the value not checked:
#     no timing assertions), qvr help remap and qvr help render list the new options.
#  4. refusals: every mapping option with another method or without --map, --exposure with
#     --map, --refine with --map or --save-quantities, --quantities-stop-early without them or
#     with b2f, qvr remap's own mistakes, bad curves and ranges: exit status 2, one line naming
#     the option, nothing on stdout, existing outputs untouched and no new file.
#  5. qvr stream --animate hue|sat|val: frames written to --dump-dir (no device), frame 0 the
#     mapping as given (= --animate none), frame k the mapping animate.h defines for it (= a
#     stream of that mapping), --threads 1 and 2 identical, the summary's cast and re-map times.
set -uo pipefail
qvr=${1:?usage: test-host-sabella.sh QVR OUTDIR}
out=${2:?}
rm -rf "$out"
mkdir -p "$out"
fail=0
checks=0
bad() { echo "test-host-sabella: FAIL: $*"; fail=1; }
scene=(--method sabella --size 61x47 --strip-rows 5 --azimuth 30 --elevation 20)

# ---- 1. re-map = render ---------------------------------------------------------------------
# roundtrip NAME "render-only options" "mapping options": the mapping options go to render and
# remap alike; the render-only ones (volume, camera, method parameters) to the renders only.
n_roundtrips=0
roundtrip() {
    local name=$1 ropts=$2 mopts=$3 t q1=""
    for t in 1 2; do
        local d="$out/rt-$name-t$t"
        mkdir -p "$d"
        # shellcheck disable=SC2086 # the option groups are word lists
        if ! "$qvr" render "${scene[@]}" $ropts $mopts --threads $t -o "$d/a.png" --raw16 "$d/a.rgba" \
                >"$d/log" 2>&1; then
            bad "$name --threads $t: qvr render --map failed: $(head -1 "$d/log")"; return
        fi
        # shellcheck disable=SC2086
        if ! "$qvr" render "${scene[@]}" $ropts --threads $t --save-quantities "$d/q.qvrq" \
                >"$d/log" 2>&1; then
            bad "$name --threads $t: qvr render --save-quantities failed: $(head -1 "$d/log")"; return
        fi
        # shellcheck disable=SC2086
        if ! "$qvr" remap "$d/q.qvrq" $mopts -o "$d/b.png" --raw16 "$d/b.rgba" >"$d/log" 2>&1; then
            bad "$name --threads $t: qvr remap failed: $(head -1 "$d/log")"; return
        fi
        checks=$((checks + 2))
        cmp -s "$d/a.png" "$d/b.png" || bad "$name --threads $t: the re-mapped PNG differs from the render"
        cmp -s "$d/a.rgba" "$d/b.rgba" || bad "$name --threads $t: the re-mapped raw16 differs from the render"
        if [ -n "$q1" ]; then
            checks=$((checks + 1))
            cmp -s "$q1" "$d/q.qvrq" || bad "$name: the quantity file of --threads $t differs from --threads 1"
        fi
        q1="$d/q.qvrq"
    done
    n_roundtrips=$((n_roundtrips + 1))
}
curves="--hue-curve 0,0,0.3,0.7,1,1 --sat-curve 0,1,0.5,0.2,1,0 --val-curve 0,0,0.1,0.5,0.6,0.9,1,1"
ranges="--hue-range 0.1,0.8 --hue 300,60 --sat-range 0.2,0.7 --sat 0.9,0.1 --val-range 0.5,12 --val 0.1,0.95"
for map in mdi mci; do
    roundtrip "ml41-$map" "--demo ml41" "--map $map"
    roundtrip "blobs-$map-curves" "--demo blobs --tau 0.2" "--map $map $curves"
    roundtrip "ml41-$map-ranges" "--demo ml41 --gamma 2" "--map $map $ranges $curves"
    roundtrip "blobs-$map-gray8-bg" "--demo blobs" "--map $map --format gray8 --background 0.2,0.5,1"
    roundtrip "ml41-$map-rgb565-dither" "--demo ml41" "--map $map --format rgb565 --dither --background 1,1,1"
done
roundtrip "ml41-cell" "--demo ml41 --integrate cell" "--map mdi $ranges"
roundtrip "ml41-preint" "--demo ml41 --integrate preint" "--map mci"
roundtrip "ml41-b2f" "--demo ml41 --order b2f" "--map mdi $curves"
roundtrip "blobs-perspective" "--demo blobs --perspective --fov 40" "--map mci $ranges"
roundtrip "ml41-stop-early" "--demo ml41 --ert 0.5 --quantities-stop-early" "--map mdi"
roundtrip "ml41-ert" "--demo ml41 --ert 0.5 --no-leap" "--map mci"

# with --map, render --save-quantities colours -o from its own records: the same bytes as without
d="$out/save-and-map"; mkdir -p "$d"
if "$qvr" render "${scene[@]}" --demo blobs --map mci $curves --save-quantities "$d/q.qvrq" -o "$d/a.png" \
        --raw16 "$d/a.rgba" >"$d/log" 2>&1 &&
   "$qvr" render "${scene[@]}" --demo blobs --map mci $curves -o "$d/b.png" --raw16 "$d/b.rgba" >"$d/log" 2>&1; then
    cmp -s "$d/a.png" "$d/b.png" && cmp -s "$d/a.rgba" "$d/b.rgba" ||
        bad "render --save-quantities --map: -o/--raw16 differ from render --map"
    "$qvr" render "${scene[@]}" --demo blobs --save-quantities "$d/q-nomap.qvrq" >"$d/log" 2>&1 &&
        cmp -s "$d/q.qvrq" "$d/q-nomap.qvrq" ||
        bad "render --save-quantities --map wrote other quantities than without --map"
else
    bad "render --save-quantities --map -o: $(head -1 "$d/log")"
fi
# without --map, -o beside --save-quantities is the plain grey picture
"$qvr" render "${scene[@]}" --demo ml41 --save-quantities "$d/g.qvrq" -o "$d/g1.png" >"$d/log" 2>&1 &&
    "$qvr" render "${scene[@]}" --demo ml41 -o "$d/g2.png" >>"$d/log" 2>&1 && cmp -s "$d/g1.png" "$d/g2.png" ||
    bad "render --save-quantities -o without --map is not the grey picture: $(head -1 "$d/log")"
# one file, another mapping: equals a render with that mapping
"$qvr" remap "$out/rt-ml41-mdi-t1/q.qvrq" --map mci $ranges -o "$d/other.png" >"$d/log" 2>&1 &&
    "$qvr" render "${scene[@]}" --demo ml41 --map mci $ranges -o "$d/other-render.png" >>"$d/log" 2>&1 &&
    cmp -s "$d/other.png" "$d/other-render.png" ||
    bad "a re-map with another mapping differs from a render with it: $(head -1 "$d/log")"
# and a different mapping is a different picture (the comparison above can fail)
cmp -s "$d/other.png" "$out/rt-ml41-mdi-t1/a.png" && bad "--map mci with custom ranges gave the default mdi picture"
checks=$((checks + 5))

# ---- 2. the reference's quantities ------------------------------------------------------------
d="$out/reference"; mkdir -p "$d"
if "$qvr" reference --demo blobs --method sabella --size 24x20 --tau 0.2 --save-quantities "$d/r.qvrq" \
        --map mdi -o "$d/r.png" --raw16 "$d/r.rgba" >"$d/log" 2>&1; then
    "$qvr" remap --info "$d/r.qvrq" | grep -q '"origin":"reference"' || bad "reference --save-quantities: origin is not reference"
    "$qvr" remap "$d/r.qvrq" --map mdi --raw16 "$d/core-map.rgba" >"$d/log" 2>&1 || bad "remap of the reference's file: $(head -1 "$d/log")"
    # the core's integer mapping of the reference's records against the reference's double
    # mapping of the same records: 2 LSB allow the rounding of H, S and V to Q16.16 and the
    # integer HSV -> RGB (each within half an LSB of 16 bits, amplified by at most 6 in the
    # hue sector's slope) plus the final rounding to 8 bits
    "$qvr" compare "$d/r.rgba" "$d/core-map.rgba" --size 24x20 --json >"$d/cmp.json" 2>&1 ||
        bad "qvr compare of the reference mapping: $(cat "$d/cmp.json")"
    max=$(grep -o '"all":{"max_lsb8":[0-9.]*' "$d/cmp.json" | cut -d: -f3)
    awk -v m="${max:-999}" 'BEGIN { exit !(m <= 2) }' ||
        bad "the core's re-map of the reference's records is ${max:-?} LSB from the reference's mapping (at most 2): $(cat "$d/cmp.json")"
    # the reference's --map image is a picture, not black
    [ "$(od -An -v -tu1 "$d/r.png" | wc -w)" -gt 100 ] || bad "reference --map wrote an empty PNG"
else
    bad "qvr reference --save-quantities --map: $(head -1 "$d/log")"
fi
"$qvr" reference --demo blobs --method sabella --size 24x20 --save-quantities "$d/only.qvrq" >"$d/log" 2>&1 &&
    [ -s "$d/only.qvrq" ] || bad "qvr reference --save-quantities alone: $(head -1 "$d/log")"
checks=$((checks + 4))

# ---- 3. --info, --time, help --------------------------------------------------------------------
q="$out/rt-ml41-mdi-t1/q.qvrq"
info=$("$qvr" remap --info "$q" 2>&1)
for key in '"format":"qvrq"' '"version":1' '"width":61' '"height":47' '"record_bytes":16' \
           '"voxel_type":"u8"' '"gamma":1,' '"integration":"uniform"' '"order":"f2b"' \
           '"stop_all":false' '"origin":"render"' '"two_r":[0-9.]+' '"tau":[0-9.]+'; do
    grep -Eq "$key" <<<"$info" || bad "qvr remap --info lacks $key: $info"
    checks=$((checks + 1))
done
grep -q '"stop_all":true' <<<"$("$qvr" remap --info "$out/rt-ml41-stop-early-t1/q.qvrq")" ||
    bad "--quantities-stop-early is not recorded in the file"
grep -q '"order":"b2f"' <<<"$("$qvr" remap --info "$out/rt-ml41-b2f-t1/q.qvrq")" || bad "--order b2f is not recorded"
"$qvr" remap "$q" --time 3 >"$out/time.txt" 2>&1 && grep -Eq '^remap ms mean [0-9.]+ \(3 re-maps of 61x47\)$' "$out/time.txt" ||
    bad "qvr remap --time 3: $(cat "$out/time.txt")"
"$qvr" help remap >"$out/help-remap.txt" 2>&1 || bad "qvr help remap failed"
for opt in --map --hue-range --hue --sat-range --sat --val-range --val --hue-curve --sat-curve \
           --val-curve --format --background --dither -o --raw16 --time --info; do
    grep -q -- "^  $opt " "$out/help-remap.txt" || bad "qvr help remap does not list $opt"
done
grep -q -- "^  --save-quantities " "$out/help-remap.txt" && bad "qvr help remap lists --save-quantities (a render option)"
"$qvr" help render >"$out/help-render.txt" 2>&1
for opt in --map --hue-range --val-range --val-curve --quantities-stop-early --save-quantities; do
    grep -q -- "^  $opt " "$out/help-render.txt" || bad "qvr help render does not list $opt"
done
grep -q -- "^  --quantities-stop-early " <("$qvr" help reference) && bad "qvr help reference lists --quantities-stop-early"
checks=$((checks + 5))

# ---- 4. refusals --------------------------------------------------------------------------------
# refused WANT CMD WORDS...: exit 2, one stderr line containing WANT (grep -F), no stdout,
# the existing -o/--raw16/--save-quantities files (or the --dump-dir frame) untouched, no new
# file. render/reference/stream get a demo scene; remap gets the words as they are.
n_refusals=0
refused() {
    local want=$1 cmd=$2; shift 2
    local k="$out/keep" extra=()
    rm -rf "$k"; mkdir -p "$k/frames"
    printf 'keep\n' >"$k/o.png"; printf 'keep\n' >"$k/r.rgba"; printf 'keep\n' >"$k/q.qvrq"
    printf 'keep\n' >"$k/frames/frame-0000.yuyv"
    case $cmd in
        render|reference) extra=(--demo blobs --size 16x16 -o "$k/o.png" --raw16 "$k/r.rgba") ;;
        stream) extra=(--demo blobs --size 16x16 --dump-dir "$k/frames" --frames 1) ;;
    esac
    "$qvr" "$cmd" "${extra[@]}" "$@" >"$k.out" 2>"$k.err"
    local rc=$?
    checks=$((checks + 1)); n_refusals=$((n_refusals + 1))
    [ $rc -eq 2 ] || bad "qvr $cmd $*: exit status $rc, expected 2 ($(cat "$k.err"))"
    [ "$(wc -l <"$k.err")" -eq 1 ] || bad "qvr $cmd $*: not one line on stderr: $(cat "$k.err")"
    [ -s "$k.out" ] && bad "qvr $cmd $*: printed on stdout: $(cat "$k.out")"
    grep -qF -- "$want" "$k.err" || bad "qvr $cmd $*: the message lacks '$want': $(cat "$k.err")"
    for f in o.png r.rgba q.qvrq frames/frame-0000.yuyv; do
        [ "$(cat "$k/$f")" = keep ] || bad "qvr $cmd $*: $f was changed"
    done
    [ "$(find "$k" -type f | wc -l)" -eq 4 ] || bad "qvr $cmd $*: left a file: $(find "$k" -type f | tr '\n' ' ')"
}
k="$out/keep"
for cmd in render reference stream; do
    refused "--map does not apply to --method raycast" $cmd --map mdi
    refused "--map does not apply to --method mip" $cmd --method mip --map mci
    refused "--map mdj: expected one of mdi, mci" $cmd --method sabella --map mdj
    for opt in "--hue-range 0,1" "--hue 0,360" "--sat-range 0,1" "--sat 1,0" "--val-range 0,1" \
               "--val 0,1" "--hue-curve 0,0,1,1" "--sat-curve 0,0,1,1" "--val-curve 0,0,1,1"; do
        # shellcheck disable=SC2086
        refused "${opt%% *} does not apply to --method raycast" $cmd $opt
        # shellcheck disable=SC2086
        refused "${opt%% *} applies only with --map mdi|mci" $cmd --method sabella $opt
    done
    refused "--exposure does not apply with --map" $cmd --method sabella --map mdi --exposure 2
    refused "--hue-range 0.5,0.2: expected 2 comma-separated numbers M0,M1 (each in [0, 1], increasing); 0.5 is not below 0.2" \
        $cmd --method sabella --map mdi --hue-range 0.5,0.2
    refused "--hue-range 0,1.5: expected" $cmd --method sabella --map mdi --hue-range 0,1.5
    refused "--hue 0,400: expected 2 comma-separated numbers H0,H1 (each in [0, 360])" $cmd --method sabella --map mdi --hue 0,400
    refused "--sat -0.1,1: expected" $cmd --method sabella --map mdi --sat -0.1,1
    refused "--val-range 0,1000: tau I1 = 1000 with tau = 1; the core's value input tau I is at most 64 (I1 at most 64)" \
        $cmd --method sabella --tau 1 --map mdi --val-range 0,1000
    refused "--hue-range 0.5,0.500001: quantises to an empty range" $cmd --method sabella --map mdi --hue-range 0.5,0.500001
    refused "--hue-curve 0.1,0,1,1: the first x must be 0 and the last 1" $cmd --method sabella --map mdi --hue-curve 0.1,0,1,1
    refused "--sat-curve 0,0,0.9,1: the first x must be 0 and the last 1" $cmd --method sabella --map mdi --sat-curve 0,0,0.9,1
    refused "--val-curve 0,0,0.5,1,0.5,0.2,1,1: x 0.5 follows 0.5" $cmd --method sabella --map mdi --val-curve 0,0,0.5,1,0.5,0.2,1,1
    refused "--hue-curve 0,0,1: 3 numbers" $cmd --method sabella --map mdi --hue-curve 0,0,1
    refused "--hue-curve 0,0: 2 numbers" $cmd --method sabella --map mdi --hue-curve 0,0
    refused "--val-curve 0,1.5,1,1: expected 2..8 points x,y: x increasing from 0 to 1, y in [0, 1]; 1.5 is not in [0, 1]" \
        $cmd --method sabella --map mdi --val-curve 0,1.5,1,1
    refused "more than 8 points" $cmd --method sabella --map mdi \
        --hue-curve 0,0,0.1,0.1,0.2,0.2,0.3,0.3,0.4,0.4,0.5,0.5,0.6,0.6,0.7,0.7,1,1
    refused "--sat-curve: x 0.5 and 0.500001 quantise to the same Q16.16 value" $cmd --method sabella --map mci \
        --sat-curve 0,0,0.5,0.5,0.500001,0.6,1,1
    refused "--map is given twice" $cmd --method sabella --map mdi --map mci
done
for cmd in render stream; do
    refused "--refine does not apply with --map" $cmd --method sabella --map mdi --refine 2
    refused "--quantities-stop-early applies only with --map or --save-quantities" $cmd --method sabella --quantities-stop-early
    refused "--quantities-stop-early does not apply to --order b2f" $cmd --method sabella --order b2f --map mdi --quantities-stop-early
    refused "--quantities-stop-early does not apply to --method raycast" $cmd --quantities-stop-early
done
refused "--refine does not apply with --save-quantities" render --method sabella --save-quantities "$k/q.qvrq" --refine 2
refused "--save-quantities does not apply to --method raycast" render --save-quantities "$k/q.qvrq"
refused "--save-quantities does not apply to qvr stream" stream --method sabella --save-quantities "$k/q.qvrq"
refused "--quantities-stop-early does not apply to qvr reference" reference --method sabella --map mdi --quantities-stop-early
refused "--stats does not apply to qvr reference with --map" reference --method sabella --map mdi --stats
refused "-o $k/o.png and --save-quantities $k/o.png name the same file" render --method sabella --save-quantities "$k/o.png"
refused "--save-quantities - writes the file to standard output, where --stats prints too" render --method sabella --save-quantities - --stats
refused "--time does not apply to qvr render" render --method sabella --time 3
refused "--animate hue animates the colour mapping: give --method sabella --map mdi|mci" stream --method sabella --animate hue
refused "--animate sat animates the colour mapping" stream --animate sat
refused "--animate hue turns the --hue pair around the colour wheel, but it spans all of 0..360 degrees" \
    stream --method sabella --map mdi --hue 360,0 --animate hue
# qvr remap's own mistakes (a valid file: the refusals are about the options)
refused "needs a quantity file Q.qvrq" remap -o "$k/o.png"
refused "one quantity file only" remap "$q" "$q" -o "$k/o.png"
refused "nothing to do: give -o OUT.png, --raw16 OUT.rgba, --time N or --info" remap "$q"
refused "--info prints the file's header only: -o does not apply with it" remap --info "$q" -o "$k/o.png"
refused "--size does not apply to qvr remap" remap "$q" --size 8x8 -o "$k/o.png"
refused "--method does not apply to qvr remap" remap "$q" --method sabella -o "$k/o.png"
refused "--gamma does not apply to qvr remap" remap "$q" --gamma 2 -o "$k/o.png"
refused "--save-quantities does not apply to qvr remap" remap "$q" --save-quantities "$k/q.qvrq"
refused "--exposure does not apply to qvr remap" remap "$q" --exposure 2 -o "$k/o.png"
refused "--dither applies to rgb565 output only" remap "$q" --dither -o "$k/o.png"
refused "--background applies to the -o image only" remap "$q" --background 1,1,1 --raw16 "$k/r.rgba"
refused "--time 0: expected an integer in 1..100000" remap "$q" --time 0
refused "-o - writes the image to standard output, where --time prints too" remap "$q" --time 2 -o -
refused "-o $k/o.png and the quantity file $k/o.png name the same file" remap "$k/o.png" -o "$k/o.png"
refused "unknown option --bogus (see qvr help remap)" remap "$q" --bogus -o "$k/o.png"
refused "$k/q.qvrq: 5 bytes: too short for a quantity file" remap "$k/q.qvrq" -o "$k/o.png"
refused "--val-range 0,5000: tau I1 = " remap "$q" --val-range 0,5000 -o "$k/o.png"
refused "--hue-curve 0,0,1: 3 numbers" remap "$q" --hue-curve 0,0,1 -o "$k/o.png"
# a quantity file damaged after it was written: one flipped bit
cp "$q" "$out/flipped.qvrq"
printf '\x55' | dd of="$out/flipped.qvrq" bs=1 seek=1000 conv=notrunc 2>/dev/null
refused "CRC-32 mismatch" remap "$out/flipped.qvrq" -o "$k/o.png"
# the stream's animated mapping is bad input before the first frame too
refused "--val-curve 0,0,1: 3 numbers" stream --method sabella --map mdi --animate val --val-curve 0,0,1

# ---- 5. qvr stream --animate hue|sat|val ----------------------------------------------------------
s=(--demo ml41 --method sabella --size 48x36 --azimuth 20)
stream_to() { # DIR, options...: a stream into DIR (made empty); 0 or 1
    local dir=$1; shift
    rm -rf "$dir"; mkdir -p "$dir"
    "$qvr" stream "${s[@]}" "$@" --dump-dir "$dir" >"$dir.log" 2>&1 || { bad "qvr stream $*: $(head -1 "$dir.log")"; return 1; }
}
for t in 1 2; do
    stream_to "$out/hue-t$t" --map mdi --animate hue --frames 4 --threads $t
done
diff -r "$out/hue-t1" "$out/hue-t2" >/dev/null || bad "--animate hue: the frames of --threads 2 differ from --threads 1"
[ "$(ls "$out/hue-t1" | wc -l)" -eq 4 ] || bad "--animate hue --frames 4 wrote $(ls "$out/hue-t1" | wc -l) frames"
grep -Eq 'rays cast once in [0-9.]+ ms, re-map mean [0-9.]+ ms, worst [0-9.]+ ms \([0-9.]+ % of the cast\)' "$out/hue-t1.log" ||
    bad "--animate hue: the summary lacks the cast and re-map times: $(cat "$out/hue-t1.log")"
# frame 0 is the mapping as given; with P = 4 the default hues (240, 0) turn by 60 degrees at
# frame 1 (300, 60), 120 at frame 2 (360, 120), 60 again at frame 3 (animate.h)
stream_to "$out/hue-none" --map mdi --animate none --frames 1 &&
    { cmp -s "$out/hue-t1/frame-0000.yuyv" "$out/hue-none/frame-0000.yuyv" || bad "--animate hue frame 0 is not the mapping as given"; }
stream_to "$out/hue-60" --map mdi --hue 300,60 --animate none --frames 1 &&
    { cmp -s "$out/hue-t1/frame-0001.yuyv" "$out/hue-60/frame-0000.yuyv" || bad "--animate hue frame 1 is not --hue 300,60"; }
cmp -s "$out/hue-t1/frame-0003.yuyv" "$out/hue-60/frame-0000.yuyv" || bad "--animate hue frame 3 is not --hue 300,60"
stream_to "$out/hue-120" --map mdi --hue 360,120 --animate none --frames 1 &&
    { cmp -s "$out/hue-t1/frame-0002.yuyv" "$out/hue-120/frame-0000.yuyv" || bad "--animate hue frame 2 is not --hue 360,120"; }
cmp -s "$out/hue-t1/frame-0000.yuyv" "$out/hue-t1/frame-0001.yuyv" && bad "--animate hue: frames 0 and 1 are the same"
# sat, P = 4: frame 2 has X1' = X1 - floor(15 (X1 - X0) / 16) = 1/16 of the range (exact in Q16.16)
stream_to "$out/sat" --map mci --animate sat --frames 3 --period 4 --pix rgb24 &&
    stream_to "$out/sat-2" --map mci --sat-range 0,0.0625 --animate none --frames 1 --pix rgb24 &&
    { cmp -s "$out/sat/frame-0002.rgb24" "$out/sat-2/frame-0000.rgb24" || bad "--animate sat frame 2 is not --sat-range 0,0.0625"; }
# val, P = 4, --val-range 0,32 (tau I in 0..32 tau): frame 2's top is 2 (exact)
stream_to "$out/val" --map mdi --tau 0.5 --val-range 0,32 --animate val --frames 3 --period 4 --pix rgb565 --dither &&
    stream_to "$out/val-2" --map mdi --tau 0.5 --val-range 0,2 --animate none --frames 1 --pix rgb565 --dither &&
    { cmp -s "$out/val/frame-0002.rgb565" "$out/val-2/frame-0000.rgb565" || bad "--animate val frame 2 is not --val-range 0,2"; }
checks=$((checks + 9))

if [ $fail -ne 0 ]; then echo "test-host-sabella: FAIL (outputs in $out)"; exit 1; fi
echo "test-host-sabella: passed ($checks checks: $n_roundtrips re-map = render scenes x 2 thread counts, the reference's quantities, --info/--time/help, $n_refusals refusals, the mapping animations of qvr stream)"
