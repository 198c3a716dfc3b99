#!/usr/bin/env bash
# bench/time_process.sh - whole-process timing of etopt_sim on the W1 and W2 configs
# (issue 5: W1 under 20 ms, W2 under 0.5 s, outputs on).
#
#   bench/time_process.sh [--sim PATH] [--runs N] [--set key=value ...]
#
#   --sim PATH   the simulator (default: build/apps/etopt_sim/etopt_sim under the repository)
#   --runs N     timed runs per workload (default 20; 3 warm-up runs are not counted)
#   --set k=v    passed on to etopt_sim for every run (e.g. simulation.integrator.exact_linear=false)
#
# W1 = examples/resource_allocation/config.yaml with --set simulation.t_end=10 (the issue's W1).
# W2 = examples/economic_dispatch_118/config.yaml with --set simulation.t_end=10 (the issue's
#      W2 horizon; the example's own t_end = 50 carries the timed changes at 20, 30, 40 s).
# Outputs go to a scratch folder (--out), written in full (traces, events, summary) every run.
#
# Median wall time: hyperfine when installed (apt-get install -y hyperfine), else a loop
# timed with date +%s%N. Peak RSS: GNU time (/usr/bin/time -v; apt-get install -y time).
# Prints one line per workload: median / min / max wall time in ms, runs, the CPU time
# (user + sys; hyperfine's mean, else GNU time's, 10 ms resolution) in ms (robust to other
# processes sharing the cores), peak RSS in KiB,
# broadcasts_total from summary.json, and the command that was timed. The first line gives the
# date, CPU, core count, load average and git commit.
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
sim="$repo/build/apps/etopt_sim/etopt_sim"
runs=20
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --sim) sim=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --set) extra+=(--set "$2"); shift 2 ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    *) echo "time_process.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done

if [ ! -x "$sim" ]; then
  echo "time_process.sh: $sim not found; build it first:" >&2
  echo "  cmake -S $repo -B $repo/build -DCMAKE_BUILD_TYPE=Release && cmake --build $repo/build -j2 --target etopt_sim" >&2
  exit 1
fi
if [ ! -x /usr/bin/time ]; then
  echo "time_process.sh: /usr/bin/time missing (apt-get install -y time)" >&2
  exit 1
fi

scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

median_ms_loop() {  # command... -> "median min max -" in ms
  local samples=() i start end
  for i in 1 2 3; do "$@" >/dev/null 2>&1; done
  for ((i = 0; i < runs; i++)); do
    start=$(date +%s%N)
    "$@" >/dev/null 2>&1
    end=$(date +%s%N)
    samples+=($(((end - start) / 1000)))
  done
  printf '%s\n' "${samples[@]}" | sort -n | awk '{a[NR] = $1} END {
    m = (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2;
    printf "%.2f %.2f %.2f -\n", m / 1000, a[1] / 1000, a[NR] / 1000 }'
}

median_ms_hyperfine() {  # command... -> "median min max cpu" in ms (cpu: mean user + sys)
  local json="$scratch/hyperfine.json" cmd
  cmd=$(printf '%q ' "$@")
  hyperfine --style none --warmup 3 --runs "$runs" --export-json "$json" "$cmd" >/dev/null 2>&1
  python3 - "$json" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))["results"][0]
print("%.2f %.2f %.2f %.1f" % (1e3 * r["median"], 1e3 * r["min"], 1e3 * r["max"],
                              1e3 * (r["user"] + r["system"])))
EOF
}

timer=loop
if command -v hyperfine >/dev/null 2>&1 && command -v python3 >/dev/null 2>&1; then
  timer=hyperfine
else
  echo "time_process.sh: hyperfine not found (apt-get install -y hyperfine): timing a loop with" \
    "date +%s%N, CPU time from one GNU time run (10 ms resolution)" >&2
fi

measure() {  # label config [etopt_sim args...]
  local label=$1 config=$2
  shift 2
  local out="$scratch/$label"
  local cmd=("$sim" "$config" --out "$out" --quiet "$@" "${extra[@]}")
  "${cmd[@]}" >/dev/null  # fails loudly if the run fails
  local stats rss cpu broadcasts gnu
  stats=$(median_ms_$timer "${cmd[@]}")
  gnu=$(/usr/bin/time -v "${cmd[@]}" 2>&1 >/dev/null)
  rss=$(awk -F': ' '/Maximum resident set size/ {print $2}' <<<"$gnu")
  cpu=$(awk -F': ' '/User time/ {u = $2} /System time/ {s = $2} END {printf "%.1f", 1e3 * (u + s)}' <<<"$gnu")
  broadcasts=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['broadcasts_total'])" \
               "$out/summary.json" 2>/dev/null || echo "?")
  read -r med lo hi cpu_mean <<<"$stats"
  [ "$cpu_mean" = "-" ] || cpu=$cpu_mean
  printf '%-3s median_ms=%s min_ms=%s max_ms=%s runs=%s timer=%s cpu_ms=%s peak_rss_kib=%s broadcasts=%s\n' \
    "$label" "$med" "$lo" "$hi" "$runs" "$timer" "$cpu" "$rss" "$broadcasts"
  printf '    command: %s\n' "$(printf '%q ' "${cmd[@]}" | sed "s|$scratch/$label|OUT|")"
}

echo "# $(date -u +%Y-%m-%dT%H:%MZ) $(lscpu | sed -n 's/^Model name: *//p') ($(nproc) cores)," \
  "load $(cut -d' ' -f1-3 /proc/loadavg), git $(git -C "$repo" rev-parse --short HEAD)"
measure W1 "$repo/examples/resource_allocation/config.yaml" --set simulation.t_end=10
measure W2 "$repo/examples/economic_dispatch_118/config.yaml" --set simulation.t_end=10
