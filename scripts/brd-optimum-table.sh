#!/usr/bin/env bash
# Where inflating the air-springs gives BRD% an optimum with a rise after it, per passenger,
# recline and posture (docs/simulator.md, "Inflating the air-springs"): the simulator's true map,
# both air-springs at 0..6 kPa in 0.25 kPa steps, seed 1.
# Usage: scripts/brd-optimum-table.sh [PATH/TO/seat-lab [SIMULATE-OPTIONS...]]
#   (default: build/dev/lab/seat-lab; e.g. --air-spring-height-mm 50 for the taller what-if)
set -euo pipefail
cd "$(dirname "$0")/.."
lab=${1:-build/dev/lab/seat-lab}
shift || true
[[ -x $lab ]] || { echo "brd-optimum-table: no seat-lab at $lab (build it first)" >&2; exit 1; }
echo "| passenger | posture | recline | BRD% empty | lowest BRD% | at | highest BRD% after it | rises past the optimum (> 20 %) |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- |"
for posture in upright slouched; do
  for recline in 90 100 110 120; do
    for p in f05 m50 m95; do
      "$lab" simulate --passenger "$p" --recline "$recline" --posture "$posture" --seed 1 \
        --sweep-kpa 0:6:0.25 "$@" | awk -v p="$p" -v post="$posture" -v r="$recline" '
        BEGIN { n = 0 }
        /^#/ { next }
        { kpa[n] = $1; brd[n] = $2; n++ }
        END {
          best = 0
          for (i = 1; i < n; i++) if (brd[i] < brd[best]) best = i
          after = brd[best]
          for (i = best; i < n; i++) if (brd[i] > after) after = brd[i]
          printf "| %s | %s | %s | %.1f | %.1f | %.2f kPa | %.1f | %s |\n", p, post, r, brd[0],
                 brd[best], kpa[best], after, (after > 1.2 * brd[best] ? "yes" : "no")
        }'
    done
  done
done
