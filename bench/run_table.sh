#!/usr/bin/env bash
# bench/run_table.sh OUTDIR [BUILD] - every row of bench/README.md's table, raw outputs in OUTDIR
# (time_process.txt, bench_*.txt: Google Benchmark, run_*.txt + run_*.time: bench_run under
# GNU time, app_per_kink_*.txt: bench/app_per_kink.sh, bench_expression.txt, w4.txt, log.txt: the time and load
# average before each step). BUILD: the build
# folder (default build-bench), configured with
#   cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DETOPT_BUILD_BENCH=ON
#   cmake --build build-bench -j2 --target bench_driver bench_run bench_expression etopt_sim
# Takes about 35 minutes on the 2-core machine of bench/README.md.
set -u
out=${1:?usage: bench/run_table.sh OUTDIR [BUILD]}
mkdir -p "$out"
out=$(cd "$out" && pwd)
cd "$(dirname "$0")/.."
build=${2:-build-bench}
B=$build/bench
log() { echo "# $(date -u +%H:%M:%S) load $(cut -d' ' -f1-3 /proc/loadavg) :: $*" | tee -a "$out/log.txt"; }
log "start git $(git rev-parse --short HEAD)"
log "time_process"
bench/time_process.sh --sim "$build"/apps/etopt_sim/etopt_sim > "$out/time_process.txt" 2>&1
log "bench_driver small"
"$B"/bench_driver --benchmark_filter='^etopt/(W1|W2|W4)/|^etopt/W3/n:(1000|10000)/physical:[a-z]+/(plant:[a-z]+/)?manual|^B/W(1|2)/|^etopt/W3/n:(1000|10000)/physical:[a-z]+/t_end:0.1|^B/W3/n:1000/' \
  --benchmark_repetitions=5 --benchmark_report_aggregates_only=true > "$out/bench_small.txt" 2>&1
log "bench_driver W3 1e5 off"
"$B"/bench_driver --benchmark_filter='^etopt/W3/n:100000/physical:off/manual' \
  --benchmark_repetitions=3 --benchmark_report_aggregates_only=true > "$out/bench_1e5.txt" 2>&1
log "B W3 1e4"
"$B"/bench_driver --benchmark_filter='^B/W3/n:10000/' --benchmark_min_time=0 > "$out/bench_B1e4.txt" 2>&1
log "rss + threads"
for p in off exact; do
  for t in 1 2; do
    /usr/bin/time -v "$B"/bench_run W3 --n 100000 --physical $p --threads $t > "$out/run_1e5_${p}_t$t.txt" 2> "$out/run_1e5_${p}_t$t.time"
  done
done
# the thread speedup rows: five alternating repetitions each (the median is reported)
for r in 1 2 3 4 5; do
  for t in 1 2; do
    /usr/bin/time -v "$B"/bench_run W3 --n 100000 --physical odeint --t-end 0.5 --threads $t > "$out/run_1e5_odeint_t${t}_r$r.txt" 2> "$out/run_1e5_odeint_t${t}_r$r.time"
    /usr/bin/time -v "$B"/bench_run W3 --n 100000 --physical exact --t-end 1 --threads $t > "$out/run_1e5_exact1_t${t}_r$r.txt" 2> "$out/run_1e5_exact1_t${t}_r$r.time"
  done
done
# nonlinear plants (CubicPlant) on the odeint path at n = 1e5: the thread speedup, three pairs
for r in 1 2 3; do
  for t in 1 2; do
    /usr/bin/time -v "$B"/bench_run W3 --n 100000 --physical odeint --plant cubic --t-end 0.5 --threads $t > "$out/run_1e5_cubic_t${t}_r$r.txt" 2> "$out/run_1e5_cubic_t${t}_r$r.time"
  done
done
log "app per kink"
for p in cubic linear; do
  bench/app_per_kink.sh --bench "$B"/bench_run --sim "$build"/apps/etopt_sim/etopt_sim --plant $p --runs 5 > "$out/app_per_kink_$p.txt" 2>&1
done
log "expressions"
"$B"/bench_expression --benchmark_repetitions=3 --benchmark_report_aggregates_only=true > "$out/bench_expression.txt" 2>&1
log "W4 scaling"
for n in 100 1000 10000; do "$B"/bench_run W4 --n $n --physical off; "$B"/bench_run W4 --n $n --physical exact; done > "$out/w4.txt" 2>&1
log "done"
