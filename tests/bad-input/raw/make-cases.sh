#!/usr/bin/env bash
# make-cases.sh OUTDIR - writes the raw bad-input cases (tests/bad-input/README.md): the data
# files into OUTDIR, with the committed <case>.args (the --dims/--type/--offset describing
# them) and <case>.expect (qvr info's one-line message) copied beside them.
set -euo pipefail
out=${1:?usage: make-cases.sh OUTDIR}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
python3 - "$out" <<'EOF'
import os, struct, sys
out = sys.argv[1]
def w(name, data):
    open(os.path.join(out, name), 'wb').write(data)
w('truncated.raw', bytes(10))            # --dims 4,4,4: 64 bytes needed
w('too-long.raw', bytes(100))            # --dims 4,4,4
w('offset-past-end.raw', bytes(10))      # --offset 100
w('dims-zero.raw', bytes(16))
w('dims-over-max.raw', bytes(16))
w('dims-overflow-64.raw', bytes(16))
w('claim-32gib.raw', bytes(16))          # 2048^3 f32: refused before any allocation
w('nan-f32.raw', struct.pack('<ff', 1.0, float('nan')))
w('inf-f32.raw', struct.pack('<ff', float('-inf'), 1.0))
w('unknown-type.raw', bytes(16))
w('u16-odd-bytes.raw', bytes(7))         # 2x2x1 u16le need 8
EOF
cp "$here"/*.expect "$here"/*.args "$out"/
