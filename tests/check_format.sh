#!/usr/bin/env bash
# Fails, listing the files, when a C++ source of the repository is not laid out as
# .clang-format says. Fix: clang-format -i $(git ls-files --cached --others --exclude-standard '*.cpp' '*.h')
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files --cached --others --exclude-standard '*.cpp' '*.h')
if ((${#files[@]} < 50)); then echo "format: found ${#files[@]} sources: not a git checkout?" >&2; exit 1; fi
bad=$(clang-format --dry-run "${files[@]}" 2>&1 | grep -o '^[^:]*:[0-9]*:[0-9]*: warning' | cut -d: -f1 | sort -u || true)
if [[ -n $bad ]]; then
  echo "format: not laid out as .clang-format says (fix: clang-format -i FILE):" >&2
  echo "$bad" >&2
  exit 1
fi
echo "format: ${#files[@]} sources as .clang-format lays them out ($(clang-format --version))"
