#!/usr/bin/env bash
# Quick start (1): install what is missing, build, and render the bundled Duck
# with the built-in default config into out/ (an HDR EXR and an sRGB PNG).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh shade  # the one executable the demo runs (the tests and benchmarks are not built)
build/bin/shade render examples/models/Duck/glTF-Binary/Duck.glb -o out/duck.exr --display out/duck.png
echo "wrote out/duck.exr and out/duck.png"
