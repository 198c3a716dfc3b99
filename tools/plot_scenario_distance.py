#!/usr/bin/python3
"""plot_scenario_distance.py: distance of a run with timed changes to the optimum of
the phase in force, against t.

etopt_sim's summary.json gives the optimum of the problem in force at t_end and, in
scenario_errors, the distance just before each change; etopt-plot's distance.png
measures every sample against the final optimum.  This script takes the optimum of
every phase from a CSV (the kkt_optimum.csv the example generators write: one row
per agent, one column per phase, an empty cell for a disconnected agent) and draws

    max_i |x_i(t) - x_i*(phase(t))|   (solid)  and   max_i |y_i(t) - ...|  (thin)

for each FOLDER, log scale, with the change instants as dotted lines, and prints the
distance at the end of every phase.

usage:
  tools/plot_scenario_distance.py --optimum examples/economic_dispatch_118/kkt_optimum.csv \\
      --changes 20 30 40 --labels augmented regular --out dist.png \\
      examples/economic_dispatch_118/out examples/economic_dispatch_118/out_regular
"""

import argparse
import csv
import math
import sys

import numpy as np

import matplotlib
matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402


def read_optimum(path):
    """{agent: [x* of phase 0, 1, ...] (nan: not active)}, and the phase names."""
    with open(path, newline='') as handle:
        reader = csv.reader(handle)
        header = next(reader)
        table = {}
        for rec in reader:
            if rec:
                table[rec[0]] = [float(v) if v.strip() else math.nan for v in rec[1:]]
    return table, header[1:]


def read_traces(path):
    data = {}
    with open(path, newline='') as handle:
        reader = csv.DictReader(handle)
        for rec in reader:
            d = data.setdefault(rec['agent'], ([], [], []))
            d[0].append(float(rec['t']))
            d[1].append(float(rec['x']))
            d[2].append(float(rec['y']))
    return {k: tuple(np.asarray(v) for v in d) for k, d in data.items()}


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('folders', nargs='+', metavar='FOLDER')
    parser.add_argument('--optimum', required=True, help='CSV: agent, x* of each phase')
    parser.add_argument('--changes', nargs='+', type=float, required=True,
                        help='the change instants (one fewer than the phases)')
    parser.add_argument('--labels', nargs='+')
    parser.add_argument('--out', required=True, help='the PNG to write')
    parser.add_argument('--dpi', type=int, default=90)
    args = parser.parse_args()
    table, phases = read_optimum(args.optimum)
    if len(phases) != len(args.changes) + 1:
        parser.error('%d phases in %s but %d changes' % (len(phases), args.optimum,
                                                          len(args.changes)))
    labels = args.labels or args.folders
    fig, ax = plt.subplots(figsize=(7.5, 4.3))
    for i, (folder, label) in enumerate(zip(args.folders, labels)):
        traces = read_traces(folder + '/traces.csv')
        ids = [k for k in traces if k in table]
        t = traces[ids[0]][0]
        phase = np.searchsorted(np.asarray(args.changes), t, side='right')
        worst_x = np.zeros(len(t))
        worst_y = np.zeros(len(t))
        for k in ids:
            star = np.asarray(table[k])[phase]
            active = np.isfinite(star)
            ex = np.where(active, np.abs(traces[k][1] - star), 0.0)
            ey = np.where(active, np.abs(traces[k][2] - star), 0.0)
            worst_x = np.maximum(worst_x, ex)
            worst_y = np.maximum(worst_y, ey)
        colour = plt.get_cmap('tab10')(i % 10)
        ax.plot(t, worst_x, color=colour, lw=1.3, label='%s: max |x - x*|' % label)
        ax.plot(t, worst_y, color=colour, lw=0.6, ls='--', label='%s: max |y - x*|' % label)
        ends = list(args.changes) + [float(t[-1])]
        parts = []
        for p, end in enumerate(ends):
            sel = np.nonzero((phase == p) & (t < end - 1e-9))[0] if p < len(ends) - 1 \
                else np.nonzero(phase == p)[0]
            if sel.size:
                parts.append('%s (t = %g): %.3g' % (phases[p], float(t[sel[-1]]),
                                                     worst_x[sel[-1]]))
        print('%s: max |x - x*| at the end of each phase: %s' % (label, ', '.join(parts)))
    for tc in args.changes:
        ax.axvline(tc, color='grey', ls=':', lw=1)
    ax.set_yscale('log')
    ax.set_xlabel('t [s]')
    ax.set_ylabel('distance to the optimum of the phase in force')
    ax.set_title('distance to the current optimum (changes at %s s)'
                 % ', '.join('%g' % c for c in args.changes))
    ax.grid(True, which='both', alpha=0.3)
    ax.legend(fontsize='small')
    fig.tight_layout()
    fig.savefig(args.out, dpi=args.dpi)
    print('wrote ' + args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
