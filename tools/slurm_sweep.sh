#!/usr/bin/env bash
# Runs an experiment matrix as a Slurm job array, then merges and reports.
#
#   tools/slurm_sweep.sh <matrix.yaml> --out DIR [--tasks N] [--cpus-per-task C] [--wait]
#                        [--ecovil PATH] [-- extra sbatch options, e.g. --partition=batch --time=2:00:00]
#
# Array task i of N runs `ecovil sweep <matrix> --out DIR --shard i/N --jobs C` (every N-th run of
# the matrix; claim files in DIR/claims keep overlapping tasks and reruns from running a run twice,
# and a killed task's runs are taken over by whoever comes next). A second job, dependent on the
# whole array (afterany), runs the plain `ecovil sweep <matrix> --out DIR`: it redoes whatever a
# failed task left unfinished, then writes runs.csv, vehicles.csv, sweep.json and the report.
# DIR must be on a file system every node sees. Slurm's own logs go to DIR/slurm/.
# Prints the two job ids; --wait blocks until the merge job has ended (0: it completed).
set -euo pipefail

usage_text() {
  cat << 'EOF'
usage: tools/slurm_sweep.sh MATRIX.yaml --out DIR [--tasks N] [--cpus-per-task C] [--wait]
                            [--ecovil PATH] [-- EXTRA SBATCH OPTIONS...]

Runs an ecovil experiment matrix as a Slurm job array, then merges and reports.

Array task i of N runs `ecovil sweep MATRIX --out DIR --shard i/N --jobs C` (every N-th run of the
matrix; claim files in DIR/claims keep overlapping tasks and reruns from running a run twice, and a
killed task's runs are taken over by whoever comes next). A second job, dependent on the whole
array (afterany), runs the plain `ecovil sweep MATRIX --out DIR`: it redoes whatever a failed task
left unfinished, then writes runs.csv, vehicles.csv, sweep.json and the report.

options:
  --out DIR            sweep directory, on a file system every node sees (required);
                       Slurm's own logs go to DIR/slurm/
  --tasks N            array tasks (default 4)
  --cpus-per-task C    CPUs per task = worker processes per task (default 1)
  --wait               block until the merge job has ended (exit 0: it completed)
  --ecovil PATH        the ecovil binary (default: beside this script when installed, else PATH)
  -h, --help           this text
  -- ...               further options passed to both sbatch calls,
                       e.g. -- --partition=batch --time=2:00:00

Prints the two job ids.
EOF
}
# --help: the text on stdout, exit 0; a usage error: on stderr, exit 2.
usage() {
  if [ "${1:-2}" = 0 ]; then usage_text; else usage_text >&2; fi
  exit "${1:-2}"
}

matrix="" out="" tasks=4 cpus=1 wait=0 ecovil=""
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --tasks) tasks="$2"; shift 2 ;;
    --cpus-per-task) cpus="$2"; shift 2 ;;
    --wait) wait=1; shift ;;
    --ecovil) ecovil="$2"; shift 2 ;;
    -h|--help) usage 0 ;;
    --) shift; extra=("$@"); break ;;
    -*) echo "slurm_sweep: unknown option $1" >&2; usage ;;
    *) [ -z "$matrix" ] || { echo "slurm_sweep: more than one matrix given" >&2; usage; }
       matrix="$1"; shift ;;
  esac
done
[ -n "$matrix" ] || { echo "slurm_sweep: no matrix file given" >&2; usage; }
[ -n "$out" ] || { echo "slurm_sweep: --out DIR is required" >&2; usage; }
[ -f "$matrix" ] || { echo "slurm_sweep: $matrix: no such file" >&2; exit 2; }
[[ "$tasks" =~ ^[1-9][0-9]*$ ]] || { echo "slurm_sweep: --tasks must be a positive integer" >&2; exit 2; }
[[ "$cpus" =~ ^[1-9][0-9]*$ ]] || { echo "slurm_sweep: --cpus-per-task must be a positive integer" >&2; exit 2; }
command -v sbatch >/dev/null || { echo "slurm_sweep: sbatch not found (install slurm-client)" >&2; exit 2; }

# The ecovil binary: --ecovil, else beside this script when installed
# (<prefix>/share/ecovil/tools -> <prefix>/bin), else the one on PATH.
here="$(cd "$(dirname "$0")" && pwd)"
if [ -z "$ecovil" ]; then
  if [ -x "$here/../../../bin/ecovil" ]; then ecovil="$here/../../../bin/ecovil"
  else ecovil="$(command -v ecovil || true)"; fi
fi
[ -n "$ecovil" ] && [ -x "$ecovil" ] || { echo "slurm_sweep: no ecovil binary (use --ecovil PATH)" >&2; exit 2; }
ecovil="$(cd "$(dirname "$ecovil")" && pwd)/$(basename "$ecovil")"
matrix="$(cd "$(dirname "$matrix")" && pwd)/$(basename "$matrix")"
mkdir -p "$out/slurm"
out="$(cd "$out" && pwd)"

# Fail early on a bad matrix (and show how many runs each task gets).
total=$("$ecovil" sweep "$matrix" --out "$out" --list | wc -l)
echo "slurm_sweep: $total runs over $tasks array tasks"

q() { printf '%q' "$1"; }
array_id=$(sbatch --parsable --job-name=ecovil-sweep --array="1-$tasks" --cpus-per-task="$cpus" \
  --output="$out/slurm/%A_%a.out" "${extra[@]}" \
  --wrap="$(q "$ecovil") sweep $(q "$matrix") --out $(q "$out") --shard \$SLURM_ARRAY_TASK_ID/$tasks --jobs $cpus")
array_id="${array_id%%;*}"
echo "slurm_sweep: array job $array_id; merge job follows"
merge_id=$(sbatch --parsable --job-name=ecovil-merge --dependency="afterany:$array_id" \
  --cpus-per-task="$cpus" --output="$out/slurm/merge_%j.out" "${extra[@]}" \
  --wrap="$(q "$ecovil") sweep $(q "$matrix") --out $(q "$out") --jobs $cpus")
merge_id="${merge_id%%;*}"
echo "slurm_sweep: merge job $merge_id -> $out/runs.csv, $out/report/report.md"
[ "$wait" = 1 ] || exit 0
# --wait: poll the merge job once a second (sbatch --wait polls far more slowly).
while :; do
  state=$(scontrol -o show job "$merge_id" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2 || true)
  case "$state" in
    COMPLETED) echo "slurm_sweep: merge job $merge_id completed"; exit 0 ;;
    PENDING|CONFIGURING|RUNNING|COMPLETING|SUSPENDED|REQUEUED|RESIZING) sleep 1 ;;
    "") echo "slurm_sweep: merge job $merge_id no longer known to slurmctld; see $out/slurm/" >&2; exit 1 ;;
    *) echo "slurm_sweep: merge job $merge_id ended $state; see $out/slurm/merge_$merge_id.out" >&2; exit 1 ;;
  esac
done
