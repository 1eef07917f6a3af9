#!/usr/bin/env bash
# make-cases.sh OUTDIR - writes the VolPack .den bad-input cases (tests/bad-input/README.md)
# into OUTDIR, with the committed <case>.expect (qvr info's one-line message) copied beside.
# The header (VolPack's examples/denfile.c): short version 1, 27 shorts of original/extracted/
# map min, max and length (map_len at byte 50), short map_warps, int map_length, 62 bytes.
set -euo pipefail
out=${1:?usage: make-cases.sh OUTDIR}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
python3 - "$out" <<'EOF'
import os, struct, sys
out = sys.argv[1]
def header(lens, length=None, version=1, e='<'):
    x, y, z = lens
    n = x * y * z if length is None else length
    shorts = [version] + [0, 0, 0] + [x - 1, y - 1, z - 1] + [x, y, z] + \
             [0, 0, 0] + [x - 1, y - 1, z - 1] + [x, y, z] + \
             [0, 0, 0] + [x - 1, y - 1, z - 1] + [x, y, z] + [0]
    return struct.pack(e + '29h', *[((s + 32768) % 65536) - 32768 for s in shorts]) + \
        struct.pack(e + 'i', ((n + 2**31) % 2**32) - 2**31)
def w(name, data):
    open(os.path.join(out, name), 'wb').write(data)
w('short-header.den', header((2, 2, 2))[:30])
w('bad-version.den', header((2, 2, 2), version=7) + bytes(8))
w('truncated.den', header((4, 4, 4)) + bytes(10))
w('too-long.den', header((2, 2, 2)) + bytes(20))
w('truncated-big-endian.den', header((4, 4, 4), e='>') + bytes(10))
w('dims-zero.den', header((0, 4, 4)) + bytes(8))
w('dims-negative.den', header((-3, 4, 4), length=48) + bytes(48))
w('dims-over-max.den', header((4096, 1, 1)) + bytes(8))
w('length-mismatch.den', header((2, 2, 2), length=9) + bytes(8))
w('claim-8gib.den', header((2048, 2048, 2048), length=0) + bytes(8))
EOF
cp "$here"/*.expect "$out"/
