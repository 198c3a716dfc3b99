#!/bin/sh
# eps sweep of Example 2 (the paper's Fig. "Effect of eps_i on convergence speed"):
# examples/economic_dispatch_118/config_static.yaml (no scenario, t_end 40 s) once per
# observer eps in 0.001 ... 0.05 (the same eps for every generator, as in the paper), in
# two variants:
#
#   const/  the example as it is: constant model errors dr, ds.  The observer's extended
#           state removes a constant disturbance exactly, so x - y -> 0 whatever eps and
#           the final distance is that of the optimisation layer (the same for every eps).
#   w/      the same plus a persistent disturbance w_i(t) = W sin(2 t) MW/s on every
#           plant (--set network.defaults.plant.w=...).  The observer now lags it by
#           O(eps): the final distance grows with eps - the paper's statement.
#
# Then tools/etopt-plot --sweep draws, for each variant, sweep_final.png (final
# sum_i (P_i - y_i*)^2 against eps) and sweep_distance.png (the distance against t,
# one curve per eps), and prints the table.
#
# usage: tools/eps_sweep.sh [OUT]       (default OUT = build/eps_sweep)
# env:   ETOPT_SIM (default build/apps/etopt_sim/etopt_sim), EPS_VALUES, W_AMPLITUDE (5)
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SIM=${ETOPT_SIM:-$ROOT/build/apps/etopt_sim/etopt_sim}
OUT=${1:-$ROOT/build/eps_sweep}
EPS_VALUES=${EPS_VALUES:-"0.001 0.002 0.005 0.01 0.02 0.05"}
W=${W_AMPLITUDE:-5}
CONFIG=$ROOT/examples/economic_dispatch_118/config_static.yaml
[ -x "$SIM" ] || { echo "eps_sweep: $SIM not found: build etopt_sim first" >&2; exit 1; }
mkdir -p "$OUT"
for variant in const w; do
  dirs=""
  for e in $EPS_VALUES; do
    d=$OUT/$variant/eps_$e
    if [ $variant = const ]; then
      "$SIM" "$CONFIG" --quiet --out "$d" --set network.defaults.observer.eps=$e
    else
      "$SIM" "$CONFIG" --quiet --out "$d" --set network.defaults.observer.eps=$e \
        --set "network.defaults.plant.w=$W*sin(2*t)"
    fi
    dirs="$dirs $d"
  done
  echo "== eps sweep, variant $variant (final distance sum_i (P_i(t_end) - y_i*)^2 in MW^2)"
  # shellcheck disable=SC2086
  /usr/bin/python3 "$ROOT/tools/etopt-plot" --sweep --sweep-key network.defaults.observer.eps \
    --out "$OUT/$variant" --dpi 90 $dirs
done
