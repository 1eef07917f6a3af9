#!/bin/sh
# run.sh TGT "RUNS" FRAMECMP "TARGETS" - the nine-target bit-exactness test.
# RUNS: CONFIG:VOLUME pairs, e.g. "default:ml41 default:brain64 tf16-8:ml41u16": the test image of
# that volume, built in that core configuration. Scenes of a non-default configuration are shown
# as SCENE[CONFIG].
# Runs the firmware test image of every volume on every target (hosted ones directly or through
# qemu-user, bare-metal ones in qemu-system), then compares every frame with the x86-64 host's
# (the native build of the same image). Prints one line per target and scene and a closing
# "N passed, N failed"; exit status 1 if anything failed. Run commands come from mk/ports.mk in
# TRUN_<target> (dashes as underscores); every run is wrapped in timeout $PORT_TIMEOUT.
set -u
TGT=$1 RUNS=$2 FRAMECMP=$3 TARGETS=$4
: "${PORT_TIMEOUT:=60}"
# Configurations whose frames must equal the default configuration's (optimisation level only).
: "${SAME_AS_DEFAULT:=os-full}"
ROOT=$(pwd)
# TGT (the build's targets folder) may be relative to the source tree or absolute (BUILD=/path).
case $TGT in /*) ;; *) TGT=$ROOT/$TGT ;; esac
OUT=$TGT/run
rm -rf "$OUT"
mkdir -p "$OUT"
REF=x86-64

# run_image TARGET CONFIG VOLSET: runs it in $OUT/TARGET/CONFIG-VOLSET; console text in
# console.log, exit status in rc.
run_image() {
    t=$1 c=$2 v=$3
    d=$OUT/$t/$c-$v
    mkdir -p "$d"
    elf=$TGT/$t/$c/qvr_test_$v.elf
    var=TRUN_$(echo "$t" | tr - _)
    eval "cmd=\${$var}"
    # Semihosting console text arrives on QEMU's stderr, the RISC-V UART on stdout: merge both.
    (cd "$d" && timeout "$PORT_TIMEOUT" $cmd "$elf" >console.log 2>&1)
    echo $? >"$d/rc"
}

for t in $TARGETS; do
    for r in $RUNS; do
        run_image "$t" "${r%%:*}" "${r#*:}"
    done
done

pass=0 fail=0 skip=0 trimmed=0
report() { # STATUS TARGET SCENE TEXT
    printf '%-4s %-10s %-22s %s\n' "$1" "$2" "$3" "$4"
    if [ "$1" = PASS ]; then pass=$((pass + 1)); else fail=$((fail + 1)); fi
}

for r in $RUNS; do
    c=${r%%:*} v=${r#*:}
    sfx=
    [ "$c" = default ] || sfx="[$c]"
    reflog=$OUT/$REF/$c-$v/console.log
    scenes=$(awk '$1 == "scene" { print $2 }' "$reflog")
    if [ -z "$scenes" ]; then
        report FAIL "$REF" "$v$sfx" "host image printed no scenes (rc $(cat "$OUT/$REF/$c-$v/rc")): $(tail -n 1 "$reflog")"
        continue
    fi
    for t in $TARGETS; do
        d=$OUT/$t/$c-$v
        log=$d/console.log
        rc=$(cat "$d/rc")
        endian=$(awk '$1 == "image" { for (i = 2; i <= NF; i++) if ($i ~ /^endian=/) { sub(/endian=/, "", $i); print $i } }' "$log")
        for s0 in $scenes; do
            s=$s0
            refline=$(awk -v s="$s0" '$1 == "scene" && $2 == s' "$reflog")
            line=$(awk -v s="$s0" '$1 == "scene" && $2 == s' "$log")
            s=$s0$sfx
            set -- $refline
            w=$3 h=$4 bpp=$5 refstatus=$6
            if [ "$refstatus" != ok ]; then
                report FAIL "$t" "$s" "no host frame: host says: ${refline#scene }"
                continue
            fi
            if [ -z "$line" ]; then
                why="no result line (image exit status $rc"
                [ "$rc" = 124 ] && why="$why: timed out after ${PORT_TIMEOUT}s"
                why="$why); last console line: $(tail -n 1 "$log" | tr -d '\r')"
                report FAIL "$t" "$s" "$why"
                continue
            fi
            set -- $line
            if [ "$6" = nomem ]; then
                # Only a board whose RAM truly is smaller than qvr_mem_required() may skip a scene
                # (the micro:bit: 16 KiB); the image checked NEED > HAVE before saying so.
                printf '%-4s %-10s %-22s %s\n' SKIP "$t" "$s" "qvr_mem_required() = $7 bytes, the board has $8 bytes of free RAM"
                skip=$((skip + 1))
                continue
            fi
            if [ "$6" = disabled ] && case " ${TRIMMED_TARGETS:-} " in *" $t "*) true ;; *) false ;; esac &&
                case "$*" in *"(expected"*) false ;; *) true ;; esac; then
                # A board whose flash cannot hold the whole core leaves a feature out of its test
                # build (mk/ports.mk TRIMMED_TARGETS, TFEAT_*); the core refused the scene as it
                # must without the feature.
                printf '%-4s %-10s %-22s %s\n' SKIP "$t" "$s" "compiled out of this board's build (flash): $7, refused ($8)"
                trimmed=$((trimmed + 1))
                continue
            fi
            if [ "$6" != ok ]; then
                shift 5
                report FAIL "$t" "$s" "$*"
                continue
            fi
            hash=${7#hash=}
            swap=
            [ "$endian" = big ] && swap=--swap16
            refraw=$OUT/$REF/$c-$v/$s0.raw
            what=x86-64
            # Configurations that only change the optimisation level must not change a byte: the
            # host's own frames in them are compared with its default (-O2) frames.
            if [ "$t" = "$REF" ] && [ "$c" != default ] && [ -d "$OUT/$REF/default-$v" ] &&
                case " $SAME_AS_DEFAULT " in *" $c "*) true ;; *) false ;; esac; then
                refraw=$OUT/$REF/default-$v/$s0.raw
                what="the x86-64 default (-O2) build"
            fi
            res=$("$FRAMECMP" --ref "$refraw" --got "$d/$s0.raw" --width "$w" --height "$h" --bpp "$bpp" $swap --hash "$hash")
            if [ $? -eq 0 ]; then
                report PASS "$t" "$s" "${w}x${h}x${bpp} identical to $what, hash $hash"
            else
                report FAIL "$t" "$s" "$res"
            fi
        done
        if [ "$rc" != 0 ] && ! grep -q '^done .* errors=0$' "$log"; then
            report FAIL "$t" "$v-image$sfx" "image exit status $rc; last console line: $(tail -n 1 "$log" | tr -d '\r')"
        fi
    done
done
[ "$skip" -gt 0 ] && echo "$skip skipped: scenes needing more working memory than the board has (listed above)"
[ "$trimmed" -gt 0 ] && echo "$trimmed skipped: scenes of a feature left out of a board's build for its flash (listed above)"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
