"""Direct contracts of the tripod gait (paper §III-B, Fig. 2): which legs do what, and when.

Each test names the behaviour it protects; a plausible one-line bug in :mod:`rdkbook.robot.gait` fails
one of them by name (``tools/mutate.py`` keeps that true).
"""

import math

import numpy as np
import pytest

from rdkbook.robot.gait import (
    FAST,
    LEFT_LEGS,
    LEG_NAMES,
    SLOW,
    TRIPOD_A,
    TURN_IN_PLACE,
    GaitCommand,
    GaitMode,
    half_cycle_schedule,
    in_stance,
    leg_angle,
    side_stance_times,
)
from rdkbook.robot.vehicle import Hexapod

DT = 0.005


def test_tripod_a_is_left_front_left_rear_and_right_middle():
    assert {name for name, a in zip(LEG_NAMES, TRIPOD_A) if a} == {"LF", "LR", "RM"}
    assert {name for name, left in zip(LEG_NAMES, LEFT_LEGS) if left} == {"LF", "LM", "LR"}


@pytest.mark.parametrize("gait", [SLOW, FAST, TURN_IN_PLACE], ids=lambda g: g.name)
def test_at_phase_0_tripod_a_is_in_stance_and_tripod_b_in_flight(gait):
    """ψ = 0 is tripod A at mid-stance (φ0) and tripod B at mid-flight (π + φ0)."""
    mode = GaitMode.TURN if gait is TURN_IN_PLACE else GaitMode.WALK
    sched = half_cycle_schedule(GaitCommand(gait, mode=mode), 0.0, DT)
    assert tuple(bool(s) for s in sched.stance[0]) == TRIPOD_A
    a = np.array(TRIPOD_A)
    assert np.allclose(sched.angle[0, a], gait.leg_offset, atol=0.1)             # near φ0 …
    assert np.all(np.abs(np.abs(sched.angle[0, ~a] - gait.leg_offset) - math.pi) < 0.3)  # … and π + φ0
    # half a cycle later the roles are swapped
    later = half_cycle_schedule(GaitCommand(gait, mode=mode), 0.5, DT)
    assert tuple(bool(s) for s in later.stance[0]) == tuple(not x for x in TRIPOD_A)


def test_a_new_robot_starts_with_tripod_a_at_mid_stance():
    robot = Hexapod(np.random.default_rng(0), noise=False)
    assert robot.phase == 0.0
    robot.half_cycle(GaitCommand(SLOW))
    assert robot.phase == 0.5
    robot.half_cycle(GaitCommand(SLOW))
    assert robot.phase == 0.0


def test_the_stance_tripod_alternates_every_half_cycle():
    """Over one half cycle from ψ = 0 tripod A lifts off and tripod B touches down, never the reverse."""
    sched = half_cycle_schedule(GaitCommand(SLOW), 0.0, DT)
    a = np.array(TRIPOD_A)
    assert not sched.touchdown[:, a].any()
    assert sched.touchdown[:, ~a].sum() == 3
    assert sched.stance[-1, ~a].all() and not sched.stance[-1, a].any()


@pytest.mark.parametrize("dts", [0.05, -0.05])
def test_positive_delta_ts_lengthens_the_left_stance(dts):
    left, right = side_stance_times(SLOW, dts)
    assert left == pytest.approx(SLOW.stance_time + dts) and right == pytest.approx(SLOW.stance_time - dts)
    phase = np.linspace(0, 1, 20_000, endpoint=False)
    sched_left = in_stance(phase, SLOW, left).mean()
    sched_right = in_stance(phase, SLOW, right).mean()
    assert sched_left == pytest.approx(left / SLOW.period, abs=1e-3)
    assert sched_right == pytest.approx(right / SLOW.period, abs=1e-3)
    cmd = GaitCommand(SLOW, delta_ts=dts)
    assert cmd.side_stance_times == pytest.approx((left, right))


def test_stance_is_centred_on_the_leg_offset():
    """|φ − φ0| ≤ φs/2 exactly while in stance."""
    phase = np.linspace(-0.5, 0.5, 4001)
    phi = leg_angle(phase, SLOW)
    stance = in_stance(phase, SLOW)
    assert np.all(np.abs(phi[stance] - SLOW.leg_offset) <= SLOW.stance_angle / 2 + 1e-9)
    assert np.all(np.abs(phi[~stance] - SLOW.leg_offset) > SLOW.stance_angle / 2 - 1e-9)


def test_turning_in_place_left_runs_the_left_legs_backward():
    left_turn = GaitCommand(TURN_IN_PLACE, mode=GaitMode.TURN, direction=1)
    sched = half_cycle_schedule(left_turn, 0.0, DT)
    left = np.array(LEFT_LEGS)
    assert np.all(sched.rate[:, left] < 0) and np.all(sched.rate[:, ~left] > 0)
    backward = half_cycle_schedule(GaitCommand(SLOW, direction=-1), 0.0, DT)
    assert np.all(backward.rate < 0)
