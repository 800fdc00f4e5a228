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
    return (p.found, p.cost, p.expansions, p.p_success, p.time, p.segments)  # every segment whole: the edges a
    # planner keeps between plans (Planner._edges) are priced anew at each μ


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


SPREAD = {("slow", "carpet"): 0.04, ("fast", "carpet"): 0.06, ("slow", "rocky"): 0.07, ("fast", "rocky"): 0.12}
SPEEDS = {("slow", "carpet"): 0.391, ("fast", "carpet"): 0.623, ("slow", "rocky"): 0.356, ("fast", "rocky"): 0.591}


@pytest.mark.parametrize("mu", [0.0, 5.0, 60.0])
def test_plan_reports_eqs_7_to_9_of_its_segments_measured_on_the_map(mu):
    """Each walked segment's clearance, terrain, controller, time and P are what the map and the
    model's closed form give (brute force, tests/oracles.py); each corner's turn in place costs
    (|Δθ| − θ_max)/ω plus the overhead and is sure (no turn table); and the plan's P, time and cost
    are eq. 7's product, the sum of the times and eq. 9's J of those."""
    from rdkbook.risk.success import SuccessModel

    from oracles import point_clearance, roughest_terrain, synthetic_segment

    grid = np.linspace(0.01, 0.5, 50)
    model = SuccessModel.synthetic(SPREAD, SPEEDS, delta=grid)
    m = example_map()
    start = (0.075, 0.875, 0.0)  # 7.5 cm from the map's west edge: the first segment is at risk too
    plan = Planner(m, footprint=POINT, model=model).plan(start, OTHER_GOAL, mu)
    assert plan.found and plan.eps == 1.0 and plan.expansions == plan.solutions[-1].expansions
    assert plan.segments[0].p < 1
    p_total, time_total, cost_total, corners = 1.0, 0.0, 0.0, 0
    for s in plan.segments:
        if s.controller == "turn_in_place":
            turn = abs((s.end[2] - s.start[2] + math.pi) % (2 * math.pi) - math.pi)
            beyond = max(0.0, turn - math.radians(15.0))
            time, p, cost = beyond / 0.2096 + (0.25 if beyond > 0 else 0.0), 1.0, None
            corners += 1
        else:
            length = math.hypot(s.end[0] - s.start[0], s.end[1] - s.start[1])
            delta = point_clearance(m, s.start, s.end)
            terrain = roughest_terrain(m, s.start, s.end)
            controller, time, p, cost = synthetic_segment(SPREAD, SPEEDS, terrain, length, delta, mu, grid)
            assert (s.controller, s.terrain) == (controller, terrain), s
            assert s.clearance == pytest.approx(delta, abs=1e-9) and s.length == pytest.approx(length, rel=1e-9)
        assert s.time == pytest.approx(time, rel=1e-9) and s.p == pytest.approx(p, rel=1e-9), s
        p_total, time_total, cost_total = p_total * p, time_total + time, cost_total + (time if cost is None else cost)
    assert corners > 0 and len(plan.segments) > corners
    assert plan.p_success == pytest.approx(p_total, rel=1e-9)
    assert plan.time == pytest.approx(time_total, rel=1e-9)
    assert plan.cost == pytest.approx(cost_total, rel=1e-9)
def test_start_and_goal_snap_to_the_nearest_state():
    pl = Planner(example_map(), footprint=POINT, model=MODEL)
    s = pl.state((1.01, 2.04, math.radians(40)))
    assert pl.lattice.pose(s) == pytest.approx((1.025, 2.025, math.radians(45)))
    with pytest.raises(ValueError, match="collision"):
        pl.state((2.0, 0.3, 0.0))  # inside block A
    with pytest.raises(ValueError, match="μ"):
        pl.plan(EXAMPLE_START, EXAMPLE_GOAL, -1.0)


def test_the_promise_fingerprint_follows_what_plans_promise(monkeypatch):
    """Each part of the promise that the canonical search may never meet changes the fingerprint: the
    arrival after a turn from rest, a chained corner's blend, the ground a transient turned on and the
    ground it crosses, a line onto new ground, the exit runs taken from those that came through their
    turn, a long arc; the same model gives the same digest."""
    from rdkbook.planning import promise
    from rdkbook.planning.fingerprint import promise_fingerprint
    from rdkbook.risk.success import load_success_model

    model = load_success_model()
    base = promise_fingerprint(model)
    assert promise_fingerprint(model) == base and promise_fingerprint() == base
    changes = [("_arrivals", lambda plan, m: {}), ("chain_weight", lambda start, length: 1.0),
               ("GROUND_TABLE", "steady"), ("TRANSIENT_TERRAIN", "turn"), ("_entry_pieces", lambda *a: []),
               ("EXIT_RUNS", "all"), ("LONG_ARC_AFTER", 9), ("chain_depth_weight", lambda start: 1.0)]
    for name, value in changes:
        with monkeypatch.context() as m:
            m.setattr(promise, name, value)
            assert promise_fingerprint(model) != base, name
