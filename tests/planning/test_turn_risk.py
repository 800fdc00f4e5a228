"""The turn in place at a corner is priced: its stray from the corner is scored in the corner trials
(``turn`` rows of the success table), the lattice gives every corner the clearance of its turn, and
the planner adds ``−μ log P_turn`` to the corner's cost and ``P_turn`` to the plan's P."""

import dataclasses
import math

import numpy as np
import pandas as pd
import pytest

from rdkbook.planning.lattice import (CORNER, TURN_CLEARANCE_REACH, build_lattice, clearance_of, configuration_space,
                             corner_turn_log_p, turn_d2_cap)
from rdkbook.planning.maps import Map
from rdkbook.risk.success import (SuccessModel, cut_sections, load_success_model, turn_direction)


def _corner_run(points, heading_errors, run, controller="slow", terrain="carpet"):
    """A corner run in the trial schema: the new line along +x from the origin (the corner)."""
    return [{"run": run, "controller": controller, "terrain": terrain, "time_s": 0.5 * i, "x_m": x, "y_m": y,
             "theta_rad": h, "along_m": x, "cross_track_m": y, "heading_error_rad": h, "protocol": "corner"}
            for i, ((x, y), h) in enumerate(zip(points, heading_errors))]


def test_a_turn_is_scored_on_its_stray_towards_the_run_s_obstacle_direction():
    # the robot overshoots 6 cm along the new line and 4 cm to its left while it turns, then walks on;
    # the rows after the turn ends (heading within θ_max) belong to the exit, not to the turn
    up = math.radians(45.0)
    path = [(0.0, 0.0), (0.06, 0.04), (0.05, 0.02), (0.3, 0.5), (1.2, 0.0)]
    heading = [up, up, math.radians(10), 0.0, 0.0]
    rows = []
    for run in range(38, 46):
        rows += _corner_run(path, heading, run)
    sections = cut_sections(pd.DataFrame(rows), length=1.0)
    turns = sections.start == "turn"
    assert turns.sum() == 8 and (sections.start == "corner").sum() == 8
    for run, stray, first in zip(sections.run[turns], sections.max_error[turns], sections.start_error[turns]):
        phi = turn_direction(int(run))
        # the farthest of the turn's rows (up to the end of the turn) towards φ, never below 0
        expected = max(0.0, max(x * math.cos(phi) + y * math.sin(phi) for x, y in path[:3]))
        assert stray == pytest.approx(expected)
        assert first == 0.0
    # the directions spread round the circle: some runs' obstacle lies behind the stray (0), some ahead
    assert (sections.max_error[turns] == 0).any() and (sections.max_error[turns] > 0.05).any()


def test_turn_directions_are_equidistributed_and_not_tied_to_the_corner_angle():
    # run r takes corner angle r mod 4 (rdkbook.risk.trials.CORNER_OFFSETS); each of the four gets
    # directions all round the circle
    for offset in range(4):
        phis = np.array([turn_direction(r) for r in range(38 + offset, 38 + 400, 4)])
        counts = np.histogram(phis, bins=8, range=(0, 2 * math.pi))[0]
        assert counts.min() >= 0.6 * counts.mean()


def test_the_shipped_turn_rows_pool_every_corner_run_on_a_terrain(shipped_estimate):
    table = shipped_estimate.table
    turn = table[table["start"] == "turn"]
    assert set(turn["terrain"]) == set(table["terrain"])
    for terrain, rows in turn.groupby("terrain"):
        slow = rows[rows["controller"] == "slow"].sort_values("delta_m")
        fast = rows[rows["controller"] == "fast"].sort_values("delta_m")
        assert (slow["n_start"] == 76).all()  # 38 corner runs of each controller
        np.testing.assert_array_equal(slow["p_model"].to_numpy(), fast["p_model"].to_numpy())
    # a turn 2.5 cm from an obstacle: about 0.6 on carpet (data/SUCCESS.md), and sure at 15 cm
    model = load_success_model()
    assert 0.5 < math.exp(model.turn_log_p("carpet", 0.025)) < 0.7
    assert math.exp(model.turn_log_p("carpet", 0.15)) == 1.0


def _model(turn_p=None):
    delta = np.array([0.05, 0.1, 0.2])
    p = {(c, "carpet"): np.array([0.5, 0.9, 1.0]) for c in ("slow", "fast")}
    speeds = {("slow", "carpet"): 0.05, ("fast", "carpet"): 0.2}
    return SuccessModel(1.0, delta, p, speeds, turn_p=turn_p)


def test_turn_log_p_interpolates_takes_the_smaller_controller_and_defaults_to_one():
    model = _model({("slow", "carpet"): np.array([0.4, 0.8, 1.0]), ("fast", "carpet"): np.array([0.6, 0.7, 1.0])})
    assert math.exp(model.turn_log_p("carpet", 0.05)) == pytest.approx(0.4)
    assert math.exp(model.turn_log_p("carpet", 0.1)) == pytest.approx(0.7)
    assert math.exp(model.turn_log_p("carpet", 0.025)) == pytest.approx(0.2)  # linear to 0 at δ = 0
    assert model.turn_log_p("carpet", 0.0) == -math.inf
    assert model.turn_p[("slow", "carpet")].tolist() == model.turn_p[("fast", "carpet")].tolist()
    assert _model().turn_log_p("carpet", 0.01) == 0.0  # no turn table: the paper's P = 1
    with pytest.raises(ValueError, match="turn P"):
        _model({("slow", "carpet"): np.array([0.4, 1.2, 1.0])})
    with pytest.raises(ValueError, match="unknown terrain"):
        model.turn_log_p("lava", 0.1)


def _walled_map():
    """A 2 × 1.5 m carpet room with a wall block in the middle of its lower half."""
    obstacle = np.zeros((30, 40), dtype=bool)
    obstacle[:12, 18:22] = True
    return Map(obstacle, np.zeros((30, 40), dtype=np.int8), ("carpet",), 0.05)


def test_every_corner_carries_the_clearance_and_terrain_of_its_turn():
    m = _walled_map()
    cs = configuration_space(m)
    lat = build_lattice(m, cspace=cs)
    params = lat.params
    n_steps = len(params.steps)
    corners = np.flatnonzero(lat.class_kind[lat.edge_class] == CORNER)
    assert corners.size > 1000
    source = np.searchsorted(lat.indptr, corners, side="right") - 1
    rng = np.random.default_rng(0)
    for e in rng.choice(corners.size, 400, replace=False):
        k, row, col = lat.state_of(int(source[e]))
        d = params.corner_turns[int(lat.primitive[corners[e]]) - n_steps]
        sign = 1 if d > 0 else -1
        expected = min(cs.clearance[(k + sign * h) % 16, row, col] for h in range(abs(d) + 1))
        expected = min(expected, float(clearance_of(turn_d2_cap(cs.distance2, m.resolution), m.resolution)))
        cls = lat.edge_class[corners[e]]
        assert lat.class_turn_clearance[cls] == pytest.approx(expected)
        assert lat.class_turn_terrain[cls] == cs.terrain[k, row, col]
    # beside the wall some turns are tight; in the open they are capped, so the classes stay few
    turn_clearance = lat.class_turn_clearance[lat.edge_class[corners]]
    assert turn_clearance.min() < 0.1 and turn_clearance.max() < TURN_CLEARANCE_REACH + m.resolution


def test_the_turn_clearance_cap_is_the_narrowest_clearance_past_the_reach():
    d2 = np.array([[[0, 1, 2, 4, 5, 8, 9, 100, 200, 400]]])
    cap = turn_d2_cap(d2, 0.05)  # clearances (√d² − ½) · 5 cm: 0.6 m is reached first at d² = 200
    assert cap == 200 and clearance_of(cap, 0.05) >= TURN_CLEARANCE_REACH > clearance_of(100, 0.05)
    assert turn_d2_cap(d2[..., :7], 0.05) == 9  # nothing that wide: the widest


def test_a_corner_costs_the_risk_of_its_turn_on_top_of_its_exit():
    m = _walled_map()
    lat = build_lattice(m)
    model = load_success_model()
    free = dataclasses.replace(model, turn_p=None)
    mu = 3.0
    priced, unpriced = lat.costs(model, mu), lat.costs(free, mu)
    corner = lat.class_kind == CORNER
    terrains = lat.model_terrains(model)
    turn = corner_turn_log_p(model, terrains[lat.class_turn_terrain[corner]], lat.class_turn_clearance[corner])
    assert (turn < 0).any()
    np.testing.assert_allclose(priced.cost[corner] - unpriced.cost[corner], -mu * turn)
    np.testing.assert_allclose(priced.log_p[corner] - unpriced.log_p[corner], turn)
    np.testing.assert_array_equal(priced.cost[~corner], unpriced.cost[~corner])
    np.testing.assert_array_equal(priced.time, unpriced.time)  # the risk adds no time


@pytest.mark.parametrize("engine", ["fast", "eager"])
def test_a_plan_s_turns_carry_their_p_and_the_plan_s_p_includes_them(engine):
    """Every piece of the plans on a wall with a tight gap (Example 1's set-up on its earlier map,
    whose fastest plan turns at the gap's mouth 2.5 cm from the wall) priced from the shipped table
    itself (read with pandas, tests/oracles.py): a turn in place its turn row at its clearance, the
    exit after it the corner rows, the rest the steady rows; the plan's P is eq. 7's product of those
    and its time the sum of the walked times and the turns' (|Δθ| − θ_max)/ω plus the overhead."""
    from rdkbook.paths import data_dir
    from rdkbook.planning.examples import example_1
    from rdkbook.planning.maps import map_from_boxes
    from rdkbook.planning.planner import Planner

    from oracles import MeasuredTable

    ex = example_1()
    tight = map_from_boxes(4.0, 4.0, 0.05, ("carpet", "rocky"),
                           [(1.3, 2.7, 0.0, 0.95), (1.3, 2.7, 1.6, 2.2), (1.8, 2.2, 2.8, 3.2)],
                           [("rocky", (1.3, 2.7, 0.95, 1.6)), ("rocky", (1.8, 2.2, 2.2, 2.8))])
    table = MeasuredTable(data_dir() / ex.success_table)
    # the search's pricing: the model without its two-sided tables, so the plan's segments are the
    # ones the search priced (the promise that replaces them is checked in test_promise.py)
    searched = dataclasses.replace(ex.model(), sided=None, sided_delta=None, sided_entry=None)
    planner = Planner(tight, ex.footprint, searched, ex.params, engine=engine)
    for mu in (0.0, 1.0):
        plan = planner.plan(ex.start, ex.goal, mu)
        p_total, time_total, after_turn = 1.0, 0.0, False
        for s in plan.segments:
            if s.controller == "turn_in_place":
                turn = abs((s.end[2] - s.start[2] + math.pi) % (2 * math.pi) - math.pi)
                beyond = max(0.0, turn - ex.params.max_heading_error)
                p, time = table.p_turn(s.terrain, s.clearance), beyond / ex.params.turn_rate + ex.params.turn_overhead
                after_turn = True
            else:
                p = table.p_segment(s.controller, s.terrain, s.clearance, s.length, corner=after_turn)
                time = s.length / table.speed(s.controller, s.terrain, corner=after_turn)
                after_turn = False
            assert s.p == pytest.approx(p, rel=1e-9) and s.time == pytest.approx(time, rel=1e-9), s
            p_total, time_total = p_total * p, time_total + time
        assert plan.p_success == pytest.approx(p_total, rel=1e-9)
        assert plan.time == pytest.approx(time_total, rel=1e-9)
        turns = [s for s in plan.segments if s.controller == "turn_in_place"]
        assert turns
        if mu == 0:  # the fastest plan turns at gap 1's mouth, 2.5 cm from the wall
            assert min(s.p for s in turns) < 0.7
