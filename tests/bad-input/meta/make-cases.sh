#!/usr/bin/env bash
# make-cases.sh OUTDIR - writes the MetaImage bad-input cases (tests/bad-input/README.md) into
# OUTDIR, with the committed <case>.expect (qvr info's one-line message) copied beside them.
set -euo pipefail
out=${1:?usage: make-cases.sh OUTDIR}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
python3 - "$out" <<'EOF'
import os, struct, sys, zlib
out = sys.argv[1]
def w(name, data):
    open(os.path.join(out, name), 'wb').write(data if isinstance(data, bytes) else data.encode())
def mha(dims='4 4 4', typ='MET_UCHAR', extra='', datafile='LOCAL', ndims=None):
    nd = ndims if ndims is not None else len(dims.split())
    return ('ObjectType = Image\nNDims = %d\nDimSize = %s\nElementType = %s\n%s'
            'ElementDataFile = %s\n' % (nd, dims, typ, extra, datafile))
w('truncated.mha', mha() + '\0' * 10)
w('too-long.mha', mha() + '\0' * 100)
w('dims-zero.mha', mha('0 4 4') + '\0' * 16)
w('dims-negative.mha', mha('-4 4 4') + '\0' * 16)
w('dims-over-max.mha', mha('4096 1 1') + '\0' * 16)
w('dims-overflow-64.mha', mha('4294967296 4294967296 4294967296') + '\0' * 16)
w('claim-64gib.mha', mha('2048 2048 2048', 'MET_DOUBLE') + '\0' * 16)
w('unknown-type.mha', mha('2 2 2', 'MET_FLOAT_ARRAY') + '\0' * 32)
w('ndims-four.mha', mha('2 2 2 2', ndims=4) + '\0' * 16)
w('dimsize-count.mha', mha('2 2', ndims=3) + '\0' * 4)
# lcg samples: a long zlib stream, cut in its middle
lcg = [0]
def rnd():
    lcg[0] = (lcg[0] * 1103515245 + 12345) & 0x7fffffff
    return lcg[0] >> 16 & 0xff
z = zlib.compress(bytes(rnd() for _ in range(4096)))
w('zlib-ends-early.mha', (mha('16 16 16', extra='CompressedData = True\n')).encode() + z[:len(z) // 2])
w('zlib-corrupt.mha', (mha('16 16 16', extra='CompressedData = True\n')).encode() + b'\x78\x9c' + bytes(range(200)))
w('zlib-size-past-end.mha', (mha('16 16 16', extra='CompressedData = True\nCompressedDataSize = 99999\n')).encode() + z)
w('nan-float.mha', mha('2 1 1', 'MET_FLOAT').encode() + struct.pack('<ff', 1.0, float('nan')))
w('inf-double.mha', mha('2 1 1', 'MET_DOUBLE', 'ElementByteOrderMSB = True\n').encode() + struct.pack('>dd', 1.0, float('-inf')))
w('spacing-zero.mha', mha('2 2 2', extra='ElementSpacing = 0 1 1\n') + '\0' * 8)
w('spacing-negative.mha', mha('2 2 2', extra='ElementSpacing = 1 -1 1\n') + '\0' * 8)
w('spacing-huge.mha', mha('2 2 2', extra='ElementSpacing = 1 1 1e300\n') + '\0' * 8)
w('spacing-nan.mha', mha('2 2 2', extra='ElementSpacing = nan 1 1\n') + '\0' * 8)
w('channels-three.mha', mha('2 2 2', extra='ElementNumberOfChannels = 3\n') + '\0' * 24)
w('header-size-past-end.mhd', mha('2 2 2', extra='HeaderSize = 100000\n', datafile='header-size-past-end-data.bin'))
# the data file of the case above (no .expect: not a case itself)
w('header-size-past-end-data.bin', b'\0' * 8)
w('missing-data-file.mhd', mha('2 2 2', datafile='no-such-data.raw'))
w('list-files.mhd', mha('2 2 2', datafile='LIST'))
w('pattern-files.mhd', mha('2 2 2', datafile='slice%03d.raw 1 2 1'))
w('no-data-file-key.mha', 'ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n')
w('ascii-data.mha', mha('2 2 2', extra='BinaryData = False\n') + '1 2 3 4 5 6 7 8\n')
w('not-key-value.mha', 'ObjectType = Image\nNDims = 3\nthis line has no equals sign\n')
w('long-line.mha', 'NDims = 3\nComment = ' + 'x' * 5000 + '\n')
EOF
cp "$here"/*.expect "$out"/
