"""ARA* (rdkbook.planning.search) against an independent oracle, scipy.sparse.csgraph.dijkstra."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.sparse.csgraph import csgraph_from_dense, dijkstra

from rdkbook.planning.search import Solution, arastar, arastar_ids

TOL = 1e-9


# ---------------------------------------------------------------------- random graphs
@st.composite
def graphs(draw, max_nodes: int = 30):
    """A random directed graph (parallel edges, self-loops and zero costs allowed), a schedule, and a
    consistent heuristic: the exact cost to go in the same graph with every edge made cheaper by a
    random factor ("relaxed"; often misleading, which is what makes ARA*'s INCONS matter), or
    0 (Dijkstra)."""
    n = draw(st.integers(1, max_nodes))
    node = st.integers(0, n - 1)
    cost = st.one_of(st.just(0.0), st.floats(0.0, 10.0, allow_nan=False), st.integers(0, 5).map(float))
    edges = draw(st.lists(st.tuples(node, node, cost), max_size=5 * n))
    start, goal = draw(node), draw(node)
    relax = draw(st.one_of(st.none(), st.lists(st.sampled_from([0.0, 0.0, 0.1, 0.5, 1.0]),
                                               min_size=len(edges), max_size=len(edges))))
    eps = draw(st.sampled_from([1.0, 1.5, 2.0, 3.0, 5.0]))
    step = draw(st.sampled_from([0.2, 0.5, 1.0, 3.0]))
    return n, edges, start, goal, relax, eps, step


def heuristic_of(n, edges, goal, relax) -> list[float]:
    if relax is None:
        return [0.0] * n
    cheaper = [(u, v, c * f) for (u, v, c), f in zip(edges, relax)]
    to_goal = oracle(n, cheaper, goal, reverse=True)
    return [d if np.isfinite(d) else 0.0 for d in to_goal]


def oracle(n, edges, source, reverse=False):
    """Dijkstra distances from ``source`` (to it, with ``reverse``) on the graph of cheapest edges."""
    dense = np.full((n, n), np.inf)
    for u, v, c in edges:
        if reverse:
            u, v = v, u
        dense[u, v] = min(dense[u, v], c)
    return dijkstra(csgraph_from_dense(dense, null_value=np.inf), indices=source)


def adjacency(n, edges):
    out = {s: [] for s in range(n)}
    for u, v, c in edges:
        out[u].append((v, c))
    return out


def csr(n, edges):
    """CSR lists of the graph, edges in the same order as :func:`adjacency`."""
    adj = adjacency(n, edges)
    indptr, targets, costs = [0], [], []
    for s in range(n):
        for v, c in adj[s]:
            targets.append(v)
            costs.append(c)
        indptr.append(len(targets))
    return indptr, targets, list(range(len(costs))), costs


def path_cost(adj, path):
    return sum(min(c for v, c in adj[a] if v == b) for a, b in zip(path, path[1:]))


def check_run(solutions: list[Solution], adj, start, goal, optimum, eps0, step):
    if optimum == math.inf:
        assert solutions == []
        return
    assert solutions, "a reachable goal must give at least one solution"
    for i, sol in enumerate(solutions):
        assert sol.path[0] == start and sol.path[-1] == goal
        assert all(any(v == b for v, _ in adj[a]) for a, b in zip(sol.path, sol.path[1:]))
        assert sol.cost == pytest.approx(path_cost(adj, sol.path), abs=TOL)
        assert 1.0 <= sol.bound <= sol.eps + TOL
        assert sol.cost <= sol.bound * optimum + TOL          # the published ε'-suboptimality
        assert sol.eps >= 1.0
        if i:
            prev = solutions[i - 1]
            assert sol.cost <= prev.cost + TOL                # costs never increase
            assert sol.eps < prev.eps                          # ε goes down …
            expected = 1.0 if prev.bound <= 1 else max(1.0, round(prev.eps - step, 12))
            assert sol.eps == expected                         # … by eps_step, or straight to 1
            assert sol.expansions >= prev.expansions           # cumulative
    assert solutions[0].eps == eps0
    last = solutions[-1]
    assert last.eps == 1.0 and last.bound == 1.0               # down to exactly 1, never below
    assert last.cost == pytest.approx(optimum, abs=1e-7)       # and optimal


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(graphs())
def test_arastar_matches_dijkstra_on_random_graphs(case):
    n, edges, start, goal, relax, eps, step = case
    optimum = oracle(n, edges, start)[goal]
    adj = adjacency(n, edges)
    h = heuristic_of(n, edges, goal, relax)
    solutions = list(arastar(start, goal, lambda s: adj[s], h.__getitem__, eps=eps, eps_step=step))
    check_run(solutions, adj, start, goal, optimum, eps, step)


@settings(max_examples=100, deadline=None)
@given(graphs())
def test_fast_path_expands_exactly_what_the_generic_one_does(case):
    n, edges, start, goal, relax, eps, step = case
    h = heuristic_of(n, edges, goal, relax)
    adj = adjacency(n, edges)
    generic = list(arastar(start, goal, lambda s: adj[s], lambda s: h[s], eps=eps, eps_step=step))
    fast = list(arastar_ids(start, goal, *csr(n, edges), h, eps=eps, eps_step=step))
    assert [(s.path, s.cost, s.eps, s.bound, s.expansions) for s in fast] == \
           [(s.path, s.cost, s.eps, s.bound, s.expansions) for s in generic]


# ---------------------------------------------------------------------- random grid maps
@st.composite
def grid_maps(draw):
    ny, nx = draw(st.integers(2, 12)), draw(st.integers(2, 12))
    blocked = np.array(draw(st.lists(st.booleans(), min_size=ny * nx, max_size=ny * nx))).reshape(ny, nx)
    weight = np.array(draw(st.lists(st.sampled_from([1.0, 2.0, 5.0]), min_size=ny * nx, max_size=ny * nx))).reshape(ny, nx)
    start = (draw(st.integers(0, ny - 1)), draw(st.integers(0, nx - 1)))
    goal = (draw(st.integers(0, ny - 1)), draw(st.integers(0, nx - 1)))
    blocked[start] = blocked[goal] = False
    eps = draw(st.sampled_from([1.0, 2.0, 4.0]))
    return blocked, weight, start, goal, eps


@settings(max_examples=80, deadline=None)
@given(grid_maps())
def test_arastar_on_random_grid_maps_with_octile_heuristic(case):
    """8-connected grids with cell weights ≥ 1 and the octile distance: a consistent heuristic."""
    blocked, weight, start, goal, eps = case
    ny, nx = blocked.shape

    def successors(s):
        r, c = s
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                rr, cc = r + dr, c + dc
                if (dr or dc) and 0 <= rr < ny and 0 <= cc < nx and not blocked[rr, cc]:
                    yield (rr, cc), math.hypot(dr, dc) * (weight[r, c] + weight[rr, cc]) / 2

    def octile(s):
        dy, dx = abs(s[0] - goal[0]), abs(s[1] - goal[1])
        return max(dx, dy) + (math.sqrt(2) - 1) * min(dx, dy)

    ids = {(r, c): r * nx + c for r in range(ny) for c in range(nx)}
    edges = [(ids[s], ids[t], w) for s in ids if not blocked[s] for t, w in successors(s)]
    optimum = oracle(ny * nx, edges, ids[start])[ids[goal]]
    adj = {s: list(successors(s)) for s in ids}
    solutions = list(arastar(start, goal, successors, octile, eps=eps, eps_step=0.5))
    check_run(solutions, adj, start, goal, optimum, eps, 0.5)


# ---------------------------------------------------------------------- behaviour
def chain_graph(n: int):
    return {i: [(i + 1, 1.0)] for i in range(n - 1)} | {n - 1: []}


def test_plain_astar_and_dijkstra():
    graph = {"a": [("b", 1.0), ("c", 4.0)], "b": [("c", 1.0), ("d", 5.0)], "c": [("d", 1.0)], "d": []}
    h = {"a": 3.0, "b": 2.0, "c": 1.0, "d": 0.0}
    astar = list(arastar("a", "d", graph.__getitem__, h.__getitem__, eps=1.0))
    assert len(astar) == 1                      # ε = 1 from the start: one A* search
    assert astar[0].path == ("a", "b", "c", "d") and astar[0].cost == 3.0
    assert astar[0].eps == 1.0 and astar[0].bound == 1.0
    dijk = list(arastar("a", "d", graph.__getitem__, lambda s: 0.0, eps=2.0))
    assert dijk[-1].cost == 3.0 and dijk[-1].eps == 1.0


def test_start_equals_goal():
    [sol] = list(arastar("a", "a", lambda s: [("b", 1.0)], lambda s: 0.0, eps=1.0))
    assert sol.path == ("a",) and sol.cost == 0.0 and sol.bound == 1.0 and sol.expansions == 0


def test_unreachable_goal_yields_nothing():
    graph = {0: [(1, 1.0)], 1: [(0, 1.0)], 2: []}
    assert list(arastar(0, 2, graph.__getitem__, lambda s: 0.0)) == []
    assert list(arastar_ids(0, 2, [0, 1, 2, 2], [1, 0], [0, 1], [1.0, 1.0], [0.0, 0.0, 0.0])) == []
    # infinite edge costs are no edges
    assert list(arastar(0, 1, lambda s: [(1, math.inf)], lambda s: 0.0)) == []


def test_negative_or_nan_edge_cost_is_an_error():
    with pytest.raises(ValueError, match="cost -1.0"):
        list(arastar(0, 1, lambda s: [(1, -1.0)], lambda s: 0.0))
    with pytest.raises(ValueError, match="cost nan"):
        list(arastar(0, 1, lambda s: [(1, math.nan)], lambda s: 0.0))
    with pytest.raises(ValueError, match="cost -2.0"):
        arastar_ids(0, 1, [0, 1, 1], [1], [0], [-2.0], [0.0, 0.0])


def test_bad_heuristic_is_an_error():
    with pytest.raises(ValueError, match="heuristic"):
        list(arastar(0, 1, lambda s: [(1, 1.0)], lambda s: -1.0))


@pytest.mark.parametrize("kwargs, word", [
    ({"eps": 0.5}, "eps=0.5"), ({"eps": math.nan}, "eps=nan"), ({"eps": math.inf}, "eps=inf"),
    ({"eps_step": 0.0}, "eps_step=0.0"), ({"eps_step": -1.0}, "eps_step=-1.0"),
    ({"time_budget": -1.0}, "time_budget=-1.0"), ({"eps": "x"}, "eps='x'"),
])
def test_bad_schedule_fails_at_the_call(kwargs, word):
    with pytest.raises(ValueError, match=word.replace("(", r"\(")):
        arastar(0, 1, lambda s: [], lambda s: 0.0, **kwargs)   # no next() needed
    with pytest.raises(ValueError, match=word.replace("(", r"\(")):
        arastar_ids(0, 1, [0, 0, 0], [], [], [], [0.0, 0.0], **kwargs)


def test_ids_checks_states():
    with pytest.raises(ValueError, match="goal=5"):
        arastar_ids(0, 5, [0, 0, 0], [], [], [], [0.0, 0.0])


# S → A → X → Y → G costs 5 (optimal), S → B → X → Y → G 6, S → C → G 5.5.  h is consistent but
# underestimates at B, C, X and Y, so with ε = 3 the search closes X and Y through B first and only
# then finds the cheaper way to X through A: X, already closed, goes to INCONS (line 13), while the
# goal keeps its parent C.  Only INCONS brings X back (line 09'), and only the emptied CLOSED
# (line 11') lets the improvement flow on through Y to the goal in the next search.
INCONS_GRAPH = {"S": [("A", 1.0), ("B", 1.0), ("C", 1.0)], "A": [("X", 1.0)], "B": [("X", 2.0)],
                "C": [("G", 4.5)], "X": [("Y", 1.0)], "Y": [("G", 2.0)], "G": []}
INCONS_H = {"S": 1.0, "A": 1.0, "B": 0.0, "C": 0.0, "X": 0.0, "Y": 0.0, "G": 0.0}


def test_incons_carries_improved_closed_states_to_the_next_search():
    runs = [list(arastar("S", "G", INCONS_GRAPH.__getitem__, INCONS_H.__getitem__, eps=3.0, eps_step=1.0))]
    names = list(INCONS_GRAPH)
    ids = {s: i for i, s in enumerate(names)}
    edges = [(ids[u], ids[v], c) for u in names for v, c in INCONS_GRAPH[u]]
    fast = list(arastar_ids(ids["S"], ids["G"], *csr(len(names), edges), [INCONS_H[s] for s in names],
                            eps=3.0, eps_step=1.0))
    runs.append([Solution(tuple(names[i] for i in s.path), s.cost, s.eps, s.bound, s.expansions, s.elapsed)
                 for s in fast])
    for sols in runs:
        first, second, last = sols
        assert first.path == ("S", "C", "G") and first.cost == 5.5 and first.eps == 3.0
        assert first.bound == 2.75                 # 5.5 / min(g + h) = 5.5 / (g(X) + h(X)) = 5.5 / 2
        assert first.expansions == 6               # S, B, C, X, Y, A
        assert second.path == ("S", "A", "X", "Y", "G") and second.cost == 5.0 and second.eps == 2.0
        assert second.bound == 1.0 and second.expansions == 8  # X and Y again; optimality proved
        assert (last.cost, last.eps, last.bound, last.expansions) == (5.0, 1.0, 1.0, 8)  # a free last step


def test_g_values_are_reused_not_restarted():
    """A restart of weighted A* would expand the start in every iteration; ARA* expands it once,
    and within one iteration no state is expanded twice (ImprovePath's CLOSED)."""
    rng = np.random.default_rng(3)
    n = 400
    edges = [(u, v, float(c)) for u, v, c in zip(rng.integers(0, n, 3000), rng.integers(0, n, 3000),
                                                rng.uniform(0.1, 10, 3000))]
    adj = adjacency(n, edges)
    to_goal = oracle(n, edges, 1, reverse=True)
    assert np.isfinite(to_goal[0])
    # an inconsistent-looking but admissible landmark heuristic makes the first searches sloppy
    h = lambda s: 0.9 * to_goal[s] if np.isfinite(to_goal[s]) else 0.0
    expanded: list = []

    def successors(s):
        expanded.append(s)
        return adj[s]

    per_iteration, seen = [], 0
    for sol in arastar(0, 1, successors, h, eps=5.0, eps_step=1.0):
        per_iteration.append(expanded[seen:])
        seen = len(expanded)
    assert len(per_iteration) >= 2
    assert expanded.count(0) == 1
    for states in per_iteration:
        assert len(states) == len(set(states))
    assert sol.expansions == len(expanded)


def test_time_budget_zero_yields_nothing():
    assert list(arastar(0, 1, lambda s: [(1, 1.0)], lambda s: 0.0, time_budget=0.0)) == []


def test_time_budget_stops_between_iterations_with_the_best_so_far():
    graph = {0: [(1, 1.0), (2, 1.0)], 1: [(3, 5.0)], 2: [(3, 1.0)], 3: []}
    h = {0: 2.0, 1: 0.0, 2: 1.0, 3: 0.0}

    def slow(s):
        time.sleep(0.05)
        return graph[s]

    unlimited = list(arastar(0, 3, graph.__getitem__, h.__getitem__, eps=3.0, eps_step=0.5))
    limited = list(arastar(0, 3, slow, h.__getitem__, eps=3.0, eps_step=0.5, time_budget=0.02))
    assert len(unlimited) > 1 and len(limited) == 1
    assert limited[0].path == unlimited[0].path and limited[0].eps == 3.0


def test_time_budget_interrupts_an_iteration():
    n = 3000
    graph = chain_graph(n)

    def slow(s):
        time.sleep(1e-5)
        return graph[s]

    assert list(arastar(0, n - 1, slow, lambda s: 0.0, eps=1.0, time_budget=0.005)) == []
    [sol] = list(arastar(0, n - 1, graph.__getitem__, lambda s: 0.0, eps=1.0, time_budget=60.0))
    assert sol.cost == n - 1


def test_states_need_only_be_hashable():
    """Frozensets are hashable but not ordered: the heap must never compare states."""
    start, goal = frozenset(), frozenset({1, 2})

    def successors(s):
        for x in (1, 2):
            if x not in s:
                yield s | {x}, 1.0

    [*_, sol] = arastar(start, goal, successors, lambda s: float(len(goal - s)))
    assert sol.cost == 2.0 and sol.path[-1] == goal


def u_trap(size: int = 20):
    """An 8-connected grid with a U-shaped wall opening towards the start: the inflated octile
    heuristic walks into the U, so the early solutions are clearly sub-optimal."""
    blocked = np.zeros((size, size), dtype=bool)
    blocked[4:16, 14] = True
    blocked[4, 6:15] = True
    blocked[15, 6:15] = True
    start, goal = (10, 2), (10, 18)

    def successors(s):
        r, c = s
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                rr, cc = r + dr, c + dc
                if (dr or dc) and 0 <= rr < size and 0 <= cc < size and not blocked[rr, cc]:
                    yield (rr, cc), math.hypot(dr, dc)

    def octile(s):
        dy, dx = abs(s[0] - goal[0]), abs(s[1] - goal[1])
        return max(dx, dy) + (math.sqrt(2) - 1) * min(dx, dy)

    return start, goal, successors, octile


@pytest.mark.parametrize("eps, step, expected", [(2.5, 1.0, [2.5, 1.5, 1.0]), (5.0, 3.0, [5.0, 2.0, 1.0]),
                                                 (1.6, 0.2, [1.6, 1.4, 1.2, 1.0])])
def test_eps_goes_down_by_its_step_to_exactly_one(eps, step, expected):
    start, goal, successors, octile = u_trap()
    sols = list(arastar(start, goal, successors, octile, eps=eps, eps_step=step))
    assert [s.eps for s in sols] == expected
    assert all(s.bound > 1 for s in sols[:-1]) and sols[-1].bound == 1.0
