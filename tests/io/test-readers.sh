#!/usr/bin/env bash
# test-readers.sh READ_SOURCE QVR OUTDIR - the hand-written readers (NRRD through Teem,
# MetaImage, VTK legacy, VolPack den), vio_open's detection, vio_orient and `qvr info`:
#  1. every tests/io/expected/<name>.txt (its first line: reader, root, path; then the two
#     read_source lines, established once by tools/io/expect_readers.py with VTK's readers and
#     numpy) equals `read_source READER FILE --orient` on real files from Debian packages
#     (mayavi2, libvolpack1-dev; tests/data/fetch-deb.sh, never committed) and on the synthetic
#     files of tools/io/make_reader_cases.py (deterministic, regenerated here);
#  2. `read_source auto` (format detection) reads each the same as its reader;
#  3. real files of other VTK datasets are refused, exit 2, naming the DATASET the file states;
#  4. `qvr info`: the text keys, the --json object (dims as expected, percentiles equal to a
#     nearest-rank computation here on the sorted samples, --window-pct's window equal to those
#     percentiles), the raw path (--dims --offset 62) agreeing with the den reader, refusals.
set -euo pipefail
rs=${1:?usage: test-readers.sh READ_SOURCE QVR OUTDIR}
qvr=${2:?}
out=${3:?}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
mkdir -p "$out"
# Under SAN=1: Teem's own leak on a gzip NRRD that ends early (tests/lsan.supp)
export LSAN_OPTIONS="suppressions=$root/tests/lsan.supp:print_suppressions=0"
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}fast_unwind_on_malloc=0"
fail=0
n=0
bad() { echo "test-readers: FAIL: $*"; fail=1; }

debs=build/data/debs
for pkg in mayavi2 libvolpack1-dev; do
    bash "$root/tests/data/fetch-deb.sh" "$pkg" build/data >/dev/null
done
cases="$out/cases"
python3 "$root/tools/io/make_reader_cases.py" "$cases"

# 1, 2: expected lines
for exp in "$root"/tests/io/expected/*.txt; do
    name=$(basename "$exp" .txt)
    read -r reader where rel <"$exp"
    if [ "$where" = debs ]; then file="$debs/$rel"; else file="$cases/$rel"; fi
    n=$((n + 1))
    if ! "$rs" "$reader" "$file" --orient >"$out/$name.got" 2>"$out/$name.err"; then
        bad "$name: read_source $reader $file: $(cat "$out/$name.err")"; continue
    fi
    if ! diff <(tail -n +2 "$exp") "$out/$name.got" >"$out/$name.diff"; then
        bad "$name: differs from tests/io/expected/$name.txt:"; cat "$out/$name.diff"; continue
    fi
    n=$((n + 1))
    if ! "$rs" auto "$file" >"$out/$name.auto" 2>&1 || ! diff <(sed -n 2p "$exp") "$out/$name.auto" >/dev/null; then
        bad "$name: read_source auto $file does not read it as the $reader reader: $(cat "$out/$name.auto")"
    fi
done

# 3: other VTK datasets, refused naming the dataset the file states
mayavi="$debs/mayavi2/usr/lib/python3/dist-packages/mayavi/tests/data"
for f in RectGrid2 SampleStructGrid polyEx uGridEx; do
    n=$((n + 1))
    ds=$(sed -n 's/^DATASET \([A-Z_]*\).*/\1/p' "$mayavi/$f.vtk" | head -1)
    set +e; "$rs" vtk "$mayavi/$f.vtk" >/dev/null 2>"$out/$f.err"; rc=$?; set -e
    if [ "$rc" -ne 2 ] || [ "$(wc -l <"$out/$f.err")" -ne 1 ] || ! grep -q "DATASET $ds" "$out/$f.err"; then
        bad "$f.vtk: expected exit 2 and one line naming DATASET $ds, got $rc: $(cat "$out/$f.err")"
    fi
done
n=$((n + 1))
set +e; "$rs" vtk "$mayavi/texThres2.vtk" >/dev/null 2>"$out/tex.err"; rc=$?; set -e
[ "$rc" -eq 2 ] && grep -q COLOR_SCALARS "$out/tex.err" || bad "texThres2.vtk: COLOR_SCALARS not refused by name: $(cat "$out/tex.err")"

# 4: qvr info
den="$debs/libvolpack1-dev/usr/share/doc/libvolpack1-dev/examples/brainsmall.den"
n=$((n + 1))
"$qvr" info "$den" >"$out/info.txt"
for key in file format dims "stored type" spacing orientation values rescale percentiles histogram core; do
    grep -q "^$key: " "$out/info.txt" || bad "qvr info: no '$key:' line"
done
[ "$(grep -c '^ .* \.\. ' "$out/info.txt")" -eq 16 ] || bad "qvr info: not 16 histogram bins"
grep -q '^core: *u8, as stored$' "$out/info.txt" || bad "qvr info: u8 den not passed as stored"
n=$((n + 1))
"$qvr" info "$den" --json --window-pct 1,99 >"$out/info.json"
"$qvr" info "$den" --json --dims 128,128,84 --offset 62 >"$out/info-raw.json"
python3 - "$out/info.json" "$out/info-raw.json" "$den" <<'EOF' || fail=1
import json, math, sys
info = json.load(open(sys.argv[1]))
raw = json.load(open(sys.argv[2]))
data = sorted(open(sys.argv[3], 'rb').read()[62:])   # VolPack den: 62-byte header, u8 samples
n = len(data)
def pct(p):  # nearest rank: the value of rank max(1, ceil(p/100 n))
    return data[max(1, math.ceil(p / 100 * n)) - 1]
errs = []
if info['dims'] != [128, 128, 84]: errs.append('dims %s' % info['dims'])
if info['format'] != 'VolPack den' or raw['format'] != 'raw': errs.append('formats %s %s' % (info['format'], raw['format']))
for k, v in info['percentiles'].items():
    if v != pct(float(k)): errs.append('percentile %s: %s, expected %s' % (k, v, pct(float(k))))
if [info['min'], info['max']] != [data[0], data[-1]]: errs.append('range')
if sum(info['histogram']) != n: errs.append('histogram sums to %d' % sum(info['histogram']))
c = info['core']
if c['type'] != 'u8' or not c['windowed'] or c['window'] != [pct(1), pct(99)]:
    errs.append('core %s, expected u8 window %s,%s' % (c, pct(1), pct(99)))
if raw['histogram'] != info['histogram'] or raw['percentiles'] != info['percentiles']:
    errs.append('raw --dims --offset 62 differs from the den reader')
# unwindowed u8 reaches the core as stored: its values span the data's own range of 0..255
if raw['core'] != {'type': 'u8', 'windowed': False, 'min': data[0], 'max': data[-1], 'full_scale': 255}:
    errs.append('raw core %s' % raw['core'])
for e in errs: print('test-readers: FAIL: qvr info --json:', e)
sys.exit(1 if errs else 0)
EOF
# percentiles of f32 (heart.vtk, ASCII) and i16 (bin_i16.vtk, big-endian) samples: the
# 32-bit radix passes and the signed keys, against nearest rank on the sorted values here
heart="$debs/mayavi2/usr/share/doc/mayavi2/examples/mayavi/data/heart.vtk"
for f in "$heart" "$cases/bin_i16.vtk"; do
    n=$((n + 1))
    "$qvr" info "$f" --json >"$out/pct.json"
    python3 - "$out/pct.json" "$f" <<'EOF' || fail=1
import json, math, struct, sys
info = json.load(open(sys.argv[1]))
raw = open(sys.argv[2], 'rb').read()
head, _, body = raw.partition(b'LOOKUP_TABLE default\n')
if b'BINARY' in head:
    vals = list(struct.unpack('>%dh' % (len(body) // 2), body[:len(body) // 2 * 2]))
else:
    vals = [struct.unpack('f', struct.pack('f', float(t)))[0] for t in body.split()]  # as f32
vals.sort()
def pct(p):
    return vals[max(1, math.ceil(p / 100 * len(vals))) - 1]
bad = [(k, v, pct(float(k))) for k, v in info['percentiles'].items() if float('%.9g' % pct(float(k))) != v]
for b in bad: print('test-readers: FAIL: %s percentile %s: %s, expected %s' % (sys.argv[2], *b))
sys.exit(1 if bad else 0)
EOF
done
# refusals: exit 2, one line starting "qvr info: "
refuse() {
    local what=$1; shift
    n=$((n + 1))
    set +e; "$qvr" info "$@" >"$out/refuse.out" 2>"$out/refuse.err"; local rc=$?; set -e
    if [ "$rc" -ne 2 ] || [ "$(wc -l <"$out/refuse.err")" -ne 1 ] || ! grep -q "^qvr info: .*$what" "$out/refuse.err" || [ -s "$out/refuse.out" ]; then
        bad "qvr info $*: expected exit 2 and one line with '$what', got $rc: $(cat "$out/refuse.err")"
    fi
}
refuse "needs a FILE"
refuse "cannot open" "$out/no-such-file"
refuse "not a recognised volume format" "$root/README.md"
refuse "describe raw files only" "$cases/ras_i16_gzip.nrrd" --dims 2,2,2
refuse "an empty window" "$den" --window-pct 0,0.5
refuse "unknown option" "$den" --bogus
refuse "one FILE only" "$den" "$den"

# 5: this room's bad-input corpus (tests/bad-input/{raw,nrrd,meta,vtk,den}): each case exits 2
# with exactly its .expect line (@FILE@: the case's path) and writes nothing on stdout
for fmt in raw nrrd meta vtk den; do
    dir="$out/bad-input/$fmt"
    rm -rf "$dir"
    bash "$root/tests/bad-input/$fmt/make-cases.sh" "$dir"
    for exp in "$dir"/*.expect; do
        c=$(basename "$exp" .expect)
        file=$(ls "$dir/$c".* | grep -v '\.expect$\|\.args$' | head -1)
        args=()
        [ -f "$dir/$c.args" ] && read -r -a args <"$dir/$c.args"
        n=$((n + 1))
        set +e; "$qvr" info "$file" "${args[@]}" >"$dir/$c.out" 2>"$dir/$c.err"; rc=$?; set -e
        want=$(sed "s|@FILE@|$file|g" "$exp")
        if [ "$rc" -ne 2 ] || [ "$(cat "$dir/$c.err")" != "$want" ] || [ -s "$dir/$c.out" ]; then
            bad "bad-input/$fmt/$c: exit $rc, stderr: $(cat "$dir/$c.err") (expected: $want)"
        fi
    done
done

if [ "$fail" -ne 0 ]; then
    echo "test-readers: FAILED"
    exit 1
fi
echo "test-readers: $n checks passed ($(ls "$root"/tests/io/expected/*.txt | wc -l) expected files)"
