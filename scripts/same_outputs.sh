#!/usr/bin/env bash
# Renders every bundled model and scene (160×120) and a few output options (half EXR
# with AOVs, no compression, 16 bits, gamma, linear, OCIO, TIFF, JPEG, the chart,
# convert) with two shade binaries and compares the files byte for byte: a change
# meant to cost time, not results, must leave them all the same.
# A build that has --png-compression is run with level 6 (OpenImageIO's, which
# earlier builds wrote through); the PNGs of the default, `fast`, differ in their
# compressed bytes only, which the decoded codes show (also compared, with idiff).
# Usage: bash scripts/same_outputs.sh OLD_SHADE [NEW_SHADE]   (default new: build/bin/shade)
set -euo pipefail
cd "$(dirname "$0")/.."
old=${1:?usage: same_outputs.sh OLD_SHADE [NEW_SHADE]}
new=${2:-build/bin/shade}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
render_all() {
  local bin=$1 dir=$2 png=()
  # grep reads the whole help (with -q it would stop early, and pipefail would take the
  # writer's SIGPIPE for a missing flag)
  if "$bin" render --help | grep -- --png-compression >/dev/null; then png=(--png-compression 6); fi
  mkdir -p "$dir"
  for f in examples/models/*/glTF*/*.gl* examples/scenes/*.gltf; do
    local n; n=$(echo "$f" | tr '/' '_')
    "$bin" render "$f" -q --width 160 --height 120 -o "$dir/$n.exr" --display "$dir/$n.png" "${png[@]}"
  done
  local m=examples/models/Duck/glTF-Binary/Duck.glb
  "$bin" render $m -q --width 96 --height 64 -o "$dir/half.exr" --half --compression piz --aov diffuse,depth,normal \
    --display "$dir/b16.png" --bits 16 "${png[@]}"
  "$bin" render $m -q --width 96 --height 64 -o "$dir/none.exr" --compression none --display "$dir/g.png" --transform gamma:2.4 "${png[@]}"
  "$bin" render $m -q --width 96 --height 64 --display "$dir/l.png" --transform none "${png[@]}"
  "$bin" render $m -q --width 96 --height 64 --display "$dir/o.png" --transform ocio:srgb_display "${png[@]}"
  "$bin" render $m -q --width 96 --height 64 --display "$dir/t.tif" --bits 16
  "$bin" render $m -q --width 96 --height 64 --display "$dir/j.jpg"
  "$bin" chart -o "$dir/chart.exr" >/dev/null 2>&1
  "$bin" convert "$dir/none.exr" "$dir/conv.jpg" >/dev/null
}
render_all "$old" "$work/old"
render_all "$new" "$work/new"
same=0 differ=0
for f in "$work"/old/*; do
  name=$(basename "$f")
  if cmp -s "$f" "$work/new/$name"; then
    same=$((same + 1))
  else
    differ=$((differ + 1))
    if ! oiiotool --info "$f" >/dev/null 2>&1; then codes="the old file does not decode"
    elif ! idiff -q "$f" "$work/new/$name" >/dev/null 2>&1; then codes="decoded codes differ too"
    else codes="same decoded codes"; fi
    echo "differs: $name ($codes)"
  fi
done
echo "same_outputs: $same files byte-identical, $differ differ"
