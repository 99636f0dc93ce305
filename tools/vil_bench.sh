#!/usr/bin/env bash
# VIL server benchmark: `ecovil serve` with the stand-in car (separate processes, loopback DDS),
# the Peachtree corridor loaded (13 W99 vehicles + the ego, CAV controller in the server),
# DURATION seconds at 10 Hz and at 20 Hz. Prints the server's summary: tick compute (and its
# breakdown), wake-up lateness, sample -> surroundings latency (p50/p99/max) and overruns.
#   tools/vil_bench.sh [BUILD_DIR] [DURATION_S] [DOMAIN] [RT_PRIORITY] [plain|secure] [SPIN_US]
# BUILD_DIR defaults to the release preset's build/release (`cmake --preset release && cmake
# --build --preset release`); pass build/dev for the development build.
# RT_PRIORITY > 0 runs the server's loop thread under SCHED_FIFO (needs the privilege).
# secure: DDS Security on both sides (a fresh tools/vil-security.sh init), for its latency cost.
# PHASE_LEAD_MS (environment, default 0): the stand-in aligns its sample phase to the tick,
# publishing that long before each deadline (README "Sample phase").
# SPIN_US (default 300): the server spins (instead of sleeping) that long before each tick deadline.
# The server runs with --defer-run-outputs (the real-time configuration: FCD / CSV outputs come
# from `ecovil replay` of the recording). If the server fails, the script prints the tail of its log
# (and of the stand-in's) and exits with the server's status.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build/release}"
duration="${2:-60}"
domain="${3:-219}"
rt="${4:-0}"
mode="${5:-plain}"
spin="${6:-300}"
lead="${PHASE_LEAD_MS:-0}"
ecovil="$build/src/app/ecovil"
standin="$build/tools/standin/ecovil_standin"
for exe in "$ecovil" "$standin"; do
  if [ ! -x "$exe" ]; then
    echo "vil_bench: $exe not found: build the release preset (cmake --preset release &&" \
      "cmake --build --preset release) or pass a build directory as the first argument" >&2
    exit 2
  fi
done
export CYCLONEDDS_URI="file://$here/tests/bridge/loopback.xml"
export SUMO_HOME=/usr/share/sumo
out="$(mktemp -d /tmp/ecovil_vil_bench.XXXXXX)"
serve_sec=()
car_sec=()
if [ "$mode" = secure ]; then
  bash "$here/tools/vil-security.sh" init "$out/sec" > /dev/null
  serve_sec=(--security "$out/sec/server")
  car_sec=(--security "$out/sec/car")
fi
for rate in 10 20; do
  "$ecovil" serve "$here/scenarios/peachtree.yaml" --rate "$rate" --domain "$domain" --ego-controller cav \
      --duration-s "$duration" --rt-priority "$rt" --spin-us "$spin" --out "$out/serve_$rate" --no-plot \
      --no-status-line --defer-run-outputs "${serve_sec[@]}" > "$out/serve_$rate.log" 2>&1 &
  server=$!
  sleep 1
  "$standin" --domain-id "$domain" --rate-hz "$rate" --duration-s "$((duration + 5))" \
      --origin-x-m 67.5 --origin-y-m -1.6 --heading-deg 90 --phase-lead-ms "$lead" "${car_sec[@]}" > "$out/standin_$rate.log" 2>&1 &
  car=$!
  rc=0
  wait "$server" || rc=$?
  kill -TERM "$car" 2>/dev/null || true
  wait "$car" 2>/dev/null || true
  if [ "$rc" -ne 0 ]; then
    # The server's own words say why (a DDS, scenario or permission error): never hide them.
    echo "vil_bench: ecovil serve failed at $rate Hz (exit status $rc); last 40 lines of $out/serve_$rate.log:" >&2
    tail -n 40 "$out/serve_$rate.log" >&2
    if [ -s "$out/standin_$rate.log" ]; then
      echo "vil_bench: last 10 lines of the stand-in's log $out/standin_$rate.log:" >&2
      tail -n 10 "$out/standin_$rate.log" >&2
    fi
    exit "$rc"
  fi
  echo "=== $rate Hz, $duration s, rt priority $rt, $mode, spin $spin us, phase lead $lead ms (outputs in $out/serve_$rate) ==="
  cat "$out/serve_$rate.log"
done
