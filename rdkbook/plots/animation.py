"""See it move: executed runs of plans animated with the robot drawn with its legs (§V-D, Fig. 9).

:func:`animate_runs` animates one or more executed trajectories over their map (matplotlib's
``FuncAnimation``; in a notebook ``HTML(animation.to_jshtml())`` plays it without a kernel), and
:func:`save_gif` writes frames as a GIF (Pillow); :func:`rdkbook.course.gallery.write_example_3_gif`
uses them for the README's gallery.

The legs are a sketch of the gait clock, not the simulator's leg state (a trajectory logs poses
only): each frame draws the legs at the Buehler clock phase of the gait the robot's speed indicates
— turn in place when it barely moves, else the slow or the fast walking gait.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..robot.gait import FAST, SLOW, TRIPOD_A, TURN_IN_PLACE, in_stance, leg_angle
from .planning import plot_map, plot_plan
from .robot import draw_robot

__all__ = ["leg_pose", "run_frames", "animate_runs", "save_gif"]

COLOURS = ("tab:red", "tab:blue", "tab:green", "tab:purple", "tab:orange")


def leg_pose(t: float, speed: float):
    """Leg angles and stance flags at time ``t`` [s] for a robot moving at ``speed`` [m/s].

    Below 0.05 m/s the turn-in-place gait's clock, below the slow and fast gaits' mean speed the slow
    gait's, else the fast gait's; tripod B runs half a cycle behind tripod A.
    """
    gait = TURN_IN_PLACE if speed < 0.05 else SLOW if speed < 0.5 * (0.39 + 0.62) else FAST
    phase = t / gait.period + np.where(np.array(TRIPOD_A), 0.0, 0.5)
    return leg_angle(phase, gait), in_stance(phase, gait)


def _speeds(trajectory) -> np.ndarray:
    t, x, y = (np.asarray(a, dtype=float) for a in (trajectory.t, trajectory.x, trajectory.y))
    if len(t) < 2:
        return np.zeros(len(t))
    v = np.hypot(np.gradient(x, t), np.gradient(y, t))
    return np.convolve(v, np.ones(5) / 5, mode="same")  # smooth the logged 50 Hz differences


def run_frames(ax, world, plans, trajectories, *, labels=None, collided=None, fps: float = 8.0,
               speedup: float = 3.0, lw: float = 1.2, title: str = ""):
    """Draw the map and plans on ``ax`` and return ``(frame, times)``: ``frame(t)`` draws the
    robots at simulated time ``t`` and returns the artists it changed; ``times`` are the frames'
    simulated times (``speedup / fps`` apart, and the end).  :func:`animate_runs` animates them,
    :func:`save_gif` writes them; the arguments are those of :func:`animate_runs`."""
    if len(plans) != len(trajectories):
        raise ValueError(f"{len(plans)} plans for {len(trajectories)} trajectories")
    if fps <= 0 or speedup <= 0:
        raise ValueError(f"fps and speedup must be > 0, got {fps!r} and {speedup!r}")
    labels = labels or [f"({k + 1})" for k in range(len(plans))]
    collided = collided or [False] * len(plans)
    plot_map(ax, world)
    for plan in plans:
        plot_plan(ax, plan, lw=0.8)
    colours = [COLOURS[k % len(COLOURS)] for k in range(len(plans))]
    trails = [ax.plot([], [], color=c, lw=lw, label=label)[0] for c, label in zip(colours, labels)]
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=len(plans))
    speeds = [_speeds(tr) for tr in trajectories]
    end = max(float(tr.t[-1]) for tr in trajectories)
    times = np.r_[np.arange(0.0, end, speedup / fps), end]
    heading = ax.set_title(title)
    robots: list = []

    def frame(t):
        while robots:
            robots.pop().remove()
        for tr, v, colour, trail, hit in zip(trajectories, speeds, colours, trails, collided):
            k = min(int(np.searchsorted(tr.t, t)), len(tr.t) - 1)
            trail.set_data(tr.x[: k + 1], tr.y[: k + 1])
            done = k == len(tr.t) - 1
            angles, stance = leg_pose(float(tr.t[k]), 0.0 if done else float(v[k]))
            robots.extend(draw_robot(ax, (tr.x[k], tr.y[k], tr.theta[k]), leg_angles=angles, stance=stance,
                                     color="black" if (hit and done) else colour))
            if hit and done:
                robots.extend(ax.plot(tr.x[k], tr.y[k], "x", color="tab:red", ms=12, mew=3))
        heading.set_text(f"{title}t = {t:4.1f} s")
        return robots + trails + [heading]

    return frame, times


def animate_runs(fig, ax, world, plans, trajectories, *, labels=None, collided=None, fps: float = 8.0,
                 speedup: float = 3.0, lw: float = 1.2, title: str = ""):
    """Animate executed ``trajectories`` (one per plan in ``plans``) on ``world``; all start together.

    Each robot is drawn with its legs (:func:`leg_pose`) in its plan's colour, with the path it has
    walked so far; a run that ``collided`` ends with a black robot and a red ×. ``speedup`` is simulated
    seconds per second of animation; the axes' title is ``title`` followed by the time. Returns the
    ``matplotlib.animation.FuncAnimation`` (its frames are the simulated times shown).
    """
    from matplotlib.animation import FuncAnimation

    frame, times = run_frames(ax, world, plans, trajectories, labels=labels, collided=collided, fps=fps,
                              speedup=speedup, lw=lw, title=title)
    return FuncAnimation(fig, frame, frames=times, interval=1000.0 / fps, blit=False, repeat=True)


def save_gif(fig, frame, times, path: str | Path, fps: float = 8.0) -> Path:
    """Write the frames ``frame(t)`` for ``t`` in ``times`` (:func:`run_frames`) as a looping GIF.

    The same file matplotlib's ``FuncAnimation.save(path, writer=PillowWriter(fps))`` writes, but each
    frame is drawn once instead of three times (the figure's own dpi is used), and atomically.
    """
    from PIL import Image

    if fps <= 0:
        raise ValueError(f"fps must be > 0, got {fps!r}")
    images = []
    for t in times:
        frame(t)
        fig.canvas.draw()
        width, height = fig.canvas.get_width_height(physical=True)
        image = Image.frombuffer("RGBA", (width, height), bytes(fig.canvas.buffer_rgba()), "raw", "RGBA", 0, 1)
        # as matplotlib's PillowWriter: opaque frames go to GIF's palette better from RGB
        images.append(image if image.getextrema()[3][0] < 255 else image.convert("RGB"))
    if not images:
        raise ValueError("no frames to write")
    from ..io import write_atomic

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_atomic(path, lambda tmp: images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:],
                                                         duration=int(1000 / fps), loop=0))
