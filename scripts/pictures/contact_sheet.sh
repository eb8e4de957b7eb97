#!/usr/bin/env bash
# Regenerates docs/images/contact-sheet.png and docs/images/contact-sheet.md:
# the bundled Duck as flat / Gouraud / Phong shading × Phong / Blinn specular,
# measured against Phong shading with Phong specular.
# Usage: bash scripts/pictures/contact_sheet.sh   (after scripts/build.sh)
set -euo pipefail
cd "$(dirname "$0")/../.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
build/bin/shade compare examples/models/Duck/glTF-Binary/Duck.glb -c configs/showcase.yaml \
  --vary shading=flat,gouraud,phong --vary specular=phong,blinn \
  --baseline shading=phong,specular=phong --width 320 --height 240 -o "$work" > /dev/null
mkdir -p docs/images
cp "$work/sheet.png" docs/images/contact-sheet.png
cp "$work/table.md" docs/images/contact-sheet.md
echo "wrote docs/images/contact-sheet.png and docs/images/contact-sheet.md"
