#!/usr/bin/env bash
# shade's glTF BRDF under an environment against Blender 3.4's Cycles (Debian's blender),
# on the same models, camera and HDRI: each model rendered by both, PSNR of the linear
# EXRs and of the sRGB display images, and docs/images/blender-peer.png (shade left,
# Cycles right, a row per model). Blender is a peer to measure against, not a dependency:
# this script installs nothing (apt-get install blender) and is not part of the tests.
# Usage: bash scripts/peers/blender_compare.sh [SIZE] [CYCLES_SAMPLES]   (after scripts/build.sh)
set -euo pipefail
cd "$(dirname "$0")/../.."
size=${1:-320}
samples=${2:-256}
command -v blender > /dev/null || { echo "blender_compare: no blender (apt-get install blender)" >&2; exit 2; }
env=examples/environments/courtyard.exr
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
models=(examples/models/DamagedHelmet/glTF/DamagedHelmet.gltf examples/models/Duck/glTF-Binary/Duck.glb
        examples/models/NormalTangentMirrorTest/glTF/NormalTangentMirrorTest.gltf)
echo "| model | PSNR over the model, linear (dB) | PSNR over the model, sRGB display (dB) | shade (s) | Cycles, $samples samples (s) |"
echo "|---|---:|---:|---:|---:|"
cells=()
for model in "${models[@]}"; do
  name=$(basename "${model%.*}")
  # The camera both use: in front of the model's bounds (+z, glTF's toward the viewer).
  read -r ex ey ez tx ty tz < <(build/bin/shade info "$model" --json | /usr/bin/python3 -c '
import json, sys
b = json.load(sys.stdin)["world_bounds"]
c = [(lo + hi) / 2 for lo, hi in zip(b["min"], b["max"])]
r = max(hi - lo for lo, hi in zip(b["min"], b["max"])) / 2
print(c[0], c[1], c[2] + 3.2 * r, c[0], c[1], c[2])')
  start=$(date +%s.%N)
  build/bin/shade render "$model" --brdf gltf --set "environment.map=$env" --set environment.background=true \
    --set scene_lights=replace --eye "$ex,$ey,$ez" --target "$tx,$ty,$tz" --fov 40 --width "$size" --height "$size" \
    --samples 16 -q -o "$work/$name-shade.exr" --display "$work/$name-shade.png"
  shade_s=$(echo "$(date +%s.%N) - $start" | bc)
  start=$(date +%s.%N)
  blender -b --python scripts/peers/blender_cycles.py -- "$PWD/$model" "$PWD/$env" "$work/$name-cycles.exr" \
    "$size" "$size" "$ex" "$ey" "$ez" "$tx" "$ty" "$tz" 40 "$samples" > "$work/$name-blender.log" 2>&1
  cycles_s=$(echo "$(date +%s.%N) - $start" | bc)
  build/bin/shade convert "$work/$name-cycles.exr" "$work/$name-cycles.png" 2> /dev/null
  # The model's own pixels: its coverage, from a render without the background, weights
  # the squared error, whose mean over those pixels gives the PSNR (peak 1).
  build/bin/shade render "$model" --brdf gltf --set "environment.map=$env" --set scene_lights=replace \
    --eye "$ex,$ey,$ez" --target "$tx,$ty,$tz" --fov 40 --width "$size" --height "$size" --samples 16 -q \
    -o "$work/$name-mask.exr"
  oiiotool "$work/$name-mask.exr" --ch A,A,A -o "$work/$name-mask3.exr"
  coverage=$(oiiotool "$work/$name-mask3.exr" --printstats 2> /dev/null | sed -n 's/.*Stats Avg: \([^ ]*\).*/\1/p')
  psnr() {  # psnr A B: over the model's pixels
    local mse
    mse=$(oiiotool "$1" --ch R,G,B "$2" --ch R,G,B --sub --abs --powc 2 "$work/$name-mask3.exr" --mul --printstats \
      2> /dev/null | sed -n 's/.*Stats Avg: \(.*\) (float).*/\1/p' | awk -v c="$coverage" '{print ($1+$2+$3)/3/c}')
    awk -v m="$mse" 'BEGIN {printf "%.1f", -10 * log(m) / log(10)}'
  }
  printf "| %s | %s | %s | %.1f | %.1f |\n" "$name" "$(psnr "$work/$name-shade.exr" "$work/$name-cycles.exr")" \
    "$(psnr "$work/$name-shade.png" "$work/$name-cycles.png")" "$shade_s" "$cycles_s"
  cells+=("$work/$name-shade.png" "$work/$name-cycles.png")
done
mkdir -p docs/images
oiiotool "${cells[@]}" --mosaic:pad=4 2x${#models[@]} -o docs/images/blender-peer.png
echo "wrote docs/images/blender-peer.png"
