#!/usr/bin/env bash
# make-cases.sh OUT - writes the InVesalius bad-input cases into OUT (tests/bad-input/README.md):
# each OUT/<case>.inv3 pairs with <case>.expect here (copied beside it), the one line `qvr info`
# must print. Built with Python's tarfile, gzip and plistlib (standard library only), as
# InVesalius writes them: a gzipped tar of a folder holding main.plist and matrix.dat. Never
# committed binaries.
set -euo pipefail
out=${1:?usage: make-cases.sh OUT}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
cp "$here"/*.expect "$out"/
py=/usr/bin/python3
[ -x "$py" ] || py=python3
"$py" - "$out" <<'PY'
import gzip, io, os, plistlib, struct, sys, tarfile
out = sys.argv[1]

def project(shape=(4, 4, 4), dtype="int16", matrix=None, members=None, plist=None, spacing=(1.0, 1.0, 2.0)):
    if plist is None:
        plist = plistlib.dumps({"matrix": {"filename": "matrix.dat", "shape": list(shape),
                                           "dtype": dtype},
                                "spacing": list(spacing), "modality": "CT"})
    if matrix is None:
        n = shape[0] * shape[1] * shape[2]
        matrix = struct.pack("<%dh" % n, *[i % 100 for i in range(n)])
    if members is None:
        members = {"main.plist": plist, "matrix.dat": matrix}
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w") as tar:
        for name, data in members.items():
            info = tarfile.TarInfo("tmpproject/" + name)
            info.size = len(data)
            info.mtime = 0
            tar.addfile(info, io.BytesIO(data))
    return gzip.compress(buf.getvalue(), mtime=0)

def w(name, data):
    with open(os.path.join(out, name), "wb") as f:
        f.write(data)

good = project()
w("missing-matrix.inv3", project(members={"main.plist": plistlib.dumps(
    {"matrix": {"filename": "matrix.dat", "shape": [4, 4, 4], "dtype": "int16"}})}))
w("missing-plist.inv3", project(members={"matrix.dat": bytes(128)}))
w("size-mismatch.inv3", project(matrix=bytes(100)))
w("unknown-dtype.inv3", project(dtype="complex64", matrix=bytes(512)))
w("big-endian-dtype.inv3", project(dtype=">i2"))
w("huge-claim.inv3", project(shape=(2048, 2048, 2048), dtype="float64", matrix=b""))
w("zero-shape.inv3", project(shape=(0, 4, 4), matrix=b""))
w("two-axes-shape.inv3", project(members={"main.plist": plistlib.dumps(
    {"matrix": {"filename": "matrix.dat", "shape": [4, 4], "dtype": "int16"}}),
    "matrix.dat": bytes(32)}))
w("no-matrix-dict.inv3", project(plist=plistlib.dumps({"name": "no volume"})))
w("bad-plist.inv3", project(plist=b"<plist><dict><key>matrix</key>"))
w("bad-spacing.inv3", project(spacing=(1.0, 0.0, 1.0)))
w("nan-float.inv3", project(dtype="float32", matrix=struct.pack("<64f", *([1.0] * 9 + [float("nan")] + [1.0] * 54))))
# Cut in the middle of the gzip stream: libarchive's read-ahead meets the end while opening.
w("gzip-ends-early.inv3", good[: len(good) // 2])
w("not-gzip.inv3", b"not an InVesalius project\n" * 20)
PY
