#!/usr/bin/env bash
# Regenerates docs/images/trade.png (and docs/images/trade.csv): `shade trade`
# measures every knob against the float64 reference; plot_trade.py draws it.
# Usage: bash scripts/pictures/trade_plot.sh   (after scripts/build.sh)
set -euo pipefail
cd "$(dirname "$0")/../.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
build/bin/shade trade examples/models/Duck/glTF-Binary/Duck.glb -o "$work"
mkdir -p docs/images
cp "$work/trade.csv" docs/images/trade.csv
/usr/bin/python3 scripts/pictures/plot_trade.py "$work/trade.json" docs/images/trade.png
