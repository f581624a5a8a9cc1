#!/usr/bin/env bash
# Builds the Debian packages (docs/deployment.md) from this tree, in a release build directory of
# its own (build/package, made afresh so nothing of another build leaks in), with the installed
# data paths compiled in (SEAT_INSTALLED_PATHS: the DDS profiles, cabin-sim's programs and
# scenarios), then checks them as the packaging suite does (tests/packaging/check-packages.sh).
# The packages end in build/package/packages/. -O3 without SEAT_WERROR, like the release preset:
# at -O3 gcc 12 raises false flow warnings in libstdc++'s own string code (-Wrestrict).
# Usage: scripts/package.sh          from a clean build directory
#        scripts/package.sh --keep   reuse build/package (after an edit)
# SEAT_JOBS sets the build's parallelism (default: every core).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh

dir=build/package
[[ ${1:-} == --keep ]] || rm -rf "$dir"
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=/usr \
  -DSEAT_INSTALLED_PATHS=ON -DSEAT_BUILD_TESTS=OFF -DSEAT_BUILD_BENCHMARKS=OFF \
  >/dev/null
cmake --build "$dir" -j "${SEAT_JOBS:-$(nproc)}" --target seat-packaged

check=tests/packaging/check-packages.sh
debs=$dir/packages
$check build "$debs" "$PWD/$dir"
$check contents "$debs"
$check lintian "$debs"
$check units "$debs"
$check install "$debs" "$PWD"
echo "package: $(ls "$debs"/*.deb | tr '\n' ' ')"
