#!/usr/bin/env bash
# Builds the test suite with AddressSanitizer + UndefinedBehaviorSanitizer in
# build-asan/ and runs it: any memory error or undefined behaviour fails a test.
# Usage: bash scripts/sanitize.sh
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ ! -f build-asan/CMakeCache.txt ]]; then
  # -O1 (set by SHADE_SANITIZE): sanitizer builds are for finding errors, and compile twice as fast.
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=None -DSHADE_SANITIZE=ON -DSHADE_BUILD_BENCH=OFF > /dev/null
fi
cmake --build build-asan -j2
cd build-asan
# Leaks are not checked: the image and colour libraries keep caches alive until exit.
ASAN_OPTIONS=detect_leaks=0:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 ctest --output-on-failure -j2
