"""Fig. 3 (left) of the paper: the achievable body velocities and yaw rates, and path plots."""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull

from ..robot.calibration import GaitMeasurement

GAIT_MARKERS = ("o", "s", "^", "D", "v", "P")


def plot_achievable_motion(ax, measurements: list[GaitMeasurement], radius: float = 1.0,
                           turn_in_place: float | None = None):
    """Scatter the measured (v, ω) of a gait-set sweep, its hull and the lines ``|v| = R |ω|``.

    Parameters
    ----------
    ax : matplotlib Axes
    measurements : list of GaitMeasurement
        From :func:`rdkbook.robot.calibration.sweep_gait_sets`.
    radius : float
        Turning radius [m] whose lines ``ω = ± v / R`` are drawn (the paper's ~1 m limit).
    turn_in_place : float, optional
        Yaw rate [rad/s] of the turn-in-place gait: drawn at ``v = 0``, ``ω = ±rate`` (both directions),
        the only motion inside the radius lines (§III-B).

    Returns
    -------
    list
        The artists drawn.
    """
    artists = []
    names = list(dict.fromkeys(m.gait for m in measurements))
    v = np.array([m.speed for m in measurements])
    w = np.array([m.yaw_rate for m in measurements])
    # one achieved region per direction of travel: walking cannot turn at v = 0
    for k, side in enumerate((v > 0, v < 0)):
        if side.sum() >= 3:
            pts = np.column_stack([v[side], w[side]])
            hull = ConvexHull(pts)
            ring = np.append(hull.vertices, hull.vertices[0])
            artists += ax.fill(pts[ring, 0], pts[ring, 1], color="tab:gray", alpha=0.15,
                               label="achieved region" if k == 0 else None)
    for k, name in enumerate(names):
        sel = np.array([m.gait == name for m in measurements])
        artists.append(ax.scatter(v[sel], w[sel], marker=GAIT_MARKERS[k % len(GAIT_MARKERS)], s=22, label=name))
    vmax = 1.1 * np.abs(v).max()
    line_v = np.array([-vmax, 0.0, vmax])  # the V of |ω| = |v| / R
    for sign in (1, -1):
        (line,) = ax.plot(line_v, sign * np.abs(line_v) / radius, "k--", lw=0.8,
                          label=f"turning radius {radius:g} m" if sign == 1 else None)
        artists.append(line)
    if turn_in_place is not None:
        artists.append(ax.scatter([0.0, 0.0], [abs(turn_in_place), -abs(turn_in_place)], marker="*", s=160,
                                  color="black", zorder=5, label=f"turn in place (±{abs(turn_in_place):.2f} rad/s)"))
    ax.axhline(0, color="gray", lw=0.5)
    ax.axvline(0, color="gray", lw=0.5)
    ax.set_xlabel("body velocity v [m/s]")
    ax.set_ylabel("angular velocity ω [rad/s]")
    ax.set_title("Fig. 3 (left)  Achievable velocities and angular velocities")
    ax.legend(fontsize=9, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    return artists


def plot_path(ax, trajectory, *, color="tab:blue", label=None, lw=1.2, **kwargs):
    """Draw a logged :class:`~rdkbook.robot.vehicle.Trajectory` as a line in the plane (equal axes)."""
    (line,) = ax.plot(trajectory.x, trajectory.y, color=color, label=label, lw=lw, **kwargs)
    ax.set_aspect("equal", adjustable="box")
    return [line]
