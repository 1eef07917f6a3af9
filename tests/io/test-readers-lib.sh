#!/usr/bin/env bash
# test-readers-lib.sh READ_SOURCE [WORK] - the library readers (NIfTI through nifticlib, DICOM
# through GDCM, InVesalius .inv3 through libarchive + libplist) on real files from Debian
# packages (mricron-data, python3-nibabel, python3-pydicom, invesalius-examples; fetched with
# tests/data/fetch-deb.sh, never committed) and on files derived from them by
# tools/io/derive_lib.py (a header field changed, a .nii split into .hdr/.img).
#
# For every case of tests/io/expected-lib/cases.tsv, `READ_SOURCE READER FILE --orient` must print
# exactly tests/io/expected-lib/NAME.txt: dims, type, spacing, slope/intercept, min/max of the
# physical values and the FNV-1a of the stored samples, then vio_orient's axis line with the
# reordered samples' checksum. Those files were written once by tools/io/expect_lib.py from
# independent readers (nibabel, pydicom, tarfile + plistlib + numpy): the comparison is exact
# because both sides print the same doubles with %.9g (no tolerance is needed: the values are
# the file's own numbers, or one multiply-add in double on both sides). refuse-* cases must exit
# 2 with one line on stderr containing the phrase the expected file names.
#
# QVR_DATA (default build/data) is where the packages are unpacked; it is shared by all builds.
set -uo pipefail
rs=${1:?usage: test-readers-lib.sh READ_SOURCE [WORK]}
work=${2:-$(dirname "$rs")/readers-lib}
data=${QVR_DATA:-build/data}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
expected=$here/expected-lib
py=/usr/bin/python3
[ -x "$py" ] || py=python3
# Under make SAN=1: leaks inside Debian's codec libraries are suppressed (documented there).
export LSAN_OPTIONS="${LSAN_OPTIONS:+$LSAN_OPTIONS:}suppressions=$here/../lsan.supp:print_suppressions=0"

for p in mricron-data python3-nibabel python3-pydicom invesalius-examples; do
    bash "$root/tests/data/fetch-deb.sh" "$p" "$data" >/dev/null || {
        echo "test-readers-lib: FAIL: cannot fetch the Debian package $p (see above)" >&2
        exit 1
    }
done
rm -rf "$work"
mkdir -p "$work/derived"
"$py" "$root/tools/io/derive_lib.py" "$data" "$work/derived" || {
    echo "test-readers-lib: FAIL: tools/io/derive_lib.py" >&2
    exit 1
}

pass=0 fail=0
failed() { echo "FAIL $1: $2"; fail=$((fail + 1)); }
while IFS=$'\t' read -r name reader src extra; do
    case "$name" in ''|'#'*) continue ;; esac
    case "$src" in
        deb:*) file=$data/debs/${src#deb:} ;;
        derived:*) file=$work/derived/${src#derived:} ;;
        *) failed "$name" "unknown source $src"; continue ;;
    esac
    exp=$expected/$name.txt
    [ -f "$exp" ] || { failed "$name" "no $exp (run tools/io/expect_lib.py)"; continue; }
    "$rs" "$reader" "$file" --orient >"$work/$name.out" 2>"$work/$name.err"
    rc=$?
    if [[ $name == refuse-* ]]; then
        phrase=$(sed -n '1s/^refused //p' "$exp")
        lines=$(wc -l <"$work/$name.err")
        if [ "$rc" -ne 2 ]; then
            failed "$name" "exit $rc, expected 2 (a refusal); stdout: $(head -c 200 "$work/$name.out")"
        elif [ "$lines" -ne 1 ] || [ -s "$work/$name.out" ]; then
            failed "$name" "expected one line on stderr and nothing on stdout, got $lines lines: $(head -c 300 "$work/$name.err")"
        elif ! grep -qF -- "$phrase" "$work/$name.err"; then
            failed "$name" "the message does not say \"$phrase\": $(cat "$work/$name.err")"
        else
            echo "ok   $name: $(cat "$work/$name.err" | sed "s|$data/debs/||")"
            pass=$((pass + 1))
        fi
        continue
    fi
    if [ "$rc" -ne 0 ]; then
        failed "$name" "exit $rc: $(cat "$work/$name.err")"
        continue
    fi
    if ! diff -u "$exp" "$work/$name.out" >"$work/$name.diff"; then
        failed "$name" "output differs from the independent reader's:"
        sed 's/^/    /' "$work/$name.diff"
        continue
    fi
    echo "ok   $name: $(sed -n 2p "$work/$name.out" | cut -d' ' -f2-8)"
    pass=$((pass + 1))
done <"$expected/cases.tsv"

echo "test-readers-lib: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
