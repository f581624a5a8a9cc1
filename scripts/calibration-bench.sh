#!/usr/bin/env bash
# Cross-validated accuracy of the grid-mat calibration methods on the willowec velostat mat's
# 35 uniform-load grids (docs/benchmarks.md "Grid-mat calibration"): builds seat-lab (dev) and
# runs `seat-lab calibrate` with leave-one-load-out cross-validation over the three methods.
# Usage: scripts/calibration-bench.sh [DATASET_DIR] [--json]
#   DATASET_DIR defaults to ../shared/datasets/willowec-velostat-calibration beside the clone.
#
# The data's care: each file's load is the number in its name ("matreading_0.0281018814pa.csv").
# That number is not a pressure in Pa: the mat's own tools computed it as the mat's uniform
# pressure times (cell area 0.25 cm^2 / mat area 1568 cm^2), so pressure in kPa = number x 6.272.
# The counts never pass 207 (the mat's front end clips there), so 206 is taken as saturation.
set -euo pipefail
cd "$(dirname "$0")/.."
data=../shared/datasets/willowec-velostat-calibration
if (($# > 0)) && [[ $1 != --* ]]; then
  data=$1
  shift
fi
[[ -d $data ]] || { echo "calibration-bench: no dataset at $data" >&2; exit 2; }
cmake --preset dev >/dev/null
cmake --build build/dev -j1 --target seat-lab >/dev/null
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
build/dev/lab/seat-lab calibrate "$data"/*.csv --layout matrix \
  --loads-from-name '_([0-9.]+)pa\.csv$' --load-scale 6.272 --unit kPa \
  --saturation-counts 206 --out "$out/willowec.json" "$@"
