#!/usr/bin/env bash
# tests/host/test-host-tf.sh QVR TEST_TF OUTDIR - `qvr tf` (make test-tf; SAN=1 on the sanitizer
# build). TEST_TF is build/tests/host/test_tf, whose `preset NAME TYPE` and `points FILE TYPE`
# print control points as raw integers (UQ24.8 value, UQ16.16 r g b a):
#  1. qvr tf list names every preset of the database (the issue's CT and MRI ones among them) with
#     a modality and a data range; for each preset and type, qvr tf show | tf_parse_file gives
#     exactly the preset's points, and the output states the source and how to window;
#  2. qvr tf import of tests/data/tf/paraview-sample.json and slicer-sample.xml: the expected
#     points (worked out by hand in the comments), --name, --range, --type u16, the notes on
#     stderr for what is ignored or approximated;
#  3. broken inputs (malformed JSON and XML, missing keys, values not ascending, counts that do
#     not add up, unreadable files, bad options): exit 2, one line on stderr, no output written
#     and an existing output left as it was;
#  4. 2D TF files (qvr tf show2d): the sample parses; every refusal is one line, exit 2.
set -uo pipefail
qvr=${1:?usage: test-host-tf.sh QVR TEST_TF OUTDIR}
ttf=${2:?}
out=${3:?}
data=$(cd "$(dirname "$0")/../data/tf" && pwd)
qvr=$(cd "$(dirname "$qvr")" && pwd)/$(basename "$qvr")
ttf=$(cd "$(dirname "$ttf")" && pwd)/$(basename "$ttf")
rm -rf "$out"
mkdir -p "$out"
cd "$out" || exit 1
fail=0
checks=0
bad() { echo "test-host-tf: FAIL: $*"; fail=1; }
check() { checks=$((checks + 1)); }

# ---- 1. list and show ----------------------------------------------------------------------
check
"$qvr" tf list >list.txt 2>list.err || bad "qvr tf list: exit $? ($(cat list.err))"
[ -s list.err ] && bad "qvr tf list wrote to stderr: $(cat list.err)"
head -1 list.txt | grep -q '^name *modality *data range *description' ||
    bad "qvr tf list: no header line: $(head -1 list.txt)"
names=$(tail -n +2 list.txt | awk '{print $1}')
count=$(echo "$names" | wc -l)
check
[ "$count" -ge 13 ] || bad "qvr tf list: $count presets, expected at least 13"
for want in vtk-ramp vtk-tent gray-ramp ct-bone ct-skin mri ct-muscle ct-vessels ct-lung \
    mri-brain mri-t1 mri-t2; do
    check
    grep -q "^$want " list.txt || bad "qvr tf list lacks $want"
done
check
grep -Eq '^ct-lung +CT +-1000\.\.2000 HU ' list.txt || bad "ct-lung: modality or range: $(grep ct-lung list.txt)"
check
grep -Eq '^mri-t2 +MRI +0\.\.100 % of window ' list.txt || bad "mri-t2: $(grep mri-t2 list.txt)"
for n in $names; do
    for t in u8 u16; do
        check
        if ! "$qvr" tf show "$n" --type $t >"$n-$t.tf" 2>show.err; then
            bad "qvr tf show $n --type $t: $(cat show.err)"; continue
        fi
        [ -s show.err ] && bad "qvr tf show $n wrote to stderr: $(cat show.err)"
        "$ttf" preset "$n" $t >want.txt || bad "test_tf preset $n $t failed"
        if ! "$ttf" points "./$n-$t.tf" $t >got.txt 2>parse.err; then
            bad "qvr tf show $n --type $t does not parse: $(cat parse.err)"; continue
        fi
        cmp -s want.txt got.txt || bad "qvr tf show $n --type $t parses to other points: $(diff want.txt got.txt | head -4 | tr '\n' ' ')"
        grep -q '^# source: ' "$n-$t.tf" || bad "qvr tf show $n: no source line"
        grep -q "^# defined for .* onto the core's 0\.\.$([ $t = u8 ] && echo 255 || echo 65535) " "$n-$t.tf" ||
            bad "qvr tf show $n --type $t: no 'defined for' line"
    done
done
check
grep -q 'render with --window -1000,2000' ct-vessels-u8.tf || bad "ct-vessels: no --window usage"
check
grep -q 'render with --window-pct 1,99' mri-t1-u8.tf || bad "mri-t1: no --window-pct usage"
# the u16 form is the same curve: ct-bone's 110 (u8) is 28270 (= 110 * 257)
check
grep -q '^28270 ' ct-bone-u16.tf || bad "ct-bone --type u16: no point at 28270"

# ---- 2. import -------------------------------------------------------------------------------
# imported NAME WANT ARGS...: qvr tf import ARGS... -o NAME.tf exits 0 and NAME.tf parses to the
# points in the string WANT (lines of raw integers); the stderr is left in NAME.err.
imported() {
    local name=$1 want=$2 type=u8
    shift 2
    case " $* " in *" --type u16 "*) type=u16 ;; esac
    check
    rm -f "$name.tf"
    if ! "$qvr" tf import "$@" -o "$name.tf" >"$name.out" 2>"$name.err"; then
        bad "qvr tf import $* failed: $(cat "$name.err")"; return
    fi
    grep -q "^wrote $name.tf: " "$name.out" || bad "qvr tf import $*: no summary: $(cat "$name.out")"
    "$ttf" points "./$name.tf" $type >"$name.got" 2>&1 || bad "$name.tf does not parse: $(cat "$name.got")"
    printf '%s\n' "$want" >"$name.want"
    cmp -s "$name.want" "$name.got" ||
        bad "qvr tf import $*: points differ: $(diff "$name.want" "$name.got" | tr '\n' ' ')"
}
# qvr-test-warm, range 0..1 -> 0..255: breakpoints 0, 0.25, 0.5, 1 -> values 0, 63.75, 127.5,
# 255 (x256: 0 16320 32640 65280); colour at 0.25 (0.5, 0.25, 0); opacity at 0.5 0.8 (0.25/0.75)
# = 0.26667 -> 17476, at 1 0.8 -> 52429
imported warm "0 0 0 0 0
16320 32768 16384 0 0
32640 65536 32768 0 17476
65280 65536 65536 65536 52429" "$data/paraview-sample.json"
grep -q 'note: the file holds 2 presets; took the first, "qvr-test-warm"' warm.err ||
    bad "no note about the first of 2 presets: $(cat warm.err)"
# qvr-test-shaped, -1..1: midpoint 0.25 at sharpness 0 adds (-0.75, 0.25) -> 31.875 (8160); the
# sharpness-1 segment 0..1 (midpoint 0.5) is a step at 0.5 -> 191.25 (48960) twice; colour linear
# in t = (x+1)/2 from (0.2, 0.3, 0.8) to (0.7, 0.1, 0.15)
imported shaped "0 13107 19661 52429 0
8160 17203 18022 47104 16384
32640 29491 13107 31130 32768
48960 37683 9830 20480 32768
48960 37683 9830 20480 65536
65280 45875 6554 9830 65536" "$data/paraview-sample.json" --name qvr-test-shaped
check
grep -q 'ColorSpace "Diverging" ignored' shaped.err || bad "no ColorSpace note: $(cat shaped.err)"
grep -q 'holds 2' shaped.err && bad "a note about several presets although --name was given"
# qvr-test-bone, effectiveRange -1000..2000 -> 0..255: x 200 -> 102 (26112), 700 -> 144.5
# (36992); colour at 200: (0.3, 0.2, 0.1) + 12/17 (0.6, 0.6, 0.6)
imported bone "0 19661 13107 6554 0
26112 47417 40864 34310 0
36992 58982 52429 45875 39322
65280 65536 65536 65536 58982" "$data/slicer-sample.xml"
check
grep -q 'note: shade=1 ignored: .*--ambient 0.2 --diffuse 0.8 --specular 0.3 --shininess 20' bone.err ||
    bad "no shading note: $(cat bone.err)"
grep -q gradientOpacity bone.err && bad "a note about a gradient opacity that is 1 everywhere"
# --range -1000,1000 clips at 1000: opacity 0.6 + 0.3 (300/1300), colour 0.9 + 0.1 (300/1300)
imported bone-range "0 19661 13107 6554 0
39168 47417 40864 34310 0
55488 58982 52429 45875 39322
65280 60495 55454 50412 43859" "$data/slicer-sample.xml" --name qvr-test-bone --range -1000,1000
# qvr-test-step, no effectiveRange: the points' extent 0..400 onto u16; the opacity step at 100
# (16383.75 -> 4194240) twice; colour at 100: (0.75, 0, 0.25)
imported step "0 65536 0 0 0
4194240 49152 0 16384 0
4194240 49152 0 16384 32768
16776960 0 0 65536 32768" "$data/slicer-sample.xml" --name qvr-test-step --type u16
check
grep -q 'note: gradientOpacity ignored' step.err || bad "no gradientOpacity note: $(cat step.err)"
check
grep -q 'render with --window 0,400' step.tf || bad "step.tf: no --window usage"

# ---- 3. broken inputs ------------------------------------------------------------------------
# refused PATTERN ARGS...: qvr ARGS... exits 2 with one line on stderr matching PATTERN, writes
# nothing to stdout, and keep.tf (an existing output) is unchanged.
echo "0 0 0 0 0" >keep.orig
refused() {
    local pat=$1
    shift
    check
    cp keep.orig keep.tf
    "$qvr" "$@" >refused.out 2>refused.err
    local rc=$? lines
    lines=$(wc -l <refused.err)
    [ $rc -eq 2 ] || bad "qvr $*: exit status $rc, expected 2 ($(cat refused.err))"
    [ "$lines" -eq 1 ] || bad "qvr $*: $lines lines on stderr, expected 1: $(cat refused.err)"
    [ -s refused.out ] && bad "qvr $*: wrote to stdout: $(head -2 refused.out)"
    cmp -s keep.orig keep.tf || bad "qvr $*: changed the existing output keep.tf"
    grep -Eq -- "$pat" refused.err || bad "qvr $*: the message lacks '$pat': $(cat refused.err)"
}
imp() { local pat=$1 f=$2; shift 2; refused "$pat" tf import "$f" "$@" -o keep.tf; }
printf '[{"Name": "x", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]' >trunc.json
imp 'trunc.json: line 1: not valid JSON: unexpected end of file' trunc.json
printf '[{"Name": "x",\n "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1],}]\n' >comma.json
imp 'comma.json: line 2: not valid JSON' comma.json
printf '[{"Name": "x"}]\n' >norgb.json
imp 'preset "x": no "RGBPoints"' norgb.json
printf '[{"RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]}]\n' >noname.json
imp 'no "Name"' noname.json
printf '[{"Name": "x", "RGBPoints": [0, 0, 0, 0, 1, 1, 1]}]\n' >seven.json
imp '"RGBPoints" has 7 numbers; expected a positive multiple of 4' seven.json
printf '[{"Name": "x", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1, 0.5, 1, 1, 1]}]\n' >desc.json
imp 'colour point 3: x = 0.5 is below the previous .*must not decrease' desc.json
printf '[{"Name": "x", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1], "Points": [0, 0, 0.5, 0, 1, 1, 0.5, 0, 0.5, 1, 0.5, 0]}]\n' >descop.json
imp '"Points" point 3: x = 0.5 is below .*must not decrease' descop.json
printf '[{"Name": "x", "RGBPoints": [0, 0, 0, 0, 1, 1.5, 1, 1]}]\n' >big.json
imp 'red 1.5 outside \[0,1\]' big.json
printf '[{"Name": "x", "RGBPoints": [0, 0, "0", 0, 1, 1, 1, 1]}]\n' >str.json
imp '"RGBPoints"\[2\] is not a number' str.json
printf '[{"Name": "x", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1], "Points": [0, 0, 2, 0, 1, 1, 0.5, 0]}]\n' >mid.json
imp 'midpoint 2, sharpness 0; both must be in \[0,1\]' mid.json
printf '[1, 2, 3]\n' >nums.json
imp 'no preset: expected a JSON list of objects' nums.json
imp 'no preset named "nope" \(the file holds 2' "$data/paraview-sample.json" --name nope
printf '<MRML>\n<VolumeProperty name="a" scalarOpacity="4 0 0 1 1"\n' >open.xml
imp 'open.xml:2: not valid XML: unclosed token' open.xml
printf '<MRML><VolumeProperty name="a" scalarOpacity="4 0 0 1 1"/></MRML>\n' >nocolour.xml
imp 'VolumeProperty "a": no colorTransfer attribute' nocolour.xml
printf '<MRML><VolumeProperty name="a" scalarOpacity="8 0 0 1 1 2" colorTransfer="4 0 1 1 1"/></MRML>\n' >count.xml
imp 'scalarOpacity announces 8 numbers and holds 5' count.xml
printf '<MRML><VolumeProperty name="a" scalarOpacity="3 0 0 1" colorTransfer="4 0 1 1 1"/></MRML>\n' >odd.xml
imp 'scalarOpacity must start with the count .* multiple of 2' odd.xml
printf '<MRML><VolumeProperty name="a" scalarOpacity="6 0 0 100 1 50 0" colorTransfer="4 0 1 1 1"/></MRML>\n' >descx.xml
imp 'opacity point 3: x = 50 is below the previous point.s 100; values must not decrease' descx.xml
printf '<MRML><VolumeProperty name="a" scalarOpacity="4 0 0 1 1" colorTransfer="4 0 1 1 x"/></MRML>\n' >nan.xml
imp 'colorTransfer: not a number: "x"' nan.xml
printf '<MRML><Other/></MRML>\n' >none.xml
imp 'no <VolumeProperty> element' none.xml
imp 'no VolumeProperty named "nope"' "$data/slicer-sample.xml" --name nope
imp 'missing.json: cannot open: No such file' missing.json
mkdir -p adir
imp 'adir: cannot read: Is a directory' adir
printf 'value r g b a\n' >plain.txt
imp 'plain.txt: neither ParaView JSON .* nor 3D Slicer XML' plain.txt
printf '[\0]' >nul.json
imp 'nul.json: not a text file' nul.json
imp '--range 5,1: expected LO,HI' "$data/slicer-sample.xml" --range 5,1
imp '--range abc: expected LO,HI' "$data/slicer-sample.xml" --range abc
refused 'import: expected -o OUT.tf' tf import "$data/slicer-sample.xml"
cp "$data/slicer-sample.xml" self.xml
refused 'self.xml: the output is the input' tf import self.xml -o self.xml
cmp -s self.xml "$data/slicer-sample.xml" || bad "import onto its own input changed it"
refused 'show nope: not a preset \(vtk-ramp, ' tf show nope
refused '--type u12: expected u8 or u16' tf show ct-bone --type u12
refused 'list: unexpected argument x' tf list x
refused '--name does not apply to qvr tf show' tf show ct-bone --name x
refused 'unknown subcommand frob' tf frob
refused 'expected a subcommand' tf

# ---- 4. 2D TF files ----------------------------------------------------------------------------
check
if "$qvr" tf show2d "$data/iso-and-rect.tf2d" >s2d.out 2>s2d.err; then
    grep -q '257 x 33 nodes (value x |g|), gmag-max 64 (UQ24.8 16384)' s2d.out ||
        bad "qvr tf show2d: $(cat s2d.out)"
    grep -q 'largest opacity 1$' s2d.out || bad "qvr tf show2d: the rect's opacity 1 missing: $(cat s2d.out)"
else
    bad "qvr tf show2d iso-and-rect.tf2d: $(cat s2d.err)"
fi
t2d() { local pat=$1; shift; printf "$@" >bad.tf2d; refused "bad.tf2d:?[0-9]*:? ?$pat" tf show2d bad.tf2d; }
t2d "not a 2D TF file: the first line must be .qvr-tf2d 1." 'gmag-max 4\n'
t2d "qvr-tf2d version other than 1: only version 1" 'qvr-tf2d 2\n'
t2d "unknown line \"box\"" 'qvr-tf2d 1\ngmag-max 4\nbox 1 2\n'
t2d "rect takes 8 numbers, not 7" 'qvr-tf2d 1\ngmag-max 4\nrect 0 10 0 4 1 1 1\n'
t2d "rect values 0..300: need 0 <= V0 <= V1 <= 255 \(the u8 voxel range\)" 'qvr-tf2d 1\ngmag-max 4\nrect 0 300 0 4 1 1 1 1\n'
t2d "rect \|g\| 3..1: need 0 <= G0 <= G1" 'qvr-tf2d 1\ngmag-max 4\nrect 0 10 3 1 1 1 1 1\n'
t2d "iso width 0 outside \(0, 65536\]" 'qvr-tf2d 1\ngmag-max 4\niso 10 0 1 1 1 1\n'
t2d "a = 2 outside \[0,1\]" 'qvr-tf2d 1\ngmag-max 4\niso 10 1 1 1 1 2\n'
t2d "gmag-max given twice" 'qvr-tf2d 1\ngmag-max 4\ngmag-max 5\n'
t2d "gmag-max 0 outside \(0, 65536\]" 'qvr-tf2d 1\ngmag-max 0\n'
t2d "no gmag-max line" 'qvr-tf2d 1\niso 10 1 1 1 1 1\n'
t2d "no rect or iso line" 'qvr-tf2d 1\ngmag-max 4\n'
t2d "not a number: \"1x\"" 'qvr-tf2d 1\ngmag-max 1x\n'
t2d "empty: expected a first line" '# nothing\n'
refused 'nofile.tf2d: cannot open' tf show2d nofile.tf2d
# the same rect is fine for u16
check
printf 'qvr-tf2d 1\ngmag-max 4\nrect 0 300 0 4 1 1 1 1\n' >u16.tf2d
"$qvr" tf show2d u16.tf2d --type u16 >/dev/null 2>u16.err || bad "a u16 rect to 300 refused: $(cat u16.err)"

echo "test-host-tf: $checks checks, $([ $fail -eq 0 ] && echo 0 || echo some) failed"
exit $fail
