#!/usr/bin/python3
"""derive_lib.py DATA OUT - writes the derived test files of tests/io/test-readers-lib.sh into
OUT, from the real files the Debian packages unpacked under DATA/debs/ (tests/data/fetch-deb.sh).

The packages lack some features the library readers must handle (no NIfTI there has a scl_slope,
none is a 3D NIfTI-2, none has only a qform, no .hdr/.img pair comes with its .img), so these
files are a real file with one header field changed, or a real file split in two. Python's
standard library only (gzip, struct): the test runs it on every machine; tools/io/expect_lib.py
runs it too before the independent readers establish the expected values of the same bytes.

    nifti2-3d.nii           example_nifti2.nii.gz (NIfTI-2, 4D: 2 volumes) gunzipped with
                            dim[0]=3, dim[4]=1: its first volume
    standard-pair.hdr/.img  standard.nii.gz split into a NIfTI-1 pair (magic ni1, vox_offset 0)
    anatomical-scl.nii      anatomical.nii (big-endian) with scl_slope 0.5, scl_inter -100
    anatomical-qform.nii    anatomical.nii with sform_code 0: only the qform orients it
    anatomical-qfac.nii     anatomical.nii with qfac (pixdim[0]) negated: the qform's z axis
                            turns (S to I), the sform's does not; the sform must win
"""
import gzip
import os
import struct
import sys

NIBABEL = "python3-nibabel/usr/lib/python3/dist-packages/nibabel/tests/data"


def nifti1_endian(hdr):
    """'<' or '>': sizeof_hdr is 348 in the file's byte order."""
    return "<" if struct.unpack("<i", hdr[:4])[0] == 348 else ">"


def patched(data, offset, fmt, value):
    b = bytearray(data)
    struct.pack_into(fmt, b, offset, value)
    return bytes(b)


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: derive_lib.py DATA OUT")
    data, out = sys.argv[1], sys.argv[2]
    nib = os.path.join(data, "debs", NIBABEL)
    os.makedirs(out, exist_ok=True)

    def write(name, b):
        with open(os.path.join(out, name), "wb") as f:
            f.write(b)

    # NIfTI-2: sizeof_hdr 540, dim[8] int64 at offset 16.
    n2 = gzip.open(os.path.join(nib, "example_nifti2.nii.gz")).read()
    e = "<" if struct.unpack("<i", n2[:4])[0] == 540 else ">"
    n2 = patched(n2, 16, e + "q", 3)
    n2 = patched(n2, 16 + 4 * 8, e + "q", 1)
    write("nifti2-3d.nii", n2)

    # NIfTI-1 pair: vox_offset float at 108, magic at 344.
    st = gzip.open(os.path.join(nib, "standard.nii.gz")).read()
    e = nifti1_endian(st)
    vox = int(struct.unpack(e + "f", st[108:112])[0])
    hdr = bytearray(st[:348])
    struct.pack_into(e + "f", hdr, 108, 0.0)
    hdr[344:348] = b"ni1\0"
    write("standard-pair.hdr", bytes(hdr))
    write("standard-pair.img", st[vox:])

    an = open(os.path.join(nib, "anatomical.nii"), "rb").read()
    e = nifti1_endian(an)
    scl = patched(patched(an, 112, e + "f", 0.5), 116, e + "f", -100.0)
    write("anatomical-scl.nii", scl)
    write("anatomical-qform.nii", patched(an, 254, e + "h", 0))       # sform_code
    qfac = struct.unpack(e + "f", an[76:80])[0]                          # pixdim[0]
    write("anatomical-qfac.nii", patched(an, 76, e + "f", 1.0 if qfac < 0 else -1.0))


if __name__ == "__main__":
    main()
