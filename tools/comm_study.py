#!/usr/bin/python3
"""comm_study.py: which trigger rules send fewer messages as the agents converge?

Runs the built etopt_sim on one of the paper's examples once per trigger rule and
parameter value (only --set overrides of the committed config), then writes

  OUT/comm_study_EXAMPLE.csv  one row per run: rule family, parameter, messages,
                              final and tail errors, broadcasts in each quarter of
                              the run
  OUT/comm_study_EXAMPLE.md   the tables: every family at the paper's default
                              parameter, every family tuned to the accuracy of the
                              paper's default run (fewest messages), and the
                              message-count table (event-triggered, periodic with
                              the longest period that reaches the same accuracy,
                              continuous)
  OUT/comm_study_EXAMPLE.png  left: broadcasts per second against t of each family
                              at equal accuracy; right: messages against tail error
                              of every run (the trade-off curve of each family)

Families (ALGORITHM.md section 4):
  one gamma       decentralized, gamma = f x admissible bound for every agent and
                  constraint (f = 0.9 is the paper's / etopt_sim's `gamma: auto`)
  heterogeneous   decentralized, gamma_a = f x bound x w_a with fixed weights w_a in
                  [0.5, 1] (so the sync rule acts)
  mixed           |e| >= c + gamma |g|, gamma auto, c = k x max|x*|
  mixed, large gamma  the same with gamma = the largest one-gamma value that still
                  reaches the accuracy target (above the admissible bound)
  absolute        |e| >= c, c = k x max|x*|
  periodic        every agent every T seconds
  centralized     the centralized rule with kappa = f x its admissible bound
  continuous      gamma = 0 (no sampling; messages are not countable)

Accuracy: "tail error" = max over the samples of the last WINDOW seconds of
max_i |x_i(t) - x_i*| (plant states, from traces.csv).  It is robust against the
phase of the slowly decaying oscillation, which makes the error at t_end alone jump
up and down with the parameter.  Messages = every broadcast of the run (real agents'
y and virtual agents' mu, init included; one broadcast = one message to all
neighbours).  For each family the parameter is searched (grid, then bisection) for
the fewest messages with tail error <= the tail error of the paper's default run.

Usage (from the repository root, after building etopt_sim):
  tools/comm_study.py                       # Example 1, writes docs/figures/
  tools/comm_study.py --example economic_dispatch_118 --out /tmp/study
"""

import argparse
import csv
import json
import math
import os
import subprocess
import sys

import numpy as np

import matplotlib
matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

EXAMPLES = {
    # Example 1 at the example's cost_scale 0.03, t_end 20 (tail window = last 2 s).
    'resource_allocation': {
        'config': 'examples/resource_allocation/config.yaml',
        't_end': 20.0, 'window': 2.0, 'sets': [],
        'gamma_factors': (0.25, 0.5, 0.9, 1.0), 'gamma_steps': 7,
        'mixed_k': (1e-7, 1e-6, 3e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3),
        'absolute_k': (3e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3),
    },
    # Example 2 without the scenario (config_static.yaml: t_end 40, last 4 s).
    'economic_dispatch_118': {
        'config': 'examples/economic_dispatch_118/config_static.yaml',
        't_end': 40.0, 'window': 4.0, 'sets': [],
        # coarser than Example 1: small gammas and thresholds mean millions of messages
        'gamma_factors': (0.9, 1.0), 'gamma_steps': 5,
        'mixed_k': (1e-5, 3e-5, 1e-4, 3e-4, 1e-3),
        'absolute_k': (3e-4, 1e-3, 3e-3),
    },
    'economic_dispatch_iit54': {
        'config': 'examples/economic_dispatch_iit54/config.yaml',
        't_end': 30.0, 'window': 3.0, 'sets': [],
        'gamma_factors': (0.9, 1.0), 'gamma_steps': 5,
        'mixed_k': (1e-5, 3e-5, 1e-4, 3e-4, 1e-3),
        'absolute_k': (3e-4, 1e-3, 3e-3),
    },
}

FAMILIES = ('one gamma', 'heterogeneous', 'mixed', 'mixed, large gamma', 'absolute',
            'periodic', 'centralized', 'continuous')
COLOURS = {'one gamma': 'tab:blue', 'heterogeneous': 'tab:orange', 'mixed': 'tab:green',
           'mixed, large gamma': 'tab:olive',
           'absolute': 'tab:red', 'periodic': 'tab:purple', 'centralized': 'tab:brown',
           'continuous': 'black'}
MARKERS = {'one gamma': 'o', 'heterogeneous': 's', 'mixed': '^', 'mixed, large gamma': '<',
           'absolute': 'v',
           'periodic': 'x', 'centralized': 'D', 'continuous': '*'}
PARAM_NAME = {'one gamma': 'gamma', 'heterogeneous': 'gamma_max', 'mixed': 'c',
              'mixed, large gamma': 'c',
              'absolute': 'c', 'periodic': 'T', 'centralized': 'kappa',
              'continuous': '-'}


def yaml_map(mapping):
    return '{' + ', '.join('%s: %.17g' % (k, v) for k, v in mapping.items()) + '}'


class Study:
    def __init__(self, args):
        self.args = args
        self.spec = EXAMPLES[args.example]
        self.config = os.path.join(ROOT, self.spec['config'])
        self.t_end = args.t_end or self.spec['t_end']
        self.window = self.spec['window'] * self.t_end / self.spec['t_end']
        self.work = os.path.join(args.work, args.example)
        self.runs = []
        self.count = 0

    # ------------------------------------------------------------ one run
    def run(self, family, param, sets):
        """Run etopt_sim with the overrides; return a result dict (status failed on
        a non-zero exit, e.g. exit 3 for divergence)."""
        self.count += 1
        out = os.path.join(self.work, 'run%03d' % self.count)
        cmd = [self.args.sim, self.config, '--out', out, '--quiet',
               '--set', 'simulation.t_end=%.17g' % self.t_end,
               '--set', 'simulation.output_dt=%.17g' % self.args.output_dt]
        for s in self.spec['sets'] + sets:
            cmd += ['--set', s]
        proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              universal_newlines=True)
        res = {'family': family, 'param': param, 'sets': ' '.join(sets), 'folder': out,
               'exit': proc.returncode}
        try:
            with open(os.path.join(out, 'summary.json')) as handle:
                summary = json.load(handle)
        except (OSError, ValueError):
            summary = {}
        res['summary'] = summary
        if proc.returncode != 0 or summary.get('status') != 'ok':
            res.update(status='failed', reason=(summary.get('reason') or
                                                proc.stderr.strip().splitlines()[-1:]),
                       messages=math.nan, tail=math.inf, final=math.inf)
            self.runs.append(res)
            self.log(res)
            return res
        res['status'] = 'ok'
        res['messages'] = int(summary['broadcasts_total'])
        ids = [k for k, v in summary['optimum'].items() if v is not None]
        res['real_messages'] = sum(int(summary['broadcasts'][k]) for k in ids)
        res['final'] = float(summary['max_abs_x_error'])
        res['final_y'] = float(summary['max_abs_y_error'])
        res['tail'] = self.tail_error(out, summary['optimum'])
        res['times'] = self.event_times(out)
        quarter = np.histogram(res['times'], bins=np.linspace(0.0, self.t_end, 5))[0]
        res['quarters'] = [int(q) for q in quarter]
        self.runs.append(res)
        self.log(res)
        return res

    def log(self, res):
        if self.args.verbose:
            print('  %-13s %-12s exit %d messages %-8s tail %.3g' % (
                res['family'], '%.4g' % res['param'] if res['param'] is not None else '-',
                res['exit'], res['messages'], res['tail']), file=sys.stderr)

    def tail_error(self, out, optimum):
        """max over the samples with t >= t_end - window of max_i |x_i - x_i*|."""
        start = self.t_end - self.window - 1e-9
        worst = 0.0
        with open(os.path.join(out, 'traces.csv')) as handle:
            lines = handle.readlines()
        header = lines[0].strip().split(',')
        it, ia, ix = header.index('t'), header.index('agent'), header.index('x')
        for line in reversed(lines[1:]):
            rec = line.split(',')
            if float(rec[it]) < start:
                break
            star = optimum.get(rec[ia])
            if star is not None:
                worst = max(worst, abs(float(rec[ix]) - star))
        return worst

    def event_times(self, out):
        times = np.loadtxt(os.path.join(out, 'events.csv'), delimiter=',', usecols=0,
                           skiprows=1, ndmin=1)
        return np.asarray(times, dtype=float)

    # ------------------------------------------------------------ families
    def family_sets(self, family, p):
        """--set overrides of one family for the parameter p."""
        if family == 'one gamma':
            return ['simulation.trigger.rule=decentralized',
                    'simulation.trigger.gamma=%.17g' % p]
        if family == 'heterogeneous':
            gam = {k: p * w for k, w in self.weights.items()}
            return ['simulation.trigger.rule=decentralized',
                    'simulation.trigger.gamma=' + yaml_map(gam)]
        if family == 'mixed':
            return ['simulation.trigger.rule=mixed', 'simulation.trigger.gamma=auto',
                    'simulation.trigger.threshold=%.17g' % p]
        if family == 'mixed, large gamma':
            return ['simulation.trigger.rule=mixed',
                    'simulation.trigger.gamma=%.17g' % self.large_gamma,
                    'simulation.trigger.threshold=%.17g' % p]
        if family == 'absolute':
            return ['simulation.trigger.rule=absolute',
                    'simulation.trigger.threshold=%.17g' % p]
        if family == 'periodic':
            return ['simulation.trigger.rule=periodic',
                    'simulation.trigger.period=%.17g' % p]
        if family == 'centralized':
            return ['simulation.trigger.rule=centralized',
                    'simulation.trigger.kappa=%.17g' % p]
        return ['simulation.trigger.rule=continuous']

    def grids(self):
        """Parameter grids, increasing in the direction of fewer messages."""
        gb, kb = self.gamma_bound, self.kappa_bound
        # Sampled (Euler) stability of the fastest agent: gamma (M_hi + 1) < 2, a
        # conservative estimate; two values above it make sure the search brackets the
        # longest usable period (those runs diverge, exit 3, or are inaccurate).
        g_stab = 2.0 / (self.m_hi + 1.0)
        spec = self.spec
        gam = sorted(set([f * gb for f in spec['gamma_factors']] +
                         list(np.geomspace(2 * gb, 0.95 * g_stab, spec['gamma_steps'])) +
                         [1.1 * g_stab, 1.3 * g_stab]))
        scale = self.x_scale
        mixed = [k * scale for k in spec['mixed_k']]
        return {
            'one gamma': gam,
            'heterogeneous': gam,
            'mixed': mixed,
            'mixed, large gamma': mixed,
            'absolute': [k * scale for k in spec['absolute_k']],
            'periodic': gam,
            'centralized': [f * kb for f in (0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 0.99)],
        }

    def search(self, family, grid, target):
        """Grid, then bisection between the cheapest passing value and the next
        (failing) one.  Returns the list of results of the family."""
        results = [self.run(family, p, self.family_sets(family, p)) for p in grid]
        for _ in range(self.args.bisect):
            passing = [r for r in results if r['status'] == 'ok' and r['tail'] <= target]
            if not passing:
                break
            best = min(passing, key=lambda r: (r['messages'], -r['param']))
            above = sorted([r for r in results if r['param'] > best['param']],
                           key=lambda r: r['param'])
            if not above or (above[0]['status'] == 'ok' and above[0]['tail'] <= target):
                break
            lo, hi = best['param'], above[0]['param']
            p = math.sqrt(lo * hi) if lo > 0 else 0.5 * (lo + hi)
            if hi / lo < 1.0 + 1e-3:
                break
            results.append(self.run(family, p, self.family_sets(family, p)))
        return results

    # ------------------------------------------------------------ the study
    def main(self):
        os.makedirs(self.work, exist_ok=True)
        os.makedirs(self.args.out, exist_ok=True)
        default = self.run('one gamma', None, ['simulation.trigger.rule=decentralized',
                                               'simulation.trigger.gamma=auto'])
        if default['status'] != 'ok':
            raise SystemExit('comm_study: the default run failed: %s' % default['reason'])
        s = default['summary']
        default['param'] = float(next(iter(s['gamma'].values())))
        self.gamma_bound = float(s['gamma_bound'])
        self.kappa_bound = float(s['kappa_bound'])
        self.m_hi = float(s['M_hi'])
        self.x_scale = max(abs(v) for v in s['optimum'].values() if v is not None)
        names = list(s['broadcasts'].keys())
        # Fixed weights in [0.5, 1]: golden-ratio sequence, agents then constraints.
        self.weights = {k: 1.0 - 0.5 * ((i * 0.6180339887498949) % 1.0)
                        for i, k in enumerate(names)}
        target = default['tail']
        self.target = target
        grids = self.grids()
        best = {'one gamma': None}
        for family in FAMILIES:
            if family == 'continuous':
                self.run('continuous', None, self.family_sets('continuous', None))
                continue
            results = self.search(family, grids[family], target)
            if family == 'one gamma':
                ok = [r for r in results if r['status'] == 'ok' and r['tail'] <= target]
                self.large_gamma = max(r['param'] for r in ok) if ok else default['param']
        self.default = default
        # the paper's / simulator's default parameter of each family
        self.defaults = {
            'one gamma': default,
            'heterogeneous': self.first('heterogeneous', 0.9 * self.gamma_bound),
            'mixed': None, 'absolute': None,
            'periodic': self.first('periodic', default['param']),
            'centralized': self.first('centralized', 0.5 * self.kappa_bound),
            'continuous': self.first('continuous', None),
        }
        for family in FAMILIES:
            ok = [r for r in self.runs if r['family'] == family and r['status'] == 'ok'
                  and r['tail'] <= target * (1 + 1e-12) and family != 'continuous']
            best[family] = min(ok, key=lambda r: r['messages']) if ok else None
        self.best = best
        self.write_csv()
        self.write_md()
        self.plot()

    def first(self, family, param):
        for r in self.runs:
            if r['family'] != family:
                continue
            if param is None or (r['param'] is not None and
                                 math.isclose(r['param'], param, rel_tol=1e-9)):
                return r
        return None

    # ------------------------------------------------------------ outputs
    def write_csv(self):
        path = os.path.join(self.args.out, 'comm_study_%s.csv' % self.args.example)
        with open(path, 'w', newline='') as handle:
            w = csv.writer(handle)
            w.writerow(['family', 'parameter', 'value', 'status', 'messages',
                        'real_agent_messages', 'tail_error', 'final_x_error',
                        'final_y_error', 'q1', 'q2', 'q3', 'q4', 'overrides'])
            for r in self.runs:
                q = r.get('quarters', ['', '', '', ''])
                w.writerow([r['family'], PARAM_NAME[r['family']],
                            '' if r['param'] is None else '%.6g' % r['param'],
                            r['status'], r['messages'], r.get('real_messages', ''),
                            '%.4g' % r['tail'], '%.4g' % r['final'],
                            '%.4g' % r.get('final_y', math.inf)] + q + [r['sets']])
        print('wrote ' + os.path.relpath(path))

    def row(self, family, r, note=''):
        if r is None:
            return '| %s | - | no value reaches the target | | | | |' % family
        q = r.get('quarters') or []
        qtext = ' / '.join(str(v) for v in q) if q else '-'
        msgs = 'continuous' if family == 'continuous' else str(r['messages'])
        param = '-' if r['param'] is None else '%s = %.4g%s' % (PARAM_NAME[family],
                                                                 r['param'], note)
        return '| %s | %s | %s | %.2g | %.2g | %s |' % (
            family, param, msgs, r['tail'], r['final'], qtext)

    def write_md(self):
        ex = self.args.example
        path = os.path.join(self.args.out, 'comm_study_%s.md' % ex)
        gb, kb = self.gamma_bound, self.kappa_bound
        lines = ['# Communication study: %s' % ex, '',
                 'Generated by `tools/comm_study.py --example %s` (%d runs of etopt_sim on '
                 '`%s`, t_end = %g s, tail window = last %g s).' % (
                     ex, self.count, self.spec['config'], self.t_end, self.window),
                 'Admissible gamma bound %.4g s, kappa bound %.4g, M_hi = %.4g '
                 '(sampled stability of one gamma: gamma < 2 / (M_hi + 1) = %.4g s).' % (
                     gb, kb, self.m_hi, 2.0 / (self.m_hi + 1.0)),
                 'Messages: all broadcasts in [0, t_end] (agents and constraints, init '
                 'included); quarters: broadcasts in each quarter of the run.', '',
                 '## At the default parameters', '',
                 '| rule | parameter | messages | tail error | error at t_end | '
                 'broadcasts per quarter |', '| --- | --- | ---: | ---: | ---: | --- |']
        for family in FAMILIES:
            r = self.defaults.get(family)
            if r is not None:
                lines.append(self.row(family, r))
        lines += ['', '## At equal accuracy (tail error <= %.3g, that of the default '
                  'run)' % self.target, '',
                  'The fewest messages of each family over the parameters tried '
                  '(see the CSV); `*` marks a gamma or kappa above the admissible bound '
                  'of the theorems.', '',
                  '| rule | parameter | messages | tail error | error at t_end | '
                  'broadcasts per quarter |', '| --- | --- | ---: | ---: | ---: | --- |']
        for family in FAMILIES:
            r = self.best.get(family)
            if family == 'continuous':
                r = self.defaults['continuous']
            note = ''
            if r is not None and r['param'] is not None:
                if family in ('one gamma', 'heterogeneous') and r['param'] > gb * (1 + 1e-9):
                    note = ' *'
                if family == 'centralized' and r['param'] > kb:
                    note = ' *'
                if family == 'mixed, large gamma':
                    note = ', gamma = %.4g *' % self.large_gamma
            lines.append(self.row(family, r, note))
        et, per = self.default, self.best.get('periodic')
        cont = self.defaults['continuous']
        lines += ['', '## Message count: event-triggered vs periodic vs continuous', '',
                  '| communication | parameter | messages in %g s | tail error |' % self.t_end,
                  '| --- | --- | ---: | ---: |',
                  '| event-triggered (decentralized, gamma auto) | gamma = %.4g s | %d | %.2g |'
                  % (et['param'], et['messages'], et['tail'])]
        if per is not None:
            lines.append('| periodic, longest period with the same accuracy | T = %.4g s | %d '
                         '| %.2g |' % (per['param'], per['messages'], per['tail']))
        lines.append('| continuous (gamma = 0) | - | unbounded | %.2g |' % cont['tail'])
        lines.append('')
        with open(path, 'w') as handle:
            handle.write('\n'.join(lines))
        print('wrote ' + os.path.relpath(path))
        print('\n'.join(lines))

    def plot(self):
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12.0, 4.6))
        bins = np.linspace(0.0, self.t_end, 41)
        width = bins[1] - bins[0]
        for family in FAMILIES:
            r = self.best.get(family)
            style, note = '-', ''
            if r is None:
                # no run reaches the target: draw the most accurate one, dashed
                ok = [q for q in self.runs if q['family'] == family and q['status'] == 'ok']
                if not ok or family == 'continuous':
                    continue
                r = min(ok, key=lambda q: q['tail'])
                style, note = '--', ', tail %.2g' % r['tail']
            if family == 'continuous':
                continue
            counts = np.histogram(r['times'][r['times'] > 0], bins=bins)[0] / width
            wide = family == 'one gamma'   # drawn under periodic, which it equals
            ax1.step(bins[:-1], np.where(counts > 0, counts, np.nan), style, where='post',
                     color=COLOURS[family], lw=4 if wide else 1.3, alpha=0.45 if wide else 1,
                     label='%s (%s = %.3g%s): %d' % (family, PARAM_NAME[family], r['param'],
                                                    note, r['messages']))
        ax1.set_yscale('log')
        ax1.set_xlabel('t [s]')
        ax1.set_ylabel('broadcasts per second (all agents)')
        ax1.set_title('equal accuracy (tail error <= %.2g): rate against t' % self.target)
        ax1.grid(True, which='both', alpha=0.3)
        ax1.legend(fontsize='x-small', title='rule (parameter): messages',
                   title_fontsize='x-small')
        for family in FAMILIES:
            rs = sorted([r for r in self.runs if r['family'] == family and r['status'] == 'ok'
                         and family != 'continuous'], key=lambda r: r['param'] or 0)
            if not rs:
                continue
            wide = family == 'one gamma'
            ax2.plot([r['tail'] for r in rs], [r['messages'] for r in rs],
                     marker=MARKERS[family], ms=8 if wide else 4, lw=0.6,
                     color=COLOURS[family], mfc='none' if wide else COLOURS[family],
                     alpha=0.8, label=family)
        ax2.axvline(self.target, color='grey', ls=':', lw=1)
        d = self.default
        ax2.plot([d['tail']], [d['messages']], 'o', mfc='none', mec='black', ms=11,
                 label='paper default (gamma auto)')
        ax2.set_xscale('log')
        ax2.set_yscale('log')
        tails = [r['tail'] for r in self.runs if r['status'] == 'ok' and r['tail'] > 0]
        if tails:   # runs that nearly diverge would stretch the axis over 10 decades
            ax2.set_xlim(min(tails) / 1.5, min(max(tails) * 1.5, 300 * self.target))
        ax2.set_xlabel('tail error max |x - x*| over the last %g s' % self.window)
        ax2.set_ylabel('messages in [0, %g s]' % self.t_end)
        ax2.set_title('every run: messages against accuracy')
        ax2.grid(True, which='both', alpha=0.3)
        ax2.legend(fontsize='x-small')
        fig.suptitle('Communication study: %s' % self.args.example, fontsize='medium')
        fig.tight_layout()
        path = os.path.join(self.args.out, 'comm_study_%s.png' % self.args.example)
        fig.savefig(path, dpi=self.args.dpi)
        plt.close(fig)
        print('wrote ' + os.path.relpath(path))


def main():
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--example', default='resource_allocation', choices=sorted(EXAMPLES))
    parser.add_argument('--sim', default=os.path.join(ROOT, 'build/apps/etopt_sim/etopt_sim'),
                        help='the etopt_sim binary (default build/apps/etopt_sim/etopt_sim)')
    parser.add_argument('--out', default=os.path.join(ROOT, 'docs/figures'),
                        help='where the table, CSV and PNG go (default docs/figures)')
    parser.add_argument('--work', default=os.path.join(ROOT, 'build/comm_study'),
                        help='scratch folder of the runs (default build/comm_study)')
    parser.add_argument('--t-end', type=float, help='override the example\'s t_end')
    parser.add_argument('--output-dt', type=float, default=0.02,
                        help='sample period of the runs\' traces (0.02 s)')
    parser.add_argument('--bisect', type=int, default=6,
                        help='bisection steps per family after the grid (6)')
    parser.add_argument('--dpi', type=int, default=100)
    parser.add_argument('--verbose', '-v', action='store_true')
    args = parser.parse_args()
    if not os.access(args.sim, os.X_OK):
        raise SystemExit('comm_study: %s is not an executable: build etopt_sim first' % args.sim)
    Study(args).main()
    return 0


if __name__ == '__main__':
    sys.exit(main())
