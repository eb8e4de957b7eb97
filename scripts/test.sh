#!/usr/bin/env bash
# Quick start (2): install what is missing, build, and run the whole test suite:
# the tests, the same tests under AddressSanitizer + UndefinedBehaviorSanitizer,
# and a fixed run of each fuzzer (50,000 inputs, seed 1: under a minute each).
# Only what the tests run is built (the benchmarks are not tests).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh shade shade_tests
(cd build && ctest --output-on-failure -j2)
bash scripts/sanitize.sh
bash scripts/fuzz.sh --runs 50000
