#!/usr/bin/env bash
# Sets up (Debian packages), builds (release preset) and runs the main job on the default scenario
# (Peachtree): prints the per-vehicle result table; outputs go to runs/peachtree/.
# Usage: sudo bash tools/run-default.sh [scenario.yaml] [ecovil run options]
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
export SUMO_HOME=/usr/share/sumo
cmake --preset release
cmake --build --preset release --target ecovil
scenario="${1:-scenarios/peachtree.yaml}"
shift || true
./build/release/src/app/ecovil run "$scenario" "$@"
