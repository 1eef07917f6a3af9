#!/usr/bin/env bash
# accuracy_table.sh - fixed-point core against the double reference on the demo volumes (and the
# MRI head when build/data/brainsmall.den exists): max error in 8-bit LSB, RMSE and PSNR of the
# premultiplied RGBA (qvr compare). Prints a Markdown table; with --readme also rewrites the part
# of README.md between <!-- accuracy:begin --> and <!-- accuracy:end -->.
set -euo pipefail
QVR=${QVR:-build/qvr}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
size=128x128
cam="--azimuth 30 --elevation 20"
scenes=("ml41|--demo ml41" "blobs|--demo blobs" "blobs16|--demo blobs16")
brain=build/data/brainsmall.den
[ -f "$brain" ] && scenes+=("brainsmall|--volume $brain --dims 128,128,84 --offset 62 --tf mri")
settings=(
  "uniform step 1|--integrate uniform"
  "uniform step 0.25|--integrate uniform --step 0.25"
  "uniform step 1, b2f|--integrate uniform --order b2f"
  "uniform step 1, perspective|--integrate uniform --perspective"
  "cell|--integrate cell"
  "cell, b2f|--integrate cell --order b2f"
  "V-buffer|--method vbuffer|--integrate cell"
  "V-buffer, perspective|--method vbuffer --perspective|--integrate cell --perspective"
  "MIP uniform|--method mip"
  "MIP cell|--method mip --integrate cell"
  "Sabella|--method sabella --gamma 2 --tau 2 --exposure 1"
  "preint step 1|--integrate preint|--integrate uniform"
  "preint step 0.5|--integrate preint --step 0.5|--integrate uniform --step 0.5"
  "uniform step 1, refine 1 LSB|--integrate uniform --refine 1|--integrate uniform"
)
table="| scene | setting | max LSB | RMSE (LSB) | PSNR dB |
| --- | --- | ---: | ---: | ---: |"
for sc in "${scenes[@]}"; do
  name=${sc%%|*}; vol=${sc#*|}
  for st in "${settings[@]}"; do
    # label|render options[|reference options]: the reference computes the exact integral and
    # has no pre-integration or refinement knob, so those rows name its own options
    label=${st%%|*}; opts=${st#*|}; ref_opts=$opts
    case $opts in *"|"*) ref_opts=${opts#*|}; opts=${opts%%|*} ;; esac
    # Sabella has no TF (qvr refuses --tf with it): the scene's --tf only for the other methods
    v=$vol
    case $opts in *"--method sabella"*) v=$(sed 's/ --tf [^ ]*//' <<<"$vol") ;; esac
    # shellcheck disable=SC2086
    $QVR render $v $cam $opts --size $size -o "$out/a.png" --raw16 "$out/a.rgba" >/dev/null
    # shellcheck disable=SC2086
    $QVR reference $v $cam $ref_opts --size $size -o "$out/b.png" --raw16 "$out/b.rgba" >/dev/null
    line=$($QVR compare "$out/a.rgba" "$out/b.rgba" --size $size | awk '$1=="all"{print $2, $3, $4}')
    read -r mx rmse psnr <<<"$line"
    table+="
| $name | $label | $mx | $rmse | $psnr |"
  done
done
echo "$table"
if [ "${1:-}" = "--readme" ]; then
  python3 - "$table" "$size" <<'PY'
import sys, re
table, size = sys.argv[1], sys.argv[2]
body = ("## Accuracy: the fixed-point core against the double reference\n\n"
        f"`make accuracy` ({size}, orthographic azimuth 30, elevation 20 unless noted, TF vtk-ramp;\n"
        "errors of the premultiplied RGBA in 8-bit LSB). The uniform scheme's error is the\n"
        "step's discretisation of the Marschner-Lobb signal (it falls with the step); the cell\n"
        "scheme takes the field linear across each cell; preint takes it linear between the uniform\n"
        "steps' points and integrates each segment through the TF's pre-integration tables;\n"
        "refine 1 LSB interpolates the pixels whose 8x8 squares' corner rays agree within 1 LSB;\n"
        "the V-buffer integrates the cell scheme's segments in cell order (its image is the cell\n"
        "rows' byte for byte).\n\n" + table + "\n")
s = open("README.md").read()
s = re.sub(r"<!-- accuracy:begin -->.*?<!-- accuracy:end -->",
           "<!-- accuracy:begin -->\n" + body + "<!-- accuracy:end -->", s, flags=re.S)
open("README.md", "w").write(s)
PY
fi
