#!/usr/bin/env bash
# The second command of the README, and what CI runs (.ci/run). Installs what a fresh machine
# lacks, then:
#   1. checks that the C++ sources are clang-formatted;
#   2. builds everything with gcc, warnings as errors (preset dev), and runs the unit, dds and
#      cabin suites there (the cabin's timing checks want an optimized build);
#   3. builds with clang under AddressSanitizer + UBSan (preset asan) and runs the unit and
#      integration suites, then each libFuzzer target for a fixed budget of inputs;
#   4. builds the threaded suites under ThreadSanitizer (preset tsan) and runs them.
# Usage: scripts/test.sh            the whole suite (about 30 minutes on 2 cores; CONTRIBUTING.md)
#        scripts/test.sh --quick    dev build of the unit suite and its run (a few minutes)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh

jobs=$(nproc)
started=$SECONDS
stage() { echo "== $1 (at $(((SECONDS - started) / 60)) min $(((SECONDS - started) % 60)) s)"; }
run_ctest() {  # preset, label regex
  ctest --test-dir "build/$1" --output-on-failure -j "$jobs" --timeout 300 -L "$2"
}

if [[ ${1:-} == --quick ]]; then
  stage "build (dev): the unit suite"
  scripts/build.sh dev tests-unit
  stage "unit tests"
  run_ctest dev '^unit$'
  stage "done"
  exit 0
fi

# Sanitizer reports fail the test that triggers them; child processes inherit these.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1

stage "format"
scripts/check-format.sh
stage "build (dev: gcc, warnings as errors)"
scripts/build.sh dev
stage "tests (dev): unit, dds, cabin"
run_ctest dev '^(unit|dds|cabin)$'
stage "build (asan: clang, AddressSanitizer + UBSan)"
scripts/build.sh asan tests-unit tests-integration tests-fuzz
stage "tests (asan): unit, integration"
run_ctest asan '^(unit|integration)$'
stage "fuzzers (asan, fixed budget)"
ctest --test-dir build/asan --output-on-failure -L '^fuzz$' --timeout 600
stage "build (tsan: clang, ThreadSanitizer): the threaded suites"
scripts/build.sh tsan tests-threaded
stage "tests (tsan): threaded"
run_ctest tsan '^threaded$'
stage "done"
