#!/usr/bin/env bash
# make-cases.sh OUTDIR - writes the NRRD bad-input cases (tests/bad-input/README.md) into
# OUTDIR, with the committed <case>.expect (qvr info's one-line message) copied beside them.
set -euo pipefail
out=${1:?usage: make-cases.sh OUTDIR}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
python3 - "$out" <<'EOF'
import gzip, os, struct, sys
out = sys.argv[1]
def w(name, header, data=b''):
    open(os.path.join(out, name), 'wb').write(header.encode() + data)
def hdr(sizes, typ='unsigned char', extra='', enc='raw', dim=None):
    d = dim if dim is not None else len(sizes.split())
    return ('NRRD0004\ntype: %s\ndimension: %d\nsizes: %s\n%sencoding: %s\nendian: little\n\n'
            % (typ, d, sizes, extra, enc))
w('truncated.nrrd', hdr('4 4 4'), bytes(10))
# samples of a fixed pseudo-random sequence, so that the stream is long; cut in its middle
lcg = [0]
def rnd():
    lcg[0] = (lcg[0] * 1103515245 + 12345) & 0x7fffffff
    return lcg[0] >> 16 & 0xff
z = gzip.compress(bytes(rnd() for _ in range(4096)), mtime=0)
w('gzip-ends-early.nrrd', hdr('16 16 16', enc='gzip'), z[:len(z) // 2])
w('dims-zero.nrrd', hdr('0 4 4'), bytes(16))
w('dims-over-max.nrrd', hdr('4096 1 1'), bytes(16))
w('dims-overflow-64.nrrd', hdr('4294967296 4294967296 4294967296'), bytes(16))
w('claim-64gib.nrrd', hdr('2048 2048 2048', typ='double'), bytes(16))
w('unknown-type.nrrd', hdr('2 2 2', typ='quaternion'), bytes(16))
w('nan-float.nrrd', hdr('2 1 1', typ='float'), struct.pack('<ff', 0.5, float('nan')))
w('inf-double.nrrd', hdr('1 1 2', typ='double'), struct.pack('<dd', float('inf'), 0.5))
w('spacing-zero.nrrd', hdr('2 2 2', extra='spacings: 0 1 1\n'), bytes(8))
w('spacing-huge.nrrd', hdr('2 2 2', extra='spacings: 1 1e300 1\n'), bytes(8))
w('space-direction-zero.nrrd',
  hdr('2 2 2', extra='space: left-posterior-superior\nspace directions: (0,0,0) (0,1,0) (0,0,1)\n'),
  bytes(8))
w('space-direction-nan.nrrd',
  hdr('2 2 2', extra='space: right-anterior-superior\nspace directions: (1,0,0) (0,nan,0) (0,0,1)\n'),
  bytes(8))
w('vector-first-axis.nrrd', hdr('3 2 2 2', extra='kinds: 3-vector domain domain domain\n'), bytes(24))
w('four-axes.nrrd', hdr('2 2 2 2'), bytes(16))
w('byte-skip-past-end.nrrd', hdr('2 2 2', extra='byte skip: 5000\n'), bytes(8))
w('bad-magic.nrrd', 'NRRD9999\ntype: uchar\ndimension: 1\nsizes: 1\nencoding: raw\n\n', b'\0')
EOF
cp "$here"/*.expect "$out"/
