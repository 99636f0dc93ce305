#!/usr/bin/env bash
# Sets up (Debian packages), checks the format of the C++ lines changed since tools/format-base
# (tools/check-format.sh), runs the doc, layering and shellcheck checks (tools/check-docs.py,
# tools/check-layering.py, tools/check-shell.sh), builds (check preset: the dev build's -O2 without
# debug info, in build/check) and runs the whole test suite with ctest, then the sanitizer job: the asan preset (clang-14, ASan + UBSan) builds only
# the unit-test targets and the libFuzzer targets and runs them (labels unit and fuzz: the bounded,
# deterministic fuzz runs).
# Usage: sudo bash tools/test.sh [extra ctest args for the check run, e.g. -L unit]
#        ECOVIL_SKIP_ASAN=1 bash tools/test.sh    # dev build and tests only
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh --test   # the runtime packages and the test-only ones
bash tools/check-format.sh
# Static checks (seconds, before the build): every link and cited file of README.md and docs/*.md
# exists, no include from a lower layer of src/ to a higher one, shellcheck over tools/*.sh.
python3 tools/check-docs.py
python3 tools/check-layering.py
bash tools/check-shell.sh
export SUMO_HOME=/usr/share/sumo
t0=$(date +%s)
cmake --preset check
cmake --build --preset check
echo "test.sh: build (check preset) took $(( $(date +%s) - t0 )) s"
ctest --preset check -j2 "$@"

if [ "${ECOVIL_SKIP_ASAN:-0}" != "1" ]; then
  t0=$(date +%s)
  cmake --preset asan
  cmake --build --preset asan --target ecovil_unit_tests
  ctest --preset asan
  echo "test.sh: asan job (build + unit and fuzz tests) took $(( $(date +%s) - t0 )) s"
fi
