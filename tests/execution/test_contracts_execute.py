"""Direct contracts of plan execution (paper §V-D): what is executed, with which errors and seeds.

Each test names the behaviour it protects; a plausible one-line bug in :mod:`rdkbook.execution.execute`
fails one of them by name (``tools/mutate.py`` keeps that true).  Tiny worlds and short plans only.
"""

import math

import numpy as np
import pytest

from rdkbook.robot.controller import Segment
from rdkbook.planning.examples import example_1, example_2, example_3
from rdkbook.robot.controller import LOCALISATION_SIGMA
from rdkbook.execution.execute import execute_plan, execute_segments, monte_carlo
from rdkbook.planning.lines import plan_segments
from rdkbook.planning.lattice import TURN_CONTROLLER
from rdkbook.planning.maps import map_from_boxes
from rdkbook.planning.planner import Plan
from rdkbook.planning.planner import Segment as PlanSegment

WORLD = map_from_boxes(3.0, 2.0, 0.05, ("carpet",), name="open")
START = (0.5, 1.0, 0.0)
LINES = (Segment((0.5, 1.0), (1.5, 1.0), "slow"), Segment((1.5, 1.0), (2.2, 1.2), "fast"))


def plan_of(*pieces) -> Plan:
    """A hand-made found plan of (start pose, end pose, controller) pieces."""
    segs = []
    for a, b, ctrl in pieces:
        length = math.hypot(b[0] - a[0], b[1] - a[1])
        segs.append(PlanSegment(a, b, ctrl, "carpet", 0.5, length, 1.0, 1.0, 1.0))
    return Plan(True, tuple(segs), float(len(segs)), 1.0, float(len(segs)), 1.0, 1.0, 0, 0.0, 1.0,
                segs[0].start, segs[-1].end)


def trajectory(execution) -> np.ndarray:
    return execution.trajectory.as_array()


def test_execution_with_localisation_error_differs_from_execution_without():
    exact = execute_segments(LINES, WORLD, START, seed=0, run=0, localisation_sigma=0.0)
    noisy = execute_segments(LINES, WORLD, START, seed=0, run=0, localisation_sigma=0.05)
    assert exact.success and noisy.success
    a, b = trajectory(exact), trajectory(noisy)
    assert a.shape != b.shape or not np.allclose(a, b)
    # … and the error is the one asked for: the default is the paper's 5 cm laser localisation
    default = execute_segments(LINES, WORLD, START, seed=0, run=0)
    assert np.array_equal(trajectory(default), b)
    assert LOCALISATION_SIGMA == 0.05


def test_monte_carlo_executes_with_the_localisation_error_it_is_given():
    plan = plan_of(((0.5, 1.0, 0.0), (1.5, 1.0, 0.0), "slow"))
    runs = {s: monte_carlo(plan, WORLD, 2, seed=1, jobs=1, localisation_sigma=s, keep_trajectories=True)
            for s in (0.0, 0.05)}
    for r in range(2):
        a, b = trajectory(runs[0.0][r]), trajectory(runs[0.05][r])
        assert a.shape != b.shape or not np.allclose(a, b)


def test_example_3_is_executed_with_the_laser_localisation_error():
    """§V-D: the plans of Example 3 run with a position estimate accurate to about 5 cm; the
    characterisation-like Examples 1 and 2 with ground truth."""
    assert example_3().localisation_sigma == LOCALISATION_SIGMA
    assert example_1().localisation_sigma == 0.0 and example_2().localisation_sigma == 0.0


def test_runs_are_seeded_from_seed_and_run_alone():
    one = execute_segments(LINES[:1], WORLD, START, seed=4, run=2)
    again = execute_segments(LINES[:1], WORLD, START, seed=4, run=2)
    other_run = execute_segments(LINES[:1], WORLD, START, seed=4, run=3)
    other_seed = execute_segments(LINES[:1], WORLD, START, seed=5, run=2)
    assert np.array_equal(trajectory(one), trajectory(again))
    assert not np.array_equal(trajectory(one)[-1], trajectory(other_run)[-1])
    assert not np.array_equal(trajectory(one)[-1], trajectory(other_seed)[-1])
    plan = plan_of(((0.5, 1.0, 0.0), (1.5, 1.0, 0.0), "slow"))
    [_, _, third] = monte_carlo(plan, WORLD, 3, seed=4, jobs=1, keep_trajectories=True)
    assert third.run == 2 and np.array_equal(trajectory(third), trajectory(one))


def test_touching_an_obstacle_fails_the_run_there():
    wall = map_from_boxes(3.0, 2.0, 0.05, ("carpet",), obstacles=[(1.2, 1.4, 0.0, 2.0)])
    run = execute_segments(LINES[:1], wall, START, localisation_sigma=0.0)
    assert run.collided and not run.success and not run.completed
    # stopped at the touch: the footprint's front (0.25 m ahead of the centre) at the wall's face
    assert run.trajectory.x.max() == pytest.approx(1.2 - 0.25, abs=0.01)


def test_plan_segments_drop_turns_merge_collinear_pieces_and_keep_controller_changes():
    plan = plan_of(
        ((0.5, 1.0, 0.0), (0.7, 1.0, 0.0), "fast"),
        ((0.7, 1.0, 0.0), (0.9, 1.0, 0.0), "fast"),              # collinear, same controller: merged
        ((0.9, 1.0, 0.0), (1.1, 1.0, 0.0), "slow"),              # controller changes: a new line
        ((1.1, 1.0, 0.0), (1.1, 1.0, math.pi / 4), TURN_CONTROLLER),  # a turn in place: dropped
        ((1.1, 1.0, math.pi / 4), (1.3, 1.2, math.pi / 4), "slow"),
    )
    lines = plan_segments(plan)
    assert [(s.start, s.end, s.controller) for s in lines] == [
        ((0.5, 1.0), (0.9, 1.0), "fast"), ((0.9, 1.0), (1.1, 1.0), "slow"), ((1.1, 1.0), (1.3, 1.2), "slow")]
    with pytest.raises(ValueError, match="no path"):
        plan_segments(Plan(False, (), math.inf, 0.0, math.inf, math.nan, math.nan, 0, 0.0, 1.0, START, START))


def test_execute_plan_starts_at_the_plan_start():
    plan = plan_of(((0.5, 1.0, 0.0), (1.3, 1.0, 0.0), "slow"))
    run = execute_plan(plan, WORLD, seed=0, localisation_sigma=0.0)
    assert run.success
    assert (run.trajectory.x[0], run.trajectory.y[0]) == (0.5, 1.0)
    assert run.trajectory.x[-1] == pytest.approx(1.3, abs=0.1)
