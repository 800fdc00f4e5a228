"""Figure helpers draw real artists on the axes they are given (nbval does not compare images)."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from rdkbook.robot.calibration import sweep_gait_sets  # noqa: E402
from rdkbook.robot.gait import FAST, SLOW, GaitCommand  # noqa: E402
from rdkbook.plots import (  # noqa: E402
    draw_robot,
    plot_achievable_motion,
    plot_control_structure,
    plot_leg_angles,
    plot_leg_trajectory,
    plot_path,
)
from rdkbook.course.widgets import simulate_command  # noqa: E402


@pytest.fixture
def ax():
    fig, ax = plt.subplots()
    yield ax
    plt.close(fig)


def test_control_structure(ax):
    artists = plot_control_structure(ax)
    texts = [a.get_text() for a in artists if hasattr(a, "get_text")]
    assert any("Planner" in t for t in texts) and any("κ = m_κ" in t for t in texts)


def test_leg_angles_follow_the_clock(ax):
    artists = plot_leg_angles(ax, SLOW)
    lines = [a for a in artists if hasattr(a, "get_ydata") and len(a.get_ydata()) > 100]
    assert len(lines) == 2  # tripods A and B
    y = np.asarray(lines[0].get_ydata(), dtype=float)
    assert np.nanmin(y) >= SLOW.leg_offset - np.pi - 1e-9 and np.nanmax(y) <= SLOW.leg_offset + np.pi
    turning = plot_leg_angles(ax, SLOW, delta_ts=0.05)
    assert len([a for a in turning if hasattr(a, "get_ydata") and len(a.get_ydata()) > 100]) == 4


def test_leg_trajectory_marks_parameters(ax):
    artists = plot_leg_trajectory(ax, FAST)
    texts = " ".join(a.get_text() for a in artists if hasattr(a, "get_text"))
    assert "φ0" in texts and "φs = 1.3" in texts


def test_achievable_motion_plots_every_point(ax):
    sweep = sweep_gait_sets(fractions=[-0.5, 0.0, 0.5], directions=(1,), steps=4, runs=1)
    artists = plot_achievable_motion(ax, sweep)
    points = sum(len(a.get_offsets()) for a in artists if hasattr(a, "get_offsets"))
    assert points == len(sweep) == 12


def test_robot_and_path(ax):
    robot, snaps = simulate_command(GaitCommand(SLOW), 1.0)
    line = plot_path(ax, robot.trajectory())[0]
    assert np.allclose(line.get_xdata(), robot.trajectory().x)
    pose, angles, stance = snaps[0]
    artists = draw_robot(ax, pose, leg_angles=angles, stance=stance)
    assert len(artists) == 2 + 6 * 2 + 1  # footprint, body, 6 struts + 6 legs, heading
