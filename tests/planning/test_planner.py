"""The planner (rdkbook.planning.planner) and ``rdkbook plan``: plans are optimal, consistent and well reported."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from rdkbook.cli import main
from rdkbook.planning.lattice import HEADING_ANGLES, POINT, TURN_CONTROLLER, TURN_IN_PLACE_RATE, LatticeParams
from rdkbook.planning.maps import EXAMPLE_GOAL, EXAMPLE_START, MAP_DIR, Map, example_map
from rdkbook.planning.planner import Planner, default_model, parse_pose, plan, synthetic_model
from rdkbook.planning.search import arastar
from rdkbook.risk.success import SuccessModel, segment_costs
from rdkbook.robot.terrain import TERRAIN_ORDER

START, GOAL = EXAMPLE_START, EXAMPLE_GOAL


@pytest.fixture(scope="module")
def planner() -> Planner:
    return Planner(example_map(), model=synthetic_model())


def optimum(pl: Planner, mu: float, start, goal) -> float:
    lat = pl.lattice
    graph = csr_matrix((lat.edge_costs(pl.costs(mu)), lat.target, lat.indptr), shape=(lat.n_states,) * 2)
    return dijkstra(graph, indices=pl.state(start))[pl.state(goal)]


@pytest.mark.parametrize("mu", [0.0, 2.0, 30.0, 200.0])
def test_plans_are_optimal_and_add_up(planner, mu):
    p = planner.plan(START, GOAL, mu)
    assert p.found and p.eps == 1.0 and p.bound == 1.0 and p.message == ""
    assert p.cost == pytest.approx(optimum(planner, mu, START, GOAL), rel=1e-12)
    segs = p.segments
    assert segs[0].start == p.start == pytest.approx((0.425, 0.875, 0.0))
    assert segs[-1].end == p.goal == pytest.approx((3.625, 0.875, 0.0))
    assert all(a.end == b.start for a, b in zip(segs, segs[1:]))
    assert p.time == pytest.approx(sum(s.time for s in segs))
    assert p.p_success == pytest.approx(math.prod(s.p for s in segs))
    assert p.cost == pytest.approx(sum(s.cost for s in segs))
    # eq. 9 with the turns' time: J = t − μ log P
    assert p.cost == pytest.approx(p.time - mu * math.log(p.p_success), rel=1e-9)
    model = planner.model
    params = planner.lattice.params
    after_corner = False
    for s in segs:
        if s.controller == TURN_CONTROLLER:
            assert s.length == 0 and s.p == 1 and s.start[:2] == s.end[:2]
            turned = abs((s.end[2] - s.start[2] + math.pi) % (2 * math.pi) - math.pi)
            # the controller turns in place only beyond θ_max (§III-C)
            assert s.time == pytest.approx((turned - params.max_heading_error) / TURN_IN_PLACE_RATE
                                           + params.turn_overhead)
            after_corner = True
            continue
        # the recorded controller is the best one for this segment (§IV-C); an exit after a
        # corner is priced with the post-corner table
        costs = {c: segment_costs(SuccessModel(model.length, model.delta,
                                               {(c, t): model.p[(c, t)] for t in model.terrains},
                                               {(c, t): model.speeds[(c, t)] for t in model.terrains},
                                               {(c, t): model.corner_p[(c, t)] for t in model.terrains},
                                               {(c, t): model.corner_speeds[(c, t)] for t in model.terrains}),
                                  mu, s.length, model.terrains.index(s.terrain), s.clearance, corner=after_corner).cost
                 for c in model.controllers}
        after_corner = False
        assert costs[s.controller] == pytest.approx(min(costs.values())) == pytest.approx(s.cost)
        assert s.length == pytest.approx(math.hypot(s.end[0] - s.start[0], s.end[1] - s.start[1]))
        assert s.start[2] == s.end[2] and s.clearance > 0


def test_larger_mu_buys_safety_with_time(planner):
    """For optimal plans, raising μ can only raise P and the time (the weighted-sum trade-off)."""
    plans = [planner.plan(START, GOAL, mu) for mu in (0, 1, 3, 10, 30, 100, 300)]
    for a, b in zip(plans, plans[1:]):
        assert b.p_success >= a.p_success - 1e-9
        assert b.time >= a.time - 1e-9
    assert plans[0].p_success < 0.2 < 0.6 < plans[-1].p_success
    assert {s.controller for s in plans[0].segments} == {"fast"}
    assert "slow" in {s.controller for s in plans[2].segments}


def test_paper_mode_free_turns(planner):
    free = Planner(example_map(), model=synthetic_model(), params=LatticeParams(charge_turns=False))
    p = free.plan(START, GOAL, 30.0)
    turns = [s for s in p.segments if s.controller == TURN_CONTROLLER]
    assert turns and all(s.cost == 0 for s in turns) and all(s.time > 0 for s in turns)
    assert p.cost == pytest.approx(optimum(free, 30.0, START, GOAL), rel=1e-12)
    assert p.cost < planner.plan(START, GOAL, 30.0).cost


def test_both_heuristics_give_optimal_plans():
    paper = Planner(example_map(), model=synthetic_model(), risk_heuristic=False)
    for mu in (0.0, 50.0):
        a = paper.plan(START, GOAL, mu)
        assert a.cost == pytest.approx(optimum(paper, mu, START, GOAL), rel=1e-12)


def test_anytime_history(planner):
    p = planner.plan(START, GOAL, 100.0, eps=3.0, eps_step=0.5)
    sols = p.solutions
    assert [s.eps for s in sols][0] == 3.0 and sols[-1].eps == 1.0
    assert all(b.cost <= a.cost + 1e-9 for a, b in zip(sols, sols[1:]))
    assert all(1 <= s.bound <= s.eps for s in sols)
    assert sols[-1].expansions == p.expansions


def test_point_robot_takes_the_narrow_gap():
    m = example_map()
    rdk = plan(m, START, GOAL, 500.0, model=synthetic_model())
    point = plan(m, START, GOAL, 500.0, model=synthetic_model(), footprint=POINT)
    assert point.time < rdk.time and point.p_success > 0.99
    y_at_wall = [s.end[1] for s in point.segments if abs(s.end[0] - 2.0) < 0.2]
    assert max(y_at_wall) < 1.15                                # straight through gap 1


def test_localisation_margin_keeps_the_plan_further_away():
    m = example_map()
    plain = plan(m, START, GOAL, 0.0, model=synthetic_model(), footprint=POINT)
    buffered = plan(m, START, GOAL, 0.0, model=synthetic_model(), footprint=POINT, margin=0.1)
    inflated = m.inflated(0.1)
    for p in (plain, buffered):
        assert p.found
    for s in buffered.segments:
        assert not inflated.obstacle[inflated.cell(*s.end[:2])]


def test_unreachable_goal_is_a_plan_that_says_so():
    obstacle = np.zeros((20, 20), dtype=bool)
    obstacle[8:13, 8] = obstacle[8:13, 12] = obstacle[8, 8:13] = obstacle[12, 8:13] = True
    m = Map(obstacle, np.zeros((20, 20), dtype=int), ("carpet",), 0.05)
    p = plan(m, (0.1, 0.1, 0.0), (0.5, 0.5, 0.0), 1.0, footprint=POINT, model=synthetic_model())
    assert not p.found and p.segments == () and "cannot be reached" in p.message
    d = p.to_dict()
    assert d["found"] is False and d["time_s"] is None and d["segments"] == []
    json.dumps(d, allow_nan=False)


def test_start_equals_goal(planner):
    p = planner.plan(START, START, 1.0)
    assert p.found and p.segments == () and p.time == 0 and p.p_success == 1 and p.cost == 0


def test_time_budget_zero():
    p = plan(example_map(), START, GOAL, 100.0, model=synthetic_model(), time_budget=0.0)
    assert not p.found and "time budget" in p.message


@pytest.mark.parametrize("start, goal, mu, message", [
    ((-0.1, 1.0, 0.0), GOAL, 1.0, "start .* off the map"),
    (START, (3.6, 4.2, 0.0), 1.0, "goal .* off the map"),
    ((2.0, 0.3, 0.0), GOAL, 1.0, "start .* in collision"),
    (START, (0.1, 2.0, 0.0), 1.0, "goal .* in collision"),         # the footprint leaves the map
    (START, GOAL, -1.0, "μ=-1.0"),
    (START, GOAL, math.nan, "μ=nan"),
    ("1,2", GOAL, 1.0, "start '1,2' must be 'x,y,θ'"),
    ((0.4, math.inf, 0.0), GOAL, 1.0, "must be finite"),
])
def test_bad_requests_are_clear_errors(planner, start, goal, mu, message):
    with pytest.raises(ValueError, match=message):
        planner.plan(start, goal, mu)


def test_model_without_the_maps_terrain():
    model = SuccessModel.synthetic({("fast", "carpet"): 0.1}, {("fast", "carpet"): 0.6})
    with pytest.raises(ValueError, match="rocky"):
        Planner(example_map(), model=model)


def test_pose_strings_are_degrees():
    assert parse_pose("1,2,90") == pytest.approx((1.0, 2.0, math.pi / 2))
    assert parse_pose((1, 2, 0.5)) == (1.0, 2.0, 0.5)


def test_default_model_is_the_measured_success_table():
    from rdkbook.risk.success import DEFAULT_SUCCESS_PATH, load_success_model

    model = default_model()
    assert model.controllers == ("slow", "fast") and set(model.terrains) == set(TERRAIN_ORDER)
    measured = load_success_model(DEFAULT_SUCCESS_PATH)
    assert model.speeds == measured.speeds
    assert np.array_equal(model.p[("fast", "rocky")], measured.p[("fast", "rocky")])


def test_synthetic_model_keeps_table_ii_speeds():
    model = synthetic_model()
    assert model.speed("fast", "carpet") == 0.623 and model.speed("slow", "rocky") == 0.356  # Table II


def test_turn_rate_is_the_simulated_turn_in_place_gait():
    from rdkbook.robot.calibration import measure_turn_in_place

    measured = measure_turn_in_place(seed=400, runs=1)
    assert TURN_IN_PLACE_RATE == pytest.approx(measured.yaw_rate, rel=0.02)


# ---------------------------------------------------------------------- random maps
@st.composite
def requests(draw):
    ny, nx = draw(st.integers(6, 14)), draw(st.integers(6, 14))
    cells = ny * nx
    obstacle = np.array(draw(st.lists(st.sampled_from([False] * 4 + [True]), min_size=cells,
                                      max_size=cells))).reshape(ny, nx)
    terrain = np.array(draw(st.lists(st.integers(0, 1), min_size=cells, max_size=cells))).reshape(ny, nx)
    cell = st.tuples(st.integers(0, ny - 1), st.integers(0, nx - 1), st.integers(0, 15))
    (r0, c0, k0), (r1, c1, k1) = draw(cell), draw(cell)
    obstacle[r0, c0] = obstacle[r1, c1] = False
    m = Map(obstacle, terrain, ("carpet", "rocky"), 0.05)
    start = (*m.centre(r0, c0), float(HEADING_ANGLES[k0]))
    goal = (*m.centre(r1, c1), float(HEADING_ANGLES[k1]))
    mu = draw(st.sampled_from([0.0, 0.5, 5.0, 50.0]))
    charge = draw(st.booleans())
    eps = draw(st.sampled_from([1.0, 2.0, 3.0]))
    return m, start, goal, mu, charge, eps


@settings(max_examples=25, deadline=None)
@given(requests())
def test_random_maps_plan_optimally_or_say_unreachable(req):
    m, start, goal, mu, charge, eps = req
    pl = Planner(m, POINT, synthetic_model(), LatticeParams(charge_turns=charge))
    best = optimum(pl, mu, start, goal)
    p = pl.plan(start, goal, mu, eps=eps)
    if not np.isfinite(best):
        assert not p.found
        return
    assert p.found and p.cost == pytest.approx(best, rel=1e-9, abs=1e-12)
    # the generic ARA* on the same lattice finds the same solutions, expansion for expansion
    s, t = pl.state(start), pl.state(goal)
    generic = list(arastar(s, t, pl.successors(mu), pl.heuristic(t, mu).__getitem__, eps=eps))
    assert [(g.path, g.cost, g.eps, g.bound, g.expansions) for g in generic] == \
           [(f.path, f.cost, f.eps, f.bound, f.expansions) for f in p.solutions]


# ---------------------------------------------------------------------- the command line
def run_cli(capsys, *argv) -> tuple[int, str, str]:
    code = main(["plan", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_json(capsys):
    code, out, err = run_cli(capsys, "--map", str(MAP_DIR / "example_4x4.map"), "--start", "0.4,0.875,0",
                             "--goal", "3.6,0.875,0", "--mu", "5", "--json")
    assert code == 0 and err == ""
    d = json.loads(out)
    for key in ("found", "time_s", "p_success", "cost", "eps", "bound", "expansions", "planning_s", "segments"):
        assert key in d
    assert d["found"] is True and d["eps"] == 1.0
    for seg in d["segments"]:
        assert set(seg) >= {"start", "end", "controller", "terrain", "clearance", "length", "time_s", "p"}
    p = Planner(example_map()).plan(START, GOAL, 5.0)
    assert d["cost"] == pytest.approx(p.cost) and len(d["segments"]) == len(p.segments)
    assert d["segments"][0]["start"] == [0.425, 0.875, 0.0]


def test_cli_table_and_shipped_map_by_name(capsys):
    code, out, _ = run_cli(capsys, "--map", "example_4x4", "--start", "0.4,0.875,0", "--goal", "3.6,0.875,0",
                           "--mu", "0", "--robot", "point", "--free-turns")
    assert code == 0 and "P(success)" in out and "fast" in out


def test_cli_unreachable(capsys, tmp_path):
    path = tmp_path / "walled.map"
    path.write_text("resolution 0.05\nlegend # obstacle\nlegend . carpet\ngrid\n..#..\n..#..\n..#..\n")
    code, out, _ = run_cli(capsys, "--map", str(path), "--start", "0.025,0.025,0", "--goal", "0.225,0.025,0",
                           "--mu", "1", "--robot", "point", "--json")
    assert code == 1 and json.loads(out)["found"] is False  # exit 1: no plan, the JSON still printed


@pytest.mark.parametrize("argv, message", [
    (["--start", "0.4,0.875,0", "--goal", "3.6,0.875,0", "--mu", "-2"], "μ=-2.0"),
    (["--start", "9,9,0", "--goal", "3.6,0.875,0", "--mu", "1"], "start (x, y) = (9, 9) m lies off the map"),
    (["--start", "2,0.3,0", "--goal", "3.6,0.875,0", "--mu", "1"], "in collision"),
    (["--start", "0.4;0.8", "--goal", "3.6,0.875,0", "--mu", "1"], "must be 'x,y,θ'"),
])
def test_cli_errors(capsys, argv, message):
    code, out, err = run_cli(capsys, "--map", "example_4x4", *argv)
    assert code == 2 and out == "" and err.startswith("rdkbook plan: error: ") and message in err


def test_cli_bad_map(capsys, tmp_path):
    path = tmp_path / "bad.map"
    path.write_text("resolution 0.05\nlegend . carpet\ngrid\n..\n.?\n")
    code, _, err = run_cli(capsys, "--map", str(path), "--start", "0,0,0", "--goal", "0,0,0", "--mu", "1")
    assert code == 2 and "line 5, column 2: unknown character '?'" in err
    code, _, err = run_cli(capsys, "--map", str(tmp_path / "missing.map"), "--start", "0,0,0", "--goal", "0,0,0",
                           "--mu", "1")
    assert code == 2 and "missing.map" in err
