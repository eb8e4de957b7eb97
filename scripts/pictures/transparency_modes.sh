#!/usr/bin/env bash
# Renders docs/images/transparency-sorts.png with `shade compare`: examples/scenes/glass.gltf
# with the transparency sort modes none, object, triangle and exact side by side.
# Usage: bash scripts/pictures/transparency_modes.sh   (after scripts/build.sh)
set -euo pipefail
cd "$(dirname "$0")/../.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
build/bin/shade compare examples/scenes/glass.gltf -c configs/glass.yaml --vary sort=none,object,triangle,exact \
  --baseline sort=exact --repeats 1 -o "$work" > /dev/null
mkdir -p docs/images
cp "$work/sheet.png" docs/images/transparency-sorts.png
echo "wrote docs/images/transparency-sorts.png"
