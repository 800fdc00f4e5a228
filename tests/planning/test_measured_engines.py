"""The default engine against the readable one with the MEASURED success models.

The planner plans by default with the lazy lattice and the compiled ARA* (rdkbook.planning.lazy,
fastsearch, _kernels); the readable reference is the eager lattice searched by
``search.arastar_ids``.  tests/planning/test_fast_planner.py proves them equal with the synthetic
model, which has no corner or turn tables; here the models are the shipped ones
(``data/success.csv``, ``data/success_laser.csv``: post-corner tables and the turn-in-place table,
whose risk ``−μ log P_turn`` the lattice, the lazy cost table and the kernel each handle), on random
maps: the same edges at the same costs, the same expansions in the same order, and the same plans
(path, cost, P, time, every segment).

A third model is the shipped one with its turn table zeroed below 10 cm (a turn that never
succeeds): at μ = 0 eq. 9 is the time alone, ``J = t``, so such a turn costs its time and no NaN
(``0 · log 0``); for μ > 0 it is forbidden (cost +∞).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import breadth_first_order
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

from rdkbook.paths import data_dir
from rdkbook.planning.lattice import (CORNER, POINT, Footprint, LatticeParams, build_lattice, configuration_space,
                                      corner_turn_log_p, turn_risk)
from rdkbook.planning.lazy import build_lazy_lattice
from rdkbook.planning.maps import Map
from rdkbook.planning.planner import Planner
from rdkbook.risk.success import load_success_model, segment_costs

from engines import same_solutions, search_both
from strategies import small_maps

SHIPPED = load_success_model(data_dir() / "success.csv")
LASER = load_success_model(data_dir() / "success_laser.csv")
#: the shipped model with turns within 10 cm of a collision that never succeed
IMPOSSIBLE_TIGHT_TURNS = dataclasses.replace(
    SHIPPED, turn_p={k: np.where(SHIPPED.delta < 0.1, 0.0, v) for k, v in SHIPPED.turn_p.items()})
MODELS = {"shipped": SHIPPED, "laser": LASER, "impossible tight turns": IMPOSSIBLE_TIGHT_TURNS}
PARAMS = {"charged": LatticeParams(), "short exits": LatticeParams(exit_length=0.12, max_corner=8),
          "free turns": LatticeParams(charge_turns=False)}
FOOTPRINTS = {"point": POINT, "small": Footprint(0.2, 0.1)}
MUS = (0.0, 2.0, 25.0)

SETTINGS = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def for_model(m: Map, model_name: str) -> Map:
    """``m`` on the model's terrains (the laser table has carpet and rocky only)."""
    if model_name != "laser":
        return m
    return Map(m.obstacle, np.minimum(m.terrain, 1), ("carpet", "rocky"), m.resolution)


@st.composite
def open_maps(draw):
    """Maps of 6 × 6 to 18 × 18 cells at 5 cm on three terrains, with none to a quarter obstacles."""
    ny, nx = draw(st.integers(6, 18)), draw(st.integers(6, 18))
    density = draw(st.sampled_from([0.0, 0.08, 0.25]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    return Map(rng.random((ny, nx)) < density, rng.integers(0, 3, (ny, nx)), ("easy", "tough", "toughest"), 0.05)


@st.composite
def queries(draw):
    """A random map, robot, lattice, measured model and μ, with a free start state and, nine times in
    ten, a goal state the lattice can reach from it (else any free state)."""
    model_name = draw(st.sampled_from(sorted(MODELS)))
    m = for_model(draw(open_maps()), model_name)
    footprint = draw(st.sampled_from(sorted(FOOTPRINTS)))
    params = draw(st.sampled_from(sorted(PARAMS)))
    lat = build_lattice(m, FOOTPRINTS[footprint], PARAMS[params])
    free = np.flatnonzero(~lat.cspace.collision.ravel())
    assume(len(free) >= 2)
    start = int(free[draw(st.integers(0, len(free) - 1))])
    graph = csr_matrix((np.ones(lat.n_edges), lat.target, lat.indptr), shape=(lat.n_states, lat.n_states))
    reachable = breadth_first_order(graph, start, return_predecessors=False)
    others = reachable[reachable != start] if draw(st.integers(0, 9)) else free[free != start]
    assume(len(others) >= 1)
    goal = int(others[draw(st.integers(0, len(others) - 1))])
    return m, footprint, params, model_name, start, goal, draw(st.sampled_from(MUS))


# ---------------------------------------------------------------------- edges and costs
@SETTINGS
@given(small_maps(max_cells=12), st.sampled_from(sorted(FOOTPRINTS)), st.sampled_from(sorted(PARAMS)),
       st.sampled_from(sorted(MODELS)))
def test_lazy_edges_cost_the_eager_edges_under_the_measured_models(m, footprint, params, model_name):
    """Every state's successors, with the corner and turn tables: same targets, order and costs (the
    turn risk is the kernel's last cost-table row in the lazy engine, part of the class in the eager)."""
    m = for_model(m, model_name)
    model, fp, p = MODELS[model_name], FOOTPRINTS[footprint], PARAMS[params]
    cs = configuration_space(m, fp)
    eager = build_lattice(m, fp, p, cspace=cs)
    lazy = build_lazy_lattice(m, fp, p, cspace=cs)
    for mu in MUS:
        costs = eager.costs(model, mu)
        assert not np.isnan(costs.cost).any()
        indptr, targets, edge_costs = lazy.all_edges(lazy.costs(model, mu))
        assert np.array_equal(indptr, eager.indptr) and np.array_equal(targets, eager.target)
        assert np.array_equal(edge_costs, eager.edge_costs(costs))


@pytest.mark.parametrize("model_name", ["shipped", "laser"])
def test_lazy_edges_cost_the_eager_edges_on_the_example_map_under_the_measured_models(model_name):
    """The RDK's footprint on the example map (corners of 22.5° and 45°, whose turn clearance is the
    nearest collision over every heading turned through, each heading's own), both measured tables."""
    from rdkbook.planning.lattice import RDK_FOOTPRINT
    from rdkbook.planning.maps import example_map

    m, model = example_map(), MODELS[model_name]
    cs = configuration_space(m, RDK_FOOTPRINT)
    eager = build_lattice(m, RDK_FOOTPRINT, cspace=cs)
    lazy = build_lazy_lattice(m, RDK_FOOTPRINT, cspace=cs)
    assert np.any(eager.class_turn_clearance[eager.class_kind == CORNER] < 0.3)  # turns the tables price
    for mu in (0.0, 3.0):
        indptr, targets, edge_costs = lazy.all_edges(lazy.costs(model, mu))
        assert np.array_equal(targets, eager.target)
        assert np.array_equal(edge_costs, eager.edge_costs(eager.costs(model, mu)))


@st.composite
def wide_maps(draw):
    """Maps of 15 × 15 to 40 × 40 cells at 5, 3 or 2 cm (exits of 10 to 25 steps along an axis, longer than
    many a map's free stretch), walls and pillars on open floor, three terrains in patches."""
    ny, nx = draw(st.integers(15, 40)), draw(st.integers(15, 40))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    obstacle = rng.random((ny, nx)) < draw(st.sampled_from([0.0, 0.01, 0.04]))
    for _ in range(draw(st.integers(0, 3))):  # walls
        r, c = int(rng.integers(ny)), int(rng.integers(nx))
        obstacle[r, c:c + int(rng.integers(2, nx))] = True
    terrain = np.repeat(np.repeat(rng.integers(0, 3, (ny // 5 + 1, nx // 5 + 1)), 5, axis=0), 5, axis=1)[:ny, :nx]
    return Map(obstacle, terrain, ("carpet", "rocky", "tough"), draw(st.sampled_from([0.05, 0.03, 0.02])))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(wide_maps(), st.sampled_from(["point", "small", "rdk"]), st.sampled_from(sorted(PARAMS)),
       st.sampled_from(["shipped", "laser"]))
def test_the_lazy_arrays_make_the_eager_edges_on_wide_maps(m, footprint, params, model_name):
    """The compiled build of the lazy lattice (one step, the corners' exits over the union of their
    steps' supercovers, the turns) on maps wider than an exit: every state's successors at the eager
    lattice's costs under the measured tables, and every edge's clearance and terrain (and a corner's
    turn's) those of its eager class — which equal costs alone would not show."""
    from rdkbook.planning.lattice import RDK_FOOTPRINT

    m = for_model(m, model_name)
    fp = {**FOOTPRINTS, "rdk": RDK_FOOTPRINT}[footprint]
    model, p = MODELS[model_name], PARAMS[params]
    cs = configuration_space(m, fp)
    eager = build_lattice(m, fp, p, cspace=cs)
    lazy = build_lazy_lattice(m, fp, p, cspace=cs)
    for mu in (0.0, 25.0):
        indptr, targets, edge_costs = lazy.all_edges(lazy.costs(model, mu))
        assert np.array_equal(indptr, eager.indptr) and np.array_equal(targets, eager.target)
        assert np.array_equal(edge_costs, eager.edge_costs(eager.costs(model, mu)))
    sources = np.repeat(np.arange(eager.n_states), np.diff(eager.indptr))
    picked = np.random.default_rng(0).choice(eager.n_edges, min(eager.n_edges, 400), replace=False)
    for j in picked.tolist():
        e, cls = lazy.edge(int(sources[j]), int(eager.target[j])), eager.edge_class[j]
        assert (e["kind"], e["clearance"], e["terrain"]) == (eager.class_kind[cls], eager.class_clearance[cls],
                                                             eager.class_terrain[cls])
        if e["kind"] == CORNER:
            assert (e["turn_clearance"], e["turn_terrain"]) == (eager.class_turn_clearance[cls],
                                                                eager.class_turn_terrain[cls])
    event(f"{eager.n_edges // 10000 * 10000}+ edges")


def _corner_map() -> Map:
    """A 1.5 × 1.5 m room (5 cm cells) with a pillar near its middle: corners at every clearance."""
    obstacle = np.zeros((30, 30), dtype=bool)
    obstacle[13:17, 13:17] = True
    return Map(obstacle, np.zeros((30, 30), dtype=int), ("carpet",), 0.05)


@pytest.mark.parametrize("mu", [0.0, 3.0])
def test_a_turn_that_never_succeeds_costs_its_time_at_mu_zero_and_is_forbidden_above(mu):
    """Eq. 9 at μ = 0 is J = t: the risk of a turn with P_turn = 0 vanishes (not NaN, not +∞); at
    μ > 0 the turn cannot be taken.  The corner's cost is its exit's plus the turn's time beyond θ_max
    plus −μ log P_turn, the same in both engines."""
    m, model = _corner_map(), IMPOSSIBLE_TIGHT_TURNS
    lat = build_lattice(m, POINT)
    corner = lat.class_kind == CORNER
    turn_log_p = corner_turn_log_p(model, lat.model_terrains(model)[lat.class_turn_terrain], lat.class_turn_clearance)
    never = corner & np.isneginf(turn_log_p)
    sure = corner & np.isfinite(turn_log_p)
    assert never.any() and sure.any()
    costs = lat.costs(model, mu)
    exit_ = segment_costs(model, mu, lat.class_length, np.zeros(lat.n_classes, dtype=int), lat.class_clearance,
                          corner=True)
    turn_time = lat.params.corner_time(lat.class_turn)
    if mu == 0:
        np.testing.assert_array_equal(costs.cost[never], exit_.cost[never] + turn_time[never])
    else:
        assert np.all(costs.cost[never] == math.inf)
    np.testing.assert_allclose(costs.cost[sure], exit_.cost[sure] + turn_time[sure] - mu * turn_log_p[sure], rtol=1e-12)
    assert np.all(np.isneginf(costs.log_p[never]))            # the plan's P still says 0
    lazy = build_lazy_lattice(m, POINT, cspace=lat.cspace)
    np.testing.assert_array_equal(lazy.all_edges(lazy.costs(model, mu))[2], lat.edge_costs(costs))


def test_turn_risk_is_minus_mu_log_p_and_nothing_at_mu_zero():
    log_p = np.array([0.0, math.log(0.5), -math.inf])
    np.testing.assert_array_equal(turn_risk(0.0, log_p), [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(turn_risk(2.0, log_p), [0.0, 2 * math.log(2), math.inf])


# ---------------------------------------------------------------------- the search
@SETTINGS
@given(queries())
def test_the_fast_search_expands_what_arastar_ids_expands_under_the_measured_models(query):
    """Every ε iteration: the same path, cost, ε, bound and number of expansions, and the states
    expanded one by one in the same order (the generic arastar's order, which arastar_ids shares)."""
    m, footprint, params, model_name, start, goal, mu = query
    run = search_both(m, FOOTPRINTS[footprint], PARAMS[params], MODELS[model_name], start, goal, mu, order=True)
    same_solutions(run.reference, run.fast)
    assert run.fast_order == run.reference_order
    event(f"{'found' if run.fast else 'unreachable'}, {len(run.fast_order) // 10 * 10}+ expansions")


@SETTINGS
@given(queries())
def test_the_fast_planner_plans_what_the_eager_planner_plans_under_the_measured_models(query):
    """The whole query through Planner: the same plan, cost, P, time and segments (P and time of
    every piece, the turns' included), or the same failure."""
    m, footprint, params, model_name, start, goal, mu = query
    model, fp, p = MODELS[model_name], FOOTPRINTS[footprint], PARAMS[params]
    fast = Planner(m, fp, model, p)
    eager = Planner(m, fp, model, p, engine="eager")
    a, b = fast.plan(fast.pose(start), fast.pose(goal), mu), eager.plan(eager.pose(start), eager.pose(goal), mu)
    da, db = a.to_dict(), b.to_dict()
    da.pop("planning_s"), db.pop("planning_s")
    assert da == db
    assert [s.path for s in a.solutions] == [s.path for s in b.solutions]
    if a.found:
        assert not any(math.isnan(v) for s in a.segments for v in (s.p, s.cost, s.time))
        turns = [s for s in a.segments if s.controller == "turn_in_place"]
        event(f"found, {'with' if turns else 'no'} turns" + (", one never succeeds" if any(s.p == 0 for s in turns) else ""))
    else:
        event("no plan")
