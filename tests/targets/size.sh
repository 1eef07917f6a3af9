#!/bin/sh
# size.sh TGT "TARGETS" "SIZE_CONFIGS" "VOLSETS" - footprint of the core per target and feature set.
#  Flash = .text + .rodata, RAM = .data + .bss of the core (src/ objects only; the test image's
#  port, volume and frame code are not counted). Bare-metal targets: measured in the linked
#  firmware image (the link map after --gc-sections, i.e. what a program rendering with the core
#  really carries), plus the libgcc helpers the core pulls in, listed separately. Hosted targets:
#  the sum over libqvr.a's members (no link-time garbage collection; shown for comparison).
#  Then qvr_mem_required() for every golden scene configuration (32-bit: Cortex-M4F; 64-bit:
#  x86-64), and the context size: the caller's RAM on top of the static RAM above; splatting's
#  and shading's working memory for typical displays (the "mem" lines of the default images);
#  the flash of splatting, of shading and 2D TFs and of Sabella's quantities and mapping
#  (differences of the size configurations), and the RAM of Sabella's records ("mem sabella-*");
#  the V-buffer's flash (os-vbuffer - os-cell) and working memory ("mem cell", "mem vbuffer":
#  QVR_VBUFFER_PIXEL_BYTES = 112 per band pixel on top of the cell scheme's).
# Output: stdout and TGT/size.md.
set -u
TGT=$1 TARGETS=$2 CONFIGS=$3 VOLSETS=$4
: "${PORT_TIMEOUT:=60}"
ROOT=$(pwd)
# TGT (the build's targets folder) may be relative to the source tree or absolute (BUILD=/path).
case $TGT in /*) ;; *) TGT=$ROOT/$TGT ;; esac
md=$TGT/size.md
tmp=$TGT/size-run
rm -rf "$tmp"
mkdir -p "$tmp"

sizetool() {
    case $1 in
    x86-64) echo size ;;
    aarch64) echo aarch64-linux-gnu-size ;;
    armhf) echo arm-linux-gnueabihf-size ;;
    s390x) echo s390x-linux-gnu-size ;;
    powerpc) echo powerpc-linux-gnu-size ;;
    rv32imc) echo riscv64-unknown-elf-size ;;
    *) echo arm-none-eabi-size ;;
    esac
}
feature_name() {
    case $1 in
    os-full) echo "all features" ;;
    os-raycast) echo "ray caster alone (uniform EA, f2b, ortho, u8)" ;;
    os-raycast-prebuilt) echo "ray caster alone, volumes with their own min-max blocks (no builder)" ;;
    os-no-preint) echo "all features but pre-integrated steps" ;;
    os-no-refine) echo "all features but refinement" ;;
    os-splat) echo "ray caster alone + flat splatting (SPLAT)" ;;
    os-hsplat) echo "ray caster alone + flat and hierarchical splatting (SPLAT, HSPLAT)" ;;
    os-no-splat) echo "all features but splatting (SPLAT=0, HSPLAT=0)" ;;
    os-shade) echo "ray caster alone + shading, scattering (SHADE)" ;;
    os-tf2d) echo "ray caster alone + shading and 2D TFs (SHADE, TF2D)" ;;
    os-sabella) echo "ray caster alone + Sabella's grey image (SABELLA)" ;;
    os-sabella-map) echo "ray caster alone + Sabella's quantities and HSV mapping (SABELLA, SABELLA_MAP)" ;;
    os-cell) echo "ray caster alone + the cell scheme (CELL)" ;;
    os-vbuffer) echo "ray caster alone + the cell scheme and the V-buffer (CELL, VBUFFER)" ;;
    *) echo "$1" ;;
    esac
}

# map_sizes MAP: "text rodata data bss helpers_flash" of the core's and libgcc's input sections.
map_sizes() {
    awk '
        function hex(h,   i, c, v) { # mawk has no strtonum
            v = 0; h = tolower(h); sub(/^0x/, "", h)
            for (i = 1; i <= length(h); i++) { c = index("0123456789abcdef", substr(h, i, 1)) - 1; v = v * 16 + c }
            return v
        }
        /^Linker script and memory map/ { on = 1; next }
        !on { next }
        NF == 1 && $1 ~ /^\./ { pending = $1; next }
        {
            sec = ""; addr = ""; sz = ""; file = ""
            if (NF >= 4 && $1 ~ /^\./ && $2 ~ /^0x/ && $3 ~ /^0x/) { sec = $1; addr = $2; sz = $3; file = $4 }
            else if (NF >= 3 && pending != "" && $1 ~ /^0x/ && $2 ~ /^0x/) { sec = pending; addr = $1; sz = $2; file = $3 }
            pending = ""
            if (sec == "" || file == "") next
            n = hex(sz)
            if (file ~ /libqvr\.a\(/) {
                if (sec ~ /^\.text/) text += n
                else if (sec ~ /^\.(s?rodata)/) ro += n
                else if (sec ~ /^\.(s?data)/) data += n
                else if (sec ~ /^\.(s?bss)/ || sec ~ /^COMMON/) bss += n
            } else if (file ~ /libgcc\.a\(/ && sec ~ /^\.(text|rodata)/) helpers += n
        }
        END { printf "%d %d %d %d %d\n", text, ro, data, bss, helpers }' "$1"
}
# archive_sizes TOOL LIB: "text rodata data bss" summed over the members.
archive_sizes() {
    "$1" -A "$2" | awk '
        $1 ~ /^\.text/ { text += $2 } $1 ~ /^\.s?rodata/ { ro += $2 }
        $1 ~ /^\.s?data/ || $1 ~ /^\.data\.rel/ { data += $2 } $1 ~ /^\.s?bss/ { bss += $2 }
        END { printf "%d %d %d %d\n", text, ro, data, bss }'
}

{
    echo "| target | features (-Os) | core .text | core .rodata | core flash | core .data+.bss | libgcc helpers (flash) | measured in |"
    echo "|---|---|---:|---:|---:|---:|---:|---|"
} >"$md"
printf '%-10s %-46s %8s %8s %8s %8s %8s  %s\n' target features .text .rodata flash RAM libgcc "measured in"
verdict=
for t in $TARGETS; do
    for c in $CONFIGS; do
        map=$TGT/$t/$c/qvr_test_ml41.elf.map
        if [ -f "$map" ] && grep -q 'libqvr\.a(' "$map"; then
            set -- $(map_sizes "$map")
            where="linked image (gc-sections)"
            helpers=$5
        else
            set -- $(archive_sizes "$(sizetool "$t")" "$TGT/$t/$c/libqvr.a")
            where="libqvr.a members"
            helpers=-
        fi
        text=$1 ro=$2 ram=$(($3 + $4))
        flash=$((text + ro))
        printf '%-10s %-46s %8d %8d %8d %8d %8s  %s\n' "$t" "$(feature_name "$c")" "$text" "$ro" "$flash" "$ram" "$helpers" "$where"
        echo "| $t | $(feature_name "$c") | $text | $ro | $flash | $ram | $helpers | $where |" >>"$md"
        if [ "$t" = cortex-m4f ] && [ "$c" = os-raycast ]; then
            verdict="$flash $ram"
        fi
        # Flash per configuration on the boards, for the splatting lines below.
        case $t in cortex-m4f | cortex-m0) eval "flash_$(echo "$t-$c" | tr -- '-' '_')=$flash ram_$(echo "$t-$c" | tr -- '-' '_')=$ram" ;; esac
    done
done

# qvr_mem_required per scene configuration, from the default images on a 32- and a 64-bit target.
for t in cortex-m4f x86-64; do
    for v in $VOLSETS; do
        mkdir -p "$tmp/$t/$v"
        var=TRUN_$(echo "$t" | tr - _)
        eval "cmd=\${$var}"
        (cd "$tmp/$t/$v" && timeout "$PORT_TIMEOUT" $cmd "$TGT/$t/default/qvr_test_$v.elf" >console.log 2>&1)
    done
done
ctx32=$(awk '$1 == "image" { for (i = 2; i <= NF; i++) if ($i ~ /^ctx=/) { sub(/ctx=/, "", $i); print $i; exit } }' "$tmp"/cortex-m4f/*/console.log)
ctx64=$(awk '$1 == "image" { for (i = 2; i <= NF; i++) if ($i ~ /^ctx=/) { sub(/ctx=/, "", $i); print $i; exit } }' "$tmp"/x86-64/*/console.log)
{
    echo
    echo "qvr_mem_required() per golden scene (bytes; the strip buffer is width x bytes per pixel x strip rows of it; a splatting scene's band is width x QVR_SPLAT_PIXEL_BYTES (32) x band rows, a V-buffer scene's width x QVR_VBUFFER_PIXEL_BYTES (112) x band rows, inside qvr_mem_required), and qvr_context_size(): ${ctx32:-?} bytes on 32-bit targets, ${ctx64:-?} on 64-bit."
    echo
    echo "| scene | image | strip buffer | splat band | V-buffer band | qvr_mem_required, 32-bit | qvr_mem_required, 64-bit |"
    echo "|---|---|---:|---:|---:|---:|---:|"
} >>"$md"
echo
echo "qvr_context_size(): ${ctx32:-?} bytes (32-bit), ${ctx64:-?} bytes (64-bit)"
printf '%-30s %-12s %8s %8s %8s %10s %10s\n' scene image strip band vband "mem 32-bit" "mem 64-bit"
field() { # LINE KEY: the value of KEY=... in a console line
    echo "$1" | tr ' ' '\n' | sed -n "s/^$2=//p" | head -n 1
}
cat "$tmp"/cortex-m4f/*/console.log | awk '$1 == "scene" && $6 == "ok" { print $2 }' | while read -r s; do
    l32=$(cat "$tmp"/cortex-m4f/*/console.log | awk -v s="$s" '$1 == "scene" && $2 == s')
    l64=$(cat "$tmp"/x86-64/*/console.log | awk -v s="$s" '$1 == "scene" && $2 == s')
    m32=$(field "$l32" mem)
    m64=$(field "$l64" mem)
    rows=$(field "$l32" strip) # the strip height the image used (target_test.c)
    band=$(field "$l32" band)
    vband=$(field "$l32" vbuffer_band)
    set -- $l32
    [ -z "$rows" ] || [ "$rows" = 0 ] && rows=8
    [ "$rows" -gt "$4" ] && rows=$4
    strip=$(($3 * $5 * rows))
    bandb=-
    [ -n "$band" ] && bandb=$(($3 * 32 * band))
    vbandb=-
    [ -n "$vband" ] && vbandb=$(($3 * 112 * vband))
    printf '%-30s %-12s %8d %8s %8s %10s %10s\n' "$s" "${3}x${4}x$5" "$strip" "$bandb" "$vbandb" "${m32:-?}" "${m64:-?}"
    echo "| $s | ${3}x${4}, $5 B/px | $strip | $bandb | $vbandb | ${m32:-?} | ${m64:-?} |" >>"$md"
done

# Splatting's RAM for typical displays (the "mem" lines: qvr_mem_required() for RGB565 160x120 and
# 320x240, the whole frame in one band, bands of 8 rows and of one row, flat and hierarchical,
# next to the ray caster with one strip of 8 rows), per volume, on the 32-bit Cortex-M4F.
{
    echo
    echo "Splatting's working memory for typical displays (qvr_mem_required() on 32-bit targets, bytes, RGB565; band = rows per object-order pass, a full frame is one band; the ray caster renders strips of 8 rows; hsplat adds the pyramid):"
    echo
    echo "| volume | image | ray caster (strip 8) | splat, full frame | splat, band 8 | splat, band 1 | hsplat, full frame | hsplat, band 8 | hsplat, band 1 |"
    echo "|---|---|---:|---:|---:|---:|---:|---:|---:|"
} >>"$md"
echo
echo "splatting's working memory (qvr_mem_required, 32-bit, RGB565; full frame / band of 8 rows / band of 1 row):"
for v in $VOLSETS; do
    log=$tmp/cortex-m4f/$v/console.log
    [ -f "$log" ] || continue
    for z in $(awk '$1 == "mem" { print $3 }' "$log" | sort -u -t x -k1,1n); do
        h=${z#*x}
        get() { awk -v m="$1" -v z="$z" -v b="band=$2" '$1 == "mem" && $2 == m && $3 == z && $5 == b { sub(/bytes=/, "", $7); print $7; exit }' "$log"; }
        rc=$(get raycast 0)
        sf=$(get splat "$h") s8=$(get splat 8) s1=$(get splat 1)
        hf=$(get hsplat "$h") h8=$(get hsplat 8) h1=$(get hsplat 1)
        printf '  %-8s %-8s raycast %8s  splat %8s %8s %8s  hsplat %8s %8s %8s\n' "$v" "$z" "${rc:-?}" "${sf:-?}" "${s8:-?}" "${s1:-?}" "${hf:-?}" "${h8:-?}" "${h1:-?}"
        echo "| $v | $z | ${rc:-?} | ${sf:-?} | ${s8:-?} | ${s1:-?} | ${hf:-?} | ${h8:-?} | ${h1:-?} |" >>"$md"
    done
done
# Splatting's flash on the boards: the differences between the size configurations.
splat_line() { # TARGET
    tv=$(echo "$1" | tr -- '-' '_')
    eval "r=\${flash_${tv}_os_raycast:-} sp=\${flash_${tv}_os_splat:-} hs=\${flash_${tv}_os_hsplat:-} full=\${flash_${tv}_os_full:-} ns=\${flash_${tv}_os_no_splat:-}"
    [ -n "$r" ] && [ -n "$sp" ] && [ -n "$hs" ] && [ -n "$full" ] && [ -n "$ns" ] || return 0
    echo "$1 splatting at -Os: flat splatter $((sp - r)) bytes flash over the ray caster alone ($r -> $sp), the hierarchy $((hs - sp)) more ($hs); in the full build splatting is $((full - ns)) bytes ($ns -> $full)"
}
for t in cortex-m4f cortex-m0; do
    l=$(splat_line "$t")
    [ -n "$l" ] || continue
    echo
    echo "$l"
    printf '\n%s\n' "$l" >>"$md"
done

# Shading's RAM for the same displays (the "mem shade-*" lines): the ray caster with one strip of 8
# rows, shading with normals on the fly, precomputed normals (QVR_NORMAL_BYTES = 4 per voxel), the
# 2D TF's tables, single scattering's light grid (one light and two, every 2 voxels; one light
# every 4), on the 32-bit Cortex-M4F.
{
    echo
    echo "Shading's working memory for the same displays (qvr_mem_required() on 32-bit targets, bytes, RGB565, strips of 8 rows; pre = normals precomputed by qvr_init, 4 bytes per voxel; tf2d = the core's tables of a 2D TF (the caller's 257x33 RGBA16 table, 67,848 bytes, may be const flash and is not counted); scatter = the light-attenuation grid, 2 bytes per grid point and light, every 2 voxels (light_grid_log2 1, the default) or every 4):"
    echo
    echo "| volume | image | ray caster | shade, on the fly | shade, pre | tf2d | scatter, 1 light | scatter, 2 lights | scatter, grid 4 |"
    echo "|---|---|---:|---:|---:|---:|---:|---:|---:|"
} >>"$md"
echo
echo "shading's working memory (qvr_mem_required, 32-bit, RGB565, strip 8): raycast / shade fly / shade pre / tf2d / scatter 1 light / 2 lights / grid every 4:"
for v in $VOLSETS; do
    log=$tmp/cortex-m4f/$v/console.log
    [ -f "$log" ] || continue
    for z in $(awk '$1 == "mem" { print $3 }' "$log" | sort -u -t x -k1,1n); do
        sget() { awk -v m="$1" -v z="$z" '$1 == "mem" && $2 == m && $3 == z { sub(/bytes=/, "", $7); print $7; exit }' "$log"; }
        rc=$(sget raycast) fly=$(sget shade-fly) pre=$(sget shade-pre) t2=$(sget tf2d)
        sc1=$(sget scatter) sc2=$(sget scatter-2lights) sc4=$(sget scatter-grid4)
        [ -n "$fly" ] || continue # an image without the shading lines
        printf '  %-8s %-8s %8s %8s %8s %8s %8s %8s %8s\n' "$v" "$z" "${rc:-?}" "$fly" "${pre:-?}" "${t2:-?}" "${sc1:-?}" "${sc2:-?}" "${sc4:-?}"
        echo "| $v | $z | ${rc:-?} | $fly | ${pre:-?} | ${t2:-?} | ${sc1:-?} | ${sc2:-?} | ${sc4:-?} |" >>"$md"
    done
done
# Shading's and the 2D TFs' flash on the boards.
shade_line() { # TARGET
    tv=$(echo "$1" | tr -- '-' '_')
    eval "r=\${flash_${tv}_os_raycast:-} sh=\${flash_${tv}_os_shade:-} t2=\${flash_${tv}_os_tf2d:-}"
    [ -n "$r" ] && [ -n "$sh" ] && [ -n "$t2" ] || return 0
    echo "$1 shading at -Os: gradients, Blinn-Phong shading and scattering (SHADE) $((sh - r)) bytes flash over the ray caster alone ($r -> $sh), 2D TFs (TF2D) $((t2 - sh)) more ($t2)"
}
for t in cortex-m4f cortex-m0; do
    l=$(shade_line "$t")
    [ -n "$l" ] || continue
    echo
    echo "$l"
    printf '\n%s\n' "$l" >>"$md"
done

# Sabella's quantities for the same displays (the "mem sabella-*" lines, qvr_mem_required() on the
# 32-bit Cortex-M4F, RGB565, strips of 8 rows): the method's grey image, a mapped render (the core
# maps each strip as it is cast: no buffer of records), a render of the records themselves
# (QVR_PIXEL_SABELLA_Q: a strip of 16 bytes per pixel), and the whole frame of records a re-map
# without re-casting needs on top (width x height x 16 bytes, the caller's memory).
{
    echo
    echo "Sabella's working memory for the same displays (qvr_mem_required() on 32-bit targets, bytes, strips of 8 rows; mdi = a render mapped to RGB565 strip by strip; records = a render into QVR_PIXEL_SABELLA_Q, 16 bytes per pixel in its strip buffer; frame of records = width x height x 16, what qvr_sabella_remap needs to re-colour a frame without casting a ray, held by the caller):"
    echo
    echo "| volume | image | sabella grey (rgb565) | sabella mdi (rgb565) | records (sabella_q strip) | frame of records |"
    echo "|---|---|---:|---:|---:|---:|"
} >>"$md"
echo
echo "Sabella's working memory (qvr_mem_required, 32-bit, strip 8): grey / mdi / records strip / frame of records:"
for v in $VOLSETS; do
    log=$tmp/cortex-m4f/$v/console.log
    [ -f "$log" ] || continue
    for z in $(awk '$1 == "mem" && $2 ~ /^sabella-/ { print $3 }' "$log" | sort -u -t x -k1,1n); do
        qget() { awk -v m="$1" -v z="$z" '$1 == "mem" && $2 == m && $3 == z { sub(/bytes=/, "", $7); print $7; exit }' "$log"; }
        grey=$(qget sabella-grey) mdi=$(qget sabella-mdi) rec=$(qget sabella-q)
        frame=$((${z%x*} * ${z#*x} * 16))
        printf '  %-8s %-8s %8s %8s %8s %8s\n' "$v" "$z" "${grey:-?}" "${mdi:-?}" "${rec:-?}" "$frame"
        echo "| $v | $z | ${grey:-?} | ${mdi:-?} | ${rec:-?} | $frame |" >>"$md"
    done
done
# Sabella's flash on the boards.
sabella_line() { # TARGET
    tv=$(echo "$1" | tr -- '-' '_')
    eval "r=\${flash_${tv}_os_raycast:-} sb=\${flash_${tv}_os_sabella:-} sm=\${flash_${tv}_os_sabella_map:-} smr=\${ram_${tv}_os_sabella_map:-?}"
    [ -n "$r" ] && [ -n "$sb" ] && [ -n "$sm" ] || return 0
    echo "$1 Sabella at -Os: the method's grey image (SABELLA) $((sb - r)) bytes flash over the ray caster alone ($r -> $sb), the per-ray quantities, the SABELLA_Q records, the HSV mapping and qvr_sabella_remap (SABELLA_MAP) $((sm - sb)) more ($sm); static RAM $smr bytes"
}
for t in cortex-m4f cortex-m0; do
    l=$(sabella_line "$t")
    [ -n "$l" ] || continue
    echo
    echo "$l"
    printf '\n%s\n' "$l" >>"$md"
done

# The V-buffer's working memory for the same displays (the "mem cell" and "mem vbuffer" lines,
# qvr_mem_required() on the 32-bit Cortex-M4F, RGB565, strips of 8 rows): the cell-scheme ray
# caster, and the V-buffer with the whole frame in one band, in bands of 8 rows and of one row.
{
    echo
    echo "The V-buffer's working memory for the same displays (qvr_mem_required() on 32-bit targets, bytes, RGB565, strips of 8 rows): the cell-scheme ray caster (its tables and one strip), and the V-buffer, which adds QVR_VBUFFER_PIXEL_BYTES = 112 bytes per pixel of a band (cfg.vbuffer_rows rows of the image width; the whole frame for 0): a pixel ray's DDA start and its accumulator:"
    echo
    echo "| volume | image | cell ray caster | V-buffer, full frame | V-buffer, band 8 | V-buffer, band 1 |"
    echo "|---|---|---:|---:|---:|---:|"
} >>"$md"
echo
echo "the V-buffer's working memory (qvr_mem_required, 32-bit, RGB565, strip 8): cell ray caster / V-buffer full frame / band 8 / band 1:"
for v in $VOLSETS; do
    log=$tmp/cortex-m4f/$v/console.log
    [ -f "$log" ] || continue
    for z in $(awk '$1 == "mem" && $2 == "vbuffer" { print $3 }' "$log" | sort -u -t x -k1,1n); do
        h=${z#*x}
        vget() { awk -v m="$1" -v z="$z" -v b="band=$2" '$1 == "mem" && $2 == m && $3 == z && $5 == b { sub(/bytes=/, "", $7); print $7; exit }' "$log"; }
        ce=$(vget cell 0) vf=$(vget vbuffer "$h") v8=$(vget vbuffer 8) v1=$(vget vbuffer 1)
        printf '  %-8s %-8s %8s %8s %8s %8s\n' "$v" "$z" "${ce:-?}" "${vf:-?}" "${v8:-?}" "${v1:-?}"
        echo "| $v | $z | ${ce:-?} | ${vf:-?} | ${v8:-?} | ${v1:-?} |" >>"$md"
    done
done
# The V-buffer's flash on the boards.
vbuffer_line() { # TARGET
    tv=$(echo "$1" | tr -- '-' '_')
    eval "r=\${flash_${tv}_os_raycast:-} ce=\${flash_${tv}_os_cell:-} vb=\${flash_${tv}_os_vbuffer:-} vbr=\${ram_${tv}_os_vbuffer:-?}"
    [ -n "$r" ] && [ -n "$ce" ] && [ -n "$vb" ] || return 0
    echo "$1 V-buffer at -Os: the cell scheme (CELL) $((ce - r)) bytes flash over the ray caster alone ($r -> $ce), the V-buffer (VBUFFER) $((vb - ce)) more ($vb); static RAM $vbr bytes"
}
for t in cortex-m4f cortex-m0; do
    l=$(vbuffer_line "$t")
    [ -n "$l" ] || continue
    echo
    echo "$l"
    printf '\n%s\n' "$l" >>"$md"
done

if [ -n "$verdict" ]; then
    set -- $verdict
    echo
    msg="Cortex-M4F ray caster alone at -Os: $1 bytes flash (aim: at most 16384), $2 bytes static RAM + ${ctx32:-?} bytes context (aim: at most 4096 beyond the volume, the TF tables and one strip buffer)"
    echo "$msg"
    printf '\n%s\n' "$msg" >>"$md"
    # The figure of the previous make size (port/README.md, rewritten after this script): a new
    # feature behind its switch must not make the ray caster alone grow.
    prev=$(sed -n 's/^Cortex-M4F ray caster alone at -Os: \([0-9]*\) bytes flash.*/\1/p' port/README.md 2>/dev/null | head -n 1)
    [ -n "$prev" ] && echo "  (the previous make size in port/README.md: $prev bytes; change $(($1 - prev)) bytes)"
fi
# Where the Cortex-M4F ray caster's flash goes: the largest input sections of the core.
map=$TGT/cortex-m4f/os-raycast/qvr_test_ml41.elf.map
if [ -f "$map" ]; then
    {
        echo
        echo "Largest parts of the Cortex-M4F ray caster (-Os, linked):"
        echo
        echo "| section | object | bytes |"
        echo "|---|---|---:|"
    } >>"$md"
    echo
    echo "largest parts of the Cortex-M4F ray caster (-Os, linked):"
    awk '
        function hex(h,   i, c, v) {
            v = 0; h = tolower(h); sub(/^0x/, "", h)
            for (i = 1; i <= length(h); i++) { c = index("0123456789abcdef", substr(h, i, 1)) - 1; v = v * 16 + c }
            return v
        }
        /^Linker script and memory map/ { on = 1; next }
        !on { next }
        NF == 1 && $1 ~ /^\./ { pending = $1; next }
        {
            sec = ""
            if (NF >= 4 && $1 ~ /^\./ && $2 ~ /^0x/ && $3 ~ /^0x/) { sec = $1; sz = $3; file = $4 }
            else if (NF >= 3 && pending != "" && $1 ~ /^0x/ && $2 ~ /^0x/) { sec = pending; sz = $2; file = $3 }
            pending = ""
            if (sec ~ /^\.(text|rodata)/ && file ~ /libqvr\.a\(/ && hex(sz) > 0) {
                sub(/.*libqvr\.a\(/, "", file); sub(/\)$/, "", file)
                print hex(sz), sec, file
            }
        }' "$map" | sort -k1,1nr | head -n 12 | while read -r n sec obj; do
        printf '  %-44s %-16s %6d\n' "$sec" "$obj" "$n"
        echo "| $sec | $obj | $n |" >>"$md"
    done
fi
echo "size: table written to $md"
