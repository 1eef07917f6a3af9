#!/usr/bin/env bash
# tests/host/test-host-defects.sh QVR OUTDIR - what a new user found wrong with the command line,
# each checked so that the old behaviour fails (make test-host; SAN=1 on the sanitizer build):
#  1. a TF file's parse error is one line, without the line's CR or LF;
#  2. one file named twice (-o and --raw16, also through another name or a symlink, an output
#     that is the input) is refused;
#  3. outputs that are not regular files (device nodes made here with mknod, never /dev/*
#     themselves): a null device and a FIFO are written in place and stay what
#     they were, a "full" device fails with one line and exit 2, a symlink to a file stays a link
#     and its target gets the image, - writes standard output;
#  4. qvr stream: a missing --dump-dir or device is exit 2 with one line and no summary; a frame
#     that cannot be written mid-stream is exit 3, one line, no summary;
#  5. options the mode ignores are refused, one line naming the option;
#  6. messages name the real limit (anisotropy, --unit-distance range) and qvr help shows them;
#  7. qvr help lists the stream options; qvr CMD --help / -h / qvr help CMD per command;
#  8. a repeated option is refused; a preset name with a file of that name present: the preset,
#     with a one-line note; ./NAME reads the file;
#  9. a flat volume renders (exit 0) with a one-line warning.
set -uo pipefail
qvr=${1:?usage: test-host-defects.sh QVR OUTDIR}
out=${2:?}
qvr=$(cd "$(dirname "$qvr")" && pwd)/$(basename "$qvr")
rm -rf "$out"
mkdir -p "$out"
out=$(cd "$out" && pwd)
cd "$out" || exit 1
fail=0
checks=0
bad() { echo "test-host-defects: FAIL: $*"; fail=1; }

# refused WORD... : qvr WORD... exits 2 with one line on stderr that contains $EXPECT (a
# grep -E pattern; default: the first option word), and writes no refused.png.
refused() {
    rm -f refused.png
    "$qvr" "$@" >refused.out 2>refused.err
    local rc=$? lines
    lines=$(wc -l <refused.err)
    checks=$((checks + 1))
    [ $rc -eq 2 ] || bad "qvr $*: exit status $rc, expected 2 ($(cat refused.err))"
    [ "$lines" -eq 1 ] || bad "qvr $*: $lines lines on stderr, expected 1: $(cat refused.err)"
    [ -e refused.png ] && bad "qvr $*: wrote refused.png"
    local want=${EXPECT:-}
    if [ -z "$want" ]; then
        local w
        for w in "$@"; do case $w in -*) want=${w%%=*}; break ;; esac; done
    fi
    grep -Eq -- "$want" refused.err || bad "qvr $*: the message lacks '$want': $(cat refused.err)"
}
r() { refused render --demo blobs --size 16x16 "$@" -o refused.png; }

# ---- 1. TF parse errors: one line, CR/LF stripped ---------------------------------------------
printf '0 0 0 0 0\r\n128 abc 1 1 1\r\n255 1 1 1 1\r\n' >crlf.tf
EXPECT='crlf.tf:2: not a number: "abc"' r --tf ./crlf.tf
grep -q $'\r' refused.err && bad "the TF message carries a CR"
printf '0 0 0 0 0\n12x 1 1 1 1\n' >lf.tf
EXPECT='lf.tf:2: not a number: "12x"' r --tf ./lf.tf
printf '0 0 0 0 0\n%s 1 1 1 1\n' "$(printf 'z%.0s' $(seq 40))" >long.tf
EXPECT='"z{20}"\.\.\.' r --tf ./long.tf

# a value holding a newline is quoted with '?': still one line
EXPECT='--method a\?b: expected one of' r --method $'a\nb'
EXPECT='--tf \./no\?file: not a preset' r --tf $'./no\nfile'
EXPECT='--dump-dir a\?b' refused stream --demo blobs --size 16x16 --dump-dir $'a\nb'

# ---- 2. one file named twice ----------------------------------------------------------------
EXPECT='name the same file' refused render --demo blobs --size 8x8 -o same.png --raw16 same.png
[ -e same.png ] && bad "-o same.png --raw16 same.png wrote same.png"
mkdir -p sub
EXPECT='name the same file' refused render --demo blobs --size 8x8 -o same.png --raw16 sub/../same.png
: >exists.png
ln -sf exists.png alias.png
EXPECT='name the same file' refused render --demo blobs --size 8x8 -o exists.png --raw16 alias.png
[ -s exists.png ] && bad "exists.png was written although refused"
"$qvr" render --demo blobs --size 8x8 --raw16 vol.raw >/dev/null 2>&1
EXPECT='name the same file' refused render --volume vol.raw --dims 16,16,4 -o vol.raw
cp crlf.tf keep.tf
EXPECT='name the same file' refused render --demo blobs --tf ./keep.tf -o keep.tf
cmp -s crlf.tf keep.tf || bad "the TF file was overwritten"

# ---- 3. outputs that are not regular files ---------------------------------------------------
# The devices are this test's own nodes (mknod, as root), never /dev/null and /dev/full
# themselves: a broken qvr renaming over them must not break the machine.
if mknod null c 1 3 2>/dev/null && mknod full c 1 7 2>/dev/null; then
    "$qvr" render --demo blobs --size 8x8 -o null 2>err.txt
    rc=$?; checks=$((checks + 1))
    [ $rc -eq 0 ] && [ ! -s err.txt ] && [ -c null ] || bad "-o null (/dev/null's node): exit $rc, $(cat err.txt)"
    EXPECT='full: write failed: No space left on device' refused render --demo blobs --size 8x8 --raw16 full
    [ -c full ] || bad "--raw16 full: the device node was replaced"
    # the device fails before the regular file is renamed into place: nothing written
    rm -f ok.png
    EXPECT='full: write failed' refused render --demo blobs --size 8x8 -o ok.png --raw16 full
    [ -e ok.png ] && bad "-o ok.png --raw16 full (/dev/full's node) left ok.png"
    ls ok.png.tmp* >/dev/null 2>&1 && bad "a temporary file was left behind"
    ln -sf null devlink
    "$qvr" render --demo blobs --size 8x8 -o devlink 2>err.txt || bad "-o devlink (-> null): $(cat err.txt)"
    [ -L devlink ] && [ -c null ] || bad "-o devlink replaced the link or the device"
    checks=$((checks + 1))
else
    echo "test-host-defects: SKIP the device outputs: mknod needs root"
fi
# symlink to a regular file: the link stays, the target is the new image
"$qvr" render --demo blobs --size 8x8 -o direct.png >/dev/null 2>&1
: >target.png
ln -sf target.png link.png
"$qvr" render --demo blobs --size 8x8 -o link.png 2>err.txt
checks=$((checks + 1))
[ -L link.png ] || bad "-o link.png replaced the symlink"
cmp -s target.png direct.png || bad "-o link.png did not write the image into its target"
# a dangling symlink is refused, the link kept
ln -sf nowhere.png dangling.png
EXPECT='dangling.png: a symbolic link to nothing' refused render --demo blobs --size 8x8 -o dangling.png
[ -L dangling.png ] || bad "the dangling link was replaced"
# - is standard output, byte-identical to the file
"$qvr" render --demo blobs --size 8x8 -o - >stdout.png 2>err.txt
checks=$((checks + 1))
cmp -s stdout.png direct.png || bad "-o - did not write the PNG to standard output: $(cat err.txt)"
EXPECT='standard output' refused render --demo blobs --size 8x8 -o - --stats
# a FIFO: written in place (a reader gets the image); without a reader: one line, exit 2
mkfifo fifo
timeout 20 cat fifo >fifo.png &
reader=$!
"$qvr" render --demo blobs --size 8x8 -o fifo 2>err.txt || bad "-o fifo: $(cat err.txt)"
wait $reader
checks=$((checks + 1))
[ -p fifo ] || bad "-o fifo replaced the FIFO"
cmp -s fifo.png direct.png || bad "the FIFO's reader did not get the PNG"
EXPECT='fifo: cannot open for writing: a FIFO without a reader' refused render --demo blobs --size 8x8 -o fifo
EXPECT='is a folder' refused render --demo blobs --size 8x8 -o sub

# ---- 4. qvr stream: exit statuses, no summary after an error ---------------------------------
s() { refused stream --demo blobs --size 16x16 --frames 2 "$@"; }
EXPECT='--dump-dir /nonexistent/x: No such file' s --dump-dir /nonexistent/x
[ -s refused.out ] && bad "stream --dump-dir /nonexistent/x printed a summary: $(cat refused.out)"
EXPECT='--device /dev/qvr-no-such-video: No such file' s --device /dev/qvr-no-such-video
[ -s refused.out ] && bad "stream to a missing device printed a summary"
EXPECT='--device .*not a character device' s --device "$out/crlf.tf"
EXPECT='--dump-dir .*not a folder' s --dump-dir "$out/crlf.tf"
EXPECT='give --device' s
EXPECT='give either --device or --dump-dir' s --device sub --dump-dir sub
EXPECT='--quiet applies to --device only' s --dump-dir sub --quiet
EXPECT='--late applies to --device only' s --dump-dir sub --late stretch
EXPECT='--format does not apply to qvr stream' s --dump-dir sub --format gray8
# frame 1 cannot be written (a folder has its name): exit 3, one line naming it, no summary
mkdir -p dump/frame-0001.yuyv
"$qvr" stream --demo blobs --size 16x16 --frames 3 --dump-dir dump >stream.out 2>stream.err
rc=$?; checks=$((checks + 1))
[ $rc -eq 3 ] || bad "stream, frame 1 unwritable: exit $rc, expected 3"
[ "$(wc -l <stream.err)" -eq 1 ] && grep -q 'frame-0001.yuyv.*(1 frames written)' stream.err ||
    bad "stream, frame 1 unwritable: stderr $(cat stream.err)"
[ -s stream.out ] && bad "stream printed a success summary after an error: $(cat stream.out)"
[ -f dump/frame-0000.yuyv ] || bad "stream did not write frame 0 before the failure"
# a good stream still prints its summary and exits 0
mkdir -p good
"$qvr" stream --demo blobs --size 16x16 --frames 2 --dump-dir good >stream.out 2>stream.err
rc=$?; checks=$((checks + 1))
[ $rc -eq 0 ] && grep -q '^qvr stream: 2 frames' stream.out && [ ! -s stream.err ] ||
    bad "a good stream: exit $rc, $(cat stream.out stream.err)"

# ---- 5. options the chosen mode ignores -------------------------------------------------------
EXPECT='--tf does not apply to --method sabella' r --method sabella --tf gray-ramp
EXPECT='--gamma does not apply to --method raycast' r --gamma 2
EXPECT='--tau does not apply to --method mip' r --method mip --tau 2
EXPECT='--gamma' refused reference --demo blobs --size 8x8 --method mip --gamma 2 -o refused.png
EXPECT='--unit-distance does not apply to --method mip' r --method mip --unit-distance 2
EXPECT='--step does not apply to --integrate cell' r --integrate cell --step 0.5
EXPECT='--order does not apply to --method mip' r --method mip --order b2f
EXPECT='--ert does not apply to --method mip' r --method mip --ert 0.9
EXPECT='--ert does not apply to --order b2f' r --order b2f --ert 0.9
EXPECT='--integrate preint does not apply to --method mip' r --method mip --integrate preint
EXPECT='--dither applies to rgb565' r --dither
EXPECT='--dither applies to rgb565' r --dither --format gray8
EXPECT='--dither does not apply to qvr reference' refused reference --demo blobs --size 8x8 --format rgb565 --dither -o refused.png
EXPECT='--refine-levels applies only with --refine' r --refine-levels 2
EXPECT='--fov applies to --perspective only' r --fov 40
EXPECT='--view-height applies to the orthographic' r --perspective --view-height 40
EXPECT='--background applies to the -o image only' refused render --demo blobs --size 8x8 --background 1,1,1 --raw16 refused.rgba
EXPECT='--format applies to the -o image only' refused render --demo blobs --size 8x8 --format gray8 --stats
EXPECT='--tolerance does not apply to qvr render' r --tolerance 0.001
EXPECT='--window-pct describes a --volume FILE' r --window-pct 1,99
EXPECT='--dims describes a --volume FILE' r --dims 4,4,4
EXPECT='--type describes a raw file' refused render --volume vol.raw --type u16le -o refused.png
EXPECT='--fps does not apply to qvr render' r --fps 10
# and what applies is still taken (the outputs exist)
for opts in "--method sabella --gamma 2 --tau 3" "--method mip --integrate cell" \
    "--integrate preint --step 0.5" "--perspective --fov 40" "--format rgb565 --dither" \
    "--order b2f" "--ert 0.9 --unit-distance 2"; do
    # shellcheck disable=SC2086
    "$qvr" render --demo blobs --size 16x16 $opts -o ok.png 2>err.txt || bad "render $opts refused: $(cat err.txt)"
    checks=$((checks + 1))
done

# ---- 6. messages name the real limit ------------------------------------------------------------
EXPECT='--spacing 0.001,1,1000: largest/smallest spacing is 1e\+06, above the core.s anisotropy limit 4096' r --spacing 0.001,1,1000
EXPECT='--spacing 0,1,1: expected 3 comma-separated numbers SX,SY,SZ \(each in \(0, 10000\]' r --spacing 0,1,1
EXPECT='--unit-distance 0.001: expected a number in \[1/16, 1024\]' r --unit-distance 0.001
EXPECT='--step 8: expected a number in \[1/1024, 4\]' r --step 8
EXPECT='--threads 0: expected an integer in 1..256' r --threads 0
EXPECT='--size 5000x10: expected WxH, each 1..4096' refused render --demo blobs --size 5000x10 -o refused.png
EXPECT='--method phong: expected one of raycast, sabella, mip, splat, hsplat' r --method phong
EXPECT='--kernel-radius 5: expected a number in \[0\.5, 4\]' r --method splat --kernel-radius 5
EXPECT='--kernel does not apply to --method raycast, which casts rays and splats nothing' r --kernel cone
EXPECT='--step does not apply to --method hsplat, which splats voxels in object order and casts no rays' r --method hsplat --step 2
EXPECT='--fps 0: expected a number in \[0.1, 1000\]' s --dump-dir sub --fps 0
"$qvr" render --demo blobs --size 16x16 --spacing 1,1,4096 -o ok.png 2>err.txt ||
    bad "--spacing 1,1,4096 (exactly the anisotropy limit) refused: $(cat err.txt)"
# the help shows the same limits
"$qvr" help render >help-render.txt
for want in 'largest/smallest at most 4096' '\[1/16, 1024\]' '2048 voxels per axis' '1\.\.256' \
    '\(0, 10000\]'; do
    grep -Eq -- "$want" help-render.txt || bad "qvr help render does not show '$want'"
    checks=$((checks + 1))
done

# ---- 7. help -----------------------------------------------------------------------------------
"$qvr" help >help.txt
for opt in --device --dump-dir --fps --frames --period --animate --pix --late --io --timeout --quiet \
    --window-pct --refine --tolerance --kernel --kernel-radius --splat-rows --lod-error --lod-pixels; do
    grep -q -- "^  $opt " help.txt || bad "qvr help does not list $opt"
    checks=$((checks + 1))
done
for cmd in render reference stream; do
    for form in "$cmd --help" "$cmd -h" "help $cmd" "$cmd --demo blobs --help"; do
        # shellcheck disable=SC2086
        "$qvr" $form >h.txt 2>h.err
        rc=$?; checks=$((checks + 1))
        [ $rc -eq 0 ] && [ ! -s h.err ] && grep -q -- '^  --size ' h.txt ||
            bad "qvr $form: exit $rc, $(head -2 h.err)"
    done
done
"$qvr" help stream >h.txt
grep -q -- '^  --device ' h.txt || bad "qvr help stream lacks --device"
grep -q -- '^  -o ' h.txt && bad "qvr help stream lists -o (not a stream option)"
grep -q -- '^  --tolerance ' h.txt && bad "qvr help stream lists --tolerance"
"$qvr" help render >h.txt
grep -q -- '^  --device ' h.txt && bad "qvr help render lists --device"
grep -q -- '^  --tolerance ' h.txt && bad "qvr help render lists --tolerance (reference only)"
"$qvr" help reference >h.txt
grep -q -- '^  --threads ' h.txt && bad "qvr help reference lists --threads"
grep -q -- '^  --tolerance ' h.txt || bad "qvr help reference lacks --tolerance"
for cmd in info convert export-c compare; do
    "$qvr" help $cmd >h.txt 2>h.err && [ -s h.txt ] || bad "qvr help $cmd: $(cat h.err)"
    checks=$((checks + 1))
done
EXPECT='unknown command' refused help nosuch
checks=$((checks + 6))

# ---- 8. repeats and preset names ---------------------------------------------------------------
EXPECT='--tf is given twice' r --tf vtk-ramp --tf mri
EXPECT='--size is given twice' r --size 8x8
EXPECT='--frames is given twice' s --dump-dir sub --frames 3
EXPECT='give either --ortho or --perspective' r --ortho --perspective
EXPECT='give either --stats or --stats-json' r --stats --stats-json
EXPECT='give either --window or --window-pct' r --window 0,100 --window-pct 1,2
EXPECT='give either --demo or --volume' r --volume vol.raw --dims 16,16,4
printf '0 1 0 0 0.5\n255 1 0 0 0.5\n' >mri
"$qvr" render --demo blobs --size 16x16 --tf mri -o preset.png 2>note.txt
rc=$?; checks=$((checks + 1))
[ $rc -eq 0 ] && [ "$(wc -l <note.txt)" -eq 1 ] && grep -q 'note: --tf mri is the preset mri, not the file ./mri' note.txt ||
    bad "--tf mri with ./mri present: exit $rc, $(cat note.txt)"
"$qvr" render --demo blobs --size 16x16 --tf ./mri -o file.png 2>err.txt || bad "--tf ./mri: $(cat err.txt)"
"$qvr" render --demo blobs --size 16x16 --tf vtk-ramp -o other.png 2>/dev/null
cmp -s preset.png file.png && bad "--tf mri and --tf ./mri gave the same image (the file was not read)"
rm -f mri
"$qvr" render --demo blobs --size 16x16 --tf mri -o preset2.png 2>err.txt
[ ! -s err.txt ] && cmp -s preset.png preset2.png || bad "--tf mri without a file: a note, or another image"
checks=$((checks + 2))

# ---- 9. flat volumes ----------------------------------------------------------------------------
head -c 1000 /dev/urandom >flat.raw
for dims in 1,1,1000 1000,1,1 10,100,1; do
    "$qvr" render --volume flat.raw --dims $dims -o flat.png 2>flat.err
    rc=$?; checks=$((checks + 1))
    [ $rc -eq 0 ] && [ -s flat.png ] || bad "--dims $dims: exit $rc ($(cat flat.err))"
    [ "$(wc -l <flat.err)" -eq 1 ] && grep -q 'warning: the volume is flat' flat.err ||
        bad "--dims $dims: no one-line flat warning: $(cat flat.err)"
done
head -c 1000 /dev/urandom >solid.raw
"$qvr" render --volume solid.raw --dims 10,10,10 -o solid.png 2>solid.err
[ ! -s solid.err ] || bad "a 10x10x10 volume warned: $(cat solid.err)"
checks=$((checks + 1))

if [ $fail -ne 0 ]; then echo "test-host-defects: FAIL (outputs in $out)"; exit 1; fi
echo "test-host-defects: passed ($checks checks: TF messages, paths named twice, device/FIFO/symlink outputs, stream statuses, inapplicable options, limits, help, repeats, presets, flat volumes)"
