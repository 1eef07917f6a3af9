#!/usr/bin/env bash
# make-cases.sh OUTDIR - writes the quantity-file (.qvrq) bad-input cases (tests/bad-input/README.md)
# into OUTDIR: each <case>.qvrq with its <case>.expect, the one line `qvr remap` must print. The
# files are built here from the format of host-sim/io/qvrq.h (not by qvr), so a writer and a
# reader that drifted from the documented layout together would still be caught: a valid 4x3
# file, then one defect each (the CRC recomputed unless the case is about the CRC).
set -euo pipefail
out=${1:?usage: make-cases.sh OUTDIR}
mkdir -p "$out"
python3 - "$out" <<'PY'
import os, struct, sys, zlib
out = sys.argv[1]

def header(w=4, h=3, version=1, rec=16, vtype=0, gamma=65536, tau=65536, unit=65536,
           integ=0, order=0, stop=0, two_r=34.0, origin=0, reserved=0, magic=b'QVRQ'):
    return magic + struct.pack('<8I3Id2I', version, w, h, rec, vtype, gamma, tau, unit, integ,
                               order, stop, two_r, origin, reserved)

def records(n, flags=1):
    # M = 0.5, D = 0.25, C = 0.375, S = 2.0, tau I = 0.5: a ray that met density
    return b''.join(struct.pack('<4H2I', 32768, 16384, 24576, flags, 2 << 16, 1 << 31)
                    for _ in range(n))

def with_crc(body):
    return body + struct.pack('<I', zlib.crc32(body) & 0xffffffff)

cases = {}
def case(name, data, expect):
    cases[name] = expect
    open(os.path.join(out, name + '.qvrq'), 'wb').write(data)

good = with_crc(header() + records(12))
assert len(good) == 64 + 12 * 16 + 4
case('empty', b'', '@FILE@: 0 bytes: too short for a quantity file (a .qvrq file starts with a 64-byte header)')
case('png', b'\x89PNG\r\n\x1a\n' + bytes(100),
     '@FILE@: not a quantity file (its first 4 bytes are not the magic QVRQ)')
case('wrong-magic', b'QVRX' + good[4:],
     '@FILE@: not a quantity file (its first 4 bytes are not the magic QVRQ)')
case('wrong-version', with_crc(header(version=2) + records(12)),
     '@FILE@: quantity file format version 2; this qvr reads version 1')
case('short-header', good[:40],
     '@FILE@: 40 bytes: truncated (the header alone is 64 bytes, the CRC 4)')
case('record-size', with_crc(header(rec=20) + records(12)),
     '@FILE@: record size 20 bytes; version 1 records are 16 bytes')
case('dims-zero', with_crc(header(w=0)),
     '@FILE@: image 0x3; each dimension must be in 1..4096 (QVR_MAX_IMAGE_DIM)')
case('dims-over-max', with_crc(header(h=5000) + records(12)),
     '@FILE@: image 4x5000; each dimension must be in 1..4096 (QVR_MAX_IMAGE_DIM)')
case('truncated', good[:64 + 5 * 16],
     '@FILE@: 144 bytes, but a 4x3 quantity file is exactly 260 (truncated)')
case('trailing-bytes', good + b'\0\0\0\0',
     '@FILE@: 264 bytes, but a 4x3 quantity file is exactly 260 (data after its CRC)')
case('size-mismatch', with_crc(header(w=5) + records(12)),
     '@FILE@: 260 bytes, but a 5x3 quantity file is exactly 308 (truncated)')
damaged = bytearray(good)
damaged[64 + 7 * 16 + 9] ^= 0x10         # one bit of pixel 7's S
crc = zlib.crc32(good[:-4]) & 0xffffffff
bad = zlib.crc32(bytes(damaged[:-4])) & 0xffffffff
case('bad-crc', bytes(damaged),
     '@FILE@: CRC-32 mismatch (stored %08x, computed %08x): the file is damaged' % (crc, bad))
case('tau-zero', with_crc(header(tau=0) + records(12)),
     "@FILE@: tau 0 (Q16.16 0) outside the core's [0.001, 1000]")
case('gamma-high', with_crc(header(gamma=9 << 16) + records(12)),
     "@FILE@: gamma 9 (Q16.16 589824) outside the core's [0.1, 8]")
case('unit-zero', with_crc(header(unit=0) + records(12)),
     '@FILE@: unit distance 0 (Q16.16 0) outside [1/16, 1024]')
case('integration', with_crc(header(integ=3) + records(12)),
     '@FILE@: integration 3; expected 0 (uniform), 1 (cell) or 2 (preint)')
case('order', with_crc(header(order=2) + records(12)),
     '@FILE@: order 2; expected 0 (f2b) or 1 (b2f)')
case('voxel-type', with_crc(header(vtype=7) + records(12)),
     '@FILE@: voxel type 7; expected 0 (u8) or 1 (u16)')
case('stop-all', with_crc(header(stop=2) + records(12)),
     '@FILE@: stop_all 2; expected 0 or 1')
case('two-r-nan', with_crc(header(two_r=float('nan')) + records(12)),
     '@FILE@: 2R = nan unit distances; expected a finite number in [0, 1e12]')
case('origin', with_crc(header(origin=5) + records(12)),
     '@FILE@: origin 5; expected 0 (qvr render) or 1 (qvr reference)')
case('reserved', with_crc(header(reserved=1) + records(12)),
     '@FILE@: reserved header field is 1; version 1 writes 0')
case('flags-unknown', with_crc(header() + records(11) + records(1, flags=5)),
     '@FILE@: pixel 3,2 has flags 0x0005; expected a combination of 1 (density) and 2 (stopped, only with density)')
case('flags-stopped-alone', with_crc(header() + records(1, flags=2) + records(11)),
     '@FILE@: pixel 0,0 has flags 0x0002; expected a combination of 1 (density) and 2 (stopped, only with density)')
# a valid header, made 300 MB long by the shell below
open(os.path.join(out, 'huge.qvrq'), 'wb').write(header())
for name, expect in cases.items():
    open(os.path.join(out, name + '.expect'), 'w').write(expect + '\n')
PY
# not a plain file: a folder with the extension
mkdir -p "$out/directory.qvrq"
echo '@FILE@: not a regular file (a quantity file is one)' > "$out/directory.expect"
# larger than any image's file (sparse: no disk space): refused by its size, without reading it
truncate -s 300M "$out/huge.qvrq"
echo '@FILE@: 314572800 bytes: larger than any quantity file (at most 268435524)' > "$out/huge.expect"
