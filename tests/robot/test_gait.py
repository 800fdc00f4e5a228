"""The Buehler-clock tripod gait (paper §III-B, Fig. 2, Table I)."""

import math

import numpy as np
import pytest

from rdkbook.robot.gait import (
    FAST,
    LEFT_LEGS,
    SLOW,
    TABLE_I,
    TRIPOD_A,
    TURN_IN_PLACE,
    GaitCommand,
    GaitMode,
    GaitParams,
    half_cycle_schedule,
    in_stance,
    leg_angle,
    leg_rate,
)


def test_table_i_values():
    assert (SLOW.stance_time, SLOW.period, SLOW.stance_angle, SLOW.leg_offset, SLOW.max_delta_ts) == (0.3, 0.5, 0.9, -0.2, 0.1)
    assert (FAST.stance_time, FAST.period, FAST.stance_angle, FAST.leg_offset, FAST.max_delta_ts) == (0.25, 0.5, 1.3, -0.2, 0.05)
    assert (TURN_IN_PLACE.stance_time, TURN_IN_PLACE.period, TURN_IN_PLACE.stance_angle) == (0.6, 1.0, 0.5)
    assert set(TABLE_I) == {"slow", "fast", "turn_in_place"}
    with pytest.raises(AttributeError):
        SLOW.stance_time = 0.2  # frozen


@pytest.mark.parametrize("gait", [SLOW, FAST, TURN_IN_PLACE])
def test_period_and_stance_fraction(gait):
    phase = np.linspace(0, 1, 100_000, endpoint=False)
    stance = in_stance(phase, gait)
    assert stance.mean() == pytest.approx(gait.stance_time / gait.period, abs=1e-3)
    # one full circle per period: the unwrapped angle advances by 2π
    phi = leg_angle(phase, gait)
    jumps = np.diff(phi)
    assert np.sum(np.where(jumps < -math.pi, jumps + 2 * math.pi, jumps)) == pytest.approx(2 * math.pi, abs=1e-3)
    assert np.allclose(leg_angle(phase + 1.0, gait), phi)


@pytest.mark.parametrize("gait", [SLOW, FAST])
def test_stance_sweeps_phi_s_around_phi_0(gait):
    half = gait.stance_time / 2 / gait.period
    assert leg_angle(0.0, gait) == pytest.approx(gait.leg_offset)
    assert leg_angle(half, gait) == pytest.approx(gait.leg_offset + gait.stance_angle / 2)
    assert leg_angle(-half, gait) == pytest.approx(gait.leg_offset - gait.stance_angle / 2)
    assert leg_rate(0.0, gait) == pytest.approx(gait.stance_angle / gait.stance_time)
    assert leg_rate(0.5, gait) == pytest.approx((2 * math.pi - gait.stance_angle) / (gait.period - gait.stance_time))
    # mid-flight is π + φ0
    assert abs(leg_angle(0.5, gait)) == pytest.approx(math.pi + gait.leg_offset) or leg_angle(0.5, gait) == pytest.approx(gait.leg_offset - math.pi)


def test_tripods_half_a_cycle_apart():
    sched0 = half_cycle_schedule(GaitCommand(SLOW), 0.0, 0.005)
    sched1 = half_cycle_schedule(GaitCommand(SLOW), 0.5, 0.005)
    a = [i for i in range(6) if TRIPOD_A[i]]
    b = [i for i in range(6) if not TRIPOD_A[i]]
    assert np.allclose(sched0.angle[:, a], sched1.angle[:, b])
    assert np.array_equal(sched0.stance[:, a], sched1.stance[:, b])
    # every leg touches down exactly once per cycle
    assert np.array_equal(sched0.touchdown.sum(0) + sched1.touchdown.sum(0), np.ones(6))


def test_turning_split_positive_turns_left():
    cmd = GaitCommand(SLOW, delta_ts=0.05)
    assert cmd.side_stance_times == pytest.approx((0.35, 0.25))
    sched = half_cycle_schedule(cmd, 0.0, 0.005)
    left = [i for i in range(6) if LEFT_LEGS[i]]
    right = [i for i in range(6) if not LEFT_LEGS[i]]
    # right feet sweep the same stance angle in less time: faster in stance
    stance_rate_left = sched.rate[:, left][sched.stance[:, left]]
    stance_rate_right = sched.rate[:, right][sched.stance[:, right]]
    assert stance_rate_right.min() > stance_rate_left.max()


def test_turn_in_place_sides_rotate_oppositely():
    cmd = GaitCommand(TURN_IN_PLACE, mode=GaitMode.TURN, direction=1)
    assert cmd.leg_directions() == (-1, -1, -1, 1, 1, 1)
    right_turn = GaitCommand(TURN_IN_PLACE, mode=GaitMode.TURN, direction=-1)
    assert right_turn.leg_directions() == (1, 1, 1, -1, -1, -1)
    sched = half_cycle_schedule(cmd, 0.0, 0.005)
    assert np.all(sched.rate[:, :3] < 0) and np.all(sched.rate[:, 3:] > 0)


@pytest.mark.parametrize("gait", [SLOW, FAST, TURN_IN_PLACE])
@pytest.mark.parametrize("start", [0.0, 0.5])
def test_half_cycle_instants_are_phi0_or_pi_plus_phi0(gait, start):
    """At ψ = 0 and ½ every leg is at φ0 or π+φ0, whatever the gait, Δts or direction."""
    for d in (1, -1):
        for dts in (0.0, 0.03):
            ts = gait.stance_time + dts
            for offset in (0.0, 0.5):
                phi = float(leg_angle(start + offset, gait, ts, d))
                wrapped = (phi - gait.leg_offset + math.pi) % (2 * math.pi) - math.pi
                assert min(abs(wrapped), abs(abs(wrapped) - math.pi)) < 1e-9


def test_schedule_needs_whole_steps():
    with pytest.raises(ValueError, match="dt=0.007"):
        half_cycle_schedule(GaitCommand(SLOW), 0.0, 0.007)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(stance_time=0.5, period=0.5), "0 < ts < tc"),
        (dict(stance_time=0.6, period=0.5), "0 < ts < tc"),
        (dict(stance_time=0.0, period=0.5), "0 < ts < tc"),
        (dict(period=0.0, stance_time=0.1), "period tc=0.0"),
        (dict(period=-1.0, stance_time=0.1), "must be positive"),
        (dict(stance_angle=0.0), r"\(0, 2π\)"),
        (dict(stance_angle=7.0), r"\(0, 2π\)"),
        (dict(stance_angle=float("nan")), "finite"),
        (dict(max_delta_ts=0.3), "Δts\\*"),
    ],
)
def test_invalid_parameters_name_value_and_rule(kwargs, message):
    base = dict(name="bad", stance_time=0.3, period=0.5, stance_angle=0.9, leg_offset=-0.2, max_delta_ts=0.1)
    base.update(kwargs)
    with pytest.raises(ValueError, match=message):
        GaitParams(**base)


def test_invalid_commands():
    with pytest.raises(ValueError, match="too large"):
        GaitCommand(SLOW, delta_ts=0.2)
    with pytest.raises(ValueError, match="direction"):
        GaitCommand(SLOW, direction=0)
    with pytest.raises(ValueError, match="turning in place"):
        GaitCommand(TURN_IN_PLACE, delta_ts=0.1, mode=GaitMode.TURN)
    with pytest.raises(ValueError):
        GaitCommand(SLOW, mode="hop")
