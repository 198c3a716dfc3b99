#!/usr/bin/env bash
# bench/work_scaling.sh - the work per broadcast of one workload at several n: cachegrind's
# instructions (and simulated last-level misses) per broadcast between two horizons, through
# cache_misses.sh. Instruction counts are deterministic where this VM's times swing by 30-50 %,
# so they separate what the algorithm does per broadcast (it must not grow with n: issue 5's
# "cost grows only with the work") from what the memory system charges for it (bench/README.md,
# "The missed targets").
#
#   bench/work_scaling.sh [--bench PATH] [--ll BYTES] [--t0 T] [--t1 T] [--sizes "N ..."]
#                         [--max-ratio R] [-- ARGS...]
#
#   --sizes "N ..."  the n of each run (default "1000 10000 100000"), smallest first
#   --max-ratio R    exit 1 unless instructions per broadcast at the last n are at most R times
#                    those at the first (a check for ctest: an O(n) loop per broadcast fails it)
#   ARGS             bench_run's arguments without --n and --t-end (default: W3 --physical off)
#   --bench, --ll, --t0, --t1: as for cache_misses.sh
#
# Prints one line per n (cache_misses.sh's) and then
#   ir_ratio=X ll_misses=A->B sizes="N ..." [max_ratio=R verdict=within|exceeded]
# Needs valgrind (apt-get install -y valgrind); about 30 s per run at n = 1e5, 1 s at 1e3.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
pass=()
sizes="1000 10000 100000"
max_ratio=""
while [ $# -gt 0 ]; do
  case "$1" in
    --bench | --ll | --t0 | --t1)
      [ $# -ge 2 ] || { echo "work_scaling.sh: $1 needs a value" >&2; exit 2; }
      pass+=("$1" "$2"); shift 2 ;;
    --sizes)
      [ $# -ge 2 ] || { echo "work_scaling.sh: --sizes needs a value, e.g. \"1000 10000\"" >&2; exit 2; }
      sizes=$2; shift 2 ;;
    --max-ratio)
      [ $# -ge 2 ] || { echo "work_scaling.sh: --max-ratio needs a value, e.g. 1.5" >&2; exit 2; }
      max_ratio=$2; shift 2 ;;
    --) shift; break ;;
    -h | --help) sed -n '2,20p' "$0"; exit 0 ;;
    *) echo "work_scaling.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
args=("$@")
[ ${#args[@]} -gt 0 ] || args=(W3 --physical off)

read -r -a ns <<< "$sizes"
[ ${#ns[@]} -ge 2 ] || { echo "work_scaling.sh: --sizes needs at least two n, got '$sizes'" >&2; exit 2; }
for n in "${ns[@]}"; do
  [[ "$n" =~ ^[1-9][0-9]*$ ]] ||
    { echo "work_scaling.sh: --sizes: '$n' is not a positive integer" >&2; exit 2; }
done
if [ -n "$max_ratio" ] && ! [[ "$max_ratio" =~ ^[0-9]+([.][0-9]+)?$ ]]; then
  echo "work_scaling.sh: --max-ratio: '$max_ratio' is not a positive number" >&2
  exit 2
fi

irs=()
lls=()
for n in "${ns[@]}"; do
  line=$(bash "$here/cache_misses.sh" "${pass[@]}" -- "${args[0]}" --n "$n" "${args[@]:1}")
  echo "$line"
  irs+=("$(sed -E 's/.* ir_per_broadcast=([0-9.]+).*/\1/' <<< "$line")")
  lls+=("$(sed -E 's/.* ll_misses_per_broadcast=(-?[0-9.]+).*/\1/' <<< "$line")")
done

first=${irs[0]}
last=${irs[${#irs[@]} - 1]}
awk -v a="$first" -v b="$last" -v la="${lls[0]}" -v lb="${lls[${#lls[@]} - 1]}" \
    -v s="$sizes" -v r="$max_ratio" 'BEGIN {
  ratio = b / a
  printf "ir_ratio=%.3f ll_misses=%s->%s sizes=\"%s\"", ratio, la, lb, s
  if (r == "") { printf "\n"; exit 0 }
  if (ratio <= r + 0) { printf " max_ratio=%s verdict=within\n", r; exit 0 }
  printf " max_ratio=%s verdict=exceeded\n", r
  exit 1
}'
