#!/usr/bin/env bash
# Step cost of ecovil on an imported network (network: section) against bare SUMO on the same
# network and demand. Builds a 10 x 10 signalised grid (200 m blocks, 2 lanes, 200 m fringe
# streets) and random demand in a temporary folder, runs the study (13 virtual vehicles + the ego
# on the middle row, west to east through 10 signals) at about 100 and about 1000 simultaneous
# background vehicles, each with 0 and 10 % of the demand hosted as CAVs, and compares:
#   ecovil: wall_s / steps of its own run_info.json (the stepping loop: SUMO step + controllers +
#           recorder; loading not included),
#   bare:   `sumo -c RUN/run.sumocfg` (same net, routes incl. demand, step length, begin, seed and
#           the outputs ecovil wrote, redirected to the temp folder) ended where the ecovil run
#           ended, timed by SUMO's own "Performance: Duration" (the simulation loop, loading not
#           included).
# Interleaved: per case, R times (ecovil run, then bare sumo on that run's run.sumocfg); medians.
# The vehicles column is measured separately (untimed) by plain SUMO's --summary-output over the
# same window: peak and mean of `running`.
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: tools/bench_imported.sh [--repeats N] [--quick] [--keep] [--help]

Step cost of `ecovil run` on an imported SUMO network against bare `sumo` on the run's
run.sumocfg (same network, demand, step length, begin/end, seed, outputs), on a generated
10 x 10 signalised grid with random demand.

  --repeats N   runs per case and program, interleaved (default 3); medians are reported
  --quick       only the ~100-vehicle cases
  --keep        keep the temporary folder (printed at the end)
  -h, --help    this text

Environment:
  ECOVIL        ecovil binary (default build/release/src/app/ecovil if it exists, else
                build/dev/src/app/ecovil)
  SUMO_HOME     default /usr/share/sumo
  PERIOD_100    randomTrips period for the ~100-vehicle demand (default 2.5 s)
  PERIOD_1000   randomTrips period for the ~1000-vehicle demand (default 0.25 s)
  TMPDIR        where the temporary folder goes
EOF
}

repeats=3
quick=0
keep=0
while [ $# -gt 0 ]; do
  case "$1" in
    --repeats)
      [ $# -ge 2 ] || { echo "bench_imported: --repeats needs a number" >&2; exit 2; }
      repeats="$2"
      shift 2
      ;;
    --repeats=*)
      repeats="${1#--repeats=}"
      shift
      ;;
    --quick) quick=1; shift ;;
    --keep) keep=1; shift ;;
    -h | --help) usage; exit 0 ;;
    *) echo "bench_imported: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
case "$repeats" in
  '' | *[!0-9]* | 0) echo "bench_imported: --repeats: '$repeats' is not a positive integer" >&2; exit 2 ;;
esac

here="$(cd "$(dirname "$0")/.." && pwd)"
export SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}"   # PHEMlight5 classes need it in plain sumo too
if [ -n "${ECOVIL:-}" ]; then
  ecovil="$ECOVIL"
elif [ -x "$here/build/release/src/app/ecovil" ]; then
  ecovil="$here/build/release/src/app/ecovil"
else
  ecovil="$here/build/dev/src/app/ecovil"
fi
if [ ! -x "$ecovil" ]; then
  echo "bench_imported: $ecovil not found: build ecovil (cmake --preset release && cmake --build" \
    "--preset release) or set ECOVIL" >&2
  exit 2
fi
for exe in sumo netgenerate python3; do
  command -v "$exe" > /dev/null || { echo "bench_imported: $exe not found" >&2; exit 2; }
done
random_trips="$SUMO_HOME/tools/randomTrips.py"
[ -f "$random_trips" ] || { echo "bench_imported: $random_trips not found (SUMO_HOME?)" >&2; exit 2; }
period_100="${PERIOD_100:-2.5}"
period_1000="${PERIOD_1000:-0.25}"

tmp="$(mktemp -d "${TMPDIR:-/tmp}/ecovil_bench_imported.XXXXXX")"
mkdir -p "$tmp/runs" "$tmp/bin"
cleanup() {
  if [ "$keep" = 1 ]; then echo "bench_imported: outputs kept in $tmp"; else rm -rf "$tmp"; fi
}
trap cleanup EXIT

# A snapshot of the binary: a rebuild during the benchmark must not swap it between runs. Its data
# dir (tools/, found above the binary) is given by ECOVIL_DATA_DIR.
cp "$ecovil" "$tmp/bin/ecovil"
ecovil_src="$ecovil"
ecovil="$tmp/bin/ecovil"
export ECOVIL_DATA_DIR="${ECOVIL_DATA_DIR:-$here}"
ecovil_version="$("$ecovil" --version 2>/dev/null | sed -n 1p || echo unknown)"
load_start="$(cut -d ' ' -f 1-3 /proc/loadavg)"
# CPU time (user + sys) of each whole process, loading included, if /usr/bin/time is there.
timer=()
[ ! -x /usr/bin/time ] || timer=(/usr/bin/time -f "%U %S" -o "$tmp/cpu.txt")
cpu_s() {
  # The last line: /usr/bin/time puts "Command exited with non-zero status N" before it.
  if [ ${#timer[@]} -gt 0 ]; then awk 'END { print $1 + $2 }' "$tmp/cpu.txt"; else echo nan; fi
}

# --- network: 10 x 10 signalised grid with 200 m fringe streets (the fringe for randomTrips).
# Route of the string: left4A4 (200 m street into the signalised node A4) ... J4right4, the middle
# row west to east, 10 signals.
net="$tmp/grid.net.xml"
netgenerate --grid --grid.number 10 --grid.length 200 --grid.attach-length 200 \
  --default.lanenumber 2 --tls.guess true --default-junction-type traffic_light \
  --no-turnarounds true --seed 1 --output-file "$net" > "$tmp/netgenerate.log" 2>&1 ||
  { cat "$tmp/netgenerate.log" >&2; exit 1; }
from_edge=left4A4
to_edge=J4right4

# --- demand: random trips 0..600 s, mostly from the fringe, routed by duarouter (--validate).
# --prefix bg: randomTrips numbers its vehicles 0, 1, 2, ... and ids 1..13 are the string's.
make_demand() {  # period file
  python3 "$random_trips" -n "$net" -r "$2" -o "${2%.rou.xml}.trips.xml" -b 0 -e 600 -p "$1" \
    --fringe-factor 5 --validate --seed 1 --prefix bg > "${2%.rou.xml}.log" 2>&1 ||
    { cat "${2%.rou.xml}.log" >&2; exit 1; }
}
sizes=(100)
[ "$quick" = 1 ] || sizes+=(1000)
for size in "${sizes[@]}"; do
  if [ "$size" = 100 ]; then p="$period_100"; else p="$period_1000"; fi
  make_demand "$p" "$tmp/demand_$size.rou.xml"
done

# --- scenarios: the non-network keys of tests/networks/curved/curved.yaml (traffic, controllers,
# fuel), network: the grid. Absolute paths throughout.
write_scenario() {  # file demand share
  {
    printf 'name: bench_grid\nseed: 1\nstep_ms: 100\nmax_duration_s: 600\n\n'
    printf 'network:\n  sumo_net: %s\n' "$net"
    printf '  route: {from_edge: %s, to_edge: %s}\n' "$from_edge" "$to_edge"
    printf '  demand: [%s]\n  begin_s: 0\n' "$2"
    printf '  demand_automated: {share: %s, controller: cav}\n\n' "$3"
    sed -n '/^traffic:/,/^output:/p' "$here/tests/networks/curved/curved.yaml" | sed '$d'
    printf 'output: {dir: %s, fcd: false, tripinfo: true, plot: false}\n' "$tmp/runs/unused"
  } > "$1"
}

# Value of option $2 in the sumocfg $1 (empty if absent).
cfg_value() {
  sed -n "s|.*<$2 value=\"\\([^\"]*\\)\"/>.*|\\1|p" "$1" | sed -n 1p
}

# SUMO's "Performance: / Duration: X" (seconds; SUMO prints e.g. "1.36s" or "523ms").
sumo_loop_s() {
  python3 - "$1" <<'EOF'
import re, sys
text = open(sys.argv[1], encoding="utf-8", errors="replace").read()
m = re.search(r"Performance:\s*\n\s*Duration:\s*([0-9.]+)\s*(ms|s)\b", text)
if not m:
    sys.exit("no 'Performance: Duration' in " + sys.argv[1])
v = float(m.group(1))
print(v / 1000.0 if m.group(2) == "ms" else v)
EOF
}

results="$tmp/results.tsv"   # case size share program repeat loop_wall_s steps process_cpu_s
: > "$results"
counts="$tmp/counts.tsv"     # case peak mean end_s
: > "$counts"
problems="$tmp/problems.txt"
: > "$problems"

shares=(0 0.1)
for size in "${sizes[@]}"; do
  for share in "${shares[@]}"; do
    case_id="${size}_${share}"
    scen="$tmp/scen_$case_id.yaml"
    write_scenario "$scen" "$tmp/demand_$size.rou.xml" "$share"
    echo "bench_imported: case ~$size vehicles, hosted share $share ($repeats x ecovil + bare sumo)" >&2
    for r in $(seq 1 "$repeats"); do
      run="$tmp/runs/${case_id}_$r"
      rc=0
      "${timer[@]}" "$ecovil" run "$scen" --out "$run" --no-plot --quiet > "$run.out" 2>&1 || rc=$?
      if [ "$rc" != 0 ] && [ "$rc" != 3 ]; then
        echo "bench_imported: ecovil failed (exit $rc) on the grid, case ~$size vehicles, share $share:" >&2
        cat "$run.out" >&2
        exit 1
      fi
      if [ "$rc" = 3 ]; then
        # Exit 3: the run completed but its integrity check failed (collision / red violation).
        line="$(grep -m 1 '^integrity:' "$run/summary.txt" || true)"
        echo "~$size share $share repeat $r: ecovil exit 3, $line; $(grep -m 1 -i collision "$run/sumo.log" || true)" >> "$problems"
      fi
      read -r wall steps < <(python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print(d["wall_s"], d["steps"])' "$run/run_info.json")
      cfg="$run/run.sumocfg"
      begin="$(cfg_value "$cfg" begin)"
      step="$(cfg_value "$cfg" step-length)"
      end="$(python3 -c 'import sys; b,s,n=map(float,sys.argv[1:]); print(f"{b+n*s:.3f}")' "$begin" "$step" "$steps")"
      echo "$case_id	$size	$share	ecovil	$r	$wall	$steps	$(cpu_s)" >> "$results"
      # Bare sumo: the run's own configuration, ended where ecovil ended, outputs ecovil wrote
      # (fcd / tripinfo, as in the cfg) redirected to the temp folder.
      bare=(sumo -c "$cfg" --end "$end" --no-step-log true --duration-log.statistics true
        --log "$tmp/bare.log")
      [ -z "$(cfg_value "$cfg" tripinfo-output)" ] || bare+=(--tripinfo-output "$tmp/bare_tripinfo.xml")
      [ -z "$(cfg_value "$cfg" fcd-output)" ] || bare+=(--fcd-output "$tmp/bare_fcd.xml")
      "${timer[@]}" "${bare[@]}" > "$tmp/bare.out" 2>&1 ||
        { echo "bench_imported: bare sumo failed: ${bare[*]}" >&2; cat "$tmp/bare.out" >&2; exit 1; }
      bare_s="$(sumo_loop_s "$tmp/bare.out")"
      echo "$case_id	$size	$share	bare	$r	$bare_s	$steps	$(cpu_s)" >> "$results"
    done
    # Vehicles on the network (untimed): plain sumo with --summary-output over the same window.
    cnt=(sumo -c "$cfg" --end "$end" --no-step-log true --log "$tmp/count.log"
      --summary-output "$tmp/summary_$case_id.xml")
    [ -z "$(cfg_value "$cfg" tripinfo-output)" ] || cnt+=(--tripinfo-output "$tmp/count_tripinfo.xml")
    [ -z "$(cfg_value "$cfg" fcd-output)" ] || cnt+=(--fcd-output "$tmp/count_fcd.xml")
    "${cnt[@]}" > "$tmp/count.out" 2>&1 ||
      { echo "bench_imported: counting run failed: ${cnt[*]}" >&2; cat "$tmp/count.out" >&2; exit 1; }
    python3 - "$tmp/summary_$case_id.xml" "$case_id" "$end" >> "$counts" <<'EOF'
import re, sys
running = [int(x) for x in re.findall(r'running="(\d+)"', open(sys.argv[1]).read())]
print(f"{sys.argv[2]}\t{max(running)}\t{sum(running) / len(running):.0f}\t{sys.argv[3]}")
EOF
  done
done

sumo_version="$(sumo --version 2>/dev/null | sed -n 1p)"
echo
echo "ecovil: $ecovil_version ($ecovil_src, run from a copy)"
echo "sumo:   $sumo_version; bare = sumo -c RUN/run.sumocfg --end <ecovil's end>"
echo "host:   $(nproc) cores, load average $load_start at the start, $(cut -d ' ' -f 1-3 /proc/loadavg) at the end; $repeats repeats, medians"
echo "net:    netgenerate 10 x 10 grid, 200 m, 2 lanes, all signalised; string route $from_edge -> $to_edge;" \
  "demand randomTrips -p $period_100 (~100) / -p $period_1000 (~1000), 0..600 s"
echo "ms/step: wall time of the stepping loop (ecovil run_info.json / SUMO's Performance Duration);" \
  "CPU: user + sys of the whole process per step (loading and outputs included)"
echo "vehicles: running in plain sumo over the run's window (0 .. sim s), the 14 of the string included"
python3 - "$results" "$counts" <<'EOF'
import statistics, sys
rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1]) if l.strip()]
counts = {l.split("\t")[0]: l.rstrip("\n").split("\t")[1:] for l in open(sys.argv[2]) if l.strip()}
cases = []
for r in rows:
    if r[0] not in cases:
        cases.append(r[0])
hdr = ("vehicles peak/mean", "hosted", "sim s", "ecovil ms/step", "bare ms/step", "ratio",
       "RTF ecovil", "RTF bare", "CPU ecovil", "CPU bare", "CPU ratio")
print("  ".join(f"{h:>18}" if i == 0 else f"{h:>14}" for i, h in enumerate(hdr)))
for c in cases:
    size, share = c.split("_")
    def per(prog, col):
        sel = [r for r in rows if r[0] == c and r[3] == prog]
        return statistics.median(float(r[col]) / int(r[6]) * 1e3 for r in sel)
    e, b = per("ecovil", 5), per("bare", 5)
    ce, cb = per("ecovil", 7), per("bare", 7)
    peak, mean, end = counts[c]
    step_s = 0.1
    rtf_e = step_s * 1e3 / e
    rtf_b = step_s * 1e3 / b
    cols = [f"{peak}/{mean}", f"{float(share):.0%}", f"{float(end):.1f}", f"{e:.3f}", f"{b:.3f}",
            f"{e / b:.2f}", f"{rtf_e:.0f}", f"{rtf_b:.0f}", f"{ce:.3f}", f"{cb:.3f}", f"{ce / cb:.2f}"]
    print("  ".join(f"{v:>18}" if i == 0 else f"{v:>14}" for i, v in enumerate(cols)))
print()
print("per repeat (loop wall ms/step | process CPU ms/step):")
for c in cases:
    for prog in ("ecovil", "bare"):
        sel = [r for r in rows if r[0] == c and r[3] == prog]
        wall = " ".join(f"{float(r[5]) / int(r[6]) * 1e3:.3f}" for r in sel)
        cpu = " ".join(f"{float(r[7]) / int(r[6]) * 1e3:.3f}" for r in sel)
        print(f"  {c:>10} {prog:>6}: {wall} | {cpu}")
EOF
if [ -s "$problems" ]; then
  echo
  echo "problems:"
  sed 's/^/  /' "$problems"
fi
