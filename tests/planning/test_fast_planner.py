"""The fast path (rdkbook.planning.lazy, rdkbook.planning.fastsearch) against the eager reference: same edges, same
costs, same expansions in the same order, same plans."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rdkbook.planning.examples import example_1, example_2, example_3
from rdkbook.planning.fastsearch import SearchSpace, arastar_lazy
from rdkbook.planning.heuristic import cell_rates, heuristic_grid, lattice_heuristic, turn_bound
from rdkbook.planning.lattice import (
    CORNER,
    POINT,
    RDK_FOOTPRINT,
    Footprint,
    LatticeParams,
    _dilate_max,
    _dilate_max_each,
    _under,
    build_lattice,
    configuration_space,
)
from rdkbook.planning.lazy import build_lazy_lattice
from rdkbook.planning.maps import Map, example_map
from rdkbook.planning.planner import Planner, synthetic_model
from rdkbook.planning.search import arastar, arastar_ids

from engines import search_both
from strategies import small_maps

MODEL = synthetic_model()
PARAMS = {"charged": LatticeParams(), "free": LatticeParams(charge_turns=False),
          "short exits": LatticeParams(exit_length=0.12, max_corner=8),
          "turn margin": LatticeParams(turn_margin=0.05), "free, turn margin": LatticeParams(charge_turns=False, turn_margin=0.1)}


def assert_same_edges(m: Map, footprint: Footprint, params: LatticeParams, mus=(0.0, 3.0)) -> None:
    """Every state's lazy successors are its eager edges: same targets, same order, same costs."""
    cs = configuration_space(m, footprint)
    eager = build_lattice(m, footprint, params, cspace=cs)
    lazy = build_lazy_lattice(m, footprint, params, cspace=cs)
    for mu in mus:
        indptr, targets, costs = lazy.all_edges(lazy.costs(MODEL, mu))
        assert np.array_equal(indptr, eager.indptr)
        assert np.array_equal(targets, eager.target)
        assert np.array_equal(costs, eager.edge_costs(eager.costs(MODEL, mu)))
    # and one state at a time, through the public successor function
    for s in np.random.default_rng(1).choice(eager.n_states, min(eager.n_states, 50), replace=False):
        lo, hi = eager.indptr[s], eager.indptr[s + 1]
        t, c = lazy.successors(int(s), lazy.costs(MODEL, mus[-1]))
        assert t.tolist() == eager.target[lo:hi].tolist()
        assert c.tolist() == eager.edge_costs(eager.costs(MODEL, mus[-1]))[lo:hi].tolist()


# ---------------------------------------------------------------------- successors
@settings(max_examples=8, deadline=None)
@given(small_maps(max_cells=12), st.sampled_from([RDK_FOOTPRINT, Footprint(0.2, 0.1), POINT]), st.sampled_from(sorted(PARAMS)))
def test_lazy_successors_are_the_eager_edges_on_random_maps(m, footprint, params):
    assert_same_edges(m, footprint, PARAMS[params])


@pytest.mark.parametrize("footprint,params", [(RDK_FOOTPRINT, "charged"), (POINT, "free")], ids=["rdk", "point"])
def test_lazy_successors_are_the_eager_edges_on_the_example_map(footprint, params):
    assert_same_edges(example_map(), footprint, PARAMS[params], mus=(5.0,))


def test_edge_info_describes_the_eager_class():
    m = example_map()
    eager = build_lattice(m)
    lazy = build_lazy_lattice(m, cspace=eager.cspace)
    rng = np.random.default_rng(3)
    corners = 0
    for s in rng.choice(eager.n_states, 300, replace=False):
        for j in range(eager.indptr[s], eager.indptr[s + 1]):
            e = lazy.edge(int(s), int(eager.target[j]))
            cls = eager.edge_class[j]
            assert e["kind"] == eager.class_kind[cls]
            assert e["length"] == eager.class_length[cls]
            assert e["clearance"] == eager.class_clearance[cls]
            assert e["terrain"] == eager.class_terrain[cls]
            assert e["turn"] == eager.class_turn[cls]
            if e["kind"] == CORNER:  # its turn in place: the nearest collision over every heading turned through
                assert e["turn_clearance"] == eager.class_turn_clearance[cls]
                assert e["turn_terrain"] == eager.class_turn_terrain[cls]
                corners += 1
    assert corners > 100
    with pytest.raises(ValueError, match="no edge"):
        lazy.edge(0, 1)


def test_fast_dilation_is_the_maximum_filter():
    rng = np.random.default_rng(0)
    for _ in range(100):
        ny, nx = rng.integers(1, 25, 2)
        grid = rng.integers(0, rng.integers(1, 4), (ny, nx)).astype(np.int8)
        size = 2 * int(rng.integers(0, 4)) + 1
        kernel = rng.random((size, size)) < 0.5
        kernel[rng.integers(size), rng.integers(size)] = True
        for outside in (0, 1, 2):
            assert np.array_equal(_dilate_max(grid, kernel, outside), _under(grid, kernel, outside))


def test_one_padding_for_many_kernels_is_the_maximum_filter_of_each():
    """``_dilate_max_each`` (the configuration space's 16 headings, the 16 turns' sweeps: the grid
    padded and summed once) gives each kernel's maximum filter; kernels of several sides are refused."""
    rng = np.random.default_rng(1)
    for _ in range(40):
        ny, nx = rng.integers(1, 25, 2)
        grid = rng.integers(0, rng.integers(1, 4), (ny, nx)).astype(np.int8)
        size = 2 * int(rng.integers(0, 4)) + 1
        kernels = rng.random((int(rng.integers(1, 6)), size, size)) < 0.4
        kernels[:, size // 2, size // 2] = True
        for outside in (0, 1, 2):
            dilated = _dilate_max_each(grid, list(kernels), outside)
            assert len(dilated) == len(kernels)
            for got, kernel in zip(dilated, kernels):
                assert np.array_equal(got, _under(grid, kernel, outside))
    with pytest.raises(ValueError, match="squares of one side"):
        _dilate_max_each(np.zeros((4, 4), dtype=np.int8), [np.ones((3, 3), bool), np.ones((5, 5), bool)], 1)


# ---------------------------------------------------------------------- the heuristic
@pytest.mark.parametrize("footprint", [RDK_FOOTPRINT, POINT], ids=["rdk", "point"])
@pytest.mark.parametrize("mu", [0.0, 7.0])
def test_compact_heuristic_equals_the_sparse_dijkstra(footprint, mu):
    m = example_map()
    cs = configuration_space(m, footprint)
    lazy = build_lazy_lattice(m, footprint, cspace=cs)
    goal = m.cell(3.6, 0.875)
    assert np.array_equal(lazy.cell_rates(MODEL, mu), cell_rates(cs, MODEL, mu))
    assert np.array_equal(lazy.heuristic_grid(MODEL, goal, mu), heuristic_grid(cs, MODEL, goal, mu))


def test_one_lattice_s_heuristic_at_one_mu_after_another_is_each_mu_s():
    """A planner re-plans at a new μ with the lattice it keeps (what it keeps is the same at every μ)."""
    m = example_map()
    cs = configuration_space(m, RDK_FOOTPRINT)
    lazy = build_lazy_lattice(m, RDK_FOOTPRINT, cspace=cs)
    goal = m.cell(3.6, 0.875)
    for mu in (0.0, 7.0, 30.0, 0.0):
        assert np.array_equal(lazy.cell_rates(MODEL, mu), cell_rates(cs, MODEL, mu))
        assert np.array_equal(lazy.heuristic_grid(MODEL, goal, mu), heuristic_grid(cs, MODEL, goal, mu))
    assert not np.array_equal(lazy.cell_rates(MODEL, 0.0), lazy.cell_rates(MODEL, 30.0))


# ---------------------------------------------------------------------- the search
def _runs(m, footprint, params, start, goal, mu, eps=3.0, eps_step=0.5):
    cs = configuration_space(m, footprint)
    eager = build_lattice(m, footprint, params, cspace=cs)
    lazy = build_lazy_lattice(m, footprint, params, cspace=cs)
    s = eager.state_id(0, *m.cell(*start))
    t = eager.state_id(0, *m.cell(*goal))
    grid = heuristic_grid(cs, MODEL, m.cell(*goal), mu)
    h = lattice_heuristic(grid, 0, params).tolist()
    costs = eager.costs(MODEL, mu)
    indptr, target, edge_class = eager.search_lists
    reference = list(arastar_ids(s, t, indptr, target, edge_class, costs.cost_list, h, eps=eps, eps_step=eps_step))
    fast = list(arastar_lazy(s, t, lazy, lazy.costs(MODEL, mu), grid, turn_bound(0, params), eps=eps,
                             eps_step=eps_step))
    return eager, lazy, reference, fast, (s, t, h, costs)


def _same(a, b):
    assert len(a) == len(b) > 0
    for x, y in zip(a, b):
        assert (x.path, x.cost, x.eps, x.bound, x.expansions) == (y.path, y.cost, y.eps, y.bound, y.expansions)


@pytest.mark.parametrize("footprint", [RDK_FOOTPRINT, POINT], ids=["rdk", "point"])
@pytest.mark.parametrize("params", ["charged", "free"])
@pytest.mark.parametrize("mu", [0.0, 5.0])
def test_fast_arastar_is_arastar_ids(footprint, params, mu):
    *_, reference, fast, _ = _runs(example_map(), footprint, PARAMS[params], (0.4, 0.875), (3.6, 0.875), mu)
    _same(reference, fast)
    assert fast[-1].eps == 1.0 and len(fast) > 1


@pytest.mark.parametrize("params", ["charged", "free"])
def test_fast_arastar_expands_the_same_states_in_the_same_order_as_the_generic_arastar(params):
    """The generic arastar, with a successor function that records its calls, gives the order of
    expansions over all iterations; the fast path, paused after every expansion (a chunk of one),
    shows which state it closed each time.  Both orders must be the same."""
    m = example_map()
    s, t = (build_lazy_lattice(m, POINT, PARAMS[params]).state_id(0, *m.cell(*xy)) for xy in ((0.4, 0.875), (3.6, 0.875)))
    run = search_both(m, RDK_FOOTPRINT, PARAMS[params], MODEL, s, t, 0.0, order=True)
    _same(run.reference, run.fast)
    assert run.fast_order == run.reference_order and len(set(run.reference_order)) > 30


def test_the_fast_lower_bound_is_the_least_g_plus_h_over_open_and_incons():
    """Lines 05'/13': min over OPEN ∪ INCONS of g(s) + h(s), h(s) = grid[cell] + turn bound[heading]
    (a 2 × 2 map: state s is heading s // 4, cell s % 4)."""
    from rdkbook.planning import _kernels

    grid, turn = np.array([0.0, 1.0, 2.0, 3.0]), np.arange(16, dtype=float) * 10
    g = np.zeros(64)
    g[[1, 6, 9]] = [5.0, 0.5, 1.0]       # h: 1 + 0, 2 + 10, 1 + 20
    heap = np.zeros((4, 4))
    heap[:2, 3] = [1, 6]                  # OPEN = {1, 6}: g + h = 6, 12.5
    incons = np.array([9, 0, 0, 0])
    for n_incons, lower in ((0, 6.0), (1, 6.0)):
        ctr = np.array([0, 0, 2, n_incons, 0])
        assert _kernels.lower_bound(grid, turn, g, heap, incons, ctr) == lower
    g[9] = -20.0                          # INCONS = {9}: g + h = 1 < 6
    assert _kernels.lower_bound(grid, turn, g, heap, incons, np.array([0, 0, 2, 1, 0])) == 1.0
    assert _kernels.lower_bound(grid, turn, g, heap, incons, np.array([0, 0, 0, 0, 0])) == math.inf


@pytest.mark.parametrize("eps,eps_step", [(1.0, 0.5), (5.0, 1.0), (2.0, 0.25)])
def test_fast_arastar_follows_any_schedule(eps, eps_step):
    *_, reference, fast, _ = _runs(example_map(), RDK_FOOTPRINT, PARAMS["free"], (0.4, 0.875), (3.6, 0.875),
                                   10.0, eps, eps_step)
    _same(reference, fast)


def test_fast_arastar_unreachable_goal_and_start_is_goal():
    m = Map(np.array([[0, 0, 1, 0, 0]] * 5, dtype=bool), np.zeros((5, 5), dtype=int), ("carpet",), 0.05)
    lazy = build_lazy_lattice(m, POINT, PARAMS["free"])
    grid = np.zeros(m.shape)
    table = lazy.costs(MODEL, 1.0)
    assert list(arastar_lazy(lazy.state_id(0, 2, 0), lazy.state_id(0, 2, 4), lazy, table, grid, np.zeros(16))) == []
    *_, sol = list(arastar_lazy(lazy.state_id(0, 2, 0), lazy.state_id(0, 2, 0), lazy, table, grid, np.zeros(16)))
    assert sol.eps == 1.0 and sol.path == (lazy.state_id(0, 2, 0),) and sol.cost == 0.0 and sol.bound == 1.0
    with pytest.raises(ValueError, match="not a state"):
        arastar_lazy(-1, 0, lazy, table, grid, np.zeros(16))
    with pytest.raises(ValueError, match="eps"):
        arastar_lazy(0, 0, lazy, table, grid, np.zeros(16), eps=0.5)


def test_search_space_is_reset_between_searches_and_owned_by_one():
    m = example_map()
    lazy = build_lazy_lattice(m, RDK_FOOTPRINT, PARAMS["charged"])
    table = lazy.costs(MODEL, 3.0)
    goal = m.cell(3.6, 0.875)
    grid = lazy.heuristic_grid(MODEL, goal, 3.0)
    s, t = lazy.state_id(0, *m.cell(0.4, 0.875)), lazy.state_id(0, *goal)
    space = SearchSpace(lazy.n_states, capacity=4)  # tiny: the containers must grow
    first = list(arastar_lazy(s, t, lazy, table, grid, turn_bound(0, lazy.params), space=space))
    again = list(arastar_lazy(s, t, lazy, table, grid, turn_bound(0, lazy.params), space=space))
    fresh = list(arastar_lazy(s, t, lazy, table, grid, turn_bound(0, lazy.params)))
    _same(first, again)
    _same(first, fresh)
    one = arastar_lazy(s, t, lazy, table, grid, turn_bound(0, lazy.params), space=space)
    next(one)
    two = arastar_lazy(s, t, lazy, table, grid, turn_bound(0, lazy.params), space=space)
    next(two)
    with pytest.raises(RuntimeError, match="one search at a time"):
        next(one)


def test_fast_time_budget_zero_yields_nothing():
    m = example_map()
    lazy = build_lazy_lattice(m, RDK_FOOTPRINT, PARAMS["charged"])
    goal = m.cell(3.6, 0.875)
    grid = lazy.heuristic_grid(MODEL, goal, 3.0)
    run = arastar_lazy(lazy.state_id(0, *m.cell(0.4, 0.875)), lazy.state_id(0, *goal), lazy, lazy.costs(MODEL, 3.0),
                       grid, turn_bound(0, lazy.params), time_budget=0.0)
    assert list(run) == []


# ---------------------------------------------------------------------- the planner
@pytest.mark.parametrize("example", [example_1, example_2, example_3], ids=["example_1", "example_2", "example_3"])
def test_fast_planner_plans_equal_the_eager_planners(example):
    ex = example()
    fast = Planner(ex.map, ex.footprint, MODEL, ex.params)
    eager = Planner(ex.map, ex.footprint, MODEL, ex.params, engine="eager")
    for mu in (0.0, 30.0):
        a, b = fast.plan(ex.start, ex.goal, mu), eager.plan(ex.start, ex.goal, mu)
        assert a.found and b.found
        da, db = a.to_dict(), b.to_dict()
        da.pop("planning_s"), db.pop("planning_s")
        assert da == db
        assert [s.path for s in a.solutions] == [s.path for s in b.solutions]


def test_fast_planner_successors_drive_the_generic_arastar_to_the_same_solutions():
    ex = example_1()
    planner = Planner(ex.map, ex.footprint, MODEL, ex.params)
    s, t = planner.state(ex.start), planner.state(ex.goal)
    h = planner.heuristic(t, 4.0)
    generic = list(arastar(s, t, planner.successors(4.0), h.__getitem__))
    _same(generic, list(planner.search(ex.start, ex.goal, 4.0)))
    eager_succ = Planner(ex.map, ex.footprint, MODEL, ex.params, engine="eager").successors(4.0)
    fast_succ = planner.successors(4.0)
    for state in range(0, planner.lattice.n_states, 97):
        assert list(fast_succ(state)) == list(eager_succ(state))


def test_fast_planner_builds_the_eager_lattice_only_when_asked():
    ex = example_1()
    planner = Planner(ex.map, ex.footprint, MODEL, ex.params)
    assert planner._lattice is None
    planner.plan(ex.start, ex.goal, 1.0)
    assert planner._lattice is None
    assert planner.lattice.n_states == planner.lazy_lattice.n_states
    assert planner.lattice.cspace is planner.cspace


def test_planner_rejects_an_unknown_engine():
    with pytest.raises(ValueError, match="engine='slow'"):
        Planner(example_map(), model=MODEL, engine="slow")


def test_planner_progress_reports_build_and_search():
    calls = []
    planner = Planner(example_map(), model=MODEL, progress=lambda *a: calls.append(a))
    assert [c for c in calls if c[0] == "build"] == [("build", i, 4) for i in range(1, 5)]
    from rdkbook.planning import fastsearch

    saved = fastsearch.CHUNK
    try:
        fastsearch.CHUNK = 10
        planner.plan((0.4, 0.875, 0.0), (3.6, 0.875, 0.0), 1.0)
    finally:
        fastsearch.CHUNK = saved
    search = [c for c in calls if c[0] == "search"]
    assert search and all(b[1] > a[1] for a, b in zip(search, search[1:]))


def test_whole_query_budget_counts_the_build():
    from rdkbook.planning.planner import plan

    result = plan(example_map(), (0.4, 0.875, 0.0), (3.6, 0.875, 0.0), 1.0, model=MODEL, time_budget=1e-6)
    assert not result.found and "time budget" in result.message
    assert math.isfinite(plan(example_map(), (0.4, 0.875, 0.0), (3.6, 0.875, 0.0), 1.0, model=MODEL).cost)
