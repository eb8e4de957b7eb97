#!/usr/bin/env bash
# Renders the README's side-by-side pictures of the bundled Duck:
#   docs/images/shading-modes.png   flat | Gouraud | Phong shading (Blinn-Phong specular)
#   docs/images/specular-models.png Phong | Blinn | Blinn matched (e' = 4e) specular (Phong shading)
# Usage: bash scripts/side_by_side.sh   (after scripts/build.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
shade=build/bin/shade
scene=examples/models/Duck/glTF-Binary/Duck.glb
config=configs/showcase.yaml
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p docs/images

label() {  # label IN OUT TEXT
  oiiotool "$1" --text:x=12:y=30:size=22:color=1,1,1:font=/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf "$3" -o "$2"
}

for mode in flat gouraud phong; do
  "$shade" render "$scene" --config "$config" --shading "$mode" --specular blinn -q --display "$work/$mode.png"
  label "$work/$mode.png" "$work/$mode-l.png" "$mode shading"
done
oiiotool "$work/flat-l.png" "$work/gouraud-l.png" "$work/phong-l.png" --mosaic:pad=4 3x1 -o docs/images/shading-modes.png

for spec in phong blinn blinn-matched; do
  "$shade" render "$scene" --config "$config" --shading phong --specular "$spec" -q --display "$work/$spec.png"
  label "$work/$spec.png" "$work/$spec-l.png" "$spec specular"
done
oiiotool "$work/phong-l.png" "$work/blinn-l.png" "$work/blinn-matched-l.png" --mosaic:pad=4 3x1 -o docs/images/specular-models.png
echo "wrote docs/images/shading-modes.png and docs/images/specular-models.png"
