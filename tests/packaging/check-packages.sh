#!/usr/bin/env bash
# Checks the Debian packages (packaging/CMakeLists.txt, docs/deployment.md), one step per call so
# a failure names its step:
#   check-packages.sh build DEBS BUILD_DIR    cpack on a built tree; the .deb files into DEBS
#   check-packages.sh contents DEBS           each package holds what it must, and nothing in
#                                             /run or /var (the units make those)
#   check-packages.sh lintian DEBS            no lintian errors (the warnings left: deployment.md)
#   check-packages.sh units DEBS              systemd-analyze verify accepts every unit
#   check-packages.sh install DEBS [SRC]      dpkg --root into a throwaway root (maintainer
#                                             scripts too); --version and --check-config of the
#                                             shipped defaults from there; with SRC, no
#                                             installed binary names that source tree
# Everything made goes into a temporary directory that is removed at exit.
set -euo pipefail
step=$1
debs=$2
scratch=$(mktemp -d /tmp/seat-packages.XXXXXX)
trap 'rm -rf "$scratch"' EXIT

fail() {
  echo "check-packages $step: $*" >&2
  exit 1
}
deb_of() {  # package name -> its .deb
  local f
  f=$(ls "$debs"/"$1"_*.deb 2>/dev/null | head -1)
  [[ -n $f ]] || fail "no $1 package in $debs"
  echo "$f"
}
packages=(smart-seat-common smart-seat-agent smart-seat-cabin smart-seat-tools smart-seat-ground)

case $step in
build)
  build_dir=$3
  rm -rf "$debs"
  mkdir -p "$debs"
  (cd "$scratch" && cpack -G DEB --config "$build_dir/CPackConfig.cmake" -B "$scratch/out") ||
    fail "cpack failed"
  mv "$scratch"/out/*.deb "$debs"/
  ls -l "$debs"
  for p in "${packages[@]}"; do deb_of "$p" >/dev/null; done
  ;;

contents)
  expect() {  # package, then the paths it must hold
    local pkg=$1 list
    shift
    list=$(dpkg-deb -c "$(deb_of "$pkg")" | awk '{print $6}')
    for path in "$@"; do
      grep -qxF "./$path" <<<"$list" || fail "$pkg lacks /$path"
    done
    if grep -E '^\./(run|var)/' <<<"$list"; then fail "$pkg ships files in /run or /var"; fi
  }
  expect_depends() {  # package, then what its Depends must name
    local pkg=$1 depends
    shift
    depends=$(dpkg-deb -f "$(deb_of "$pkg")" Depends)
    for dep in "$@"; do
      grep -qE "(^|, )$dep( |,|$)" <<<"$depends" || fail "$pkg Depends lacks $dep: $depends"
    done
  }
  expect_conffiles() {
    local pkg=$1 conffiles
    shift
    conffiles=$(dpkg-deb -I "$(deb_of "$pkg")" conffiles)
    for path in "$@"; do
      grep -qxF "$path" <<<"$conffiles" || fail "$pkg: $path is not a conffile"
    done
  }
  for p in "${packages[@]}"; do
    expect "$p" "usr/share/doc/$p/copyright" "usr/share/doc/$p/changelog.gz"
  done
  expect smart-seat-common usr/share/smart-seat/cabin-dds.xml
  expect smart-seat-agent usr/bin/seat-agent usr/bin/seat-agent-ctl usr/bin/seat-link \
    lib/systemd/system/seat-agent@.service usr/lib/sysusers.d/smart-seat-agent.conf \
    etc/smart-seat/seat-agent.json \
    usr/share/doc/smart-seat-agent/examples/seat-agent.example.json \
    usr/share/doc/smart-seat-agent/examples/70-smart-seat-boards.rules \
    usr/share/doc/smart-seat-agent/deployment.md
  expect smart-seat-cabin usr/bin/cabin-hub usr/bin/cabin-ctl usr/bin/cabin-pki \
    usr/bin/cabin-discovery-server usr/bin/cabin-panel usr/bin/gate-sync \
    lib/systemd/system/cabin-hub.service lib/systemd/system/cabin-panel.service \
    lib/systemd/system/gate-sync.service usr/share/smart-seat/cabin-panel/web/index.html \
    usr/share/smart-seat/cabin-panel/web/app.js usr/share/doc/smart-seat-cabin/cabin-panel.md \
    usr/lib/sysusers.d/smart-seat-cabin.conf etc/smart-seat/cabin-hub.json \
    usr/share/doc/smart-seat-cabin/examples/cabin-hub.example.json \
    usr/share/doc/smart-seat-cabin/deployment.md
  expect smart-seat-tools usr/bin/seat-lab usr/bin/seat-board-sim usr/bin/cabin-sim \
    usr/bin/cabin-seat-swarm usr/share/smart-seat/cabin-scenarios/normal-flight.scn
  expect smart-seat-ground usr/bin/fleet-server usr/bin/fleet-ctl \
    lib/systemd/system/fleet-server.service usr/lib/sysusers.d/smart-seat-ground.conf \
    usr/share/doc/smart-seat-ground/fleet.md
  expect_conffiles smart-seat-agent /etc/smart-seat/seat-agent.json
  expect_conffiles smart-seat-cabin /etc/smart-seat/cabin-hub.json
  # Computed from the binaries (dpkg-shlibdeps), and the packages' own.
  expect_depends smart-seat-agent libc6 'libfastrtps2\.9' smart-seat-common systemd
  expect_depends smart-seat-cabin libc6 'libfastrtps2\.9' 'libsqlite3-0' 'libssl3' smart-seat-common
  expect_depends smart-seat-tools libc6 smart-seat-agent smart-seat-cabin
  expect_depends smart-seat-ground libc6 'libpq5' 'libssl3' systemd
  [[ $(dpkg-deb -f "$(deb_of smart-seat-common)" Architecture) == all ]] ||
    fail "smart-seat-common is not Architecture: all"
  echo "contents: ${packages[*]} hold what they must"
  ;;

lintian)
  # Root is what CI runs as; lintian only advises against it.
  lintian --fail-on error --tag-display-limit 0 "$debs"/*.deb || fail "lintian reports errors"
  echo "lintian: no errors"
  ;;

units)
  root=$scratch/root
  for p in "${packages[@]}"; do dpkg-deb -x "$(deb_of "$p")" "$root"; done
  # In the packages' root, so ExecStart= finds the installed binaries; the targets and the like
  # the units refer to are the host's. The template is verified as an instance of it.
  # --man=no: the units name systemd's man pages, not this root's.
  cp -an /lib/systemd/system/. "$root/lib/systemd/system/"
  out=$(systemd-analyze --man=no --root="$root" verify seat-agent@12C.service cabin-hub.service \
    cabin-panel.service gate-sync.service fleet-server.service 2>&1) ||
    fail "systemd-analyze verify refused a unit: $out"
  # verify exits 0 on what it ignores (an unknown key, a bad value): those fail here too.
  [[ -z $out ]] || fail "systemd-analyze verify complained: $out"
  echo "units: systemd-analyze verify accepts seat-agent@.service, cabin-hub.service," \
    "cabin-panel.service, gate-sync.service and fleet-server.service"
  ;;

install)
  source_tree=${3:-}
  root=$scratch/root
  mkdir -p "$root/var/lib/dpkg/updates" "$root/var/lib/dpkg/info" "$root/etc"
  touch "$root/var/lib/dpkg/status"
  : >"$root/etc/passwd"
  : >"$root/etc/group"
  # Dependencies are the host's, not this root's; the maintainer scripts run outside it
  # (DPKG_ROOT set: systemd-sysusers --root).
  dpkg --root="$root" --force-depends --force-script-chrootless --log=/dev/null \
    -i $(for p in "${packages[@]}"; do deb_of "$p"; done) >"$scratch/dpkg.log" 2>&1 ||
    fail "dpkg --root -i failed: $(cat "$scratch/dpkg.log")"
  grep -q '^seat-agent:' "$root/etc/passwd" || fail "postinst made no seat-agent user"
  grep -q '^cabin-hub:' "$root/etc/passwd" || fail "postinst made no cabin-hub user"
  grep -q '^cabin-panel:' "$root/etc/passwd" || fail "postinst made no cabin-panel user"
  grep -Eq '^cabin-hub:[^:]*:[0-9]+:(.*,)?cabin-panel(,|$)' "$root/etc/group" ||
    fail "postinst did not put cabin-panel in the cabin-hub group"
  grep -q '^gate-sync:' "$root/etc/passwd" || fail "postinst made no gate-sync user"
  grep -q '^fleet-server:' "$root/etc/passwd" || fail "postinst made no fleet-server user"
  dpkg --root="$root" -s smart-seat-agent | grep -qx 'Status: install ok installed' ||
    fail "smart-seat-agent is not installed in the root"

  bin=$root/usr/bin
  for tool in seat-agent cabin-hub seat-agent-ctl seat-link cabin-ctl cabin-pki \
    cabin-discovery-server cabin-panel gate-sync fleet-server fleet-ctl seat-lab seat-board-sim \
    cabin-sim cabin-seat-swarm; do
    version=$("$bin/$tool" --version) || fail "$tool --version failed"
    [[ $version =~ ^$tool\ [0-9]+\.[0-9]+\.[0-9]+\ \(commit\ [0-9a-f]{12}(-dirty)?\)$ ||
      $version =~ ^$tool\ [0-9]+\.[0-9]+\.[0-9]+\ \(commit\ unknown\)$ ]] ||
      fail "$tool --version: '$version'"
    echo "$version"
  done
  # The shipped defaults, from the installed paths. They name the installed profiles.
  "$bin/seat-agent" --config "$root/etc/smart-seat/seat-agent.json" --seat-id 12C --check-config ||
    fail "seat-agent --check-config refused the shipped defaults"
  "$bin/cabin-hub" --config "$root/etc/smart-seat/cabin-hub.json" --check-config ||
    fail "cabin-hub --check-config refused the shipped defaults"
  for conf in seat-agent.json cabin-hub.json; do
    profiles=$(grep -o '"profiles_file": *"[^"]*"' "$root/etc/smart-seat/$conf" | cut -d'"' -f4)
    [[ -f $root$profiles ]] || fail "$conf names profiles $profiles, which no package installs"
  done
  if [[ -n $source_tree ]]; then
    for f in "$bin"/*; do
      if grep -qF "$source_tree" "$f"; then fail "$f names the source tree $source_tree"; fi
    done
    echo "install: no installed binary names $source_tree"
  fi
  echo "install: installed into a throwaway root; --version and --check-config run from it"
  ;;

*)
  fail "unknown step (build, contents, lintian, units, install)"
  ;;
esac
