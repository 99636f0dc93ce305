#!/usr/bin/env bash
# Sets up (the Debian packages building and running need: tools/setup.sh without --test), builds
# (release preset, no test suite) every program a user runs -- ecovil, the stand-in car
# ecovil_standin and the Python module ecovil -- says where they are, and runs the main job on
# the default scenario (Peachtree): prints the per-vehicle result table; outputs go to
# runs/peachtree/. build/release/env.sh puts the three on PATH / PYTHONPATH.
# Usage: sudo bash tools/run-default.sh [scenario.yaml] [ecovil run options]
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
export SUMO_HOME=/usr/share/sumo
# The programs a user runs; tests/tools/test_setup_split.py checks this list.
TARGETS=(ecovil ecovil_standin _ecovil)
# No test suite in this tree (GoogleTest and Google Benchmark are test-only packages).
cmake --preset release -DECOVIL_BUILD_TESTS=OFF -DECOVIL_BUILD_PYTHON=ON
cmake --build --preset release --target "${TARGETS[@]}"

root=$(pwd)
bin="$root/build/release/src/app/ecovil"
standin="$root/build/release/tools/standin/ecovil_standin"
pydir="$root/build/release/python"
cat > build/release/env.sh <<ENV
# Written by tools/run-default.sh: source it to run the release build's programs by name.
export SUMO_HOME=/usr/share/sumo
export PATH="$root/build/release/src/app:$root/build/release/tools/standin:\${PATH}"
export PYTHONPATH="$pydir\${PYTHONPATH:+:\${PYTHONPATH}}"
ENV
echo "run-default: built"
echo "  ecovil          $bin"
echo "  ecovil_standin  $standin"
echo "  Python module   $pydir/ecovil  (PYTHONPATH=$pydir python3 -c 'import ecovil')"
echo "  on PATH / PYTHONPATH:  source build/release/env.sh"

scenario="${1:-scenarios/peachtree.yaml}"
shift || true
"$bin" run "$scenario" "$@"
