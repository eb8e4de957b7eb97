#!/usr/bin/env bash
# Two or more builds' textured kernels, interleaved: `shade_bench --textured` on a model
# (DamagedHelmet by default) RUNS times for each binary in turn, then each binary's
# medians of the textured and untextured ns per sample and of their ratio, with the
# ratio's range. The VM's speed drifts by more than a change is worth; interleaving
# shares the drift. A benchmark, not a test.
# Usage: bash scripts/bench/textured_ab.sh BENCH... (e.g. /tmp/old/shade_bench build/bin/shade_bench)
#        RUNS=N (default 6), MODEL=PATH
set -euo pipefail
cd "$(dirname "$0")/../.."
(($# >= 1)) || { echo "usage: $0 SHADE_BENCH..." >&2; exit 2; }
model=${MODEL:-examples/models/DamagedHelmet/glTF/DamagedHelmet.gltf}
for ((i = 0; i < ${RUNS:-6}; ++i)); do
  for bench in "$@"; do
    "$bench" --textured "$model" | tail -3 |
      awk -v b="$bench" 'NR == 1 {t = $(NF-1)} NR == 2 {u = $(NF-1)} NR == 3 {print b, t, u, $NF}'
  done
done | /usr/bin/python3 -c '
import collections, statistics, sys
runs = collections.defaultdict(list)
for line in sys.stdin:
    bench, *values = line.split()
    runs[bench].append([float(v) for v in values])
print("| build | textured ns | untextured ns | ratio | ratio range |")
print("|---|---:|---:|---:|---:|")
for bench, v in runs.items():
    med = [statistics.median(x[i] for x in v) for i in range(3)]
    print("| %s | %.1f | %.1f | %.2f | %.2f-%.2f |" % (bench, *med, min(x[2] for x in v), max(x[2] for x in v)))'
