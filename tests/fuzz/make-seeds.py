#!/usr/bin/env python3
"""tests/fuzz/make-seeds.py OUTDIR - writes the binary seed inputs of the fuzz harnesses into
OUTDIR/<harness>/ (tests/fuzz/run.sh calls it into $(BUILD)/fuzz/seeds; nothing here is
committed). Each seed is a tiny valid file of its format (2x2x2 or so samples), hand-made from
the format's specification, so that the fuzzer starts inside the reader's success path. The
layouts of the harness inputs (a separator between header and data, option bytes in front) are
described in tests/fuzz/fuzz_<harness>.c.
"""
import gzip
import io
import os
import struct
import sys
import tarfile
import zlib

SEP = b"\n--qvr-fuzz-data--\n"  # FUZZ_SEPARATOR in tests/fuzz/fuzz_common.h


def gz(data):
    # mtime=0: the same bytes every run.
    return gzip.compress(data, mtime=0)


# ---- NRRD ---------------------------------------------------------------------------------
def nrrd_seeds():
    u8 = bytes(range(8))
    s = {}
    s["u8-raw.nrrd"] = (b"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                        b"spacings: 1 1 2.5\n\n" + u8)
    s["i16-ascii-space.nrrd"] = (
        b"NRRD0005\ntype: short\ndimension: 3\nspace: left-posterior-superior\nsizes: 2 2 1\n"
        b"space directions: (0.5,0,0) (0,0.5,0) (0,0,2)\nspace origin: (-1,-1,0)\n"
        b"kinds: domain domain domain\nencoding: ascii\n\n-100 0 100 2000\n")
    s["f32-gzip.nrrd"] = (b"NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n"
                          b"endian: little\n\n" +
                          gz(struct.pack("<8f", 0, 0.5, 1, 1.5, -1, 2, 3, 4)))
    s["u16-be-2d.nrrd"] = (b"NRRD0004\ntype: ushort\ndimension: 2\nsizes: 3 2\nencoding: raw\n"
                           b"endian: big\n\n" + struct.pack(">6H", 0, 1, 2, 300, 4000, 65535))
    s["detached.nhdr"] = (b"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                          b"data file: data.raw\n" + SEP + u8)
    s["f64-ras.nrrd"] = (
        b"NRRD0005\ntype: double\ndimension: 3\nspace: right-anterior-superior\nsizes: 1 1 2\n"
        b"space directions: (1,0,0) (0,1,0) (0,0,1)\nencoding: raw\nendian: little\n\n" +
        struct.pack("<2d", 1.0, -2.0))
    return s


# ---- NIfTI ----------------------------------------------------------------------------------
def nifti1(dims, datatype, bitpix, data, magic=b"n+1\0", vox_offset=352.0, slope=0.0, inter=0.0,
           qform=0, sform=0, pixdim=(1, 1, 1)):
    h = bytearray(348)
    struct.pack_into("<i", h, 0, 348)
    d = [len(dims)] + list(dims) + [1] * (7 - len(dims))
    struct.pack_into("<8h", h, 40, *d)
    struct.pack_into("<hh", h, 70, datatype, bitpix)
    struct.pack_into("<8f", h, 76, 1.0, *pixdim, 1, 1, 1, 1)
    struct.pack_into("<fff", h, 108, vox_offset, slope, inter)
    h[123] = 2 | 8  # xyzt_units: mm, s
    struct.pack_into("<hh", h, 252, qform, sform)
    struct.pack_into("<6f", h, 256, 0, 0, 0, -1.0, 2.0, 3.0)  # quatern b c d, qoffset x y z
    struct.pack_into("<12f", h, 280, pixdim[0], 0, 0, 0, 0, pixdim[1], 0, 0, 0, 0, pixdim[2], 0)
    h[344:348] = magic
    ext = b"\0\0\0\0" if magic == b"n+1\0" else b""
    return bytes(h) + ext + data


def nifti2(dims, datatype, bitpix, data):
    h = bytearray(540)
    struct.pack_into("<i", h, 0, 540)
    h[4:12] = b"n+2\0\r\n\x1a\n"
    struct.pack_into("<hh", h, 12, datatype, bitpix)
    d = [len(dims)] + list(dims) + [1] * (7 - len(dims))
    struct.pack_into("<8q", h, 16, *d)
    struct.pack_into("<8d", h, 104, 1.0, 1.5, 1.5, 3.0, 1, 1, 1, 1)
    struct.pack_into("<q", h, 168, 544)
    struct.pack_into("<dd", h, 176, 2.0, -10.0)  # scl_slope, scl_inter
    struct.pack_into("<ii", h, 344, 0, 1)  # qform_code, sform_code
    struct.pack_into("<12d", h, 400, -1.5, 0, 0, 10, 0, -1.5, 0, 20, 0, 0, 3.0, 30)
    struct.pack_into("<i", h, 500, 2)  # xyzt_units
    return bytes(h) + b"\0\0\0\0" + data


def nifti_seeds():
    s = {}
    u8 = bytes(range(8))
    s["u8.nii"] = nifti1((2, 2, 2), 2, 8, u8)
    s["i16-scl-qform.nii"] = nifti1((2, 2, 1), 4, 16, struct.pack("<4h", -5, 0, 5, 1000),
                                    slope=0.5, inter=-10, qform=1, pixdim=(0.8, 0.8, 2))
    s["f32-sform.nii"] = nifti1((2, 1, 2), 16, 32, struct.pack("<4f", 0, 1.5, -2, 8), sform=1)
    s["nifti2-u16.nii"] = nifti2((2, 2, 2), 512, 16, struct.pack("<8H", *range(0, 8000, 1000)))
    s["u8.nii.gz"] = gz(s["u8.nii"])
    s["pair.hdr"] = nifti1((2, 2, 2), 2, 8, b"", magic=b"ni1\0", vox_offset=0.0) + SEP + u8
    return s


# ---- MetaImage ------------------------------------------------------------------------------
def meta_seeds():
    s = {}
    u8 = bytes(range(8))
    s["u8.mha"] = (b"ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n"
                   b"ElementSpacing = 1 1 2\nElementDataFile = LOCAL\n" + u8)
    s["i16-oriented.mha"] = (
        b"ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
        b"CompressedData = False\nTransformMatrix = 1 0 0 0 1 0 0 0 1\nOffset = -5 -5 0\n"
        b"CenterOfRotation = 0 0 0\nAnatomicalOrientation = RAI\nElementSpacing = 0.5 0.5 2\n"
        b"DimSize = 2 2 1\nElementType = MET_SHORT\nElementDataFile = LOCAL\n" +
        struct.pack("<4h", -1000, 0, 300, 1200))
    zdata = zlib.compress(struct.pack("<8f", *[0.25 * i for i in range(8)]))
    s["f32-zlib.mha"] = (b"ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_FLOAT\n"
                         b"CompressedData = True\nCompressedDataSize = " +
                         str(len(zdata)).encode() + b"\nElementDataFile = LOCAL\n" + zdata)
    s["u16-msb.mha"] = (b"ObjectType = Image\nNDims = 2\nDimSize = 2 2\nElementType = MET_USHORT\n"
                        b"BinaryDataByteOrderMSB = True\nElementDataFile = LOCAL\n" +
                        struct.pack(">4H", 1, 2, 3, 60000))
    s["detached.mhd"] = (b"ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n"
                         b"ElementDataFile = data.raw\n" + SEP + u8)
    return s


# ---- VTK legacy -----------------------------------------------------------------------------
def vtk_seeds():
    s = {}
    s["ascii-u8.vtk"] = (b"# vtk DataFile Version 3.0\nqvr seed\nASCII\nDATASET STRUCTURED_POINTS\n"
                         b"DIMENSIONS 2 2 2\nSPACING 1 1 2\nORIGIN 0 0 0\nPOINT_DATA 8\n"
                         b"SCALARS density unsigned_char 1\nLOOKUP_TABLE default\n0 1 2 3 4 5 6 7\n")
    s["binary-i16.vtk"] = (b"# vtk DataFile Version 2.0\nqvr seed\nBINARY\nDATASET STRUCTURED_POINTS\n"
                           b"DIMENSIONS 2 2 1\nASPECT_RATIO 0.5 0.5 1\nORIGIN 0 0 0\nPOINT_DATA 4\n"
                           b"SCALARS s short\nLOOKUP_TABLE default\n" +
                           struct.pack(">4h", -3, 0, 3, 30000) + b"\n")
    s["binary-f32.vtk"] = (b"# vtk DataFile Version 3.0\nqvr seed\nBINARY\nDATASET STRUCTURED_POINTS\n"
                           b"DIMENSIONS 2 1 2\nSPACING 1 1 1\nORIGIN 0 0 0\nPOINT_DATA 4\n"
                           b"SCALARS f float 1\nLOOKUP_TABLE default\n" +
                           struct.pack(">4f", 0, 0.5, 1, 2) + b"\n")
    s["ascii-f64.vtk"] = (b"# vtk DataFile Version 3.0\nx\nASCII\nDATASET STRUCTURED_POINTS\n"
                          b"DIMENSIONS 2 1 1\nSPACING 1 1 1\nORIGIN 0 0 0\nPOINT_DATA 2\n"
                          b"SCALARS d double\nLOOKUP_TABLE default\n1.5 -2e3\n")
    return s


# ---- VolPack .den ---------------------------------------------------------------------------
def den(dims, data, endian="<"):
    # map_version; orig, extr and map boxes (min[3], max[3], len[3] each); map_warps;
    # map_length: 62 bytes, the layout of Debian's brainsmall.den.
    mx = [d - 1 for d in dims]
    box = [0, 0, 0] + mx + list(dims)
    n = dims[0] * dims[1] * dims[2]
    return struct.pack(endian + "h27hhi", 1, *(box * 3), 0, n) + data


def den_seeds():
    return {"u8-le.den": den((2, 2, 2), bytes(range(8))),
            "u8-be.den": den((3, 2, 1), bytes(range(6)), ">")}


# ---- DICOM ----------------------------------------------------------------------------------
def dcm_el(group, elem, vr, value, explicit=True):
    if isinstance(value, str):
        value = value.encode()
    if len(value) % 2:
        value += b"\0" if vr in ("UI", "OB") else b" "
    if not explicit:
        return struct.pack("<HHI", group, elem, len(value)) + value
    if vr in ("OB", "OW", "SQ", "UN", "UT", "OF"):
        return struct.pack("<HH2sHI", group, elem, vr.encode(), 0, len(value)) + value
    return struct.pack("<HH2sH", group, elem, vr.encode(), len(value)) + value


def dicom(z, pixels, rows=2, cols=2, explicit=True, rescale=("1", "0")):
    ts = "1.2.840.10008.1.2.1" if explicit else "1.2.840.10008.1.2"
    sop = "1.2.826.0.1.3680043.2.1125.1.%d" % (z + 1)
    meta_body = (dcm_el(2, 1, "OB", b"\0\1") + dcm_el(2, 2, "UI", "1.2.840.10008.5.1.4.1.1.2") +
                 dcm_el(2, 3, "UI", sop) + dcm_el(2, 0x10, "UI", ts) +
                 dcm_el(2, 0x12, "UI", "1.2.826.0.1.3680043.2.1125"))
    meta = dcm_el(2, 0, "UL", struct.pack("<I", len(meta_body))) + meta_body
    e = explicit
    body = b"".join([
        dcm_el(8, 0x16, "UI", "1.2.840.10008.5.1.4.1.1.2", e),
        dcm_el(8, 0x18, "UI", sop, e),
        dcm_el(8, 0x60, "CS", "CT", e),
        dcm_el(0x10, 0x10, "PN", "Fuzz^Seed", e),
        dcm_el(0x18, 0x50, "DS", "2", e),
        dcm_el(0x20, 0x0D, "UI", "1.2.826.0.1.3680043.2.1125.2", e),
        dcm_el(0x20, 0x0E, "UI", "1.2.826.0.1.3680043.2.1125.3", e),
        dcm_el(0x20, 0x13, "IS", str(z + 1), e),
        dcm_el(0x20, 0x32, "DS", "-1\\-1\\%g" % (2.0 * z), e),
        dcm_el(0x20, 0x37, "DS", "1\\0\\0\\0\\1\\0", e),
        dcm_el(0x28, 0x02, "US", struct.pack("<H", 1), e),
        dcm_el(0x28, 0x04, "CS", "MONOCHROME2", e),
        dcm_el(0x28, 0x10, "US", struct.pack("<H", rows), e),
        dcm_el(0x28, 0x11, "US", struct.pack("<H", cols), e),
        dcm_el(0x28, 0x30, "DS", "0.5\\0.5", e),
        dcm_el(0x28, 0x100, "US", struct.pack("<H", 16), e),
        dcm_el(0x28, 0x101, "US", struct.pack("<H", 12), e),
        dcm_el(0x28, 0x102, "US", struct.pack("<H", 11), e),
        dcm_el(0x28, 0x103, "US", struct.pack("<H", 1), e),
        dcm_el(0x28, 0x1052, "DS", rescale[1], e),
        dcm_el(0x28, 0x1053, "DS", rescale[0], e),
        dcm_el(0x7FE0, 0x10, "OW", pixels, e),
    ])
    return b"\0" * 128 + b"DICM" + meta + body


def dicom_seeds():
    p0 = struct.pack("<4h", -1000, 0, 40, 1200)
    p1 = struct.pack("<4h", -500, 10, 50, 1500)
    return {
        "one-slice.dcm": dicom(0, p0),
        "two-slices.dcm": dicom(0, p0) + SEP + dicom(1, p1),
        "implicit.dcm": dicom(0, p0, explicit=False, rescale=("1", "-1024")),
    }


# ---- InVesalius .inv3 -----------------------------------------------------------------------
def inv3_plist(shape, dtype, spacing):
    def arr(vals, kind):
        return "<array>" + "".join("<%s>%s</%s>" % (kind, v, kind) for v in vals) + "</array>"
    return ('<?xml version="1.0" encoding="UTF-8"?>\n'
            '<!DOCTYPE plist PUBLIC "-//Apple//DTD PLIST 1.0//EN" '
            '"http://www.apple.com/DTDs/PropertyList-1.0.dtd">\n'
            '<plist version="1.0"><dict>\n'
            '<key>format_version</key><integer>1</integer>\n'
            '<key>invesalius_version</key><string>3.1.1</string>\n'
            '<key>modality</key><string>CT</string>\n'
            '<key>name</key><string>seed</string>\n'
            '<key>orientation</key><string>AXIAL</string>\n'
            '<key>window_level</key><real>300.0</real>\n'
            '<key>window_width</key><real>1000.0</real>\n'
            '<key>scalar_range</key>' + arr((-1024, 3071), "integer") + '\n'
            '<key>spacing</key>' + arr(spacing, "real") + '\n'
            '<key>matrix</key><dict><key>dtype</key><string>%s</string>'
            '<key>filename</key><string>matrix.dat</string>'
            '<key>shape</key>%s</dict>\n'
            '<key>masks</key><dict/><key>surfaces</key><dict/>\n'
            '</dict></plist>\n' % (dtype, arr(shape, "integer"))).encode()


def inv3_gz(plist, matrix):
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w", format=tarfile.USTAR_FORMAT) as t:
        for name, data in (("proj/main.plist", plist), ("proj/matrix.dat", matrix)):
            info = tarfile.TarInfo(name)
            info.size = len(data)
            info.mtime = 0
            t.addfile(info, io.BytesIO(data))
    return gz(buf.getvalue())


def inv3_seeds():
    # matrix.dat: a numpy memmap in C order, shape (z, y, x).
    m16 = struct.pack("<8h", -1000, -500, 0, 100, 200, 400, 800, 1600)
    p16 = inv3_plist((2, 2, 2), "int16", (0.5, 0.5, 1.0))
    pu8 = inv3_plist((1, 2, 3), "uint8", (1.0, 1.0, 1.0))
    return {
        "i16.split": p16 + SEP + m16,
        "u8.split": pu8 + SEP + bytes(range(6)),
        "i16.inv3": inv3_gz(p16, m16),
    }


# ---- raw, open, TF, options -----------------------------------------------------------------
def raw_seeds():
    # 6 option bytes (dims x y z, type, offset, window; fuzz_raw.c), then the file.
    return {
        "u8-2x2x2": bytes([2, 2, 2, 0, 0, 0]) + bytes(range(8)),
        "u16le-offset4-window": bytes([2, 1, 2, 1, 4, 1 | (3 << 2)]) + b"HDR!" + struct.pack("<4H", 0, 10, 100, 1000),
        "u16be-pct": bytes([3, 1, 1, 2, 0, 2 | (20 << 2)]) + struct.pack(">3H", 5, 6, 7),
        "i16le": bytes([2, 2, 1, 3, 0, 0]) + struct.pack("<4h", -5, 0, 5, 32000),
        "i16be": bytes([1, 1, 2, 4, 0, 0]) + struct.pack(">2h", -5, 7),
        "f32le": bytes([2, 1, 1, 5, 0, 0]) + struct.pack("<2f", -1.5, 2.25),
        "huge-claim": bytes([0xC0 | 20, 0xC0 | 20, 0xC0 | 20, 0, 0, 0]) + bytes(8),
    }


def tf_seeds():
    # byte 0: the voxel type (even u8, odd u16; fuzz_tf.c), then the file.
    ramp = b"# value r g b alpha\n0 0 0 1 0\n80 0 0.5 0.5 0\n160 0 1 0 0.3\n255 1 0 0 0.8\n"
    return {
        "u8-ramp": b"0" + ramp,
        "u16-two": b"1" + b"0 0 0 0 0\n65535 1 1 1 1\n",
        "u8-commas-tabs": b"0" + b"0,0,0,0,0 # start\n\t128\t0.5\t0.5\t0.5\t0.25\r\n255 1 1 1 1\n",
        "u8-one": b"0" + b"  100 0.2 0.4 0.6 0.8",
    }


def argv(*args):
    return b"\0".join(a.encode() for a in args)


def cli_seeds():
    return {
        "render-full": argv("--demo", "ml41", "--tf", "vtk-ramp", "--method", "sabella", "--gamma", "2",
                            "--tau", "10", "--size", "64x48", "--format", "rgb565", "--dither",
                            "-o", "out.png", "--stats"),
        "perspective": argv("--perspective", "--fov", "45", "--azimuth", "30", "--elevation=-20",
                            "--distance", "3", "--background", "0.1,0.2,0.3", "--raw16", "x.rgba"),
        "raw-volume": argv("--volume", "v.raw", "--dims", "4,4,4", "--type", "u16le", "--offset", "16",
                           "--spacing", "1,1,2", "--window", "0,1000", "-o", "o.png"),
        "refine": argv("--integrate", "preint", "--step", "0.5", "--order", "b2f", "--ert", "0.99",
                       "--no-leap", "--refine", "2", "--refine-levels", "4", "--threads", "2",
                       "--repeat", "3", "--strip-rows", "8", "--unit-distance", "2", "--stats-json"),
        "mip": argv("--method", "mip", "--ortho", "--view-height", "2.5", "--window-pct", "1,99",
                    "--tolerance", "1e-4"),
    }


def cli_volume_seeds():
    return {
        "raw": argv("--dims", "2,3,4", "--type", "i16be", "--offset=62", "--spacing", "0.5,0.5,1"),
        "window": argv("--window", "-1000,2000", "in.nii"),
        "pct": argv("--window-pct=0.5,99.5", "--json"),
        "bad": argv("--type", "u16le"),
    }


def open_seeds(nrrd, nifti, meta, vtk, den_, inv3):
    # byte 0: the file name (fuzz_open.c's names[]), then the file.
    return {
        "nrrd": b"\0" + nrrd["u8-raw.nrrd"],
        "nii": b"\2" + nifti["i16-scl-qform.nii"],
        "niigz": b"\3" + nifti["u8.nii.gz"],
        "mha": b"\5" + meta["i16-oriented.mha"],
        "vtk": b"\7" + vtk["ascii-u8.vtk"],
        "den": b"\x08" + den_["u8-le.den"],
        "inv3": b"\x09" + inv3["i16.inv3"],
        "noext-nii": b"\x0c" + nifti["u8.nii"],
        "raw-ext": b"\x0b" + bytes(range(8)),
    }


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: make-seeds.py OUTDIR")
    out = sys.argv[1]
    nrrd, nifti, meta, vtk, den_, dcm, inv3 = (nrrd_seeds(), nifti_seeds(), meta_seeds(),
                                               vtk_seeds(), den_seeds(), dicom_seeds(), inv3_seeds())
    sets = {
        "nrrd": nrrd,
        # fuzz_nrrd_teem.c: byte 0 picks the window.
        "nrrd_teem": {k: bytes([i % 3]) + v for i, (k, v) in enumerate(nrrd.items())},
        "nifti": nifti, "meta": meta, "vtk": vtk, "den": den_, "dicom": dcm, "inv3": inv3,
        "raw": raw_seeds(), "tf": tf_seeds(), "cli": cli_seeds(), "cli_volume": cli_volume_seeds(),
        "open": open_seeds(nrrd, nifti, meta, vtk, den_, inv3),
    }
    total = 0
    for harness, seeds in sets.items():
        d = os.path.join(out, harness)
        os.makedirs(d, exist_ok=True)
        for name, data in seeds.items():
            # Written beside and renamed: a campaign running at the same time copies either the
            # old or the new file, never half of one.
            path = os.path.join(d, name)
            with open(path + ".tmp", "wb") as f:
                f.write(data)
            os.replace(path + ".tmp", path)
            total += len(data)
    print("make-seeds: %d seeds, %d bytes, in %s" % (sum(len(s) for s in sets.values()), total, out))


if __name__ == "__main__":
    main()
