#!/usr/bin/env bash
# Lockout acknowledgement across hosts under packet loss (docs/benchmarks.md "Lockouts across
# hosts under loss"), in one go, side by side: the same secured cabin on loopback (processes),
# then across network namespaces (cabin-sim --hosts netns) with 0 %, 5 % and 20 % of the packets
# dropped at random on every link (nftables, each way). Each run toggles the lockout 100 times in
# cruise, each waited for until every seat has acknowledged it, and reports the all-seat
# acknowledgement as the hub measures it; a table of p50/p99 and the ratio to the lossless run.
# Needs root (network namespaces). Usage: scripts/network-loss-bench.sh [SEATS] (default 12).
#        NETWORK_BENCH_PRESET=dev to measure the dev build instead of the release build.
set -euo pipefail
cd "$(dirname "$0")/.."
seats=${1:-12}
preset=${NETWORK_BENCH_PRESET:-release}
scripts/build.sh "$preset" cabin-sim cabin-hub seat-agent seat-board-sim cabin-pki >/dev/null
sim=$PWD/build/$preset/cabin-sim/cabin-sim
out=$(mktemp -d /tmp/network-loss-bench.XXXXXX)
trap 'rm -rf "$out"' EXIT INT TERM

# The scenario: lockout-bench's cruise, with the loss set before the toggles.
scenario() {  # percent ("" on loopback)
  {
    echo "0     board over_s=60"
    echo "120   phase taxi_out"
    echo "240   phase takeoff"
    echo "240   flight cruise_kpa=77.9 climb_fpm=500 cruise_s=6000 descent_fpm=300"
    echo "300   phase climb"
    echo "1200  phase cruise"
    [[ -n $1 ]] && echo "1440  net_loss percent=$1"
    echo "1500  toggle_lockouts count=100 gap_ms=150"
    echo "1560  end"
  } >"$out/loss-${1:-loopback}.scn"
  echo "$out/loss-${1:-loopback}.scn"
}

run() {  # name, percent, cabin-sim arguments...
  local name=$1 percent=$2
  shift 2
  echo "== $name"
  "$sim" --seats "$seats" --scenario "$(scenario "$percent")" --ack-bound-ms 5000 --quiet \
    --report "$out/$name.json" "$@" >"$out/$name.txt" || true
}
run loopback "" --hosts processes
run netns-0 0 --hosts netns
run netns-5 5 --hosts netns
run netns-20 20 --hosts netns

python3 - "$out" "$seats" "$preset" <<'EOF'
import json, sys
out, seats, preset = sys.argv[1], sys.argv[2], sys.argv[3]
rows = [("loopback (processes)", "loopback"), ("netns, 0 % loss", "netns-0"),
        ("netns, 5 % per link", "netns-5"), ("netns, 20 % per link", "netns-20")]
reports = {}
for _, key in rows:
    try:
        reports[key] = json.load(open(f"{out}/{key}.json"))
    except (OSError, ValueError):
        reports[key] = None
def bench(key):
    r = reports[key]
    return r.get("benchmark", {}) if r else {}
base = bench("netns-0").get("all_seats_ack_ms") or {}
print(f"\n{seats} seats, secured (hub_peers), {preset} build; all-seat lockout acknowledgement, ms")
print("| cabin | toggles | not acknowledged | p50 | p99 | max | p99 / lossless netns p99 |")
print("| --- | --- | --- | --- | --- | --- | --- |")
for label, key in rows:
    b = bench(key)
    a = b.get("all_seats_ack_ms") or {}
    ratio = (f"{a['p99'] / base['p99']:.2f}" if a.get("p99") and base.get("p99") else "-")
    print(f"| {label} | {b.get('toggles', '-')} | {b.get('not_acknowledged', '-')} | "
          f"{a.get('p50', '-')} | {a.get('p99', '-')} | {a.get('max', '-')} | {ratio} |")
EOF
