#!/bin/sh
# Regenerates every figure and table of docs/paper-reproduction.md from the built
# etopt_sim: it builds nothing, runs the examples' configs (outputs in the examples'
# out*/ folders, scratch runs in build/reproduce/), plots them with tools/etopt-plot
# and writes the PNGs, the communication-study tables and the run summary into
# docs/figures/.  A few minutes on two cores (the Example 2 communication study is
# most of it; SKIP_ED_STUDY=1 leaves its committed files alone).
#
# usage: tools/reproduce_paper.sh            (from anywhere)
# env:   ETOPT_SIM   the simulator (default build/apps/etopt_sim/etopt_sim)
#        FIGURES     output folder (default docs/figures)
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SIM=${ETOPT_SIM:-$ROOT/build/apps/etopt_sim/etopt_sim}
FIG=${FIGURES:-$ROOT/docs/figures}
WORK=$ROOT/build/reproduce
PY=/usr/bin/python3
PLOT="$PY $ROOT/tools/etopt-plot --dpi 80"
EX1=$ROOT/examples/resource_allocation
EX2=$ROOT/examples/economic_dispatch_118
IIT=$ROOT/examples/economic_dispatch_iit54
[ -x "$SIM" ] || { echo "reproduce_paper: $SIM not found: build etopt_sim first" >&2; exit 1; }
$PY -c 'import matplotlib, numpy' || { echo "reproduce_paper: needs python3-matplotlib" >&2; exit 1; }
mkdir -p "$FIG" "$WORK"
SUMMARY=$FIG/runs.txt
: > "$SUMMARY"
# runs.txt is committed: no wall times, paths relative to the repository
tidy() { sed -e "s#$ROOT/##g" -e 's/, wall [0-9.e+-]* s//'; }
log() { echo "$*" | tidy | tee -a "$SUMMARY"; }
# run NAME ARGS...: one etopt_sim run, its closing line into runs.txt
run() {
  name=$1; shift
  line=$("$SIM" "$@" 2>/dev/null) || { echo "reproduce_paper: $name failed" >&2; exit 1; }
  log "$name: ${line#etopt_sim: }"
}
# plot NAME PLOT ARGS...: one etopt-plot figure, renamed into docs/figures/NAME
plot() {
  name=$1; which=$2; shift 2
  rm -rf "$WORK/plot" && mkdir -p "$WORK/plot"
  $PLOT --plots "$which" --out "$WORK/plot" "$@" > /dev/null
  mv "$WORK/plot/$which.png" "$FIG/$name"
  echo "wrote docs/figures/$name"
}

echo "== Example 1 (resource allocation)"
run "ex1 event-triggered, seed 1" "$EX1/config.yaml"
run "ex1 event-triggered, seed 2" "$EX1/config_seed2.yaml"
run "ex1 continuous, seed 1" "$EX1/config_continuous.yaml"
run "ex1 continuous, seed 2" "$EX1/config_continuous.yaml" --set seed=2 --out "$EX1/out_continuous_seed2"
run "ex1 heterogeneous gamma" "$EX1/config_heterogeneous.yaml"
run "ex1 mixed rule" "$EX1/config_mixed.yaml"
# The paper's scale (cost_scale 1: M_lo = 10, M_hi = 40) with gamma auto diverges (exit 3).
set +e
msg=$("$SIM" "$EX1/config.yaml" --set simulation.cost_scale=1 --out "$WORK/ex1_cost_scale_1" 2>&1)
code=$?
set -e
[ $code -eq 3 ] || { echo "reproduce_paper: cost_scale 1 run: expected exit 3, got $code" >&2; exit 1; }
log "ex1 cost_scale 1 (exit $code): $(echo "$msg" | grep -E 'numerical failure' | sed 's/^etopt_sim: //')"
log "  $(echo "$msg" | grep -E 'warning: stability' | sed 's/^etopt_sim: //')"

plot ex1_graph.png graph "$EX1/out" --labels "Example 1"
plot ex1_states.png states "$EX1/out" "$EX1/out_continuous" "$EX1/out_seed2" "$EX1/out_continuous_seed2" \
  --labels "seed 1: event-triggered" "seed 1: continuous" "seed 2: event-triggered" "seed 2: continuous" --tmax 12
plot ex1_triggers.png triggers "$EX1/out" "$EX1/out_heterogeneous" "$EX1/out_mixed" \
  --labels "one gamma (paper)" "heterogeneous gamma" "mixed rule"
plot ex1_triggers_zoom.png triggers "$EX1/out" "$EX1/out_heterogeneous" "$EX1/out_mixed" \
  --labels "one gamma (paper)" "heterogeneous gamma" "mixed rule" --tmin 5 --tmax 5.25
plot ex1_rate.png rate "$EX1/out" "$EX1/out_heterogeneous" "$EX1/out_mixed" \
  --labels "one gamma (paper)" "heterogeneous gamma" "mixed rule"

echo "== Example 2 (economic dispatch, 59 generators)"
run "ex2 static, augmented" "$EX2/config_static.yaml"
run "ex2 scenario, augmented" "$EX2/config.yaml"
run "ex2 scenario, regular" "$EX2/config_regular.yaml"
$PY - "$EX2/out/summary.json" "$EX2/out_regular/summary.json" <<'EOF' | tee -a "$SUMMARY"
import json, sys
for path, name in zip(sys.argv[1:], ('augmented', 'regular')):
    s = json.load(open(path))
    parts = ['t = %g: %.3g MW' % (e['at'], e['max_abs_x_error']) for e in s['scenario_errors']]
    parts.append('t_end = %g: %.3g MW' % (s['t_end'], s['max_abs_x_error']))
    print('ex2 %s: max |P - P*| before each change: %s' % (name, ', '.join(parts)))
EOF
plot ex2_states.png states "$EX2/out_static" --labels "Example 2: augmented, eps = 0.005" --tmax 25
plot ex2_scenario.png states "$EX2/out" "$EX2/out_regular" \
  --labels "augmented (require_compatibility: false)" "regular"
$PY "$ROOT/tools/plot_scenario_distance.py" --optimum "$EX2/kkt_optimum.csv" --changes 20 30 40 \
  --labels augmented regular --out "$FIG/ex2_scenario_distance.png" --dpi 80 \
  "$EX2/out" "$EX2/out_regular" | grep -v '^wrote' | tidy | tee -a "$SUMMARY"
echo "wrote docs/figures/ex2_scenario_distance.png"
"$ROOT/tools/eps_sweep.sh" "$WORK/eps_sweep" | grep -v '^wrote' | tidy | tee -a "$SUMMARY"
cp "$WORK/eps_sweep/w/sweep_distance.png" "$FIG/ex2_eps_distance.png"
cp "$WORK/eps_sweep/w/sweep_final.png" "$FIG/ex2_eps_final.png"
cp "$WORK/eps_sweep/const/sweep_final.png" "$FIG/ex2_eps_final_const.png"

echo "== IIT 54-unit system"
run "iit54 augmented" "$IIT/config.yaml"
run "iit54 regular" "$IIT/config_regular.yaml"

echo "== communication study"
$PY "$ROOT/tools/comm_study.py" --example resource_allocation --out "$FIG" \
  --work "$WORK/comm_study" > /dev/null
echo "wrote docs/figures/comm_study_resource_allocation.{md,csv,png}"
if [ "${SKIP_ED_STUDY:-0}" != 1 ]; then
  $PY "$ROOT/tools/comm_study.py" --example economic_dispatch_118 --out "$FIG" \
    --work "$WORK/comm_study" > /dev/null
  echo "wrote docs/figures/comm_study_economic_dispatch_118.{md,csv,png}"
fi
# keep the committed figures small
for f in "$FIG"/*.png; do
  size=$(wc -c < "$f")
  [ "$size" -lt 204800 ] || echo "reproduce_paper: warning: $f is $size bytes (> 200 KB)" >&2
done
echo "run summary: docs/figures/runs.txt"
