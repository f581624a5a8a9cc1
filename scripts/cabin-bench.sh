#!/usr/bin/env bash
# The cabin's system benchmark (docs/cabin-sim.md "System benchmark"), in one go: how long a
# lockout takes to reach every seat, against what the transport alone costs. The raw Fast DDS
# fan-out of one sample to N reader processes (the floor), then the simulated cabin of N seats on
# config/cabin-scenarios/lockout-bench.scn (100 lockout toggles, then a rapid decompression), then
# the fan-out again, the same cabin without DDS Security (--insecure: what security costs), and
# once more while a second cabin cruises beside it
# (config/cabin-scenarios/cabin-load.scn: the floor under the cabin's own load on this machine);
# a table of medians and tails side by side.
# The hub and the seat agents run SCHED_FIFO at priority 10, as on board (docs/cabin-sim.md,
# "Scheduling"), and so do the fan-out's processes; the same cabin at normal priority runs too,
# for comparison. Where SCHED_FIFO is refused (no CAP_SYS_NICE) everything runs at normal
# priority and the table says so.
# Usage: scripts/cabin-bench.sh [SEATS]   (default 30). Release build.
#        CABIN_BENCH_RT_PRIORITY=0 scripts/cabin-bench.sh   (all at normal priority)
set -euo pipefail
cd "$(dirname "$0")/.."
seats=${1:-30}
out=${CABIN_BENCH_OUT:-/tmp/cabin-bench-$$}
rt=${CABIN_BENCH_RT_PRIORITY:-10}
mkdir -p "$out"
scripts/build.sh release cabin-sim cabin-hub seat-agent seat-board-sim dds-fanout-bench >/dev/null
bin=build/release
if [ "$rt" -gt 0 ] && ! chrt -f "$rt" true 2>/dev/null; then
  echo "SCHED_FIFO refused here (needs CAP_SYS_NICE): everything runs at normal priority"
  rt=0
fi
fanout() {
  local report=$1
  shift
  local run=()
  [ "$rt" -gt 0 ] && run=(chrt -f "$rt")
  "${run[@]}" "$bin/proto/dds-fanout-bench" --readers "$seats" --rounds 100 --warmup 10 \
    --gap-ms 20 --profiles proto/config/cabin-dds.xml "$@" >"$report"
}
echo "== raw Fast DDS fan-out, 1 writer -> $seats reader processes (before; SCHED_FIFO $rt)"
fanout "$out/fanout-before.json"
echo "== cabin-sim, $seats seats, lockout-bench.scn, --realtime-priority $rt"
"$bin/cabin-sim/cabin-sim" --seats "$seats" --scenario config/cabin-scenarios/lockout-bench.scn \
  --realtime-priority "$rt" --quiet --report "$out/cabin.json" >"$out/cabin.txt" || true
echo "== raw Fast DDS fan-out (after)"
fanout "$out/fanout-after.json"
echo "== the same cabin without DDS Security (--insecure), --realtime-priority $rt"
"$bin/cabin-sim/cabin-sim" --seats "$seats" --scenario config/cabin-scenarios/lockout-bench.scn \
  --realtime-priority "$rt" --insecure --quiet --report "$out/cabin-insecure.json" \
  >"$out/cabin-insecure.txt" || true
echo "== the same cabin at normal priority (for comparison)"
"$bin/cabin-sim/cabin-sim" --seats "$seats" --scenario config/cabin-scenarios/lockout-bench.scn \
  --quiet --report "$out/cabin-normal.json" >"$out/cabin-normal.txt" || true
echo "== raw Fast DDS fan-out beside a cruising $seats-seat cabin (cabin-load.scn)"
"$bin/cabin-sim/cabin-sim" --seats "$seats" --scenario config/cabin-scenarios/cabin-load.scn \
  --realtime-priority "$rt" --quiet --domain 170 --report "$out/cabin-load.json" \
  >"$out/cabin-load.txt" 2>&1 &
load_pid=$!
sleep 35  # start-up and climb; the cruise lasts about 30 s
fanout "$out/fanout-loaded.json" --domain 171
wait "$load_pid" || true

jq -r -n --slurpfile c "$out/cabin.json" --slurpfile i "$out/cabin-insecure.json" '
  def f: if . == null then "-" else (. * 10 | round / 10 | tostring) end;
  def ratio($a; $b): if $a == null or $b == null or $b == 0 then "-" else (($a / $b) * 100 | round / 100 | tostring) + "x" end;
  ($c[0].benchmark.all_seats_ack_ms) as $s | ($i[0].benchmark.all_seats_ack_ms) as $n |
  ($c[0].resources.agent) as $sa | ($i[0].resources.agent) as $na |
  "",
  "| what DDS Security costs, \($c[0].seats) seats, same run | secured (\($c[0].security)) | --insecure | ratio |",
  "| --- | --- | --- | --- |",
  "| lockout acknowledged by every seat, p50 ms | \($s.p50|f) | \($n.p50|f) | \(ratio($s.p50; $n.p50)) |",
  "| lockout acknowledged by every seat, p99 ms | \($s.p99|f) | \($n.p99|f) | \(ratio($s.p99; $n.p99)) |",
  "| seat agent PSS, median MB (max) | \($sa.pss_mb.p50|f) (\($sa.pss_mb.max|f)) | \($na.pss_mb.p50|f) (\($na.pss_mb.max|f)) | \(ratio($sa.pss_mb.p50; $na.pss_mb.p50)) |",
  "| seat agent CPU, median % of one core | \($sa.cpu_pct.p50|f) | \($na.cpu_pct.p50|f) | \(ratio($sa.cpu_pct.p50; $na.cpu_pct.p50)) |",
  "| every seat heard by the hub after start, s | \($c[0].startup_s|f) | \($i[0].startup_s|f) | \(ratio($c[0].startup_s; $i[0].startup_s)) |"
'
jq -r -n --slurpfile b "$out/fanout-before.json" --slurpfile c "$out/cabin.json" \
  --slurpfile a "$out/fanout-after.json" --slurpfile l "$out/fanout-loaded.json" \
  --slurpfile n "$out/cabin-normal.json" '
  def f: if . == null then "-" else (. * 10 | round / 10 | tostring) end;
  ($c[0].benchmark.all_seats_ack_ms) as $ack |
  ([$b[0].latency_ms.p99, $a[0].latency_ms.p99] | max) as $floor99 |
  "",
  "| lockout broadcast, all \($c[0].seats) seats | p50 ms | p99 ms | max ms | n |",
  "| --- | --- | --- | --- | --- |",
  "| raw Fast DDS fan-out (before) | \($b[0].latency_ms.p50|f) | \($b[0].latency_ms.p99|f) | \($b[0].latency_ms.max|f) | \($b[0].completed) |",
  "| cabin: every seat acknowledged | \($ack.p50|f) | \($ack.p99|f) | \($ack.max|f) | \($ack.count) |",
  "| ... lockout on | \($c[0].benchmark.lockout_on_ack_ms.p50|f) | \($c[0].benchmark.lockout_on_ack_ms.p99|f) | \($c[0].benchmark.lockout_on_ack_ms.max|f) | \($c[0].benchmark.lockout_on_ack_ms.count) |",
  "| ... lockout off | \($c[0].benchmark.lockout_off_ack_ms.p50|f) | \($c[0].benchmark.lockout_off_ack_ms.p99|f) | \($c[0].benchmark.lockout_off_ack_ms.max|f) | \($c[0].benchmark.lockout_off_ack_ms.count) |",
  ($n[0].benchmark.all_seats_ack_ms) as $nack |
  "| the same cabin at normal priority | \($nack.p50|f) | \($nack.p99|f) | \($nack.max|f) | \($nack.count) |",
  "| raw Fast DDS fan-out (after) | \($a[0].latency_ms.p50|f) | \($a[0].latency_ms.p99|f) | \($a[0].latency_ms.max|f) | \($a[0].completed) |",
  "| raw Fast DDS fan-out beside a cruising cabin | \($l[0].latency_ms.p50|f) | \($l[0].latency_ms.p99|f) | \($l[0].latency_ms.max|f) | \($l[0].completed) |",
  "",
  ($c[0].benchmark.ack_path_ms) as $path |
  "| where one acknowledgement goes (each seat\u0027s log) | p50 ms | p99 ms | max ms | n |",
  "| --- | --- | --- | --- | --- |",
  "| slowest seat: hub write to seat | \($path.slowest_seat.hub_to_seat.p50|f) | \($path.slowest_seat.hub_to_seat.p99|f) | \($path.slowest_seat.hub_to_seat.max|f) | \($path.slowest_seat.hub_to_seat.count) |",
  "| slowest seat: in the seat | \($path.slowest_seat.in_seat.p50|f) | \($path.slowest_seat.in_seat.p99|f) | \($path.slowest_seat.in_seat.max|f) | \($path.slowest_seat.in_seat.count) |",
  "| slowest seat: ... of which waiting for its loop | \($path.slowest_seat.in_seat_handoff.p50|f) | \($path.slowest_seat.in_seat_handoff.p99|f) | \($path.slowest_seat.in_seat_handoff.max|f) | \($path.slowest_seat.in_seat_handoff.count) |",
  "| slowest seat: seat to hub | \($path.slowest_seat.seat_to_hub.p50|f) | \($path.slowest_seat.seat_to_hub.p99|f) | \($path.slowest_seat.seat_to_hub.max|f) | \($path.slowest_seat.seat_to_hub.count) |",
  "| every seat: hub write to seat | \($path.per_seat.hub_to_seat.p50|f) | \($path.per_seat.hub_to_seat.p99|f) | \($path.per_seat.hub_to_seat.max|f) | \($path.per_seat.hub_to_seat.count) |",
  "| every seat: in the seat | \($path.per_seat.in_seat.p50|f) | \($path.per_seat.in_seat.p99|f) | \($path.per_seat.in_seat.max|f) | \($path.per_seat.in_seat.count) |",
  "| every seat: ... of which waiting for its loop | \($path.per_seat.in_seat_handoff.p50|f) | \($path.per_seat.in_seat_handoff.p99|f) | \($path.per_seat.in_seat_handoff.max|f) | \($path.per_seat.in_seat_handoff.count) |",
  "| every seat: seat to hub | \($path.per_seat.seat_to_hub.p50|f) | \($path.per_seat.seat_to_hub.p99|f) | \($path.per_seat.seat_to_hub.max|f) | \($path.per_seat.seat_to_hub.count) |",
  "",
  "| CPU around a toggle (median ms in the window) | SCHED_FIFO: toggle | quiet | normal priority: toggle | quiet |",
  "| --- | --- | --- | --- | --- |",
  ($c[0].benchmark.cpu_per_toggle_ms) as $u | ($n[0].benchmark.cpu_per_toggle_ms) as $nu |
  def row($k; $name): "| \($name) | \($u[$k].toggle.p50|f) | \($u[$k].quiet.p50|f) | \($nu[$k].toggle.p50|f) | \($nu[$k].quiet.p50|f) |";
  "| the window: request until cabin-sim saw every seat acknowledge | \($u.window.p50|f) | | \($nu.window.p50|f) | |",
  row("agents_loop"; "seat agents, control loops"),
  row("agents_dds"; "seat agents, Fast DDS threads"),
  row("hub_loop"; "hub, loop"),
  row("hub_dds"; "hub, Fast DDS threads"),
  row("boards"; "board simulators"),
  row("cabin_sim"; "cabin-sim"),
  row("all"; "all of it"),
  "| ... as a share of the machine\u0027s \($u.cores) cores (%) | \($u.busy_pct_of_all_cores.toggle.p50|f) | \($u.busy_pct_of_all_cores.quiet.p50|f) | \($nu.busy_pct_of_all_cores.toggle.p50|f) | \($nu.busy_pct_of_all_cores.quiet.p50|f) |",
  "| raw fan-out: one round, writer and readers (before / after) | \($b[0].cpu_per_round_ms.p50|f) / \($a[0].cpu_per_round_ms.p50|f) | | | |",
  "a toggle costs the cabin \(($u.all.toggle.p50 - $u.all.quiet.p50)|f) ms of CPU above its quiet, \((($u.all.toggle.p50 - $u.all.quiet.p50) / ([$b[0].cpu_per_round_ms.p50, $a[0].cpu_per_round_ms.p50] | max))|f)x a raw fan-out round",
  "",
  "| where a vent goes (seats that vented after their crossing) | p50 ms | p99 ms | max ms | n |",
  "| --- | --- | --- | --- | --- |",
  ($c[0].vent_path_ms) as $v | ($n[0].vent_path_ms) as $nv |
  "| crossing to the frame read by the agent | \($v.crossing_to_frame.p50|f) | \($v.crossing_to_frame.p99|f) | \($v.crossing_to_frame.max|f) | \($v.crossing_to_frame.count) |",
  "| in the agent (decided, handed to the port) | \($v.in_agent.p50|f) | \($v.in_agent.p99|f) | \($v.in_agent.max|f) | \($v.in_agent.count) |",
  "| command to the board (line, board applies) | \($v.command_to_board.p50|f) | \($v.command_to_board.p99|f) | \($v.command_to_board.max|f) | \($v.command_to_board.count) |",
  "| normal priority: crossing to the frame | \($nv.crossing_to_frame.p50|f) | \($nv.crossing_to_frame.p99|f) | \($nv.crossing_to_frame.max|f) | \($nv.crossing_to_frame.count) |",
  "| normal priority: in the agent | \($nv.in_agent.p50|f) | \($nv.in_agent.p99|f) | \($nv.in_agent.max|f) | \($nv.in_agent.count) |",
  "| normal priority: command to the board | \($nv.command_to_board.p50|f) | \($nv.command_to_board.p99|f) | \($nv.command_to_board.max|f) | \($nv.command_to_board.count) |",
  "",
  ($c[0].resources.scheduling) as $sch |
  "scheduling: hub SCHED_FIFO \($sch.hub_fifo_priority // 0), \($sch.agents_fifo) of \($sch.agents) agents SCHED_FIFO \($sch.realtime_priority_requested), \($sch.board_simulators_fifo) of \($sch.board_simulators) board simulators SCHED_FIFO (one above); the fan-out at the same priority",
  "cabin p99 / raw fan-out p99 (the larger of before and after): \(($ack.p99 / $floor99)|f)x",
  "cabin p99 / raw fan-out p99 (the smaller of before and after): \(($ack.p99 / ([$b[0].latency_ms.p99, $a[0].latency_ms.p99] | min))|f)x",
  "the same cabin at normal priority, p99 / raw fan-out p99 (the larger): \(($nack.p99 / $floor99)|f)x",
  "cabin p99 / raw fan-out p99 beside a cruising cabin: \(($ack.p99 / $l[0].latency_ms.p99)|f)x",
  "decompression: every seat vented \($c[0].vent_ms.p50|f) ms (p50), \($c[0].vent_ms.max|f) ms (max) after its cabin pressure crossed 55.2 kPa (\($c[0].vent_ms.seats) seats); at normal priority \($n[0].vent_ms.p50|f) / \($n[0].vent_ms.max|f) ms",
  "frames: \($c[0].frames.sent) sent, \($c[0].frames.sent_since_agents_answered) since the agents answered, \($c[0].frames.processed) processed, \($c[0].frames.dropped) dropped, \($c[0].frames.sequence_gaps) sequence gaps",
  "per agent (median of \($c[0].resources.agent.pss_mb.count)): CPU \($c[0].resources.agent.cpu_pct.p50|f) % of one core, RSS \($c[0].resources.agent.rss_mb.p50|f) MB, PSS \($c[0].resources.agent.pss_mb.p50|f) MB (max \($c[0].resources.agent.pss_mb.max|f))",
  "hub: CPU \($c[0].resources.hub.cpu_pct|f) %, RSS \($c[0].resources.hub.rss_mb|f) MB, PSS \($c[0].resources.hub.pss_mb|f) MB",
  "cabin (hub + agents) at \($c[0].seats) seats, 25 Hz: \($c[0].resources.cabin.cpu_pct_of_one_core|f) % of one core, PSS \($c[0].resources.cabin.pss_mb|f) MB, RSS \($c[0].resources.cabin.rss_mb|f) MB",
  "board simulators (not part of the cabin): \($c[0].resources.board_simulators.cpu_pct_total|f) % of one core",
  "checks: \([$c[0].checks | to_entries[] | select(.value.passed | not) | .key] | if length == 0 then "all passed" else "FAILED: " + join(", ") end); at normal priority: \([$n[0].checks | to_entries[] | select(.value.passed | not) | .key] | if length == 0 then "all passed" else "FAILED: " + join(", ") end)"
'
echo
echo "reports: $out"
