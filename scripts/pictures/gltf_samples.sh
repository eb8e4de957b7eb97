#!/usr/bin/env bash
# Renders a contact sheet of every model in a glTF sample folder:
#   docs/images/gltf-samples.png   per model: our render (left) | the upstream screenshot (right)
# and prints, per model, a silhouette check of our render (how much of what it covers is
# plain white or plain black, which is what an unlit / untextured render looks like).
# Usage: bash scripts/pictures/gltf_samples.sh [SAMPLES]   (after scripts/build.sh)
#   SAMPLES       folder holding one folder per model (default ../shared/assets/gltf from the repo root)
#   SHADE=PATH    the shade binary (default build/bin/shade), e.g. a copy while a build runs
#   TIMEOUT=SECS  give up on one render after this long (default 300)
# A render that fails shows as a dark-red "failed" cell; the script carries on, lists the
# failures at the end and then exits with status 1.
set -euo pipefail
caller=$PWD
cd "$(dirname "$0")/../.."
samples=${1:-../shared/assets/gltf}
[[ $# -ge 1 && $samples != /* ]] && samples=$caller/$samples
shade=${SHADE:-build/bin/shade}
[[ -n ${SHADE:-} && $shade == */* && $shade != /* ]] && shade=$caller/$shade
timeout=${TIMEOUT:-300}
out=docs/images/gltf-samples.png
python=/usr/bin/python3  # the python3 first on PATH may lack numpy
font=/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf
cw=256 ch=192 gap=6 header=22 per_row=4  # cell size, gaps, label strip height, pairs per row

[[ -d $samples ]] || { echo "no sample folder: $samples" >&2; exit 2; }
command -v "$shade" >/dev/null || { echo "no shade binary: $shade (build it, or set SHADE)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p docs/images

entry_file() {  # entry_file MODEL_DIR: glTF/*.gltf, else glTF-Binary/*.glb, else the first .gltf/.glb
  local f
  for f in "$1"/glTF/*.gltf "$1"/glTF-Binary/*.glb; do
    [[ -f $f ]] && { echo "$f"; return; }
  done
  find "$1" -type f \( -name '*.gltf' -o -name '*.glb' \) | LC_ALL=C sort | sed -n 1p
}

screenshot_file() {  # screenshot_file MODEL_DIR: screenshot/screenshot.{png,jpg}, else its first image
  local d=$1/screenshot f
  [[ -d $d ]] || return 0
  for f in "$d/screenshot.png" "$d/screenshot.jpg"; do
    [[ -f $f ]] && { echo "$f"; return; }
  done
  find "$d" -maxdepth 1 -type f \( -iname '*.png' -o -iname '*.jpg' -o -iname '*.jpeg' \) | LC_ALL=C sort | sed -n 1p
}

# image_cell and text_cell set the array `args` to oiiotool arguments pushing one cw x ch RGB cell
# (image_cell needs oiiotool 2.4 or later, for --if).
image_cell() {  # image_cell IMAGE CAPTION: IMAGE letterboxed into a cell (grey spread to RGB, alpha dropped)
  args=("$1" --if "{TOP.nchannels < 3}" --ch "0,0,0" --else --ch "0,1,2" --endif --fit:pad=1 "${cw}x${ch}"
        "--text:x=7:y=$((ch - 5)):size=12:color=0,0,0:font=$font" "$2"
        "--text:x=6:y=$((ch - 6)):size=12:color=0.85,0.85,0.85:font=$font" "$2")
}

text_cell() {  # text_cell R,G,B TEXT [SMALL TEXT, wrapped to at most 4 lines]
  args=(--pattern "constant:color=$1" "${cw}x${ch}" 3
        "--text:x=16:y=$((ch / 2 - 8)):size=28:color=1,1,1:font=$font" "$2"
        "--text:x=16:y=$((ch / 2 + 16)):size=11:color=0.9,0.9,0.9:font=$font"
        "$(fold -s -w 38 <<<"${3:- }" | sed -n 1,4p)")
}

pair() {  # pair OUT LABEL: the cells in left[@] and right[@] side by side below a label strip
  oiiotool "${left[@]}" "${right[@]}" --mosaic:pad=$gap 2x1 \
    --cut $((2 * cw + gap))x$((ch + header))+0-$header \
    --fill:color=0.15,0.15,0.15 $((2 * cw + gap))x${header}+0+0 \
    --text:x=6:y=17:size=15:color=1,1,1:font=$font "$2" -o "$1"
}

start=$SECONDS
names=() pairs=() failed=() checks=()
for dir in "$samples"/*/; do
  dir=${dir%/}
  name=${dir##*/}
  i=${#names[@]}
  names+=("$name")
  file=$(entry_file "$dir")
  t0=$(date +%s%N)
  if [[ -z $file ]]; then
    rc=- why="no .gltf or .glb"
  elif timeout "$timeout" "$shade" render "$file" -q --width 512 --height 384 --samples 4 \
         --display "$work/$i.png" 2>"$work/$i.err" && [[ -s $work/$i.png ]]; then
    rc=0 why=
  else
    rc=$?
    why=$(grep -m1 . "$work/$i.err" || true)
    [[ $rc -eq 124 ]] && why="timed out after ${timeout}s"
    why=${why:-no message}
  fi
  ms=$(( ($(date +%s%N) - t0) / 1000000 ))
  secs=$((ms / 1000)).$((ms % 1000 / 100))
  if [[ $rc == 0 ]]; then
    printf '%-32s %-44s %5ss  ok\n' "$name" "${file#"$dir"/}" "$secs"
    checks+=("$name"$'\t'"$work/$i.png")
    image_cell "$work/$i.png" shade
  else
    printf '%-32s %-44s %5ss  FAILED (exit %s): %s\n' "$name" "${file#"$dir"/}" "$secs" "$rc" "$why"
    checks+=("$name"$'\t')
    failed+=("$name")
    text_cell 0.35,0.03,0.03 failed "${why##*"$file": }"
  fi
  left=("${args[@]}")
  shot=$(screenshot_file "$dir")
  if [[ -n $shot ]]; then
    caption=upstream
    [[ ${shot##*/} == screenshot.* ]] || caption="upstream ${shot##*/}"
    image_cell "$shot" "$caption"
  else
    text_cell 0.12,0.12,0.12 "no screenshot"
  fi
  right=("${args[@]}")
  if [[ -n $shot ]] && ! pair "$work/$i-pair.png" "$name" 2>/dev/null; then
    text_cell 0.12,0.12,0.12 unreadable "${shot##*/}"
    right=("${args[@]}")
  fi
  [[ -s $work/$i-pair.png ]] || pair "$work/$i-pair.png" "$name"
  pairs+=("$work/$i-pair.png")
done
[[ ${#names[@]} -gt 0 ]] || { echo "no model folders in $samples" >&2; exit 2; }

cols=$(( ${#pairs[@]} < per_row ? ${#pairs[@]} : per_row ))
rows=$(( (${#pairs[@]} + cols - 1) / cols ))
oiiotool "${pairs[@]}" --mosaic:pad=$((2 * gap)) "${cols}x${rows}" \
  --attrib png:compressionLevel 9 -o "$out"

# Silhouette check: a pixel is covered when it differs from the default background
# (linear 0.02 grey, i.e. about 39/255 after the sRGB transform) by more than 2/255 in some
# channel; among covered pixels count the near-white (all channels > 0.95) and near-black
# (all < 0.03) ones. Over 90% of them is what a flat white/black silhouette looks like.
echo
echo "silhouette check (share of covered pixels that are near-white / near-black):"
printf '%s\n' "${checks[@]}" | "$python" -c '
import sys
import numpy as np
import matplotlib.image as mpimg
lin = 0.02
bg = 12.92 * lin if lin <= 0.0031308 else 1.055 * lin ** (1 / 2.4) - 0.055
flagged = 0
for line in sys.stdin:
    name, path = line.rstrip("\n").split("\t")
    if not path:
        print(f"  {name:32s} render failed")
        continue
    a = mpimg.imread(path)
    a = a.astype(np.float64) / (255.0 if a.dtype == np.uint8 else 1.0)
    a = np.dstack([a] * 3) if a.ndim == 2 else a[..., :3]
    covered = (np.abs(a - bg) > 2 / 255).any(axis=-1)
    n = int(covered.sum())
    if n == 0:
        flagged += 1
        print(f"  {name:32s} covers   0.0%  EMPTY?")
        continue
    c = a[covered]
    white = float((c > 0.95).all(axis=-1).mean())
    black = float((c < 0.03).all(axis=-1).mean())
    flag = white + black > 0.9
    flagged += flag
    tag = "  SILHOUETTE?" if flag else ""
    print(f"  {name:32s} covers {100 * n / covered.size:5.1f}%  white {100 * white:5.1f}%"
          f"  black {100 * black:5.1f}%{tag}")
open(sys.argv[1], "w").write(f"{flagged}\n")
' "$work/flagged"
flagged=$(cat "$work/flagged")

echo
size=$(stat -c %s "$out")
echo "wrote $out ($(oiiotool --info "$out" | sed -E 's/.*: *([0-9]+) x +([0-9]+).*/\1x\2/'), $((size / 1024)) KiB)" \
  "in $((SECONDS - start))s: ${#names[@]} models, $(( ${#names[@]} - ${#failed[@]} )) rendered," \
  "$flagged flagged by the silhouette check, ${#failed[@]} failed"
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "failed: ${failed[*]}"
  exit 1
fi
