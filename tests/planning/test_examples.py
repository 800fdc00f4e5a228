"""The paper's examples as assertions on real plans and executions (§V, Figs. 7–9)."""

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from rdkbook.robot.controller import Localisation
from rdkbook.planning.examples import crossing, example_1, example_2, example_3, slow_length
from rdkbook.execution.execute import monte_carlo
from rdkbook.planning.lines import plan_segments
from rdkbook.execution.results import example_plans, execution_study, risk_levels, study_summary


@pytest.fixture(scope="module")
def ex1(example_1_plans):
    return example_1_plans  # tests/conftest.py


@pytest.fixture(scope="module")
def ex3(example_3_plans):
    return example_3_plans


def _crossings(plan, x):
    return crossing(plan, x)


def test_example_1_tells_the_papers_story(ex1):
    from rdkbook.course.analysis import wall_gaps

    plans = ex1.plans
    assert len(plans) >= 5
    # fastest to safest as the search trades them (eq. 9 at ε = 1: a larger μ never buys less of the
    # search's P nor less time), corners included; the promise need not be monotone
    p = [q.p_search for q in plans]
    t = [q.time for q in plans]
    assert p == sorted(p) and t == sorted(t)
    first = plans[0]
    # (1) minimum time: fast throughout, passing very close to an obstacle
    assert {s.controller for s in first.segments} - {"turn_in_place"} == {"fast"}
    assert min(s.clearance for s in first.segments if s.length > 0) < 0.06
    # the slow controller appears on the way to safety, and the safest plan is all but certain
    assert any(slow_length(q) > 0.3 for q in plans[1:])
    assert plans[-1].p_success >= 0.9
    executed = study_summary(execution_study(ex1, runs=200))  # data/executions_example_1.csv
    assert executed.loc[len(plans), "success_rate"] >= 0.95  # the safest plan, executed
    # the plans use more than one way through the wall
    x_wall = 2.0
    openings = wall_gaps(ex1.example.world, x=x_wall)
    used = {next(k for k, g in enumerate(openings) if g.start <= _crossings(q, x_wall) <= g.end) for q in plans}
    assert len(used) >= 2


def test_example_2_gaps_safer_to_the_right():
    ex = example_2()
    plans = example_plans(ex).plans
    assert len(plans) >= 5
    centres = np.array([1.475, 3.475, 5.425])  # the three gaps, left to right
    gaps = []
    for q in plans:
        x = [s.start[0] for s in q.segments if 2.0 <= (s.start[1] + s.end[1]) / 2 <= 3.0 and s.length > 0]
        gaps.append(int(np.argmin(np.abs(centres - np.mean(x)))))
    assert gaps == sorted(gaps)  # higher μ: gaps further right
    assert set(gaps) == {0, 1, 2}
    # as the search prices them (eq. 7 over the one-sided tables) the safest is near certain, the fastest
    # not; the promise (the room on each side, the transients) keeps the safest plan the safest
    assert plans[-1].p_search > 0.99 and plans[0].p_search < 0.2
    assert plans[-1].p_success == max(q.p_success for q in plans) and plans[0].p_success < 0.2
    assert all(q.segments[-1].end[2] == pytest.approx(np.pi) for q in plans)


def test_example_3_risk_levels_and_execution_ordering(ex3):
    levels = risk_levels(ex3)
    high, medium, low = (ex3.plans[levels[k]] for k in ("high", "medium", "low"))
    assert {s.controller for s in high.segments} - {"turn_in_place"} == {"fast"}
    assert slow_length(medium) > 0 and medium.time > high.time  # slow near obstacles, a longer way
    assert all(s.terrain == "carpet" for s in low.segments)  # avoids rocky terrain entirely
    assert high.time < medium.time < low.time
    # every route turns (start and goal are not on one line)
    assert all(any(s.controller == "turn_in_place" for s in q.segments) for q in (high, medium, low))
    summary = study_summary(execution_study(ex3, runs=200))  # data/executions_example_3.csv
    rates = summary.loc[[levels["high"] + 1, levels["medium"] + 1, levels["low"] + 1], "success_rate"].to_numpy()
    assert rates[0] < rates[1] < rates[2] and rates[2] >= 0.95
    assert (summary["runs"] >= 200).all()


def test_monte_carlo_independent_of_executor_and_workers(ex3):
    plan = ex3.plans[0]
    world = ex3.example.world
    serial = monte_carlo(plan, world, 6, seed=3, jobs=1, batch=4)
    with ThreadPoolExecutor(max_workers=3) as pool:
        threads = monte_carlo(plan, world, 6, seed=3, executor=pool, batch=1)
    processes = monte_carlo(plan, world, 6, seed=3, jobs=2, batch=2)
    key = [(e.run, e.success, e.collided, round(e.time, 9)) for e in serial]
    assert key == [(e.run, e.success, e.collided, round(e.time, 9)) for e in threads]
    assert key == [(e.run, e.success, e.collided, round(e.time, 9)) for e in processes]


def test_plan_segments_merge_collinear_pieces(ex1):
    plan = ex1.plans[0]
    segs = plan_segments(plan)
    assert len(segs) < len([s for s in plan.segments if s.length > 0])
    assert segs[0].start == pytest.approx(plan.segments[0].start[:2])
    assert segs[-1].end == pytest.approx(plan.segments[-1].end[:2])


def test_localisation_error_wanders_slowly():
    class Clock:
        def __init__(self):
            self.time, self.pose = 0.0, (0.0, 0.0, 0.0)

    robot = Clock()
    est = Localisation(0.05, np.random.default_rng(0), correlation_time=1.0)
    xs = []
    for k in range(20000):
        robot.time = 0.25 * k
        xs.append(est(robot)[0])
    xs = np.array(xs)
    assert np.std(xs) == pytest.approx(0.05, rel=0.1)
    lag1 = np.corrcoef(xs[:-1], xs[1:])[0, 1]
    assert lag1 == pytest.approx(np.exp(-0.25), abs=0.03)
    with pytest.raises(ValueError, match="sigma"):
        Localisation(-1.0, np.random.default_rng(0))


def test_execution_cache_is_reused_only_for_the_same_plans(ex3, tmp_path):
    path = tmp_path / "ex.csv"
    a = execution_study(ex3, [0], runs=3, path=path, write=True)
    b = execution_study(ex3, [0], runs=3, path=path)
    assert a.equals(b)
    c = execution_study(ex3, [0], runs=4, path=path)
    assert len(c) == 4


def test_distinct_plans_move_differently(ex1, ex3):
    from rdkbook.planning.examples import motion

    for plans in (ex1, ex3):
        motions = [motion(p) for p in plans.plans]
        assert len(set(motions)) == len(motions)
        mus = list(plans.mus)
        assert mus == sorted(mus)


def test_exits_a_metre_long_force_example_1_round_about():
    """Why the exit is 0.5 m: corners at least a metre apart cannot thread Example 1's openings, so the
    plan at the same μ becomes a long detour of metre-long lines."""
    import dataclasses

    ex = example_1()
    short = ex.planner().plan(ex.start, ex.goal, 1.0)
    longer = ex.planner(params=dataclasses.replace(ex.params, exit_length=1.0)).plan(ex.start, ex.goal, 1.0)
    assert short.found and longer.found
    assert longer.time > 3 * short.time


def test_corner_turning_time_is_what_charged_corners_cost_and_less_than_free_turns_say(ex1):
    import dataclasses

    from rdkbook.planning.examples import corner_turning_time, turning_time

    # with corners charged, the plan's own turning time is the corners' time beyond θ_max
    for plan in ex1.plans:
        assert corner_turning_time(plan, ex1.example.params) == pytest.approx(turning_time(plan), abs=1e-6)
    # a free-turn plan counts every 22.5°-class turn through its whole angle; the controller turns in
    # place only beyond θ_max = 15°, so its corners cost less, and a straight plan costs nothing
    ex = example_3()
    free = ex.planner(params=dataclasses.replace(ex.params, charge_turns=False)).plan(ex.start, ex.goal, 44.879)
    assert 0 < corner_turning_time(free, ex.params) < 0.6 * turning_time(free)
    # θ_max = 0 would turn every heading change in place: then the free turns' full angles, plus overheads,
    # but for a turn in place at the goal after the last line, which the controller never makes (a run
    # ends when it passes the end of the last line)
    in_place = dataclasses.replace(ex.params, max_heading_error=0.0)
    n_corners = len(plan_segments(free))  # start pose to the first line, then one per change of line
    last_move = max(k for k, s in enumerate(free.segments) if s.length > 0)
    at_goal = sum(s.time for s in free.segments[last_move + 1:])
    assert corner_turning_time(free, in_place) <= turning_time(free) + 0.25 * n_corners + 1e-9
    assert corner_turning_time(free, in_place) > turning_time(free) - at_goal - 1e-9
