"""Direct contracts of the planner (paper §IV, §V-B): a Planner reused across μ, starts and goals
plans exactly what a fresh one plans — cost, path *and* search effort.

Each test names the behaviour it protects; a plausible one-line bug in :mod:`rdkbook.planning.planner`
fails one of them by name (``tools/mutate.py`` keeps that true).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rdkbook.planning.lattice import POINT
from rdkbook.planning.maps import EXAMPLE_GOAL, EXAMPLE_START, example_map
from rdkbook.planning.planner import Planner, synthetic_model

MODEL = synthetic_model()
OTHER_GOAL = (3.6, 3.4, 0.0)


def fingerprint(p) -> tuple:
    return (p.found, p.cost, p.expansions, p.p_success, p.time, tuple((s.start, s.end, s.controller) for s in p.segments))


KEYS = ((0.0, EXAMPLE_GOAL), (5.0, EXAMPLE_GOAL), (100.0, EXAMPLE_GOAL), (5.0, OTHER_GOAL), (100.0, OTHER_GOAL))


@pytest.fixture(scope="module")
def fresh() -> dict:
    """For each (μ, goal): the plan of a fresh Planner and the heuristic it planned with."""
    out = {}
    for mu, goal in KEYS:
        pl = Planner(example_map(), model=MODEL)
        plan = fingerprint(pl.plan(EXAMPLE_START, goal, mu))
        out[mu, goal] = plan, list(pl.heuristic(pl.state(goal, "goal"), mu))
    return out


def test_replanning_with_a_new_mu_on_one_planner_equals_a_fresh_planner(fresh):
    """μ = 100 then μ = 0 on one Planner must not keep μ = 100's costs or heuristic: same cost,
    same plan and the same number of expansions as a fresh Planner."""
    reused = Planner(example_map(), model=MODEL)
    for mu in (100.0, 0.0, 5.0, 0.0, 100.0):
        assert fingerprint(reused.plan(EXAMPLE_START, EXAMPLE_GOAL, mu)) == fresh[mu, EXAMPLE_GOAL][0], f"μ={mu}"


def test_replanning_to_a_new_goal_on_one_planner_equals_a_fresh_planner(fresh):
    reused = Planner(example_map(), model=MODEL)
    for goal, mu in ((EXAMPLE_GOAL, 5.0), (OTHER_GOAL, 5.0), (EXAMPLE_GOAL, 5.0), (OTHER_GOAL, 100.0)):
        assert fingerprint(reused.plan(EXAMPLE_START, goal, mu)) == fresh[mu, goal][0], f"goal {goal}, μ={mu}"


def test_heuristic_cache_is_keyed_by_goal_and_mu(fresh):
    reused = Planner(example_map(), model=MODEL)
    state = {g: reused.state(g, "goal") for g in (EXAMPLE_GOAL, OTHER_GOAL)}
    for mu, goal in ((100.0, EXAMPLE_GOAL), (0.0, EXAMPLE_GOAL), (100.0, OTHER_GOAL), (5.0, OTHER_GOAL),
                     (5.0, EXAMPLE_GOAL), (100.0, EXAMPLE_GOAL)):
        assert reused.heuristic(state[goal], mu) == fresh[mu, goal][1], f"{goal}, μ={mu}"
    assert fresh[0.0, EXAMPLE_GOAL][1] != fresh[100.0, EXAMPLE_GOAL][1]  # the risk heuristic depends on μ


def test_edge_costs_follow_mu():
    reused = Planner(example_map(), footprint=POINT, model=MODEL)
    for mu in (30.0, 0.0, 30.0):
        costs = reused.costs(mu)
        assert costs.mu == mu
        assert np.array_equal(costs.cost, reused.lattice.costs(MODEL, mu).cost)


def test_plan_reports_what_it_found_eq7_and_eq9():
    p = Planner(example_map(), model=MODEL).plan(EXAMPLE_START, EXAMPLE_GOAL, 5.0)
    assert p.found and p.eps == 1.0 and p.bound == 1.0
    assert p.cost == pytest.approx(sum(s.cost for s in p.segments), rel=1e-12)
    assert p.p_success == pytest.approx(math.prod(s.p for s in p.segments), rel=1e-12)
    assert p.time == pytest.approx(sum(s.time for s in p.segments), rel=1e-12)
    assert p.cost == pytest.approx(p.time - 5.0 * math.log(p.p_success), rel=1e-9)
    assert p.expansions == p.solutions[-1].expansions


def test_start_and_goal_snap_to_the_nearest_state():
    pl = Planner(example_map(), footprint=POINT, model=MODEL)
    s = pl.state((1.01, 2.04, math.radians(40)))
    assert pl.lattice.pose(s) == pytest.approx((1.025, 2.025, math.radians(45)))
    with pytest.raises(ValueError, match="collision"):
        pl.state((2.0, 0.3, 0.0))  # inside block A
    with pytest.raises(ValueError, match="μ"):
        pl.plan(EXAMPLE_START, EXAMPLE_GOAL, -1.0)
