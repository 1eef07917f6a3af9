#!/usr/bin/env bash
# tests/bad-input/tf2d/make-cases.sh OUTDIR - the 2D TF cases that are binary or not files
# (tests/bad-input/README.md): each <case>.tf2d with its <case>.expect in OUTDIR.
set -euo pipefail
out=$1
mkdir -p "$out"

# A folder where a 2D TF file is expected.
mkdir -p "$out/directory.tf2d"
echo '@FILE@: cannot read: Is a directory' > "$out/directory.expect"

# A binary file: a valid header, then bytes 0..255 (a NUL first).
{ printf 'qvr-tf2d 1\ngmag-max 60\n'; printf "$(printf '\\%03o' $(seq 0 255))"; } > "$out/binary.tf2d"
echo '@FILE@:3: not a text file (a NUL byte)' > "$out/binary.expect"
