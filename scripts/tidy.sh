#!/usr/bin/env bash
# Runs clang-tidy (.clang-tidy at the root: a small set of bug-finding checks) over the sources of
# the dev build, in parallel; fails on any finding. About 5 minutes for the whole tree on 2 cores.
# Usage: scripts/tidy.sh [FILE...]   (default: every tracked .cpp but the fuzzers, which only the
# fuzz preset compiles, so the dev build has no compile commands for them)
set -uo pipefail
cd "$(dirname "$0")/.."
[[ -f build/dev/compile_commands.json ]] || cmake --preset dev >/dev/null
if (($# > 0)); then
  files=("$@")
else
  mapfile -t files < <(git ls-files '*.cpp' ':!tests/fuzz')
fi
printf '%s\n' "${files[@]}" |
  xargs -P "$(nproc)" -n 4 clang-tidy -p build/dev --quiet 2> >(grep -v -E \
    "warnings? (and [0-9]+ errors? )?generated|^Suppressed|^Use -header-filter|non-user code" >&2)
status=$?
if ((status != 0)); then echo "tidy: findings above"; exit 1; fi
echo "tidy: ${#files[@]} files clean"
