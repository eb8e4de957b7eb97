#!/usr/bin/env bash
# Renders docs/images/fog-modes.png with `shade compare`: examples/scenes/fog-corridor.gltf
# with no fog, linear, exp, exp2 and height fog, and exp fog over the radial distance.
# Usage: bash scripts/pictures/fog_modes.sh   (after scripts/build.sh)
set -euo pipefail
cd "$(dirname "$0")/../.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/fog.yaml" <<'VARIANTS'
variants:
  - {name: "fog: none", fog: {mode: none}}
  - {name: "fog: linear", fog: {mode: linear, color: [0.6, 0.65, 0.7], start: 2, end: 30, background: true}}
  - {name: "fog: exp", fog: {mode: exp, color: [0.6, 0.65, 0.7], density: 0.06, background: true}}
  - {name: "fog: exp2", fog: {mode: exp2, color: [0.6, 0.65, 0.7], density: 0.045, background: true}}
  - {name: "fog: height", fog: {mode: height, color: [0.6, 0.65, 0.7], density: 0.35, falloff: 1.2, base: 0, background: true}}
  - {name: "fog: exp, radial", fog: {mode: exp, color: [0.6, 0.65, 0.7], density: 0.06, coordinate: radial, background: true}}
VARIANTS
build/bin/shade compare examples/scenes/fog-corridor.gltf -c configs/fog-corridor.yaml --variants "$work/fog.yaml" \
  --repeats 1 -o "$work/out" > /dev/null
mkdir -p docs/images
cp "$work/out/sheet.png" docs/images/fog-modes.png
echo "wrote docs/images/fog-modes.png"
