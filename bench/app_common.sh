# bench/app_common.sh - sourced by app_per_kink.sh and app_threads.sh: the default programs
# (bench_run and etopt_sim of build-bench/), the options both take, the programs' check, a
# scratch folder removed at exit, and the readers of their outputs.

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bench="$repo/build-bench/bench/bench_run"
sim="$repo/build-bench/apps/etopt_sim/etopt_sim"

common_option() {  # option value: sets bench, sim, n, t_end or runs; 1 for another option
  case "$1" in
    --bench) bench=$2 ;;
    --sim) sim=$2 ;;
    --n) n=$2 ;;
    --t-end) t_end=$2 ;;
    --runs) runs=$2 ;;
    *) return 1 ;;
  esac
}
require_programs() {  # script name: exits 1 unless $bench and $sim are executables
  local exe
  for exe in "$bench" "$sim"; do
    if [ ! -x "$exe" ]; then
      echo "$1: $exe not found; build it first (bench/README.md)" >&2
      exit 1
    fi
  done
}
make_scratch() {  # sets scratch to a new folder, removed when the script exits
  scratch=$(mktemp -d)
  trap 'rm -rf "$scratch"' EXIT
}
field() {  # key text -> value of key=value
  tr ' ' '\n' <<< "$2" | sed -n "s/^$1=//p"
}
json() {  # key file -> number of "key": number
  sed -n "s/.*\"$1\": *\([-0-9.eE+]*\).*/\1/p" "$2" | head -1
}
median() {  # numbers... -> their median
  printf '%s\n' "$@" | sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'
}
