#!/usr/bin/env bash
# bench/app_threads.sh - etopt_sim's whole run on W3 with every output, on 1 thread against K
# (issue 5: "2 threads at least 1.7x faster on W3 ... with byte-identical outputs", measured
# where the outputs are written).
#
#   bench/app_threads.sh [--bench PATH] [--sim PATH] [--n N] [--t-end T]
#                        [--physical exact|odeint] [--threads K] [--runs R]
#
#   --bench PATH  bench_run (default build-bench/bench/bench_run under the repository)
#   --sim PATH    etopt_sim (default build-bench/apps/etopt_sim/etopt_sim)
#   --n N         W3's agents (default 10000); --t-end T its horizon (default: W3's own)
#   --physical P  exact (default: W3's linear plants in closed form, the app's default) or
#                 odeint (simulation.integrator.exact_linear=false)
#   --threads K   the thread count set against 1 (default 2)
#   --runs R      alternated rounds (default 3)
#
# `bench_run W3 --write-config` writes the workload as etopt_sim input. Each round runs
# etopt_sim on 1 thread, then on K, one process each, and takes summary.json's wall_seconds:
# the run with its outputs (the model's set-up, the run, summary.json and the CSVs written and
# synced), not the reading of the YAML files. The script checks that both runs wrote the same
# bytes (traces.csv, multipliers.csv, events.csv) in every round (else it exits 1), and prints
# the medians, the ratio of the medians and the median of the rounds' ratios.
set -euo pipefail

# shellcheck source=app_common.sh
source "$(dirname "$0")/app_common.sh"
n=10000
t_end=
physical=exact
threads=2
runs=3
while [ $# -gt 0 ]; do
  case "$1" in
    --physical) physical=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    -h|--help) sed -n '2,21p' "$0"; exit 0 ;;
    *)
      common_option "$@" || { echo "app_threads.sh: unknown argument $1" >&2; exit 2; }
      shift 2 ;;
  esac
done
case "$physical" in
  exact) app_set=() ;;
  odeint) app_set=(--set simulation.integrator.exact_linear=false) ;;
  *) echo "app_threads.sh: --physical $physical: expected exact or odeint" >&2; exit 2 ;;
esac
case "$threads" in
  '' | *[!0-9]* | 0 | 1) echo "app_threads.sh: --threads $threads: expected an integer >= 2" >&2; exit 2 ;;
esac
require_programs app_threads.sh
make_scratch
horizon=()
[ -n "$t_end" ] && horizon=(--t-end "$t_end")
"$bench" W3 --n "$n" "${horizon[@]}" --physical exact --write-config "$scratch/w3" > /dev/null

run_sim() {  # out threads -> wall_seconds
  "$sim" "$scratch/w3/config.yaml" --out "$1" -q --set "simulation.threads=$2" "${app_set[@]}" \
    > /dev/null 2> "$scratch/stderr" || { cat "$scratch/stderr" >&2; exit 1; }
  json wall_seconds "$1/summary.json"
}

one=() many=() ratios=()
broadcasts=0
for ((r = 0; r < runs; r++)); do
  a=$(run_sim "$scratch/t1" 1)
  b=$(run_sim "$scratch/tk" "$threads")
  for f in traces.csv multipliers.csv events.csv; do
    if ! cmp -s "$scratch/t1/$f" "$scratch/tk/$f"; then
      echo "app_threads.sh: $f differs between 1 and $threads threads" >&2
      exit 1
    fi
  done
  broadcasts=$(json broadcasts_total "$scratch/t1/summary.json")
  one+=("$a") many+=("$b") ratios+=("$(awk -v a="$a" -v b="$b" 'BEGIN {printf "%.4f", a / b}')")
done

m1=$(median "${one[@]}") mk=$(median "${many[@]}") mr=$(median "${ratios[@]}")
echo "# $(date -u +%Y-%m-%dT%H:%M:%SZ) git $(git -C "$repo" rev-parse --short HEAD 2>/dev/null || echo '?') load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "W3 n=$n physical=$physical broadcasts=$broadcasts, outputs identical on 1 and $threads threads, medians of $runs"
echo "wall_seconds 1 thread: ${one[*]}"
echo "wall_seconds $threads threads: ${many[*]}"
awk -v a="$m1" -v b="$mk" -v r="$mr" -v k="$threads" 'BEGIN {
  printf "median 1 thread %.4f s, %d threads %.4f s: %.2fx (median of the rounds: %.2fx)\n", a, k, b, a / b, r
}'
