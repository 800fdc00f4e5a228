"""The batched Monte Carlo engine (issue 24, item 3): many robots in one pymunk Space, equal run for
run to the one-robot rollout — every logged pose, end pose, time and verdict to the bit."""

import math

import numpy as np
import pytest

from rdkbook.execution.batched import half_cycle_rows
from rdkbook.execution.execute import execute_batch, execute_segments, monte_carlo
from rdkbook.execution.sensitivity import TURN_GAITS
from rdkbook.planning.maps import map_from_boxes
from rdkbook.robot.controller import Segment
from rdkbook.robot.gait import FAST, SLOW, GaitCommand, GaitMode, half_cycle_schedule
from plans import plan_of

#: A room with a post beside a zig-zag, rocky (noise and drift) on the way: some runs touch the post.
WORLD = map_from_boxes(4.0, 2.5, 0.05, ("carpet", "rocky"), obstacles=[(1.75, 2.05, 1.42, 1.9)],
                       patches=[("rocky", (1.0, 2.6, 0.0, 2.5))], name="post")
START = (0.5, 0.8, 0.0)
LINES = (Segment((0.5, 0.8), (1.5, 0.8), "fast"), Segment((1.5, 0.8), (2.4, 1.3), "slow"),
         Segment((2.4, 1.3), (3.4, 1.3), "fast"))


def same(a, b) -> None:
    assert (a.run, a.success, a.collided, a.completed, a.lines_completed) == \
        (b.run, b.success, b.collided, b.completed, b.lines_completed)
    assert a.time == b.time and a.end_pose == b.end_pose
    assert (a.trajectory is None) == (b.trajectory is None)
    if a.trajectory is not None:
        assert a.trajectory.as_array().tobytes() == b.trajectory.as_array().tobytes()


def test_a_batch_gives_every_run_of_the_one_robot_rollout_to_the_bit():
    runs = range(3, 19)
    one = [execute_segments(LINES, WORLD, START, seed=7, run=r, stream="batched test") for r in runs]
    batch = execute_batch(LINES, WORLD, START, runs, seed=7, stream="batched test", keep_trajectory=True)
    for a, b in zip(one, batch, strict=True):
        same(a, b)
    # the case holds what it should: collisions with the post, and runs that pass it through each other
    failed = [e for e in one if e.collided]
    assert 0 < len(failed) < len(one) and all(e.completed for e in one if not e.collided)
    assert len({e.end_pose for e in one}) == len(one)  # every run its own noise


def test_robots_of_a_batch_pass_through_each_other_and_not_through_obstacles():
    """Two robots on the same line from the same pose overlap all the way: had they collided, the
    batch's runs would differ from the lone runs (and the lone ones would differ from each other)."""
    line = (Segment((0.5, 0.5), (3.0, 0.5), "slow"),)
    world = map_from_boxes(4.0, 1.0, 0.05, ("carpet",), name="corridor")
    lone = [execute_segments(line, world, (0.5, 0.5, 0.0), localisation_sigma=0.0, run=r) for r in (0, 1)]
    batch = execute_batch(line, world, (0.5, 0.5, 0.0), (0, 1), localisation_sigma=0.0, keep_trajectory=True)
    for a, b in zip(lone, batch):
        same(a, b)
        assert b.success
    wall = map_from_boxes(4.0, 1.0, 0.05, ("carpet",), obstacles=[(2.0, 2.2, 0.0, 1.0)], name="wall")
    hit = execute_batch(line, wall, (0.5, 0.5, 0.0), (0, 1), localisation_sigma=0.0)
    assert all(e.collided and not e.success for e in hit)
    assert all(abs(e.end_pose[0] + 0.25 - 2.0) < 0.05 for e in hit)  # stopped at the wall (front 0.25 m ahead)


@pytest.mark.parametrize("batch", [1, 4, 32])
def test_monte_carlo_batched_is_the_default_engine_s_study(batch):
    plan = plan_of(((0.5, 0.8, 0.0), (1.5, 0.8, 0.0), "slow"), ((1.5, 0.8, 0.0), (1.5, 0.8, math.pi / 4), "turn_in_place"),
                   ((1.5, 0.8, math.pi / 4), (2.3, 1.6, math.pi / 4), "fast"))
    reference = monte_carlo(plan, WORLD, 10, seed=3, stream="mc", jobs=1, keep_trajectories=True)
    batched = monte_carlo(plan, WORLD, 10, seed=3, stream="mc", jobs=1, keep_trajectories=True,
                          engine="batched", batch=batch)
    for a, b in zip(reference, batched, strict=True):
        same(a, b)


def test_batches_in_worker_processes_give_the_same_study():
    plan = plan_of(((0.5, 0.8, 0.0), (2.0, 0.8, 0.0), "fast"))
    serial = monte_carlo(plan, WORLD, 6, seed=1, jobs=1)
    pooled = monte_carlo(plan, WORLD, 6, seed=1, jobs=2, engine="batched", batch=4)
    for a, b in zip(serial, pooled, strict=True):
        same(a, b)


def test_monte_carlo_refuses_an_unknown_engine_and_an_empty_batch():
    plan = plan_of(((0.5, 0.8, 0.0), (1.5, 0.8, 0.0), "slow"))
    with pytest.raises(ValueError, match="engine='fast' must be 'robot' or 'batched'"):
        monte_carlo(plan, WORLD, 2, jobs=1, engine="fast")
    with pytest.raises(ValueError, match="batch=0 must be at least 1"):
        monte_carlo(plan, WORLD, 2, jobs=1, engine="batched", batch=0)


def commands():
    rng = np.random.default_rng(5)
    for gait in (SLOW, FAST):
        limit = gait.max_delta_ts
        for delta_ts in (-limit, limit, 0.0, *rng.uniform(-limit, limit, 6)):
            yield GaitCommand(gait, float(delta_ts))
        yield GaitCommand(gait, 0.02, GaitMode.WALK, -1)
    for gait in TURN_GAITS.values():
        for direction in (1, -1):
            yield GaitCommand(gait, 0.0, GaitMode.TURN, direction)


@pytest.mark.parametrize("phase", [0.0, 0.5])
def test_the_six_legs_at_once_give_the_half_cycle_schedule_to_the_bit(phase):
    for command in commands():
        a, b = half_cycle_schedule(command, phase, 0.005), half_cycle_rows(command, phase, 0.005)
        for name in ("angle", "rate", "stance", "touchdown"):
            x, y = getattr(a, name), getattr(b, name)
            assert x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes(), (command, name)
        assert a.end_phase == b.end_phase


def test_a_batch_without_localisation_error_is_the_one_robot_rollout_without_it():
    """localisation="none" reaches the batch: its runs are the one-robot rollout's with the ground truth,
    not the Gaussian error's."""
    plan = plan_of(((0.5, 0.8, 0.0), (1.5, 0.8, 0.0), "slow"), ((1.5, 0.8, 0.0), (1.5, 0.8, math.pi / 4), "turn_in_place"),
                   ((1.5, 0.8, math.pi / 4), (2.3, 1.6, math.pi / 4), "fast"))
    reference = monte_carlo(plan, WORLD, 6, seed=3, stream="mc", jobs=1, localisation="none")
    batched = monte_carlo(plan, WORLD, 6, seed=3, stream="mc", jobs=1, localisation="none", engine="batched", batch=4)
    for a, b in zip(reference, batched, strict=True):
        same(a, b)
    gaussian = monte_carlo(plan, WORLD, 6, seed=3, stream="mc", jobs=1, engine="batched", batch=4)
    assert all(a.end_pose != b.end_pose for a, b in zip(batched, gaussian))


def test_the_batched_engine_refuses_the_laser_localiser():
    plan = plan_of(((0.5, 0.8, 0.0), (1.5, 0.8, 0.0), "slow"))
    with pytest.raises(ValueError, match="engine='batched' cannot execute localisation='laser'"):
        monte_carlo(plan, WORLD, 2, jobs=1, engine="batched", localisation="laser")
    with pytest.raises(ValueError, match="engine='batched' cannot execute localisation='laser'"):
        execute_batch(LINES, WORLD, START, (0, 1), localisation="laser")
    with pytest.raises(ValueError, match="localisation='sonar'; expected one of gaussian, laser, none"):
        execute_batch(LINES, WORLD, START, (0, 1), localisation="sonar")
