#!/usr/bin/python3
"""expect_lib.py [DATA] - writes tests/io/expected-lib/<name>.txt for every case of
tests/io/expected-lib/cases.tsv: what `read_source READER FILE --orient` must print, established
ONCE by readers independent of qvr's (nifticlib, GDCM, libarchive, libplist):

  NIfTI   nibabel (python3-nibabel): samples (ArrayProxy.get_unscaled), datatype, zooms (spacing),
          slope/intercept (the image's dataobj: nibabel's reading of scl_slope/scl_inter), and the
          voxel-to-world affine nibabel chooses (sform if sform_code > 0, else qform, else none);
  DICOM   pydicom (python3-pydicom): samples (pixel_array; RLE decoded by pydicom's own handler;
          for JPEG-LS and JPEG 2000 lossless files, which pydicom cannot decode without plugins,
          the samples of the uncompressed original MR_small.dcm, of which they are lossless
          copies), Rescale/DoseGridScaling, PixelSpacing, GridFrameOffsetVector, and the affine
          built from ImageOrientationPatient/ImagePositionPatient; series sorted along the normal;
  inv3    Python's tarfile + plistlib + numpy (InVesalius's own way: a numpy memmap of the shape
          and dtype main.plist names, C order z,y,x).
The orientation line for every format comes from nibabel's orientation code (io_orientation,
ornt_transform, apply_orientation, aff2axcodes; DICOM's LPS affine negated into RAS for it):
the closest LPS+ axes, as vio_orient states them: "x=L y=P z=S (stored R,A,S)", or "(as stored)",
", oblique" when an axis is more than 0.81 degrees off its world axis; a file without
orientation: "x,y,z as stored".

Cases whose name starts with "refuse-" are files qvr must refuse: the expected file holds
"refused" and a phrase the message must contain, checked here to be true by the same readers
(nibabel sees the 4th dim, pydicom the series count, the uneven steps, the colour samples).

Run with Debian's /usr/bin/python3 (the packages live there), after the data is fetched:
    for p in mricron-data python3-nibabel python3-pydicom invesalius-examples; do
        bash tests/data/fetch-deb.sh $p; done
    /usr/bin/python3 tools/io/expect_lib.py build/data
"""
import glob
import os
import plistlib
import subprocess
import sys
import tarfile
import tempfile

import nibabel as nib
import numpy as np
import pydicom
from nibabel import orientations as orn

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXPECTED = os.path.join(ROOT, "tests", "io", "expected-lib")


def fnv1a(arr):
    """FNV-1a 64 of the samples, little-endian, in the array's C order (the caller arranges
    x fastest)."""
    le = np.ascontiguousarray(arr, dtype=arr.dtype.newbyteorder("<"))
    h = 0xcbf29ce484222325
    for b in le.tobytes():
        h ^= b
        h = (h * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return h


def type_name(dt):
    kind = {"u": "u", "i": "i", "f": "f"}[dt.kind]
    return "%s%d" % (kind, dt.itemsize * 8)


def g(x):
    return "%.9g" % x


def source_line(fmt, zyx, spacing, slope, inter):
    """zyx: samples indexed [z][y][x] (C order = x fastest)."""
    phys = slope * zyx.astype(np.float64) + inter
    nz, ny, nx = zyx.shape
    return ("format %s type %s dims %d,%d,%d spacing %s,%s,%s slope %s intercept %s min %s max %s "
            "fnv1a 0x%016x" % (fmt, type_name(zyx.dtype), nx, ny, nz, g(spacing[0]), g(spacing[1]),
                               g(spacing[2]), g(slope), g(inter), g(phys.min()), g(phys.max()),
                               fnv1a(zyx)))


def orient_line(zyx, spacing, aff_ras):
    """The vio_orient line for samples zyx with the RAS+ affine aff_ras (None: no orientation)."""
    nz, ny, nx = zyx.shape
    if aff_ras is None:
        return "axes x,y,z as stored dims %d,%d,%d spacing %s,%s,%s fnv1a 0x%016x" % (
            nx, ny, nz, g(spacing[0]), g(spacing[1]), g(spacing[2]), fnv1a(zyx))
    xyz = np.transpose(zyx, (2, 1, 0))  # index [x][y][z]
    ornt = orn.io_orientation(aff_ras)
    codes = orn.aff2axcodes(aff_ras)
    oblique = False
    for a in range(3):
        col = aff_ras[:3, a]
        cos = abs(col[int(ornt[a, 0])]) / np.linalg.norm(col)
        oblique |= cos < 0.9999
    target = orn.axcodes2ornt(("L", "P", "S"))
    tr = orn.ornt_transform(ornt, target)
    out = orn.apply_orientation(xyz, tr)
    sp = [0.0, 0.0, 0.0]
    for a in range(3):
        sp[int(tr[a, 0])] = spacing[a]
    moved = tuple(codes) != ("L", "P", "S")
    what = ("stored %s" % ",".join(codes)) if moved else "as stored"
    if oblique:
        what += ", oblique"
    ozyx = np.transpose(out, (2, 1, 0))
    oz, oy, ox = ozyx.shape
    return "axes x=L y=P z=S (%s) dims %d,%d,%d spacing %s,%s,%s fnv1a 0x%016x" % (
        what, ox, oy, oz, g(sp[0]), g(sp[1]), g(sp[2]), fnv1a(ozyx))


# ---- NIfTI: nibabel ---------------------------------------------------------------------------
def expect_nifti(path):
    img = nib.load(path)
    hdr = img.header
    raw = np.asanyarray(img.dataobj.get_unscaled())
    while raw.ndim > 3 and raw.shape[-1] == 1:
        raw = raw[..., 0]
    assert raw.ndim <= 3, "%s: %d dims" % (path, raw.ndim)
    while raw.ndim < 3:
        raw = raw[..., np.newaxis]
    raw = raw.astype(raw.dtype.newbyteorder("="))
    zooms = list(hdr.get_zooms()[:3]) + [1.0] * (3 - len(hdr.get_zooms()[:3]))
    spacing = [float(z) if z > 0 else 1.0 for z in zooms]
    slope = float(img.dataobj.slope)
    inter = float(img.dataobj.inter)
    zyx = np.transpose(raw, (2, 1, 0))
    sform, qform = int(hdr["sform_code"]), int(hdr["qform_code"])
    aff = img.affine if (sform > 0 or qform > 0) else None
    return [source_line("NIfTI", zyx, spacing, slope, inter), orient_line(zyx, spacing, aff)]


# ---- DICOM: pydicom ---------------------------------------------------------------------------
def dicom_scaling(ds):
    if "RescaleSlope" in ds or "RescaleIntercept" in ds:
        return float(ds.get("RescaleSlope", 1.0)), float(ds.get("RescaleIntercept", 0.0))
    if ds.get("Modality") == "RTDOSE" and "DoseGridScaling" in ds:
        return float(ds.DoseGridScaling), 0.0
    return 1.0, 0.0


def dicom_affine_ras(ds, spacing, origin):
    if "ImageOrientationPatient" not in ds:
        return None
    iop = [float(v) for v in ds.ImageOrientationPatient]
    row, col = np.array(iop[:3]), np.array(iop[3:])
    normal = np.cross(row, col)
    aff = np.eye(4)
    aff[:3, 0] = row * spacing[0]
    aff[:3, 1] = col * spacing[1]
    aff[:3, 2] = normal * spacing[2]
    aff[:3, 3] = origin
    aff[0, :] *= -1  # LPS+ -> RAS+
    aff[1, :] *= -1
    return aff


def expect_dicom_file(path, pixels_from=None):
    ds = pydicom.dcmread(path)
    px = pydicom.dcmread(pixels_from) if pixels_from else ds
    arr = px.pixel_array
    assert int(ds.SamplesPerPixel) == 1
    if arr.ndim == 2:
        arr = arr[np.newaxis]
    arr = arr.astype(arr.dtype.newbyteorder("="))
    ps = [float(v) for v in ds.PixelSpacing] if "PixelSpacing" in ds else [1.0, 1.0]
    spacing = [ps[1], ps[0], 1.0]
    if arr.shape[0] > 1 and "GridFrameOffsetVector" in ds:
        off = [float(v) for v in ds.GridFrameOffsetVector]
        spacing[2] = (off[-1] - off[0]) / (len(off) - 1)
    slope, inter = dicom_scaling(ds)
    origin = [float(v) for v in ds.ImagePositionPatient] if "ImagePositionPatient" in ds else [0, 0, 0]
    aff = dicom_affine_ras(ds, spacing, origin)
    return [source_line("DICOM", arr, spacing, slope, inter), orient_line(arr, spacing, aff)]


def expect_dicom_series(folder):
    slices = []
    for f in sorted(os.listdir(folder)):
        ds = pydicom.dcmread(os.path.join(folder, f))
        slices.append(ds)
    iop = [float(v) for v in slices[0].ImageOrientationPatient]
    normal = np.cross(iop[:3], iop[3:])
    slices.sort(key=lambda d: float(np.dot([float(v) for v in d.ImagePositionPatient], normal)))
    along = [float(np.dot([float(v) for v in d.ImagePositionPatient], normal)) for d in slices]
    step = (along[-1] - along[0]) / (len(along) - 1)
    arr = np.stack([d.pixel_array for d in slices])
    arr = arr.astype(arr.dtype.newbyteorder("="))
    ps = [float(v) for v in slices[0].PixelSpacing]
    spacing = [ps[1], ps[0], step]
    slope, inter = dicom_scaling(slices[0])
    origin = [float(v) for v in slices[0].ImagePositionPatient]
    aff = dicom_affine_ras(slices[0], spacing, origin)
    return [source_line("DICOM", arr, spacing, slope, inter), orient_line(arr, spacing, aff)]


# ---- InVesalius: tarfile + plistlib + numpy ---------------------------------------------------
def expect_inv3(path):
    with tarfile.open(path, "r:gz") as tar:
        members = {os.path.basename(m.name): m for m in tar.getmembers() if m.isfile()}
        main = plistlib.loads(tar.extractfile(members["main.plist"]).read())
        mx = main["matrix"]
        raw = tar.extractfile(members[os.path.basename(mx["filename"])]).read()
    arr = np.frombuffer(raw, dtype=np.dtype(mx["dtype"]).newbyteorder("<")).reshape(mx["shape"])
    arr = arr.astype(arr.dtype.newbyteorder("="))
    spacing = [float(v) for v in main["spacing"]]
    return [source_line("InVesalius", arr, spacing, 1.0, 0.0), orient_line(arr, spacing, None)]


# ---- refusals: the independent reader confirms the problem the phrase names -------------------
def confirm_refusal(reader, path, phrase):
    if reader == "nifti":
        shape = nib.load(path).shape
        assert len(shape) > 3 and shape[3] > 1 and ("dim[4] is %d" % shape[3]) == phrase, shape
    elif "series" in phrase:
        uids = {str(pydicom.dcmread(os.path.join(path, f), stop_before_pixels=True).SeriesInstanceUID)
                for f in os.listdir(path)}
        assert phrase == "holds %d series" % len(uids), uids
    elif "uneven" in phrase:
        zs = sorted(float(pydicom.dcmread(os.path.join(path, f)).ImagePositionPatient[2])
                    for f in os.listdir(path))
        steps = np.diff(zs)
        assert steps.max() - steps.min() > 0.1, steps
    elif "SamplesPerPixel" in phrase:
        assert phrase == "SamplesPerPixel is %d" % pydicom.dcmread(path).SamplesPerPixel
    elif "the file holds" in phrase:
        ds = pydicom.dcmread(path)
        need = ds.Rows * ds.Columns * ds.BitsAllocated // 8
        assert phrase == "the file holds %d of its %d bytes" % (len(ds.PixelData), need)
    elif "Big Endian" in phrase:
        ds = pydicom.dcmread(path)
        assert ds.file_meta.TransferSyntaxUID == "1.2.840.10008.1.2.2" and ds.BitsAllocated == 32
    elif "cannot decode" in phrase:
        # pydicom's README: a copy of JPEG2000.dcm with 4 codestream bytes replaced by a
        # Sequence Delimiter; check exactly that against the original.
        bad = pydicom.dcmread(path).PixelData
        good = pydicom.dcmread(os.path.join(os.path.dirname(path), "JPEG2000.dcm")).PixelData
        diff = sum(1 for a, b in zip(bad, good) if a != b)
        assert len(bad) == len(good) and 1 <= diff <= 4 and b"\xfe\xff\xdd\xe0" in bad, diff
    else:
        raise AssertionError("no check for %s" % phrase)


def resolve(data, derived, src):
    kind, rest = src.split(":", 1)
    if kind == "deb":
        return os.path.join(data, "debs", rest)
    if kind == "derived":
        return os.path.join(derived, rest)
    raise ValueError(src)


def main():
    data = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", "data")
    derived = tempfile.mkdtemp(prefix="qvr-derived-")
    subprocess.run([sys.executable, os.path.join(ROOT, "tools", "io", "derive_lib.py"), data,
                    derived], check=True)
    with open(os.path.join(EXPECTED, "cases.tsv")) as f:
        cases = [l.rstrip("\n").split("\t") for l in f if l.strip() and not l.startswith("#")]
    for case in cases:
        name, reader, src = case[:3]
        path = resolve(data, derived, src)
        if name.startswith("refuse-"):
            phrase = case[3]
            confirm_refusal(reader, path, phrase)
            lines = ["refused " + phrase]
        elif reader == "nifti":
            lines = expect_nifti(path)
        elif reader == "dicom" and os.path.isdir(path):
            lines = expect_dicom_series(path)
        elif reader == "dicom":
            pixels = resolve(data, derived, case[3]) if len(case) > 3 else None
            lines = expect_dicom_file(path, pixels)
        elif reader == "inv3":
            lines = expect_inv3(path)
        else:
            raise ValueError(reader)
        with open(os.path.join(EXPECTED, name + ".txt"), "w") as out:
            out.write("\n".join(lines) + "\n")
        print("%-28s %s" % (name, lines[0]))


if __name__ == "__main__":
    main()
