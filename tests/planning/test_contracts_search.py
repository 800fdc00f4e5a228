"""Direct contracts of ARA* (paper §IV-A; Likhachev, Gordon & Thrun 2003), for both implementations.

Each test names the behaviour it protects; a plausible one-line bug in :mod:`rdkbook.planning.search`
fails one of them by name (``tools/mutate.py`` keeps that true) — quickly: no schedule, however
bad, and no broken decrease of ε can make a search run forever.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from rdkbook.planning import search
from rdkbook.planning.search import MAX_SEARCHES, MIN_EPS_STEP, Solution, arastar, arastar_ids

# The INCONS example of tests/planning/test_search.py: h is consistent but misleading at B, C, X and Y, so
# with ε = 3 the first search closes X through B before it finds the cheaper way through A; only
# INCONS (line 13, 09') carries X into the next search and only the emptied CLOSED (11') lets the
# improvement reach the goal.  Optimal S → A → X → Y → G = 5; the first solution S → C → G = 5.5.
GRAPH = {"S": [("A", 1.0), ("B", 1.0), ("C", 1.0)], "A": [("X", 1.0)], "B": [("X", 2.0)],
         "C": [("G", 4.5)], "X": [("Y", 1.0)], "Y": [("G", 2.0)], "G": []}
H = {"S": 1.0, "A": 1.0, "B": 0.0, "C": 0.0, "X": 0.0, "Y": 0.0, "G": 0.0}


def run_both(graph: dict, h: dict, start, goal, **schedule) -> dict[str, list[Solution]]:
    """The generic and the integer implementation on the same graph (paths in the graph's names)."""
    names = list(graph)
    ids = {s: i for i, s in enumerate(names)}
    indptr, targets, costs = [0], [], []
    for s in names:
        for t, c in graph[s]:
            targets.append(ids[t])
            costs.append(c)
        indptr.append(len(targets))
    fast = arastar_ids(ids[start], ids[goal], indptr, targets, list(range(len(costs))), costs,
                       [h[s] for s in names], **schedule)
    return {
        "generic": list(arastar(start, goal, graph.__getitem__, h.__getitem__, **schedule)),
        "ids": [Solution(tuple(names[i] for i in s.path), s.cost, s.eps, s.bound, s.expansions, s.elapsed)
                for s in fast],
    }


def grid_with_trap(size: int = 14) -> tuple[dict, dict, tuple, tuple]:
    """An 8-connected grid with a U-shaped wall facing the start, and the octile heuristic: the
    inflated heuristic walks into the U, so every search but the last has a bound ε' > 1."""
    blocked = np.zeros((size, size), dtype=bool)
    blocked[3:11, 10] = True
    blocked[3, 4:11] = True
    blocked[10, 4:11] = True
    start, goal = (7, 1), (7, 12)
    graph, h = {}, {}
    for r in range(size):
        for c in range(size):
            if blocked[r, c]:
                continue
            graph[(r, c)] = [((r + dr, c + dc), math.hypot(dr, dc)) for dr in (-1, 0, 1) for dc in (-1, 0, 1)
                             if (dr or dc) and 0 <= r + dr < size and 0 <= c + dc < size and not blocked[r + dr, c + dc]]
            dy, dx = abs(r - goal[0]), abs(c - goal[1])
            h[(r, c)] = max(dx, dy) + (math.sqrt(2) - 1) * min(dx, dy)
    return graph, h, start, goal


def optimum(graph: dict, start, goal) -> float:
    names = list(graph)
    ids = {s: i for i, s in enumerate(names)}
    rows, cols, data = [], [], []
    for s in names:
        for t, c in graph[s]:
            rows.append(ids[s])
            cols.append(ids[t])
            data.append(c)
    m = csr_matrix((data, (rows, cols)), shape=(len(names),) * 2)
    return float(dijkstra(m, indices=ids[start])[ids[goal]])


@pytest.mark.timeout(10)
@pytest.mark.parametrize("schedule, word", [
    ({"eps_step": 1e-13}, "eps_step=1e-13"), ({"eps_step": MIN_EPS_STEP / 2}, "eps_step="),
    ({"eps": 1e12}, "searches"), ({"eps": 1e5, "eps_step": 0.5}, "searches"),
    ({"eps": 3.0, "eps_step": 0.0}, "eps_step=0.0"), ({"eps": 0.99}, "eps=0.99"),
])
def test_a_bad_eps_schedule_raises_value_error_at_the_call(schedule, word):
    """Schedules that could not end (a step lost in rounding, a step of 0, a near-endless
    schedule) are refused before any search starts, by both implementations."""
    with pytest.raises(ValueError, match=word):
        arastar("S", "G", GRAPH.__getitem__, H.__getitem__, **schedule)
    with pytest.raises(ValueError, match=word):
        arastar_ids(0, 1, [0, 1, 1], [1], [0], [1.0], [0.0, 0.0], **schedule)


@pytest.mark.parametrize("eps, step, expected", [(3.0, 0.5, [3.0, 2.5, 2.0, 1.5, 1.0]), (2.5, 1.0, [2.5, 1.5, 1.0]),
                                                 (1.6, 0.2, [1.6, 1.4, 1.2, 1.0]), (1.0, 0.5, [1.0])])
def test_eps_actually_decreases_by_its_step_to_exactly_1(eps, step, expected):
    graph, h, start, goal = grid_with_trap()
    best = optimum(graph, start, goal)
    for name, sols in run_both(graph, h, start, goal, eps=eps, eps_step=step).items():
        assert [s.eps for s in sols] == expected, name
        assert all(s.bound > 1 for s in sols[:-1]) and sols[-1].bound == 1.0
        assert sols[-1].cost == pytest.approx(best, rel=1e-12)
        assert all(b.cost <= a.cost for a, b in zip(sols, sols[1:]))


@pytest.mark.timeout(30)
def test_the_longest_allowed_schedule_runs_every_search_down_to_eps_1():
    """MAX_SEARCHES values of ε are allowed, and the loop's bound lets all of them run.  Here the
    bound ε' stays above 1 until the very last search (A, with g + h = 1.999 < g(goal) = 2, waits in
    OPEN until ε = 1), so ARA* needs every value of the schedule."""
    graph = {"S": [("G", 2.0), ("A", 1.0)], "A": [("G", 5.0)], "G": []}
    h = {"S": 0.0, "A": 0.999, "G": 0.0}
    step = 0.5
    eps = 1.0 + (MAX_SEARCHES - 1) * step
    for sols in run_both(graph, h, "S", "G", eps=eps, eps_step=step).values():
        assert len(sols) == MAX_SEARCHES
        assert sols[-2].eps == 1.5 and sols[-2].bound > 1
        assert sols[-1].eps == 1.0 and sols[-1].bound == 1.0 and sols[-1].cost == 2.0
    with pytest.raises(ValueError, match="searches"):
        arastar("S", "G", graph.__getitem__, h.__getitem__, eps=eps + step, eps_step=step)


@pytest.mark.timeout(30)
def test_a_broken_decrease_of_eps_cannot_make_the_search_run_forever(monkeypatch):
    """Line 07' is bounded by the schedule's length: were ε never lowered, the run would end
    (with ε > 1, which the other tests catch) instead of hanging."""
    monkeypatch.setattr(search, "_decrease", lambda eps, step, bound: eps)
    graph, h, start, goal = grid_with_trap()
    for sols in run_both(graph, h, start, goal, eps=3.0, eps_step=0.5).values():
        assert len(sols) == 6                # ⌈(3 − 1)/0.5⌉ + 1 searches, plus one for rounding
        assert {s.eps for s in sols} == {3.0}


def test_incons_is_not_dropped_the_final_cost_equals_dijkstra():
    best = optimum(GRAPH, "S", "G")
    assert best == 5.0
    for name, sols in run_both(GRAPH, H, "S", "G", eps=3.0, eps_step=1.0).items():
        first, *_, last = sols
        assert (first.path, first.cost) == (("S", "C", "G"), 5.5), name   # ε = 3 is misled …
        assert last.path == ("S", "A", "X", "Y", "G") and last.cost == best, name  # … ARA* repairs it
        assert last.eps == 1.0 and last.bound == 1.0


@pytest.mark.parametrize("seed", range(6))
def test_final_cost_equals_dijkstra_on_random_graphs_with_misleading_heuristics(seed):
    rng = np.random.default_rng(seed)
    n = 60
    graph = {i: [] for i in range(n)}
    for u, v, c in zip(rng.integers(0, n, 300), rng.integers(0, n, 300), rng.uniform(0.1, 5.0, 300)):
        graph[int(u)].append((int(v), float(c)))
    # an admissible, consistent heuristic: exact costs to go in a graph with cheaper edges
    names = list(graph)
    rows = [u for u in names for _ in graph[u]]
    cols = [v for u in names for v, _ in graph[u]]
    cheap = [c * f for u in names for (_, c), f in zip(graph[u], rng.choice([0.0, 0.2, 1.0], len(graph[u])))]
    to_goal = dijkstra(csr_matrix((cheap, (cols, rows)), shape=(n, n)), indices=1)
    h = {s: float(d) if np.isfinite(d) else 0.0 for s, d in enumerate(to_goal)}
    best = optimum(graph, 0, 1)
    results = run_both(graph, h, 0, 1, eps=3.0, eps_step=0.5)
    if not np.isfinite(best):
        assert results == {"generic": [], "ids": []}
        return
    for name, sols in results.items():
        assert sols[-1].cost == pytest.approx(best, rel=1e-12), name
        assert all(s.cost <= s.bound * best + 1e-9 for s in sols), name
    assert [s.expansions for s in results["generic"]] == [s.expansions for s in results["ids"]]


def test_the_bound_is_g_goal_over_the_least_g_plus_h_in_open_and_incons():
    """Lines 05'/13': ε' = min(ε, g(goal) / min(g + h)); the first search here publishes 5.5 / 2."""
    for sols in run_both(GRAPH, H, "S", "G", eps=3.0, eps_step=1.0).values():
        assert sols[0].bound == 2.75 and sols[0].eps == 3.0
        assert all(1.0 <= s.bound <= s.eps for s in sols)


def test_the_heuristic_is_inflated_by_eps_and_eps_1_is_a_star():
    for sols in run_both(GRAPH, H, "S", "G", eps=1.0, eps_step=0.5).values():
        assert len(sols) == 1 and sols[0].cost == 5.0 and sols[0].bound == 1.0
    for sols in run_both(GRAPH, H, "S", "G", eps=3.0, eps_step=1.0).values():
        assert sols[0].cost == 5.5  # the inflated search goes for C, whose h is 0


def test_each_search_reopens_what_it_needs_and_reuses_the_rest():
    """The second search re-expands only X and Y (CLOSED emptied, g-values kept): 6 then 8."""
    for sols in run_both(GRAPH, H, "S", "G", eps=3.0, eps_step=1.0).values():
        assert [s.expansions for s in sols] == [6, 8, 8]
