#!/bin/sh
# matrix.sh TGT "CONFIGS" "VOLSETS" "TARGETS" - the build matrix, tested on the host.
# Make has already built the core for every configuration on every target (and linked the
# firmware images of the bare-metal ones). Here every configuration's x86-64 test image runs, and:
#   - every scene that needs only features the configuration keeps must give exactly the bytes of
#     the default configuration (leaving a feature out must not change anything else);
#   - every scene that needs a feature left out must be refused with the documented status
#     (QVR_ERR_PARAM; the image checks that and reports it as "disabled").
# One line per configuration, then "N passed, N failed"; exit status 1 on any failure.
set -u
TGT=$1 CONFIGS=$2 VOLSETS=$3 TARGETS=$4
: "${PORT_TIMEOUT:=60}"
ROOT=$(pwd)
# TGT (the build's targets folder) may be relative to the source tree or absolute (BUILD=/path).
case $TGT in /*) ;; *) TGT=$ROOT/$TGT ;; esac
OUT=$TGT/matrix
rm -rf "$OUT"
pass=0 fail=0
for c in $CONFIGS; do
    for v in $VOLSETS; do
        mkdir -p "$OUT/$c/$v"
        (cd "$OUT/$c/$v" && timeout "$PORT_TIMEOUT" "$TGT/x86-64/$c/qvr_test_$v.elf" >console.log 2>&1)
        echo $? >"$OUT/$c/$v/rc"
    done
done
for c in $CONFIGS; do
    same=0 refused=0 bad=
    for v in $VOLSETS; do
        d=$OUT/$c/$v
        ref=$OUT/default/$v
        [ -s "$d/console.log" ] || { bad="$bad; $v: no output (exit status $(cat "$d/rc"))"; continue; }
        while read -r tag name w h bpp status rest; do
            [ "$tag" = scene ] || continue
            case $status in
            ok)
                if cmp -s "$d/$name.raw" "$ref/$name.raw"; then
                    same=$((same + 1))
                else
                    bad="$bad; $name differs from the default configuration"
                fi ;;
            disabled)
                # The image adds "(expected QVR_ERR_PARAM)" when the core did not refuse it.
                case $rest in
                *"(expected"*) bad="$bad; $name: compiled out but not refused: $rest" ;;
                *) refused=$((refused + 1)) ;;
                esac ;;
            *) bad="$bad; $name: $status $rest" ;;
            esac
        done <"$d/console.log"
        grep -q '^done ' "$d/console.log" || bad="$bad; $v image did not finish (exit status $(cat "$d/rc"))"
    done
    nt=$(for t in $TARGETS; do [ -f "$TGT/$t/$c/libqvr.a" ] && echo "$t"; done | wc -l)
    if [ -z "$bad" ] && [ "$nt" -eq "$(echo $TARGETS | wc -w)" ]; then
        printf 'PASS %-16s built for %d target(s); host: %d scenes identical to the default build, %d refused as compiled out\n' "$c" "$nt" "$same" "$refused"
        pass=$((pass + 1))
    else
        printf 'FAIL %-16s built for %d target(s); host:%s\n' "$c" "$nt" "${bad#;}"
        fail=$((fail + 1))
    fi
done
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
