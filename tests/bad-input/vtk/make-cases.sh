#!/usr/bin/env bash
# make-cases.sh OUTDIR - writes the VTK legacy bad-input cases (tests/bad-input/README.md) into
# OUTDIR, with the committed <case>.expect (qvr info's one-line message) copied beside them.
set -euo pipefail
out=${1:?usage: make-cases.sh OUTDIR}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
python3 - "$out" <<'EOF'
import os, struct, sys
out = sys.argv[1]
def w(name, data):
    open(os.path.join(out, name), 'wb').write(data if isinstance(data, bytes) else data.encode())
def vtk(dims='2 2 2', typ='unsigned_char', mode='BINARY', points=None, extra='', scalars=None):
    n = points if points is not None else eval('*'.join(dims.split()) or '0')
    sc = scalars if scalars is not None else 'SCALARS v %s 1\nLOOKUP_TABLE default\n' % typ
    return ('# vtk DataFile Version 3.0\nbad input\n%s\nDATASET STRUCTURED_POINTS\n'
            'DIMENSIONS %s\n%sPOINT_DATA %d\n%s' % (mode, dims, extra, n, sc))
w('truncated.vtk', vtk('4 4 4') + '\0' * 10)
w('truncated-ascii.vtk', vtk('2 2 2', mode='ASCII') + '1 2 3 4 5 6 7\n')
w('dims-zero.vtk', vtk('0 4 4', points=0) + '\0' * 16)
w('dims-negative.vtk', vtk('-4 4 4', points=16) + '\0' * 16)
w('dims-over-max.vtk', vtk('4096 1 1') + '\0' * 16)
w('dims-overflow-64.vtk', vtk('4294967296 4294967296 4294967296', points=0) + '\0' * 16)
w('claim-64gib.vtk', vtk('2048 2048 2048', 'double') + '\0' * 16)
w('points-mismatch.vtk', vtk('2 2 2', points=9) + '\0' * 9)
w('unknown-type.vtk', vtk('2 2 2', 'bit') + '\0' * 8)
w('three-components.vtk', vtk('2 2 2', scalars='SCALARS v float 3\nLOOKUP_TABLE default\n') + '\0' * 96)
w('nan-ascii.vtk', vtk('2 1 1', 'float', mode='ASCII') + '1.5 nan\n')
w('inf-binary.vtk', vtk('2 1 1', 'double').encode() + struct.pack('>dd', float('inf'), 0.0))
w('not-a-number-ascii.vtk', vtk('2 1 1', 'short', mode='ASCII') + '12 abc\n')
w('out-of-range-ascii.vtk', vtk('2 1 1', 'unsigned_char', mode='ASCII') + '12 256\n')
w('spacing-zero.vtk', vtk('2 2 2', extra='SPACING 0 1 1\n') + '\0' * 8)
w('spacing-negative.vtk', vtk('2 2 2', extra='SPACING 1 -1 1\n') + '\0' * 8)
w('spacing-huge.vtk', vtk('2 2 2', extra='SPACING 1 1e300 1\n') + '\0' * 8)
w('spacing-nan.vtk', vtk('2 2 2', extra='ASPECT_RATIO nan 1 1\n') + '\0' * 8)
w('cell-data.vtk', '# vtk DataFile Version 3.0\nbad input\nBINARY\nDATASET STRUCTURED_POINTS\n'
  'DIMENSIONS 2 2 2\nCELL_DATA 1\nSCALARS v unsigned_char 1\nLOOKUP_TABLE default\n\0')
w('polydata.vtk', '# vtk DataFile Version 3.0\nbad input\nASCII\nDATASET POLYDATA\nPOINTS 1 float\n0 0 0\n')
w('bad-mode.vtk', '# vtk DataFile Version 3.0\nbad input\nTEXT\nDATASET STRUCTURED_POINTS\n')
w('no-scalars.vtk', vtk('2 2 2', scalars=''))
w('long-line.vtk', '# vtk DataFile Version 3.0\n' + 'x' * 3000 + '\nASCII\n')
EOF
cp "$here"/*.expect "$out"/
