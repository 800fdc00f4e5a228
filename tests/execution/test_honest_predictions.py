"""Plans that keep their promises (issue 9): one world, one corridor, one turn model, honest sections,
cache keys that cover what they cache."""

import dataclasses
import math

import numpy as np
import pandas as pd
import pytest

from rdkbook.risk.approximations import chain_check
from rdkbook.robot.controller import CONTROLLERS, FAST_CONTROLLER, Segment, follow_segments
from rdkbook.execution.execute import execute_segments
from rdkbook.robot.gait import FAST, SLOW, TURN_IN_PLACE, GaitCommand, GaitMode
from rdkbook.planning.lattice import RDK_FOOTPRINT, LatticeParams
from rdkbook.planning.maps import map_from_boxes
from rdkbook.planning.planner import Planner, synthetic_model
from rdkbook.risk.success import cut_sections, lateral_deviation, raw_success
from rdkbook.robot.terrain import CARPET, ROCKY
from rdkbook.risk.trials import COLUMNS, TrialSpec, run_trial
from rdkbook.robot.vehicle import Hexapod


# ---------------------------------------------------------------------- one world
def test_walking_off_the_map_is_a_collision():
    """The simulated world ends where the map ends, as in the planner's configuration space."""
    m = map_from_boxes(2.0, 1.0, 0.05, ("carpet",), [], [])
    out = execute_segments([Segment((0.5, 0.5), (3.0, 0.5), "fast")], m, (0.5, 0.5, 0.0), seed=0)
    assert out.collided and not out.success
    # and the same line inside the map is fine
    inside = execute_segments([Segment((0.5, 0.5), (1.4, 0.5), "fast")], m, (0.5, 0.5, 0.0), seed=0)
    assert inside.success
    # without the edges (the old world) the robot walks off unharmed
    robot = Hexapod(np.random.default_rng(0), terrain=m.terrain_map(), obstacles=m.obstacles(edges=False),
                    start=(0.5, 0.5, 0.0))
    run = follow_segments(robot, [Segment((0.5, 0.5), (3.0, 0.5), "fast")])
    assert not run.collided


def test_a_buffer_buffers_the_map_edge_too():
    m = map_from_boxes(2.0, 1.0, 0.05, ("carpet",), [], [])
    buffered = m.inflated(0.05)
    assert buffered.obstacle[0].all() and buffered.obstacle[-1].all()
    assert buffered.obstacle[:, 0].all() and buffered.obstacle[:, -1].all()
    assert not buffered.obstacle[1:-1, 1:-1].any()


# ---------------------------------------------------------------------- one corridor
def _outline_reach(e, theta, length, width):
    """Largest lateral coordinate of the rectangle's corners, less its half-width at θ = 0."""
    a, b = length / 2, width / 2
    corners = [(sx * a, sy * b) for sx in (-1, 1) for sy in (-1, 1)]
    reach = max(abs(e + x * math.sin(theta) + y * math.cos(theta)) for x, y in corners)
    return reach - b


@pytest.mark.parametrize("e", [0.0, 0.03, -0.04])
@pytest.mark.parametrize("theta", [0.0, math.radians(5), math.radians(-12), math.radians(40)])
def test_lateral_deviation_is_how_far_the_outline_reaches_past_its_nominal_place(e, theta):
    got = float(lateral_deviation(e, theta, (0.5, 0.4)))
    assert got == pytest.approx(_outline_reach(e, theta, 0.5, 0.4), abs=1e-12)
    # a point robot: the paper's |e|
    assert float(lateral_deviation(e, theta, (0.0, 0.0))) == pytest.approx(abs(e))


def test_yaw_alone_leaves_the_corridor():
    """5° of yaw on the line swings the RDK's corner 2.0 cm out: a 1.5 cm corridor fails."""
    assert float(lateral_deviation(0.0, math.radians(5), RDK_FOOTPRINT)) == pytest.approx(
        0.25 * math.sin(math.radians(5)) - 0.2 * (1 - math.cos(math.radians(5))))
    rows = [{"run": 0, "controller": "slow", "terrain": "carpet", "time_s": 0.1 * i, "x_m": 0.1 * i, "y_m": 0.0,
             "theta_rad": math.radians(5), "along_m": 0.1 * i, "cross_track_m": 0.0,
             "heading_error_rad": math.radians(5)} for i in range(11)]
    df = pd.DataFrame(rows, columns=list(COLUMNS))
    n_start, n_stay = raw_success(cut_sections(df, 1.0, footprint=(0.5, 0.4)), "slow", "carpet", [0.015, 0.03])
    assert n_stay.tolist() == [0, 1] and n_start.tolist() == [0, 1]
    # the same table scored for a point robot succeeds at any δ > 0
    n_start, n_stay = raw_success(cut_sections(df, 1.0, footprint=(0, 0)), "slow", "carpet", [0.015])
    assert n_stay.tolist() == [1]


# ---------------------------------------------------------------------- honest sections
def _corner_run(run, heading, errors, step=0.1):
    """A corner run: samples every ``step`` m of progress, with the given heading errors and |e|."""
    return [{"run": run, "controller": "fast", "terrain": "carpet", "time_s": 0.2 * i, "x_m": i * step,
             "y_m": e, "theta_rad": h, "along_m": i * step, "cross_track_m": e, "heading_error_rad": h,
             "protocol": "corner"} for i, (h, e) in enumerate(zip(heading, errors))]


def test_corner_sections_start_when_the_turn_in_place_ends():
    turning = [math.radians(40), math.radians(30), math.radians(20)]  # turning in place, along stays 0
    walking = [math.radians(12)] + [0.0] * 14
    rows = [{**r, "along_m": 0.0, "x_m": 0.0} for r in _corner_run(0, turning, [0.0] * 3)]
    rows += [{**r, "time_s": r["time_s"] + 0.6} for r in _corner_run(0, walking, [0.01] * 15)]
    steady = [{"run": 1, "controller": "fast", "terrain": "carpet", "time_s": 0.1 * i, "x_m": 0.1 * i - 0.05,
               "y_m": 0.0, "theta_rad": 0.0, "along_m": 0.1 * i - 0.05, "cross_track_m": 0.0,
               "heading_error_rad": 0.0, "protocol": "steady"} for i in range(22)]
    df = pd.DataFrame(rows + steady)
    s = cut_sections(df, 1.0, footprint=(0.5, 0.4))
    assert sorted(s.start[s.run == 0]) == ["corner", "turn"] and list(s.start).count("steady") == 2
    turn = int(np.flatnonzero(s.start == "turn")[0])
    # the turn: from the corner to the end of the turn in place, where the centre never left the corner
    assert s.max_error[turn] == 0.0 and s.start_error[turn] == 0.0
    assert s.duration[turn] == pytest.approx(0.6)
    corner = int(np.flatnonzero(s.start == "corner")[0])
    # it starts at the first sample within θ_max (12°), not during the turn (40°)
    assert s.start_error[corner] == pytest.approx(0.01)
    assert s.max_error[corner] == pytest.approx(float(lateral_deviation(0.01, math.radians(12), (0.5, 0.4))))
    assert s.duration[corner] == pytest.approx(2.0)  # 1 m at 0.1 m per 0.2 s


def test_steady_trials_enter_the_line_walking_and_corner_trials_turn_first():
    steady = run_trial(TrialSpec("fast", "carpet", 0, 0, 2.0))
    assert steady["along_m"].iloc[0] < 0 <= steady["along_m"].iloc[1]
    # entering the measured line the robot is already at speed
    v0 = (steady["along_m"].iloc[3] - steady["along_m"].iloc[1]) / (steady["time_s"].iloc[3] - steady["time_s"].iloc[1])
    assert v0 > 0.5
    corner = run_trial(TrialSpec("fast", "carpet", 38, 0, 2.0, "corner", math.radians(45)))
    assert (corner["protocol"] == "corner").all()
    assert abs(corner["heading_error_rad"].iloc[0]) > math.radians(30)
    assert abs(corner["heading_error_rad"].iloc[-1]) < math.radians(15)


def test_first_sections_after_a_corner_are_scored_apart_and_are_harder(shipped_estimate):
    est = shipped_estimate
    t = est.table
    for c, terrain in (("fast", "carpet"), ("slow", "rocky")):
        steady = t[(t.start == "steady") & (t.controller == c) & (t.terrain == terrain)].set_index("delta_m")
        corner = t[(t.start == "corner") & (t.controller == c) & (t.terrain == terrain)].set_index("delta_m")
        assert steady["n_start"].max() == 76 and corner["n_start"].max() == 38
        assert corner.loc[0.1, "p_raw"] < steady.loc[0.1, "p_raw"]
        assert corner["speed_m_s"].iloc[0] < steady["speed_m_s"].iloc[0]


# ---------------------------------------------------------------------- one turn model
def test_a_planned_corner_costs_what_the_controller_spends_turning():
    """On an L-shaped corridor the plan turns once; its turn time is (|Δθ| − θ_max)/ω + overhead."""
    obstacles = [(0.0, 2.0, 0.0, 0.6), (2.7, 3.0, 0.0, 3.0), (0.0, 2.0, 1.4, 3.0)]
    m = map_from_boxes(3.0, 3.0, 0.05, ("carpet",), obstacles, [])
    for rate in (0.2, 1.0):
        pl = Planner(m, RDK_FOOTPRINT, synthetic_model(), LatticeParams(turn_rate=rate))
        p = pl.plan((0.4, 1.0, 0.0), (2.3, 2.5, math.pi / 2), 0.0)
        assert p.found
        turns = [s for s in p.segments if s.controller == "turn_in_place"]
        assert len(turns) >= 1
        total = sum(abs(math.remainder(s.end[2] - s.start[2], 2 * math.pi)) for s in turns)
        assert total == pytest.approx(math.pi / 2, abs=1e-9)
        expected = sum((abs(math.remainder(s.end[2] - s.start[2], 2 * math.pi)) - math.radians(15)) / rate + 0.25
                       for s in turns)
        assert sum(s.time for s in turns) == pytest.approx(expected)


def test_free_turns_are_the_ablation_not_the_default():
    from rdkbook.planning.examples import EXAMPLES

    assert LatticeParams().charge_turns
    for make in EXAMPLES.values():
        assert make().params.charge_turns, make().name


def test_no_line_after_a_corner_is_shorter_than_the_follower_can_walk():
    from rdkbook.planning.examples import example_1

    ex = example_1()
    pl = Planner(ex.map, ex.footprint, synthetic_model(), ex.params)
    half_step = 0.5 * FAST_CONTROLLER.speed * FAST.period / 2
    for mu in (0.0, 5.0, 50.0):
        from rdkbook.planning.lines import plan_segments

        p = pl.plan(ex.start, ex.goal, mu)
        lines = []
        for s in plan_segments(p):
            if lines and abs(math.remainder(math.atan2(s.end[1] - s.start[1], s.end[0] - s.start[0]) - lines[-1][0],
                                            2 * math.pi)) < 1e-6:
                lines[-1][1] += s.length
            else:
                lines.append([math.atan2(s.end[1] - s.start[1], s.end[0] - s.start[0]), s.length])
        # every line that starts at a corner is at least one exit long (the first line, from rest at
        # the start, may be a single step before the first corner: the follower turns at the start)
        assert all(length > 2 * half_step for _, length in lines[1:]), lines


# ---------------------------------------------------------------------- the cache key
def test_study_key_covers_simulator_world_plan_seed_and_runs():
    from rdkbook.planning.examples import example_1
    from rdkbook.execution.results import study_key

    ex = example_1()
    p = Planner(ex.map, ex.footprint, synthetic_model(), ex.params).plan(ex.start, ex.goal, 0.0)
    base = dict(runs=200, seed=0, localisation_sigma=0.0)
    key = study_key(p, ex.world, **base)
    assert key == study_key(p, ex.world, **base)
    assert key != study_key(p, ex.world, **{**base, "runs": 201})
    assert key != study_key(p, ex.world, **{**base, "seed": 1})
    assert key != study_key(p, ex.world, **{**base, "localisation_sigma": 0.05})
    slower_turns = dict(CONTROLLERS, fast=dataclasses.replace(FAST_CONTROLLER, rise_time=2.0))
    assert key != study_key(p, ex.world, **base, controllers=slower_turns)
    other_world = ex.world.inflated(0.05)
    assert key != study_key(p, other_world, **base)


def test_a_stale_cached_study_is_recomputed_never_used(tmp_path, monkeypatch):
    from rdkbook.execution import results
    from rdkbook.planning.examples import example_3

    plans = results.ExamplePlans(example_3(), (0.0,), (Planner(example_3().map, RDK_FOOTPRINT, synthetic_model())
                                                     .plan(example_3().start, example_3().goal, 0.0),), ())
    path = tmp_path / "study.csv"
    first = results.execution_study(plans, runs=2, path=path, write=True, jobs=1)
    calls = []
    real = results.monte_carlo
    monkeypatch.setattr(results, "monte_carlo", lambda *a, **k: calls.append(1) or real(*a, **k))
    again = results.execution_study(plans, runs=2, path=path, jobs=1)
    assert calls == [] and again.equals(first)
    # a simulator parameter changes: the cached rows no longer match and are not used
    tweaked = dict(CONTROLLERS, fast=dataclasses.replace(FAST_CONTROLLER, rise_time=2.5))
    results.execution_study(plans, runs=2, path=path, jobs=1, controllers=tweaked)
    assert calls == [1]
    # and nothing was written without write=True
    assert pd.read_csv(path, dtype={"study_key": str}).equals(first)


# ---------------------------------------------------------------------- behaviour, not tautologies
def test_eq7_product_is_a_lower_bound_when_failures_persist():
    """Runs whose error is the same all along (a run that stays in section 1 stays in section 2):
    the planner's pooled P(S̃(L))² (eqs. 7–8) underestimates the direct P of staying over both
    sections (0.444 against 0.5), and the section-by-section chain (eq. 6) is exact."""
    rows = []
    for run, e in enumerate(np.linspace(0.0, 0.2, 40)):
        for i in range(21):
            rows.append({"run": run, "controller": "slow", "terrain": "carpet", "time_s": 0.25 * i,
                         "x_m": 0.1 * i, "y_m": e * min(1.0, i / 2), "theta_rad": 0.0, "along_m": 0.1 * i,
                         "cross_track_m": e * min(1.0, i / 2), "heading_error_rad": 0.0})
    df = pd.DataFrame(rows, columns=list(COLUMNS))
    chain = chain_check(df, delta=(0.1,), resamples=20)
    assert chain["p_direct"].iloc[0] == pytest.approx(0.5)
    assert chain["p_pooled"].iloc[0] == pytest.approx((40 / 60) ** 2)
    assert chain["p_product"].iloc[0] == pytest.approx(0.5)


def test_footfall_noise_grows_with_speed_and_roughness():
    """The spread of an open-loop walk: faster and rougher spread more (the v(κ, ρ, u) of eq. 1)."""
    def spread(gait, terrain):
        ys = []
        for seed in range(6):
            robot = Hexapod(np.random.default_rng(seed), terrain=terrain)
            for _ in range(12):
                robot.half_cycle(GaitCommand(gait))
            ys.append(robot.pose[1])
        return float(np.std(ys))

    assert spread(SLOW, CARPET) < spread(SLOW, ROCKY)
    assert spread(SLOW, ROCKY) < spread(FAST, ROCKY)


# ---------------------------------------------------------------------- the promises, checked
def _validate_shipped(*options: str) -> dict:
    """``rdkbook validate --json *options`` on the shipped studies, which must all match their keys
    (nothing is executed)."""
    import contextlib
    import io
    import json

    from rdkbook.execution import results
    from rdkbook.cli import main

    real = results.monte_carlo

    def refuse(*args, **kwargs):
        raise AssertionError("a shipped execution study is stale: run `rdkbook regenerate`")

    results.monte_carlo = refuse
    try:
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            assert main(["validate", "--json", *options]) == 0
    finally:
        results.monte_carlo = real
    return json.loads(out.getvalue())


@pytest.fixture(scope="module")
def validation_json():
    """``rdkbook validate --json`` on the shipped studies."""
    return _validate_shipped()


def test_validate_json_contract(validation_json):
    d = validation_json
    assert set(d) >= {"plans", "turn_rate"}
    # the turn rate the plans are charged is the simulator's: its turn-in-place gait over 20 s, after settling
    rates = []
    for seed in (400, 401, 402):
        robot = Hexapod(np.random.default_rng(seed))
        command = GaitCommand(TURN_IN_PLACE, 0.0, GaitMode.TURN, 1)
        for _ in range(4):
            robot.half_cycle(command)
        theta0, t0 = robot.pose[2], robot.time
        for _ in range(40):
            robot.half_cycle(command)
        rates.append((robot.pose[2] - theta0) / (robot.time - t0))
    assert d["turn_rate"] == pytest.approx(np.mean(rates), rel=0.02)
    keys = {"example", "label", "mu", "runs", "p_predicted", "p_executed", "p_executed_ci", "time_planned_s",
            "time_executed_s", "length_m", "rough_length_m"}
    assert all(set(c) >= keys for c in d["plans"])
    ex1 = [c for c in d["plans"] if c["example"] == "example_1"]
    ex3 = [c for c in d["plans"] if c["example"] == "example_3"]
    assert [c["label"] for c in ex1] == [f"({i + 1})" for i in range(len(ex1))] and len(ex1) >= 5
    # Example 3: every executed plan, numbered, the paper's three risk levels marked once each
    assert [c["label"] for c in ex3] == [f"({i + 1})" for i in range(len(ex3))] and len(ex3) >= 3
    marked = [c["risk"] for c in ex3 if c["risk"]]
    assert sorted(marked) == ["high", "low", "medium"]
    assert [c["risk"] for c in ex1] == [""] * len(ex1)
    assert all(c["runs"] >= 200 for c in d["plans"])


def _hold_their_promises(plans) -> None:
    """No plan optimistic (its prediction no more than 0.03 above the executed interval's top), |ΔP|
    within 0.08 on average and 0.20 at most, times within 15 %."""
    for c in plans:
        assert c["p_predicted"] <= c["p_executed_ci"][1] + 0.03, c
        assert abs(c["time_planned_s"] - c["time_executed_s"]) <= 0.15 * c["time_executed_s"], c
    dp = [abs(c["p_predicted"] - c["p_executed"]) for c in plans]
    assert np.mean(dp) <= 0.08
    assert max(dp) <= 0.20


def test_example_3_s_plans_keep_their_promises(validation_json):
    """Every executed plan of Example 3 (Fig. 9's map) holds the floors, and validate's verdicts say so."""
    plans = [c for c in validation_json["plans"] if c["example"] == "example_3"]
    _hold_their_promises(plans)
    assert not [c for c in validation_json["summary"]["optimistic"] if c.startswith("example_3")]


def test_no_example_1_plan_promises_more_than_it_delivers(validation_json):
    """Its plans turn from rest and reach an opening's mouth still off their first line: replayed from
    the lone corners' arrivals, plans (2) and (4) promised 0.248 and 0.702 against 0.155 and 0.34."""
    plans = [c for c in validation_json["plans"] if c["example"] == "example_1"]
    assert len(plans) >= 5
    for c in plans:
        assert c["p_predicted"] <= c["p_executed_ci"][1] + 0.03, c


def test_example_1_s_plans_keep_their_promises(validation_json):
    """Every executed plan of Example 1 (Fig. 7's map) holds the floors.  (Examples 1 and 3 were where
    the promise was designed: a development set; chapter 09 holds it to maps it never saw.)"""
    _hold_their_promises([c for c in validation_json["plans"] if c["example"] == "example_1"])


def test_example_3_times_in_the_papers_proportions(validation_json):
    t = {c["risk"]: c["time_executed_s"] for c in validation_json["plans"] if c["example"] == "example_3"}
    assert abs(t["medium"] / t["high"] - 30.5 / 28) <= 0.15
    assert abs(t["low"] / t["high"] - 33 / 28) <= 0.15
    rough = {c["risk"]: c["rough_length_m"] for c in validation_json["plans"] if c["example"] == "example_3"}
    assert rough["low"] == 0 and rough["high"] > 0


# ---------------------------------------------------------------------- promises piece by piece
def test_an_execution_records_the_line_it_failed_on_and_where():
    """A wall across the second line: every run passes line 0 and touches on line 1, near the wall."""
    m = map_from_boxes(3.0, 3.0, 0.05, ("carpet",), [(1.0, 2.0, 1.9, 2.0)], [])
    lines = [Segment((0.5, 0.5), (1.5, 0.5), "fast"), Segment((1.5, 0.5), (1.5, 2.5), "fast")]
    for run in range(3):
        out = execute_segments(lines, m, (0.5, 0.5, 0.0), seed=3, run=run, localisation_sigma=0.0)
        assert out.collided and out.lines_completed == 1
        x, y, _ = out.end_pose
        assert abs(x - 1.5) < 0.15 and 1.3 < y < 1.9  # the front of the 0.5 m robot reaches the wall at y = 1.9
    ok = execute_segments(lines[:1], m, (0.5, 0.5, 0.0), seed=3, localisation_sigma=0.0)
    assert ok.success and ok.lines_completed == 1


def test_the_pieces_of_a_plan_are_its_segments_once_each_and_multiply_to_its_p(example_1_plans):
    from rdkbook.planning.lines import plan_lines
    from rdkbook.execution.validation import plan_pieces

    for plan in example_1_plans.plans:
        pieces = plan_pieces(plan, example_1_plans.example.world.terrains)
        covered = [i for p in pieces for i in p.segments]
        assert sorted(covered) == list(range(len(plan.segments))) and covered == sorted(covered)
        assert math.prod(p.p_predicted for p in pieces) == pytest.approx(plan.p_success, rel=1e-9)
        assert [p.line for p in pieces] == sorted(p.line for p in pieces)
        n_lines = len(plan_lines(plan))
        assert {p.line for p in pieces} == set(range(n_lines))
        for p, after in zip(pieces, pieces[1:] + (None,)):
            turns = [plan.segments[i] for i in p.segments if plan.segments[i].length == 0]
            # the turns in place are the turn pieces, each followed on its line by one exit segment
            assert (p.kind == "turn") == bool(turns) and (p.kind == "turn") == (len(turns) == len(p.segments))
            if p.kind == "turn":
                assert p.p_predicted == pytest.approx(math.prod(seg.p for seg in turns)) and p.p_predicted <= 1
                assert p.along == (-math.inf, 0.0) and p.length_m == 0
                assert after.kind == "exit" and after.line == p.line and len(after.segments) == 1
                assert after.segments[0] == p.segments[-1] + 1
                assert after.length_m == pytest.approx(plan.segments[after.segments[0]].length)
                assert after.along[1] == pytest.approx(after.length_m, abs=1e-9)


def test_a_failure_is_charged_to_the_piece_where_the_run_ended(example_1_plans):
    from rdkbook.planning.lines import plan_segments
    from rdkbook.execution.validation import TURN_REACH, piece_checks, plan_pieces

    plan = next(p for p in example_1_plans.plans
                if any(q.kind == "turn" and q.line == 1 for q in plan_pieces(p))
                and any(q.kind == "straight" and q.line == 1 for q in plan_pieces(p)))
    pieces = plan_pieces(plan)
    turn = next(q for q, p in enumerate(pieces) if p.line == 1 and p.kind == "turn")
    exit_ = turn + 1
    straight = next(q for q, p in enumerate(pieces) if p.line == 1 and p.kind == "straight")
    line = plan_segments(plan)[1]
    (x0, y0), (x1, y1) = line.start, line.end
    length = math.hypot(x1 - x0, y1 - y0)
    heading = math.atan2(y1 - y0, x1 - x0)

    def ended(a, off=0.0, lines_completed=1):  # a run that touched a metres along line 1, yawed by off
        return dict(success=False, lines_completed=lines_completed, end_x_m=x0 + a * (x1 - x0) / length,
                    end_y_m=y0 + a * (y1 - y0) / length, end_theta_rad=heading + off)

    exit_end = pieces[exit_].along[1]
    rows = [dict(success=True, lines_completed=len(plan_segments(plan)), end_x_m=x1, end_y_m=y1,
                 end_theta_rad=heading)] * 5
    rows += [ended(-0.05)] * 2  # arriving at the corner
    rows += [ended(0.05, off=math.radians(40))]  # past the corner point, still turning in place
    rows += [ended(0.05, off=math.radians(5)), ended(exit_end / 2)]  # walking the exit
    rows += [ended(TURN_REACH + 0.05, off=math.radians(25))]  # walked off, swinging wide in its exit
    rows += [ended(exit_end + 0.1)] * 3
    rows += [ended(0.0, lines_completed=0) | dict(end_x_m=plan.start[0], end_y_m=plan.start[1])]
    checks = piece_checks(plan, pd.DataFrame(rows))
    assert exit_end > TURN_REACH + 0.05
    assert (checks[0].entered, checks[0].passed) == (15, 14)
    assert (checks[turn].entered, checks[turn].passed) == (14, 11)
    assert (checks[exit_].entered, checks[exit_].passed) == (11, 8)
    assert (checks[straight].entered, checks[straight].passed) == (8, 5)
    assert checks[-1].passed == 5 and checks[turn].p_executed == pytest.approx(11 / 14)
    lo, hi = checks[exit_].p_executed_ci
    assert lo < 8 / 11 < hi
    with pytest.raises(ValueError, match="lines_completed"):
        piece_checks(plan, pd.DataFrame(rows).drop(columns="lines_completed"))


@pytest.mark.parametrize("table", ["success.csv", "success_laser.csv"])
def test_turn_reach_holds_99_percent_of_the_shipped_turns(table):
    """A failure past TURN_REACH is charged to the exit: true of the trials' own turns in place."""
    from rdkbook.execution.validation import TURN_REACH
    from rdkbook.paths import data_dir
    from rdkbook.risk.success import TURN_STARTS, turns_path

    turns = pd.read_csv(turns_path(data_dir() / table))
    turns = turns[turns["start"].isin(TURN_STARTS)]
    reach = turns.groupby(["start", "terrain", "controller", "run"])["x_m"].max()
    assert len(reach) > 500 and (reach <= TURN_REACH).mean() >= 0.99
    assert (reach <= TURN_REACH / 2).mean() < 0.99  # the reach is the turns', not a loose bound


@pytest.fixture(scope="module")
def paper_validation_json():
    """``rdkbook validate --json --model paper`` on the shipped studies (which hold both models' plans)."""
    return _validate_shipped("--model", "paper")


def test_the_paper_model_s_pieces_are_priced_from_the_steady_table(paper_validation_json):
    """The paper's model (§IV-B) prices every one-segment piece from the shipped table's steady rows
    (read with pandas): an exit as a steady section at its clearance, eq. 8 for its length, and a
    turn in place as free (P = 1)."""
    from rdkbook.paths import data_dir
    from rdkbook.planning.examples import example_1, example_3

    from oracles import MeasuredTable

    tables = {ex.name: MeasuredTable(data_dir() / ex.success_table) for ex in (example_1(), example_3())}
    checked = {"turn": 0, "exit": 0, "straight": 0}
    for c in paper_validation_json["plans"]:
        table = tables[c["example"]]
        for p in c["pieces"]:
            if len(p["segments"]) == 1:
                expected = (1.0 if p["kind"] == "turn" else
                            table.p_segment(p["controller"], p["terrain"], p["clearance_m"], p["length_m"],
                                            corner=False))
                assert p["p_predicted"] == pytest.approx(expected, rel=1e-6), (c["example"], c["label"], p)
                checked[p["kind"]] += 1
    assert min(checked.values()) >= 3, checked


def test_the_shipped_pieces_agree_with_their_plans(validation_json):
    """Every validated plan's pieces (the measured model): the runs that pass the last piece are the
    plan's successes, no piece is reached by more runs than the one before passed, and the room on
    each side is reported for the exits after a line."""
    checked = 0
    for c in validation_json["plans"]:
        pieces = c["pieces"]
        checked += len(pieces)
        assert pieces and pieces[0]["entered"] == c["runs"]
        assert pieces[-1]["passed"] == round(c["p_executed"] * c["runs"])
        for a, b in zip(pieces, pieces[1:]):
            assert b["entered"] == a["passed"]
        assert {"line", "kind", "controller", "terrain", "clearance_m", "length_m", "p_predicted", "entered",
                "passed", "p_executed", "p_executed_ci", "inside_m", "outside_m"} <= set(pieces[0])
        for p, line_before in ((p, any(q["line"] < p["line"] for q in pieces)) for p in pieces):
            if p["kind"] == "exit" and line_before:
                # sideways, the corridor is at least as wide as the nearest collision in any direction,
                # up to the half cell by which δ's grid convention differs from a scan to the boundary
                # (the scan reaches 0.6 m: a wider corridor reads as 0.6 m)
                wide = min(p["clearance_m"], 0.6) - 0.025
                assert p["inside_m"] >= wide and p["outside_m"] >= wide
            else:
                assert p["inside_m"] is None and p["outside_m"] is None
    assert checked >= 40


def test_validate_pieces_prints_every_piece_at_risk(capsys, monkeypatch):
    from rdkbook.execution import results
    from rdkbook.cli import main

    def refuse(*args, **kwargs):
        raise AssertionError("a shipped execution study is stale: run `rdkbook reproduce --fresh`")

    monkeypatch.setattr(results, "monte_carlo", refuse)
    assert main(["validate", "--pieces"]) == 0
    out = capsys.readouterr().out
    table = out.split("Piece by piece")[1].splitlines()
    rows = [r.split() for r in table if r.startswith("example_")]
    assert rows and {r[3] for r in rows} == {"turn", "exit", "straight"}
    # every row: passed/reached, and the executed share is that fraction
    for r in rows:
        passed, reached = map(int, r[11].split("/"))
        if r[12] == "—":  # no run reached it
            assert reached == 0
            continue
        assert 0 <= passed <= reached and float(r[12]) == pytest.approx(passed / reached, abs=5e-4)
        # an exit after a corner shows its sideways clearances on both sides of its turn; other pieces do not
        assert (r[7] == "—") == (r[8] == "—")
        if r[3] != "exit":
            assert r[7] == "—"
    assert any(r[3] == "exit" and r[7] != "—" for r in rows)
    assert table[-1].startswith("largest piece |ΔP|: example_")


def test_sideways_clearance_is_the_corridor_half_width_on_each_side():
    """A point robot on a 2 × 1 m map with a wall from y = 0.6 m: 0.275 m to its left at heading 0,
    0.325 m (the map's edge) to its right; turned to heading π its left is the edge."""
    from rdkbook.planning.lattice import POINT, configuration_space
    from rdkbook.execution.validation import _exit_sides, sideways_clearance

    m = map_from_boxes(2.0, 1.0, 0.05, ("carpet",), [(0.0, 2.0, 0.6, 0.65)], [])
    cs = configuration_space(m, POINT)
    assert sideways_clearance(cs, 1.025, 0.325, 0.0, 1) == pytest.approx(0.275, abs=0.0051)
    assert sideways_clearance(cs, 1.025, 0.325, 0.0, -1) == pytest.approx(0.325, abs=0.0051)
    assert sideways_clearance(cs, 1.025, 0.325, math.pi, 1) == pytest.approx(0.325, abs=0.0051)
    assert sideways_clearance(cs, 1.025, 0.925, 0.0, 1, reach=0.3) == pytest.approx(0.075, abs=0.0051)
    assert sideways_clearance(cs, 1.025, 0.325, 0.0, 1, reach=0.1) == pytest.approx(0.1)   # nothing within reach
    with pytest.raises(ValueError, match="side"):
        sideways_clearance(cs, 1.025, 0.325, 0.0, 0)
    # an exit along +x after a right turn (arriving at +45°): its outside is the left, towards the wall
    exit_segment = dataclasses.make_dataclass("S", ["start", "end"])((0.525, 0.325, 0.0), (1.025, 0.325, 0.0))
    inside, outside = _exit_sides(cs, exit_segment, math.radians(45.0), 0.0)
    assert (inside, outside) == (pytest.approx(0.325, abs=0.0051), pytest.approx(0.275, abs=0.0051))
    assert _exit_sides(cs, exit_segment, math.radians(-45.0), 0.0) == (outside, inside)


def test_sideways_clearance_is_the_scan_one_push_after_the_other():
    """The pushes scanned all at once (numpy) stop where a scan of one push after the other stops
    (tests/oracles.py), to the bit: on Example 3's map with the RDK's footprint and on a point
    robot's map of random walls, at random poses (some on an obstacle, some off the map), headings,
    sides and reaches (one not a whole number of steps, one of no step at all), and at poses on the
    cells' edges pushed along the grid, where a push lands on a cell's edge or the map's."""
    from oracles import sideways_clearance_scan

    from rdkbook.execution.validation import sideways_clearance
    from rdkbook.planning.examples import example_3
    from rdkbook.planning.lattice import HEADING_ANGLES, POINT, configuration_space

    rng = np.random.default_rng(26)
    walls = [(float(x), float(x + w), float(y), float(y + h)) for x, y, w, h in
             zip(rng.uniform(0, 2.8, 8), rng.uniform(0, 1.8, 8), rng.uniform(0.05, 0.6, 8), rng.uniform(0.05, 0.6, 8))]
    spaces = [configuration_space(example_3().world, RDK_FOOTPRINT),
              configuration_space(map_from_boxes(3.0, 2.0, 0.05, ("carpet",), walls, []), POINT)]
    stops = set()
    for cs in spaces:
        m = cs.map
        for i in range(800):
            if i % 2:  # anywhere, any heading
                x, y = rng.uniform(-0.1, m.width + 0.1), rng.uniform(-0.1, m.height + 0.1)
                heading = rng.uniform(-math.pi, math.pi)
            else:  # on the cells' edges, pushed along the grid: pushes land on cell edges and the map's
                x, y = 0.025 * rng.integers(0, round(m.width / 0.025) + 1), 0.025 * rng.integers(0, round(m.height / 0.025) + 1)
                heading = float(rng.choice(HEADING_ANGLES[::len(HEADING_ANGLES) // 4]))  # 0, π/2, π, 3π/2
            side = int(rng.choice([-1, 1]))
            reach = float(rng.choice([0.6, 0.3, 0.2037, 0.0]))
            got = sideways_clearance(cs, x, y, heading, side, reach=reach)
            assert got == sideways_clearance_scan(cs, x, y, heading, side, reach=reach), (x, y, heading, side, reach)
            stops.add("reach" if got == reach else "zero" if got == 0.0 else "between")
    assert stops == {"reach", "zero", "between"}
