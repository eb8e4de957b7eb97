#!/usr/bin/env bash
# Renders docs/images/gamma-chart.png: the gamma test chart through no transform
# (top) and through the sRGB curve (bottom). Usage: bash scripts/pictures/gamma_chart.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
font=/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf
for t in none srgb; do
  build/bin/shade chart --display "$work/$t.png" --width 768 --height 160 --transform "$t" 2>/dev/null
  label=$([[ $t == none ]] && echo "none (no gamma correction)" || echo "srgb")
  oiiotool "$work/$t.png" --text:x=8:y=22:size=16:color=1,0,0:font=$font "$label" -o "$work/$t-l.png"
done
mkdir -p docs/images
oiiotool "$work/none-l.png" "$work/srgb-l.png" --mosaic:pad=4 1x2 -o docs/images/gamma-chart.png
echo "wrote docs/images/gamma-chart.png"
