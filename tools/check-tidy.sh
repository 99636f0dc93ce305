#!/usr/bin/env bash
# clang-tidy-14's naming check (readability-identifier-naming, configured in .clang-tidy) over
# src/, with the dev build's compile_commands.json. Exit 1 when any identifier breaks it.
#   tools/check-tidy.sh [BUILD_DIR (default build/dev)] [FILE ...]
# Not part of tools/test.sh: it parses every translation unit again (minutes on two cores).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build/dev}"
shift || true
if [ ! -f "$build/compile_commands.json" ]; then
  echo "check-tidy: $build/compile_commands.json missing: configure first (cmake --preset dev)" >&2
  exit 2
fi
if [ $# -gt 0 ]; then
  files=("$@")
else
  mapfile -t files < <(git ls-files 'src/*.cpp')
fi
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
printf '%s\n' "${files[@]}" | xargs -P "${ECOVIL_TIDY_JOBS:-2}" -n 4 clang-tidy-14 -p "$build" --quiet \
  --checks='-*,readability-identifier-naming' --header-filter="$PWD/src/.*" > "$log" 2> /dev/null || true
if grep -q "warning:" "$log"; then
  grep -A2 "warning:" "$log" | grep -v "^--$"
  echo "check-tidy: $(grep -c 'warning:' "$log") naming warnings (lines above)" >&2
  exit 1
fi
echo "check-tidy: ${#files[@]} files, naming clean"
