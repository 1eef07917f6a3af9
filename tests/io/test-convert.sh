#!/usr/bin/env bash
# tests/io/test-convert.sh QVR OUTDIR CC "CFLAGS" CORE_LIB [PORT_VOL_DIR] - `qvr convert` and
# `qvr export-c`
# (make test-convert; make SAN=1 test-convert runs it on the sanitizer build, CFLAGS then holds
# the sanitizer flags for the C programs built here).
#  1. round trips: raw -> nrrd -> raw and raw -> nhdr -> raw give the same bytes (u8, u16; u16be
#     input comes out little-endian); the NRRD keeps the spacing exactly and records the window.
#  2. --resample box on brainsmall.den (raw, --dims 128,128,84 --offset 62) to 64,64,42 equals
#     the 2x2x2 mean rounded half up computed here in Python, and (when git has it) the removed
#     tools/vol2c --downsample 2, compiled from the commit before its removal, value for value.
#     Non-integer factors (down and up) equal an exact rational area average (Python
#     fractions), and the spacing scales by n_in / n_out. The port test volumes (PORT_VOL_DIR:
#     ml41.c, ml41u16.c, brain64.c from mk/ports.mk's export-c rules, and its ml41.raw) have the
#     dims, type, Q16.16 spacing, name and voxel values that tools/vol2c gave the same inputs.
#  3. --resample tent equals the exact trilinear value at the cell centres (Python fractions),
#     rounded half up.
#  4. --crop box equals slicing; --crop auto with --threshold and with --tf (a preset and a TF
#     file, u8 and u16) equals the box of the voxels an independent rule calls non-empty.
#  5. export-c: the generated .c/.h compile with -std=c99 -Wall -Wextra -Werror -pedantic; a
#     program linking them sees the right dims, type, Q16.16 spacing, label and values; with
#     --blocks, NAME_block_minmax equals what qvr_init builds (tests/io/test_export_blocks.c).
#     --max-bytes refuses with the largest fitting --resample, which then passes.
#  6. refusals: exit 2, exactly one line on stderr, no output file and no temporary left.
set -uo pipefail
qvr=${1:?usage: test-convert.sh QVR OUTDIR CC CFLAGS CORE_LIB}
out=${2:?}
cc=${3:-cc}
cflags=${4:-}
corelib=${5:?}
portvol=${6:-}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
rm -rf "$out"
mkdir -p "$out"
fail=0
checks=0
bad() { echo "test-convert: FAIL: $*"; fail=1; }
ok() { checks=$((checks + 1)); }

# ---- the independent computations (Python, exact rationals) --------------------------------
py="$out/expect.py"
cat >"$py" <<'EOF'
import struct, sys, random
from fractions import Fraction as F

def load(path, dims, bpv, offset=0):
    data = open(path, 'rb').read()[offset:]
    n = dims[0] * dims[1] * dims[2]
    assert len(data) == n * bpv, (path, len(data), n * bpv)
    return list(data) if bpv == 1 else list(struct.unpack('<%dH' % n, data))

def save(path, vals, bpv):
    with open(path, 'wb') as f:
        f.write(bytes(vals) if bpv == 1 else struct.pack('<%dH' % len(vals), *vals))

def half_up(x):  # floor(x + 1/2) of a Fraction
    return (x + F(1, 2)).__floor__()

def idx(d, i, j, k):
    return i + d[0] * (j + d[1] * k)

def box_weights(n_in, n_out, i):
    # output cell [i f, (i+1) f), f = n_in / n_out; input voxel a is [a, a+1)
    lo, hi = F(i * n_in, n_out), F((i + 1) * n_in, n_out)
    w = {}
    for a in range(n_in):
        ov = min(hi, a + 1) - max(lo, a)
        if ov > 0:
            w[a] = ov
    return w

def tent_weights(n_in, n_out, i):
    x = F(2 * i + 1, 2) * F(n_in, n_out) - F(1, 2)   # the cell centre in voxel coordinates
    x = max(F(0), min(F(n_in - 1), x))
    a = x.__floor__()
    t = x - a
    w = {a: 1 - t}
    if t:
        w[a + 1] = t
    return w

def resample(vals, d, nd, weights):
    ws = [[weights(d[a], nd[a], i) for i in range(nd[a])] for a in range(3)]
    outv = []
    for k in range(nd[2]):
        for j in range(nd[1]):
            for i in range(nd[0]):
                s = F(0); tot = F(0)
                for c, wz in ws[2][k].items():
                    for b, wy in ws[1][j].items():
                        for a, wx in ws[0][i].items():
                            w = wz * wy * wx
                            s += w * vals[idx(d, a, b, c)]
                            tot += w
                outv.append(half_up(s / tot))
    return outv

def cmd_gen(path, bpv, nx, ny, nz, seed):
    rnd = random.Random(int(seed))
    top = 255 if int(bpv) == 1 else 65535
    n = int(nx) * int(ny) * int(nz)
    save(path, [rnd.randint(0, top) for _ in range(n)], int(bpv))

def cmd_brain_box(src, dst):
    d = (128, 128, 84)
    v = load(src, d, 1, 62)
    o = []
    for k in range(42):
        for j in range(64):
            for i in range(64):
                s = sum(v[idx(d, 2 * i + a, 2 * j + b, 2 * k + c)]
                        for c in (0, 1) for b in (0, 1) for a in (0, 1))
                o.append((s + 4) // 8)  # the mean of 8, rounded half up
    save(dst, o, 1)

def cmd_resample(src, bpv, dims, ndims, filt, dst):
    bpv = int(bpv)
    d = [int(x) for x in dims.split(',')]
    nd = [int(x) for x in ndims.split(',')]
    v = load(src, d, bpv)
    save(dst, resample(v, d, nd, box_weights if filt == 'box' else tent_weights), bpv)

def cmd_crop(src, bpv, dims, box, dst):
    bpv = int(bpv)
    d = [int(x) for x in dims.split(',')]
    b = [int(x) for x in box.split(',')]
    v = load(src, d, bpv)
    save(dst, [v[idx(d, i, j, k)] for k in range(b[2], b[5]) for j in range(b[1], b[4])
               for i in range(b[0], b[3])], bpv)

def cmd_content_box(src, bpv, dims, rule):
    # rule: "gt:V" (non-empty = value > V)
    bpv = int(bpv)
    d = [int(x) for x in dims.split(',')]
    v = load(src, d, bpv)
    lim = int(rule.split(':')[1])
    lo = [None] * 3; hi = [None] * 3
    for k in range(d[2]):
        for j in range(d[1]):
            for i in range(d[0]):
                if v[idx(d, i, j, k)] > lim:
                    for a, p in enumerate((i, j, k)):
                        lo[a] = p if lo[a] is None else min(lo[a], p)
                        hi[a] = p if hi[a] is None else max(hi[a], p)
    print(','.join(str(x) for x in lo + [h + 1 for h in hi]))

def cmd_fit(dims, bpv, maxb):
    d = [int(x) for x in dims.split(',')]
    bpv = int(bpv); maxb = int(maxb)
    m0 = max(d)
    for m in range(m0, 0, -1):
        o = [max(1, half_up(F(x * m, m0))) for x in d]
        if o[0] * o[1] * o[2] * bpv <= maxb:
            print('%d,%d,%d %d' % (o[0], o[1], o[2], o[0] * o[1] * o[2] * bpv))
            return

def cmd_nrrd_spacings(path):
    for line in open(path, 'rb').read().split(b'\n'):
        if line.startswith(b'spacings:'):
            print(' '.join(repr(float(x)) for x in line.split()[1:]))

def cmd_widen(src, dst):
    save(dst, [x * 257 for x in open(src, 'rb').read()], 2)

def cmd_swap16(src, dst):
    b = open(src, 'rb').read()
    open(dst, 'wb').write(bytes(b[i ^ 1] for i in range(len(b))))

globals()['cmd_' + sys.argv[1]](*sys.argv[2:])
EOF
P() { python3 "$py" "$@"; }

# Runs qvr ... expecting success; $1 names the check.
run_ok() {
    local what=$1; shift
    if ! "$qvr" "$@" >"$out/last.log" 2>&1; then
        bad "$what: qvr $* failed: $(head -1 "$out/last.log")"
        return 1
    fi
    return 0
}
same() { # what, file a, file b
    if cmp -s "$2" "$3"; then ok; else bad "$1: $2 and $3 differ"; fi
}

# ---- 1. round trips --------------------------------------------------------------------------
P gen "$out/u8.raw" 1 7 5 3 1
P gen "$out/u16.raw" 2 7 5 3 2
P swap16 "$out/u16.raw" "$out/u16be.raw"
run_ok "u8 raw -> nrrd" convert "$out/u8.raw" --dims 7,5,3 --spacing 0.3,0.7,1.1 "$out/u8.nrrd" &&
    run_ok "u8 nrrd -> raw" convert "$out/u8.nrrd" "$out/u8-back.raw" &&
    same "u8 raw -> nrrd -> raw" "$out/u8.raw" "$out/u8-back.raw"
if [ -f "$out/u8.nrrd" ]; then
    sp=$(P nrrd_spacings "$out/u8.nrrd")
    [ "$sp" = "0.3 0.7 1.1" ] && ok || bad "u8.nrrd spacings are '$sp', expected 0.3 0.7 1.1 exactly"
    run_ok "nrrd -> nrrd" convert "$out/u8.nrrd" "$out/u8-again.nrrd" &&
        { [ "$(P nrrd_spacings "$out/u8-again.nrrd")" = "0.3 0.7 1.1" ] && ok ||
          bad "nrrd -> nrrd did not keep the spacing: $(P nrrd_spacings "$out/u8-again.nrrd")"; }
fi
run_ok "u16 raw -> nrrd" convert "$out/u16.raw" --dims 7,5,3 --type u16le "$out/u16.nrrd" &&
    run_ok "u16 nrrd -> raw" convert "$out/u16.nrrd" "$out/u16-back.raw" &&
    same "u16 raw -> nrrd -> raw" "$out/u16.raw" "$out/u16-back.raw"
run_ok "u16 raw -> nhdr" convert "$out/u16.raw" --dims 7,5,3 --type u16le "$out/u16d.nhdr" &&
    run_ok "u16 nhdr -> raw" convert "$out/u16d.nhdr" "$out/u16d-back.raw" &&
    same "u16 raw -> nhdr -> raw" "$out/u16.raw" "$out/u16d-back.raw"
[ -f "$out/u16d.raw" ] && grep -aq '^data file: .*u16d.raw' "$out/u16d.nhdr" && ok ||
    bad "u16d.nhdr: no data file u16d.raw beside it, or the header does not name it"
run_ok "u16be raw -> raw" convert "$out/u16be.raw" --dims 7,5,3 --type u16be "$out/u16-from-be.raw" &&
    same "u16be input written little-endian" "$out/u16.raw" "$out/u16-from-be.raw"
# a window is recorded in the NRRD header
run_ok "windowed u16 -> nrrd" convert "$out/u16.raw" --dims 7,5,3 --type u16le --window 1000,60000 "$out/win.nrrd" &&
    { grep -aq '^qvr_window:=1000,60000$' "$out/win.nrrd" && ok || bad "win.nrrd lacks qvr_window:=1000,60000"; }

# ---- 2. box resampling -----------------------------------------------------------------------
if bash "$root/tests/data/fetch-brainsmall.sh" "$root/build/data" >"$out/fetch.log" 2>&1; then
    brain="$root/build/data/brainsmall.den"
    P brain_box "$brain" "$out/brain64-py.raw"
    run_ok "brain64 box" convert "$brain" --dims 128,128,84 --offset 62 --resample 64,64,42 \
        "$out/brain64.nrrd" &&
        run_ok "brain64 nrrd -> raw" convert "$out/brain64.nrrd" "$out/brain64.raw" &&
        same "brain64: qvr --resample 64,64,42 box vs the Python 2x2x2 mean" "$out/brain64.raw" "$out/brain64-py.raw"
    [ "$(P nrrd_spacings "$out/brain64.nrrd" 2>/dev/null)" = "2.0 2.0 2.0" ] && ok ||
        bad "brain64.nrrd spacing is not 2 2 2"
    # the removed tools/vol2c, from the last commit that has it (skipped outside a git checkout)
    vol2c_commit=9b43a15
    if git -C "$root" cat-file -e "$vol2c_commit:tools/vol2c.c" 2>/dev/null; then
        git -C "$root" show "$vol2c_commit:tools/vol2c.c" >"$out/vol2c.c"
        "$cc" -std=c11 -O2 "$out/vol2c.c" -lm -o "$out/vol2c" &&
            "$out/vol2c" --input "$brain" --dims 128,128,84 --offset 62 --downsample 2 --name brain64 \
                --symbol test_volume -o "$out/brain64-vol2c.c" &&
            run_ok "export-c brain64" export-c "$brain" --dims 128,128,84 --offset 62 --resample 64,64,42 \
                --name test_volume --label brain64 -o "$out/brain64-export.c" &&
            "$cc" -std=c99 $cflags -I"$root/src" "$here/dump_export.c" "$out/brain64-vol2c.c" -o "$out/dump-vol2c" &&
            "$cc" -std=c99 $cflags -I"$root/src" "$here/dump_export.c" "$out/brain64-export.c" -o "$out/dump-export" &&
            a=$("$out/dump-vol2c" "$out/brain64-vol2c.u16") && b=$("$out/dump-export" "$out/brain64-export.u16") &&
            { [ "$a" = "$b" ] && ok || bad "brain64: vol2c says '$a', export-c says '$b'"; } &&
            same "brain64: export-c vs the old vol2c --downsample 2 (values)" "$out/brain64-vol2c.u16" "$out/brain64-export.u16" ||
            bad "brain64: building or running the old vol2c comparison failed"
    else
        echo "test-convert: SKIP the comparison with the old tools/vol2c (no git history here)"
    fi
else
    bad "cannot fetch brainsmall.den: $(tail -1 "$out/fetch.log")"
fi
# the port test volumes (mk/ports.mk) against tools/vol2c's output for the same inputs, the
# arguments being those of the old mk/ports.mk rules; brain64 now leaves out brainsmall's first
# and last two slices (mk/ports.mk: --crop 0,0,2,128,128,82), which vol2c cannot: it is given
# the same slices cut out of the file (the 62-byte header, then slices 2..81 of 128x128 bytes)
if [ -n "$portvol" ] && [ -x "$out/vol2c" ]; then
    slice=$((128 * 128))
    { head -c 62 "$portvol/brainsmall.den" && tail -c +$((62 + 2 * slice + 1)) "$portvol/brainsmall.den" |
        head -c $((80 * slice)); } >"$out/brainsmall-z2-82.den"
    for c in "ml41 $portvol/ml41.raw --dims 41,41,41" "ml41u16 $portvol/ml41.raw --dims 41,41,41 --to-u16" \
             "brain64 $out/brainsmall-z2-82.den --dims 128,128,80 --offset 62 --downsample 2"; do
        set -- $c
        v=$1 src=$2; shift 2
        if "$out/vol2c" --input "$src" "$@" --name "$v" --symbol test_volume -o "$out/port-$v-vol2c.c" &&
            "$cc" -std=c99 $cflags -I"$root/src" "$here/dump_export.c" "$out/port-$v-vol2c.c" -o "$out/dump-port-$v-vol2c" &&
            "$cc" -std=c99 -Wall -Wextra -Werror -pedantic $cflags -I"$root/src" "$here/dump_export.c" "$portvol/$v.c" -o "$out/dump-port-$v" &&
            a=$("$out/dump-port-$v-vol2c" "$out/port-$v-vol2c.u16") && b=$("$out/dump-port-$v" "$out/port-$v.u16"); then
            [ "$a" = "$b" ] && ok || bad "port volume $v: vol2c gave '$a', export-c '$b'"
            same "port volume $v: values, export-c vs vol2c" "$out/port-$v-vol2c.u16" "$out/port-$v.u16"
        else
            bad "port volume $v: building or running the comparison failed"
        fi
    done
elif [ -n "$portvol" ]; then
    echo "test-convert: SKIP the port volumes' comparison with the old tools/vol2c (no git history)"
fi
# non-integer factors, down and up, u8 and u16, against exact rational area averages
for c in "u8.raw 1 7,5,3 3,2,2" "u8.raw 1 7,5,3 5,3,4" "u16.raw 2 7,5,3 4,5,1" "u16.raw 2 7,5,3 14,10,6"; do
    set -- $c
    type=$([ "$2" = 1 ] && echo u8 || echo u16le)
    name=box-${1%.raw}-${4//,/x}
    P resample "$out/$1" "$2" "$3" "$4" box "$out/$name-py.raw"
    run_ok "$name" convert "$out/$1" --dims "$3" --type "$type" --resample "$4" --filter box "$out/$name.raw" &&
        same "$name: qvr box vs exact area average" "$out/$name.raw" "$out/$name-py.raw"
done
# the spacing scales with n_in / n_out: 7 -> 3 at 0.3, 5 -> 2 at 0.7, 3 -> 4 at 1.1
run_ok "box spacing" convert "$out/u8.nrrd" --resample 3,2,4 "$out/box-sp.nrrd" &&
    { sp=$(P nrrd_spacings "$out/box-sp.nrrd")
      want=$(python3 -c "print(' '.join(repr(s * a / b) for s, a, b in ((0.3, 7, 3), (0.7, 5, 2), (1.1, 3, 4))))")
      [ "$sp" = "$want" ] && ok || bad "box spacing: '$sp', expected '$want'"; }

# ---- 3. tent resampling ----------------------------------------------------------------------
for c in "u8.raw 1 7,5,3 4,9,2" "u8.raw 1 7,5,3 1,1,1" "u16.raw 2 7,5,3 13,3,5"; do
    set -- $c
    type=$([ "$2" = 1 ] && echo u8 || echo u16le)
    name=tent-${1%.raw}-${4//,/x}
    P resample "$out/$1" "$2" "$3" "$4" tent "$out/$name-py.raw"
    run_ok "$name" convert "$out/$1" --dims "$3" --type "$type" --resample "$4" --filter tent "$out/$name.raw" &&
        same "$name: qvr tent vs exact trilinear at the cell centres" "$out/$name.raw" "$out/$name-py.raw"
done

# ---- 4. crop ---------------------------------------------------------------------------------
P crop "$out/u8.raw" 1 7,5,3 1,2,0,6,5,2 "$out/crop-py.raw"
run_ok "crop box" convert "$out/u8.raw" --dims 7,5,3 --crop 1,2,0,6,5,2 "$out/crop.raw" &&
    same "crop 1,2,0,6,5,2 vs slicing" "$out/crop.raw" "$out/crop-py.raw"
# crop then resample (the documented order)
P resample "$out/crop-py.raw" 1 5,3,2 2,2,2 box "$out/crop-rs-py.raw"
run_ok "crop + resample" convert "$out/u8.raw" --dims 7,5,3 --crop 1,2,0,6,5,2 --resample 2,2,2 "$out/crop-rs.raw" &&
    same "crop then resample" "$out/crop-rs.raw" "$out/crop-rs-py.raw"
# an island of content: a u8 volume 12x10x9 of values <= 80 (0, 40, 80 on the borders) with
# voxels 81 and 200 inside; non-empty under --threshold 80 and under vtk-ramp (alpha 0 up to 80)
# is value > 80.
python3 - "$out/island.raw" 1 <<'EOF'
import sys, struct
path, bpv = sys.argv[1], int(sys.argv[2])
d = (12, 10, 9)
v = [(i * 7 + j * 3 + k) % 3 * 40 for k in range(d[2]) for j in range(d[1]) for i in range(d[0])]
def put(i, j, k, x): v[i + d[0] * (j + d[1] * k)] = x
put(3, 2, 4, 81); put(8, 6, 2, 200); put(5, 7, 6, 81)
open(path, 'wb').write(bytes(v))
EOF
P widen "$out/island.raw" "$out/island16.raw"
want=$(P content_box "$out/island.raw" 1 12,10,9 gt:80)
for c in "threshold --threshold 80" "vtk-ramp --tf vtk-ramp"; do
    set -- $c
    P crop "$out/island.raw" 1 12,10,9 "$want" "$out/auto-py.raw"
    run_ok "crop auto $1" convert "$out/island.raw" --dims 12,10,9 --crop auto "$2" "$3" "$out/auto-$1.raw" &&
        same "crop auto $2 $3 (box $want)" "$out/auto-$1.raw" "$out/auto-py.raw"
done
# a TF file: alpha 0 up to 100, > 0 from 101 (non-empty = value > 100 keeps only the 200 voxel)
printf '0 0 0 0 0\n100 1 1 1 0\n101 1 1 1 0.5\n255 1 1 1 0.5\n' >"$out/step.tf"
want100=$(P content_box "$out/island.raw" 1 12,10,9 gt:100)
P crop "$out/island.raw" 1 12,10,9 "$want100" "$out/auto-file-py.raw"
run_ok "crop auto tf file" convert "$out/island.raw" --dims 12,10,9 --crop auto --tf "$out/step.tf" "$out/auto-file.raw" &&
    same "crop auto --tf step.tf (box $want100)" "$out/auto-file.raw" "$out/auto-file-py.raw"
# u16: vtk-ramp scaled by 257 has alpha 0 up to 80 * 257 = 20560; the widened island has 20560
# on its borders and 81 * 257 = 20817 inside
P crop "$out/island16.raw" 2 12,10,9 "$want" "$out/auto16-py.raw"
run_ok "crop auto u16 tf" convert "$out/island16.raw" --dims 12,10,9 --type u16le --crop auto --tf vtk-ramp "$out/auto16.raw" &&
    same "crop auto --tf vtk-ramp on u16 (box $want)" "$out/auto16.raw" "$out/auto16-py.raw"
want16=$(P content_box "$out/island16.raw" 2 12,10,9 gt:20816)
P crop "$out/island16.raw" 2 12,10,9 "$want16" "$out/auto16t-py.raw"
run_ok "crop auto u16 threshold" convert "$out/island16.raw" --dims 12,10,9 --type u16le --crop auto --threshold 20816 "$out/auto16t.raw" &&
    same "crop auto --threshold 20816 on u16 (box $want16)" "$out/auto16t.raw" "$out/auto16t-py.raw"

# ---- 5. export-c -----------------------------------------------------------------------------
ccx() { "$cc" -std=c99 -Wall -Wextra -Werror -pedantic $cflags -I"$root/src" "$@"; }
# u8 with a label that needs escapes, u16 with blocks and odd dims, a 1-voxel-thick volume
run_ok "export-c u8" export-c "$out/u8.raw" --dims 7,5,3 --spacing 0.3,0.7,1.1 --name vol_u8 \
    --label 'say "hi" ??= \ ok' -o "$out/vol_u8.c" &&
    ccx -c "$out/vol_u8.c" -o "$out/vol_u8.o" &&
    ccx -DEXPORT_NAME=vol_u8 "$here/dump_export.c" "$out/vol_u8.o" -o "$out/dump_u8" &&
    line=$("$out/dump_u8" "$out/vol_u8.u16") && ok || bad "export-c u8: compile or run failed"
q=$(python3 -c "import math; print(' '.join(str(math.floor(s * 65536 + 0.5)) for s in (0.3, 0.7, 1.1)))")
[ "${line:-}" = "dims 7 5 3 type u8 spacing $q name say \"hi\" ??= \\ ok" ] && ok ||
    bad "export-c u8: the program sees '${line:-}'"
P widen "$out/u8.raw" "$out/u8-as16.raw"   # the dump writes values as u16 little-endian
python3 -c "
import sys; b = open(sys.argv[1], 'rb').read(); open(sys.argv[2], 'wb').write(b''.join(bytes((x, 0)) for x in b))" \
    "$out/u8.raw" "$out/u8-le16.raw"
same "export-c u8 values" "$out/vol_u8.u16" "$out/u8-le16.raw"
run_ok "export-c u16 blocks" export-c "$out/u16.raw" --dims 7,5,3 --type u16le --resample 17,9,10 \
    --filter tent --blocks --name vol16 -o "$out/vol16.c" &&
    ccx -c "$out/vol16.c" -o "$out/vol16.o" &&
    ccx -DEXPORT_NAME=vol16 "$here/dump_export.c" "$out/vol16.o" -o "$out/dump16" &&
    line=$("$out/dump16" "$out/vol16.u16") && ok || bad "export-c u16: compile or run failed"
P resample "$out/u16.raw" 2 7,5,3 17,9,10 tent "$out/vol16-py.raw"
same "export-c u16 values (tent 17,9,10)" "$out/vol16.u16" "$out/vol16-py.raw"
blocks_test() { # name of an exported file pair with --blocks, symbol
    ccx -I"$out" -DEXPORT_HEADER="\"$1.h\"" -DEXPORT_NAME="$2" "$here/test_export_blocks.c" \
        "$out/$1.c" "$corelib" -o "$out/blocks-$1" && "$out/blocks-$1" >"$out/blocks-$1.log" 2>&1 &&
        ok || bad "export-c --blocks $1: $(cat "$out/blocks-$1.log" 2>/dev/null | head -1)"
}
[ -f "$out/vol16.c" ] && blocks_test vol16 vol16
run_ok "export-c thin" export-c "$out/u8.raw" --dims 7,5,3 --crop 0,0,1,7,5,2 --blocks --name thin -o "$out/thin.c" &&
    blocks_test thin thin
if [ -n "${brain:-}" ]; then
    run_ok "export-c brain blocks" export-c "$brain" --dims 128,128,84 --offset 62 --resample 64,64,42 \
        --blocks --name brain -o "$out/brain.c" && blocks_test brain brain
    # --max-bytes: the refusal names the largest fitting resample (same rule, in Python)
    fit=$(P fit 128,128,84 1 200000)
    "$qvr" export-c "$brain" --dims 128,128,84 --offset 62 --max-bytes 200000 --name b -o "$out/b.c" \
        >/dev/null 2>"$out/max.err"
    rc=$?
    want="qvr export-c: volume 128x128x84 u8 is 1376256 bytes, over --max-bytes 200000: --resample ${fit% *} fits (${fit#* } bytes)"
    [ $rc = 2 ] && [ "$(cat "$out/max.err")" = "$want" ] && [ ! -e "$out/b.c" ] && ok ||
        bad "--max-bytes: rc $rc, message '$(cat "$out/max.err")', expected '$want'"
    run_ok "the suggested resample fits" export-c "$brain" --dims 128,128,84 --offset 62 --max-bytes 200000 \
        --resample "${fit% *}" --name b -o "$out/b.c"
fi

# ---- 6. refusals -----------------------------------------------------------------------------
mkdir -p "$out/ref"
mkfifo "$out/ref/fifo.raw"
mkdir "$out/ref/dir.nrrd"
ln -s /dev/null "$out/ref/null.raw"
cp "$out/u8.raw" "$out/ref/in.raw"
listing() { (cd "$out/ref" && ls -lA --time-style=+%s | sed 1d | sort); }
refuse() { # what, args... (the outputs are in $out/ref; nothing there may change)
    local what=$1; shift
    local before after rc
    before=$(listing)
    "$qvr" "$@" >"$out/ref.out" 2>"$out/ref.err" </dev/null
    rc=$?
    after=$(listing)
    local lines
    lines=$(wc -l <"$out/ref.err")
    if [ $rc != 2 ] || [ "$lines" != 1 ] || [ -s "$out/ref.out" ] || [ "$before" != "$after" ]; then
        bad "$what: rc $rc (want 2), $lines stderr lines (want 1), stdout $(wc -c <"$out/ref.out") bytes, folder $( [ "$before" = "$after" ] && echo unchanged || echo CHANGED): $(head -2 "$out/ref.err" | tr '\n' '|')"
    else
        ok
    fi
}
R=$out/ref
IN=(convert "$R/in.raw" --dims 7,5,3)
refuse "resample 0"           "${IN[@]}" --resample 0,4,4 "$R/o.raw"
refuse "resample two counts"  "${IN[@]}" --resample 4,4 "$R/o.raw"
refuse "resample too large"   "${IN[@]}" --resample 3000,4,4 "$R/o.raw"
refuse "resample not numbers" "${IN[@]}" --resample a,b,c "$R/o.raw"
refuse "resample negative"    "${IN[@]}" --resample -4,4,4 "$R/o.raw"
refuse "filter unknown"       "${IN[@]}" --resample 4,4,4 --filter cubic "$R/o.raw"
refuse "filter without resample" "${IN[@]}" --filter tent "$R/o.raw"
refuse "crop beyond x"        "${IN[@]}" --crop 0,0,0,8,5,3 "$R/o.raw"
refuse "crop beyond z"        "${IN[@]}" --crop 0,0,0,7,5,4 "$R/o.raw"
refuse "crop empty box"       "${IN[@]}" --crop 3,0,0,3,5,3 "$R/o.raw"
refuse "crop five numbers"    "${IN[@]}" --crop 0,0,0,7,5 "$R/o.raw"
refuse "crop auto alone"      "${IN[@]}" --crop auto "$R/o.raw"
refuse "threshold without crop auto" "${IN[@]}" --threshold 3 "$R/o.raw"
refuse "tf without crop auto" "${IN[@]}" --tf vtk-ramp "$R/o.raw"
refuse "threshold and tf"     "${IN[@]}" --crop auto --threshold 3 --tf vtk-ramp "$R/o.raw"
refuse "threshold too large"  "${IN[@]}" --crop auto --threshold 70000 "$R/o.raw"
refuse "tf unknown"           "${IN[@]}" --crop auto --tf no-such-preset "$R/o.raw"
refuse "all empty (threshold)" "${IN[@]}" --crop auto --threshold 255 "$R/o.raw"
printf '0 0 0 0 0\n255 1 1 1 0\n' >"$out/clear.tf"
refuse "all empty (tf)"       "${IN[@]}" --crop auto --tf "$out/clear.tf" "$R/o.raw"
refuse "to-u16 on u16"        convert "$out/u16.raw" --dims 7,5,3 --type u16le --to-u16 "$R/o.raw"
refuse "OUT a FIFO"           "${IN[@]}" "$R/fifo.raw"
refuse "OUT a folder"         "${IN[@]}" "$R/dir.nrrd"
refuse "OUT a link to /dev/null" "${IN[@]}" "$R/null.raw"
refuse "OUT /dev/null"        "${IN[@]}" /dev/null
refuse "OUT -"                "${IN[@]}" -
refuse "OUT unknown ending"   "${IN[@]}" "$R/o.png"
refuse "IN == OUT"            "${IN[@]}" "$R/in.raw"
refuse "IN == OUT (other spelling)" "${IN[@]}" "$R/../ref/in.raw"
refuse "unknown option"       "${IN[@]}" --bogus "$R/o.raw"
refuse "missing OUT"          "${IN[@]}"
refuse "missing IN file"      convert "$R/nothing.raw" --dims 7,5,3 "$R/o.raw"
refuse "truncated raw"        convert "$R/in.raw" --dims 7,5,4 "$R/o.raw"
E=(export-c "$R/in.raw" --dims 7,5,3)
refuse "NAME starts with a digit" "${E[@]}" --name 1abc -o "$R/o.c"
refuse "NAME with a dash"     "${E[@]}" --name a-b -o "$R/o.c"
refuse "NAME empty"           "${E[@]}" --name "" -o "$R/o.c"
refuse "NAME a keyword"       "${E[@]}" --name int -o "$R/o.c"
refuse "-o name with a quote" "${E[@]}" --name v -o "$R/o\"x.c"
refuse "NAME missing"         "${E[@]}" -o "$R/o.c"
refuse "-o not .c"            "${E[@]}" --name v -o "$R/o.txt"
refuse "-o /dev/null"         "${E[@]}" --name v -o /dev/null
mkfifo "$R/pipe.h"
refuse "the .h is a FIFO"     "${E[@]}" --name v -o "$R/pipe.c"
refuse "label not ASCII"      "${E[@]}" --name v --label "$(printf 'a\tb')" -o "$R/o.c"
refuse "max-bytes 0"          "${E[@]}" --name v --max-bytes 0 -o "$R/o.c"
refuse "max-bytes too small"  "${E[@]}" --name v --max-bytes 104 -o "$R/o.c"
refuse "spacing beyond the core's anisotropy" "${E[@]}" --name v --spacing 0.001,1000,1 -o "$R/o.c"
refuse "export-c IN == OUT"   export-c "$R/in.raw" --dims 7,5,3 --name v -o "$R/in.raw"
[ -p "$R/fifo.raw" ] && [ -d "$R/dir.nrrd" ] && [ -L "$R/null.raw" ] && ok ||
    bad "a refused non-regular output was replaced"

if [ $fail = 0 ]; then
    echo "test-convert: all $checks checks passed"
else
    echo "test-convert: FAILED ($checks checks passed)"
    exit 1
fi
