"""The animation of executed runs (rdkbook.plots.animation)."""

from __future__ import annotations

from types import SimpleNamespace

import matplotlib
import matplotlib.animation

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

from rdkbook.robot.gait import FAST, SLOW, TRIPOD_A, TURN_IN_PLACE, in_stance  # noqa: E402
from rdkbook.planning.maps import example_map  # noqa: E402
from rdkbook.plots import animate_runs, leg_pose  # noqa: E402


def _run(y: float, end: float = 4.0, speed: float = 0.4):
    t = np.arange(0.0, end + 1e-9, 0.02)
    return SimpleNamespace(t=t, x=0.5 + speed * t, y=np.full_like(t, y), theta=np.zeros_like(t))


def _plan():
    return SimpleNamespace(found=True, segments=())


def test_leg_pose_follows_the_gait_the_speed_indicates():
    for speed, gait in ((0.0, TURN_IN_PLACE), (0.38, SLOW), (0.62, FAST)):
        angles, stance = leg_pose(0.1, speed)
        phase = 0.1 / gait.period + np.where(np.array(TRIPOD_A), 0.0, 0.5)
        assert np.array_equal(stance, in_stance(phase, gait))
        assert len(angles) == 6
    _, stance = leg_pose(0.0, 0.38)  # mid-stance of tripod A: A down, B in the air
    assert list(stance) == list(TRIPOD_A)


def test_animate_runs_moves_each_robot_along_its_trajectory():
    fig, ax = plt.subplots()
    runs = [_run(1.0), _run(2.0, end=2.0)]
    anim = animate_runs(fig, ax, example_map(), [_plan(), _plan()], runs, collided=[False, True], fps=5, speedup=2)
    times = list(anim.new_frame_seq())
    assert times[0] == 0.0 and times[-1] == pytest.approx(4.0)
    assert np.allclose(np.diff(times[:-1]), 2 / 5)
    drawn = anim._func(1.0)
    bodies = [a for a in drawn if isinstance(a, Polygon) and a.get_fill()]
    centres = sorted(tuple(np.round(b.get_xy()[:4].mean(axis=0), 3)) for b in bodies)
    assert centres == [(0.9, 1.0), (0.9, 2.0)]  # both robots at x = 0.5 + 0.4 t
    # at the end the run that collided is black and marked with a ×
    drawn = anim._func(4.0)
    bodies = [a for a in drawn if isinstance(a, Polygon) and a.get_fill()]
    black = [b for b in bodies if matplotlib.colors.same_color(b.get_edgecolor(), "black")]
    assert len(black) == 1 and np.allclose(black[0].get_xy()[:4].mean(axis=0), (1.3, 2.0), atol=1e-3)
    assert any(getattr(a, "get_marker", lambda: None)() == "x" for a in drawn)
    assert ax.get_title().endswith("t =  4.0 s")
    plt.close(fig)


def test_animation_saves_as_a_gif(tmp_path):
    from matplotlib.animation import PillowWriter
    from PIL import Image

    fig, ax = plt.subplots(figsize=(3, 3), dpi=40)
    anim = animate_runs(fig, ax, example_map(), [_plan()], [_run(1.0, end=1.0)], fps=4, speedup=1)
    path = tmp_path / "run.gif"
    anim.save(path, writer=PillowWriter(fps=4))
    plt.close(fig)
    assert Image.open(path).n_frames == len(list(anim.new_frame_seq())) == 5


def test_animate_runs_rejects_mismatched_inputs():
    fig, ax = plt.subplots()
    with pytest.raises(ValueError, match="2 plans for 1"):
        animate_runs(fig, ax, example_map(), [_plan(), _plan()], [_run(1.0)])
    plt.close(fig)


def test_save_gif_writes_what_matplotlib_writes_drawing_each_frame_once(tmp_path, monkeypatch):
    from matplotlib.animation import PillowWriter
    from PIL import Image, ImageChops

    from rdkbook.plots import run_frames, save_gif

    def figure():
        fig, ax = plt.subplots(figsize=(3, 3), dpi=40)
        frame, times = run_frames(ax, example_map(), [_plan(), _plan()], [_run(1.0, end=1.5), _run(2.0, end=1.0)],
                                  collided=[False, True], fps=4, speedup=1)
        return fig, frame, times

    fig, frame, times = figure()
    FuncAnimation = matplotlib.animation.FuncAnimation
    FuncAnimation(fig, frame, frames=times, interval=250).save(tmp_path / "mpl.gif", writer=PillowWriter(fps=4))
    plt.close(fig)
    fig, frame, times = figure()
    draws = []
    original = fig.canvas.draw
    monkeypatch.setattr(fig.canvas, "draw", lambda *a, **k: (draws.append(1), original(*a, **k)))
    save_gif(fig, frame, times, tmp_path / "ours.gif", fps=4)
    plt.close(fig)
    assert len(draws) == len(times) == 7
    assert (tmp_path / "mpl.gif").read_bytes() == (tmp_path / "ours.gif").read_bytes()
    mpl, ours = Image.open(tmp_path / "mpl.gif"), Image.open(tmp_path / "ours.gif")
    assert mpl.n_frames == ours.n_frames == 7 and mpl.info["duration"] == ours.info["duration"] == 250
    for k in range(7):
        mpl.seek(k)
        ours.seek(k)
        assert ImageChops.difference(mpl.convert("RGB"), ours.convert("RGB")).getbbox() is None, k
    with pytest.raises(ValueError, match="fps"):
        save_gif(fig, frame, times, tmp_path / "x.gif", fps=0)
