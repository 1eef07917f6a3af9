#!/usr/bin/python3
"""expect_readers.py DEBS CASES OUTDIR - establishes, once, the expected read_source lines of
tests/io/test-readers.sh (tests/io/expected/<name>.txt) with readers independent of qvr's:

  - VTK legacy (.vtk) and MetaImage (.mha/.mhd) samples, dims and spacing: VTK's own readers
    (vtkStructuredPointsReader, vtkMetaImageReader) from Debian's python3-vtk9;
  - NRRD: a small numpy parser of the NRRD header (sizes, type, endian, encoding raw/gzip/ascii,
    data file, spacings, space, space directions): VTK's NRRD reader in Debian 12 needs MPI;
  - VolPack .den: numpy on the header layout of VolPack's examples/denfile.c (read_den);
  - orientation (the second line): numpy, from the file's directions (NRRD space directions,
    MetaImage TransformMatrix, made LPS+), choosing the axis permutation with the largest sum
    of |cosines| and flipping axes whose cosine is negative, as volume_io.h specifies.

Not run by CI (python3-vtk9 and numpy are for establishing the values only):
  apt-get install python3-vtk9 python3-numpy
  bash tests/data/fetch-deb.sh mayavi2; bash tests/data/fetch-deb.sh libvolpack1-dev
  python3 tools/io/make_reader_cases.py build/reader-cases
  /usr/bin/python3 tools/io/expect_readers.py build/data/debs build/reader-cases tests/io/expected
"""
import gzip
import itertools
import os
import re
import sys

import numpy as np

MAYAVI = 'mayavi2/usr/lib/python3/dist-packages/mayavi/tests/data'
MAYAVI_EX = 'mayavi2/usr/share/doc/mayavi2/examples/mayavi/data'
VOLPACK = 'libvolpack1-dev/usr/share/doc/libvolpack1-dev/examples'

# name, reader, root ('debs' or 'cases'), path
CASES = [
    ('brainsmall-den', 'den', 'debs', VOLPACK + '/brainsmall.den'),
    ('heart-vtk', 'vtk', 'debs', MAYAVI_EX + '/heart.vtk'),
    ('foot-mha', 'meta', 'debs', MAYAVI + '/foot.mha'),
    ('ras-i16-gzip-nrrd', 'nrrd', 'cases', 'ras_i16_gzip.nrrd'),
    ('perm-u16be-nhdr', 'nrrd', 'cases', 'perm_u16be.nhdr'),
    ('negsp-f32-ascii-nrrd', 'nrrd', 'cases', 'negsp_f32_ascii.nrrd'),
    ('zlib-i16-mha', 'meta', 'cases', 'zlib_i16.mha'),
    ('msb-u16-mhd', 'meta', 'cases', 'msb_u16.mhd'),
    ('bin-i16-vtk', 'vtk', 'cases', 'bin_i16.vtk'),
    ('bin-f64-vtk', 'vtk', 'cases', 'bin_f64.vtk'),
]

TYPE_NAMES = {np.dtype('uint8'): 'u8', np.dtype('int8'): 'i8', np.dtype('uint16'): 'u16',
              np.dtype('int16'): 'i16', np.dtype('uint32'): 'u32', np.dtype('int32'): 'i32',
              np.dtype('uint64'): 'u64', np.dtype('int64'): 'i64', np.dtype('float32'): 'f32',
              np.dtype('float64'): 'f64'}
FORMAT_NAMES = {'den': 'VolPack den', 'vtk': 'VTK legacy', 'meta': 'MetaImage', 'nrrd': 'NRRD'}


def fnv1a(arr):
    """FNV-1a 64 of the samples, each little-endian in its type, x fastest (arr is z,y,x)."""
    h = 0xcbf29ce484222325
    data = np.ascontiguousarray(arr).astype(arr.dtype.newbyteorder('<')).tobytes()
    for b in data:
        h = ((h ^ b) * 0x100000001b3) & 0xffffffffffffffff
    return h


def g(x):
    return '%.9g' % x


def line1(fmt, arr, spacing):
    nz, ny, nx = arr.shape
    v = arr.astype(np.float64)
    return ('format %s type %s dims %d,%d,%d spacing %s,%s,%s slope 1 intercept 0 min %s max %s '
            'fnv1a 0x%016x' % (fmt, TYPE_NAMES[arr.dtype.newbyteorder('=')], nx, ny, nz,
                               g(spacing[0]), g(spacing[1]), g(spacing[2]), g(v.min()),
                               g(v.max()), fnv1a(arr)))


def orient(arr, spacing, direction):
    """The LPS+ reordering of volume_io.h; direction None: as stored."""
    if direction is None:
        return 'x,y,z as stored', arr, spacing
    d = np.asarray(direction, dtype=np.float64)
    best = max(itertools.permutations(range(3)),
               key=lambda p: sum(abs(d[a][p[a]]) for a in range(3)))
    src = [0, 0, 0]
    flip = [False] * 3
    stored = ''
    oblique = False
    for a in range(3):
        c = best[a]
        src[c] = a
        flip[c] = d[a][c] < 0
        stored += ('RAI' if flip[c] else 'LPS')[c]
        oblique |= abs(d[a][c]) < 0.9999
    x = arr.transpose(2, 1, 0)          # x, y, z indexing
    y = x.transpose(src)
    for c in range(3):
        if flip[c]:
            y = np.flip(y, axis=c)
    moved = list(src) != [0, 1, 2] or any(flip)
    ob = ', oblique' if oblique else ''
    axes = ('x=L y=P z=S (stored %s%s)' % (','.join(stored), ob)) if moved else \
        'x=L y=P z=S (as stored%s)' % ob
    return axes, y.transpose(2, 1, 0), [spacing[src[c]] for c in range(3)]


def line2(axes, arr, spacing):
    nz, ny, nx = arr.shape
    return 'axes %s dims %d,%d,%d spacing %s,%s,%s fnv1a 0x%016x' % (
        axes, nx, ny, nz, g(spacing[0]), g(spacing[1]), g(spacing[2]), fnv1a(arr))


def read_den(path):
    raw = open(path, 'rb').read()
    big = raw[0:2] == b'\x00\x01'
    e = '>' if big else '<'
    lens = np.frombuffer(raw, dtype=e + 'i2', count=3, offset=50)
    nx, ny, nz = (int(x) for x in lens)
    data = np.frombuffer(raw, dtype=np.uint8, offset=62).reshape(nz, ny, nx)
    return data, [1.0, 1.0, 1.0], None


def vtk_array(reader, path):
    from vtkmodules.util import numpy_support
    reader.SetFileName(path)
    reader.Update()
    img = reader.GetOutput()
    nx, ny, nz = img.GetDimensions()
    arr = numpy_support.vtk_to_numpy(img.GetPointData().GetScalars()).reshape(nz, ny, nx)
    return arr, list(img.GetSpacing())


def read_vtk(path):
    import vtkmodules.vtkIOLegacy as legacy
    arr, sp = vtk_array(legacy.vtkStructuredPointsReader(), path)
    return arr, sp, None


def read_meta(path):
    import vtkmodules.vtkIOImage as io
    arr, sp = vtk_array(io.vtkMetaImageReader(), path)
    text = open(path, 'rb').read().split(b'ElementDataFile')[0].decode()
    m = re.search(r'^TransformMatrix\s*=\s*(.*)$', text, re.M)
    ndims = int(re.search(r'^NDims\s*=\s*(\d+)', text, re.M).group(1))
    direction = None
    if m and ndims == 3:
        direction = np.array([float(t) for t in m.group(1).split()]).reshape(3, 3)  # row a: axis a
    return arr, sp, direction


NRRD_TYPES = {'short': 'i2', 'unsigned short': 'u2', 'float': 'f4', 'double': 'f8',
              'uchar': 'u1', 'unsigned char': 'u1', 'int': 'i4', 'signed char': 'i1'}
LPS_SIGN = {'right-anterior-superior': (-1, -1, 1), 'left-posterior-superior': (1, 1, 1),
            'left-anterior-superior': (1, -1, 1), 'scanner-xyz': (1, 1, 1)}


def read_nrrd(path):
    raw = open(path, 'rb').read()
    head, sep, body = raw.partition(b'\n\n')
    fields = {}
    for ln in head.decode().splitlines()[1:]:
        if ln.startswith('#') or ':' not in ln:
            continue
        k, v = ln.split(':', 1)
        fields[k.strip()] = v.strip().lstrip('=').strip()
    sizes = [int(x) for x in fields['sizes'].split()]
    dt = np.dtype(('>' if fields.get('endian') == 'big' else '<') + NRRD_TYPES[fields['type']])
    if 'data file' in fields:
        body = open(os.path.join(os.path.dirname(path), fields['data file']), 'rb').read()
    enc = fields['encoding']
    if enc == 'gzip':
        body = gzip.decompress(body)
    if enc == 'ascii':
        arr = np.array(body.decode().split(), dtype=np.float64).astype(dt.newbyteorder('='))
    else:
        arr = np.frombuffer(body, dtype=dt)
    arr = arr.reshape(sizes[::-1])
    spacing = [1.0, 1.0, 1.0]
    direction = None
    if 'space directions' in fields:
        vecs = [np.array([float(t) for t in v.split(',')])
                for v in re.findall(r'\(([^)]*)\)', fields['space directions'])]
        spacing = [float(np.linalg.norm(v)) for v in vecs]
        sign = np.array(LPS_SIGN[fields['space']])
        direction = [sign * v / np.linalg.norm(v) for v in vecs]
    elif 'spacings' in fields:
        sp = [float(t) for t in fields['spacings'].split()]
        x = arr.transpose(2, 1, 0)
        for a in range(3):
            if sp[a] < 0:   # a negative spacing is a flip of that axis (NRRD's meaning)
                x = np.flip(x, axis=a)
        arr = x.transpose(2, 1, 0)
        spacing = [abs(s) for s in sp]
    return arr, spacing, direction


def main(debs, cases, outdir):
    os.makedirs(outdir, exist_ok=True)
    readers = {'den': read_den, 'vtk': read_vtk, 'meta': read_meta, 'nrrd': read_nrrd}
    for name, reader, root, rel in CASES:
        path = os.path.join(debs if root == 'debs' else cases, rel)
        arr, spacing, direction = readers[reader](path)
        if arr.ndim == 2:
            arr = arr[np.newaxis]
        first = line1(FORMAT_NAMES[reader], arr, spacing)
        axes, oarr, osp = orient(arr, spacing, direction)
        with open(os.path.join(outdir, name + '.txt'), 'w') as f:
            f.write('%s %s %s\n%s\n%s\n' % (reader, root, rel, first, line2(axes, oarr, osp)))
        print(name, 'ok')


if __name__ == '__main__':
    if len(sys.argv) != 4:
        sys.exit('usage: expect_readers.py DEBS CASES OUTDIR')
    main(*sys.argv[1:])
