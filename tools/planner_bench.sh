#!/usr/bin/env bash
# The planner's per-replan cost in one run (issue 22), on the release build:
#   planner_bench   BM_Plan*: Planner::Plan at N = 1..6 signals, from rest and at 10 m/s, interleaved
#                   with the timing solver before its speed-up (TimingOptions::legacy_solver);
#                   BM_FuelPlan*: cav-fuel's replan (Plan + control::RefineCavPlanForFuel)
#                   interleaved with cav's (Plan);
#   reference_bench BM_IpoptOverPlanner: the planner and the Ipopt reference on the same problem,
#                   alternating, and their ratio.
# Each benchmark runs --repeats times; the summary shows the spread (min - max over the repetitions)
# of every call-time counter (per-call medians and p99s, wall clock; bench_timing.h).
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: tools/planner_bench.sh [--repeats N] [--min-time S] [--out DIR] [--no-ipopt] [--help]

  --repeats N    repetitions of every benchmark (default 5)
  --min-time S   --benchmark_min_time per repetition (default 0.5)
  --out DIR      where the JSON outputs go (default: a temporary folder, printed)
  --no-ipopt     skip reference_bench (Ipopt)
  -h, --help     this text

Environment:
  BUILD   build folder (default build/release; configure it with `cmake --preset release`, then
          `cmake --build build/release --target planner_bench reference_bench`)
EOF
}

repeats=5
min_time=0.5
out=""
ipopt=1
while [ $# -gt 0 ]; do
  case "$1" in
    --repeats) repeats="$2"; shift 2 ;;
    --min-time) min_time="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --no-ipopt) ipopt=0; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "planner_bench.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
case "$repeats" in ''|*[!0-9]*|0) echo "planner_bench.sh: --repeats must be a positive integer, got '$repeats'" >&2; exit 2 ;; esac

cd "$(dirname "$0")/.."
build="${BUILD:-build/release}"
bench_dir="$build/tests/bench"
for b in planner_bench reference_bench; do
  if [ ! -x "$bench_dir/$b" ]; then
    echo "planner_bench.sh: $bench_dir/$b not built (cmake --preset release; cmake --build $build --target planner_bench reference_bench)" >&2
    exit 1
  fi
done
if [ -z "$out" ]; then out="$(mktemp -d "${TMPDIR:-/tmp}/planner_bench.XXXXXX")"; fi
mkdir -p "$out"

common=(--benchmark_repetitions="$repeats" --benchmark_min_time="$min_time")
"$bench_dir/planner_bench" "${common[@]}" --benchmark_out="$out/planner_bench.json" \
  --benchmark_out_format=json >/dev/null
if [ "$ipopt" = 1 ]; then
  "$bench_dir/reference_bench" --benchmark_filter='BM_IpoptOverPlanner' "${common[@]}" \
    --benchmark_out="$out/reference_bench.json" --benchmark_out_format=json >/dev/null
fi

python3 - "$out" <<'EOF'
import glob, json, os, sys
keys = {
    "BM_Plan": ["median_us", "p99_us", "legacy_median_us", "legacy_p99_us", "speedup_ratio_median"],
    "BM_FuelPlan": ["median_us", "p99_us", "cav_median_us", "cav_p99_us", "fuel_over_cav_ratio_median"],
    "BM_IpoptOverPlanner": ["planner_us_median", "planner_us_p99", "ipopt_ms_median", "ratio_median"],
}
for path in sorted(glob.glob(os.path.join(sys.argv[1], "*.json"))):
    with open(path) as f:
        data = json.load(f)
    print(f"# {os.path.basename(path)}: {data['context'].get('date', '')}, "
          f"{data['context'].get('num_cpus', '?')} CPUs, load {data['context'].get('load_avg', '')}")
    runs = {}
    for b in data["benchmarks"]:
        if b.get("run_type") != "iteration":
            continue
        runs.setdefault(b["run_name"], []).append(b)
    for name, reps in runs.items():
        wanted = next(v for k, v in keys.items() if name.startswith(k))
        cells = []
        for k in wanted:
            vals = [r[k] for r in reps if k in r]
            if vals:
                cells.append(f"{k} {min(vals):.4g}-{max(vals):.4g}")
        print(f"{name:28s} " + "  ".join(cells))
print(f"# JSON: {sys.argv[1]}")
EOF
