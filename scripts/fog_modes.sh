#!/usr/bin/env bash
# Renders docs/images/fog-modes.png: examples/scenes/fog-corridor.gltf with no fog,
# linear, exp, exp2 and height fog, and exp fog over the radial distance.
# Usage: bash scripts/fog_modes.sh   (after scripts/build.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
font=/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf
scene=examples/scenes/fog-corridor.gltf
declare -A fog=(
  [none]="{mode: none}"
  [linear]="{mode: linear, color: [0.6, 0.65, 0.7], start: 2, end: 30, background: true}"
  [exp]="{mode: exp, color: [0.6, 0.65, 0.7], density: 0.06, background: true}"
  [exp2]="{mode: exp2, color: [0.6, 0.65, 0.7], density: 0.045, background: true}"
  [height]="{mode: height, color: [0.6, 0.65, 0.7], density: 0.35, falloff: 1.2, base: 0, background: true}"
  [radial]="{mode: exp, color: [0.6, 0.65, 0.7], density: 0.06, coordinate: radial, background: true}"
)
cells=()
for mode in none linear exp exp2 height radial; do
  sed "s|^fog: .*|fog: ${fog[$mode]}|" configs/fog-corridor.yaml > "$work/$mode.yaml"
  build/bin/shade render "$scene" -c "$work/$mode.yaml" -q --display "$work/$mode.png"
  label="fog: $mode"; [[ $mode == radial ]] && label="fog: exp, radial distance"
  [[ $mode == height ]] && label="fog: height (falloff 1.2)"
  oiiotool "$work/$mode.png" --text:x=10:y=26:size=20:color=0,0,0:font=$font "$label" -o "$work/$mode-l.png"
  cells+=("$work/$mode-l.png")
done
mkdir -p docs/images
oiiotool "${cells[@]}" --mosaic:pad=4 3x2 -o docs/images/fog-modes.png
echo "wrote docs/images/fog-modes.png"
