#!/usr/bin/env bash
# tests/bad-input/tf/make-cases.sh OUTDIR - the TF cases that are binary, big or not files
# (tests/bad-input/README.md): each <case>.tf with its <case>.expect in OUTDIR.
set -euo pipefail
out=$1
mkdir -p "$out"

# A folder where a TF file is expected.
mkdir -p "$out/directory.tf"
echo '@FILE@: cannot read: Is a directory' > "$out/directory.expect"

# A binary file: a valid first line, then bytes 0..255 (a NUL first: getline's line ends there).
{ printf '0 0 0 0 0\n'; printf "$(printf '\\%03o' $(seq 0 255))"; } > "$out/binary.tf"
echo '@FILE@:2: not a text file (a NUL byte)' > "$out/binary.expect"

# A 200000-character line: one number too large for a double (the message quotes 20 bytes).
{ printf '0 0 0 0 0\n'; head -c 200000 /dev/zero | tr '\0' '1'; printf ' 1 1 1 1\n'; } > "$out/huge-line.tf"
echo '@FILE@:2: not a number: "11111111111111111111"... (expected `value r g b alpha`)' > "$out/huge-line.expect"

# More control points than the core takes (QVR_MAX_TF_POINTS = 256).
for v in $(seq 0 256); do echo "$((v % 256)) 0 0 0 0"; done | sort -n > "$out/too-many-points.tf"
echo '@FILE@:257: more than 256 control points' > "$out/too-many-points.expect"
