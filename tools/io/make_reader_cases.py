#!/usr/bin/env python3
"""make_reader_cases.py OUTDIR - writes the synthetic volume files of tests/io/test-readers.sh:
NRRD, MetaImage and VTK legacy files in the encodings, byte orders, types and orientations the
hand readers must handle (gzip and ASCII NRRD, detached .nhdr, RAS and permuted LPS spaces,
negative spacings, zlib .mha with a TransformMatrix, a big-endian detached .mhd with
HeaderSize -1, BINARY VTK). Python's standard library only, and deterministic: the files are
the same on every run, so their expected values (tests/io/expected/, computed once by
tools/io/expect_readers.py with VTK and numpy) stay valid."""
import gzip
import os
import struct
import sys
import zlib


def samples(dims, fn):
    """fn(i, j, k) for k, j, i (x fastest), as a list."""
    nx, ny, nz = dims
    return [fn(i, j, k) for k in range(nz) for j in range(ny) for i in range(nx)]


def pack(fmt_char, values, big):
    return struct.pack(('>' if big else '<') + fmt_char * len(values), *values)


def write(path, data):
    with open(path, 'wb') as f:
        f.write(data)


def main(out):
    os.makedirs(out, exist_ok=True)
    # gzip with a fixed mtime so the bytes never change
    def gz(b):
        return gzip.compress(b, compresslevel=6, mtime=0)

    # 1. NRRD i16, gzip, space RAS: axes point R, A, S (qvr flips x and y to L, P)
    d = (7, 5, 4)
    v = samples(d, lambda i, j, k: (i * 131 + j * 17 - k * 1000) % 4001 - 2000)
    hdr = ("NRRD0004\ntype: short\ndimension: 3\nspace: right-anterior-superior\n"
           "sizes: 7 5 4\nspace directions: (1.5,0,0) (0,2,0) (0,0,3)\n"
           "space origin: (10,20,30)\nendian: little\nencoding: gzip\n\n")
    write(os.path.join(out, 'ras_i16_gzip.nrrd'), hdr.encode() + gz(pack('h', v, False)))

    # 2. NRRD u16 big-endian, detached header, space LPS, axes along S, L, P (a permutation)
    d = (4, 6, 3)
    v = samples(d, lambda i, j, k: (i * 1000 + j * 77 + k * 5) % 65536)
    hdr = ("NRRD0004\ntype: unsigned short\ndimension: 3\nspace: left-posterior-superior\n"
           "sizes: 4 6 3\nspace directions: (0,0,2.5) (0.5,0,0) (0,-0.75,0)\n"
           "kinds: domain domain domain\nendian: big\nencoding: raw\n"
           "data file: perm_u16be.raw\n")
    write(os.path.join(out, 'perm_u16be.nhdr'), hdr.encode())
    write(os.path.join(out, 'perm_u16be.raw'), pack('H', v, True))

    # 3. NRRD float, ASCII, no space, spacings with a negative one (a flip of y)
    d = (3, 4, 2)
    v = samples(d, lambda i, j, k: i * 0.5 - j * 0.25 + k * 10.0)
    hdr = ("NRRD0004\ntype: float\ndimension: 3\nsizes: 3 4 2\nspacings: 1 -2 0.5\n"
           "encoding: ascii\n\n")
    write(os.path.join(out, 'negsp_f32_ascii.nrrd'),
          hdr.encode() + (' '.join('%g' % x for x in v) + '\n').encode())

    # 4. MetaImage .mha, i16, zlib, a TransformMatrix: axis 0 along -P, axis 1 along L, axis 2 S
    d = (5, 3, 2)
    v = samples(d, lambda i, j, k: i * 300 - j * 700 + k * 11 - 500)
    hdr = ("ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
           "CompressedData = True\nTransformMatrix = 0 -1 0 1 0 0 0 0 1\n"
           "Offset = 1 2 3\nElementSpacing = 0.5 0.25 2\nDimSize = 5 3 2\n"
           "ElementType = MET_SHORT\nCompressedDataSize = %d\nElementDataFile = LOCAL\n")
    z = zlib.compress(pack('h', v, False), 6)
    write(os.path.join(out, 'zlib_i16.mha'), (hdr % len(z)).encode() + z)

    # 5. MetaImage .mhd, u16 big-endian, detached, HeaderSize -1 (8 junk bytes before the data)
    d = (6, 2, 3)
    v = samples(d, lambda i, j, k: i * 9000 + j * 3 + k * 2000)
    hdr = ("ObjectType = Image\nNDims = 3\nDimSize = 6 2 3\nElementType = MET_USHORT\n"
           "ElementByteOrderMSB = True\nHeaderSize = -1\nElementSize = 1 1 1.5\n"
           "ElementDataFile = msb_u16.raw\n")
    write(os.path.join(out, 'msb_u16.mhd'), hdr.encode())
    write(os.path.join(out, 'msb_u16.raw'), b'JUNKJUNK' + pack('H', v, True))

    # 6. VTK legacy BINARY short (big-endian by the format's definition)
    d = (4, 3, 5)
    v = samples(d, lambda i, j, k: (i - 2) * 1000 + j * 10 - k)
    hdr = ("# vtk DataFile Version 3.0\nqvr test volume\nBINARY\nDATASET STRUCTURED_POINTS\n"
           "DIMENSIONS 4 3 5\nSPACING 0.5 1 2\nORIGIN 0 0 0\nPOINT_DATA 60\n"
           "SCALARS density short 1\nLOOKUP_TABLE default\n")
    write(os.path.join(out, 'bin_i16.vtk'), hdr.encode() + pack('h', v, True) + b'\n')

    # 7. VTK legacy BINARY double, ASPECT_RATIO, no LOOKUP_TABLE line
    d = (3, 3, 2)
    v = samples(d, lambda i, j, k: i * 1.25 - j * 3.5 + k * 0.125)
    hdr = ("# vtk DataFile Version 2.0\nqvr test volume\nBINARY\nDATASET STRUCTURED_POINTS\n"
           "DIMENSIONS 3 3 2\nASPECT_RATIO 2 2 2\nPOINT_DATA 18\nSCALARS v double\n"
           "LOOKUP_TABLE default\n")
    write(os.path.join(out, 'bin_f64.vtk'), hdr.encode() + pack('d', v, True))


if __name__ == '__main__':
    if len(sys.argv) != 2:
        sys.exit('usage: make_reader_cases.py OUTDIR')
    main(sys.argv[1])
