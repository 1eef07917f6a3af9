#!/usr/bin/env bash
# Golden images: a small scene set rendered by the host program, byte-compared with the
# committed files in tests/golden/ (PNG and, for exactness, the --raw16 premultiplied RGBA).
#   tests/golden.sh check  QVR OUTDIR   render into OUTDIR, compare with tests/golden/
#   tests/golden.sh update QVR OUTDIR   render and copy the results into tests/golden/
# A difference means the core's output changed: if that is intended (a better rounding, a new
# table), run `make update-golden`, look at the images, and commit them with the change.
# The scenes use only built-in demo volumes (no downloaded data) and are small (<= 48x48).
# GOLDEN_ONLY="NAME ..." renders (checks, updates) only the named scenes, e.g. to add new goldens
# without rewriting the others: GOLDEN_ONLY=ml41-splat-gauss-ortho tests/golden.sh update ...
set -euo pipefail
mode=${1:?usage: golden.sh check|update QVR OUTDIR}
qvr=${2:?}
out=${3:?}
golden_dir=${GOLDEN_DIR:-tests/golden}
mkdir -p "$out"

# name | options (each scene exercises a different path of the core)
scenes=(
  "ml41-ramp-uniform-f2b|--demo ml41 --tf vtk-ramp --azimuth 30 --elevation 20 --size 48x48 --format rgb888"
  "ml41-ramp-cell-b2f-persp|--demo ml41 --tf vtk-ramp --integrate cell --order b2f --perspective --fov 40 --azimuth -65 --elevation 10 --size 48x40 --format rgb888"
  "blobs-tent-gray8-bg|--demo blobs --tf vtk-tent --azimuth 120 --elevation -25 --view-height 48 --size 40x40 --format gray8 --background 0.2,0.3,0.4"
  "blobs-mip-rgb565|--demo blobs --method mip --tf gray-ramp --azimuth 10 --elevation 80 --view-height 56 --size 40x32 --format rgb565"
  "ml41-sabella-step05|--demo ml41 --method sabella --tau 1 --exposure 1 --step 0.5 --azimuth 200 --elevation 35 --size 32x32 --format rgb888"
  "blobs16-ramp-noleap-ert1|--demo blobs16 --tf vtk-ramp --no-leap --ert 1 --azimuth 45 --elevation 45 --view-height 30 --size 32x32 --format rgb888"
  # splatting (issue 11): the flat splatter with the Gaussian footprint table, orthographic; the
  # hierarchy under perspective (each voxel's footprint from the ray through its centre) at
  # lod_error 8 LSB, where some nodes are drawn whole (2896 splats against the flat splatter's 2923).
  "ml41-splat-gauss-ortho|--demo ml41 --tf vtk-ramp --method splat --kernel gauss --azimuth 30 --elevation 20 --size 48x48 --format rgb888"
  "blobs-hsplat-e8-persp|--demo blobs --tf vtk-ramp --method hsplat --lod-error 8 --perspective --fov 40 --azimuth 60 --elevation 15 --size 40x40 --format rgb888"
  # shading (issue 12): Blinn-Phong with the default headlight and central differences on the
  # fly; single scattering of a world light with volumetric shadows (the light-attenuation grid);
  # Levoy's iso-surface opacity at two iso-values (a 2D TF on value and gradient magnitude) shaded with Sobel
  # gradients precomputed per voxel.
  "ml41-shade-ramp|--demo ml41 --tf vtk-ramp --shade --azimuth 30 --elevation 20 --size 48x48 --format rgb888"
  "blobs-scatter-world|--demo blobs --tf vtk-ramp --scatter --light 60,40,world --azimuth 120 --elevation 15 --view-height 48 --size 40x40 --format rgb888"
  "ml41-iso-shade-sobel-pre|--demo ml41 --tf vtk-ramp --iso 100,160 --iso-width 2 --shade --gradient sobel --normals precomputed --azimuth -40 --elevation 25 --size 40x40 --format rgb888"
  # Sabella's quantities (issue 13): (M, D, I) -> HSV with the default mapping, uniform steps;
  # (M, C, I) with custom ranges and curves through the cell scheme back to front
  # (the raw16 file is the RGBA16 mapping: rgb, alpha V).
  "ml41-sabella-mdi|--demo ml41 --method sabella --map mdi --tau 0.25 --azimuth 30 --elevation 20 --size 48x48 --format rgb888"
  "blobs-sabella-mci-curves-cell-b2f|--demo blobs --method sabella --map mci --tau 2 --gamma 1.5 --integrate cell --order b2f --view-height 48 --azimuth 60 --elevation 15 --hue-range 0.1,0.9 --hue 270,30 --sat-range 0.2,0.6 --val-curve 0,0,0.3,0.6,1,1 --size 40x40 --format rgb888"
  # the V-buffer (issue 14): the cell scheme's segments in cell order. The first scene is
  # ml41-ramp-cell-b2f-persp's with --method vbuffer: its files must be byte-identical to that
  # scene's (checked below); the second works in bands of 5 rows, front to back with early
  # termination, RGB565 dithered, on u16 data.
  "ml41-vbuffer-b2f-persp|--demo ml41 --tf vtk-ramp --method vbuffer --order b2f --perspective --fov 40 --azimuth -65 --elevation 10 --size 48x40 --format rgb888"
  "blobs16-vbuffer-bands-rgb565|--demo blobs16 --tf vtk-tent --method vbuffer --vbuffer-rows 5 --azimuth 45 --elevation 45 --view-height 30 --size 32x32 --format rgb565 --dither"
)

fail=0
n=0
for entry in "${scenes[@]}"; do
    name=${entry%%|*}
    opts=${entry#*|}
    if [ -n "${GOLDEN_ONLY:-}" ] && [[ " $GOLDEN_ONLY " != *" $name "* ]]; then continue; fi
    n=$((n + 1))
    # shellcheck disable=SC2086 # the options are meant to be split into words
    if ! "$qvr" render $opts -o "$out/$name.png" --raw16 "$out/$name.rgba" >"$out/$name.log" 2>&1; then
        echo "golden: $name: qvr render failed:"; cat "$out/$name.log"; fail=1; continue
    fi
    if [ "$mode" = update ]; then
        cp "$out/$name.png" "$out/$name.rgba" "$golden_dir/"
        echo "golden: updated $golden_dir/$name.{png,rgba}"
        continue
    fi
    for ext in rgba png; do
        if [ ! -f "$golden_dir/$name.$ext" ]; then
            echo "golden: FAIL $name.$ext: no committed golden file (run make update-golden)"; fail=1
        elif ! cmp -s "$out/$name.$ext" "$golden_dir/$name.$ext"; then
            echo "golden: FAIL $name.$ext differs from $golden_dir/$name.$ext"
            if [ "$ext" = rgba ]; then
                size=$(echo "$opts" | sed -n 's/.*--size \([0-9]*x[0-9]*\).*/\1/p')
                "$qvr" compare "$out/$name.rgba" "$golden_dir/$name.rgba" --size "$size" || true
            fi
            fail=1
        fi
    done
done
# The V-buffer's golden scene is the cell ray caster's scene in cell order: the same bytes.
if [ "$mode" = check ] && [ -f "$out/ml41-vbuffer-b2f-persp.rgba" ]; then
    for ext in rgba png; do
        if ! cmp -s "$golden_dir/ml41-vbuffer-b2f-persp.$ext" "$golden_dir/ml41-ramp-cell-b2f-persp.$ext"; then
            echo "golden: FAIL ml41-vbuffer-b2f-persp.$ext differs from the cell ray caster's ml41-ramp-cell-b2f-persp.$ext"
            fail=1
        fi
    done
fi
if [ "$mode" = check ]; then
    if [ $fail -ne 0 ]; then echo "golden: FAIL (outputs in $out)"; exit 1; fi
    echo "golden: $n scenes byte-identical to $golden_dir/ (PNG and raw16)"
fi
exit $fail
