#!/usr/bin/env bash
# Fails when a tracked C++ file differs from what clang-format (.clang-format at the root) makes of
# it, and names the files. Usage: scripts/check-format.sh [--fix]   (--fix rewrites them)
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h')
if [[ ${1:-} == --fix ]]; then
  clang-format -i "${files[@]}"
  exit 0
fi
# One clang-format per batch of files, in parallel; each names the files it would change.
mapfile -t bad < <(printf '%s\n' "${files[@]}" |
  xargs -P "$(nproc)" -n 40 clang-format --dry-run 2>&1 | sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: warning:.*/\1/p' |
  sort -u)
if ((${#bad[@]} > 0)); then
  echo "check-format: ${#bad[@]} file(s) not clang-formatted (scripts/check-format.sh --fix):"
  printf '  %s\n' "${bad[@]}"
  exit 1
fi
echo "check-format: ${#files[@]} files clean"
