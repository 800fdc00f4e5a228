"""Direct contracts of the line-following controllers and the plan follower (paper §III-C, eq. 2).

Each test names the behaviour it protects; a plausible one-line bug in :mod:`rdkbook.robot.controller`
fails one of them by name (``tools/mutate.py`` keeps that true).
"""

import math

import numpy as np
import pytest

from rdkbook.robot.controller import (
    CONTROLLERS,
    FAST_CONTROLLER,
    SLOW_CONTROLLER,
    LineController,
    Localisation,
    Segment,
    follow_segments,
    line_errors,
)
from rdkbook.robot.gait import SLOW, GaitMode
from rdkbook.robot.vehicle import Hexapod


def linear_closed_loop(ctrl: LineController, e0: float, t_end: float, dt: float = 1e-3) -> np.ndarray:
    """The error dynamics eq. 2 is designed on: ė = v sin θ_error, θ̇_error = η Δts(e, θ_error)."""
    e, th = e0, 0.0
    out = np.empty(int(round(t_end / dt)))
    for i in range(len(out)):
        dts = ctrl.delta_ts(e, th)
        e, th = e + ctrl.speed * math.sin(th) * dt, th + ctrl.eta * dts * dt
        out[i] = e
    return out


@pytest.mark.parametrize("rise_time", [1.0, 2.0, 3.0, 5.0])
def test_gains_kp_from_rise_time_and_kd_twice_sqrt_kp(rise_time):
    c = LineController("c", SLOW, eta=2.4, speed=0.39, rise_time=rise_time)
    assert c.kp == pytest.approx((3.3 / rise_time) ** 2, rel=1e-12)
    assert c.kd == pytest.approx(2.0 * math.sqrt(c.kp), rel=1e-12)
    assert c.kd ** 2 == pytest.approx(4 * c.kp, rel=1e-12)  # critical damping: s² + kd s + kp has a double root


def test_eq2_sign_steers_back_towards_the_line():
    for c in CONTROLLERS.values():
        assert c.delta_ts(0.05, 0.0) < 0     # left of the line (e > 0): turn right
        assert c.delta_ts(-0.05, 0.0) > 0    # right of it: turn left
        assert c.delta_ts(0.0, 0.05) < 0     # pointing left of the line's heading: turn right
        assert c.delta_ts(0.0, -0.05) > 0
        assert c.delta_ts(0.0, 0.0) == 0.0


def test_eq2_by_hand():
    """Δts = −(k_d/η) θ_error − (k_p/(η v)) e with Table I's η and v and t_r = 3 s: k_p = (3.3/3)² = 1.21,
    k_d = 2√1.21 = 2.2."""
    e, th = 0.01, -0.004
    assert SLOW_CONTROLLER.delta_ts(e, th) == pytest.approx(-(2.2 / 2.4) * th - (1.21 / (2.4 * 0.39)) * e, rel=1e-12)
    assert FAST_CONTROLLER.delta_ts(e, th) == pytest.approx(-(2.2 / 6.45) * th - (1.21 / (6.45 * 0.62)) * e, rel=1e-12)
    assert SLOW_CONTROLLER.delta_ts(e, th) == pytest.approx(-0.00926068, abs=1e-8)


@pytest.mark.parametrize("ctrl", [SLOW_CONTROLLER, FAST_CONTROLLER], ids=lambda c: c.name)
def test_eq2_gives_critically_damped_error_dynamics_with_rise_time_tr(ctrl):
    """On the small-angle model ë = −kd ė − kp e: e(t) = e0 (1 + ωt) e^(−ωt), ω = √kp = 3.3/t_r."""
    e0, dt = 0.01, 1e-3
    e = linear_closed_loop(ctrl, e0, 4 * ctrl.rise_time, dt)
    t = dt * np.arange(1, len(e) + 1)
    w = math.sqrt(ctrl.kp)
    assert np.max(np.abs(e - e0 * (1 + w * t) * np.exp(-w * t))) < 0.01 * e0
    assert e.min() > -1e-4 * e0                     # no overshoot
    # the 90 % → 10 % time of the response is about t_r (3.36/ω for critical damping, ω = 3.3/t_r)
    t90, t10 = t[np.argmax(e < 0.9 * e0)], t[np.argmax(e < 0.1 * e0)]
    assert t10 - t90 == pytest.approx(ctrl.rise_time, rel=0.03)


def test_saturation_at_delta_ts_star():
    for c in CONTROLLERS.values():
        limit = c.walk_gait.max_delta_ts
        assert c.delta_ts(10.0, 0.0) == -limit and c.delta_ts(-10.0, 0.0) == limit
        assert c.delta_ts(0.0, 0.2) == -limit


def test_turns_in_place_above_theta_max_towards_the_line_heading():
    c = SLOW_CONTROLLER
    assert c.command(0.0, c.max_heading_error * 0.99).mode is GaitMode.WALK
    right = c.command(0.0, c.max_heading_error * 1.01)
    left = c.command(0.0, -c.max_heading_error * 1.01)
    assert right.mode is GaitMode.TURN and right.direction == -1
    assert left.mode is GaitMode.TURN and left.direction == 1


def decision_progress(ctrl: LineController, n: int) -> list[float]:
    """Distance along the x axis at the first ``n`` decision instants of a noiseless straight walk
    from rest (the hybrid law of §III-C, one decision per half cycle)."""
    robot = Hexapod(np.random.default_rng(0), noise=False)
    line = Segment((0.0, 0.0), (100.0, 0.0), ctrl.name)
    out = []
    for _ in range(n):
        along, e, th = line_errors(line, *robot.pose)
        out.append(float(along))
        robot.half_cycle(ctrl.command(float(e), float(th)))
    return out


@pytest.mark.parametrize("ctrl", [SLOW_CONTROLLER, FAST_CONTROLLER], ids=lambda c: c.name)
def test_follower_ends_a_segment_half_a_step_before_its_corner(ctrl):
    """Walking one gait (``land_on_corners=False``, the ablation), follow_segments ends a segment at
    the first decision instant within ½ v tc/2 of its end, so that the overshoot of one step is
    centred on the corner (noiseless, exact to the decision)."""
    k = 6
    half_step = 0.5 * ctrl.speed * ctrl.walk_gait.period / 2
    along = decision_progress(ctrl, k + 2)
    step = along[k + 1] - along[k]
    assert 1.5 * half_step < step < 2.5 * half_step  # the walk is steady by then
    for frac, ends_at in ((0.5, k), (1.5, k + 1)):
        corner = along[k] + frac * half_step
        plan = [Segment((0.0, 0.0), (corner, 0.0), ctrl.name), Segment((corner, 0.0), (corner + 0.3, 0.03), ctrl.name)]
        robot = Hexapod(np.random.default_rng(0), noise=False)
        run = follow_segments(robot, plan, land_on_corners=False)
        first = run.segments[0]
        assert first.completed
        assert first.half_cycles == ends_at, f"corner {frac} half steps ahead of decision {k}"
        assert first.end_time == pytest.approx(ends_at * ctrl.walk_gait.period / 2)


def test_execution_with_localisation_error_differs_from_execution_without():
    plan = [Segment((0.0, 0.0), (1.0, 0.0), "slow"), Segment((1.0, 0.0), (1.8, 0.2), "fast")]

    def run(sigma, pose_seed=5):
        robot = Hexapod(np.random.default_rng(0), noise=False)
        follow_segments(robot, plan, localisation_sigma=sigma, pose_rng=np.random.default_rng(pose_seed))
        return robot.trajectory().as_array()

    exact = run(0.0)
    assert np.array_equal(exact, run(0.0, pose_seed=6))   # without error the pose generator is unused
    noisy = run(0.05)
    assert noisy.shape != exact.shape or not np.allclose(noisy, exact)
    assert np.array_equal(noisy, run(0.05))                # seeded: reproducible
    assert not np.array_equal(noisy, run(0.05, pose_seed=6))


def test_localisation_estimate_has_the_requested_spread_and_none_at_sigma_0():
    class Still:
        pose = (1.0, 2.0, 0.3)
        time = 0.0

    robot = Still()
    assert Localisation(0.0, np.random.default_rng(0))(robot) == robot.pose
    est = Localisation(0.05, np.random.default_rng(1), correlation_time=0.0)
    errors = []
    for k in range(4000):
        robot.time = 0.25 * (k + 1)
        x, y, theta = est(robot)
        errors.append((x - 1.0, y - 2.0))
        assert theta == 0.3                                # the heading is taken as known
    assert np.std(errors, axis=0) == pytest.approx([0.05, 0.05], rel=0.08)
