#!/usr/bin/env bash
# The second command of the README, and what CI runs (.ci/run). Installs what a fresh machine
# lacks, then:
#   1. checks that the C++ sources are clang-formatted;
#   2. builds everything with gcc under AddressSanitizer + UBSan, warnings as errors (preset asan),
#      and runs every suite there: unit, integration, dds, the simulated cabin, security, hosts,
#      fleet (a real PostgreSQL per test), the Debian packages made from that tree (packaging),
#      and cabin-panel's page in headless chromium (panel);
#   3. builds the libFuzzer targets with clang (preset fuzz) and runs each for a fixed budget;
#   4. builds the threaded suites under ThreadSanitizer (preset tsan) and runs them.
# Usage: scripts/test.sh            the whole suite (CONTRIBUTING.md says how long it takes)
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
# tests/sanitizers/ lists what is not ours to fix (libraries built without the sanitizers).
# new_delete_type_mismatch=0: Debian's Fast DDS 2.9 frees each RTPSReader with a sized delete of
# the wrong size (RTPSReader::~RTPSReader, at every participant's removal); a bug in that library,
# not in this project, which would otherwise fail every test that closes a DDS participant.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:strict_string_checks=1:new_delete_type_mismatch=0
export LSAN_OPTIONS=suppressions=$PWD/tests/sanitizers/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/tests/sanitizers/tsan.supp

stage "format"
scripts/check-format.sh
stage "build (asan: gcc, AddressSanitizer + UBSan, warnings as errors)"
scripts/build.sh asan tests-unit tests-integration tests-dds tests-cabin tests-security tests-hosts \
  tests-fleet tests-packaging tests-panel
stage "tests (asan): unit, integration, dds, cabin, security, hosts, fleet, packaging, panel"
run_ctest asan '^(unit|integration|dds|cabin|security|hosts|fleet|packaging|panel)$'
stage "build (fuzz: clang, libFuzzer)"
scripts/build.sh fuzz tests-fuzz
stage "fuzzers (fixed budget)"
ctest --test-dir build/fuzz --output-on-failure -L '^fuzz$' --timeout 600
stage "build (tsan: clang, ThreadSanitizer): the threaded suites"
scripts/build.sh tsan tests-threaded
stage "tests (tsan): threaded"
while read -r suite; do
  [[ -n $suite ]] || continue
  echo "-- $suite"
  timeout 600 "$suite" --gtest_brief=1
done <build/tsan/threaded-tests.txt
stage "done"
