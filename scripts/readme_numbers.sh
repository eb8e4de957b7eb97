#!/usr/bin/env bash
# Regenerates the numbers of the tables of the README and docs/. Each table is preceded
# by a comment `<!-- numbers: COMMAND -->` naming the command that made it
# (tests/readme_commands.py checks that every table has one); this runs those commands
# in the pages' order and prints each one's output under the table's line, to copy into
# the page. `none`
# marks a table of definitions. The benchmarks take minutes: --list prints the commands.
# Usage: bash scripts/readme_numbers.sh [--list] [PATTERN]   (PATTERN: only commands matching it)
set -euo pipefail
cd "$(dirname "$0")/.."
list=0
[[ ${1:-} == --list ]] && { list=1; shift; }
pattern=${1:-}
[[ $list -eq 1 ]] || bash scripts/build.sh > /dev/null  # every target: the benchmarks too
declare -A done_commands=()
while IFS= read -r entry; do
  file=${entry%%:*}
  entry=${entry#*:}
  line=${entry%%:*}
  command=$(sed -E 's/^[0-9]+:<!-- numbers: (.*) -->$/\1/' <<< "$entry")
  [[ $command == none* ]] && continue
  [[ -z $pattern || $command == *"$pattern"* ]] || continue
  echo "== $file:$line: $command"
  [[ $list -eq 1 ]] && continue
  key=${command%%  #*}
  if [[ -n ${done_commands[$key]:-} ]]; then
    echo "(the output above, ${done_commands[$key]})"
    continue
  fi
  done_commands[$key]=$file:$line
  bash -c "$command" || echo "(exit $?)"
done < <(grep -Hn '^<!-- numbers: .* -->$' README.md docs/*.md)
