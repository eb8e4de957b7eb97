#!/usr/bin/env bash
# Renders docs/images/brdf-environment.png with `shade compare`: DamagedHelmet under the
# lecture's model and glTF's BRDF, lit by the default headlight and by the courtyard
# environment (drawn as the background).
# Usage: bash scripts/pictures/brdf_environment.sh   (after scripts/build.sh)
set -euo pipefail
cd "$(dirname "$0")/../.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
env=examples/environments/courtyard.exr
cat > "$work/variants.yaml" <<VARIANTS
variants:
  - {name: "classic, headlight", brdf: classic}
  - {name: "glTF BRDF, headlight", brdf: gltf}
  - {name: "classic, environment", brdf: classic, environment: {map: $env, background: true}}
  - {name: "glTF BRDF, environment", brdf: gltf, environment: {map: $env, background: true}}
VARIANTS
build/bin/shade compare examples/models/DamagedHelmet/glTF/DamagedHelmet.gltf --variants "$work/variants.yaml" \
  --samples 4 --width 360 --height 360 --repeats 1 -o "$work/out" > /dev/null
mkdir -p docs/images
cp "$work/out/sheet.png" docs/images/brdf-environment.png
echo "wrote docs/images/brdf-environment.png"
