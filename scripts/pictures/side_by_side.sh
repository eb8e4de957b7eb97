#!/usr/bin/env bash
# Renders the README's side-by-side pictures of the bundled Duck with `shade compare`:
#   docs/images/shading-modes.png   flat | Gouraud | Phong shading (Blinn-Phong specular)
#   docs/images/specular-models.png Phong | Blinn | Blinn matched (e' = 4e) specular (Phong shading)
# Usage: bash scripts/pictures/side_by_side.sh   (after scripts/build.sh)
set -euo pipefail
cd "$(dirname "$0")/../.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
duck=(examples/models/Duck/glTF-Binary/Duck.glb -c configs/showcase.yaml --repeats 1)
build/bin/shade compare "${duck[@]}" --set specular=blinn --vary shading=flat,gouraud,phong -o "$work/modes" > /dev/null
build/bin/shade compare "${duck[@]}" --set shading=phong --vary specular=phong,blinn,blinn-matched -o "$work/specular" \
  > /dev/null
mkdir -p docs/images
cp "$work/modes/sheet.png" docs/images/shading-modes.png
cp "$work/specular/sheet.png" docs/images/specular-models.png
echo "wrote docs/images/shading-modes.png and docs/images/specular-models.png"
