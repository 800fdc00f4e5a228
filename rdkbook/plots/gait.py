"""Fig. 2 of the paper: leg angle against time for both tripods, and the leg-trajectory diagram."""

from __future__ import annotations

import math

import numpy as np
from matplotlib.patches import Arc, Wedge

from ..robot.gait import GaitParams, in_stance, leg_angle

TRIPOD_COLOURS = ("tab:red", "tab:blue")


def plot_leg_angles(ax, gait: GaitParams, cycles: float = 2.0, delta_ts: float = 0.0, samples: int = 800):
    """Leg angle φ(t) of tripod A and tripod B over ``cycles`` periods (paper Fig. 2, left).

    Stance phases are shaded; with ``delta_ts ≠ 0`` the left legs of tripod A (stance ``ts + Δts``)
    and its right leg (``ts − Δts``) are both drawn.  The angle is wrapped to ``[φ0 − π, φ0 + π)``.

    Returns
    -------
    list
        The line and span artists.
    """
    t = np.linspace(0.0, cycles * gait.period, samples)
    phase = t / gait.period
    artists = []
    for k, (offset, name) in enumerate(((0.0, "tripod A"), (0.5, "tripod B"))):
        for ts, style, side in ((gait.stance_time + delta_ts, "-", "left legs"), (gait.stance_time - delta_ts, "--", "right legs")):
            if delta_ts == 0.0 and style == "--":
                continue
            phi = leg_angle(phase + offset, gait, ts)
            label = name if delta_ts == 0.0 else f"{name}, {side}"
            # break the line where the angle wraps
            phi = np.where(np.abs(np.diff(phi, prepend=phi[0])) > math.pi, np.nan, phi)
            (line,) = ax.plot(t, phi, style, color=TRIPOD_COLOURS[k], label=label)
            artists.append(line)
        stance = in_stance(phase + offset, gait)
        edges = np.flatnonzero(np.diff(stance.astype(int), prepend=0, append=0))
        for a, b in zip(edges[::2], edges[1::2]):
            artists.append(ax.axvspan(t[a], t[min(b, len(t) - 1)], color=TRIPOD_COLOURS[k], alpha=0.08, lw=0))
    artists.append(ax.axhline(gait.leg_offset, color="gray", lw=0.8, ls=":"))
    inside = dict(ha="right", fontsize=9, color="dimgray", bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.8))
    # labels inside the axes, at its right edge: outside they run into a neighbouring panel's ticks
    artists.append(ax.text(t[-1], gait.leg_offset, "φ0 ", va="center", **inside))
    for y in (gait.leg_offset - gait.stance_angle / 2, gait.leg_offset + gait.stance_angle / 2):
        artists.append(ax.axhline(y, color="gray", lw=0.6, ls="--"))
    artists.append(ax.text(t[-1], gait.leg_offset + gait.stance_angle / 2, "φ0 ± φs/2 ", va="bottom", **inside))
    ax.set_xlabel("time t [s]   (shaded: stance, ts of tc)")
    ax.set_ylabel("leg angle φ [rad]")
    ax.set_title(f"{gait.name}: ts = {gait.stance_time} s, tc = {gait.period} s, φs = {gait.stance_angle}, φ0 = {gait.leg_offset}")
    ax.legend(loc="upper left", fontsize=9)
    return artists


def plot_leg_trajectory(ax, gait: GaitParams, leg_length: float = 1.0):
    """The leg-trajectory diagram of Fig. 2: the circle a leg turns, with stance arc φs around φ0.

    ``φ = 0`` points straight down; angles grow in the walking direction (to the right).

    Returns
    -------
    list
        The patches, lines and texts drawn.
    """
    artists = []
    r = leg_length
    # matplotlib angles are counter-clockwise from +x; leg angle φ from straight down, forward = +x
    def to_deg(phi: float) -> float:
        return math.degrees(-math.pi / 2 + phi)

    lo, hi = gait.leg_offset - gait.stance_angle / 2, gait.leg_offset + gait.stance_angle / 2
    stance = Wedge((0, 0), r, to_deg(lo), to_deg(hi), facecolor="tab:red", alpha=0.25, edgecolor="tab:red")
    flight = Arc((0, 0), 2 * r, 2 * r, theta1=to_deg(hi), theta2=to_deg(lo + 2 * math.pi), color="tab:blue", lw=1.5)
    ax.add_patch(stance)
    ax.add_patch(flight)
    artists += [stance, flight]
    for phi, name in ((gait.leg_offset, "φ0"), (gait.leg_offset + math.pi, "π + φ0")):
        x, y = r * math.sin(phi), -r * math.cos(phi)
        (line,) = ax.plot([0, x], [0, y], color="black", lw=2)
        artists += [line, ax.text(1.12 * x, 1.12 * y, name, ha="center", va="center", fontsize=9)]
    (down,) = ax.plot([0, 0], [0, -1.15 * r], color="gray", ls=":", lw=1)
    artists += [down, ax.text(0, -1.25 * r, "φ = 0", ha="center", fontsize=9, color="gray")]
    artists.append(ax.text(r * 0.45 * math.sin(gait.leg_offset), -r * 0.6, f"φs = {gait.stance_angle}\nin ts = {gait.stance_time} s",
                           ha="center", fontsize=9, color="tab:red"))
    artists.append(ax.text(0, 0.6 * r, f"flight: 2π − φs\nin tc − ts = {gait.period - gait.stance_time:.2f} s",
                           ha="center", fontsize=9, color="tab:blue"))
    (ground,) = ax.plot([-1.3 * r, 1.3 * r], [-r * math.cos(gait.stance_angle / 2)] * 2, color="saddlebrown", lw=1)
    artists.append(ground)
    ax.annotate("", xy=(0.9 * r, -1.35 * r), xytext=(0.3 * r, -1.35 * r), arrowprops=dict(arrowstyle="->"))
    artists.append(ax.text(0.6 * r, -1.45 * r, "walking", ha="center", fontsize=9))
    ax.set_aspect("equal")
    ax.set_xlim(-1.5 * r, 1.5 * r)
    ax.set_ylim(-1.6 * r, 1.4 * r)
    ax.set_axis_off()
    ax.set_title("Leg trajectory (Buehler clock)")
    return artists
