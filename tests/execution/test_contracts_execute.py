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
from plans import plan_of

WORLD = map_from_boxes(3.0, 2.0, 0.05, ("carpet",), name="open")
START = (0.5, 1.0, 0.0)
LINES = (Segment((0.5, 1.0), (1.5, 1.0), "slow"), Segment((1.5, 1.0), (2.2, 1.2), "fast"))


def trajectory(execution) -> np.ndarray:
    return execution.trajectory.as_array()


STRAIGHT = (Segment((0.5, 1.0), (2.5, 1.0), "slow"),)


def rms_cross_track(runs) -> float:
    """The root-mean-square distance from the line y = 1 m of every logged pose, over the runs."""
    return float(np.sqrt(np.mean(np.concatenate([(trajectory(r)[:, 2] - 1.0) ** 2 for r in runs]))))


def test_execution_with_localisation_error_differs_from_execution_without():
    """The controller steers on the position estimate, so the robot strays from its line in proportion
    to the estimate's error: 12 runs of a 2 m line wander about 1.4 cm without localisation error and
    about 2 and 4 cm with 5 and 10 cm of it (§V-D)."""
    spread = {sigma: rms_cross_track([execute_segments(STRAIGHT, WORLD, START, seed=0, run=r, localisation_sigma=sigma)
                                      for r in range(12)]) for sigma in (0.0, 0.05, 0.1)}
    assert spread[0.0] < 0.02 and spread[0.0] < spread[0.05] < spread[0.1]
    assert spread[0.1] > 2 * spread[0.0]
    # the default is the paper's 5 cm laser localisation
    default = execute_segments(STRAIGHT, WORLD, START, seed=0, run=3)
    assert np.array_equal(trajectory(default),
                          trajectory(execute_segments(STRAIGHT, WORLD, START, seed=0, run=3, localisation_sigma=0.05)))


def test_monte_carlo_executes_with_the_localisation_error_it_is_given():
    """Run r of a Monte Carlo study is the execution of run r with the study's localisation error,
    in this process (``jobs=1``) and on an executor (the tasks it is handed: a thread pool here, the
    same submitted tasks as a process pool's without starting processes)."""
    from concurrent.futures import ThreadPoolExecutor

    plan = plan_of(((0.5, 1.0, 0.0), (2.5, 1.0, 0.0), "slow"))
    with ThreadPoolExecutor(max_workers=2) as pool:
        for sigma in (0.0, 0.1):
            alone = [execute_segments(plan_segments(plan), WORLD, START, seed=1, run=r, localisation_sigma=sigma)
                     for r in range(3)]
            for where in ({"jobs": 1}, {"executor": pool, "batch": 2}):
                runs = monte_carlo(plan, WORLD, 3, seed=1, localisation_sigma=sigma, keep_trajectories=True, **where)
                for r, (run, one) in enumerate(zip(runs, alone, strict=True)):
                    assert run.run == r and np.array_equal(trajectory(run), trajectory(one)), (where, sigma, r)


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
