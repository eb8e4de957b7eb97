#!/usr/bin/env bash
# Configures (once) and builds shade in build/ as a Release build with -j2: every
# target, or only those named (bash scripts/build.sh shade shade_tests).
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ ! -f build/CMakeCache.txt ]]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
fi
# Paths below the repository are hashed relative to it: a fresh clone reuses the cache.
export CCACHE_BASEDIR="$PWD"
cmake --build build -j2 ${1:+--target "$@"}
