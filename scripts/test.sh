#!/usr/bin/env bash
# Second command of the README, and what CI runs: installs what a fresh machine lacks, builds with
# warnings as errors, runs every GoogleTest suite under ctest, then builds the libFuzzer targets
# with clang and runs each for a fixed budget of inputs.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh

echo "== build (dev: warnings as errors)"
scripts/build.sh dev
echo "== tests"
ctest --test-dir build/dev --output-on-failure -j "$(nproc)" --timeout 300

echo "== fuzzers (clang, fixed budget)"
scripts/build.sh fuzz thesis_decoder_fuzz v1_decoder_fuzz
ctest --test-dir build/fuzz --output-on-failure -L fuzz --timeout 600
