#!/usr/bin/env bash
# Sets up (Debian packages), builds (dev preset) and runs the whole test suite with ctest.
# Usage: sudo bash tools/test.sh [extra ctest args, e.g. -L unit]
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
export SUMO_HOME=/usr/share/sumo
cmake --preset dev
cmake --build --preset dev
ctest --preset dev -j2 "$@"
