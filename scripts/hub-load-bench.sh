#!/usr/bin/env bash
# The hub at widebody sizes (docs/benchmarks.md "The hub at widebody sizes"): a real cabin-hub and
# cabin-seat-swarm processes (light seats, each its own DDS participant with the seat's topics
# and QoS and, secured, its own identity), for each cabin size and each discovery (simple, then
# hub_peers): the time until every seat matched the hub (the swarms' all_matched_ms) and until
# the hub heard every seat, the remote participants and endpoints a seat knows, the swarm's PSS
# per seat and what each seat added to it, the discovery (metatraffic) bytes sent during the
# start-up and the datagrams dropped then (receive buffers full: /proc/net/snmp RcvbufErrors),
# the hub's CPU over the start-up and the whole run, and the lockout acknowledgement
# over 20 toggles as the hub measures it (status: ack_latency_ms per seat): p50 and p99 over every
# seat's, and the slowest toggle's last seat. Prints a Markdown table (each figure the median over
# the runs) and, per discovery, the largest cabin's figures against the smallest's.
#
# A toggle not acknowledged by every seat within 10 s is counted (toggles_unacknowledged).
# Usage: scripts/hub-load-bench.sh [--insecure] [SEATS...]   (default 30 120 300)
#   HUB_BENCH_DISCOVERY="simple hub_peers" (default) the discoveries, in this order;
#   HUB_BENCH_STARTUP_LIMIT_S=300 a run whose seats are not all heard by then is reported as
#       such and not toggled;
#   HUB_BENCH_SIMPLE_MAX_SEATS no simple discovery above this many seats (default 120 secured,
#       whose start-up already takes minutes; none insecure);
#   HUB_BENCH_RUNS=1 runs of each cabin size and discovery;
#   HUB_BENCH_SEATS_PER_PROCESS=50 seats per swarm process;
#   HUB_BENCH_STAGGER=1 starts each swarm process once the hub has heard every seat before it
#       (default 0: all at once; Fast DDS 2.9 keeps at most 100 handshakes of a participant in
#       flight, and a hub past that aborts);
#   HUB_BENCH_PRESET=release (default) or dev: which build to measure (built -j1 first);
#   HUB_BENCH_PROFILES=FILE the Fast DDS profiles (default proto/config/cabin-dds.xml);
#   HUB_BENCH_WIDEBODY_PROFILE=1 a copy of them with the limits past 256 seats on one host raised
#       (below);
#   HUB_BENCH_KEEP=1 keeps the runs' logs and reports (the directory is named at the end).
#
# Run as root, the whole benchmark runs in a network namespace of its own (unshare --net) with
# only a loopback, multicast on: nothing else's traffic is counted, and nftables counts the UDP
# bytes this namespace sends (IP packets, headers included): to even ports, the RTPS
# metatraffic (discovery, security handshakes; 7400 + 250 x domain + 0, 10 + 2p, and the hub's
# 200), to odd ports the user data. Not as root: the same, without the bytes.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ -z ${HUB_BENCH_NETNS:-} && $(id -u) == 0 ]] && command -v nft >/dev/null &&
  unshare --net true 2>/dev/null; then
  HUB_BENCH_NETNS=1 exec unshare --net "$0" "$@"
fi
security=secured
if [[ ${1:-} == --insecure ]]; then
  security=insecure
  shift
fi
sizes=("$@")
((${#sizes[@]} > 0)) || sizes=(30 120 300)
read -r -a discoveries <<<"${HUB_BENCH_DISCOVERY:-simple hub_peers}"
per_process=${HUB_BENCH_SEATS_PER_PROCESS:-50}
stagger=${HUB_BENCH_STAGGER:-0}
startup_limit_s=${HUB_BENCH_STARTUP_LIMIT_S:-300}
toggles=20
runs=${HUB_BENCH_RUNS:-1}
simple_max_seats=${HUB_BENCH_SIMPLE_MAX_SEATS:-}
[[ -n $simple_max_seats || $security == insecure ]] || simple_max_seats=120
preset=${HUB_BENCH_PRESET:-release}
cmake --preset "$preset" >/dev/null
cmake --build "build/$preset" -j1 --target cabin-hub cabin-ctl cabin-pki cabin-seat-swarm >/dev/null
bin=$PWD/build/$preset
profiles=${HUB_BENCH_PROFILES:-$PWD/proto/config/cabin-dds.xml}
out=$(mktemp -d /tmp/hub-load-bench.XXXXXX)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  wait 2>/dev/null || true
  if [[ -n ${HUB_BENCH_KEEP:-} ]]; then echo "kept: $out" >&2; else rm -rf "$out"; fi
}
trap cleanup EXIT INT TERM

# HUB_BENCH_WIDEBODY_PROFILE=1: a copy of the profiles with the two limits a one-host widebody run
# meets raised: cabin_loopback's port mutations (mutation_tries, 100 -> 1000) and every topic's
# max_instances (256 -> 512, max_samples at least max_instances x max_samples_per_instance).
if [[ -n ${HUB_BENCH_WIDEBODY_PROFILE:-} ]]; then
  python3 - "$profiles" "$out/cabin-dds-widebody.xml" <<'EOF2'
import re, sys
s = open(sys.argv[1]).read()
peers = "          </initialPeersList>\n        </builtin>"
assert s.count(peers) == 1, "cabin_loopback's builtin has changed"
s = s.replace(peers, "          </initialPeersList>\n          <mutation_tries>1000</mutation_tries>\n        </builtin>")
s = s.replace("<max_samples>256</max_samples>", "<max_samples>1024</max_samples>")
s = s.replace("<max_instances>256</max_instances>", "<max_instances>512</max_instances>")
def consistent(m):
    block = m.group(0)
    instances = int(re.search(r"<max_instances>(\d+)<", block).group(1))
    per = re.search(r"<max_samples_per_instance>(\d+)<", block)
    samples = int(re.search(r"<max_samples>(\d+)<", block).group(1))
    need = max(samples, instances * (int(per.group(1)) if per else 1))
    return re.sub(r"<max_samples>\d+<", f"<max_samples>{need}<", block)
open(sys.argv[2], "w").write(re.sub(r"<resourceLimitsQos>.*?</resourceLimitsQos>", consistent, s, flags=re.S))
EOF2
  profiles=$out/cabin-dds-widebody.xml
fi

counting=false
if [[ -n ${HUB_BENCH_NETNS:-} ]]; then
  ip link set lo up
  ip link set lo multicast on
  ip route add 224.0.0.0/4 dev lo
  nft -f - <<'EOF' && counting=true
table inet hub_bench {
  counter metatraffic {}
  counter user_data {}
  chain out {
    type filter hook output priority 0; policy accept;
    udp dport & 1 == 0 counter name metatraffic
    udp dport & 1 == 1 counter name user_data
  }
}
EOF
fi
# The metatraffic bytes sent so far, or "" when not counted.
metatraffic_bytes() {
  $counting || return 0
  nft -j list counter inet hub_bench metatraffic |
    python3 -c 'import json, sys
print(next(o["counter"]["bytes"] for o in json.load(sys.stdin)["nftables"] if "counter" in o))'
}

# UDP datagrams this namespace's sockets dropped so far, their receive buffers full.
udp_dropped() { awk '/^Udp:/ && ++n == 2 {print $6}' /proc/net/snmp; }

# Seat ids of a cabin of n seats: rows of ten, A..J, as many rows as needed (n a multiple of 10).
seat_ids() {
  python3 - "$1" <<'EOF'
import sys
n = int(sys.argv[1]); letters = "ABCDEFGHIJ"
print("\n".join(f"{1 + i // 10}{letters[i % 10]}" for i in range(n)))
EOF
}
# cabin-ctl, bounded: a hub starved of CPU answers late.
ctl() { timeout 10 "$bin/cabin-hub/cabin-ctl" --control-socket "$out/hub.sock" "$@"; }
heard() { ctl status --json 2>/dev/null | python3 -c '
import json, sys
try: print(sum(1 for s in json.load(sys.stdin)["seats"] if s.get("heard")))
except Exception: print(0)'; }
# The current lockout acknowledged by as many seats as the hub counts.
all_acknowledged() { ctl status --json | python3 -c '
import json, sys
l = json.load(sys.stdin)["lockout"]; sys.exit(0 if l["acknowledged"] >= l["seats"] else 1)'; }
# The hub's acknowledgement latency of each seat for the current lockout, ms.
ack_latencies() { ctl status --json | python3 -c '
import json, sys
print(" ".join(str(s["ack_latency_ms"]) for s in json.load(sys.stdin)["seats"] if "ack_latency_ms" in s))'; }
ticks=$(getconf CLK_TCK)
cpu_s() { awk -v t="$ticks" '{print ($14 + $15) / t}' "/proc/$1/stat"; }
# The hub's CPU seconds since it had used $1, or null when it has died.
hub_cpu_since() {
  if alive "$hub"; then python3 -c "print(round($(cpu_s "$hub") - $1, 1))"; else echo null; fi
}
now_s() { echo "$EPOCHREALTIME"; }
# Whether less than $2 seconds have passed since $1 (now_s), without a process.
within() { (($(now_us) - ${1/./} < $2 * 1000000)); }
now_us() { echo "${EPOCHREALTIME/./}"; }
# Stops the processes by PID, SIGKILL after 60 s (a swarm of secured seats leaves slowly).
alive() { [[ -r /proc/$1/stat && $(awk '{print $3}' "/proc/$1/stat" 2>/dev/null) != Z ]]; }
stop() {
  kill "$@" 2>/dev/null || true
  for _ in $(seq 600); do
    local left=0
    for pid in "$@"; do alive "$pid" && left=1; done
    ((left)) || break
    sleep 0.1
  done
  kill -KILL "$@" 2>/dev/null || true
  for pid in "$@"; do wait "$pid" 2>/dev/null || true; done
}

domain=$((($$ % 100) + 100))
hub_node=127.0.0.1:$((7400 + 250 * domain + 200)) # proto::default_discovery_port(domain, 0)
echo "preset $preset, $security, load average before: $(cut -d' ' -f1-3 /proc/loadavg)" >&2
rows=$out/rows.jsonl
: >"$rows"
for n in "${sizes[@]}"; do
  rm -rf "$out/pki" && mkdir -p "$out/pki"
  seat_ids "$n" >"$out/seats.txt"
  if [[ $security == secured ]]; then
    "$bin/pki/cabin-pki" init --out "$out/pki" --seat-map "$out/seats.txt" >/dev/null
  fi
  mapfile -t ids <"$out/seats.txt"
  for discovery in "${discoveries[@]}"; do
    if [[ $discovery == simple && -n $simple_max_seats ]] && ((n > simple_max_seats)); then
      echo "$n seats, simple: not run (HUB_BENCH_SIMPLE_MAX_SEATS=$simple_max_seats)" >&2
      continue
    fi
    for ((r = 1; r <= runs; r++)); do
      run=$out/run-$n-$discovery-$r
      mkdir -p "$run"
      hub_args=(--insecure)
      [[ $security == secured ]] &&
        hub_args=(--security "$out/pki/cabin-hub" --seat-map "$out/seats.txt")
      swarm_discovery=(--discovery "$discovery")
      if [[ $discovery == hub_peers ]]; then
        hub_args+=(--discovery hub_peers --discovery-server-id 0 --discovery-servers "$hub_node")
        swarm_discovery+=(--discovery-servers "$hub_node")
      fi
      rm -f "$out/hub.sock"
      $counting && nft reset counters table inet hub_bench >/dev/null
      "$bin/cabin-hub/cabin-hub" --db "$run/hub.db" --domain "$domain" --profiles "$profiles" \
        --control-socket "$out/hub.sock" "${hub_args[@]}" >"$run/hub.log" 2>&1 &
      hub=$!
      pids+=("$hub")
      for _ in $(seq 100); do [[ -S $out/hub.sock ]] && break; sleep 0.1; done
      bytes_before=$(metatraffic_bytes)
      dropped_before=$(udp_dropped)
      started=$(now_s)
      cpu_before=$(cpu_s "$hub")
      swarms=()
      : >"$run/starts.txt"
      for ((first = 0; first < n; first += per_process)); do
        last=$((first + per_process - 1 < n - 1 ? first + per_process - 1 : n - 1))
        if ((stagger && first > 0)); then
          while within "$started" "$startup_limit_s" && (($(heard) < first)); do sleep 0.5; done
        fi
        echo "$first $(now_s)" >>"$run/starts.txt"
        swarm_security=(--insecure)
        [[ $security == secured ]] && swarm_security=(--pki "$out/pki")
        # A range of whole rows: the swarm reads "1A-5J" style ranges.
        "$bin/cabin-sim/cabin-seat-swarm" --domain "$domain" --profiles "$profiles" \
          --seats "${ids[first]}-${ids[last]}" "${swarm_security[@]}" "${swarm_discovery[@]}" \
          --report "$run/swarm-$first.json" 2>>"$run/swarm.log" &
        swarms+=($!)
        pids+=($!)
      done
      all_heard=false
      while within "$started" "$startup_limit_s" && alive "$hub"; do
        if (($(heard) >= n)); then
          all_heard=true
          break
        fi
        sleep 0.5
      done
      bytes_now=$(metatraffic_bytes)
      startup_bytes=null
      [[ -n $bytes_now ]] && startup_bytes=$((bytes_now - bytes_before))
      startup_cpu=$(hub_cpu_since "$cpu_before")
      startup_dropped=$(($(udp_dropped) - dropped_before))
      load_at_startup=$(cut -d' ' -f1 /proc/loadavg)
      latencies=$run/latencies.txt
      : >"$latencies"
      unacked=0
      if $all_heard; then
        on=true
        for ((t = 0; t < toggles; t++)); do
          if $on; then ctl lockout on --reason crew >/dev/null; else ctl lockout off >/dev/null; fi
          on=$([[ $on == true ]] && echo false || echo true)
          acked=false
          toggled=$(now_s)
          while within "$toggled" 10; do
            if all_acknowledged; then
              acked=true
              break
            fi
            sleep 0.1
          done
          $acked || unacked=$((unacked + 1))
          ack_latencies >>"$latencies"
        done
      fi
      hub_cpu=$(hub_cpu_since "$cpu_before")
      hub_state=ran
      alive "$hub" || hub_state=died
      stop "${swarms[@]}"
      stop "$hub"
      pids=()
      python3 - "$n" "$discovery" "$security" "$started" "$startup_bytes" "$startup_cpu" \
        "$hub_cpu" "$unacked" "$load_at_startup" "$hub_state" "$startup_dropped" "$run" \
        >>"$rows" <<'EOF'
import datetime, glob, json, statistics, sys
(n, discovery, security, started, nbytes, startup_cpu, cpu, unacked, load, hub, dropped,
 run) = sys.argv[1:]
# The hub heard a seat: its first status, logged as seat_registered.
registered = {}
for line in open(run + "/hub.log"):
    try: event = json.loads(line)
    except ValueError: continue
    if event.get("event") == "seat_registered":
        at = datetime.datetime.fromisoformat(event["ts"].replace("Z", "+00:00")).timestamp()
        registered.setdefault(event["seat"], at)
heard = max(registered.values()) - float(started) if len(registered) >= int(n) else None
toggles = [[float(x) for x in line.split()] for line in open(run + "/latencies.txt")]
lat = sorted(x for t in toggles for x in t)
def pct(p): return lat[min(len(lat) - 1, int(p * len(lat)))] if lat else None
reports = [json.load(open(f)) for f in sorted(glob.glob(run + "/swarm-*.json"))]
seats = [s for r in reports for s in r["per_seat"]]
def median(values): return statistics.median(values) if values else None
# Every seat matched: each swarm's all_matched_ms from its own start, which may be later.
starts = dict(line.split() for line in open(run + "/starts.txt"))
matched = [None if r.get("all_matched_ms") is None else
           float(starts[f.split("swarm-")[1][:-5]]) - float(started) + r["all_matched_ms"] / 1000
           for f, r in zip(sorted(glob.glob(run + "/swarm-*.json")), reports)]
print(json.dumps({
    "seats": int(n), "discovery": discovery, "security": security,
    "all_matched_s": round(max(matched), 1) if matched and None not in matched else None,
    "all_heard_s": None if heard is None else round(heard, 1),
    "participants": median([s["remote_participants"] for s in seats]),
    "endpoints": median([s["remote_endpoints"] for s in seats]),
    "pss_mb_per_seat": median([r["memory"]["pss_mb_per_seat"] for r in reports]),
    "added_pss_mb_per_seat": median([r["memory"]["added_pss_mb_per_seat"] for r in reports]),
    "metatraffic_mb": None if nbytes == "null" else round(int(nbytes) / 1e6, 2),
    "udp_dropped": int(dropped),
    "hub_cpu_startup_s": None if startup_cpu == "null" else float(startup_cpu),
    "hub_cpu_s": None if cpu == "null" else float(cpu),
    "ack_p50_ms": pct(0.5), "ack_p99_ms": pct(0.99),
    "slowest_toggle_ms": max(max(t) for t in toggles if t) if any(toggles) else None,
    "toggles_unacknowledged": int(unacked), "load_at_startup": float(load), "hub": hub}))
EOF
      tail -1 "$rows" >&2
    done
  done
done

python3 - "$rows" <<'EOF'
import json, sys
import statistics
runs = [json.loads(line) for line in open(sys.argv[1])]
# One row per cabin size and discovery: the median of each figure over its runs.
rows = []
for key in dict.fromkeys((r["seats"], r["discovery"]) for r in runs):
    mine = [r for r in runs if (r["seats"], r["discovery"]) == key]
    row = dict(mine[0])
    for k, v in row.items():
        if isinstance(v, (int, float)) and k != "seats":
            values = [r[k] for r in mine if r[k] is not None]
            row[k] = statistics.median(values) if values else None
    row["runs"] = len(mine)
    rows.append(row)
cols = [("seats", "seats"), ("discovery", "discovery"), ("security", "security"), ("runs", "runs"),
        ("all_matched_s", "every seat matched, s"), ("all_heard_s", "hub heard all, s"),
        ("participants", "participants known per seat"), ("endpoints", "endpoints known per seat"),
        ("pss_mb_per_seat", "swarm PSS / seats, MB"), ("added_pss_mb_per_seat", "PSS added per seat, MB"),
        ("metatraffic_mb", "discovery sent at start-up, MB"),
        ("udp_dropped", "UDP datagrams dropped at start-up"), ("hub_cpu_startup_s", "hub CPU start-up, s"),
        ("hub_cpu_s", "hub CPU run, s"), ("ack_p50_ms", "ack p50, ms"), ("ack_p99_ms", "ack p99, ms"),
        ("slowest_toggle_ms", "slowest toggle, ms"), ("load_at_startup", "load at start-up end"),
        ("hub", "hub")]
def cell(v):
    if v is None: return "-"
    if isinstance(v, str): return v
    if float(v).is_integer() and (abs(v) >= 1 or isinstance(v, int)): return str(int(v))
    return f"{v:.2f}" if abs(v) < 10 else f"{v:.1f}"
print("| " + " | ".join(h for _, h in cols) + " |")
print("|" + " --- |" * len(cols))
for r in rows:
    print("| " + " | ".join(cell(r[k]) for k, _ in cols) + " |")
# Largest cabin against the smallest, per discovery.
for d in dict.fromkeys(r["discovery"] for r in rows):
    mine = sorted((r for r in rows if r["discovery"] == d), key=lambda r: r["seats"])
    if len(mine) < 2: continue
    small, large = mine[0], mine[-1]
    ratios = [f"{k} x{large[k] / small[k]:.2f}" for k in
              ("endpoints", "pss_mb_per_seat", "added_pss_mb_per_seat", "metatraffic_mb", "hub_cpu_s")
              if large.get(k) and small.get(k)]
    print(f"\n{d}, {large['seats']} against {small['seats']} seats: " + ", ".join(ratios))
EOF
