#!/usr/bin/env bash
# tests/host/test-tf-auto.sh QVR DRIVER PHANTOM OUTDIR - `qvr tf auto` (Kindlmann-Durkin
# semi-automatic TFs, host-sim/tf/tf_auto.h), `--window auto` and qvr info's data range
# (make test-tf-auto; make SAN=1 test-tf-auto on the sanitizer build).
#   DRIVER  tests/host/tf_auto_driver: `DRIVER ARGS` is `qvr tf auto ARGS` (tf_auto_main); once
#           `qvr tf` dispatches to it, the same runs are repeated through QVR and must match.
#   PHANTOM tests/host/tf_auto_phantom: the synthetic volumes below (their fields and expected
#           boundaries are derived in tests/host/tf_auto_phantom.c).
#  1. boundaries against closed forms:
#     - a CT phantom (i16 HU; air -1000, skin 40, bone 1000; erf edges of sigma 1.5 voxels: the
#       boundary model itself): two boundaries at -480 and 520 HU, materials either side, sigma_b;
#     - blob 0 of the blobs demo alone (u16): one boundary at its inflection 65535 A e^-1/2;
#     - the blobs demo (u8) and blobs16: one boundary, inside the band of the three blobs'
#       inflections (in 1D the three blobs overlap in value: see there);
#     - the TF file: its comments, its peak opacity at the iso-value, qvr render reads it;
#       --boundaries 1 keeps the strongest, --sigma replaces the estimate;
#  2. refusals: exit 2, one line on stderr, no output file (nor a changed one);
#  3. --window auto on a u8 volume of values 10..202: the core's values span 0..255 (qvr info,
#     qvr convert), the window is info's 0.5th and 99.5th percentiles, the gray-ramp MIP is
#     brighter; its refusals;
#  4. qvr info's data range lines (text and JSON).
set -uo pipefail
qvr=${1:?usage: test-tf-auto.sh QVR DRIVER PHANTOM OUTDIR}
driver=${2:?}
phantom=${3:?}
out=${4:?}
rm -rf "$out"
mkdir -p "$out"
fail=0
checks=0
bad() { echo "test-tf-auto: FAIL: $*"; fail=1; }
ok() { checks=$((checks + 1)); }

# A field of the JSON object in file $1: python3 expression $2 on `j` (python3 is one of the
# test packages, .ci/install-tests.sh).
jget() { python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print($2)" "$1"; }
# Exit 0 if |a - b| <= tol.
near() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'; }
# Exit 0 if lo <= a <= hi.
within() { awk -v a="$1" -v l="$2" -v h="$3" 'BEGIN { exit !(a >= l && a <= h) }'; }

# Runs `qvr tf auto` through the driver (and through qvr when it dispatches); name, args...
# Leaves $out/NAME.json (with --json added) and $out/NAME.tf.
tfauto() {
    local name=$1; shift
    if ! "$driver" "$@" -o "$out/$name.tf" --json >"$out/$name.json" 2>"$out/$name.err"; then
        bad "$name: tf auto failed: $(head -1 "$out/$name.err")"; return 1
    fi
    if [ "$via_qvr" = 1 ]; then
        "$qvr" tf auto "$@" -o "$out/$name.qvr.tf" --json >"$out/$name.qvr.json" 2>&1 ||
            bad "$name: qvr tf auto failed: $(head -1 "$out/$name.qvr.json")"
        cmp -s "$out/$name.tf" "$out/$name.qvr.tf" || bad "$name: qvr tf auto wrote another TF than tf_auto_main"
        ok
    fi
    ok
    return 0
}
via_qvr=0
if "$qvr" tf auto --help >/dev/null 2>&1; then via_qvr=1; fi

"$phantom" "$out/ct.raw" && "$phantom" --blob "$out/blob.raw" && "$phantom" --range "$out/range.raw" ||
    { echo "test-tf-auto: FAIL: the phantom generator failed"; exit 1; }
ct=(--volume "$out/ct.raw" --dims 64,64,64 --type i16le)

# ---- 1. boundaries -----------------------------------------------------------------------
# CT phantom. Tolerances: iso-values within one value bin, 2000 HU / 256 = 7.8 HU (the iso-value
# is interpolated between bin centres; measured -482.3 and 520.0). The materials either side,
# v0 -/+ g0 sigma_b sqrt(2 pi)/2, carry the errors of g0 and sigma_b (central differences of a
# 1.5-voxel edge, truncation O(1/(6 sigma^2)), about 4 %) times the half step (~500 HU): 20 HU
# (measured -1000 (clamped), 35.5, 41.7, 998.3). sigma_b within 10 % of 1.5 (the same 4 %
# truncation, twice; measured 1.562, 1.564).
if tfauto ct "${ct[@]}"; then
    nb=$(jget "$out/ct.json" 'len(j["boundaries"])')
    if [ "$nb" != 2 ]; then
        bad "CT phantom: $nb boundaries found, expected 2 (air/skin, skin/bone): $(cat "$out/ct.json")"
    else
        read -r v1 v2 <<<"$(jget "$out/ct.json" '"%s %s" % (j["boundaries"][0]["physical"], j["boundaries"][1]["physical"])')"
        near "$v1" -480 7.8 || bad "CT phantom: air/skin iso-value $v1 HU, expected -480 +- 7.8"
        near "$v2" 520 7.8 || bad "CT phantom: skin/bone iso-value $v2 HU, expected 520 +- 7.8"
        read -r a b c d <<<"$(jget "$out/ct.json" '" ".join(str(j["boundaries"][k][s]) for k, s in ((0, "lo_physical"), (0, "hi_physical"), (1, "lo_physical"), (1, "hi_physical")))')"
        near "$a" -1000 20 && near "$b" 40 20 && near "$c" 40 20 && near "$d" 1000 20 ||
            bad "CT phantom: materials $a .. $b and $c .. $d HU, expected -1000 .. 40 and 40 .. 1000 (+- 20)"
        read -r s1 s2 <<<"$(jget "$out/ct.json" '"%s %s" % (j["boundaries"][0]["sigma"], j["boundaries"][1]["sigma"])')"
        near "$s1" 1.5 0.15 && near "$s2" 1.5 0.15 || bad "CT phantom: sigma_b $s1, $s2, expected 1.5 +- 0.15"
        # the global estimate g_max / (sqrt(e) h_max) is the same model: 1.5 +- 10 %
        near "$(jget "$out/ct.json" 'j["sigma"]')" 1.5 0.15 || bad "CT phantom: sigma $(jget "$out/ct.json" 'j["sigma"]')"
        ok; ok; ok; ok
        # The TF file: comments naming both boundaries; its opacity peaks within one value bin
        # (256 core values) of an iso-value (p = 0 there, the tent's top); every point parses.
        grep -q '^# 2 boundaries found, 2 kept' "$out/ct.tf" || bad "CT phantom: the TF file does not state its boundaries"
        peak=$(grep -v '^#' "$out/ct.tf" | sort -g -k5 | tail -1 | awk '{ print $1 }')
        read -r c1 c2 <<<"$(jget "$out/ct.json" '"%s %s" % (j["boundaries"][0]["value"], j["boundaries"][1]["value"])')"
        near "$peak" "$c1" 256 || near "$peak" "$c2" 256 || bad "CT phantom: the TF's opacity peaks at $peak, not at $c1 or $c2"
        "$qvr" render "${ct[@]}" --tf "$out/ct.tf" --size 32x32 -o "$out/ct.png" 2>"$out/ct-render.err" ||
            bad "CT phantom: qvr render does not take the TF: $(head -1 "$out/ct-render.err")"
        ok; ok; ok
    fi
fi
# --boundaries 1 keeps the stronger boundary (air/skin: a 1040 HU step against 960 over the same
# sigma) and gives the other no opacity; --sigma replaces the estimate.
if tfauto ct1 "${ct[@]}" --boundaries 1 --sigma 2; then
    kept=$(jget "$out/ct1.json" '" ".join(str(b["kept"]) for b in j["boundaries"])')
    [ "$kept" = "True False" ] || bad "--boundaries 1: kept $kept, expected the air/skin boundary only"
    c2=$(jget "$out/ct1.json" 'j["boundaries"][1]["value"]')
    alpha2=$(grep -v '^#' "$out/ct1.tf" | awk -v c="$c2" '$1 > c - 2000 && $1 < c + 2000 && $5 > m { m = $5 } END { print m + 0 }')
    [ "$alpha2" = 0 ] || bad "--boundaries 1: the dropped boundary still has opacity $alpha2"
    [ "$(jget "$out/ct1.json" 'j["sigma"], j["sigma_from"]')" = "2 --sigma" ] ||
        bad "--sigma 2: $(jget "$out/ct1.json" 'j["sigma"], j["sigma_from"]')"
    ok; ok; ok
fi

# Blob 0 alone (u16): the inflection 65535 * 0.75 e^-1/2 = 29811.5, moved to 29743 by the central
# second difference (tf_auto_phantom.c); tolerance one value bin, 256 (measured 29654.7).
if tfauto blob --volume "$out/blob.raw" --dims 65,65,65 --type u16le; then
    nb=$(jget "$out/blob.json" 'len(j["boundaries"])')
    v=$(jget "$out/blob.json" 'j["boundaries"][0]["value"]')
    [ "$nb" = 1 ] && near "$v" 29811.5 256 || bad "blob 0 alone: $nb boundaries, first at $v; expected one at 29811.5 +- 256"
    ok
fi

# The blobs demo. Its blobs (io/demo_volumes.h) all rise from the background 0, so in 1D their
# boundaries overlap in value: g(v) and h(v) average all three, and the one crossing found is a
# compromise. Along a radius of blob b, h_b(v) > 0 below its inflection 255 A_b e^-1/2 and < 0
# above: 77.3 (A 0.5), 116.0 (A 0.75), 154.7 (A 1). Below 77.3 every blob's h is positive, above
# 154.7 every one present is negative, so an upward crossing of their mean must lie in
# [77.3, 154.7] (measured 106.5; blobs16: 27180.5 = 105.8 * 257); exactly one is found (the
# pooling of neighbouring values keeps the lattice noise from making more).
for demo in blobs blobs16; do
    scale=1; [ $demo = blobs16 ] && scale=257
    if tfauto "$demo" --demo $demo; then
        nb=$(jget "$out/$demo.json" 'len(j["boundaries"])')
        v=$(jget "$out/$demo.json" 'j["boundaries"][0]["value"]')
        [ "$nb" = 1 ] && within "$v" "$(awk -v s=$scale 'BEGIN { print 77.3 * s }')" \
            "$(awk -v s=$scale 'BEGIN { print 154.7 * s }')" ||
            bad "--demo $demo: $nb boundaries, first at $v; expected one in [77.3, 154.7] x $scale"
        # moments of the u8 demo: min 0, max 255 (blob 1's centre), the median 0 (most of the
        # grid is background), positive skew
        if [ $demo = blobs ]; then
            [ "$(jget "$out/blobs.json" '(j["stats"]["min"], j["stats"]["max"], j["stats"]["percentiles"]["50"], j["stats"]["skewness"] > 0)')" = "(0, 255, 0, True)" ] ||
                bad "--demo blobs: moments $(jget "$out/blobs.json" 'j["stats"]')"
        fi
        ok; ok
    fi
done

# The real CT head (InVesalius' Cranium.inv3, invesalius-examples: the bench's cthead; make test
# installs it, .ci/install-bench.sh). Its boundaries are known only from the physics, not to a
# value bin: air is -1000 HU, the scalp's soft tissue 0..60 HU and the skull's bone 700..1500 HU
# (cortical and cancellous mixed at 1 mm voxels), so the air/skin iso-value lies near the
# midpoint -500..-470 and the skin/bone one near 350..780, each shifted by the partial-volume
# blur of thin skin and thin bone toward the thinner material. Asserted: two boundaries, the
# first in [-600, -200] HU, the second in [200, 800] HU (measured -345.5 and 351.3).
cranium=/usr/share/doc/invesalius-examples/examples/Cranium.inv3
if [ -f "$cranium" ]; then
    if "$qvr" tf auto --volume "$cranium" -o "$out/cranium.tf" --json >"$out/cranium.json" 2>"$out/cranium.err"; then
        read -r nb v1 v2 <<<"$(jget "$out/cranium.json" '"%d %s %s" % (len(j["boundaries"]), j["boundaries"][0]["physical"], j["boundaries"][-1]["physical"])')"
        [ "$nb" = 2 ] && python3 -c "import sys; a, b = map(float, sys.argv[1:]); sys.exit(not (-600 <= a <= -200 and 200 <= b <= 800))" "$v1" "$v2" ||
            bad "CT head: $nb boundaries at $v1 and $v2 HU, expected air/skin in [-600, -200] and skin/bone in [200, 800]"
    else
        bad "qvr tf auto on the CT head: $(head -1 "$out/cranium.err")"
    fi
    ok
else
    echo "test-tf-auto: note: $cranium not installed (invesalius-examples): the CT head case is skipped"
fi

# ---- 2. refusals: exit 2, one line, nothing written -----------------------------------------
refuse() { # what, args... (the output is $out/refused.tf)
    local what=$1; shift
    rm -f "$out/refused.tf"
    "$driver" "$@" >"$out/refuse.out" 2>"$out/refuse.err"
    local rc=$?
    local lines
    lines=$(wc -l <"$out/refuse.err")
    if [ $rc -ne 2 ] || [ "$lines" -ne 1 ] || [ -s "$out/refuse.out" ] || [ -e "$out/refused.tf" ]; then
        bad "$what: exit $rc, $lines stderr lines, stdout $(wc -c <"$out/refuse.out") bytes, output $( [ -e "$out/refused.tf" ] && echo written || echo absent)"
    fi
    ok
}
o=(-o "$out/refused.tf")
refuse "--boundaries 0" --demo blobs --boundaries 0 "${o[@]}"
refuse "--boundaries 17" --demo blobs --boundaries 17 "${o[@]}"
refuse "--boundaries 1.5" --demo blobs --boundaries 1.5 "${o[@]}"
refuse "--boundaries x" --demo blobs --boundaries x "${o[@]}"
refuse "--sigma 0" --demo blobs --sigma 0 "${o[@]}"
refuse "--sigma -1" --demo blobs --sigma -1 "${o[@]}"
refuse "--sigma 1e7" --demo blobs --sigma 1e7 "${o[@]}"
refuse "--sigma without a value" --demo blobs "${o[@]}" --sigma
refuse "no -o" --demo blobs
refuse "-o twice" --demo blobs "${o[@]}" -o "$out/refused2.tf"
refuse "--volume and --demo" --demo blobs --volume "$out/ct.raw" "${o[@]}"
refuse "neither --volume nor --demo" "${o[@]}"
refuse "an unknown demo" --demo nope "${o[@]}"
refuse "an unknown option" --demo blobs --frobnicate "${o[@]}"
refuse "a stray argument" --demo blobs stray "${o[@]}"
refuse "--window-pct with a demo" --demo blobs --window-pct 1,99 "${o[@]}"
refuse "--dims with a demo" --demo blobs --dims 2,2,2 "${o[@]}"
refuse "--window auto,1" --demo blobs --window auto,1 "${o[@]}"
refuse "a missing file" --volume "$out/missing.raw" --dims 4,4,4 "${o[@]}"
refuse "a raw file of the wrong size" --volume "$out/ct.raw" --dims 64,64,63 "${o[@]}"
head -c 64 /dev/zero >"$out/flat.raw"
refuse "2 voxels along z" --volume "$out/flat.raw" --dims 4,8,2 "${o[@]}"
refuse "a constant volume (no boundary)" --volume "$out/flat.raw" --dims 4,4,4 "${o[@]}"
mkdir -p "$out/adir"
refuse "-o a folder" --demo blobs -o "$out/adir"
refuse "-o the input" --volume "$out/ct.raw" --dims 64,64,64 --type i16le -o "$out/ct.raw"
# an existing output is left as it was when the command is refused
echo keep >"$out/keep.tf"
"$driver" --demo blobs --boundaries 0 -o "$out/keep.tf" >/dev/null 2>&1
[ "$(cat "$out/keep.tf")" = keep ] || bad "a refused run changed an existing output"
ok
"$driver" --help | grep -q '^usage: qvr tf auto' || bad "--help does not print the usage"
ok

# ---- 3. --window auto ----------------------------------------------------------------------
rv=(--volume "$out/range.raw" --dims 33,33,33)
"$qvr" info "$out/range.raw" --dims 33,33,33 --json >"$out/range-info.json" 2>&1 || bad "qvr info: $(head -1 "$out/range-info.json")"
"$qvr" info "$out/range.raw" --dims 33,33,33 --window auto --json >"$out/range-auto.json" 2>&1 ||
    bad "qvr info --window auto: $(head -1 "$out/range-auto.json")"
# as stored the core sees 10..202; --window auto maps the 0.5th percentile to 0 and the 99.5th
# to 255 (rounded half up, clamped), so the core's values span exactly 0..255
[ "$(jget "$out/range-info.json" '(j["min"], j["max"], j["core"]["min"], j["core"]["max"], j["core"]["windowed"])')" = "(10, 202, 10, 202, False)" ] ||
    bad "qvr info of the 10..202 volume: $(jget "$out/range-info.json" 'j["core"]')"
[ "$(jget "$out/range-auto.json" '(j["core"]["min"], j["core"]["max"], j["core"]["window_from"])')" = "(0, 255, '--window auto')" ] ||
    bad "qvr info --window auto: the core's values are not 0..255: $(jget "$out/range-auto.json" 'j["core"]')"
[ "$(jget "$out/range-auto.json" 'j["core"]["window"] == j["data_range"]["auto_window"] == [j["percentiles"]["0.5"], j["percentiles"]["99.5"]]')" = True ] ||
    bad "--window auto is not the 0.5th..99.5th percentile window: $(jget "$out/range-auto.json" '(j["core"], j["data_range"], j["percentiles"])')"
ok; ok; ok; ok
# qvr convert writes the windowed voxels: they span 0..255
"$qvr" convert "$out/range.raw" --dims 33,33,33 --window auto "$out/range-auto.raw" >/dev/null 2>"$out/conv.err" ||
    bad "qvr convert --window auto: $(head -1 "$out/conv.err")"
read -r lo hi <<<"$(od -An -tu1 -v "$out/range-auto.raw" | tr -s ' ' '\n' | grep -v '^$' | sort -n | sed -n '1p;$p' | tr '\n' ' ')"
[ "$lo" = 0 ] && [ "$hi" = 255 ] || bad "qvr convert --window auto: voxels span $lo..$hi, expected 0..255"
ok
# the gray-ramp MIP: its brightest pixel is grey(m) * alpha(m) = (m/255) * 0.5 (m/255) for the
# largest value m on a ray: as stored m <= 202 gives at most 0.314 (80 of 255); windowed, every
# value above the 99.5th percentile 183 maps to 255: 0.5 (128). raw16 is premultiplied RGBA16:
# the largest red sample. As stored, the ray nearest the centre samples within sqrt(3) voxels of
# it, where the field is above 10 + 192 e^(-3/128) = 197.6: at least 0.300 (19650).
maxred() { od -An -tu2 -v "$1" | tr -s ' ' '\n' | grep -v '^$' | awk 'NR % 4 == 1 && $1 > m { m = $1 } END { print m + 0 }'; }
"$qvr" render "${rv[@]}" --method mip --tf gray-ramp --size 48x48 --raw16 "$out/mip.rgba" 2>"$out/mip.err" &&
"$qvr" render "${rv[@]}" --method mip --tf gray-ramp --size 48x48 --window auto --raw16 "$out/mip-auto.rgba" 2>>"$out/mip.err" ||
    bad "qvr render --method mip --window auto: $(head -1 "$out/mip.err")"
m0=$(maxred "$out/mip.rgba"); m1=$(maxred "$out/mip-auto.rgba")
# tolerances: the TF's own quantisation (UQ16.16) and the 16-bit rounding, well under 1 %
within "$m0" 19650 $((20579 + 200)) && near "$m1" 32768 200 ||
    bad "gray-ramp MIP: brightest red $m0 as stored (expected 19650..20579) and $m1 with --window auto (expected 32768)"
ok
# --window auto where --window is refused, and its conflicts
for args in "--window auto --window-pct 1,99" "--window auto --window 0,10" "--window auto --window auto"; do
    # shellcheck disable=SC2086 # the option words are split on purpose
    "$qvr" info "$out/range.raw" --dims 33,33,33 $args >"$out/w.out" 2>"$out/w.err"
    [ $? -eq 2 ] && [ "$(wc -l <"$out/w.err")" -eq 1 ] && [ ! -s "$out/w.out" ] || bad "qvr info $args: not refused with one line"
    ok
done
"$qvr" render --demo blobs --window autox -o "$out/w.png" >/dev/null 2>"$out/w.err"
[ $? -eq 2 ] && [ ! -e "$out/w.png" ] && grep -q 'or auto' "$out/w.err" || bad "--window autox: $(cat "$out/w.err")"
ok
# a demo takes --window auto like --window (blobs: the window 0..108, its 99.5th percentile)
"$qvr" render --demo blobs --window auto --size 16x16 -o "$out/blobs-auto.png" 2>"$out/w.err" ||
    bad "qvr render --demo blobs --window auto: $(head -1 "$out/w.err")"
ok

# ---- 4. qvr info's data range lines --------------------------------------------------------
"$qvr" info "$out/range.raw" --dims 33,33,33 >"$out/range-info.txt" 2>&1
grep -qx 'data range:   10 .. 202; --window auto would be 11 .. 183 (the 0.5th and 99.5th percentiles)' "$out/range-info.txt" &&
    grep -qx 'core values:  10 .. 202 (of 0 .. 255)' "$out/range-info.txt" ||
    bad "qvr info's data range lines: $(grep -E '^(data range|core values)' "$out/range-info.txt")"
# the auto window is the nearest-rank percentiles of the values: recomputed here from the bytes
read -r p05 p995 <<<"$(od -An -tu1 -v "$out/range.raw" | tr -s ' ' '\n' | grep -v '^$' | sort -n |
    awk '{ v[NR] = $1 } END { a = int(0.005 * NR); if (a < 0.005 * NR) a++; b = int(0.995 * NR); if (b < 0.995 * NR) b++; print v[a], v[b] }')"
[ "$p05 $p995" = "11 183" ] || bad "the 0.5th and 99.5th percentiles of the volume are $p05 $p995, not info's 11 183"
# a constant volume: the percentiles are equal, so --window auto falls back to the full range
"$qvr" info "$out/flat.raw" --dims 4,4,4 --window auto --json >"$out/flat.json" 2>&1 ||
    bad "qvr info --window auto of a constant volume: $(head -1 "$out/flat.json")"
[ "$(jget "$out/flat.json" '(j["data_range"]["auto_window"], j["core"]["min"], j["core"]["max"])')" = "([0, 0], 0, 0)" ] &&
    grep -q 'the full range' "$out/flat.json" || bad "--window auto of a constant volume: $(jget "$out/flat.json" '(j["data_range"], j["core"])')"
ok; ok; ok

if [ $fail -ne 0 ]; then echo "test-tf-auto: FAIL (outputs in $out)"; exit 1; fi
echo "test-tf-auto: passed ($checks checks: boundaries of the CT phantom, the CT head, blob 0 and the blobs demos, the TF file, refusals, --window auto, qvr info's data range$( [ $via_qvr = 1 ] && echo '; qvr tf auto matches tf_auto_main'))"
