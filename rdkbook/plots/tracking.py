"""Fig. 3 (right) and Fig. 4 of the paper: line-following geometry and representative runs."""

from __future__ import annotations

import math

from matplotlib.patches import Arc

from ..robot.controller import Segment, line_errors
from ..robot.vehicle import RDK, VehicleParams
from .robot import draw_robot

CONTROLLER_COLOURS = {"slow": "tab:blue", "fast": "tab:red"}


def plot_line_following_geometry(ax, segment: Segment, pose, params: VehicleParams = RDK):
    """Draw the line, the robot at ``pose`` and the errors ``e`` and ``θ_error`` (Fig. 3 right).

    Returns
    -------
    list
        The artists drawn.
    """
    x, y, theta = pose
    along, e, theta_error = line_errors(segment, x, y, theta)
    along, e, theta_error = float(along), float(e), float(theta_error)
    hx, hy = math.cos(segment.heading), math.sin(segment.heading)
    artists = []
    (line,) = ax.plot([segment.start[0], segment.end[0]], [segment.start[1], segment.end[1]], "k-", lw=1.5,
                      label="line to follow")
    artists.append(line)
    foot = (segment.start[0] + along * hx, segment.start[1] + along * hy)
    (perp,) = ax.plot([foot[0], x], [foot[1], y], color="tab:green", lw=1.5)
    artists.append(perp)
    # the label of e stands left of everything the robot draws (its footprint turned any way reaches at
    # most half its diagonal from the centre), so no outline or leg crosses it
    reach = math.hypot(params.footprint_length, params.footprint_width) / 2
    label_x = min(x - reach, foot[0]) - 0.03
    artists += [ax.text(label_x, (foot[1] + y) / 2, f"e = {100 * e:.1f} cm ", color="tab:green",
                        ha="right", va="center", bbox=dict(fc="white", ec="none", pad=1.0))]
    artists += draw_robot(ax, pose, params)
    r = 0.45
    (des,) = ax.plot([x, x + r * hx], [y, y + r * hy], ls="--", color="gray", lw=1)
    (act,) = ax.plot([x, x + r * math.cos(theta)], [y, y + r * math.sin(theta)], color="tab:purple", lw=1.5)
    lo, hi = sorted((math.degrees(segment.heading), math.degrees(segment.heading + theta_error)))
    arc = Arc((x, y), 0.5, 0.5, theta1=lo, theta2=hi, color="tab:purple")
    ax.add_patch(arc)
    artists += [des, act, arc]
    tip = max(x + r * hx, x + r * math.cos(theta), x + reach)  # right of both rays and of the robot
    artists.append(ax.text(tip + 0.03, y, f"θ_error = {math.degrees(theta_error):.1f}°", color="tab:purple",
                           va="center", bbox=dict(fc="white", ec="none", pad=1.0)))
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlim(min(x - 0.8, label_x - 0.45), max(x + 1.2, tip + 0.75))
    ax.set_ylim(min(foot[1], y) - 0.35, max(foot[1], y) + 0.35)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Fig. 3 (right)  Line following: e and θ_error")
    return artists


def plot_runs(ax, df, controller: str, terrain: str, runs, *, color=None):
    """Draw the logged paths of ``runs`` of one (controller, terrain) from a trial table (Fig. 4).

    Returns
    -------
    list
        The line artists.
    """
    color = color or CONTROLLER_COLOURS.get(controller, "black")
    g = df[(df["controller"] == controller) & (df["terrain"] == terrain)]
    artists = []
    for run in runs:
        r = g[g["run"] == run]
        (line,) = ax.plot(r["along_m"], r["cross_track_m"], color=color, lw=0.9)
        artists.append(line)
    (ref,) = ax.plot([0, float(g["along_m"].max())], [0, 0], "k--", lw=0.7)
    artists.append(ref)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("along the line [m]")
    ax.set_ylabel("cross-track e [m]")
    ax.set_title(f"{controller}/{terrain}")
    return artists


def plot_step_response(ax, trajectory_frame, *, label=None, color="tab:blue"):
    """Cross-track error against time for one run (a ``DataFrame`` slice of a trial table)."""
    (line,) = ax.plot(trajectory_frame["time_s"], trajectory_frame["cross_track_m"], color=color, label=label)
    ax.axhline(0, color="gray", lw=0.6)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("cross-track e [m]")
    return [line]


__all__ = ["plot_line_following_geometry", "plot_runs", "plot_step_response", "CONTROLLER_COLOURS"]

