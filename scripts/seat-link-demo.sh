#!/usr/bin/env bash
# The serial link demo: a simulated seat board pair streams over a
# pseudo-terminal to `seat-link dump`, first in the framed binary protocol v1 at 25 Hz, then in
# the thesis's text protocol at the sketch's 2400 baud (where one frame takes about 2 s).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/dev
link=$(mktemp -u /tmp/seat-demo-XXXXXX)
sim_pid=""
cleanup() { [[ -n $sim_pid ]] && kill "$sim_pid" 2>/dev/null && wait "$sim_pid" 2>/dev/null; rm -f "$link"; }
trap cleanup EXIT

run() {  # protocol frames
  "$bin/sim/seat-board-sim" --protocol "$1" --pty-link "$link" --rate 25 &
  sim_pid=$!
  for _ in $(seq 100); do [[ -e $link ]] && break; sleep 0.05; done
  echo "== seat-link dump --device $link --protocol $1 --frames $2"
  "$bin/firmware-bridge/seat-link" dump --device "$link" --protocol "$1" --frames "$2"
  kill "$sim_pid"; wait "$sim_pid" 2>/dev/null || true; sim_pid=""
}

run v1 3
"$bin/sim/seat-board-sim" --protocol v1 --pty-link "$link" --rate 25 >/dev/null &
sim_pid=$!
for _ in $(seq 100); do [[ -e $link ]] && break; sleep 0.05; done
echo "== seat-link send --device $link --protocol v1 inflate"
"$bin/firmware-bridge/seat-link" send --device "$link" --protocol v1 inflate
kill "$sim_pid"; wait "$sim_pid" 2>/dev/null || true; sim_pid=""
run thesis 1
