#!/usr/bin/env bash
# Whole-process time and peak memory against f3d (Debian's f3d 1.3: VTK's PBR on Mesa's
# llvmpipe, drawn offscreen under xvfb-run) on textured models at 1920×1080: shade
# writing EXR + PNG beside f3d writing its PNG, hyperfine medians of RUNS (default 5)
# after a warm-up, the two in turn; peak RSS from /usr/bin/time, and shade's stages
# from --stats json. xvfb-run's own start (an X server for f3d) is measured alone as
# a floor and reported beside f3d's times. The bundled textured models, and with
# SHADE_SAMPLE_MODELS=DIR (e.g. ../shared/assets/gltf) the textured models there too.
# A benchmark, not a test; it installs nothing (apt-get install f3d xvfb xauth).
# Usage: bash scripts/peers/f3d_compare.sh [--markdown]
set -euo pipefail
cd "$(dirname "$0")/../.."
for tool in f3d xvfb-run hyperfine; do
  command -v $tool > /dev/null || { echo "f3d_compare: no $tool (apt-get install f3d xvfb xauth hyperfine)" >&2; exit 2; }
done
bash scripts/build.sh shade > /dev/null
runs=${RUNS:-5}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
models=(examples/models/DamagedHelmet/glTF/DamagedHelmet.gltf examples/models/Duck/glTF-Binary/Duck.glb)
if [[ -n ${SHADE_SAMPLE_MODELS:-} ]]; then
  for name in Avocado ToyCar LightsPunctualLamp SpecGlossVsMetalRough; do
    f=$(compgen -G "$SHADE_SAMPLE_MODELS/$name/glTF-Binary/*.glb" || compgen -G "$SHADE_SAMPLE_MODELS/$name/glTF/*.gltf" || true)
    if [[ -n $f ]]; then models+=("$(head -1 <<< "$f")"); fi
  done
fi
shade=build/bin/shade
size=(--width 1920 --height 1080)
commands=(-n "floor: xvfb-run true" "xvfb-run -a true")
for m in "${models[@]}"; do
  n=$(basename "${m%.*}")
  commands+=(-n "shade $n" "$shade render -q $m ${size[*]} -o $work/$n.exr --display $work/$n.png")
  commands+=(-n "f3d $n" "xvfb-run -a f3d --output $work/$n-f3d.png --resolution 1920,1080 $m")
done
hyperfine -N --style basic --warmup 1 --runs "$runs" --export-json "$work/times.json" "${commands[@]}" \
  > "$work/hyperfine.txt" 2>&1 || { cat "$work/hyperfine.txt"; exit 1; }
# Peak RSS (one run each) and shade's stages (one run).
for m in "${models[@]}"; do
  n=$(basename "${m%.*}")
  /usr/bin/time -f %M -o "$work/$n.shade.rss" "$shade" render -q "$m" "${size[@]}" -o "$work/$n.exr" \
    --display "$work/$n.png" --stats json > "$work/$n.stats.json"
  /usr/bin/time -f %M -o "$work/$n.f3d.rss" xvfb-run -a f3d --output "$work/$n-f3d.png" --resolution 1920,1080 "$m" \
    > /dev/null 2>&1
done
/usr/bin/python3 - "$work" "${1:-}" "${models[@]}" <<'PY'
import json, os, statistics, sys
work, md, models = sys.argv[1], sys.argv[2] == "--markdown", sys.argv[3:]
results = {r["command"]: r for r in json.load(open(os.path.join(work, "times.json")))["results"]}
median = {name: statistics.median(r["times"]) * 1e3 for name, r in results.items()}
floor = median["floor: xvfb-run true"]
header = ("model", "shade ms", "decode / render / outputs ms", "shade peak MB", "f3d ms", "f3d peak MB",
          "shade / f3d", "shade / (f3d − xvfb-run)")
rows = []
for m in models:
    n = os.path.basename(os.path.splitext(m)[0])
    t = json.load(open(os.path.join(work, n + ".stats.json")))["time_ms"]
    rss = lambda who: int(open(os.path.join(work, "%s.%s.rss" % (n, who))).read().split()[-1]) / 1024
    a, b = median["shade " + n], median["f3d " + n]
    rows.append((n, "%.0f" % a, "%.0f / %.0f / %.0f" % (t["image_decode"], t["render"], t["outputs"]),
                 "%.0f" % rss("shade"), "%.0f" % b, "%.0f" % rss("f3d"), "%.2f" % (a / b), "%.2f" % (a / (b - floor))))
if md:
    print("| " + " | ".join(header) + " |")
    print("|---|" + "---:|" * (len(header) - 1))
    for r in rows:
        print("| " + " | ".join(r) + " |")
else:
    for r in [header] + rows:
        print("  ".join("%-14s" % c for c in r))
print("(1920x1080; medians of %d runs each, hyperfine -N; xvfb-run alone: %.0f ms; f3d's peak is its own"
      " process tree's largest: f3d or its X server)" % (len(results["floor: xvfb-run true"]["times"]), floor))
PY
