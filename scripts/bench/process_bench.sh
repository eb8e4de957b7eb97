#!/usr/bin/env bash
# The whole-process benchmark: what a script that runs `shade` once per image waits
# for, start-up, loading and writing included. Each case beside floors measured in
# the same run: `cat` of its input files (reading them) and oiiotool writing the
# same EXR and PNG from the same pixels (OpenImageIO's start-up and encoders).
# Medians of hyperfine runs (RUNS, default 10, after 2 warm-ups); a benchmark, not a test.
# Usage: bash scripts/bench/process_bench.sh [--markdown]   (RUNS=20 for steadier medians;
#        SHADE=PATH times another build, e.g. an earlier commit's, on the same cases)
set -euo pipefail
cd "$(dirname "$0")/../.."
bash scripts/setup.sh
[[ -n ${SHADE:-} ]] || bash scripts/build.sh shade >/dev/null
runs=${RUNS:-10}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
shade=${SHADE:-build/bin/shade}
box=examples/models/Box/glTF/Box.gltf
duck=examples/models/Duck/glTF-Binary/Duck.glb
helmet=examples/models/DamagedHelmet/glTF
/usr/bin/python3 scripts/fixtures/make_sphere.py "$work/sphere.gltf" >/dev/null
# Against llvmpipe's whole process (build/bin/shade_mesa_render: shade's loader and EXR
# writer around Mesa's frame) on shade_vs_mesa's frame: gl_compat Blinn-Phong per pixel.
for n in 1 4; do
  {
    echo "gl_compat: true"
    echo "threads: 2"
    echo "image: {width: 1920, height: 1080}"
    echo "camera: {eye: [0, 0.3, 2.6], target: [0, 0, 0]}"
    echo "shading: {mode: phong, specular: blinn, local_viewer: true}"
    echo "lights:"
    echo "  - {type: directional, direction: [-1, -0.5, -1], diffuse: [0.6, 0.6, 0.6]}"
    if [[ $n == 4 ]]; then
      echo "  - {type: point, position: [2, 1, 2], diffuse: [0.3, 0.4, 0.9], attenuation: {constant: 1, linear: 0.1, quadratic: 0}}"
      echo "  - {type: point, position: [-2, 0.5, 1.5], diffuse: [0.8, 0.4, 0.2], attenuation: {constant: 1, linear: 0, quadratic: 0.1}}"
      echo "  - {type: spot, position: [0, 3, 1], direction: [0, -1, -0.3], spot: {exponent: 10, cutoff: 35}}"
    fi
  } > "$work/lights$n.yaml"
done
mesa=build/bin/shade_mesa_render
[[ -x $mesa ]] || bash scripts/build.sh shade_mesa_render >/dev/null
# The floors' input: the very pixels of the renders (written once here).
"$shade" render -q "$work/sphere.gltf" --width 1920 --height 1080 -o "$work/sphere-in.exr"
"$shade" render -q "$helmet/DamagedHelmet.gltf" --width 1920 --height 1080 -o "$work/helmet-in.exr"
"$shade" render -q "$duck" -o "$work/duck-in.exr"

hyperfine -N --style basic --warmup 2 --runs "$runs" --export-json "$work/times.json" \
  -n "shade --version" "$shade --version" \
  -n "shade info Box" "$shade info $box" \
  -n "render Duck 960x540, EXR + PNG" "$shade render -q $duck -o $work/duck.exr --display $work/duck.png" \
  -n "render 100k sphere 1920x1080, EXR + PNG" \
     "$shade render -q $work/sphere.gltf --width 1920 --height 1080 -o $work/s.exr --display $work/s.png" \
  -n "render DamagedHelmet 1920x1080, EXR + PNG" \
     "$shade render -q $helmet/DamagedHelmet.gltf --width 1920 --height 1080 -o $work/h.exr --display $work/h.png" \
  -n "sphere EXR, 1 light" "$shade render -q $work/sphere.gltf -c $work/lights1.yaml -o $work/l1.exr" \
  -n "llvmpipe sphere EXR, 1 light" "$mesa $work/sphere.gltf $work/lights1.yaml $work/m1.exr" \
  -n "sphere EXR, 4 lights" "$shade render -q $work/sphere.gltf -c $work/lights4.yaml -o $work/l4.exr" \
  -n "llvmpipe sphere EXR, 4 lights" "$mesa $work/sphere.gltf $work/lights4.yaml $work/m4.exr" \
  -n "floor: cat Box" "cat $box examples/models/Box/glTF/Box0.bin" \
  -n "floor: cat Duck" "cat $duck" \
  -n "floor: cat sphere" "cat $work/sphere.gltf $work/sphere.bin" \
  -n "floor: cat DamagedHelmet" "cat $(ls "$helmet"/* | tr '\n' ' ')" \
  -n "floor: oiiotool Duck EXR + PNG" "oiiotool $work/duck-in.exr -o $work/fd.exr -d uint8 -o $work/fd.png" \
  -n "floor: oiiotool sphere EXR + PNG" "oiiotool $work/sphere-in.exr -o $work/fs.exr -d uint8 -o $work/fs.png" \
  -n "floor: oiiotool DamagedHelmet EXR + PNG" "oiiotool $work/helmet-in.exr -o $work/fh.exr -d uint8 -o $work/fh.png" \
  >"$work/hyperfine.txt" 2>&1 || { cat "$work/hyperfine.txt"; exit 1; }

/usr/bin/python3 - "$work/times.json" "${1:-}" <<'PY'
import json, statistics, sys
results = {r["command"]: r for r in json.load(open(sys.argv[1]))["results"]}
median = {name: statistics.median(r["times"]) * 1e3 for name, r in results.items()}
cases = [  # (case, its cat floor, its oiiotool floor)
    ("shade --version", None, None),
    ("shade info Box", "floor: cat Box", None),
    ("render Duck 960x540, EXR + PNG", "floor: cat Duck", "floor: oiiotool Duck EXR + PNG"),
    ("render 100k sphere 1920x1080, EXR + PNG", "floor: cat sphere", "floor: oiiotool sphere EXR + PNG"),
    ("render DamagedHelmet 1920x1080, EXR + PNG", "floor: cat DamagedHelmet", "floor: oiiotool DamagedHelmet EXR + PNG"),
]
md = sys.argv[2] == "--markdown"
header = ("command", "median ms", "cat of inputs ms", "oiiotool EXR + PNG ms", "shade / oiiotool")
if md:
    print("| " + " | ".join(header) + " |")
    print("|---|" + "---:|" * (len(header) - 1))
else:
    print("%-44s %10s %17s %22s %17s" % header)
for name, cat, oiio in cases:
    row = [name, "%.0f" % median[name], "%.1f" % median[cat] if cat else "—", "%.0f" % median[oiio] if oiio else "—",
           "%.2f" % (median[name] / median[oiio]) if oiio else "—"]
    print(("| " + " | ".join(row) + " |") if md else "%-44s %10s %17s %22s %17s" % tuple(row))
print("(medians of %d runs each, hyperfine %s, this machine; oiiotool reads the render's EXR and writes it as EXR and 8-bit PNG)"
      % (len(results["shade --version"]["times"]), "-N"))
print()
header = ("100k sphere 1920x1080 to EXR, whole process", "shade ms", "llvmpipe ms", "shade / llvmpipe")
if md:
    print("| " + " | ".join(header) + " |")
    print("|---|" + "---:|" * (len(header) - 1))
for lights in ("1 light", "4 lights"):
    a, b = median["sphere EXR, " + lights], median["llvmpipe sphere EXR, " + lights]
    row = ["gl_compat Blinn-Phong per pixel, " + lights, "%.0f" % a, "%.0f" % b, "%.2f" % (a / b)]
    print(("| " + " | ".join(row) + " |") if md else "%-44s %10s %12s %17s" % tuple(row))
PY
