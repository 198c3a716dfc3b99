#!/usr/bin/env bash
# bench/cache_misses.sh - simulated cache misses per broadcast of one bench_run workload, a
# deterministic measure for layout changes: this VM's wall and CPU times swing by 30-50 %
# between minutes (bench/README.md), the misses of cachegrind's model do not.
#
#   bench/cache_misses.sh [--bench PATH] [--ll BYTES] [--t0 T] [--t1 T] -- WORKLOAD ARGS...
#
#   --bench PATH  bench_run (default: build-bench/bench/bench_run under the repository)
#   --ll BYTES    the simulated last-level cache (default 33554432 = 32 MiB, 16-way, 64 B lines)
#   --t0, --t1    two horizons (default 0.04 and 0.08): both runs share the setup and the first
#                 instants, so their difference is the cost of the broadcasts in between
#   ARGS          bench_run's arguments without --t-end, e.g. W3 --n 100000 --physical off
#
# Prints the broadcasts between t0 and t1 and, per broadcast, the instructions (Ir), first-level
# data misses (D1mr + D1mw) and last-level data misses (DLmr + DLmw). The two runs go in
# parallel (two cores); about 30 s at W3 n = 1e5. Needs valgrind (apt-get install -y
# valgrind). Prefetch hints are not simulated: judge those by alternated timings.
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
bench="$repo/build-bench/bench/bench_run"
ll=33554432
t0=0.04
t1=0.08
while [ $# -gt 0 ]; do
  case "$1" in
    --bench) bench=$2; shift 2 ;;
    --ll) ll=$2; shift 2 ;;
    --t0) t0=$2; shift 2 ;;
    --t1) t1=$2; shift 2 ;;
    --) shift; break ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    *) break ;;
  esac
done
[ $# -gt 0 ] || { echo "cache_misses.sh: no workload given (e.g. -- W3 --n 100000 --physical off)" >&2; exit 2; }
command -v valgrind >/dev/null || { echo "cache_misses.sh: valgrind not found (apt-get install -y valgrind)" >&2; exit 2; }
[ -x "$bench" ] || { echo "cache_misses.sh: $bench not found; build the bench_run target first" >&2; exit 2; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
run() {  # $1 = horizon, $2 = tag
  valgrind --tool=cachegrind --cache-sim=yes --LL="$ll,16,64" --cachegrind-out-file=/dev/null \
    "$bench" "${@:3}" --t-end "$1" > "$tmp/$2.out" 2> "$tmp/$2.err" ||
    { echo "cache_misses.sh: the run at t_end = $1 failed:" >&2; tail -5 "$tmp/$2.err" >&2; exit 1; }
}
run "$t0" a "$@" &
pa=$!
run "$t1" b "$@"
wait "$pa"

field() {  # $1 = tag, $2 = cachegrind summary label (e.g. "I   refs"), prints the total
  grep -E "== $2:" "$tmp/$1.err" | head -1 | sed -E 's/.*: +([0-9,]+).*/\1/' | tr -d ,
}
bcasts() { grep -oE 'broadcasts=[0-9]+' "$tmp/$1.out" | head -1 | cut -d= -f2; }
nb=$(( $(bcasts b) - $(bcasts a) ))
[ "$nb" -gt 0 ] || { echo "cache_misses.sh: no broadcasts between t0 = $t0 and t1 = $t1" >&2; exit 1; }
ir=$(( $(field b "I   refs") - $(field a "I   refs") ))
d1=$(( $(field b "D1  misses") - $(field a "D1  misses") ))
ll_m=$(( $(field b "LLd misses") - $(field a "LLd misses") ))
awk -v nb="$nb" -v ir="$ir" -v d1="$d1" -v llm="$ll_m" -v ll="$ll" -v w="$*" -v t0="$t0" -v t1="$t1" 'BEGIN {
  printf "workload=\"%s\" t0=%s t1=%s broadcasts=%d ll_bytes=%d ir_per_broadcast=%.1f d1_misses_per_broadcast=%.2f ll_misses_per_broadcast=%.2f\n", w, t0, t1, nb, ll, ir / nb, d1 / nb, llm / nb
}'
