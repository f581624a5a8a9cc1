#!/usr/bin/env bash
# First command of the README: installs every dependency (Debian 12 packages), builds, and runs
# the main job on its embedded default.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh dev
scripts/main-job.sh "$@"
