#!/usr/bin/env bash
# make-cases.sh OUT - writes the DICOM bad-input cases into OUT (tests/bad-input/README.md): each
# OUT/<case>.dcm, or OUT/<case>/ for a folder of slices, pairs with <case>.expect here (copied
# beside it), the one line `qvr info` must print. The files are minimal Part 10 files (explicit VR
# little endian) built with Python's struct (standard library only), never committed binaries.
set -euo pipefail
out=${1:?usage: make-cases.sh OUT}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
cp "$here"/*.expect "$out"/
py=/usr/bin/python3
[ -x "$py" ] || py=python3
"$py" - "$out" <<'PY'
import os, struct, sys
out = sys.argv[1]

def elem(group, element, vr, value):
    """One explicit-VR little-endian data element (value bytes padded to even length)."""
    if isinstance(value, str):
        value = value.encode()
        if len(value) % 2:
            value += b"\0" if vr == "UI" else b" "
    if vr in ("OB", "OW", "SQ", "UN", "UT"):
        return struct.pack("<HH2sHI", group, element, vr.encode(), 0, len(value)) + value
    return struct.pack("<HH2sH", group, element, vr.encode(), len(value)) + value

def us(v):
    return struct.pack("<H", v)

def dicom(rows=4, cols=4, frames=None, spp=1, bits=16, signed=1, series="1.2.3.4.1",
          ipp=(0, 0, 0), iop=(1, 0, 0, 0, 1, 0), pixels=None, pixel_vl=None, after_0008=b"",
          sop="1.2.840.10008.5.1.4.1.1.2", before_7fe0=b""):
    ts = "1.2.840.10008.1.2.1"
    meta = elem(0x0002, 0x0001, "OB", b"\0\1") + elem(0x0002, 0x0002, "UI", "1.2.840.10008.5.1.4.1.1.2") \
        + elem(0x0002, 0x0003, "UI", "1.2.3.4.5.6") + elem(0x0002, 0x0010, "UI", ts)
    head = b"\0" * 128 + b"DICM" + elem(0x0002, 0x0000, "UL", struct.pack("<I", len(meta))) + meta
    ds = elem(0x0008, 0x0016, "UI", sop) + elem(0x0008, 0x0018, "UI", "1.2.3.4.5.6") \
        + elem(0x0008, 0x0060, "CS", "CT") + after_0008 \
        + elem(0x0020, 0x000d, "UI", "1.2.3.4") + elem(0x0020, 0x000e, "UI", series) \
        + elem(0x0020, 0x0032, "DS", "\\".join("%g" % v for v in ipp)) \
        + elem(0x0020, 0x0037, "DS", "\\".join("%g" % v for v in iop)) \
        + elem(0x0028, 0x0002, "US", us(spp)) \
        + elem(0x0028, 0x0004, "CS", "MONOCHROME2" if spp == 1 else "RGB")
    if spp > 1:
        ds += elem(0x0028, 0x0006, "US", us(0))
    if frames is not None:
        ds += elem(0x0028, 0x0008, "IS", str(frames))
    ds += elem(0x0028, 0x0010, "US", us(rows)) + elem(0x0028, 0x0011, "US", us(cols)) \
        + elem(0x0028, 0x0030, "DS", "0.5\\0.5") \
        + elem(0x0028, 0x0100, "US", us(bits)) + elem(0x0028, 0x0101, "US", us(bits)) \
        + elem(0x0028, 0x0102, "US", us(bits - 1)) + elem(0x0028, 0x0103, "US", us(signed)) \
        + elem(0x0028, 0x1052, "DS", "-1024") + elem(0x0028, 0x1053, "DS", "1")
    n = rows * cols * (frames or 1) * spp * max(bits, 8) // 8
    if pixels is None:
        pixels = bytes(n)
    vl = len(pixels) if pixel_vl is None else pixel_vl
    ds += before_7fe0 + struct.pack("<HH2sHI", 0x7fe0, 0x0010, b"OW", 0, vl) + pixels
    return head + ds

def w(name, data):
    path = os.path.join(out, name)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data)

# A private element whose length claims 900 MB in a file of a few hundred bytes (GDCM would
# allocate it before reading).
w("element-length.dcm", dicom(after_0008=struct.pack("<HH2sHI", 0x0009, 0x0010, b"OB", 0, 900000000) + b"xx"))
# An RT dose grid with GridFrameOffsetVector but no NumberOfFrames (Debian's GDCM aborts on it).
w("rtdose-no-frames.dcm", dicom(sop="1.2.840.10008.5.1.4.1.1.481.2",
                                before_7fe0=elem(0x3004, 0x000c, "DS", "0\\5")))
w("truncated-pixels.dcm", dicom(rows=16, cols=16, pixels=bytes(100), pixel_vl=512))
w("huge-claim.dcm", dicom(rows=2048, cols=2048, frames=2000, pixels=b"", pixel_vl=0))
w("too-wide.dcm", dicom(rows=4, cols=40000, pixels=b"", pixel_vl=0))
w("zero-rows.dcm", dicom(rows=0, cols=4, pixels=b""))
w("rgb.dcm", dicom(spp=3, bits=8, signed=0))
w("one-bit.dcm", dicom(bits=1, signed=0, pixels=bytes(2)))
w("not-dicom.dcm", b"this is not a DICOM file\n" * 20)
w("no-image.dcm", dicom()[: dicom().index(struct.pack("<HH", 0x0028, 0x0002))])
w("two-series/a.dcm", dicom(series="1.2.3.4.1", ipp=(0, 0, 0)))
w("two-series/b.dcm", dicom(series="1.2.3.4.2", ipp=(0, 0, 1)))
w("uneven/s1.dcm", dicom(ipp=(0, 0, 0)))
w("uneven/s2.dcm", dicom(ipp=(0, 0, 1)))
w("uneven/s3.dcm", dicom(ipp=(0, 0, 3)))
w("same-position/s1.dcm", dicom(ipp=(0, 0, 5)))
w("same-position/s2.dcm", dicom(ipp=(0, 0, 5)))
w("mixed-size/s1.dcm", dicom(ipp=(0, 0, 0)))
w("mixed-size/s2.dcm", dicom(rows=8, ipp=(0, 0, 1)))
w("tilted/s1.dcm", dicom(ipp=(0, 0, 0)))
w("tilted/s2.dcm", dicom(ipp=(0, 0, 1), iop=(1, 0, 0, 0, 0.8, 0.6)))
w("truncated-slice/s1.dcm", dicom(ipp=(0, 0, 0)))
w("truncated-slice/s2.dcm", dicom(ipp=(0, 0, 1), pixels=bytes(10), pixel_vl=32))
os.makedirs(os.path.join(out, "empty"), exist_ok=True)
w("not-dicom-folder/readme.txt", b"no DICOM here\n")
PY
