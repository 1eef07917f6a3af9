#!/usr/bin/env bash
# make-cases.sh OUT - writes the NIfTI bad-input cases into OUT (tests/bad-input/README.md): each
# OUT/<case>.nii (or .nii.gz, .hdr) pairs with <case>.expect here (copied beside it), the one line
# `qvr info` must print. Small headers built with Python's struct (standard library only), never
# committed binaries.
set -euo pipefail
out=${1:?usage: make-cases.sh OUT}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
cp "$here"/*.expect "$out"/
py=/usr/bin/python3
[ -x "$py" ] || py=python3
"$py" - "$out" <<'PY'
import gzip, os, struct, sys
out = sys.argv[1]

def n1(dims, datatype=4, bitpix=16, vox_offset=352.0, magic=b"n+1\0", slope=0.0, inter=0.0):
    """A little-endian NIfTI-1 header (348 bytes) + 4 bytes of extension flags."""
    h = bytearray(348)
    struct.pack_into("<i", h, 0, 348)
    d = [len(dims)] + list(dims) + [1] * (7 - len(dims))
    struct.pack_into("<8h", h, 40, *d)
    struct.pack_into("<hh", h, 70, datatype, bitpix)
    struct.pack_into("<8f", h, 76, 1, 1, 1, 1, 1, 1, 1, 1)
    struct.pack_into("<fff", h, 108, vox_offset, slope, inter)
    h[344:348] = magic
    return bytes(h) + b"\0\0\0\0"

def n2(dims, datatype=4, bitpix=16):
    """A little-endian NIfTI-2 header (540 bytes) + 4 bytes of extension flags."""
    h = bytearray(540)
    struct.pack_into("<i", h, 0, 540)
    h[4:12] = b"n+2\0\r\n\032\n"
    struct.pack_into("<hh", h, 12, datatype, bitpix)
    d = [len(dims)] + list(dims) + [1] * (7 - len(dims))
    struct.pack_into("<8q", h, 16, *d)
    struct.pack_into("<8d", h, 104, 1, 1, 1, 1, 1, 1, 1, 1)
    struct.pack_into("<q", h, 168, 544)
    return bytes(h) + b"\0\0\0\0"

def w(name, data):
    with open(os.path.join(out, name), "wb") as f:
        f.write(data)

i16 = lambda n: struct.pack("<%dh" % n, *range(n))
w("truncated-data.nii", n1([4, 4, 4]) + i16(5))
w("zero-dim.nii", n1([4, 0, 4]) + i16(16))
w("negative-dim.nii", n1([-5, 4, 4]) + i16(16))
w("dims-overflow.nii", n2([1 << 40, 1 << 40, 1 << 40]))
w("huge-claim.nii", n2([2048, 2048, 2048], datatype=64, bitpix=64))   # float64: 64 GiB
w("too-wide.nii", n1([4096, 4, 4]) + i16(16))
w("unknown-datatype.nii", n1([2, 2, 2], datatype=999, bitpix=16) + i16(8))
w("complex.nii", n1([2, 2, 2], datatype=32, bitpix=64) + bytes(64))
w("rgb.nii", n1([2, 2, 2], datatype=128, bitpix=24) + bytes(24))
w("four-d.nii", n1([2, 2, 2, 3]) + i16(24))
w("offset-past-end.nii", n1([4, 4, 4], vox_offset=10000.0) + i16(64))
w("nan-float.nii", n1([2, 2, 2], datatype=16, bitpix=32)
  + struct.pack("<8f", 0, 1, 2, 3, 4, float("nan"), 6, 7))
w("inf-double.nii", n1([2, 2, 2], datatype=64, bitpix=64)
  + struct.pack("<8d", 0, 1, 2, float("inf"), 4, 5, 6, 7))
w("not-nifti.nii", b"this is not a NIfTI header\n" * 20)
w("short-header.nii", n1([4, 4, 4])[:200])
full = gzip.compress(n1([16, 16, 16]) + i16(4096))
w("gzip-ends-early.nii.gz", full[: len(full) // 2])
w("missing-img.hdr", n1([2, 2, 2], vox_offset=0.0, magic=b"ni1\0")[:348])
PY
