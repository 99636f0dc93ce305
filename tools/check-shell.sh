#!/usr/bin/env bash
# Runs shellcheck over the project's shell scripts (default: tools/*.sh); fails on any finding of
# severity warning or error. Info and style notes are not failures: the scripts split
# space-separated lists on purpose ($(topics $3) in vil-security.sh) and use `A && B || exit`.
# Usage: bash tools/check-shell.sh [SCRIPT ...]
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v shellcheck >/dev/null; then
  echo "check-shell: shellcheck is not installed (tools/setup.sh installs it)" >&2
  exit 1
fi
if [ $# -eq 0 ]; then set -- tools/*.sh; fi
if shellcheck --severity=warning --external-sources "$@"; then
  echo "check-shell: $# script(s), no shellcheck warning"
else
  echo "check-shell: shellcheck found problems (above)" >&2
  exit 1
fi
