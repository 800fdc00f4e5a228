"""Drawing the simulated RDK from above: footprint, body and legs."""

from __future__ import annotations

import math

import numpy as np
from matplotlib.patches import Polygon

from ..robot.vehicle import RDK, VehicleParams


def _rect(cx, cy, c, s, half_l, half_w):
    corners = np.array([(-half_l, -half_w), (half_l, -half_w), (half_l, half_w), (-half_l, half_w)])
    return np.column_stack([cx + c * corners[:, 0] - s * corners[:, 1], cy + s * corners[:, 0] + c * corners[:, 1]])


def draw_robot(ax, pose, params: VehicleParams = RDK, leg_angles=None, stance=None, color="black", alpha=1.0):
    """Draw the robot at ``pose = (x, y, θ)`` seen from above.

    Parameters
    ----------
    ax : matplotlib Axes
    pose : (float, float, float)
        Position [m] and heading [rad].
    params : VehicleParams
        Geometry.
    leg_angles : sequence of 6 floats, optional
        Leg angles φ [rad]; each leg is drawn from its hip to the ground projection of its foot,
        ``ℓ sin φ`` ahead of the hip.  Default: all legs straight down.
    stance : sequence of 6 bools, optional
        Legs on the ground are drawn solid, legs in flight faint.
    color : str
        Outline colour.

    Returns
    -------
    list
        The patches and lines drawn.
    """
    x, y, theta = pose
    c, s = math.cos(theta), math.sin(theta)
    angles = np.zeros(6) if leg_angles is None else np.asarray(leg_angles, dtype=float)
    on_ground = np.ones(6, dtype=bool) if stance is None else np.asarray(stance, dtype=bool)
    artists = []
    footprint = Polygon(_rect(x, y, c, s, params.footprint_length / 2, params.footprint_width / 2),
                        closed=True, fill=False, edgecolor=color, ls=":", lw=0.8, alpha=alpha)
    body = Polygon(_rect(x, y, c, s, params.body_length / 2, params.body_width / 2), closed=True,
                   facecolor="lightgray", edgecolor=color, lw=1.0, alpha=alpha)
    ax.add_patch(footprint)
    ax.add_patch(body)
    artists += [footprint, body]
    for leg, (hx, hy) in enumerate(params.hips()):
        reach = params.leg_length * math.sin(angles[leg])
        bx, by = x + c * hx - s * hy, y + s * hx + c * hy
        side = math.copysign(params.body_width / 2, hy)
        (strut,) = ax.plot([x + c * hx - s * side, bx], [y + s * hx + c * side, by], color=color, lw=0.8, alpha=alpha)
        artists.append(strut)
        fx, fy = bx + c * reach, by + s * reach
        (line,) = ax.plot([bx, fx], [by, fy], color="tab:red" if on_ground[leg] else "tab:blue",
                          lw=3 if on_ground[leg] else 1.5, alpha=alpha * (1.0 if on_ground[leg] else 0.5),
                          solid_capstyle="round")
        artists.append(line)
    nose = (x + c * params.body_length / 2, y + s * params.body_length / 2)
    (heading,) = ax.plot([x, nose[0]], [y, nose[1]], color=color, lw=1.0, alpha=alpha)
    artists.append(heading)
    return artists


def draw_snapshots(ax, trajectory, every: float = 2.0, end: bool = True, **style):
    """Draw the robot along an executed ``trajectory`` (``t, x, y, theta`` arrays) every ``every`` s.

    With ``end`` the last pose is drawn too. ``style`` goes to :func:`draw_robot` (``color``,
    ``alpha``, …). Returns the artists drawn, robot after robot.
    """
    if every <= 0:
        raise ValueError(f"every must be > 0 s, got {every!r}")
    t = np.asarray(trajectory.t)
    times = np.arange(0.0, t[-1], every)
    if end:
        times = np.r_[times, t[-1]]
    artists = []
    for k in np.searchsorted(t, times).clip(0, len(t) - 1):
        artists += draw_robot(ax, (trajectory.x[k], trajectory.y[k], trajectory.theta[k]), **style)
    return artists
