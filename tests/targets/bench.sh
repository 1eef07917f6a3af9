#!/bin/sh
# bench.sh TGT PLUGIN "TARGETS" "VOLSETS" - instructions per frame and per ray sample on every
# emulated target, counted by the TCG plugin tests/targets/insn_count.c (x86-64 runs under
# qemu-x86_64 for this). One frame costs count(bench S 2) - count(bench S 1): start-up, qvr_init
# and qvr_set_tf cancel out, what remains is one qvr_render call (ray setup, sampling, compositing,
# output conversion; the benchmark sink drops the strips). Per sample = per frame / samples, so it
# includes the per-ray and per-pixel overheads. On the bare-metal targets the plugin also counts
# calls of the libgcc helpers for 64-bit multiplication and division, the M0's costly ones.
# Estimated frames per second assume one instruction per cycle at the clock stated below (an
# optimistic bound: a Cortex-M0 load takes 2 cycles, a taken branch 3).
# Sabella's quantities (issue 13): q-uni (a render of the records, QVR_PIXEL_SABELLA_Q), rgb888-mdi
# (a render mapped to RGB888 strip by strip) and rgb888-mdi-remap (in bench mode one
# qvr_sabella_remap of a kept frame of records: no ray, so per pixel instead of per sample) share
# one geometry (64x48, tests/targets/scenes.c); a closing table gives the re-map's instructions as
# a share of the mapped render's and of the records' render, per target and volume.
# The V-buffer (issue 14): g64-vb and c160-vb are the frames of g64-cell and c160-cell (the
# cell-scheme ray caster) rendered by the V-buffer, g64-vb-band4 is g64-vb in bands of 4 rows
# (tests/targets/scenes.c); a closing table gives the V-buffer's instructions per frame as a
# multiple of the ray caster's on the same frame, per target and volume. (Its samples are
# pixel-segments integrated, the ray caster's its cell segments: compare per frame.)
# Results: stdout and TGT/bench-targets.md.
set -u
TGT=$1 PLUGIN=$2 TARGETS=$3 VOLSETS=$4
: "${PORT_TIMEOUT:=60}"
: "${BENCH_KINDS:=g64-uni g64-cell g64-mip c160-uni c160-cell c160-mip q-uni rgb888-mdi rgb888-mdi-remap g64-vb g64-vb-band4 c160-vb}"
ROOT=$(pwd)
# TGT (the build's targets folder) may be relative to the source tree or absolute (BUILD=/path).
case $TGT in /*) ;; *) TGT=$ROOT/$TGT ;; esac
OUT=$TGT/bench
rm -rf "$OUT"
mkdir -p "$OUT"
case $PLUGIN in /*) ;; *) PLUGIN=$ROOT/$PLUGIN ;; esac

clock_mhz() { # the usual clock of a board with that core (the assumption of the fps column)
    case $1 in
    cortex-m4f) echo 168 ;; # STM32F407
    cortex-m3) echo 72 ;;   # STM32F103
    cortex-m0) echo 16 ;;   # nRF51822 (micro:bit)
    rv32imc) echo 108 ;;    # GD32VF103
    *) echo - ;;
    esac
}
helpers_of() { # the helper symbols to count on a target
    case $1 in
    cortex-*) echo "__aeabi_lmul __aeabi_uldivmod __aeabi_ldivmod __aeabi_uidiv __aeabi_idiv __aeabi_uidivmod __aeabi_idivmod" ;;
    rv32imc) echo "__muldi3 __udivdi3 __divdi3 __umoddi3 __moddi3" ;;
    *) echo "" ;;
    esac
}

# count T V S R -> writes $OUT/T-S-R.{log,cnt}
count() {
    t=$1 v=$2 s=$3 r=$4
    elf=$TGT/$t/default/qvr_test_$v.elf
    cnt=$OUT/$t-$s-$r.cnt
    popt="$PLUGIN,out=$cnt"
    for h in $(helpers_of "$t"); do
        a=$(nm "$elf" 2>/dev/null | awk -v h="$h" '$3 == h { print $1 }')
        [ -n "$a" ] && popt="$popt,addr=0x$a"
    done
    var=TRUN_$(echo "$t" | tr - _)
    eval "cmd=\${$var}"
    case $t in
    x86-64) timeout "$PORT_TIMEOUT" qemu-x86_64 -plugin "$popt" "$elf" bench "$s" "$r" >"$OUT/$t-$s-$r.log" 2>&1 ;;
    aarch64 | armhf | s390x | powerpc)
        set -- $cmd
        q=$1
        shift
        timeout "$PORT_TIMEOUT" "$q" -plugin "$popt" "$@" "$elf" bench "$s" "$r" >"$OUT/$t-$s-$r.log" 2>&1 ;;
    *)
        cmd=$(echo "$cmd" | sed "s/target=native/target=native,arg=bench,arg=$s,arg=$r/")
        set -- $cmd
        q=$1
        shift
        timeout "$PORT_TIMEOUT" "$q" -plugin "$popt" "$@" "$elf" >"$OUT/$t-$s-$r.log" 2>&1 ;;
    esac
}

md=$TGT/bench-targets.md
{
    echo "| target | scene | instructions/frame | samples/frame | instructions/sample | __aeabi_lmul / 64-bit mul calls per frame | 64-bit div calls per frame | other helper calls per frame | est. fps (clock, 1 insn/cycle) |"
    echo "|---|---|---:|---:|---:|---:|---:|---|---:|"
} >"$md"
status=0
for t in $TARGETS; do
    for v in $VOLSETS; do
        for k in $BENCH_KINDS; do
            s=$v-$k
            count "$t" "$v" "$s" 1
            count "$t" "$v" "$s" 2
            c1=$OUT/$t-$s-1.cnt c2=$OUT/$t-$s-2.cnt
            line=$(grep '^bench ' "$OUT/$t-$s-2.log")
            case $line in
            *" nomem "*)
                set -- $line
                printf '%-10s %-20s skipped: qvr_mem_required() = %s bytes, the board has %s\n' "$t" "$s" "$4" "$5"
                echo "| $t | $s | skipped: needs $4 bytes of RAM, the board has $5 | | | | | | |" >>"$md"
                continue ;;
            *" disabled "*)
                # a feature a board's build leaves out for its flash (mk/ports.mk TRIMMED_TARGETS)
                set -- $line
                case " ${TRIMMED_TARGETS:-} " in
                *" $t "*)
                    printf '%-10s %-20s skipped: %s is compiled out of this board'"'"'s build (flash)\n' "$t" "$s" "$4"
                    echo "| $t | $s | skipped: $4 compiled out of this board's build (flash) | | | | | | |" >>"$md"
                    continue ;;
                esac ;;
            esac
            if [ ! -s "$c1" ] || [ ! -s "$c2" ] || [ -z "$line" ]; then
                echo "bench-targets: $t $s: no count ($(tail -n 1 "$OUT/$t-$s-2.log"))"
                status=1
                continue
            fi
            samples=$(echo "$line" | sed 's/.*samples=\([0-9]*\).*/\1/')
            mhz=$(clock_mhz "$t")
            per=$(awk 'FNR == 1 { f++ } $1 == "insns" { ins[f] = $2 } END { print ins[2] - ins[1] }' "$c1" "$c2")
            # Helper calls per frame, by name (the plugin reports addresses with bit 0 cleared).
            mul=0 div=0 other=
            elf=$TGT/$t/default/qvr_test_$v.elf
            for h in $(helpers_of "$t"); do
                a=$(nm "$elf" 2>/dev/null | awk -v h="$h" '$3 == h { print $1 }')
                [ -z "$a" ] && continue
                ae=$(printf '0x%x' $((0x$a & ~1)))
                d=$(awk -v a="$ae" 'FNR == 1 { f++ } $1 == "addr" && $2 == a { n[f] = $3 } END { print n[2] - n[1] }' "$c1" "$c2")
                case $h in
                __aeabi_lmul | __muldi3) mul=$((mul + d)) ;;
                __aeabi_uldivmod | __aeabi_ldivmod | __udivdi3 | __divdi3 | __umoddi3 | __moddi3) div=$((div + d)) ;;
                *) [ "$d" != 0 ] && other="$other $h=$d" ;;
                esac
            done
            [ -z "$(helpers_of "$t")" ] && mul=- div=- other=" -"
            ips=$(awk -v p="$per" -v n="$samples" 'BEGIN { if (n > 0) printf "%.1f", p / n; else print "-" }')
            # A re-map casts no ray: its instructions per pixel stand beside the renders'.
            case $line in *" pixels="*)
                px=$(echo "$line" | sed 's/.* pixels=\([0-9]*\).*/\1/')
                ips="- ($(awk -v p="$per" -v n="$px" 'BEGIN { printf "%.1f", p / n }') per pixel)" ;;
            esac
            case $k in q-uni | rgb888-mdi | rgb888-mdi-remap) echo "$t $v $k $per" >>"$OUT/sabella.txt" ;; esac
            case $k in g64-cell | g64-vb | g64-vb-band4 | c160-cell | c160-vb) echo "$t $v $k $per" >>"$OUT/vbuffer.txt" ;; esac
            fps=$(awk -v p="$per" -v m="$mhz" 'BEGIN { if (m == "-" || p <= 0) print "-"; else printf "%.1f (%d MHz)", m * 1e6 / p, m }')
            printf '%-10s %-20s %10s insns/frame %7s samples %7s insns/sample  mul64 %s div64 %s fps %s other:%s\n' \
                "$t" "$s" "$per" "$samples" "$ips" "$mul" "$div" "$fps" "${other:- none}"
            echo "| $t | $s | $per | $samples | $ips | $mul | $div |${other:- none} | $fps |" >>"$md"
            # Object-order scenes (splatting: BENCH_KINDS="... c64-splat-cone c160-splat-band1") take
            # no ray samples: their instructions per frame stand alone.
            case $ips in -*) ;; *) echo "$t $s $ips" >>"$OUT/per-sample.txt" ;; esac
        done
    done
done
# Cortex-M0 next to Cortex-M4F: what the missing 32x32->64 multiply and divide instructions cost.
if [ -s "$OUT/per-sample.txt" ]; then
    {
        echo
        echo "Instructions per sample, Cortex-M0 next to Cortex-M4F:"
        echo
        echo "| scene | cortex-m4f | cortex-m0 | M0 / M4F |"
        echo "|---|---:|---:|---:|"
    } >>"$md"
    echo
    echo "instructions per sample, Cortex-M0 next to Cortex-M4F:"
    awk '$1 == "cortex-m4f" { m4[$2] = $3; order[++n] = $2 } $1 == "cortex-m0" { m0[$2] = $3 }
        END { for (i = 1; i <= n; i++) { s = order[i]; if (s in m0)
                  printf "%s %s %s %.2f\n", s, m4[s], m0[s], m0[s] / m4[s]
              else printf "%s %s - -\n", s, m4[s] } }' "$OUT/per-sample.txt" | while read -r s a b r; do
        printf '  %-22s %8s %8s %6s\n' "$s" "$a" "$b" "$r"
        echo "| $s | $a | $b | $r |" >>"$md"
    done
fi

# Sabella: a re-map of a kept frame of records against the renders of the same frame.
if [ -s "$OUT/sabella.txt" ]; then
    {
        echo
        echo "Sabella's quantities, 64x48 (instructions per frame): a render of the records (QVR_PIXEL_SABELLA_Q), a render mapped to RGB888 (MDI), and qvr_sabella_remap of the kept records (no ray cast; needs the frame's records, 64x48x16 = 48 KB, in RAM):"
        echo
        echo "| target | volume | records render | mapped render | re-map | re-map / mapped render | re-map / records render |"
        echo "|---|---|---:|---:|---:|---:|---:|"
    } >>"$md"
    echo
    echo "Sabella 64x48, instructions per frame: records render / mapped render / re-map (re-map as a share of the mapped render):"
    awk '{ v[$1 " " $2 " " $3] = $4; if (!(($1 " " $2) in seen)) { seen[$1 " " $2] = 1; order[++n] = $1 " " $2 } }
        END { for (i = 1; i <= n; i++) { k = order[i]; q = v[k " q-uni"]; m = v[k " rgb888-mdi"]; r = v[k " rgb888-mdi-remap"]
                  rm = (r != "" && m > 0) ? sprintf("%.1f %%", 100 * r / m) : "-"
                  rq = (r != "" && q > 0) ? sprintf("%.1f %%", 100 * r / q) : "-"
                  printf "%s|%s|%s|%s|%s|%s\n", k, (q == "" ? "-" : q), (m == "" ? "-" : m), (r == "" ? "skipped (RAM)" : r), rm, rq } }' \
        "$OUT/sabella.txt" | while IFS='|' read -r tv q m r rm rq; do
        set -- $tv
        printf '  %-10s %-8s %10s %10s %14s  %s\n' "$1" "$2" "$q" "$m" "$r" "$rm"
        echo "| $1 | $2 | $q | $m | $r | $rm | $rq |" >>"$md"
    done
fi

# The V-buffer against the cell-scheme ray caster on the same frames (the same bytes).
if [ -s "$OUT/vbuffer.txt" ]; then
    {
        echo
        echo "The V-buffer against the cell-scheme ray caster on the same frames (instructions per frame; the frames are identical, checked on every target by make test-targets): g64 = 64x64 GRAY8 orthographic, c160 = 160x120 RGB565 perspective, both front to back; the V-buffer with the whole frame in one band, and g64 in bands of 4 rows:"
        echo
        echo "| target | volume | g64 ray caster | g64 V-buffer | V-buffer / ray caster | g64 V-buffer, bands of 4 | bands of 4 / one band | c160 ray caster | c160 V-buffer | V-buffer / ray caster |"
        echo "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"
    } >>"$md"
    echo
    echo "V-buffer against the cell ray caster, instructions per frame: g64 cell / vb / ratio, vb bands of 4 / ratio to one band, c160 cell / vb / ratio:"
    awk '{ v[$1 " " $2 " " $3] = $4; if (!(($1 " " $2) in seen)) { seen[$1 " " $2] = 1; order[++n] = $1 " " $2 } }
        function ratio(a, b) { return (a != "" && b != "" && b > 0) ? sprintf("%.2f", a / b) : "-" }
        function val(a) { return a == "" ? "-" : a }
        END { for (i = 1; i <= n; i++) { k = order[i]
                  gc = v[k " g64-cell"]; gv = v[k " g64-vb"]; gb = v[k " g64-vb-band4"]; cc = v[k " c160-cell"]; cv = v[k " c160-vb"]
                  if (gv == "" && gb == "" && cv == "") continue # no V-buffer row (skipped on this board)
                  printf "%s|%s|%s|%s|%s|%s|%s|%s|%s\n", k, val(gc), val(gv), ratio(gv, gc), val(gb), ratio(gb, gv), val(cc), val(cv), ratio(cv, cc) } }' \
        "$OUT/vbuffer.txt" | while IFS='|' read -r tv gc gv gr gb br cc cv cr; do
        set -- $tv
        printf '  %-10s %-8s %10s %10s %5s  %10s %5s  %11s %11s %5s\n' "$1" "$2" "$gc" "$gv" "$gr" "$gb" "$br" "$cc" "$cv" "$cr"
        echo "| $1 | $2 | $gc | $gv | $gr | $gb | $br | $cc | $cv | $cr |" >>"$md"
    done
fi

# Where the helper calls come from: every call site of a 64-bit multiply/divide helper (and, on the
# M0, of the 32-bit divide helpers: ARMv6-M has no divide instruction) is counted in one scene, and
# the calls per frame are summed by the calling function.
: "${BENCH_SITES_SCENE:=ml41-c160-uni}"
sv=${BENCH_SITES_SCENE%%-*}
{
    echo
    echo "Helper calls per frame by calling function ($BENCH_SITES_SCENE):"
    echo
    echo "| target | calling function (call site) | helper | calls per frame |"
    echo "|---|---|---|---:|"
} >>"$md"
echo
echo "helper calls per frame by calling function ($BENCH_SITES_SCENE):"
for t in $TARGETS; do
    case $t in cortex-* | rv32imc) ;; *) continue ;; esac
    elf=$TGT/$t/default/qvr_test_$sv.elf
    dump=cross-objdump
    case $t in rv32imc) dump=riscv64-unknown-elf-objdump ;; *) dump=arm-none-eabi-objdump ;; esac
    # "ADDR FUNCTION HELPER" for every call instruction to a helper.
    "$dump" -d "$elf" | awk '
        /^[0-9a-f]+ <.*>:$/ { fn = $2; gsub(/[<>:]/, "", fn) }
        /\t(bl|blx|jal|call)\t/ && /<(__aeabi_lmul|__aeabi_u?ldivmod|__aeabi_u?idiv|__aeabi_u?idivmod|__muldi3|__u?divdi3|__u?moddi3)>$/ {
            a = $1; sub(/:$/, "", a); h = $NF; gsub(/[<>]/, "", h)
            if (fn !~ /^__/) print a, fn, h
        }' >"$OUT/$t-sites.raw"
    # Add the source line of each call site (debug info: the images are built with -g).
    a2l=${dump%objdump}addr2line
    awk '{ print "0x" $1 }' "$OUT/$t-sites.raw" | "$a2l" -e "$elf" | sed "s|^$ROOT/||; s| (discriminator [0-9]*)||" >"$OUT/$t-sites.lines"
    paste -d ' ' "$OUT/$t-sites.raw" "$OUT/$t-sites.lines" >"$OUT/$t-sites.txt"
    popt1="$PLUGIN,out=$OUT/$t-sites-1.cnt" popt2="$PLUGIN,out=$OUT/$t-sites-2.cnt"
    while read -r a fn h line; do
        popt1="$popt1,addr=0x$a" popt2="$popt2,addr=0x$a"
    done <"$OUT/$t-sites.txt"
    var=TRUN_$(echo "$t" | tr - _)
    eval "cmd=\${$var}"
    for r in 1 2; do
        eval "popt=\$popt$r"
        c=$(echo "$cmd" | sed "s/target=native/target=native,arg=bench,arg=$BENCH_SITES_SCENE,arg=$r/")
        set -- $c
        q=$1
        shift
        timeout "$PORT_TIMEOUT" "$q" -plugin "$popt" "$@" "$elf" >/dev/null 2>&1
    done
    awk -v t="$t" '
        FILENAME ~ /sites.txt$/ { fn["0x" $1] = $2; h["0x" $1] = $3; src["0x" $1] = $4; next }
        FILENAME ~ /-1.cnt$/ && $1 == "addr" { c1[$2] = $3; next }
        FILENAME ~ /-2.cnt$/ && $1 == "addr" { d = $3 - c1[$2]; if (d > 0) sum[fn[$2] " " h[$2] " " src[$2]] += d }
        END { for (k in sum) { split(k, p, " "); printf "%s %s %s %s %d\n", t, p[1], p[2], p[3], sum[k] } }' \
        "$OUT/$t-sites.txt" "$OUT/$t-sites-1.cnt" "$OUT/$t-sites-2.cnt" | sort -k5,5nr >"$OUT/$t-sites.res"
    if [ -s "$OUT/$t-sites.res" ]; then
        while read -r tt fn h src n; do
            printf '  %-10s %-24s %-16s %-26s %9d\n' "$tt" "$fn" "$h" "$src" "$n"
            echo "| $tt | $fn ($src) | $h | $n |" >>"$md"
        done <"$OUT/$t-sites.res"
    else
        printf '  %-10s (no helper calls during a frame)\n' "$t"
        echo "| $t | - | - | 0 |" >>"$md"
    fi
done
echo "bench-targets: table written to $md"
exit $status
