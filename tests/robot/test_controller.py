"""The hybrid line-following controller (paper §III-C, eq. 2) and the plan follower."""

import math

import numpy as np
import pytest

from rdkbook.robot.controller import (
    FAST_CONTROLLER,
    SLOW_CONTROLLER,
    LineController,
    Segment,
    controller_by_name,
    follow_line,
    follow_segments,
    landing_step,
    line_errors,
)
from rdkbook.robot.gait import SLOW, TURN_IN_PLACE, GaitMode
from rdkbook.robot.terrain import CARPET
from rdkbook.risk.trials import offset_trial
from rdkbook.robot.vehicle import Hexapod, Obstacle


def test_gains_from_rise_time():
    assert SLOW_CONTROLLER.kp == pytest.approx((3.3 / 3.0) ** 2)
    assert SLOW_CONTROLLER.kd == pytest.approx(2 * 3.3 / 3.0)
    quick = LineController("q", SLOW, eta=2.4, speed=0.39, rise_time=1.5)
    assert quick.kp == pytest.approx(4 * SLOW_CONTROLLER.kp)
    assert SLOW_CONTROLLER.max_heading_error == pytest.approx(math.radians(15))


def test_eq2_law_and_saturation():
    c = SLOW_CONTROLLER
    e, th = 0.02, 0.01
    expected = -(c.kd / c.eta) * th - (c.kp / (c.eta * c.speed)) * e
    assert abs(expected) < SLOW.max_delta_ts
    assert c.delta_ts(e, th) == pytest.approx(expected)
    assert c.delta_ts(1.0, 0.0) == -SLOW.max_delta_ts  # far left of the line: turn right, saturated
    assert c.delta_ts(-1.0, 0.0) == SLOW.max_delta_ts
    assert FAST_CONTROLLER.delta_ts(0.0, -0.2) == FAST_CONTROLLER.walk_gait.max_delta_ts


def test_turn_in_place_switch_at_theta_max():
    c = SLOW_CONTROLLER
    below = c.command(0.0, math.radians(14.9))
    assert below.mode is GaitMode.WALK and below.gait is SLOW
    left_of_heading = c.command(0.0, math.radians(15.1))
    assert left_of_heading.mode is GaitMode.TURN and left_of_heading.gait is TURN_IN_PLACE
    assert left_of_heading.direction == -1  # pointing left of the line: turn right
    assert c.command(0.0, -math.radians(40)).direction == 1


def test_line_errors_geometry():
    seg = Segment((1.0, 1.0), (1.0, 3.0))  # heading +y
    along, e, th = line_errors(seg, 0.8, 2.0, math.pi / 2 + 0.1)
    assert along == pytest.approx(1.0) and e == pytest.approx(0.2) and th == pytest.approx(0.1)
    _, _, wrapped = line_errors(seg, 1.0, 1.0, math.pi / 2 + 2 * math.pi - 0.1)
    assert wrapped == pytest.approx(-0.1)


def test_decisions_only_at_half_cycle_instants():
    robot = Hexapod(np.random.default_rng(0), start=(0.0, 0.0, 0.5))  # starts turned: some turning
    run = follow_line(robot, Segment((0, 0), (1.0, 0.0)), SLOW_CONTROLLER)
    assert run.completed and run.turn_time > 0
    # every decision lasts exactly one half cycle: 0.25 s walking (tc = 0.5 s), 0.5 s turning (tc = 1 s)
    walking = (run.duration - run.turn_time) / (SLOW.period / 2)
    turning = run.turn_time / (TURN_IN_PLACE.period / 2)
    assert walking == pytest.approx(round(walking)) and turning == pytest.approx(round(turning))
    assert round(walking) + round(turning) == run.half_cycles
    assert robot.phase in (0.0, 0.5)


@pytest.mark.parametrize("controller", ["slow", "fast"])
def test_noiseless_convergence_from_an_offset(controller):
    df = offset_trial(controller, offset=0.3, length=5.0, noise=False)
    e = df["cross_track_m"].to_numpy()
    assert e[0] == pytest.approx(0.3)
    assert abs(e[-1]) < 0.01
    late = df[df["along_m"] > 4.0]["cross_track_m"].abs().max()
    assert late < 0.02
    assert e.min() > -0.05  # critically damped: hardly any overshoot


def test_large_heading_error_turns_in_place_first():
    df = offset_trial("fast", offset=0.0, heading=1.2, length=2.0, noise=False)
    first = df.iloc[:10]
    assert (first[["x_m", "y_m"]].diff().abs().max() < 0.02).all()  # turning on the spot
    assert abs(df["heading_error_rad"].iloc[-1]) < 0.05


def test_follow_segments_turns_at_corners_and_reaches_the_end():
    segments = [Segment((0, 0), (1.0, 0.0), "fast"), Segment((1.0, 0.0), (1.0, 1.0), "slow")]
    robot = Hexapod(np.random.default_rng(1), terrain=CARPET)
    run = follow_segments(robot, segments)
    assert run.success
    assert run.segments[1].turn_time > 3.0  # a 90° turn in place at ≈ 0.2 rad/s
    x, y, _ = robot.pose
    assert y >= 1.0 and abs(x - 1.0) < 0.1


def test_landing_step_mixes_gaits_to_stop_on_the_corner():
    steps = {"fast": 0.155, "slow": 0.0975}
    assert landing_step(2.0, steps, "fast") == "fast"          # the corner is out of reach: walk on
    assert landing_step(0.2, steps, "fast") == "slow"          # two slow steps end 5 mm off, one fast 45 mm
    assert landing_step(0.31, steps, "slow") == "fast"         # two fast steps land exactly, three slow 1.75 cm short
    assert landing_step(0.2925, steps, "fast") == "slow"       # three slow steps land exactly
    assert landing_step(0.2525, steps, "slow") == "slow"       # one of each: the segment's own gait first …
    assert landing_step(0.2525, steps, "fast") == "fast"       # … whichever it is
    assert landing_step(0.04, steps, "fast") is None           # standing still is closest
    assert landing_step(0.06, steps, "fast") == "slow"         # one slow step ends 3.75 cm past, closer than 6 cm
    assert landing_step(0.0, steps, "slow") is None


def _turn_points(land: bool, seeds=range(6)) -> np.ndarray:
    """How far [m] along the first line from the corner the robot stops walking it, per seed."""
    out = []
    for seed in seeds:
        robot = Hexapod(np.random.default_rng(seed), terrain=CARPET)
        segs = [Segment((0, 0), (1.0 + 0.03 * seed, 0.0), "fast"),
                Segment((1.0 + 0.03 * seed, 0.0), (2.0, 0.7), "fast")]
        run = follow_segments(robot, segs, land_on_corners=land)
        traj = robot.trajectory()
        i = int(np.searchsorted(traj.t, run.segments[0].end_time - 1e-9))
        out.append(abs(float(line_errors(segs[0], traj.x[i], traj.y[i], traj.theta[i])[0]) - segs[0].length))
    return np.array(out)


def test_follow_segments_lands_on_corners():
    """One gait reaches a corner up to half a step (7.75 cm fast) early or late, by gait phase; mixing
    the slow and fast steps lands within about three centimetres whatever the distance walked."""
    landed, one_gait = _turn_points(True), _turn_points(False)
    assert landed.max() < 0.035
    assert one_gait.max() > 0.045 and one_gait.mean() > 1.5 * landed.mean()


def test_follow_segments_stops_on_contact():
    wall = Obstacle.box(0.6, -0.5, 0.8, 0.5)
    robot = Hexapod(np.random.default_rng(0), obstacles=[wall])
    run = follow_segments(robot, [Segment((0, 0), (2.0, 0.0), "fast")])
    assert run.collided and not run.success
    assert run.first_contact_time is not None


def test_localisation_error_needs_a_generator_and_perturbs_the_run():
    seg = Segment((0, 0), (1.5, 0.0), "slow")
    with pytest.raises(ValueError, match="pose_rng"):
        follow_line(Hexapod(np.random.default_rng(0)), seg, localisation_sigma=0.05)
    a = Hexapod(np.random.default_rng(0), noise=False)
    b = Hexapod(np.random.default_rng(0), noise=False)
    follow_line(a, seg)
    follow_line(b, seg, localisation_sigma=0.05, pose_rng=np.random.default_rng(5))
    assert a.trajectory().as_array().tobytes() != b.trajectory().as_array().tobytes()


def test_bad_inputs():
    with pytest.raises(ValueError, match="zero length"):
        Segment((1, 1), (1, 1))
    with pytest.raises(ValueError, match="unknown controller"):
        controller_by_name("medium")
    with pytest.raises(ValueError, match="rise_time"):
        LineController("x", SLOW, eta=2.4, speed=0.39, rise_time=0.0)
    with pytest.raises(ValueError, match="not one of"):
        follow_segments(Hexapod(np.random.default_rng(0)), [Segment((0, 0), (1, 0), "turbo")])
