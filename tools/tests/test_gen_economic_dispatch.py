#!/usr/bin/python3
"""Tests of tools/gen_economic_dispatch.py and gen_economic_dispatch_iit54.py.

Run:  /usr/bin/python3 -m unittest discover -s tools/tests
The YAML checks use PyYAML (python3-yaml) when present and are skipped otherwise;
the generators themselves need only the standard library and numpy.
"""

import csv
import filecmp
import os
import re
import subprocess
import sys
import tempfile
import unittest

import numpy as np

TOOLS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ROOT = os.path.dirname(TOOLS)
sys.path.insert(0, TOOLS)

import dispatch_common as dc  # noqa: E402

try:
    import yaml
except ImportError:  # pragma: no cover
    yaml = None

GENERATORS = {
    'gen_economic_dispatch.py': 'economic_dispatch_118',
    'gen_economic_dispatch_iit54.py': 'economic_dispatch_iit54',
}


def run_generator(script, out, *extra):
    subprocess.run([sys.executable, os.path.join(TOOLS, script), '--out', out] +
                   list(extra), check=True, stdout=subprocess.DEVNULL)


def load_yaml(path):
    with open(path) as handle:
        return yaml.safe_load(handle)


def kkt_solve(a, b, demand):
    """Independent truth: solve [[2 diag(a), 1], [1^T, 0]] [z; nu] = [-b; demand]."""
    n = len(a)
    mat = np.zeros((n + 1, n + 1))
    mat[:n, :n] = np.diag(2.0 * np.asarray(a))
    mat[:n, n] = 1.0
    mat[n, :n] = 1.0
    return np.linalg.solve(mat, np.concatenate([-np.asarray(b), [demand]]))[:n]


def read_optimum_csv(path):
    with open(path) as handle:
        rows = list(csv.DictReader(handle))
    return rows


class CommonTest(unittest.TestCase):
    def test_closed_form_matches_kkt(self):
        rng = np.random.default_rng(3)
        a = rng.uniform(0.01, 0.1, 20)
        b = rng.uniform(10, 40, 20)
        lam, z = dc.kkt_dispatch(a, b, 1234.5)
        np.testing.assert_allclose(z, kkt_solve(a, b, 1234.5), rtol=1e-10, atol=1e-8)
        np.testing.assert_allclose(2 * a * z + b, lam, rtol=1e-10)

    def test_connectivity(self):
        ids = ['g%d' % k for k in range(1, 11)]
        ring = dc.ring_with_chords(ids, [])
        self.assertTrue(dc.is_connected(ids, ring))
        self.assertTrue(dc.is_connected(ids, ring, ['g3']))
        self.assertTrue(dc.is_connected(ids, ring, ['g3', 'g4']))
        self.assertFalse(dc.is_connected(ids, ring, ['g3', 'g6']))
        chorded = dc.ring_with_chords(ids, [(4, 5)])
        self.assertFalse(dc.is_connected(ids, chorded, ['g3', 'g6']))
        chorded = dc.ring_with_chords(ids, [(4, 8)])
        self.assertTrue(dc.is_connected(ids, chorded, ['g3', 'g6']))

    def test_fmt_round_trips(self):
        for value in (0.1, 1.0, 8632.398, -4021.797647, 1e-7, 123456789.0):
            self.assertEqual(float(dc.fmt(value)), dc.rounded(value))
            self.assertRegex(dc.fmt(value), r'[.e]')


class GeneratorTest(unittest.TestCase):
    def test_deterministic(self):
        for script in GENERATORS:
            with tempfile.TemporaryDirectory() as one, \
                    tempfile.TemporaryDirectory() as two:
                run_generator(script, one, '--seed', '7')
                run_generator(script, two, '--seed', '7')
                names = sorted(os.listdir(one))
                self.assertEqual(names, sorted(os.listdir(two)))
                match, mismatch, errors = filecmp.cmpfiles(one, two, names,
                                                           shallow=False)
                self.assertEqual((mismatch, errors), ([], []), script)

    def test_committed_examples_are_current(self):
        for script, folder in GENERATORS.items():
            committed = os.path.join(ROOT, 'examples', folder)
            with tempfile.TemporaryDirectory() as tmp:
                run_generator(script, tmp)
                for name in sorted(os.listdir(tmp)):
                    path = os.path.join(tmp, name)
                    if os.path.isdir(path):
                        continue
                    self.assertTrue(
                        filecmp.cmp(path, os.path.join(committed, name),
                                    shallow=False),
                        '%s/%s differs from a fresh run of %s: regenerate'
                        % (folder, name, script))

    def test_no_trailing_whitespace(self):
        for folder in GENERATORS.values():
            base = os.path.join(ROOT, 'examples', folder)
            for name in os.listdir(base):
                path = os.path.join(base, name)
                if not os.path.isfile(path):
                    continue
                with open(path) as handle:
                    for number, line in enumerate(handle, 1):
                        self.assertEqual(line.rstrip('\n'), line.rstrip(),
                                         '%s:%d' % (path, number))


@unittest.skipIf(yaml is None, 'PyYAML not installed')
class Example2FilesTest(unittest.TestCase):
    """Reads the committed Example 2 like the simulator would and re-derives
    the optimum of every phase, independently of the generator."""

    base = os.path.join(ROOT, 'examples', 'economic_dispatch_118')

    def setUp(self):
        self.network = load_yaml(os.path.join(self.base, 'network.yaml'))
        self.problem = load_yaml(os.path.join(self.base, 'problem.yaml'))
        self.config = load_yaml(os.path.join(self.base, 'config.yaml'))
        self.optimum = read_optimum_csv(os.path.join(self.base, 'kkt_optimum.csv'))

    def test_shape(self):
        ids = [ag['id'] for ag in self.network['agents']]
        self.assertEqual(ids, ['g%d' % k for k in range(1, 60)])
        self.assertEqual(sorted(self.problem['costs']), sorted(ids))
        self.assertEqual(len(self.problem['constraints']), 1)
        row = self.problem['constraints'][0]
        self.assertEqual(row['name'], 'balance')
        self.assertEqual(sorted(row['terms']), sorted(ids))
        self.assertEqual(self.network['defaults']['observer']['eps'], 0.005)
        edges = [tuple(e) for e in self.network['edges']]
        self.assertEqual(len(edges), 59 + 5)
        for chord in ((1, 4), (15, 25), (25, 35), (35, 45), (45, 50)):
            self.assertIn(('g%d' % chord[0], 'g%d' % chord[1]), edges)
        for ag in self.network['agents']:
            r = float(ag['plant']['p'].split('*')[0])
            self.assertTrue(5 <= r <= 10)
            self.assertTrue(7 <= ag['plant']['b'] <= 8)
            self.assertIn('dr', ag['params'])
        sim = self.config['simulation']
        self.assertEqual(sim['lagrangian'], 'augmented')
        self.assertIs(sim['require_compatibility'], False)
        regular = load_yaml(os.path.join(self.base, 'config_regular.yaml'))
        self.assertEqual(regular['simulation']['lagrangian'], 'regular')
        self.assertEqual(regular['scenario'], self.config['scenario'])

    def test_merged_costs(self):
        with open(os.path.join(self.base, 'problem.yaml')) as handle:
            text = handle.read()
        pattern = re.compile(r"# a=(\S+) a'=(\S+) b=(\S+) b'=(\S+) c=(\S+) c'=(\S+) "
                             r"Pd=(\S+)\n  (g\d+):")
        found = pattern.findall(text)
        self.assertEqual(len(found), 59)
        for *raw, gid in found:
            a, a2, b, b2, c, c2, pd = map(float, raw)
            cost = self.problem['costs'][gid]
            for z in (-50.0, 0.0, 120.0, 400.0):
                want = a * z * z + b * z + c + a2 * (z - pd) ** 2 + b2 * (z - pd) + c2
                got = cost['a'] * z * z + cost['b'] * z + cost['c']
                self.assertAlmostEqual(got, want, delta=1e-6 * max(1.0, abs(want)))
        total = sum(float(raw[6]) for *raw, _ in found)
        self.assertAlmostEqual(self.problem['constraints'][0]['rhs'], total, places=6)

    def test_scenario_optima(self):
        ids = [ag['id'] for ag in self.network['agents']]
        costs = {gid: dict(co) for gid, co in self.problem['costs'].items()}
        rhs = self.problem['constraints'][0]['rhs']
        active = list(ids)
        edges = [tuple(e) for e in self.network['edges']]
        phases = []
        times = sorted({entry['at'] for entry in self.config['scenario']})
        self.assertEqual(len(times), 3)

        def optimum():
            a = [costs[g]['a'] for g in active]
            b = [costs[g]['b'] for g in active]
            return dict(zip(active, kkt_solve(a, b, rhs)))

        phases.append(optimum())
        for at in times:
            for entry in self.config['scenario']:
                if entry['at'] != at:
                    continue
                if 'rhs' in entry:
                    self.assertEqual(entry['rhs']['constraint'], 'balance')
                    rhs = entry['rhs']['value']
                if 'cost' in entry:
                    change = dict(entry['cost'])
                    gid = change.pop('agent')
                    self.assertIn(gid, costs)
                    costs[gid].update(change)
                    self.assertGreater(costs[gid]['a'], 0)
                if 'disconnect' in entry:
                    gone = entry['disconnect']
                    self.assertEqual(len(gone), 2)
                    self.assertTrue(dc.is_connected(ids, edges, gone))
                    active = [g for g in active if g not in gone]
            phases.append(optimum())
        counts = [sum(1 for e in self.config['scenario'] if e['at'] == t and 'cost' in e)
                  for t in times]
        self.assertEqual(counts[1], 36)
        self.assertLessEqual(counts[0], 18)
        columns = ['initial', 'after_load', 'after_cost', 'after_disconnect']
        for row in self.optimum:
            for column, phase in zip(columns, phases):
                if row['generator'] in phase:
                    self.assertAlmostEqual(float(row[column]), phase[row['generator']],
                                           delta=1e-6)
                else:
                    self.assertEqual(row[column], '')


@unittest.skipIf(yaml is None, 'PyYAML not installed')
class Iit54FilesTest(unittest.TestCase):
    base = os.path.join(ROOT, 'examples', 'economic_dispatch_iit54')

    def test_costs_are_the_data(self):
        problem = load_yaml(os.path.join(self.base, 'problem.yaml'))
        network = load_yaml(os.path.join(self.base, 'network.yaml'))
        with open(os.path.join(self.base, 'data', 'generators_iit_jeas118.csv')) as h:
            units = list(csv.DictReader(h))
        with open(os.path.join(self.base, 'data', 'loads_iit_jeas118.csv')) as h:
            demand = sum(float(row['pd_mw']) for row in csv.DictReader(h))
        self.assertEqual(len(units), 54)
        self.assertEqual(len(network['agents']), 54)
        ids = [ag['id'] for ag in network['agents']]
        for gid, unit in zip(ids, units):
            cost = problem['costs'][gid]
            self.assertAlmostEqual(cost['a'], float(unit['c2']), places=12)
            self.assertAlmostEqual(cost['b'], float(unit['c1']), places=12)
            self.assertAlmostEqual(cost['c'], float(unit['c0']), places=12)
        row = problem['constraints'][0]
        self.assertAlmostEqual(row['rhs'], demand, places=6)
        edges = [tuple(e) for e in network['edges']]
        self.assertTrue(dc.is_connected(ids, edges))
        rows = read_optimum_csv(os.path.join(self.base, 'kkt_optimum.csv'))
        z = kkt_solve([float(u['c2']) for u in units], [float(u['c1']) for u in units],
                      demand)
        for row, zk in zip(rows, z):
            self.assertAlmostEqual(float(row['p_star_mw']), zk, delta=1e-6)


if __name__ == '__main__':
    unittest.main()
