#!/usr/bin/env bash
# Batch rendering measured in one run (ratios, so machine noise falls on both sides):
#  1. 200 small jobs: `shade batch` against a shell loop of `shade render` calls;
#  2. the same 200 jobs run side by side (--jobs 2, one thread each) against one at a
#     time on every thread (--jobs 1): what run_batch's size rule chooses for small jobs;
#  3. 4 large jobs, the same two ways;
#  4. one large job inside `shade batch` and as a plain `shade render`.
# Usage: bash scripts/bench/batch_bench.sh [build/bin/shade]
set -euo pipefail
cd "$(dirname "$0")/../.."
shade=$(realpath "${1:-build/bin/shade}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
root=$(pwd)
box="$root/examples/models/Box/glTF/Box.gltf"
duck="$root/examples/models/Duck/glTF-Binary/Duck.glb"
printf 'image: {width: 160, height: 120}\n' > "$work/small.yaml"
printf 'image: {width: 1920, height: 1080, samples: 4}\n' > "$work/large.yaml"
{
  echo "output_dir: out"
  echo "jobs:"
  for i in $(seq 1 200); do
    echo "  - {name: j$i, scene: $box, config: small.yaml, set: {exposure: $(printf '0.%03d' "$i")}}"
  done
} > "$work/small-jobs.yaml"
{
  echo "output_dir: out"
  echo "jobs:"
  for i in 1 2 3 4; do echo "  - {name: big$i, scene: $duck, config: large.yaml, set: {exposure: 0.$i}}"; done
} > "$work/large-jobs.yaml"
printf 'output_dir: out\njobs: [{name: big, scene: %s, config: large.yaml}]\n' "$duck" > "$work/one-large.yaml"

now() { date +%s.%N; }
seconds() { echo "$2 - $1" | bc -l; }
time_of() {  # time_of COMMAND...: wall seconds
  local t0 t1
  t0=$(now); "$@" > /dev/null; t1=$(now)
  seconds "$t0" "$t1"
}
cd "$work"
loop() {
  for i in $(seq 1 200); do
    "$shade" render -q "$box" -c small.yaml --exposure "$(printf '0.%03d' "$i")" -o "loop/j$i.exr" --display "loop/j$i.png"
  done
}
t_loop=$(time_of loop)
t_batch=$(time_of "$shade" batch -q small-jobs.yaml)
t_small_tiles=$(time_of "$shade" batch -q --jobs 1 small-jobs.yaml)
t_small_jobs=$(time_of "$shade" batch -q --jobs 2 small-jobs.yaml)
t_large_tiles=$(time_of "$shade" batch -q --jobs 1 large-jobs.yaml)
t_large_jobs=$(time_of "$shade" batch -q --jobs 2 large-jobs.yaml)
t_render=$(time_of "$shade" render -q "$duck" -c large.yaml -o single/big.exr --display single/big.png)
t_inside=$(time_of "$shade" batch -q one-large.yaml)

r() { printf '%.2f' "$(echo "$1 / $2" | bc -l)"; }
echo "| measurement | seconds | ratio |"
echo "|---|---:|---:|"
echo "| 200 small jobs (160x120, Box): shell loop of shade render / shade batch | $(printf '%.1f / %.1f' "$t_loop" "$t_batch") | $(r "$t_loop" "$t_batch")x faster in batch |"
echo "| 200 small jobs: one at a time on 2 threads / side by side on 1 thread each | $(printf '%.1f / %.1f' "$t_small_tiles" "$t_small_jobs") | $(r "$t_small_tiles" "$t_small_jobs") |"
echo "| 4 large jobs (1920x1080, 4 spp, Duck): one at a time on 2 threads / side by side | $(printf '%.1f / %.1f' "$t_large_tiles" "$t_large_jobs") | $(r "$t_large_tiles" "$t_large_jobs") |"
echo "| 1 large job: inside shade batch / plain shade render | $(printf '%.2f / %.2f' "$t_inside" "$t_render") | $(r "$t_inside" "$t_render") |"
