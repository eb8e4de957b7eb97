#!/usr/bin/env bash
# Quick start (2): install what is missing, build, and run the whole test suite:
# the tests, the farm examples on a one-node Slurm cluster and under GNU parallel,
# the same tests under AddressSanitizer + UndefinedBehaviorSanitizer, and a fixed run
# of each fuzzer (30,000 inputs, seed 1: under a minute each).
# Only what the tests run is built (the benchmarks are not tests).
set -euo pipefail
cd "$(dirname "$0")/.."
# Each phase says how long it took, so a slow test command shows where its time went.
phase_start=$SECONDS
phase_done() { echo "test: $1 took $((SECONDS - phase_start)) s (total $SECONDS s)"; phase_start=$SECONDS; }
bash scripts/setup.sh
phase_done setup
bash scripts/build.sh shade shade_tests
phase_done "release build"
(cd build && ctest --output-on-failure -j2)
phase_done "release suite"
# The farm test spends much of its minute waiting on Slurm's scheduler, so it runs
# beside the sanitized build (on a cold clone that build took 44 s longer with it; the
# test alone takes 67 s). Its report follows the sanitized suite's.
farm_log=$(mktemp)
bash scripts/farm_test.sh > "$farm_log" 2>&1 &
farm_pid=$!
trap 'kill $farm_pid 2> /dev/null || true; wait $farm_pid 2> /dev/null || true; rm -f "$farm_log"' EXIT
bash scripts/sanitize.sh
phase_done "sanitized build and suite"
farm_rc=0
wait $farm_pid || farm_rc=$?
cat "$farm_log"
[[ $farm_rc -eq 0 ]] || { echo "test: scripts/farm_test.sh failed (exit $farm_rc)" >&2; exit 1; }
phase_done "farm (the rest of its wait)"
bash scripts/fuzz.sh --runs 30000
phase_done fuzzing
