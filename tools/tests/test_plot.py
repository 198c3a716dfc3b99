#!/usr/bin/python3
"""Tests of tools/etopt-plot on fabricated etopt_sim output folders.

Run:  /usr/bin/python3 -m unittest discover -s tools/tests
(needs the python with matplotlib and numpy: /usr/bin/python3 on Debian).
"""

import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

TOOLS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PLOT = os.path.join(TOOLS, 'etopt-plot')

AGENTS = {'x11': 0.7, 'x12': 0.3, 'x21': 0.3, 'x22': 0.7}
CONSTRAINTS = ['agent1', 'agent2', 'task1', 'task2']
CAUSES = ['threshold', 'sync', 'periodic', 'central']


def fabricate(folder, eps=0.01, physical=True, t_end=2.0, dt=0.05,
              with_config=True, scenario_at=None):
    """Write traces.csv, multipliers.csv, events.csv and summary.json with the exact
    columns of docs CONFIG.md: y_i approaches x*_i exponentially, x_i lags it by an
    eps-sized error; broadcasts every 0.1 s with growing gaps, causes cycling."""
    os.makedirs(folder, exist_ok=True)
    steps = int(round(t_end / dt))
    final = {}
    with open(os.path.join(folder, 'traces.csv'), 'w') as out:
        out.write('t,agent,x,y,y_tilde,u,e_hat,ebar_hat\n')
        for k in range(steps + 1):
            t = k * dt
            for i, (agent, star) in enumerate(AGENTS.items()):
                y = star * (1.0 - math.exp(-(2.0 + i) * t))
                if physical:
                    x = y - eps * math.exp(-t) * (1 + i)
                    u, e_hat, ebar = 0.5 * x, x - y, -0.1 * x
                    cells = [x, y, y, u, e_hat, ebar]
                    text = ['%.17g' % v for v in cells]
                else:
                    x = y
                    text = ['%.17g' % x, '%.17g' % y, '%.17g' % y, 'nan', 'nan', 'nan']
                out.write('%.17g,%s,%s\n' % (t, agent, ','.join(text)))
                final[agent] = {'x': x, 'y': y, 'u': 0.5 * x if physical else None}
    with open(os.path.join(folder, 'multipliers.csv'), 'w') as out:
        out.write('t,constraint,mu,mu_tilde\n')
        for k in range(steps + 1):
            t = k * dt
            for j, name in enumerate(CONSTRAINTS):
                mu = -(j + 1) * (1.0 - math.exp(-t))
                out.write('%.17g,%s,%.17g,%.17g\n' % (t, name, mu, mu))
    broadcasts = {}
    with open(os.path.join(folder, 'events.csv'), 'w') as out:
        out.write('t,agent,cause,value\n')
        for name in list(AGENTS) + CONSTRAINTS:
            out.write('0,%s,init,0\n' % name)
            broadcasts[name] = 1
        t, gap, n = 0.0, 0.05, 0
        while True:
            t += gap
            gap *= 1.15
            if t > t_end:
                break
            for name in list(AGENTS) + CONSTRAINTS:
                cause = CAUSES[n % len(CAUSES)]
                if scenario_at is not None and abs(t - scenario_at) < 0.02:
                    cause = 'scenario'
                out.write('%.17g,%s,%s,%.17g\n' % (t, name, cause, 0.1 * n))
                broadcasts[name] += 1
                n += 1
    summary = {
        'status': 'ok', 'n': 4, 'm': 4, 'rank': 3,
        'optimum': dict(AGENTS), 'final': final,
        'broadcasts': broadcasts, 'broadcasts_total': sum(broadcasts.values()),
        'max_abs_y_error': 0.0, 'max_abs_x_error': eps,
    }
    if with_config:
        summary['config'] = {'network': {'defaults': {'observer': {'eps': eps}}},
                             'simulation': {'physical': physical}}
    with open(os.path.join(folder, 'summary.json'), 'w') as out:
        json.dump(summary, out, indent=2)


def run_plot(*args):
    return subprocess.run([sys.executable, PLOT] + [str(a) for a in args],
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          universal_newlines=True)


class EtoptPlotTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def assertPngs(self, folder, names):
        for name in names:
            path = os.path.join(folder, name)
            self.assertTrue(os.path.isfile(path), path)
            self.assertGreater(os.path.getsize(path), 1000, path)
            with open(path, 'rb') as handle:
                self.assertEqual(handle.read(8), b'\x89PNG\r\n\x1a\n', path)

    def check(self, result):
        self.assertEqual(result.returncode, 0, result.stderr + result.stdout)
        return result

    def test_help(self):
        result = self.check(run_plot('--help'))
        for word in ('states.png', 'triggers.png', 'intervals.png', 'rate.png',
                     'graph.png', '--sweep',
                     '--sweep-key', '--values', '--labels', 'nan'):
            self.assertIn(word, result.stdout)

    def test_single_folder_default_out(self):
        run = os.path.join(self.dir, 'out')
        fabricate(run, scenario_at=1.0)
        self.check(run_plot(run))
        self.assertPngs(run, ['states.png', 'triggers.png', 'intervals.png',
                              'distance.png', 'multipliers.png'])

    def test_two_folders_side_by_side(self):
        one = os.path.join(self.dir, 'event')
        two = os.path.join(self.dir, 'continuous')
        fabricate(one)
        fabricate(two)
        out = os.path.join(self.dir, 'plots', 'nested')
        self.check(run_plot(one, two, '--labels', 'event-triggered', 'continuous',
                            '--out', out, '--tmax', '1.5'))
        self.assertPngs(out, ['states.png', 'triggers.png', 'intervals.png',
                              'distance.png'])

    def test_nan_traces_physical_false(self):
        run = os.path.join(self.dir, 'opt_only')
        fabricate(run, physical=False, with_config=False)
        self.check(run_plot(run, '--plots', 'states,distance'))
        self.assertPngs(run, ['states.png', 'distance.png'])
        self.assertFalse(os.path.exists(os.path.join(run, 'triggers.png')))

    def test_agent_subset(self):
        run = os.path.join(self.dir, 'out')
        fabricate(run)
        self.check(run_plot(run, '--agents', 'x11', 'x22', '--plots',
                            'states,triggers,intervals'))
        self.assertPngs(run, ['states.png', 'triggers.png', 'intervals.png'])

    def test_missing_files_are_skipped(self):
        run = os.path.join(self.dir, 'partial')
        fabricate(run)
        os.remove(os.path.join(run, 'events.csv'))
        result = self.check(run_plot(run))
        self.assertIn('events.csv', result.stderr)
        self.assertPngs(run, ['states.png', 'distance.png'])

    def test_sweep_from_config(self):
        folders = []
        for eps in (0.001, 0.01, 0.1):
            folder = os.path.join(self.dir, 'eps_%g' % eps)
            fabricate(folder, eps=eps)
            folders.append(folder)
        out = os.path.join(self.dir, 'sweep')
        result = self.check(run_plot('--sweep', '--sweep-key',
                                     'network.defaults.observer.eps',
                                     '--out', out, *reversed(folders)))
        self.assertPngs(out, ['sweep_final.png', 'sweep_distance.png'])
        lines = [l for l in result.stdout.splitlines() if l[:1].isdigit()]
        self.assertEqual([float(l.split()[0]) for l in lines], [0.001, 0.01, 0.1])
        finals = [float(l.split()[1]) for l in lines]
        self.assertEqual(finals, sorted(finals))   # the distance grows with eps

    def test_sweep_of_an_auto_gamma_reads_the_value_in_force(self):
        folders = []
        for k, gamma in enumerate((0.02, 0.01)):
            folder = os.path.join(self.dir, 'auto%d' % k)
            fabricate(folder)
            path = os.path.join(folder, 'summary.json')
            with open(path) as handle:
                summary = json.load(handle)
            summary['config'].setdefault('simulation', {})['trigger'] = {'gamma': 'auto'}
            summary['gamma'] = {name: gamma for name in list(AGENTS) + CONSTRAINTS}
            with open(path, 'w') as handle:
                json.dump(summary, handle)
            folders.append(folder)
        out = os.path.join(self.dir, 'sweep')
        result = self.check(run_plot('--sweep', '--sweep-key', 'simulation.trigger.gamma',
                                     '--out', out, *folders))
        lines = [l for l in result.stdout.splitlines() if l[:1].isdigit()]
        self.assertEqual([float(l.split()[0]) for l in lines], [0.01, 0.02])
        # Values that differ by agent are no single sweep value: --values is asked for.
        with open(os.path.join(folders[0], 'summary.json')) as handle:
            summary = json.load(handle)
        summary['gamma']['x11'] = 0.5
        with open(os.path.join(folders[0], 'summary.json'), 'w') as handle:
            json.dump(summary, handle)
        result = run_plot('--sweep', '--sweep-key', 'simulation.trigger.gamma', '--out', out,
                          *folders)
        self.assertNotEqual(result.returncode, 0)
        self.assertIn('--values', result.stderr)

    def test_sweep_from_values(self):
        folders = []
        for k, eps in enumerate((0.002, 0.02)):
            folder = os.path.join(self.dir, 'run%d' % k)
            fabricate(folder, eps=eps, with_config=False)
            folders.append(folder)
        out = os.path.join(self.dir, 'sweep')
        self.check(run_plot('--sweep', '--values', '0.002', '0.02', '--out', out,
                            *folders))
        self.assertPngs(out, ['sweep_final.png', 'sweep_distance.png'])
        result = run_plot('--sweep', '--out', out, *folders)
        self.assertNotEqual(result.returncode, 0)
        self.assertIn('--values', result.stderr)

    def test_graph_and_rate(self):
        run = os.path.join(self.dir, 'graph')
        fabricate(run)
        path = os.path.join(run, 'summary.json')
        with open(path) as handle:
            summary = json.load(handle)
        summary['t_end'] = 2.0
        summary['config']['network']['agents'] = [{'id': k} for k in AGENTS]
        summary['config']['network']['edges'] = [['x11', 'x12'], ['x21', 'x22'],
                                                 ['x11', 'x21'], ['x12', 'x22']]
        summary['config']['problem'] = {'constraints': [
            {'name': 'agent1', 'terms': {'x11': 1, 'x12': 1}, 'rhs': 1.0},
            {'name': 'agent2', 'terms': {'x21': 1, 'x22': 1}, 'rhs': 1.0},
            {'name': 'task1', 'terms': {'x11': 1, 'x21': 1}, 'rhs': 1.0},
            {'name': 'task2', 'terms': {'x12': 1, 'x22': 1}, 'rhs': 1.0}]}
        with open(path, 'w') as handle:
            json.dump(summary, handle)
        self.check(run_plot(run, '--plots', 'graph,rate'))
        self.assertPngs(run, ['graph.png', 'rate.png'])
        # without the config the graph is skipped with a warning, not an error
        other = os.path.join(self.dir, 'nocfg')
        fabricate(other, with_config=False)
        result = self.check(run_plot(other, '--plots', 'graph,rate'))
        self.assertIn('graph.png skipped', result.stderr)
        self.assertPngs(other, ['rate.png'])

    def test_bad_arguments(self):
        run = os.path.join(self.dir, 'out')
        fabricate(run)
        self.assertNotEqual(run_plot(run, '--labels', 'a', 'b').returncode, 0)
        self.assertNotEqual(run_plot(run, '--plots', 'nonsense').returncode, 0)
        self.assertNotEqual(run_plot(os.path.join(self.dir, 'nope')).returncode, 0)


if __name__ == '__main__':
    unittest.main()
