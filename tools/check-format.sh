#!/usr/bin/env bash
# clang-format (.clang-format, clang-format-14) on the C++ lines changed since a base revision:
# only changed lines are checked, so code nobody touched is never reformatted as a side effect.
#   tools/check-format.sh [BASE]         fail (exit 1) and print the needed changes
#   tools/check-format.sh --fix [BASE]   apply them to the working tree
# BASE: the argument, else $ECOVIL_FORMAT_BASE, else the revision listed in tools/format-base
# (advanced by whoever merges). Changes of the working tree (staged or not) count as changed.
set -euo pipefail
cd "$(dirname "$0")/.."
fix=0
if [ "${1:-}" = "--fix" ]; then
  fix=1
  shift
fi
base="${1:-${ECOVIL_FORMAT_BASE:-$(tr -d '[:space:]' < tools/format-base)}}"
diff_tool="$(command -v clang-format-diff-14 || command -v clang-format-diff || true)"
if [ -z "$diff_tool" ] || ! command -v clang-format-14 > /dev/null; then
  echo "check-format: clang-format-14 (with clang-format-diff-14) not installed (tools/setup.sh)" >&2
  exit 2
fi
if ! git rev-parse --verify --quiet "$base^{commit}" > /dev/null; then
  if [ "$(git rev-parse --is-shallow-repository 2> /dev/null)" = true ]; then
    echo "check-format: SKIPPED: base revision '$base' is not in this shallow clone" \
      "(fetch more history, or pass a base that is there, e.g. HEAD~1)" >&2
    exit 0
  fi
  echo "check-format: base revision '$base' is not a commit of this repository" \
    "(tools/format-base, ECOVIL_FORMAT_BASE or the argument)" >&2
  exit 2
fi
changed="$(git diff -U0 --no-color "$base" -- '*.cpp' '*.h' '*.cpp.in' '*.h.in')"
if [ -z "$changed" ]; then
  echo "check-format: no C++ lines changed since $base"
  exit 0
fi
if [ "$fix" = 1 ]; then
  printf '%s\n' "$changed" | "$diff_tool" -p1 -i -binary clang-format-14
  echo "check-format: changed lines since $base formatted"
  exit 0
fi
out="$(printf '%s\n' "$changed" | "$diff_tool" -p1 -binary clang-format-14)"
if [ -n "$out" ]; then
  printf '%s\n' "$out"
  echo "check-format: the lines above (changed since $base) are not clang-format clean;" \
    "run tools/check-format.sh --fix" >&2
  exit 1
fi
echo "check-format: changed C++ lines since $base are clang-format clean"
