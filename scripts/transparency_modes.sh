#!/usr/bin/env bash
# Renders docs/images/transparency-sorts.png: examples/scenes/glass.gltf with the
# transparency sort modes none, object, triangle and exact side by side.
# Usage: bash scripts/transparency_modes.sh   (after scripts/build.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
font=/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf
cells=()
for sort in none object triangle exact; do
  build/bin/shade render examples/scenes/glass.gltf -c configs/glass.yaml --sort "$sort" -q --display "$work/$sort.png"
  oiiotool "$work/$sort.png" --text:x=10:y=26:size=20:color=1,1,1:font=$font "sort: $sort" -o "$work/$sort-l.png"
  cells+=("$work/$sort-l.png")
done
mkdir -p docs/images
oiiotool "${cells[@]}" --mosaic:pad=4 2x2 -o docs/images/transparency-sorts.png
echo "wrote docs/images/transparency-sorts.png"
