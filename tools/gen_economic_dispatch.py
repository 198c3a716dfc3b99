#!/usr/bin/python3
"""Generate the paper's Example 2 (distributed economic dispatch, 59 generators).

Writes network.yaml, problem.yaml, config.yaml, config_regular.yaml,
config_static.yaml, kkt_optimum.csv and README.md into --out (default
examples/economic_dispatch_118 next to this script's repository root).

All data are drawn from random.Random(--seed) in a fixed order, so the same seed
gives byte-identical files.  The paper (after Yi, Hong & Liu 2016, Example 5.2)
gives only ranges, not the per-generator data; the ranges used are:

  generation cost f_i(P) = a P^2 + b P + c,        a in [0.0024, 0.0679]
  transfer cost   g_i(P - Pd) = a'(P - Pd)^2        b in [8.3391, 37.6968]
                                + b'(P - Pd) + c'   c in [6.78, 74.33]
  (a', b', c' in the same ranges as a, b, c)        Pd in [0, 300] MW
  plant dP/dt = r P + s u,                          r in [5, 10], s in [7, 8]

Run:  /usr/bin/python3 tools/gen_economic_dispatch.py [--seed N] [--out DIR]
"""

import argparse
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dispatch_common as dc  # noqa: E402

N_GEN = 59
CHORDS = [(1, 4), (15, 25), (25, 35), (35, 45), (45, 50)]
A_RANGE = (0.0024, 0.0679)
B_RANGE = (8.3391, 37.6968)
C_RANGE = (6.78, 74.33)
PD_RANGE = (0.0, 300.0)
R_RANGE = (5.0, 10.0)
S_RANGE = (7.0, 8.0)
# Model errors, drawn by the simulator from the config's seed (unknown to the
# controller): dP/dt = (r + dr) P + (s + ds) u.
DR_RANGE = (-0.5, 0.5)
DS_RANGE = (-0.3, 0.3)
EPS = 0.005                     # observer eps of the paper's Example 2

# COST_SCALE multiplies every f_i in the simulator (same minimiser, different speed).
# The curvatures f_i'' = 2 a_tot are tiny (M_lo ~ 0.01), so at cost_scale 1 the
# primal modes decay with time constants ~ 1 / (cost_scale * M_lo) ~ 100 s.  Raising
# cost_scale speeds them up, but the balance row is normalised to |c| = 1 over 59
# generators, and the dual (mu) mode then slows down like 1 / (cost_scale * M).
# The generator prints the slowest rate of the continuous flow for COST_SCALE and
# the best value of this trade-off: for the default seed the best is about 20
# (slowest time constant 2.6 s; 5.1 s at 50).  To be tuned once the simulator runs
# (etopt_sim --set simulation.cost_scale=...).
COST_SCALE = 20.0

# The paper changes the network at t = 2, 3, 4.  With the balance row normalised the
# optimisation layer cannot settle in 1 s (slowest time constant >= ~2.6 s for any
# cost_scale, see above), so the timeline is stretched by TIME_SCALE to keep the
# paper's proportions and let each change settle: changes at 20, 30, 40 s.
# TIME_SCALE = 1 gives the paper's literal timeline.
TIME_SCALE = 10.0
T_LOAD = 2.0 * TIME_SCALE       # +-20 % load change in N_LOAD areas
T_COST = 3.0 * TIME_SCALE       # a_i +0..50 % (N_COST_A gens), b_i -50..0 % (N_COST_B)
T_DISCONNECT = 4.0 * TIME_SCALE  # two generators leave
T_END = 5.0 * TIME_SCALE
T_END_STATIC = 4.0 * TIME_SCALE  # config_static.yaml (no changes; eps sweep)
N_LOAD = 18
N_COST_A = 18
N_COST_B = 18
LOAD_CHANGE = 0.2
A_INCREASE = 0.5
B_DECREASE = 0.5


def draw(rng, lo_hi, digits):
    return round(rng.uniform(*lo_hi), digits)


def draw_generators(rng, ids):
    """Per generator, in this order: a, a', b, b', c, c', Pd, r, s."""
    gens = []
    for gid in ids:
        gens.append({
            'id': gid,
            'a': draw(rng, A_RANGE, 6), 'a2': draw(rng, A_RANGE, 6),
            'b': draw(rng, B_RANGE, 4), 'b2': draw(rng, B_RANGE, 4),
            'c': draw(rng, C_RANGE, 2), 'c2': draw(rng, C_RANGE, 2),
            'pd': draw(rng, PD_RANGE, 2),
            'r': draw(rng, R_RANGE, 3), 's': draw(rng, S_RANGE, 3),
        })
    return gens


def merged(gen, pd):
    """a_tot, b_tot, c_tot of f_i(z) + g_i(z - pd) = a_tot z^2 + b_tot z + c_tot."""
    a_tot = gen['a'] + gen['a2']
    b_tot = gen['b'] + gen['b2'] - 2.0 * gen['a2'] * pd
    c_tot = gen['c'] + gen['c2'] + gen['a2'] * pd ** 2 - gen['b2'] * pd
    return dc.rounded(a_tot), dc.rounded(b_tot), dc.rounded(c_tot)


def generate(seed):
    """Draw the data and the scenario.  Returns a dict with everything to write."""
    rng = random.Random(seed)
    ids = ['g%d' % (k + 1) for k in range(N_GEN)]
    gens = draw_generators(rng, ids)
    initial = [dict(g) for g in gens]
    edges = dc.ring_with_chords(ids, CHORDS)
    if not dc.is_connected(ids, edges):
        raise RuntimeError('ring plus chords is not connected')

    # Phase 0: the initial problem.
    phases = []
    pd = [g['pd'] for g in gens]
    coeffs = [merged(g, g['pd']) for g in gens]
    phases.append(('initial', list(coeffs), dc.rounded(sum(pd)), set()))
    scenario = []

    # t = T_LOAD: +-20 % load in N_LOAD areas.  The transfer cost depends on Pd, so
    # the merged b and c of those generators change too; the rhs becomes the new total.
    areas = sorted(rng.sample(range(N_GEN), N_LOAD))
    load_events = []
    for k in areas:
        sign = rng.choice((-1.0, 1.0))
        pd[k] = round(pd[k] * (1.0 + sign * LOAD_CHANGE), 4)
        coeffs[k] = merged(gens[k], pd[k])
        load_events.append((k, sign))
    demand = dc.rounded(sum(pd))
    scenario.append((T_LOAD, 'rhs', {'constraint': 'balance', 'value': demand},
                     'load change: total demand %.4f MW' % demand))
    for k, sign in load_events:
        a_tot, b_tot, c_tot = coeffs[k]
        scenario.append((T_LOAD, 'cost',
                         {'agent': ids[k], 'b': b_tot, 'c': c_tot},
                         'Pd %+d %%: %.2f -> %.4f MW'
                         % (round(100 * sign * LOAD_CHANGE), gens[k]['pd'], pd[k])))
    phases.append(('after load change', list(coeffs), demand, set()))

    # t = T_COST: generation cost a_i +0..50 % for N_COST_A generators and
    # b_i -50..0 % for another N_COST_B; the merged a_tot / b_tot follow.
    chosen = rng.sample(range(N_GEN), N_COST_A + N_COST_B)
    set_a = sorted(chosen[:N_COST_A])
    set_b = sorted(chosen[N_COST_A:])
    cost_events = []
    for k in set_a:
        factor = 1.0 + rng.uniform(0.0, A_INCREASE)
        old = gens[k]['a']
        gens[k]['a'] = round(old * factor, 6)
        coeffs[k] = merged(gens[k], pd[k])
        cost_events.append((k, {'agent': ids[k], 'a': coeffs[k][0]},
                            'generation a %.6f -> %.6f (%+.1f %%), merged a_tot'
                            % (old, gens[k]['a'], 100 * (factor - 1))))
    for k in set_b:
        factor = 1.0 - rng.uniform(0.0, B_DECREASE)
        old = gens[k]['b']
        gens[k]['b'] = round(old * factor, 4)
        coeffs[k] = merged(gens[k], pd[k])
        cost_events.append((k, {'agent': ids[k], 'b': coeffs[k][1]},
                            'generation b %.4f -> %.4f (%+.1f %%), merged b_tot'
                            % (old, gens[k]['b'], 100 * (factor - 1))))
    cost_events.sort(key=lambda ev: ev[0])
    for _, entry, note in cost_events:
        scenario.append((T_COST, 'cost', entry, note))
    phases.append(('after cost change', list(coeffs), demand, set()))

    # t = T_DISCONNECT: two generators leave; redraw until ring + chords stays
    # connected (a ring minus two non-adjacent nodes falls apart unless a chord
    # bridges the two arcs).
    attempts = []
    while True:
        pair = sorted(rng.sample(range(N_GEN), 2))
        ok = dc.is_connected(ids, edges, [ids[k] for k in pair])
        attempts.append((pair, ok))
        if ok:
            break
    gone = [ids[k] for k in pair]
    scenario.append((T_DISCONNECT, 'disconnect', gone,
                     'graph stays connected (BFS); draw %d' % len(attempts)))
    phases.append(('after disconnect', list(coeffs), demand, set(pair)))

    # KKT optimum of each phase.
    optima = []
    for name, co, dem, off in phases:
        on = [k for k in range(N_GEN) if k not in off]
        lam, z = dc.kkt_dispatch([co[k][0] for k in on], [co[k][1] for k in on], dem)
        full = [None] * N_GEN
        for k, zk in zip(on, z):
            full[k] = float(zk)
        cost = sum(co[k][0] * full[k] ** 2 + co[k][1] * full[k] + co[k][2] for k in on)
        optima.append({'name': name, 'lambda': lam, 'x': full, 'demand': dem,
                       'cost': cost, 'off': off})
    return {'seed': seed, 'ids': ids, 'initial': initial, 'edges': edges,
            'phases': phases, 'optima': optima, 'scenario': scenario,
            'attempts': attempts, 'gone': gone, 'areas': areas,
            'set_a': set_a, 'set_b': set_b}


def yaml_entry(value):
    if isinstance(value, dict):
        items = []
        for key, val in value.items():
            items.append('%s: %s' % (key, val if isinstance(val, str) else dc.fmt(val)))
        return '{' + ', '.join(items) + '}'
    return dc.yaml_list(value)


def scenario_yaml(scenario):
    lines = ['# Timeline of the paper\'s Example 2 (t = 2, 3, 4 s in the paper, stretched',
             '# by TIME_SCALE = %g in the generator; docs ALGORITHM.md section 4.5):'
             % TIME_SCALE,
             '#   t = %g: +-%d %% load in %d random areas: new rhs and, because the'
             % (T_LOAD, round(100 * LOAD_CHANGE), N_LOAD),
             '#          transfer cost depends on Pd, new merged b and c of those agents;',
             '#   t = %g: generation a_i +0..%d %% (%d generators), b_i -%d..0 %% '
             '(another %d),' % (T_COST, round(100 * A_INCREASE), N_COST_A,
                               round(100 * B_DECREASE), N_COST_B),
             '#          written as the new merged a_tot / b_tot;',
             '#   t = %g: two generators disconnect (a generator outage: the remaining'
             % T_DISCONNECT,
             '#          ones take over their share; the demand is unchanged).',
             '# Entries with the same `at` are one change (one scenario broadcast).',
             'scenario:']
    for at, kind, entry, note in scenario:
        lines.append('  - at: %s' % dc.fmt(at))
        lines.append('    %s: %s   # %s' % (kind, yaml_entry(entry), note))
    return '\n'.join(lines) + '\n'


def config_yaml(data, lagrangian, out_dir, with_scenario, title):
    rate = dc.slowest_rate([c[0] for c in data['phases'][0][1]], COST_SCALE,
                           lagrangian == 'augmented')
    lines = ['# %s' % title,
             '# Generated by tools/gen_economic_dispatch.py --seed %d; see README.md.'
             % data['seed'],
             'network: network.yaml',
             'problem: problem.yaml',
             'seed: 1                      # draws of the model errors dr, ds '
             '(network.yaml)',
             'simulation:',
             '  t_end: %s' % dc.fmt(T_END if with_scenario else T_END_STATIC),
             '  output_dt: 0.01',
             '  lagrangian: %s' % lagrangian]
    if lagrangian == 'augmented':
        lines += ['  # the balance row couples all 59 generators, the ring + chords '
                  'graph is not',
                  '  # a clique: run the augmented Lagrangian anyway (warning, not '
                  'error)',
                  '  require_compatibility: false']
    lines += ['  # same minimiser; slowest mode of the continuous flow at this scale: '
              '%.3g 1/s' % rate,
              '  # (time constant %.2g s); see COST_SCALE in the generator'
              % (1.0 / rate),
              '  cost_scale: %s' % dc.fmt(COST_SCALE),
              '  trigger:',
              '    rule: decentralized',
              '    gamma: auto',
              '    r_min: auto',
              'output:',
              '  dir: %s' % out_dir]
    text = '\n'.join(lines) + '\n'
    if with_scenario:
        text += scenario_yaml(data['scenario'])
    return text


def network_text(data):
    header = """\
# The paper's Example 2: 59 generators of a 118-bus system (synthetic data drawn
# from the paper's ranges by tools/gen_economic_dispatch.py --seed %d; do not edit,
# regenerate).
# Plant of generator i:  dP/dt = (r + dr) P + (s + ds) u  with nominal r in [5, 10]
# (unstable open loop, stabilised by the ADRC controller) and s in [7, 8]; the
# model errors dr in [%g, %g], ds in [%g, %g] are drawn by the simulator from
# the config's seed and unknown to the controller (rho_b = the ds bound).
# x0 = Pd_i: each area starts by covering its own load (feasible start).
# Graph: ring g1-g2-...-g59-g1 plus the paper's chords %s.
""" % (data['seed'], DR_RANGE[0], DR_RANGE[1], DS_RANGE[0], DS_RANGE[1],
       ', '.join('(%d,%d)' % c for c in CHORDS))
    agents = []
    for g in data['initial']:
        agents.append({'id': g['id'], 'x0': g['pd'], 'r': g['r'], 's': g['s'],
                       'dr': DR_RANGE, 'ds': DS_RANGE})
    return dc.network_yaml(header, EPS, agents, data['edges'])


def problem_text(data):
    header = """\
# The paper's Example 2: distributed economic dispatch, 59 generators (synthetic data
# drawn from the paper's ranges by tools/gen_economic_dispatch.py --seed %d).
# Area i has a generation cost f_i(P) = a P^2 + b P + c and a transfer cost
# g_i(P - Pd) = a' (P - Pd)^2 + b' (P - Pd) + c'.  The simulator takes one quadratic
# per agent, so each cost below is the expansion  f_i(z) + g_i(z - Pd) =
#     a_tot z^2 + b_tot z + c_tot  with
#     a_tot = a + a'
#     b_tot = b + b' - 2 a' Pd
#     c_tot = c + c' + a' Pd^2 - b' Pd
# The comment above each cost gives a, a', b, b', c, c' and Pd.
# Constraint: sum_i P_i = sum_i Pd_i (the total load).
# No generator limits: the problem has only the balance equality, as in the paper,
# so an optimum may lie outside [0, Pmax] (see README.md).
""" % data['seed']
    costs = []
    for g, (a_tot, b_tot, c_tot) in zip(data['initial'], data['phases'][0][1]):
        costs.append({'id': g['id'], 'a': a_tot, 'b': b_tot, 'c': c_tot,
                      'comment': "a=%g a'=%g b=%g b'=%g c=%g c'=%g Pd=%g"
                      % (g['a'], g['a2'], g['b'], g['b2'], g['c'], g['c2'],
                         g['pd'])})
    return dc.problem_yaml(header, costs, data['phases'][0][2],
                           'total load sum_i Pd_i (MW)')




def kkt_csv(data):
    names = ['initial', 'after_load', 'after_cost', 'after_disconnect']
    lines = ['generator,' + ','.join(names)]
    for k, gid in enumerate(data['ids']):
        cells = []
        for opt in data['optima']:
            value = opt['x'][k]
            cells.append('' if value is None else repr(round(value, 9)))
        lines.append(gid + ',' + ','.join(cells))
    return '\n'.join(lines) + '\n'


def timescale_lines(data):
    a_tot = [c[0] for c in data['phases'][0][1]]
    m_lo = 2.0 * min(a_tot)
    m_hi = 2.0 * max(a_tot)
    out = []
    for aug in (True, False):
        name = 'augmented' if aug else 'regular'
        rate = dc.slowest_rate(a_tot, COST_SCALE, aug)
        best, best_rate = dc.best_cost_scale(a_tot, aug)
        out.append('%s Lagrangian: slowest rate %.3g 1/s (time constant %.2f s) at '
                   'cost_scale %g; best cost_scale %.3g gives %.3g 1/s (%.2f s)'
                   % (name, rate, 1.0 / rate, COST_SCALE, best, best_rate,
                      1.0 / best_rate))
    gamma = 0.9 * dc.admissible_gamma(COST_SCALE * m_lo, COST_SCALE * m_hi)
    out.append('M_lo = %.5g, M_hi = %.5g (unscaled); at cost_scale %g: M_lo = %.4g, '
               'M_hi = %.4g, gamma auto = 0.9 x bound = %.4g s'
               % (m_lo, m_hi, COST_SCALE, COST_SCALE * m_lo, COST_SCALE * m_hi,
                  gamma))
    return out


def reference_lines(data, augmented):
    phases = []
    for _, co, dem, off in data['phases']:
        phases.append(([c[0] for c in co], [c[1] for c in co], dem, off))
    starts = [0.0, T_LOAD, T_COST, T_DISCONNECT, T_END]
    durations = [t1 - t0 for t0, t1 in zip(starts[:-1], starts[1:])]
    x0 = [g['pd'] for g in data['initial']]
    ref = dc.continuous_reference(phases, x0, durations, COST_SCALE, augmented)
    out = []
    for (name, _, _, _), t1, r in zip(data['phases'], starts[1:], ref):
        out.append('t = %4g  %-18s max |y - y*| = %9.4g MW   sum (y - y*)^2 = %9.4g MW^2'
                   % (t1, name, r['max_abs_y_error'], r['distance']))
    return out


def summary_lines(data):
    out = []
    for opt in data['optima']:
        xs = [v for v in opt['x'] if v is not None]
        neg = sum(1 for v in xs if v < 0)
        out.append('%-18s D = %10.4f MW  lambda = %9.5f $/MWh  P* in [%9.3f, %9.3f]  '
                   'cost = %.2f $/h  negative P*: %d'
                   % (opt['name'], opt['demand'], opt['lambda'], min(xs), max(xs),
                      opt['cost'], neg))
    return out


README = """\
# Example 2: distributed economic dispatch, 59 generators (IEEE 118-bus)

The paper's Example 2 (after Yi, Hong & Liu 2016, Example 5.2): 59 control areas,
area i has a generator P_i with generation cost f_i(P) = a P^2 + b P + c and a
transfer cost g_i(P - Pd_i) = a'(P - Pd_i)^2 + b'(P - Pd_i) + c' for its local load
Pd_i. The generators must together supply the total load,

    minimize  sum_i f_i(P_i) + g_i(P_i - Pd_i)   subject to  sum_i P_i = sum_i Pd_i,

while each P_i is produced by an uncertain plant dP_i/dt = (r_i + dr_i) P_i +
(s_i + ds_i) u_i controlled by the paper's ADRC observer (eps = {eps}). Neither
the paper nor Yi et al. publish the per-area data, only ranges, so the data here
are drawn from those ranges by `tools/gen_economic_dispatch.py --seed {seed}`
(a, a' in [0.0024, 0.0679], b, b' in [8.3391, 37.6968], c, c' in [6.78, 74.33],
Pd in [0, 300], r in [5, 10], s in [7, 8]; model errors dr in [{dr0}, {dr1}],
ds in [{ds0}, {ds1}] drawn by the simulator from the config's `seed`).
**Do not edit the files by hand: change the script and regenerate.** For real
generator data see `../economic_dispatch_iit54/`.

## Files

| file | content |
| --- | --- |
| `network.yaml` | 59 agents g1..g59: x0 = Pd_i, plant p = "r*x", b = s, errors dr, ds; observer eps {eps}; ring g1-...-g59-g1 plus chords {chords} |
| `problem.yaml` | one merged quadratic per generator (a_tot = a + a', b_tot = b + b' - 2 a' Pd, c_tot = c + c' + a' Pd^2 - b' Pd; the raw coefficients are in the comments), constraint `balance` |
| `config.yaml` | augmented Lagrangian (`require_compatibility: false`: the balance row couples all generators, the graph is not a clique), decentralised trigger, cost_scale {cost_scale}, t_end {t_end}, the scenario below; output in `out/` |
| `config_regular.yaml` | the same with `lagrangian: regular` (needs no compatibility; see the reference run below for its speed); output in `out_regular/` |
| `config_static.yaml` | no scenario, t_end {t_static}: for the eps sweep of the paper's Fig. "Effect of eps"; output in `out_static/` |
| `kkt_optimum.csv` | the KKT optimum P_i* of each phase (empty cell: disconnected) |

## Run

From the repository root, after building:

    build/apps/etopt_sim/etopt_sim examples/economic_dispatch_118/config.yaml
    tools/etopt-plot examples/economic_dispatch_118/out

Compare the two Lagrangians:

    build/apps/etopt_sim/etopt_sim examples/economic_dispatch_118/config_regular.yaml
    tools/etopt-plot examples/economic_dispatch_118/out examples/economic_dispatch_118/out_regular --labels augmented regular --out examples/economic_dispatch_118/out

Distance to the optimum of the phase in force (the optima of kkt_optimum.csv):

    tools/plot_scenario_distance.py --optimum examples/economic_dispatch_118/kkt_optimum.csv \\
      --changes {t_load} {t_cost} {t_disc} --labels augmented regular --out dist.png \\
      examples/economic_dispatch_118/out examples/economic_dispatch_118/out_regular

The eps sweep of the paper's Fig. "Effect of eps_i" (config_static.yaml, eps from
0.001 to 0.05, with and without a persistent disturbance; see below):

    tools/eps_sweep.sh            # outputs and plots in build/eps_sweep/

`tools/reproduce_paper.sh` runs all of it and writes the figures of
docs/paper-reproduction.md.

## Augmented or regular Lagrangian: require_compatibility: false

The single balance row couples all 59 generators. The augmented Lagrangian's term
-c_i (C y~ - d) in agent i's gradient needs the broadcast value of every generator,
so compatibility (ALGORITHM.md section 1) asks for a complete graph (1711 edges);
the paper's ring + chords has 64. etopt_sim then refuses the augmented form unless
`require_compatibility: false`, which turns the error into a warning and lets every
agent read the broadcast values of non-neighbours too: the augmented run is a
reference of what the paper's algorithm would do on this problem, not something
the ring can carry. `lagrangian: regular` drops that term: a generator needs only
its own y and the multiplier mu~ of the balance row, broadcast by the row's virtual
agent. That is truly distributed, but note what the graph is then: the virtual
agent is adjacent to all 59 generators (it needs C y~ - d), so it acts as a hub in
both forms, and the ring + chords only defines the neighbourhoods of the sync rule
and the connectivity check at the disconnection.

Measured (etopt_sim, seed 1, config_static.yaml with `--set simulation.t_end=60` and the
`lagrangian` overridden),
max_i |P_i - P_i*| at t:

```
t [s]       10        20        40          60
augmented   295 MW    11.9 MW   0.0073 MW   1.9e-06 MW
regular     190 MW    7.14 MW   0.012 MW    2.0e-05 MW
```

The regular form is ahead in the transient, the augmented one has the faster
slowest mode (time constants 2.6 s and 3.1 s, see below), so it wins in the end.

## Simulation results (etopt_sim, seed 1)

`summary.json` `scenario_errors` (max_i |P_i - P_i*| just before each change,
against the optimum in force before it) and the distance at t_end:

```
                   before {t_load}  before {t_cost}  before {t_disc}  t_end = {t_end}   broadcasts
augmented          11.9 MW    0.737 MW   21.6 MW    0.585 MW     201388
regular            7.14 MW    0.612 MW   16.3 MW    0.344 MW     201388
```

(max |x - y*| of the plant states; y is within 1 % of it.) Every agent and the
balance row broadcast every gamma = 0.01481 s: with one gamma for all agents the
decentralised rule is periodic sampling (docs/paper-reproduction.md). The
config_static.yaml run ends at max |P - P*| = 0.0073 MW after 162060 broadcasts.
The eps sweep on config_static.yaml: with the constant model errors of this
example the final distance hardly depends on eps (sum (P - y*)^2 = 1.15e-4 MW^2 at
eps = 0.001, 0.98e-4 at 0.05): the observer's extended state removes a constant
disturbance exactly and the distance is that of the optimisation layer. With a
persistent disturbance w_i(t) = 5 sin(2 t) MW/s on every plant it grows with eps as
the paper says (1.9e-4, 6.5e-4, 4.5e-3, 0.020, 0.095, 0.84 MW^2 for eps = 0.001,
0.002, 0.005, 0.01, 0.02, 0.05: |P - y| ~ eps).

## Scenario (config.yaml, config_regular.yaml)

- t = {t_load}: the load of {n_load} random areas changes by +20 % or -20 % (sign drawn
  per area). The `balance` rhs becomes the new total (`rhs: value:`), and since the
  transfer cost depends on Pd, each such area gets a `cost:` entry with its
  recomputed b_tot and c_tot. Areas:
  {areas}.
- t = {t_cost}: a_i x (1 + U[0, 0.5]) for 18 generators and b_i x (1 - U[0, 0.5]) for
  another 18 (generation cost; written as the new merged a_tot or b_tot). The
  larger a_i can exceed the M_hi used for gamma, which is kept (the simulator may
  warn). a changed: {set_a};
  b changed: {set_b}.
- t = {t_disc}: generators {gone} disconnect (a generator outage: the demand stays,
  the others take over). The ring + chords graph minus these two stays connected
  (checked by BFS in the script; with seed {seed} this was draw {draws}{rejected}).

## Expected result (KKT optimum, computed by the generator with numpy)

For quadratic costs the optimum is P_i* = (lambda - b_i) / (2 a_i) with
lambda = (D + sum_i b_i / (2 a_i)) / sum_i 1 / (2 a_i) (checked against a direct
solve of the KKT system). lambda is the marginal cost in $/MWh (the simulator's mu
is the multiplier of the normalised, cost-scaled problem: mu = -cost_scale x
sqrt(59) x lambda, up to its sign convention).

```
{summary}
```

There are no generator limits in the problem (the paper has only the balance
equality), so an expensive unit can get a negative P*; that is the optimum of the
stated problem. summary.json of a run reports the optimum in force at t_end
(phase "after disconnect" for config.yaml, "initial" for config_static.yaml) and
`scenario_errors` against the optimum just before each change.

Reference for the optimisation layer alone (rule `continuous`, `physical: false`,
closed-form solution of the linear flow; the event-triggered run is close to it),
cost_scale {cost_scale}, distance to the optimum of each phase at its end:

```
augmented Lagrangian (config.yaml):
{ref_aug}
regular Lagrangian (config_regular.yaml):
{ref_reg}
```

Time scales (linearised continuous primal-dual flow, normalised balance row):

```
{timescales}
```

cost_scale only changes the speed, not the minimiser. The curvatures 2 a_tot are
small (M_lo ~ 0.01), so at cost_scale 1 the primal modes need ~1/(cost_scale M_lo)
~ 100 s; a large cost_scale speeds those up but slows the dual (mu) mode, whose
rate falls like 1/(cost_scale M) because the single balance row is normalised to
norm 1 over 59 generators. cost_scale = {cost_scale} is near the best trade-off; it is
`COST_SCALE` in the generator and can be overridden per run with
`--set simulation.cost_scale=...`.

The paper changes the network at t = 2, 3 and 4 s. With the balance row normalised,
no cost_scale gives a slowest time constant below about 2.6 s, so 1 s between
changes would show none of them settled. The timeline is therefore stretched by
`TIME_SCALE` = {time_scale} in the generator (changes at {t_load}, {t_cost} and {t_disc} s, t_end
{t_end} s), which keeps the paper's proportions and leaves {phase_len} s between changes;
`TIME_SCALE = 1` regenerates the paper's literal timeline; measured with it
(etopt_sim, seed 1), max |P - P*| just before the changes at 2, 3 and 4 s is 1734,
1546 and 1147 MW and 943 MW at t_end = 5 s: nothing has settled.

{table}"""


def readme_text(data):
    ids = data['ids']
    rejected = ''
    bad = [p for p, ok in data['attempts'] if not ok]
    if bad:
        rejected = '; rejected before it: ' + ', '.join(
            '(%s, %s)' % (ids[p[0]], ids[p[1]]) for p in bad)
    columns = {}
    for opt in data['optima']:
        columns[opt['name']] = opt['x']
    table = dc.optimum_table(ids, columns, '### P_i* per generator (MW)')
    return README.format(
        eps=EPS, seed=data['seed'], dr0=DR_RANGE[0], dr1=DR_RANGE[1],
        ds0=DS_RANGE[0], ds1=DS_RANGE[1],
        chords=', '.join('(%d,%d)' % c for c in CHORDS),
        cost_scale='%g' % COST_SCALE, t_end='%g' % T_END, t_static='%g' % T_END_STATIC,
        t_load='%g' % T_LOAD, t_cost='%g' % T_COST, t_disc='%g' % T_DISCONNECT,
        n_load=N_LOAD, areas=', '.join(ids[k] for k in data['areas']),
        set_a=', '.join(ids[k] for k in data['set_a']),
        set_b=', '.join(ids[k] for k in data['set_b']),
        gone=' and '.join(data['gone']), draws=len(data['attempts']),
        rejected=rejected, summary='\n'.join(summary_lines(data)),
        timescales='\n'.join(timescale_lines(data)),
        phase_len='%g' % (T_COST - T_LOAD), table=table,
        time_scale='%g' % TIME_SCALE,
        ref_aug='\n'.join(reference_lines(data, True)),
        ref_reg='\n'.join(reference_lines(data, False)))


def main(argv=None):
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    parser = argparse.ArgumentParser(
        description='Generate the paper\'s Example 2 (economic dispatch, 59 '
        'generators) as etopt_sim input files from a fixed seed.')
    parser.add_argument('--seed', type=int, default=2024,
                        help='seed of random.Random for the data and the scenario '
                        '(default 2024, the committed example)')
    parser.add_argument('--out', default=os.path.join(root, 'examples',
                                                      'economic_dispatch_118'),
                        help='output folder (default examples/economic_dispatch_118)')
    args = parser.parse_args(argv)
    data = generate(args.seed)
    os.makedirs(args.out, exist_ok=True)
    files = {
        'network.yaml': network_text(data),
        'problem.yaml': problem_text(data),
        'config.yaml': config_yaml(data, 'augmented', 'out', True,
                                   'Example 2 with the paper\'s timeline of changes, '
                                   'augmented Lagrangian.'),
        'config_regular.yaml': config_yaml(data, 'regular', 'out_regular', True,
                                           'Example 2 with the paper\'s timeline of '
                                           'changes, regular Lagrangian.'),
        'config_static.yaml': config_yaml(data, 'augmented', 'out_static', False,
                                          'Example 2 without changes (for the eps '
                                          'sweep).'),
        'kkt_optimum.csv': kkt_csv(data),
        'README.md': readme_text(data),
    }
    for name, text in files.items():
        with open(os.path.join(args.out, name), 'w') as handle:
            handle.write(text)
    print('wrote %s into %s' % (', '.join(files), args.out))
    print('seed %d; disconnected at t = %g: %s (draw %d)'
          % (args.seed, T_DISCONNECT, ', '.join(data['gone']), len(data['attempts'])))
    for line in summary_lines(data) + timescale_lines(data):
        print(line)
    return 0


if __name__ == '__main__':
    sys.exit(main())
