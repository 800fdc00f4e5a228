"""A plan's promise along the lines the robot follows (rdkbook.planning.promise, issue 22): the free
room on each side, corners (lone and chained), switches, and turns by the room in every direction."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rdkbook.planning.lattice import POINT, RDK_FOOTPRINT, TURN_CONTROLLER, configuration_space
from rdkbook.planning.maps import map_from_boxes
from rdkbook.planning.planner import Plan, Planner, Segment
from rdkbook.planning import promise
from rdkbook.planning.promise import line_starts, promise_pieces, replay_turn, sideways_room


@pytest.fixture(scope="module")
def model(shipped_estimate):
    return shipped_estimate.model()


def wall_map():
    # 3 × 2 m, a wall from x = 1.5 m to the east edge above y = 1.2 m
    return map_from_boxes(3.0, 2.0, 0.05, ("carpet", "rocky"), [(1.5, 3.0, 1.2, 2.0)])


def test_sideways_room_is_the_distance_to_the_collision_boundary():
    m = map_from_boxes(2.0, 2.0, 0.05, ("carpet",), [(1.5, 2.0, 0.0, 2.0)])
    cs = configuration_space(m, POINT)
    north = math.pi / 2  # heading north: the right is east
    right = sideways_room(cs, [(1.0, 1.0), (1.2, 0.5)], north, -1)
    assert right == pytest.approx([0.5, 0.3], abs=0.011)
    assert sideways_room(cs, [(1.0, 1.0)], north, 1)[0] == pytest.approx(0.6)  # capped at the reach
    assert sideways_room(cs, [(0.3, 1.0)], north, 1)[0] == pytest.approx(0.3, abs=0.011)  # the map's edge
    rdk = configuration_space(m, RDK_FOOTPRINT)
    assert sideways_room(rdk, [(1.0, 1.0)], north, -1)[0] == pytest.approx(0.3, abs=0.06)  # less half the width


def test_a_turn_replayed_outside_a_wall_collides_more_than_inside(model):
    """The same corner runs replayed at a right turn with a wall 10 cm above (its outside) and below
    (its inside): the corner pushes the robot outwards, so the outside wall is hit more often; in
    the open no run collides."""
    paths = model.turn_runs("carpet", math.radians(45))
    corner, heading_in, heading_out = (1.2, 1.0), math.pi / 4, 0.0
    open_map = configuration_space(map_from_boxes(3.0, 2.0, 0.05, ("carpet",), []), RDK_FOOTPRINT)
    above = configuration_space(map_from_boxes(3.0, 2.0, 0.05, ("carpet",), [(0.0, 3.0, 1.3, 2.0)]), RDK_FOOTPRINT)
    below = configuration_space(map_from_boxes(3.0, 2.0, 0.05, ("carpet",), [(1.0, 3.0, 0.0, 0.7)]), RDK_FOOTPRINT)
    assert replay_turn(open_map, corner, heading_in, heading_out, paths) == 1.0
    p_out = replay_turn(above, corner, heading_in, heading_out, paths)
    p_in = replay_turn(below, corner, heading_in, heading_out, paths)
    assert p_out < p_in
    # a left turn (arriving from above) mirrors it: the wall below is now outside
    assert replay_turn(below, corner, -heading_in, heading_out, paths) < replay_turn(above, corner, -heading_in,
                                                                                      heading_out, paths)


def _plan(segments, start):
    return Plan(True, tuple(segments), sum(s.time for s in segments), 1.0, 0.0, 1.0, 1.0, 0, 0.0, 0.0, start,
                segments[-1].end)


def seg(a, b, controller="slow"):
    length = math.hypot(b[0] - a[0], b[1] - a[1])
    if length == 0:
        return Segment(a, b, TURN_CONTROLLER, "carpet", 0.3, 0.0, 1.0, 1.0, 1.0)
    return Segment(a, b, controller, "carpet", 0.3, length, 1.0, 1.0, 1.0)


def test_line_starts_name_corners_chains_and_switches():
    d = math.radians(22.5)
    p0 = (0.0, 0.0, 0.0)
    p1 = (2.0, 0.0, 0.0)
    p1t = (2.0, 0.0, d)
    p2 = (2.0 + 0.5 * math.cos(d), 0.5 * math.sin(d), d)
    p2t = (p2[0], p2[1], 0.0)
    p3 = (p2[0] + 1.5, p2[1], 0.0)
    p4 = (p3[0] + 1.0, p3[1], 0.0)
    plan = _plan([seg(p0, p1), seg(p1, p1t), seg(p1t, p2), seg(p2, p2t), seg(p2t, p3, "fast"), seg(p3, p4, "slow")], p0)
    starts = line_starts(plan, 1.0)
    assert [s.kind for s in starts] == ["steady", "corner", "zigzag", "switch"]
    assert starts[1].turn == pytest.approx(d) and starts[2].turn == pytest.approx(-d) and starts[3].turn == 0.0
    assert [s.kind for s in line_starts(plan, 0.4)] == ["steady", "corner", "corner", "switch"]
    # the same way twice: an arc; a plan that starts by turning starts from rest, and chains nothing
    arc = _plan([seg(p0, p1), seg(p1, p1t), seg(p1t, p2), seg(p2, (p2[0], p2[1], 2 * d)),
                 seg((p2[0], p2[1], 2 * d), (p2[0] + math.cos(2 * d), p2[1] + math.sin(2 * d), 2 * d))], p0)
    assert [s.kind for s in line_starts(arc, 1.0)] == ["steady", "corner", "arc"]
    turned = (0.0, 0.0, -d)
    from_rest = _plan([seg(turned, p0), seg(p0, (0.3, 0.0, 0.0)), seg((0.3, 0.0, 0.0), (0.3, 0.0, d)),
                       seg((0.3, 0.0, d), (0.3 + math.cos(d), math.sin(d), d))], turned)
    assert [s.kind for s in line_starts(from_rest, 1.0)] == ["start", "corner"]


def test_one_sided_room_promises_more_than_the_search_priced(model):
    """Along the wall: 10 cm of room above, open below. The search prices the nearest collision on
    both sides; the promise knows the other side is open."""
    m = wall_map()
    planner = Planner(m, RDK_FOOTPRINT, model)
    plan = planner.plan((0.5, 0.85, 0.0), (2.7, 0.85, 0.0), 0.0)
    assert plan.found
    walked = [s for s in plan.segments if s.length > 0]
    near = [s for s in walked if s.end[0] > 1.6]
    assert near and all(s.clearance_left < 0.15 and s.clearance_right >= 0.59 for s in near)
    assert plan.p_success > plan.p_search + 0.05
    pieces = promise_pieces(plan, planner.cspace, model)
    assert math.prod(q.p for q in pieces) == pytest.approx(plan.p_success)


def test_the_paper_model_promises_what_it_searched(model):
    planner = Planner(wall_map(), RDK_FOOTPRINT, model.paper())
    plan = planner.plan((0.5, 0.85, 0.0), (2.7, 0.85, 0.0), 0.0)
    assert plan.p_success == plan.p_search and all(math.isnan(s.clearance_left) for s in plan.segments)


def test_an_obstacle_outside_a_corner_costs_more_than_inside(model):
    """The same corner, the same room: the wall on the outside of the turn against on its inside."""
    m_up = map_from_boxes(3.0, 2.0, 0.05, ("carpet",), [(1.3, 3.0, 1.3, 2.0)])  # 10 cm above the exit
    m_down = map_from_boxes(3.0, 2.0, 0.05, ("carpet",), [(1.3, 3.0, 0.0, 0.7)])  # 10 cm below it
    d = math.radians(45)

    def corner_plan(y):
        a = (0.6, y - 0.6, d)
        c = (1.2, y, d)
        ct = (1.2, y, 0.0)
        return _plan([seg(a, c, "fast"), seg(c, ct), seg(ct, (2.6, y, 0.0))], a)

    left_turn_up = corner_plan(1.0)  # arrives heading up-right, turns right: its outside is up
    p_out = math.prod(q.p for q in promise_pieces(left_turn_up, configuration_space(m_up, RDK_FOOTPRINT), model))
    p_in = math.prod(q.p for q in promise_pieces(left_turn_up, configuration_space(m_down, RDK_FOOTPRINT), model))
    assert p_out < p_in


def test_a_transient_replays_the_runs_of_the_ground_it_turned_on(model, monkeypatch):
    """A corner turned on carpet whose exit runs onto rock unwinds the heading error of a turn on
    carpet, walking rock: it promises less than the same corner all on carpet and more than one
    turned on rock, with the rocky runs' larger heading errors.  Without the ground's factor it is
    the carpet corner's transient exactly."""
    import dataclasses

    cs = configuration_space(map_from_boxes(3.0, 2.0, 0.05, ("carpet", "rocky"), [(1.3, 3.0, 1.3, 2.0)]),
                             RDK_FOOTPRINT)
    d = math.radians(45)
    a, c, ct, end = (0.6, 0.4, d), (1.2, 1.0, d), (1.2, 1.0, 0.0), (2.6, 1.0, 0.0)

    def corner_plan(turn_terrain, exit_terrain):
        turn = dataclasses.replace(seg(c, ct), terrain=turn_terrain)
        walk = dataclasses.replace(seg(ct, end, "fast"), terrain=exit_terrain)
        return _plan([seg(a, c, "fast"), turn, walk], a)

    def transient(plan):
        return math.prod(q.p for q in promise_pieces(plan, cs, model) if q.kind != "steady")

    carpet_to_rock = transient(corner_plan("carpet", "rocky"))
    carpet = transient(corner_plan("carpet", "carpet"))
    assert transient(corner_plan("rocky", "rocky")) < carpet_to_rock < carpet < 1.0
    monkeypatch.setattr(promise, "TRANSIENT_TERRAIN", "turn")
    assert transient(corner_plan("carpet", "rocky")) == pytest.approx(carpet, rel=1e-12)


def test_a_planner_reusing_a_path_s_promise_equals_a_fresh_promise(model):
    """One planner meets the same path at several μ and computes its promise once: every plan equals
    a fresh planner's, segment for segment (p, two-sided clearances and the μ-dependent costs)."""
    m = wall_map()
    reused = Planner(m, RDK_FOOTPRINT, model)
    start, goal = (0.5, 0.85, 0.0), (2.7, 0.85, 0.0)
    for mu in (0.0, 0.5, 0.0, 5.0, 0.5):
        mine = reused.plan(start, goal, mu)
        fresh = Planner(m, RDK_FOOTPRINT, model).plan(start, goal, mu)
        assert mine.segments == fresh.segments and mine.p_success == fresh.p_success, f"μ={mu}"
    assert len(reused._promises) < 5  # some path met twice


def _paths(runs):
    """TurnPaths from ``[(xs, ys), ...]``, one entry per run, headings 0."""
    from rdkbook.risk.success import TurnPaths

    run = np.concatenate([np.full(len(xs), r) for r, (xs, _) in enumerate(runs)])
    x = np.concatenate([np.asarray(xs, dtype=float) for xs, _ in runs])
    y = np.concatenate([np.asarray(ys, dtype=float) for _, ys in runs])
    return TurnPaths(np.zeros(len(runs)), run.astype(np.int64), x, y, np.zeros_like(x))


def test_arrival_offsets_are_the_start_runs_offsets_that_far_along_on_the_outside():
    paths = _paths([([0.0, 0.5, 1.0], [0.0, 0.04, 0.10]), ([0.0, 0.4, 0.8], [0.0, -0.02, 0.06]),
                    ([0.0, 0.3], [0.0, 0.2])])  # the third run never got 0.5 m along
    right = promise.arrival_offsets(paths, 0.5, math.radians(-20))  # a right turn's outside is the left
    assert right == pytest.approx([0.04, 0.0], abs=1e-12)
    assert promise.arrival_offsets(paths, 0.45, math.radians(20)) == pytest.approx([-0.036, 0.01])
    assert promise.arrival_offsets(paths, 1.2, math.radians(20)).size == 0


def test_a_turn_reached_off_the_line_is_replayed_from_there():
    """The same still robot at a corner 0.30 m below a wall: on the line it has room; reached 0.15 m
    to the left of its line (towards the wall) it collides, 0.15 m to the right it does not, and
    half of two offsets collide."""
    paths = _paths([([0.0, 0.0], [0.0, 0.0])])
    cs = configuration_space(map_from_boxes(3.0, 2.0, 0.05, ("carpet",), [(0.0, 3.0, 1.5, 2.0)]), RDK_FOOTPRINT)
    corner, heading_in, heading_out = (1.5, 1.2), math.pi / 4, 0.0  # arriving north-east, 0.15 m left is 0.11 m up
    assert replay_turn(cs, corner, heading_in, heading_out, paths) == 1.0
    assert replay_turn(cs, corner, heading_in, heading_out, paths, np.array([0.15])) == 0.0
    assert replay_turn(cs, corner, heading_in, heading_out, paths, np.array([-0.15])) == 1.0
    assert replay_turn(cs, corner, heading_in, heading_out, paths, np.array([-0.15, 0.15])) == 0.5
    first, n = promise.window_survival(cs, corner, heading_out, 0.5, _paths([([0.0, 0.2, 0.4], [0.0, 0.0, 0.0])]),
                                       arrival=(np.array([0.0, 0.15]), heading_in))
    assert int(n) == 2 and math.isinf(first[0]) and first[1] == pytest.approx(0.0)


def test_a_corner_soon_after_a_turn_from_rest_is_priced_from_where_the_start_runs_were(model, monkeypatch):
    """A plan turning right on the spot, walking 0.6 m and turning left at a corner 8 cm below a
    wall's reach: the robot walks off θ_max short of its first line and reaches the corner off it,
    outside that turn (to its left, towards the wall).  The promise replays the corner and its exit
    from the start runs' offsets 0.6 m along, so it promises less than replayed from the corner
    itself; a first line long enough to settle (1.2 m) leaves nothing to carry over."""
    d = math.radians(22.5)

    def plan(length):
        b = (2.0, 1.2)
        a = (b[0] - length * math.cos(d), b[1] + length * math.sin(d))
        segs = [Segment((*a, 0.0), (*a, -d), TURN_CONTROLLER, "carpet", 0.3, 0.0, 1.0, 1.0, 1.0),
                Segment((*a, -d), (*b, -d), "fast", "carpet", 0.3, length, 1.0, 1.0, 1.0),
                Segment((*b, -d), (*b, 0.0), TURN_CONTROLLER, "carpet", 0.3, 0.0, 1.0, 1.0, 1.0),
                Segment((*b, 0.0), (b[0] + 0.5, b[1], 0.0), "fast", "carpet", 0.3, 0.5, 1.0, 1.0, 1.0)]
        return _plan(segs, (*a, 0.0))

    wall = map_from_boxes(4.0, 2.2, 0.05, ("carpet",), [(1.9, 4.0, 1.48, 2.2)])
    cs = configuration_space(wall, RDK_FOOTPRINT)
    soon = plan(0.6)
    assert [s.kind for s in line_starts(soon, model.length)] == ["start", "corner"]
    offsets, heading_in = promise._arrivals(soon, model)[1]
    assert heading_in == pytest.approx(-d) and len(offsets) >= 30
    assert offsets.mean() > 0.02  # outside the right turn from rest: to its line's left
    assert promise._arrivals(plan(1.2), model) == {}

    def promised(p):
        return math.prod(q.p for q in promise_pieces(p, cs, model)) * math.prod(
            promise.promised_turns(p, cs, model).values())

    carried = promised(soon)
    monkeypatch.setattr(promise, "_arrivals", lambda plan, model: {})
    assert carried < promised(soon) - 0.05


def _rock_corridor_plan(carpet_before: float, rock_from: float = 1.5, rock_to: float = 2.3):
    """A straight fast line along y = 1 m through a 3.5 × 2 m corridor whose walls leave about 8 cm of
    room on either side of the RDK from x = 1.2 m on, and its configuration space: rock from
    ``rock_from`` to ``rock_to``, the line starting ``carpet_before`` metres before the rock."""
    import dataclasses

    walls = [(1.2, 3.5, 0.0, 0.72), (1.2, 3.5, 1.28, 2.0)]
    m = map_from_boxes(3.5, 2.0, 0.05, ("carpet", "rocky"), walls, [("rocky", (rock_from, rock_to, 0.0, 2.0))])
    x0 = rock_from - carpet_before
    cuts = [x0, rock_from, rock_to, 3.4]
    terrains = ["carpet", "rocky", "carpet"]
    segments = [dataclasses.replace(seg((a, 1.0, 0.0), (b, 1.0, 0.0), "fast"), terrain=t)
                for a, b, t in zip(cuts, cuts[1:], terrains)]
    return _plan(segments, (x0, 1.0, 0.0)), configuration_space(m, RDK_FOOTPRINT)


def test_rock_entered_after_a_metre_of_carpet_is_priced_from_the_enter_runs(model):
    """Onto rock after at least L of carpet, the first L of rock replays the ``enter`` runs (their run-up
    on carpet): the robot arrives as centred as on carpet, so it promises more than the steady rocky
    table, which assumes it has walked rock all along.  Leaving the rock after less than L, the carpet
    is priced steady (the enter runs onto carpet come off a whole run-up of rock)."""
    plan, cs = _rock_corridor_plan(carpet_before=1.2)
    pieces = promise_pieces(plan, cs, model)
    entered = [q for q in pieces if q.kind == "enter"]
    assert [q.segment for q in entered] == [1] and entered[0].length == pytest.approx(0.8)
    assert all(q.kind == "steady" for q in pieces if q.segment == 2)
    steady = model.sided_log_p("fast", "rocky", entered[0].left, entered[0].right, 0.8, "steady")
    assert 0.0 < math.exp(float(steady)) < entered[0].p < 1.0


def test_rock_entered_soon_after_the_start_is_priced_steady(model):
    """After less than L of carpet the robot is not in carpet's steady state, for which the enter runs
    stand: the rock is priced with the steady table, as is every stretch of a model without enter runs."""
    import dataclasses

    plan, cs = _rock_corridor_plan(carpet_before=0.6)
    assert not [q for q in promise_pieces(plan, cs, model) if q.kind == "enter"]
    long_plan, cs = _rock_corridor_plan(carpet_before=1.2)
    paths = {k: v for k, v in model.turn_paths.items() if k[0] != "enter"}
    without = dataclasses.replace(model, turn_paths=paths)
    kinds = {q.kind for q in promise_pieces(long_plan, cs, without)}
    assert "enter" not in kinds and "steady" in kinds


def test_an_enter_replay_counts_the_runs_that_would_have_collided_there(model):
    """The enter pieces are the enter runs replayed: in the open no run collides (P = 1), and a
    narrower corridor over the rock loses more of them."""
    open_map = configuration_space(map_from_boxes(3.5, 2.0, 0.05, ("carpet", "rocky"), [],
                                                  [("rocky", (1.5, 2.3, 0.0, 2.0))]), RDK_FOOTPRINT)
    plan, narrow = _rock_corridor_plan(carpet_before=1.2)
    assert [q.p for q in promise_pieces(plan, open_map, model) if q.kind == "enter"] == [1.0]
    walls = [(1.2, 3.5, 0.0, 0.74), (1.2, 3.5, 1.26, 2.0)]
    narrower = configuration_space(map_from_boxes(3.5, 2.0, 0.05, ("carpet", "rocky"), walls,
                                                  [("rocky", (1.5, 2.3, 0.0, 2.0))]), RDK_FOOTPRINT)
    p_narrow = [q.p for q in promise_pieces(plan, narrow, model) if q.kind == "enter"][0]
    p_narrower = [q.p for q in promise_pieces(plan, narrower, model) if q.kind == "enter"][0]
    assert p_narrower < p_narrow


def test_a_chained_corner_s_transient_moves_from_the_chain_runs_to_the_lone_corners_with_the_gap(model):
    """The same right turn onto the same exit under a wall, reached along a 22.5° line from an earlier
    right turn ``gap`` metres back: 0.5 m back (the chain trials' gap) its transient is the arc runs';
    a metre back (L) it is a lone corner's; in between it lies strictly between the two.  (The arc runs
    cut wide, outwards, into the wall: they promise less.)"""
    cs = configuration_space(map_from_boxes(3.5, 2.5, 0.05, ("carpet",), [(1.4, 3.5, 1.35, 2.5)]), RDK_FOOTPRINT)
    d1, d2 = math.radians(22.5), math.radians(45)
    corner = (1.5, 1.0)

    def exit_promise(gap):
        c1 = (corner[0] - gap * math.cos(d1), corner[1] - gap * math.sin(d1))
        a = (c1[0] - 0.6 * math.cos(d2), c1[1] - 0.6 * math.sin(d2), d2)
        plan = _plan([seg(a, (*c1, d2), "fast"), seg((*c1, d2), (*c1, d1)), seg((*c1, d1), (*corner, d1), "fast"),
                      seg((*corner, d1), (*corner, 0.0)), seg((*corner, 0.0), (3.0, corner[1], 0.0), "fast")], a)
        kinds = [s.kind for s in line_starts(plan, model.length)]
        return kinds[-1], math.prod(q.p for q in promise_pieces(plan, cs, model) if q.segment == 4 and q.kind != "steady")

    (chain_kind, chain), (lone_kind, lone) = exit_promise(0.5), exit_promise(1.0)
    assert (chain_kind, lone_kind) == ("arc", "corner") and chain < lone
    kind, between = exit_promise(0.75)
    assert kind == "arc" and chain < between < lone
    assert promise.chain_weight(line_starts(_plan([seg((0, 0, 0), (1, 0, 0))], (0, 0, 0)), 1.0)[0], 1.0) == 1.0


def test_pricing_a_chained_corner_loads_neither_pandas_nor_the_simulator():
    """The chain trials' gap the blend needs is read without the trials' module (pandas, pymunk): a
    plan's promise stays on ``rdkbook plan``'s light path; the gap it uses is the trials' own."""
    import subprocess
    import sys

    from rdkbook.risk.trials import CHAIN_GAP, EARLIER_CORNERS

    assert promise.CHAIN_TRIALS_GAP == CHAIN_GAP
    assert promise.ARC_TRIALS_EARLIER == {k: EARLIER_CORNERS[k] for k in ("arc", "longarc")}

    code = ("import sys\nfrom rdkbook.planning.promise import LineStart, chain_weight\n"
            "w = chain_weight(LineStart('arc', 0.4, 0.75), 1.0)\n"
            "print(w, 'pandas' in sys.modules, 'pymunk' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["0.5", "False", "False"]


def test_line_starts_price_a_long_arc_from_its_fourth_chained_corner():
    """Six left turns of 22.5°, 0.5 m apart (a U-turn round an obstacle): the first is a lone corner,
    the next two are an arc's (as the arc trials: two corners before the measured one), from the
    fourth on the robot has come through more same-way corners than the arc trials did: a long arc.
    A turn the other way breaks the streak."""
    d = math.radians(22.5)
    pose, segments = (0.0, 0.0, 0.0), []
    for k, turn in enumerate([d] * 6 + [-d]):
        end = (pose[0] + (1.5 if k == 0 else 0.5) * math.cos(pose[2]), pose[1] + (1.5 if k == 0 else 0.5)
               * math.sin(pose[2]), pose[2])
        turned = (*end[:2], end[2] + turn)
        segments += [seg(pose, end, "fast"), seg(end, turned)]
        pose = turned
    segments.append(seg(pose, (pose[0] + math.cos(pose[2]), pose[1] + math.sin(pose[2]), pose[2]), "fast"))
    starts = line_starts(_plan(segments, (0.0, 0.0, 0.0)), 1.0)
    assert [s.kind for s in starts] == ["steady", "corner", "arc", "arc", "longarc", "longarc", "longarc", "zigzag"]
    assert [s.streak for s in starts] == [0, 0, 1, 2, 3, 4, 5, 0]
    assert [s.chained for s in starts] == [0, 0, 1, 2, 3, 4, 5, 6]


def test_a_corner_s_exit_is_priced_from_the_runs_that_came_through_its_turn(model):
    """Two corner runs of the same trials, listed in other orders in the turn and the exit paths:
    the fast run 7 swings 0.3 m outwards in its turn and stays out along its exit, into a wall 0.2 m
    outside; run 3 stays on its line.  The turn promises 1/2; its exit is walked only by the robots
    that came through the turn, so it promises 1 (priced on its own from both runs it would be 1/2, and
    the plan's P 1/4: the same run's collision counted twice)."""
    import dataclasses

    from rdkbook.risk.success import TurnPaths

    def paths(order, ys, xs):
        run = np.repeat(np.arange(len(order)), len(xs))
        y = np.concatenate([np.full(len(xs), ys[r]) for r in order])
        return TurnPaths(np.full(len(order), math.radians(45)), run, np.tile(xs, len(order)), y,
                         np.zeros(len(run)), tuple(("fast", r) for r in order))

    swing = {7: 0.3, 3: 0.0}
    mine = dataclasses.replace(model, turn_paths={
        ("turn", "carpet"): paths([7, 3], swing, np.array([0.0, 0.0])),
        ("corner", "fast", "carpet"): paths([3, 7], swing, np.linspace(0.0, 1.0, 11))})
    wall = map_from_boxes(3.0, 2.0, 0.05, ("carpet",), [(1.0, 3.0, 1.2, 2.0)])  # 0.2 m outside the exit
    cs = configuration_space(wall, POINT)
    d = math.radians(45)
    a, c = (0.2, 0.2, d), (1.0, 1.0, d)  # arriving north-east, turning right: the outside is up
    plan = _plan([seg(a, c, "fast"), seg(c, (1.0, 1.0, 0.0)), seg((1.0, 1.0, 0.0), (2.8, 1.0, 0.0), "fast")], a)
    assert promise.promised_turns(plan, cs, mine) == {1: 0.5}
    exit_pieces = [q for q in promise_pieces(plan, cs, mine) if q.segment == 2 and q.kind == "corner"]
    assert exit_pieces and math.prod(q.p for q in exit_pieces) == 1.0


def test_a_switch_soon_after_a_corner_is_walked_in_the_corner_s_transient(model, monkeypatch):
    """A right turn, 0.5 m fast, then slow along the same line, under a wall 10 cm above the first
    half metre of the slow stretch only: the corner's transient has not ended at the switch (it lasts
    L = 1 m), so the slow line's first 0.5 m replays the corner runs walking on, which swing out into
    the wall, and only then the switch runs; priced as a switch from steady walking it would promise
    that stretch whole."""
    d = math.radians(45)
    a, c = (1.5 - math.cos(d), 1.5 - math.sin(d), d), (1.5, 1.5, d)
    plan = _plan([seg(a, c, "fast"), seg(c, (1.5, 1.5, 0.0)), seg((1.5, 1.5, 0.0), (2.0, 1.5, 0.0), "fast"),
                  seg((2.0, 1.5, 0.0), (3.5, 1.5, 0.0), "slow")], a)
    cs = configuration_space(map_from_boxes(4.0, 2.5, 0.05, ("carpet",), [(2.0, 2.5, 1.8, 2.5)]), RDK_FOOTPRINT)
    assert [s.kind for s in line_starts(plan, model.length)] == ["steady", "corner", "switch"]
    slow = [(q.kind, round(q.length, 6)) for q in promise_pieces(plan, cs, model) if q.segment == 3]
    assert slow == [("corner", 0.5), ("switch", 0.5), ("steady", 0.5)]
    carried = math.prod(q.p for q in promise_pieces(plan, cs, model) if q.segment == 3)
    monkeypatch.setattr(promise, "CARRY_TRANSIENTS", False)
    assert [q.kind for q in promise_pieces(plan, cs, model) if q.segment == 3] == ["switch", "steady"]
    assert carried < math.prod(q.p for q in promise_pieces(plan, cs, model) if q.segment == 3) - 0.05


def test_a_long_arc_mixes_the_arc_and_long_arc_runs_by_the_corners_before_it():
    """The arc trials turned two same-way corners before the measured one, the long-arc trials four:
    after three a corner is priced half from each, after four or more from the long arcs'; and 0.75 m
    after the last corner (half-way from the chain trials' 0.5 m to L) half of it is a lone corner's."""
    from rdkbook.planning.promise import LineStart, long_arc_weight, transient_mixture

    assert [long_arc_weight(LineStart("longarc", 0.4, 0.5, k)) for k in (3, 4, 6)] == [0.5, 1.0, 1.0]
    assert long_arc_weight(LineStart("arc", 0.4, 0.5, 2)) == 0.0
    assert transient_mixture(LineStart("longarc", 0.4, 0.5, 3), 1.0) == (("longarc", 0.5), ("arc", 0.5))
    assert transient_mixture(LineStart("longarc", 0.4, 0.75, 4), 1.0) == (("longarc", 0.5), ("corner", 0.5))
    assert transient_mixture(LineStart("arc", 0.4, 0.5, 2), 1.0) == (("arc", 1.0),)
    assert transient_mixture(LineStart("switch", 0.0), 1.0) == (("switch", 1.0),)


def test_the_second_corner_of_a_chain_is_priced_half_from_the_chain_runs():
    """The chain trials' corner had two corners of its chain before it; a chain's second corner has one:
    its transient and its turn are half the chain runs', half the lone corners'.  An arc's depth counts
    the corners before it turning its way, a zig-zag's any."""
    from rdkbook.planning.promise import LineStart, chain_depth_weight, transient_mixture

    arc_of_two = LineStart("arc", 0.4, 0.5, streak=1, chained=1)
    assert chain_depth_weight(arc_of_two) == 0.5
    assert transient_mixture(arc_of_two, 1.0) == (("arc", 0.5), ("corner", 0.5))
    assert chain_depth_weight(LineStart("arc", 0.4, 0.5, streak=1, chained=2)) == 0.5  # after a zig-zag's
    assert chain_depth_weight(LineStart("zigzag", -0.4, 0.5, streak=0, chained=1)) == 0.5
    assert chain_depth_weight(LineStart("zigzag", -0.4, 0.5, streak=0, chained=2)) == 1.0
    assert chain_depth_weight(LineStart("arc", 0.4, 0.5, streak=3, chained=3)) == 1.0
    assert chain_depth_weight(LineStart("corner", 0.4)) == 1.0


def test_a_chain_s_second_turn_lies_between_the_lone_and_the_chain_runs_turns(model, monkeypatch):
    """A right turn 0.5 m after an earlier right turn, under a wall outside it: its turn in place is
    priced half from the arc runs' turns and half from the lone corners' (every run: the wall also
    lies beside the way in, and which runs could have arrived is another test's)."""
    from rdkbook.planning.promise import promised_turns

    monkeypatch.setattr(promise, "APPROACH", 0.0)

    d1, d2 = math.radians(22.5), math.radians(45)
    corner = (1.5, 1.0)
    c1 = (corner[0] - 0.5 * math.cos(d1), corner[1] - 0.5 * math.sin(d1))
    a = (c1[0] - 0.6 * math.cos(d2), c1[1] - 0.6 * math.sin(d2), d2)
    plan = _plan([seg(a, (*c1, d2), "fast"), seg((*c1, d2), (*c1, d1)), seg((*c1, d1), (*corner, d1), "fast"),
                  seg((*corner, d1), (*corner, 0.0)), seg((*corner, 0.0), (3.0, corner[1], 0.0), "fast")], a)
    cs = configuration_space(map_from_boxes(3.5, 2.5, 0.05, ("carpet",), [(1.2, 3.5, 1.3, 2.5)]), RDK_FOOTPRINT)
    assert line_starts(plan, model.length)[-1].kind == "arc"
    both = promised_turns(plan, cs, model)[3]
    arc = replay_turn(cs, corner, d1, 0.0, model.turn_runs("carpet", -d1, "arc-turn"))
    lone = replay_turn(cs, corner, d1, 0.0, model.turn_runs("carpet", -d1, "turn"))
    assert arc != lone and both == pytest.approx((arc + lone) / 2, abs=1e-12)


@pytest.mark.parametrize("seed", range(6))
def test_the_near_obstacle_filter_changes_no_verdict(seed):
    """Poses are looked up point by point only where an obstacle or the map's edge is near their cell
    (promise._near_obstacles); every verdict equals the point-by-point look-up of every pose, for the
    RDK and a point robot, on random maps of boxes, poses inside, at and beyond the edges."""
    from rdkbook.planning.lattice import Footprint

    rng = np.random.default_rng([seed, 22])
    boxes = []
    for _ in range(int(rng.integers(0, 6))):
        x0, y0 = rng.uniform(0, 3.0), rng.uniform(0, 2.0)
        boxes.append((x0, x0 + rng.uniform(0.05, 0.6), y0, y0 + rng.uniform(0.05, 0.6)))
    m = map_from_boxes(3.0, 2.0, 0.05, ("carpet",), boxes)
    n = 4000
    x, y, theta = rng.uniform(-0.3, 3.3, n), rng.uniform(-0.3, 2.3, n), rng.uniform(-math.pi, math.pi, n)
    for footprint in (RDK_FOOTPRINT, POINT, Footprint(0.9, 0.1)):
        outline = promise._outline(footprint)
        every = promise._outline_collides(m, outline, x, y, theta)
        assert np.array_equal(promise._poses_collide(m, footprint, x, y, theta), every)
        assert every.any() and not every.all()


def test_a_corner_s_turn_and_exit_are_priced_from_the_runs_that_could_have_arrived(model, monkeypatch):
    """Three corner runs at a corner reached along a wall that ends just before it.  Runs 0 and 2
    arrive 12 cm to the left of the corner, where the wall's end leaves room, but 10 cm back along
    their way in they would have been inside it: such robots collide before the corner, and the
    executions count them there.  Run 0 then swings into a post in its turn, run 2 into a block along
    its exit; run 1 arrives on the line and passes both.  Over every run the turn promises 2/3 and the
    exit 1/2; over the runs that could have arrived, both promise 1."""
    import dataclasses

    from rdkbook.risk.success import TurnPaths

    def paths(samples):  # one (xs, ys) per run, in the corner's frame (a right turn: +y the new line's left)
        run = np.concatenate([np.full(len(xs), r) for r, (xs, _) in enumerate(samples)])
        x = np.concatenate([np.asarray(xs, dtype=float) for xs, _ in samples])
        y = np.concatenate([np.asarray(ys, dtype=float) for _, ys in samples])
        return TurnPaths(np.full(len(samples), math.radians(45)), run.astype(np.int64), x, y, np.zeros(len(x)),
                         tuple(("fast", r) for r in range(len(samples))))

    along = np.linspace(0.0, 1.0, 21)
    turns = paths([([0.0, 0.07], [0.12, 0.22]), ([0.0, 0.05], [0.0, 0.0]), ([0.0, 0.05], [0.12, 0.12])])
    exits = paths([(along, np.full(21, 0.22)), (along, np.zeros(21)), (along, np.full(21, 0.12))])
    mine = dataclasses.replace(model, turn_paths={("turn", "carpet"): turns, ("corner", "fast", "carpet"): exits})
    boxes = [(0.75, 0.95, 1.0, 1.2),  # the wall beside the way in, ending 5 cm before the corner
             (1.05, 1.1, 1.2, 1.25),  # the post run 0 swings into (out of reach ahead of the others)
             (1.5, 1.6, 1.1, 1.15)]  # the block along run 2's exit
    cs = configuration_space(map_from_boxes(3.0, 2.0, 0.05, ("carpet",), boxes), POINT)
    d = math.radians(45)
    a, c = (0.5, 0.5, d), (1.0, 1.0, d)  # arriving north-east, turning right onto +x
    plan = _plan([seg(a, c, "fast"), seg(c, (1.0, 1.0, 0.0)), seg((1.0, 1.0, 0.0), (2.8, 1.0, 0.0), "fast")], a)
    came = promise.approach_collisions(cs, c[:2], d, 0.0, turns, promise.APPROACH)
    assert came.tolist() == [True, False, True]
    assert not promise.approach_collisions(cs, c[:2], d, 0.0, turns, 0.0).any()

    def exit_p():
        return math.prod(q.p for q in promise_pieces(plan, cs, mine) if q.segment == 2 and q.kind == "corner")

    assert promise.promised_turns(plan, cs, mine) == {1: 1.0}
    assert exit_p() == 1.0
    monkeypatch.setattr(promise, "APPROACH", 0.0)
    assert promise.promised_turns(plan, cs, mine) == {1: pytest.approx(2 / 3)}
    assert exit_p() == pytest.approx(0.5)


def test_a_remembered_room_is_the_room_of_its_own_configuration_space():
    """The same stretch on two maps, a wall 0.3 m to its left on one and none on the other: each map's
    room, asked in turn and again, is what the sideways scan gives on that map (a memo keyed by the
    stretch alone would hand the second map the first's)."""
    walled = configuration_space(map_from_boxes(3.0, 2.0, 0.05, ("carpet",), [(0.0, 3.0, 1.3, 2.0)]), POINT)
    open_ = configuration_space(map_from_boxes(3.0, 2.0, 0.05, ("carpet",), []), POINT)
    s = seg((0.5, 1.0, 0.0), (2.5, 1.0, 0.0), "fast")
    for cs in (walled, open_, walled, open_):
        pts = np.column_stack([np.linspace(1.0, 1.5, 51), np.full(51, 1.0)])
        expected = (float(sideways_room(cs, pts, 0.0, 1).min()), float(sideways_room(cs, pts, 0.0, -1).min()))
        assert promise._room(cs, s, 0.0, 0.5, 1.0, 0.0) == expected
    assert promise._room(walled, s, 0.0, 0.5, 1.0, 0.0)[0] < promise._room(open_, s, 0.0, 0.5, 1.0, 0.0)[0]
