#!/usr/bin/env bash
# The main job on its embedded default: a simulated 30-seat cabin flies a compressed flight
# (boarding, taxi, take-off, climb, cruise with ALAS and a turbulence lockout, descent, landing,
# deboarding) with the hub, 30 seat agents and 30 simulated board pairs as separate processes on
# pseudo-terminals and loopback DDS, then prints its report (docs/cabin-sim.md). About 3 minutes.
# Extra arguments go to cabin-sim (e.g. --seats 6 --json).
set -euo pipefail
cd "$(dirname "$0")/.."
exec build/dev/cabin-sim/cabin-sim "$@"
