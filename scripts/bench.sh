#!/usr/bin/env bash
# Builds the release preset and runs every benchmark with 5 repetitions, printing medians.
# Usage: scripts/bench.sh [BENCH...]   (default: all of bench/)
# The machine is shared and noisy: compare figures measured side by side in one run.
set -euo pipefail
cd "$(dirname "$0")/.."
benches=("$@")
if ((${#benches[@]} == 0)); then
  benches=(decode_bench)
  [[ -f bench/sensing_bench.cpp ]] && benches+=(sensing_bench)
  [[ -f bench/sim_bench.cpp ]] && benches+=(sim_bench)
fi
scripts/build.sh release "${benches[@]}" >/dev/null
for b in "${benches[@]}"; do
  echo "== $b"
  "build/release/bench/$b" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
    --benchmark_min_time=0.2 2>&1 | grep -E "^(Benchmark|-+$|BM_.*_median)"
done
