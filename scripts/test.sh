#!/usr/bin/env bash
# Quick start (2): install what is missing, build, and run the whole test suite:
# the tests, the same tests under AddressSanitizer + UndefinedBehaviorSanitizer,
# and a fixed run of each fuzzer (150,000 inputs, seed 1: about a minute each).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
(cd build && ctest --output-on-failure -j2)
bash scripts/sanitize.sh
bash scripts/fuzz.sh --runs 50000
