#!/usr/bin/env bash
# Installs every build and test dependency of the project from Debian 12 packages.
# Safe to run again: apt-get skips what is already there.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libboost-dev                       # Boost.Asio (header-only): serial ports, timers, signals
  libfastrtps-dev libfastcdr-dev fastddsgen   # eProsima Fast DDS 2.9 and its IDL generator
  libssl-dev libtinyxml2-dev openssl # cabin-pki: OpenSSL 3, the XML parser Fast DDS uses; CLI
  libeigen3-dev                      # linear algebra: Ogden fits, splines, set-point search
  libsqlite3-dev sqlite3             # storage
  postgresql-15 libpq-dev            # fleet: the ground's database and its C client
  libcli11-dev                       # command-line parsing
  nlohmann-json3-dev                 # JSON output and config files
  libspdlog-dev libfmt-dev           # structured logging and formatting
  libpng-dev                         # heat-map PNGs
  gnuplot-nox                        # simulator figures (scripts/make-sim-figures.sh)
  jq                                 # the cabin benchmark's table (scripts/cabin-bench.sh)
  libgtest-dev libgmock-dev libbenchmark-dev   # tests and benchmarks
  clang libclang-rt-14-dev           # libFuzzer targets
  iproute2 nftables                  # the cabin across network namespaces (cabin-sim --hosts netns)
  dpkg-dev fakeroot lintian          # the Debian packages (scripts/package.sh, ctest -L packaging)
  systemd                            # systemd-analyze verify of the units; systemd-sysusers
  chromium                           # cabin-panel's page in a real headless browser (ctest -L panel)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
echo "install-deps: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
