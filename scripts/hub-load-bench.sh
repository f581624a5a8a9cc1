#!/usr/bin/env bash
# The hub at widebody sizes (docs/benchmarks.md "The hub at widebody sizes"): a real cabin-hub and
# cabin-seat-swarm processes (light seats, each its own DDS participant with the seat's topics
# and QoS and, secured, its own identity), for each cabin size: the time until the hub has heard
# every seat, the lockout acknowledgement p50/p99 over 20 toggles as the hub measures it
# (status: ack_latency_ms per seat), the hub's CPU over the run, the swarm's PSS per seat.
# Usage: scripts/hub-load-bench.sh [--insecure] [SEATS...]   (default 30 120 300). Release build.
#        HUB_BENCH_SEATS_PER_PROCESS=50 (default) seats per swarm process;
#        HUB_BENCH_PRESET=dev to measure the dev build instead.
set -euo pipefail
cd "$(dirname "$0")/.."
security=secured
if [[ ${1:-} == --insecure ]]; then
  security=insecure
  shift
fi
sizes=("$@")
((${#sizes[@]} > 0)) || sizes=(30 120 300)
per_process=${HUB_BENCH_SEATS_PER_PROCESS:-50}
toggles=20
preset=${HUB_BENCH_PRESET:-release}
scripts/build.sh "$preset" cabin-hub cabin-ctl cabin-pki cabin-seat-swarm >/dev/null
bin=$PWD/build/$preset
profiles=$PWD/proto/config/cabin-dds.xml
out=$(mktemp -d /tmp/hub-load-bench.XXXXXX)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$out"
}
trap cleanup EXIT INT TERM

# Seat ids of a cabin of n seats: rows of ten, A..J, as many rows as needed (n a multiple of 10).
seat_ids() {
  python3 - "$1" <<'EOF'
import sys
n = int(sys.argv[1]); letters = "ABCDEFGHIJ"
print("\n".join(f"{1 + i // 10}{letters[i % 10]}" for i in range(n)))
EOF
}
ctl() { "$bin/cabin-hub/cabin-ctl" --control-socket "$out/hub.sock" "$@"; }
heard() { ctl status --json 2>/dev/null | python3 -c '
import json, sys
try: print(sum(1 for s in json.load(sys.stdin)["seats"] if s.get("heard")))
except Exception: print(0)'; }
cpu_s() { awk '{print ($14 + $15) / 100}' "/proc/$1/stat"; }

domain=$((($$ % 100) + 100))
printf '%-6s %-9s %12s %10s %10s %10s %14s\n' seats security all_heard_s ack_p50_ms ack_p99_ms \
  hub_cpu_s pss_mb_per_seat
for n in "${sizes[@]}"; do
  rm -rf "$out/run" && mkdir -p "$out/run"
  seat_ids "$n" >"$out/run/seats.txt"
  hub_security=(--insecure)
  if [[ $security == secured ]]; then
    "$bin/pki/cabin-pki" init --out "$out/run/pki" --seat-map "$out/run/seats.txt" >/dev/null
    hub_security=(--security "$out/run/pki/cabin-hub" --seat-map "$out/run/seats.txt")
  fi
  "$bin/cabin-hub/cabin-hub" --db "$out/run/hub.db" --domain "$domain" --profiles "$profiles" \
    --control-socket "$out/hub.sock" "${hub_security[@]}" >"$out/run/hub.log" 2>&1 &
  hub=$!
  pids+=("$hub")
  for _ in $(seq 100); do [[ -S $out/hub.sock ]] && break; sleep 0.1; done
  started=$(date +%s.%N)
  cpu_before=$(cpu_s "$hub")
  mapfile -t ids <"$out/run/seats.txt"
  swarms=()
  for ((first = 0; first < n; first += per_process)); do
    last=$((first + per_process - 1 < n - 1 ? first + per_process - 1 : n - 1))
    swarm_security=(--insecure)
    [[ $security == secured ]] && swarm_security=(--pki "$out/run/pki")
    # A range of whole rows: the swarm reads "1A-5K" style ranges.
    "$bin/cabin-sim/cabin-seat-swarm" --domain "$domain" --profiles "$profiles" \
      --seats "${ids[first]}-${ids[last]}" "${swarm_security[@]}" \
      --report "$out/run/swarm-$first.json" 2>>"$out/run/swarm.log" &
    swarms+=($!)
    pids+=($!)
  done
  all_heard=timeout
  for _ in $(seq 600); do
    if (($(heard) >= n)); then
      all_heard=$(python3 -c "print(round($(date +%s.%N) - $started, 1))")
      break
    fi
    sleep 0.5
  done
  latencies=()
  on=true
  for ((t = 0; t < toggles; t++)); do
    if $on; then ctl lockout on --reason crew >/dev/null; else ctl lockout off >/dev/null; fi
    on=$([[ $on == true ]] && echo false || echo true)
    for _ in $(seq 100); do
      ctl status --json | python3 -c '
import json, sys
l = json.load(sys.stdin)["lockout"]; sys.exit(0 if l["acknowledged"] >= l["seats"] else 1)' && break
      sleep 0.1
    done
    latencies+=("$(ctl status --json | python3 -c '
import json, sys
print(" ".join(str(s["ack_latency_ms"]) for s in json.load(sys.stdin)["seats"] if "ack_latency_ms" in s))')")
  done
  hub_cpu=$(python3 -c "print(round($(cpu_s "$hub") - $cpu_before, 1))")
  for pid in "${swarms[@]}"; do kill "$pid"; done
  for pid in "${swarms[@]}"; do wait "$pid" || true; done
  kill "$hub" && wait "$hub" || true
  python3 - "$n" "$security" "$all_heard" "$hub_cpu" "$out/run" "${latencies[@]}" <<'EOF'
import glob, json, statistics, sys
n, security, heard, cpu, run = sys.argv[1:6]
lat = sorted(float(x) for line in sys.argv[6:] for x in line.split())
def pct(p): return lat[min(len(lat) - 1, int(p * len(lat)))] if lat else float("nan")
reports = [json.load(open(f)) for f in glob.glob(run + "/swarm-*.json")]
pss = statistics.median(r["memory"]["pss_mb_per_seat"] for r in reports) if reports else float("nan")
print(f"{n:<6} {security:<9} {heard:>12} {pct(0.5):>10.1f} {pct(0.99):>10.1f} {cpu:>10} {pss:>14.2f}")
EOF
  pids=()
done
