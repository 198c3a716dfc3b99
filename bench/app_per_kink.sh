#!/usr/bin/env bash
# bench/app_per_kink.sh - the odeint path's cost per kink in the library and in etopt_sim, on
# the same W3 workload (issue 5: "the odeint path for nonlinear plants at most 1 us per kink").
#
#   bench/app_per_kink.sh [--bench PATH] [--sim PATH] [--n N] [--t-end T] [--plant linear|cubic]
#                         [--runs R]
#
#   --bench PATH  bench_run (default build-bench/bench/bench_run under the repository)
#   --sim PATH    etopt_sim (default build-bench/apps/etopt_sim/etopt_sim)
#   --n N         W3's agents (default 1000); --t-end T its horizon (default: W3's own)
#   --plant P     linear: W3's plants (the app's p = "a*x", dp = "da*x", stepped by odeint with
#                 simulation.integrator.exact_linear=false); cubic (default): p = a x - 0.2 x^3,
#                 dp = da x + 0.1 sin(x) - the library's CubicPlant, the app's expressions
#   --runs R      alternated rounds (default 3); the medians are printed
#
# `bench_run W3 --write-config` writes the workload as etopt_sim input (every draw to 17
# digits), so both run the same optimisation layer: the script checks that etopt_sim's
# broadcasts_total is bench_run's broadcasts (else it exits 1). Each round times, one process
# each: the library with the physical layer off and on (bench_run's run_s: run() alone), the
# app with simulation.physical=false and on (summary.json's wall_seconds: the run with its
# outputs). The cost per kink is (on - off) / kinks, kinks = Driver::kinks_total() (the same
# for both and for off). Prints the median of each and the per-kink costs in ns.
set -euo pipefail

# shellcheck source=app_common.sh
source "$(dirname "$0")/app_common.sh"
n=1000
t_end=
plant=cubic
runs=3
while [ $# -gt 0 ]; do
  case "$1" in
    --plant) plant=$2; shift 2 ;;
    -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
    *)
      common_option "$@" || { echo "app_per_kink.sh: unknown argument $1" >&2; exit 2; }
      shift 2 ;;
  esac
done
case "$plant" in
  linear) lib_plant=(); app_set=(--set simulation.integrator.exact_linear=false) ;;
  cubic) lib_plant=(--plant cubic); app_set=() ;;
  *) echo "app_per_kink.sh: --plant $plant: expected linear or cubic" >&2; exit 2 ;;
esac
require_programs app_per_kink.sh
make_scratch
horizon=()
[ -n "$t_end" ] && horizon=(--t-end "$t_end")
"$bench" W3 --n "$n" "${horizon[@]}" "${lib_plant[@]}" --physical odeint \
  --write-config "$scratch" > /dev/null

lib_off=() lib_on=() app_off=() app_on=()
kinks=0
for ((r = 0; r < runs; r++)); do
  line=$("$bench" W3 --n "$n" "${horizon[@]}" --physical off)
  lib_off+=("$(field run_s "$line")")
  line=$("$bench" W3 --n "$n" "${horizon[@]}" "${lib_plant[@]}" --physical odeint)
  lib_on+=("$(field run_s "$line")")
  kinks=$(field kinks "$line")
  broadcasts=$(field broadcasts "$line")
  "$sim" "$scratch/config.yaml" --out "$scratch/off" --set simulation.physical=false \
    > /dev/null 2> "$scratch/stderr" || { cat "$scratch/stderr" >&2; exit 1; }
  app_off+=("$(json wall_seconds "$scratch/off/summary.json")")
  "$sim" "$scratch/config.yaml" --out "$scratch/on" "${app_set[@]}" \
    > /dev/null 2> "$scratch/stderr" || { cat "$scratch/stderr" >&2; exit 1; }
  app_on+=("$(json wall_seconds "$scratch/on/summary.json")")
  app_broadcasts=$(json broadcasts_total "$scratch/on/summary.json")
  if [ "$app_broadcasts" != "$broadcasts" ]; then
    echo "app_per_kink.sh: etopt_sim made $app_broadcasts broadcasts, bench_run $broadcasts" >&2
    exit 1
  fi
done

lo=$(median "${lib_off[@]}") lon=$(median "${lib_on[@]}")
ao=$(median "${app_off[@]}") aon=$(median "${app_on[@]}")
echo "# $(date -u +%Y-%m-%dT%H:%M:%SZ) git $(git -C "$repo" rev-parse --short HEAD 2>/dev/null || echo '?') load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "W3 n=$n plant=$plant broadcasts=$broadcasts kinks=$kinks (broadcasts match), medians of $runs"
awk -v lo="$lo" -v lon="$lon" -v ao="$ao" -v aon="$aon" -v k="$kinks" 'BEGIN {
  printf "library run_s off %.4f on %.4f: %.0f ns per kink\n", lo, lon, 1e9 * (lon - lo) / k
  printf "etopt_sim wall_seconds off %.4f on %.4f: %.0f ns per kink\n", ao, aon, 1e9 * (aon - ao) / k
}'
