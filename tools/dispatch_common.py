"""Shared helpers of the economic-dispatch example generators.

Used by gen_economic_dispatch.py (the paper's Example 2, synthetic data) and
gen_economic_dispatch_iit54.py (the IIT 54-unit data).  Standard library plus numpy.

Everything here concerns one problem shape: n generators with quadratic costs
a_i z^2 + b_i z + c_i and one balance row sum_i P_i = D, on a ring-with-chords
communication graph, written in the formats of docs CONFIG.md.
"""

import collections

import numpy as np


def fmt(value):
    """A number as written into the YAML files (10 significant digits)."""
    text = '%.10g' % value
    if 'e' not in text and '.' not in text:
        text += '.0'
    return text


def rounded(value):
    """The value the simulator reads back from fmt(value)."""
    return float(fmt(value))


# ---------------------------------------------------------------- graph


def ring_with_chords(ids, chords):
    """Edges of the ring ids[0]-ids[1]-...-ids[-1]-ids[0] plus chords.

    chords are 1-based positions into ids, as the paper numbers its generators.
    """
    n = len(ids)
    edges = [(ids[k], ids[(k + 1) % n]) for k in range(n)]
    for j, k in chords:
        edges.append((ids[j - 1], ids[k - 1]))
    return edges


def is_connected(ids, edges, removed=()):
    """Breadth-first search: is the graph connected once `removed` are taken out?"""
    removed = set(removed)
    nodes = [v for v in ids if v not in removed]
    if not nodes:
        return False
    adjacent = collections.defaultdict(list)
    for j, k in edges:
        if j in removed or k in removed:
            continue
        adjacent[j].append(k)
        adjacent[k].append(j)
    seen = {nodes[0]}
    queue = collections.deque([nodes[0]])
    while queue:
        v = queue.popleft()
        for w in adjacent[v]:
            if w not in seen:
                seen.add(w)
                queue.append(w)
    return len(seen) == len(nodes)


# ---------------------------------------------------------------- optimum


def kkt_dispatch(a, b, demand):
    """Minimiser of sum_i a_i z_i^2 + b_i z_i subject to sum_i z_i = demand.

    Closed form: z_i = (lambda - b_i) / (2 a_i) with
    lambda = (demand + sum_i b_i / (2 a_i)) / sum_i 1 / (2 a_i).
    Checked against a direct solve of the KKT system [[H, 1], [1^T, 0]].
    Returns (lambda, z) with lambda the multiplier of the unnormalised problem
    (the marginal cost in $/MWh) and z a numpy array.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    inv = 1.0 / (2.0 * a)
    lam = (demand + np.sum(b * inv)) / np.sum(inv)
    z = (lam - b) * inv
    n = len(a)
    kkt = np.zeros((n + 1, n + 1))
    kkt[:n, :n] = np.diag(2.0 * a)
    kkt[:n, n] = 1.0
    kkt[n, :n] = 1.0
    rhs = np.concatenate([-b, [demand]])
    sol = np.linalg.solve(kkt, rhs)
    scale = max(1.0, np.max(np.abs(z)))
    if np.max(np.abs(sol[:n] - z)) > 1e-8 * scale:
        raise RuntimeError('closed-form optimum disagrees with the KKT solve')
    # the KKT multiplier nu of [H 1; 1 0] [z; nu] = [-b; D] is -lambda
    if abs(sol[n] + lam) > 1e-8 * max(1.0, abs(lam)):
        raise RuntimeError('closed-form multiplier disagrees with the KKT solve')
    return lam, z


# ------------------------------------------------------ time scales


def admissible_gamma(m_lo, m_hi):
    """The bound on gamma of [gamma_definition] (docs ALGORITHM.md 4.1)."""
    return np.sqrt(min(1.0 / 12.0,
                       m_lo ** 2 / (2.0 * (5.0 + 3.0 * m_hi) * (m_hi + 2.0))))


def slowest_rate(a, cost_scale, augmented=True):
    """Decay rate (1/s) of the slowest mode of the continuous primal-dual flow.

    Linearisation of [decentral.dynamic] with y~ = y for costs cost_scale * a_i z^2
    and the normalised balance row c = 1^T / sqrt(n):
        d/dt [y; mu] = [[-(H + aug c^T c), -c^T], [c, 0]] [y; mu] + const.
    The event-triggered run is slower than this by a little (gamma is small).
    """
    a = np.asarray(a, dtype=float)
    n = len(a)
    c = np.full((1, n), 1.0 / np.sqrt(n))
    top = -(np.diag(2.0 * cost_scale * a) + (c.T @ c if augmented else 0.0))
    mat = np.block([[top, -c.T], [c, np.zeros((1, 1))]])
    return -np.max(np.linalg.eigvals(mat).real)


def best_cost_scale(a, augmented=True):
    """cost_scale that maximises slowest_rate (scan over a log grid)."""
    grid = np.geomspace(0.1, 1000.0, 121)
    rates = [slowest_rate(a, s, augmented) for s in grid]
    k = int(np.argmax(rates))
    return grid[k], rates[k]


def continuous_reference(phases, x0, durations, cost_scale, augmented=True):
    """Reference run of the optimisation layer alone (rule continuous, physical false).

    phases: list of (a, b, demand, off) with off the set of disconnected indices;
    phase k lasts durations[k] seconds.  The flow of [decentral.dynamic] with y~ = y
    and the balance row c = 1^T / sqrt(n) (not re-normalised when columns leave) is
    linear, so it is propagated in closed form by an eigen-decomposition.  y of a
    disconnected generator stays frozen.  Returns, per phase, a dict with the optimum
    x_star, the end state y (numpy arrays) and max_abs_y_error, distance =
    sum_i (y_i - x*_i)^2 over the active generators at the end of the phase.
    """
    n = len(x0)
    c_full = np.full(n, 1.0 / np.sqrt(n))
    z = np.concatenate([np.asarray(x0, dtype=float), [0.0]])
    out = []
    for (a, b, demand, off), duration in zip(phases, durations):
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        on = np.array([k not in off for k in range(n)])
        c = c_full * on
        dn = demand / np.sqrt(n)
        _, x_on = kkt_dispatch(a[on], b[on], demand)
        x_star = z[:n].copy()
        x_star[on] = x_on
        aug = 1.0 if augmented else 0.0
        top = -(np.diag(2.0 * cost_scale * a * on) + aug * np.outer(c, c))
        mat = np.block([[top, -c[:, None]], [c[None, :], np.zeros((1, 1))]])
        k = int(np.argmax(on))
        mu_star = (-2.0 * cost_scale * a[k] * x_star[k] - cost_scale * b[k]
                   - aug * c[k] * (c @ x_star - dn)) / c[k]
        z_star = np.concatenate([x_star, [mu_star]])
        w, vec = np.linalg.eig(mat)
        coef = np.linalg.solve(vec, z - z_star)
        z = z_star + (vec @ (np.exp(w * duration) * coef)).real
        err = (z[:n] - x_star)[on]
        out.append({'x_star': x_star, 'y': z[:n].copy(),
                    'max_abs_y_error': float(np.max(np.abs(err))),
                    'distance': float(np.sum(err ** 2))})
    return out


# ---------------------------------------------------------------- YAML


def yaml_list(items):
    return '[' + ', '.join(items) + ']'


def network_yaml(header, eps, agents, edges):
    """Text of network.yaml.

    agents: list of dicts with keys id, x0, r, s, dr (lo, hi), ds (lo, hi), comment.
    The plant is dP/dt = (r + dr) P + (s + ds) u: nominal p = r*x, b = s, model errors
    dr, ds drawn by the simulator from the config's seed.
    """
    lines = [header.rstrip('\n'), 'defaults:',
             '  observer: {eps: %s, k1: 2.0, k2: 1.0, alpha: -5.0}' % fmt(eps),
             'agents:']
    for ag in agents:
        if ag.get('comment'):
            lines.append('  # ' + ag['comment'])
        lines.append('  - id: %s' % ag['id'])
        lines.append('    x0: %s' % fmt(ag['x0']))
        lines.append('    params:')
        lines.append('      dr: {uniform: %s}' % yaml_list([fmt(v) for v in ag['dr']]))
        lines.append('      ds: {uniform: %s}' % yaml_list([fmt(v) for v in ag['ds']]))
        lines.append('    plant: {p: "%s*x", b: %s, dp: "dr*x", db: ds, rho_b: %s}'
                     % (fmt(ag['r']), fmt(ag['s']),
                        fmt(max(abs(v) for v in ag['ds']))))
    lines.append('edges:')
    for j, k in edges:
        lines.append('  - [%s, %s]' % (j, k))
    return '\n'.join(lines) + '\n'


def problem_yaml(header, costs, demand, demand_comment=''):
    """Text of problem.yaml: costs (list of dicts id, a, b, c, comment) and one
    `balance` row sum_i P_i = demand."""
    lines = [header.rstrip('\n'), 'costs:']
    for co in costs:
        if co.get('comment'):
            lines.append('  # ' + co['comment'])
        lines.append('  %s: {a: %s, b: %s, c: %s}'
                     % (co['id'], fmt(co['a']), fmt(co['b']), fmt(co['c'])))
    lines.append('constraints:')
    lines.append('  - name: balance')
    if demand_comment:
        lines.append('    # ' + demand_comment)
    lines.append('    terms:')
    for co in costs:
        lines.append('      %s: 1' % co['id'])
    lines.append('    rhs: %s' % fmt(demand))
    return '\n'.join(lines) + '\n'


def optimum_table(ids, columns, heading):
    """Markdown table: one row per generator, one column per named optimum."""
    names = list(columns)
    out = ['| generator | ' + ' | '.join(names) + ' |',
           '| --- |' + ' ---: |' * len(names)]
    for k, gid in enumerate(ids):
        cells = []
        for name in names:
            value = columns[name][k]
            cells.append('-' if value is None else '%.3f' % value)
        out.append('| %s | %s |' % (gid, ' | '.join(cells)))
    return heading + '\n\n' + '\n'.join(out) + '\n'
