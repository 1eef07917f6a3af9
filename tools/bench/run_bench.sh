#!/usr/bin/env bash
# run_bench.sh MODE BUILD - the bench (owner: bench). Called by `make bench` (MODE full) and
# `make bench-smoke` (MODE smoke); BUILD is the build directory (build, or build-san).
#
# full:  every scene (ml41 ml128 blobs brainsmall cthead cthead-bone ch2bet) at 64x64, 160x120 and
#        256x256, orthographic orbit camera azimuth 30, elevation 20, default view height (the
#        bounding sphere's diameter); qvr at every setting of qvr-bench's list (one thread, and the
#        default setting on two), VTK's fixed-point ray caster at sample distances 0.5, 1, 2 voxels
#        on one thread and at 1 voxel on two, VolPack at four settings; MIP for qvr and VTK
#        (against the MIP reference); the scaling runs;
#        then build/bench/results.csv, scaling.csv, stats.csv, prep.csv, skipped.csv, the plots,
#        the bar (qvr against VTK and VolPack at equal error) and the README table
#        (tools/bench/report.py).
# smoke: ml41 and blobs at 64x64, one timed frame each, no timing assertions; the peer-alignment
#        test (each peer's blobs image against the qvr reference, with a one-pixel-shift control);
#        the check that qvr on two threads gives the one-thread image; one flat splatting row and
#        the check that the hierarchy at lod_error 0 gives the flat splatter's image; the report
#        without the README; writes into BUILD/bench-smoke/ so it never overwrites a full run.
#        Both modes add the shaded rows (issue 12): qvr shaded (uniform steps, normals on the fly
#        and precomputed, central and Sobel gradients), VTK ShadeOn and VolPack's lookup-table
#        shading, each against the shaded reference (qvr-bench ref --shade) of its gradient
#        operator (the peers: central, which is theirs); full: at 64x64 and 256x256 only; smoke:
#        three qvr settings.
#        Both modes add Sabella's rows (issue 13), from the qvr program (BUILD/qvr): per scene and
#        size, `qvr render --method sabella --map mdi` (one thread, --repeat, the median frame),
#        the records' render of the same frame (--save-quantities Q.qvrq, timed the same way) and
#        `qvr remap Q.qvrq --map mdi --time N` (the mean of N re-maps of that frame, no ray), in
#        BUILD/bench*/sabella.csv with the re-map's time over the mapped render's, measured seconds
#        apart; the re-mapped PNG must equal the mapped render's byte for byte (else the run fails).
# BENCH_README (full only; default README.md) is the file whose bench table the report rewrites;
# BENCH_README=- leaves every README alone (the tables are still in BUILD/bench/summary.md).
# For development: BENCH_PARTS (default "base shade sabella scaling"; smoke has no scaling) picks
# the parts: base = the unshaded rows, shade = the shaded ones, sabella = Sabella's render and
# re-map rows, scaling = the scaling runs; and
# BENCH_SCENES="ml41 blobs" restricts the scenes. A run with either set writes the same files
# with fewer rows (and BENCH_README=- keeps the README's table).
# A qvr setting the core refuses (a scheme or option not landed yet) is reported, listed in
# skipped.csv and skipped; the run goes on.
# A missing peer (no VTK, no Xvfb, no VolPack) is reported and skipped, not an error.
set -euo pipefail
MODE=${1:?usage: run_bench.sh full|smoke BUILD}
BUILD=${2:-build}
HERE=$(cd "$(dirname "$0")" && pwd)
TOOLS=$BUILD/bench
QB=$TOOLS/qvr-bench
VP=$TOOLS/volpack-bench
VC=$TOOLS/volconv
if [ "$MODE" = smoke ]; then OUT=$BUILD/bench-smoke; else OUT=$BUILD/bench; fi
VOL=$OUT/vol REF=$OUT/ref IMG=$OUT/img
mkdir -p "$VOL" "$REF" "$IMG"
AZ=30 EL=20
log() { printf 'bench: %s\n' "$*" >&2; }
PARTS=" ${BENCH_PARTS:-base shade sabella scaling} "
has_part() { [[ $PARTS == *" $1 "* ]]; }

# ---- peers available? -------------------------------------------------------------------------
HAVE_VTK=0 HAVE_VOLPACK=0
if [ -x /usr/bin/python3 ] && /usr/bin/python3 -c 'import vtkmodules.vtkRenderingVolume' 2>/dev/null &&
   command -v xvfb-run >/dev/null; then HAVE_VTK=1; else log "VTK peer missing (python3-vtk9 or xvfb): skipped"; fi
if [ -x "$VP" ]; then HAVE_VOLPACK=1; else log "VolPack peer missing (libvolpack1-dev): skipped"; fi

# ---- volumes ------------------------------------------------------------------------------------
"$QB" prep "$VOL"
scene_file() { # name raw dims spacing tf
    printf 'raw %s\ndims %s\nspacing %s\ntf tf/%s.tf\n' "$2" "$3" "$4" "$5" > "$VOL/$1.scene.tmp"
    mv "$VOL/$1.scene.tmp" "$VOL/$1.scene"
}
find_data() { # package path-inside-package: prints the file, from the installed package or build/
    local f
    for f in "/$2" "$BUILD/deb/$1/$2" "build/deb/$1/$2"; do
        [ -f "$f" ] && { echo "$f"; return 0; }
    done
    # Not installed: fetch the package without installing it (never committed).
    if command -v apt-get >/dev/null && mkdir -p "$BUILD/deb/$1" &&
       (cd "$BUILD/deb" && apt-get download "$1" >/dev/null 2>&1) &&
       dpkg-deb -x "$BUILD"/deb/"$1"_*.deb "$BUILD/deb/$1"; then
        f="$BUILD/deb/$1/$2"; [ -f "$f" ] && { echo "$f"; return 0; }
    fi
    return 1
}
SCENES="ml41 blobs"
if [ "$MODE" = full ]; then
    SCENES="ml41 ml128 blobs"
    if den=$(find_data libvolpack1-dev usr/share/doc/libvolpack1-dev/examples/brainsmall.den); then
        [ -f "$VOL/brainsmall.raw" ] || "$VC" den "$den" "$VOL/brainsmall.raw"
        scene_file brainsmall brainsmall.raw "128 128 84" "1 1 1" mri
        SCENES="$SCENES brainsmall"
    else log "brainsmall.den not found (libvolpack1-dev): scene skipped"; fi
    if inv=$(find_data invesalius-examples usr/share/doc/invesalius-examples/examples/Cranium.inv3); then
        if [ ! -f "$VOL/cthead.raw" ]; then
            tmp=$(mktemp -d)
            # A gzipped tar: main.plist (shape 108,256,256 int16, spacing 0.957,0.957,1.5) and
            # the headerless matrix.dat, x fastest; window -1000..2000 HU onto u8.
            tar -xzf "$inv" -C "$tmp" --wildcards '*/matrix.dat'
            "$VC" i16 "$tmp"/*/matrix.dat 256 256 108 -1000 2000 "$VOL/cthead.raw"
            rm -rf "$tmp"
        fi
        scene_file cthead cthead.raw "256 256 108" "0.9570312 0.9570312 1.5" ct-skin
        # The sparse scene: the same CT with ct-bone (opacity 0 below u8 110 = 290 HU), so air and
        # soft tissue are transparent and only the skull, a thin shell, and the spine remain.
        scene_file cthead-bone cthead.raw "256 256 108" "0.9570312 0.9570312 1.5" ct-bone
        SCENES="$SCENES cthead cthead-bone"
    else log "Cranium.inv3 not found (invesalius-examples): scene skipped"; fi
    if nii=$(find_data mricron-data usr/share/mricron/templates/ch2bet.nii.gz); then
        [ -f "$VOL/ch2bet.raw" ] && [ -f "$VOL/ch2bet.hdr" ] || "$VC" nifti "$nii" "$VOL/ch2bet.raw" > "$VOL/ch2bet.hdr"
        scene_file ch2bet ch2bet.raw "$(awk '/^dims/{print $2, $3, $4}' "$VOL/ch2bet.hdr")" \
            "$(awk '/^spacing/{print $2, $3, $4}' "$VOL/ch2bet.hdr")" mri
        SCENES="$SCENES ch2bet"
    else log "ch2bet.nii.gz not found (mricron-data): scene skipped"; fi
fi
if [ -n "${BENCH_SCENES:-}" ]; then # development: only these (of the ones found)
    only=""
    for s in $SCENES; do [[ " $BENCH_SCENES " == *" $s "* ]] && only="$only $s"; done
    SCENES=${only# }
    log "BENCH_SCENES: $SCENES"
fi

if [ "$MODE" = smoke ]; then SIZES="64x64"; REPS=1; else SIZES="64x64 160x120 256x256"; REPS=5; fi
# The shaded rows at the bar's sizes only (their table's): the shaded references and qvr's shaded
# frames are the costly part of the run.
if [ "$MODE" = smoke ]; then SHADE_SIZES=$SIZES; else SHADE_SIZES="64x64 256x256"; fi
in_shade_sizes() { [[ " $SHADE_SIZES " == *" $1 "* ]]; }
CSV=$OUT/results.csv.part STATS=$OUT/stats.csv.part PREP=$OUT/prep.csv.part SKIP=$OUT/skipped.csv.part
SABCSV=$OUT/sabella.csv.part
QVR=$BUILD/qvr
if has_part sabella && [ ! -x "$QVR" ]; then log "$QVR missing (make $QVR): Sabella rows skipped"; fi
echo "scene,width,height,map,render_ms_median,records_ms_median,remap_ms_mean,remaps,remap_over_render,identical" > "$SABCSV"
# Sabella's timings (full): like qvr-bench's, at least REPS frames and at least 0.2 s of them
# (the median is reported), and re-maps for at least 0.2 s (the mean is reported); the counts
# come from one calibration call each. Smoke: one frame, five re-maps.
if [ "$MODE" = smoke ]; then SAB_MIN_MS=0; else SAB_MIN_MS=200; fi
sab_count() { # ms-of-one minimum cap: how many for SAB_MIN_MS in all
    awk -v t="$1" -v lo="$2" -v hi="$3" -v ms=$SAB_MIN_MS 'BEGIN { n = (t > 0) ? int(ms / t) + 1 : lo
        if (n < lo) n = lo; if (n > hi) n = hi; print n }'
}
echo "scene,width,height,renderer,setting,time_ms_median,max_lsb,rmse,psnr_db" > "$CSV"
echo "scene,width,height,renderer,setting,prep_ms,rays_cast,pixels_skipped,samples,cells_visited,blocks_leapt,rays_terminated_early,pixels_interpolated,splats,splat_pixels,nodes_visited,voxels_skipped,sheets,bands,mem_bytes,gradients,pixel_tests,fallback_rays" > "$STATS"
echo "scene,renderer,setting,what,ms" > "$PREP"
echo "scene,width,height,renderer,setting,status" > "$SKIP"

# ---- references (cached: they only depend on the scene, the view and qvr-bench) ----------------
ref_of() { echo "$REF/$1-$2-${3:-raycast}.f32"; } # scene size [method | shade-central | shade-sobel]
REF_KINDS=""
has_part base && REF_KINDS="raycast mip"
has_part shade && REF_KINDS="$REF_KINDS shade-central shade-sobel"
for s in $SCENES; do
    for z in $SIZES; do
        for m in $REF_KINDS; do
            case $m in shade-*) in_shade_sizes "$z" || continue ;; esac
            r=$(ref_of "$s" "$z" $m)
            if [ ! -f "$r" ] || [ "$r" -ot "$QB" ] || [ "$r" -ot "$VOL/$s.raw" ]; then
                case $m in
                shade-*) opt="--method raycast --shade ${m#shade-}" ;;
                *) opt="--method $m" ;;
                esac
                # shellcheck disable=SC2086 # opt is two options
                "$QB" ref "$VOL/$s.scene" --size "$z" --azimuth $AZ --elevation $EL $opt -o "$r"
            fi
        done
    done
done

# ---- the renderers, interleaved per scene and size ------------------------------------------------
# The machine is shared and its load drifts: every renderer measures a (scene, size) right after
# the others, so the ratios compare frames taken seconds apart, not minutes.
SETTINGS="" MIP_SETTINGS="mip/uniform/0.5/1/1,mip/uniform/1/1/1,mip/uniform/2/1/1"
# VolPack: exact (max ray opacity 1, every voxel kept), its suggested early termination (0.95),
# that plus its suggested minimum voxel opacity (0.05), and the unclassified volume with a min-max
# octree (classification per frame). ert = VP_MAX_RAY_OPACITY, minop = VP_MIN_VOXEL_OPACITY.
VP_SETTINGS="classified:1:0 classified:0.95:0 classified:0.95:0.05 octree:1:0"
# VTK jobs STEP:THREADS (one thread is the comparison; step 1 on two threads matches qvr's
# threads=2 row).
VTK_STEPS="0.5:1 1:1 2:1 1:2" VTK_MIP_STEPS="0.5 1 2"
# Shaded (issue 12; qvr_config_default's lighting: ka 0.1, kd 0.9, ks 0.2, shininess 10, the
# headlight, in qvr, in the reference and in both peers): qvr with normals on the fly at steps
# 0.5, 1, 2 and precomputed (quantised per voxel in qvr_init, prep_ms) at steps 1, 2, against the
# central-difference reference; both sources at step 1 with the Sobel gradient against the Sobel
# reference. VTK at sample distance 1 voxel and VolPack classified and exact (ert 1, minop 0),
# both central differences, against the central reference.
SHADE_CENTRAL="raycast/uniform/0.5/0.998/1/shade=central,raycast/uniform/1/0.998/1/shade=central"
SHADE_CENTRAL="$SHADE_CENTRAL,raycast/uniform/2/0.998/1/shade=central,raycast/uniform/1/0.998/1/shade=central/normals=pre"
SHADE_CENTRAL="$SHADE_CENTRAL,raycast/uniform/2/0.998/1/shade=central/normals=pre"
SHADE_SOBEL="raycast/uniform/1/0.998/1/shade=sobel,raycast/uniform/1/0.998/1/shade=sobel/normals=pre"
VTK_SHADE_STEPS="1"
if [ "$MODE" = smoke ]; then
    # Every kind of setting once (the new ones may be refused by the core: then reported, skipped).
    SETTINGS="--settings raycast/uniform/1/0.998/1,raycast/cell/1/0.998/1,raycast/preint/1/0.998/1"
    SETTINGS="$SETTINGS,raycast/uniform/2/0.998/1/refine=4/levels=3,raycast/uniform/1/0.998/1/threads=2"
    # Splatting: the flat splatter (one row) and the hierarchy at lod_error 0 (must be its image).
    SETTINGS="$SETTINGS,splat/gauss/1/0.998/1,hsplat/gauss/1/0.998/1/lod=0"
    # The V-buffer (its frame checked equal to the cell ray caster's), whole and in bands of one row.
    SETTINGS="$SETTINGS,vbuffer/cell/1/0.998/1,vbuffer/cell/1/0.998/1/rows=1"
    MIP_SETTINGS="mip/uniform/1/1/1"
    VP_SETTINGS="classified:1:0" VTK_STEPS="1:1 1:2" VTK_MIP_STEPS="1"
    SHADE_CENTRAL="raycast/uniform/1/0.998/1/shade=central,raycast/uniform/1/0.998/1/shade=central/normals=pre"
    SHADE_SOBEL="raycast/uniform/1/0.998/1/shade=sobel"
fi

# One VTK process for the whole run (its start and each scene's first render are paid once), fed
# one job at a time.
if [ $HAVE_VTK = 1 ]; then
    coproc VTKP { exec xvfb-run -a -s "-screen 0 1024x768x24" /usr/bin/python3 "$HERE/vtk_bench.py" - \
        2> "$OUT/vtk-err.txt"; }
    VTK_PID=$VTKP_PID
    # Own copies of its pipes: bash unsets VTKP when the process ends, and a message naming the
    # failure beats an "ambiguous redirect".
    exec {VTK_IN}>&"${VTKP[1]}" {VTK_OUT}<&"${VTKP[0]}"
fi
vtk_job() { # job line (see vtk_bench.py); prints the reply line
    local reply
    if ! echo "$1" >&"$VTK_IN" 2>/dev/null || ! read -r -t 900 reply <&"$VTK_OUT"; then
        log "FAIL: the VTK harness stopped: $(tail -1 "$OUT/vtk-err.txt" 2>/dev/null)"
        exit 1
    fi
    echo "$reply"
}
score() { # ref image size -> "max_lsb rmse psnr"
    "$QB" score --ref "$1" --img "$2" --size "$3" | sed 's/[a-z_]*=//g'
}

sabella_row() { # scene size: qvr's mapped render, its records' render and a re-map of them
    local scene=$1 size=$2 raw dims sp a q b line rms qms mms reps remaps
    raw=$VOL/$(awk '$1 == "raw" { print $2 }' "$VOL/$scene.scene")
    dims=$(awk '$1 == "dims" { print $2 "," $3 "," $4 }' "$VOL/$scene.scene")
    sp=$(awk '$1 == "spacing" { print $2 "," $3 "," $4 }' "$VOL/$scene.scene")
    a=$IMG/$scene-$size-sabella-mdi.png q=$IMG/$scene-$size-sabella.qvrq b=$IMG/$scene-$size-sabella-remap.png
    local view=(--dims "$dims" --spacing "$sp" --method sabella --map mdi --size "$size"
                --azimuth $AZ --elevation $EL --threads 1 --stats)
    reps=1
    if [ "$MODE" = full ]; then
        line=$("$QVR" render --volume "$raw" "${view[@]}" -o "$a") || { log "FAIL: qvr render --map mdi ($scene $size)"; exit 1; }
        reps=$(sab_count "$(sed -n 's/^render ms median \([0-9.]*\).*/\1/p' <<< "$line")" "$REPS" 1000)
    fi
    line=$("$QVR" render --volume "$raw" "${view[@]}" --repeat "$reps" -o "$a") ||
        { log "FAIL: qvr render --map mdi ($scene $size)"; exit 1; }
    rms=$(sed -n 's/^render ms median \([0-9.]*\).*/\1/p' <<< "$line")
    # The records of the same frame (timed: the cast alone, no mapping), then the re-map of them.
    line=$("$QVR" render --volume "$raw" "${view[@]}" --repeat "$reps" --save-quantities "$q") ||
        { log "FAIL: qvr render --save-quantities ($scene $size)"; exit 1; }
    qms=$(sed -n 's/^render ms median \([0-9.]*\).*/\1/p' <<< "$line")
    remaps=5
    if [ "$MODE" = full ]; then
        line=$("$QVR" remap "$q" --map mdi --time 20) || { log "FAIL: qvr remap ($scene $size)"; exit 1; }
        remaps=$(sab_count "$(sed -n 's/^remap ms mean \([0-9.]*\).*/\1/p' <<< "$line")" 20 100000)
    fi
    line=$("$QVR" remap "$q" --map mdi --time "$remaps" -o "$b") || { log "FAIL: qvr remap ($scene $size)"; exit 1; }
    mms=$(sed -n 's/^remap ms mean \([0-9.]*\).*/\1/p' <<< "$line")
    cmp -s "$a" "$b" || { log "FAIL: $scene $size: the re-mapped image $b differs from the mapped render $a"; exit 1; }
    echo "$scene,${size%x*},${size#*x},mdi,$rms,$qms,$mms,$remaps,$(awk -v m="$mms" -v r="$rms" \
        'BEGIN { if (r > 0) printf "%.4f", m / r; else print "-" }'),yes" >> "$SABCSV"
    log "sabella $scene $size: mapped render $rms ms ($reps frames), records $qms ms, re-map $mms ms ($remaps)"
}

vp_row() { # scene size renderer setting-tag mode ert minop image [--shade]: one VolPack row
    local line t p
    line=$("$VP" "$VOL/$1.scene" --size "$2" --azimuth $AZ --elevation $EL --reps $REPS \
        --mode "$5" --max-ray-opacity "$6" --min-voxel-opacity "$7" -o "$8" ${9:-})
    t=$(sed -n 's/.*time_ms_median=\([0-9.]*\).*/\1/p' <<< "$line")
    p=$(sed -n 's/.*prep_ms=\([0-9.]*\).*/\1/p' <<< "$line")
    read -r ml rm ps <<< "$(score "$REF_NOW" "$8" "$2")"
    echo "$1,${2%x*},${2#*x},$3,$4,$t,$ml,$rm,$ps" >> "$CSV"
    if [ "$5" = classified ]; then what=classify; else what=octree; fi
    echo "$1,$3,$4,$what,$p" >> "$PREP"
    if [ -n "${9:-}" ]; then # shading's own set-up: the normals and the (per-view) shade table
        echo "$1,$3,$4,normals,$(sed -n 's/.*normals_ms=\([0-9.]*\).*/\1/p' <<< "$line")" >> "$PREP"
        echo "$1,$3,$4,shade-table-$2,$(sed -n 's/.*shade_table_ms=\([0-9.]*\).*/\1/p' <<< "$line")" >> "$PREP"
    fi
}
vtk_row() { # scene size renderer setting-tag blend step threads image: one VTK row against $REF_NOW
    local reply t f cpw
    reply=$(vtk_job "$VOL/$1.scene ${2%x*} ${2#*x} $AZ $EL 0 $6 $REPS $8 $1:$2:$6:$5:$7 $5 $7")
    t=$(sed -n 's/.*time_ms_median=\([0-9.]*\).*/\1/p' <<< "$reply")
    f=$(sed -n 's/.*first_ms=\([-0-9.]*\).*/\1/p' <<< "$reply")
    cpw=$(sed -n 's/.*cpu_per_wall=\([0-9.]*\).*/\1/p' <<< "$reply")
    # A one-thread job must have used one core (the VTK rows are the one-thread claim).
    if [ "$7" = 1 ] && awk -v c="$cpw" 'BEGIN { exit !(c > 1.3) }'; then
        log "WARNING: VTK $1 $2 $3 $4 used $cpw cores' worth of CPU time on one thread"
    fi
    read -r ml rm ps <<< "$(score "$REF_NOW" "$8" "$2")"
    echo "$1,${2%x*},${2#*x},$3,$4,$t,$ml,$rm,$ps" >> "$CSV"
    if [ "$f" != "-1.000" ]; then echo "$1,$3,$4,first-render,$f" >> "$PREP"; fi
    echo "$1,$3,$4,cpu-per-wall-$2,$cpw" >> "$PREP"
}

for s in $SCENES; do
    for z in $SIZES; do
        log "$s $z"
        if has_part base; then
        # qvr: emission-absorption against the reference, MIP against the MIP reference.
        "$QB" run "$VOL/$s.scene" --size "$z" --azimuth $AZ --elevation $EL --name "$s" \
            --ref "$(ref_of "$s" "$z")" --reps $REPS --csv "$CSV" --stats "$STATS" --skipped "$SKIP" $SETTINGS
        "$QB" run "$VOL/$s.scene" --size "$z" --azimuth $AZ --elevation $EL --name "$s" \
            --ref "$(ref_of "$s" "$z" mip)" --reps $REPS --csv "$CSV" --stats "$STATS" --skipped "$SKIP" \
            --settings "$MIP_SETTINGS"
        if [ $HAVE_VOLPACK = 1 ]; then # no MIP in VolPack
            for st in $VP_SETTINGS; do
                IFS=: read -r mode ert minop <<< "$st"
                tag="mode=$mode;ert=$ert;minop=$minop"
                img="$IMG/$s-$z-volpack-$mode-$ert-$minop.f32"
                line=$("$VP" "$VOL/$s.scene" --size "$z" --azimuth $AZ --elevation $EL --reps $REPS \
                    --mode "$mode" --max-ray-opacity "$ert" --min-voxel-opacity "$minop" -o "$img")
                t=$(sed -n 's/.*time_ms_median=\([0-9.]*\).*/\1/p' <<< "$line")
                p=$(sed -n 's/.*prep_ms=\([0-9.]*\).*/\1/p' <<< "$line")
                read -r ml rm ps <<< "$(score "$(ref_of "$s" "$z")" "$img" "$z")"
                echo "$s,${z%x*},${z#*x},volpack,$tag,$t,$ml,$rm,$ps" >> "$CSV"
                if [ "$mode" = classified ]; then what=classify; else what=octree; fi
                echo "$s,volpack,$tag,$what,$p" >> "$PREP"
            done
        fi
        if [ $HAVE_VTK = 1 ]; then
            for job in $(for st in $VTK_STEPS; do echo "ea:$st"; done; for st in $VTK_MIP_STEPS; do echo "mip:$st:1"; done); do
                IFS=: read -r blend step th <<< "$job"
                if [ "$blend" = mip ]; then
                    img=$IMG/$s-$z-vtk-mip-$step.f32 ref=$(ref_of "$s" "$z" mip) tag="mip;step=$step"
                elif [ "$th" = 1 ]; then
                    img=$IMG/$s-$z-vtk-$step.f32 ref=$(ref_of "$s" "$z") tag="step=$step"
                else
                    img=$IMG/$s-$z-vtk-$step-t$th.f32 ref=$(ref_of "$s" "$z") tag="step=$step;threads=$th"
                fi
                reply=$(vtk_job "$VOL/$s.scene ${z%x*} ${z#*x} $AZ $EL 0 $step $REPS $img $s:$z:$step:$blend $blend $th")
                t=$(sed -n 's/.*time_ms_median=\([0-9.]*\).*/\1/p' <<< "$reply")
                f=$(sed -n 's/.*first_ms=\([-0-9.]*\).*/\1/p' <<< "$reply")
                cpw=$(sed -n 's/.*cpu_per_wall=\([0-9.]*\).*/\1/p' <<< "$reply")
                # A one-thread job must have used one core (the VTK rows are the one-thread claim).
                if [ "$th" = 1 ] && awk -v c="$cpw" 'BEGIN { exit !(c > 1.3) }'; then
                    log "WARNING: VTK $s $z $tag used $cpw cores' worth of CPU time on one thread"
                fi
                read -r ml rm ps <<< "$(score "$ref" "$img" "$z")"
                echo "$s,${z%x*},${z#*x},vtk-fp,$tag,$t,$ml,$rm,$ps" >> "$CSV"
                if [ "$f" != "-1.000" ]; then echo "$s,vtk-fp,$tag,first-render,$f" >> "$PREP"; fi
                echo "$s,vtk-fp,$tag,cpu-per-wall-$z,$cpw" >> "$PREP"
            done
        fi
        fi # base
        if has_part shade && in_shade_sizes "$z"; then
            # Shaded: qvr against the shaded reference of each gradient operator; the peers (central
            # differences, like theirs) against the central one.
            REF_NOW=$(ref_of "$s" "$z" shade-central)
            "$QB" run "$VOL/$s.scene" --size "$z" --azimuth $AZ --elevation $EL --name "$s" \
                --ref "$REF_NOW" --reps $REPS --csv "$CSV" --stats "$STATS" --skipped "$SKIP" --settings "$SHADE_CENTRAL"
            "$QB" run "$VOL/$s.scene" --size "$z" --azimuth $AZ --elevation $EL --name "$s" \
                --ref "$(ref_of "$s" "$z" shade-sobel)" --reps $REPS --csv "$CSV" --stats "$STATS" --skipped "$SKIP" \
                --settings "$SHADE_SOBEL"
            if [ $HAVE_VOLPACK = 1 ]; then
                vp_row "$s" "$z" volpack-shade "mode=classified;ert=1;minop=0" classified 1 0 \
                    "$IMG/$s-$z-volpack-shade.f32" --shade
            fi
            if [ $HAVE_VTK = 1 ]; then
                for step in $VTK_SHADE_STEPS; do
                    vtk_row "$s" "$z" vtk-fp-shade "step=$step" shade "$step" 1 "$IMG/$s-$z-vtk-shade-$step.f32"
                done
            fi
        fi
        if has_part sabella && [ -x "$QVR" ]; then
            sabella_row "$s" "$z"
        fi
    done
done

# ---- peer alignment (smoke): a camera or TF mismatch must not pass unnoticed ----------------------
if [ "$MODE" = smoke ] && has_part base; then
    # blobs is smooth and its content stays off the volume's boundary, so a peer that renders the
    # same scene is close to the reference: measured RMSE 0.18 LSB (VTK) and 0.96 LSB (VolPack,
    # pre-classified shear-warp with an 8-bit image); a one-pixel camera offset raises it to
    # >= 5.9 LSB for both. The bound, 2.5 LSB, sits between the two, and the control (the peer's
    # own image moved by one pixel) must fail it, or the test would not be able to see a mismatch.
    BOUND=2.5
    r=$(ref_of blobs 64x64)
    check() { # peer image
        local rm rm_shift
        rm=$("$QB" score --ref "$r" --img "$2" --size 64x64 | sed 's/.*rmse=\([0-9.]*\).*/\1/')
        rm_shift=$("$QB" score --ref "$r" --img "$2" --size 64x64 --shift 1,0 | sed 's/.*rmse=\([0-9.]*\).*/\1/')
        log "alignment $1: rmse $rm LSB (bound $BOUND), shifted by one pixel: $rm_shift LSB"
        awk -v a="$rm" -v b="$rm_shift" -v t=$BOUND 'BEGIN { exit !(a < t && b > t) }' ||
            { log "FAIL: $1's image does not match the qvr reference of the same scene"; exit 1; }
    }
    if [ $HAVE_VOLPACK = 1 ]; then check volpack "$IMG/blobs-64x64-volpack-classified-1-0.f32"; fi
    if [ $HAVE_VTK = 1 ]; then check vtk-fp "$IMG/blobs-64x64-vtk-1.f32"; fi
    # qvr on two threads (row chunks on one context) must give the one-thread image: the same
    # error numbers to the last digit.
    for s in $SCENES; do
        one=$(awk -F, -v s="$s" '$1 == s && $4 == "qvr-raycast-uniform" && $5 == "step=1;ert=0.998;leap=1" { print $7, $8 }' "$CSV")
        two=$(awk -F, -v s="$s" '$1 == s && $4 == "qvr-raycast-uniform" && $5 == "step=1;ert=0.998;leap=1;threads=2" { print $7, $8 }' "$CSV")
        if [ -n "$two" ]; then
            [ "$one" = "$two" ] || { log "FAIL: $s: qvr on two threads: error $two, on one: $one"; exit 1; }
            log "threads: $s two-thread image = one-thread image (max, rmse $one)"
        else
            log "threads: $s: no two-thread row (refused by the core?)"
        fi
    done
    # The hierarchy at lod_error 0 never draws a node whole, so it must draw the flat splatter's
    # image byte for byte (issue 11): the same error numbers to the last digit.
    for s in $SCENES; do
        flat=$(awk -F, -v s="$s" '$1 == s && $4 == "qvr-splat-gauss" && $5 == "kernel=gauss;radius=1.8;ert=0.998;leap=1" { print $7, $8 }' "$CSV")
        h0=$(awk -F, -v s="$s" '$1 == s && $4 == "qvr-hsplat-e0" && $5 == "kernel=gauss;radius=1.8;ert=0.998;leap=1;lod=0" { print $7, $8 }' "$CSV")
        if [ -n "$flat" ] && [ -n "$h0" ]; then
            [ "$flat" = "$h0" ] || { log "FAIL: $s: hsplat at lod_error 0: error $h0, the flat splatter: $flat"; exit 1; }
            log "splat: $s hsplat lod_error 0 = flat splatter (max, rmse $flat)"
        else
            log "splat: $s: no qvr-splat-gauss or qvr-hsplat-e0 row (refused by the core?): not compared"
        fi
    done
fi

# ---- scaling runs (full) ---------------------------------------------------------------------------
if [ "$MODE" = full ] && has_part scaling; then
    SC=$OUT/scaling.csv.part
    echo "kind,volume,width,height,renderer,setting,time_ms_median" > "$SC"
    add_qvr() { # kind volume size scene view-height-r settings
        local tmp=$OUT/scaling-qvr.tmp; : > "$tmp"
        "$QB" run "$4" --size "$3" --azimuth $AZ --elevation $EL --view-height-r "$5" --name "$2" --ref none \
            --reps $REPS --csv "$tmp" --settings "$6"
        awk -F, -v k="$1" '{ print k "," $1 "," $2 "," $3 "," $4 "," $5 "," $6 }' "$tmp" >> "$SC"; rm -f "$tmp"
    }
    add_vp() { # kind volume size scene view-height-r
        [ $HAVE_VOLPACK = 1 ] || return 0
        local line t
        line=$("$VP" "$4" --size "$3" --azimuth $AZ --elevation $EL --view-height-r "$5" --reps $REPS)
        t=$(sed -n 's/.*time_ms_median=\([0-9.]*\).*/\1/p' <<< "$line")
        echo "$1,$2,${3%x*},${3#*x},volpack,mode=classified;ert=1;minop=0,$t" >> "$SC"
    }
    add_vtk() { # kind volume size scene view-height-r
        [ $HAVE_VTK = 1 ] || return 0
        local reply med
        reply=$(vtk_job "$4 ${3%x*} ${3#*x} $AZ $EL $5 1 $REPS $IMG/scale-$1-$2-$3.f32 $1:$2:$3 ea 1")
        med=$(sed -n 's/.*time_ms_median=\([0-9.]*\).*/\1/p' <<< "$reply")
        echo "$1,$2,${3%x*},${3#*x},vtk-fp,step=1,$med" >> "$SC"
    }
    # The flat splatter next to the ray caster: where object order wins or loses with image size and
    # with empty space (its cost follows the visible voxels, the ray caster's the pixels).
    # The V-buffer beside the cell ray caster it equals: cell order against ray order as the image
    # and the empty space grow.
    QS="raycast/uniform/1/0.998/1,raycast/uniform/1/0.998/0,raycast/cell/1/0.998/1,splat/gauss/1/0.998/1"
    QS="$QS,vbuffer/cell/1/0.998/1"
    # Time against image size: ml128, square images 64..512.
    for z in 64x64 128x128 256x256 512x512; do
        log "scaling: image $z"
        add_qvr image ml128 $z "$VOL/ml128.scene" 0 "$QS"
        add_vp image ml128 $z "$VOL/ml128.scene" 0
        add_vtk image ml128 $z "$VOL/ml128.scene" 0
    done
    # Time against volume size at fixed visible content: a 64^3 Marschner-Lobb block in the
    # centre of an empty N^3 volume, the camera framing the block (view height 1.2 x its
    # diagonal), 256x256: what is visible stays the same, only the empty space grows.
    for n in 64 128 256 512; do
        log "scaling: volume $n^3"
        v=$VOL/embed$n.raw
        [ -f "$v" ] || "$VC" embed $n 64 "$v"
        scene_file embed$n embed$n.raw "$n $n $n" "1 1 1" vtk-ramp
        vh=$(awk -v n=$n 'BEGIN { printf "%.6f", 1.2 * 63 * sqrt(3) / (0.5 * sqrt(3) * (n - 1)) }')
        add_qvr volume embed$n 256x256 "$VOL/embed$n.scene" "$vh" "$QS"
        add_vp volume embed$n 256x256 "$VOL/embed$n.scene" "$vh"
        add_vtk volume embed$n 256x256 "$VOL/embed$n.scene" "$vh"
    done
    mv "$SC" "$OUT/scaling.csv"
    rm -f "$VOL"/embed*.raw # up to 128 MB each; regenerated in seconds
fi

if [ $HAVE_VTK = 1 ]; then # end the VTK process: close its input, wait for it
    exec {VTK_IN}>&- {VTKP[1]}>&-
    wait "$VTK_PID" || { log "FAIL: the VTK harness failed: $(tail -1 "$OUT/vtk-err.txt")"; exit 1; }
fi
mv "$CSV" "$OUT/results.csv"
mv "$STATS" "$OUT/stats.csv"
mv "$PREP" "$OUT/prep.csv"
mv "$SKIP" "$OUT/skipped.csv"
mv "$SABCSV" "$OUT/sabella.csv"
log "wrote $OUT/results.csv ($(($(wc -l < "$OUT/results.csv") - 1)) rows)"
nskip=$(($(wc -l < "$OUT/skipped.csv") - 1))
if [ "$nskip" -gt 0 ]; then
    log "$nskip qvr measurements refused by the core and skipped (see $OUT/skipped.csv):"
    tail -n +2 "$OUT/skipped.csv" | awk -F, '{ print $4 " " $5 ": " $6 }' | sort | uniq -c | sed 's/^/bench:   /' >&2
fi
if [ -x /usr/bin/python3 ]; then
    if [ "$MODE" = full ]; then
        /usr/bin/python3 "$HERE/report.py" "$OUT" "${BENCH_README:-README.md}"
    else # the report's code runs too, but the README stays as it is
        /usr/bin/python3 "$HERE/report.py" "$OUT" - > "$OUT/report.txt"
    fi
else
    log "no /usr/bin/python3: plots and README table not made"
fi
