"""Planning figures (§IV, Figs. 7–8): maps, plans, primitives, footprints, the heuristic, ARA*'s anytime curves."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib import colormaps
from matplotlib.colors import to_rgb
from matplotlib.patches import Polygon, Rectangle

from ..planning.lattice import (
    HEADING_ANGLES,
    HEADING_VECTORS,
    TURN_CONTROLLER,
    Footprint,
    LatticeParams,
    footprint_kernel,
)
from ..planning.maps import Map
from ..robot.terrain import TERRAINS
from .tracking import CONTROLLER_COLOURS

__all__ = [
    "map_image",
    "plot_map",
    "plot_plan",
    "plot_plans_compared",
    "CONTROLLER_LINESTYLES",
    "PLAN_COLOURS",
    "plot_segment_numbers",
    "terrain_colours",
    "plot_primitives",
    "plot_footprint_kernel",
    "plot_field",
    "plot_expanded",
    "plot_anytime",
]


#: Colours of terrains the simulator does not know (a user's own), in the order they appear in a map.
OWN_TERRAIN_COLOURS = ("#b2df8a", "#d8b365", "#cab2d6", "#fdbf6f", "#a6cee3", "#bababa", "#fb9a99")


def terrain_colours(terrains: Sequence[str]) -> dict[str, str]:
    """Colour of each terrain: the built-in terrains' legend colours (white carpet, yellow rocky…),
    then :data:`OWN_TERRAIN_COLOURS` for the others."""
    own = iter(OWN_TERRAIN_COLOURS * (1 + len(terrains) // len(OWN_TERRAIN_COLOURS)))
    return {t: TERRAINS[t].colour if t in TERRAINS else next(own) for t in terrains}


def map_image(m: Map, obstacle_colour: str = "black") -> np.ndarray:
    """``(ny, nx, 3)`` RGB image of a map in the paper's legend colours (row 0 at the bottom)."""
    colours = terrain_colours(m.terrains)
    palette = np.array([to_rgb(colours[t]) for t in m.terrains])
    image = palette[m.terrain]
    image[m.obstacle] = to_rgb(obstacle_colour)
    return image


def plot_map(ax, m: Map, *, obstacle_colour: str = "black", grid: bool = False) -> list:
    """Draw a map: obstacles black, terrains in their colours (Figs. 7–8 legends), axes in metres."""
    artists = [ax.imshow(map_image(m, obstacle_colour), origin="lower", extent=(0, m.width, 0, m.height),
                         interpolation="nearest")]
    colours = terrain_colours(m.terrains)
    for name in m.terrains:
        artists.append(ax.add_patch(Rectangle((0, 0), 0, 0, facecolor=colours[name], edgecolor="0.5",
                                              label=name)))
    if m.obstacle.any():
        artists.append(ax.add_patch(Rectangle((0, 0), 0, 0, facecolor=obstacle_colour, label="obstacle")))
    if grid:
        r = m.resolution
        ax.set_xticks(np.arange(0, m.width + r / 2, r), minor=True)
        ax.set_yticks(np.arange(0, m.height + r / 2, r), minor=True)
        ax.grid(which="minor", color="0.85", lw=0.3)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    return artists


#: How each controller's segments are drawn when a figure gives each plan one colour of its own
#: (:func:`plot_plan` with ``colour=``, :func:`plot_plans_compared`): the colour tells the plans
#: apart, the line style the controllers (a controller not named here: dotted).
CONTROLLER_LINESTYLES: dict[str, str] = {"fast": "-", "slow": "--"}
#: The plans' colours in :func:`plot_plans_compared`, in turn: none of them the controllers' red and
#: blue (:data:`rdkbook.plots.tracking.CONTROLLER_COLOURS`), which mean fast and slow elsewhere.
PLAN_COLOURS: tuple[str, ...] = ("tab:purple", "tab:orange", "tab:green", "tab:brown", "tab:pink")


def plot_plan(ax, plan, *, lw: float = 2.0, label: str | None = None, footprints: int = 0,
              footprint: Footprint | None = None, colours: dict | None = None, colour: str | None = None) -> list:
    """Draw a :class:`rdkbook.planning.planner.Plan`: each segment in its controller's colour (red fast,
    blue slow, as in Fig. 7, or ``colours``: ``{controller: colour}``), turns in place as dots,
    optionally some footprints along the way.

    ``colour``: one colour for the whole plan, to tell plans apart in one figure; its controllers are
    then told apart by line style (:data:`CONTROLLER_LINESTYLES`), each stretch of one controller drawn
    as one line (a dash pattern restarts on every line, and a plan's segments are often shorter than a
    dash).  Not with ``colours``.
    """
    if colour is not None and colours is not None:
        raise ValueError("give plot_plan either colour= (one for the plan, controllers by line style) or "
                         "colours= (one per controller), not both")
    colours = colours or CONTROLLER_COLOURS
    artists = []
    if not plan.found:
        return artists
    walked = [seg for seg in plan.segments if seg.controller != TURN_CONTROLLER]
    if colour is None:  # a line per segment, in its controller's colour
        for seg in walked:
            (line,) = ax.plot([seg.start[0], seg.end[0]], [seg.start[1], seg.end[1]], lw=lw, solid_capstyle="round",
                              color=colours.get(seg.controller, "k"), label=None if artists else label)
            artists.append(line)
    else:  # a line per stretch of one controller, so that its dashes run on across the (short) segments
        for controller, xs, ys in _stretches(walked):
            (line,) = ax.plot(xs, ys, lw=lw, solid_capstyle="round", color=colour,
                              ls=CONTROLLER_LINESTYLES.get(controller, ":"), label=None if artists else label)
            artists.append(line)
    turns = [seg.start for seg in plan.segments if seg.controller == TURN_CONTROLLER]
    if turns:
        xy = np.array(turns)
        artists.append(ax.scatter(xy[:, 0], xy[:, 1], s=10, color="k", zorder=3))
    if footprints and footprint is not None and not footprint.is_point:
        poses = plan.poses
        for pose in poses[np.linspace(0, len(poses) - 1, footprints).astype(int)]:
            patch = Polygon(footprint.corners(*pose), closed=True, fill=False, edgecolor="0.3", lw=0.6, ls="--")
            artists.append(ax.add_patch(patch))
    return artists


def _stretches(segments) -> list[tuple[str, list[float], list[float]]]:
    """Consecutive walked segments of one controller that join end to start, as ``(controller, xs, ys)``."""
    out: list[tuple[str, list[float], list[float]]] = []
    for seg in segments:
        last = out[-1] if out else None
        if last and last[0] == seg.controller and math.isclose(last[1][-1], seg.start[0], abs_tol=1e-9) \
                and math.isclose(last[2][-1], seg.start[1], abs_tol=1e-9):
            last[1].append(seg.end[0])
            last[2].append(seg.end[1])
        else:
            out.append((seg.controller, [seg.start[0], seg.end[0]], [seg.start[1], seg.end[1]]))
    return out


def plot_plans_compared(ax, plans: Mapping[str, object], *, lw: float = 2.0,
                        colours: Sequence[str] = PLAN_COLOURS) -> list:
    """Several plans on one map (``{label: Plan}``): each plan in a colour of its own (``colours``, in
    turn), each controller in its line style (:data:`CONTROLLER_LINESTYLES`), and a legend entry for
    every plan (its label) and for every controller they use (``"fast controller"``…).

    Plans often share stretches, so each is drawn on top of the one before and narrower (the last at
    ``lw``, each earlier one 2·lw wider): where two plans run together the earlier one shows on both
    sides of the later.  The map is not drawn (:func:`plot_map` first)."""
    artists = []
    used: dict[str, None] = {}
    n = len(plans)
    for k, ((label, plan), colour) in enumerate(zip(plans.items(), list(colours) * (1 + n // max(1, len(colours))))):
        artists += plot_plan(ax, plan, lw=lw * (1 + 2 * (n - 1 - k)), label=label, colour=colour)
        used.update(dict.fromkeys(s.controller for s in plan.segments if s.controller != TURN_CONTROLLER))
    for controller in used:
        artists += ax.plot([], [], color="0.3", lw=lw, ls=CONTROLLER_LINESTYLES.get(controller, ":"),
                           label=f"{controller} controller")
    return artists


def plot_segment_numbers(ax, plan, *, fontsize: float = 7.0) -> list:
    """Number a plan's segments, 1-based in the order of ``plan.segments`` (the numbering of
    ``rdkbook plan``'s table and of its ``--json`` list).

    Consecutive straight segments on one line with one controller form a leg, labelled once at
    its middle with the range of its numbers (``"5–12"``); turns in place are not labelled.
    """
    legs: list[list[int]] = []
    for i, seg in enumerate(plan.segments):
        if seg.controller == TURN_CONTROLLER:
            continue
        if legs:
            last = plan.segments[legs[-1][-1]]
            if (legs[-1][-1] == i - 1 and last.controller == seg.controller
                    and math.isclose(last.end[2], seg.start[2]) and math.isclose(seg.start[2], seg.end[2])):
                legs[-1].append(i)
                continue
        legs.append([i])
    artists = []
    for n, leg in enumerate(legs):
        a, b = plan.segments[leg[0]], plan.segments[leg[-1]]
        x, y = (a.start[0] + b.end[0]) / 2, (a.start[1] + b.end[1]) / 2
        theta = a.start[2]
        side = 1 if n % 2 == 0 else -1  # alternate sides of the path so neighbouring labels do not collide
        offset = (-8 * side * math.sin(theta), 8 * side * math.cos(theta))
        text = str(leg[0] + 1) if len(leg) == 1 else f"{leg[0] + 1}–{leg[-1] + 1}"
        artists.append(ax.annotate(text, (x, y), xytext=offset, textcoords="offset points", fontsize=fontsize,
                                   ha="center", va="center", color="k",
                                   bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="0.6", lw=0.5, alpha=0.85)))
    return artists


def plot_primitives(ax, params: LatticeParams = LatticeParams(), headings: Sequence[int] = range(16)) -> list:
    """The motion primitives from one cell, in cells: straight segments of each length along every
    heading (its direction vector), and the turns in place to the neighbouring headings."""
    artists = []
    cmap = colormaps["twilight"]
    for k in headings:
        dx, dy = HEADING_VECTORS[k]
        colour = cmap(k / 16)
        for m in params.steps:
            (line,) = ax.plot([0, m * dx], [0, m * dy], "-", color=colour, lw=1.2)
            artists.append(line)
            artists.append(ax.scatter([m * dx], [m * dy], s=12, color=colour, zorder=3))
        artists.append(ax.annotate(f"{math.degrees(HEADING_ANGLES[k]):.1f}°",
                                   (params.steps[-1] * dx * 1.08, params.steps[-1] * dy * 1.08),
                                   fontsize=9, ha="center", va="center"))
    theta = np.linspace(0, 2 * math.pi, 200)
    (circle,) = ax.plot(0.6 * np.cos(theta), 0.6 * np.sin(theta), "k:", lw=0.8, label="turns in place (±1 heading)")
    artists.append(circle)
    reach = params.steps[-1] * 2 + 1
    ax.set_xticks(range(-reach, reach + 1))
    ax.set_yticks(range(-reach, reach + 1))
    ax.grid(color="0.9", lw=0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("Δcol [cells]")
    ax.set_ylabel("Δrow [cells]")
    return artists


def plot_footprint_kernel(ax, footprint: Footprint, angle: float, resolution: float) -> list:
    """The cells a footprint overlaps at ``angle`` (:func:`rdkbook.planning.lattice.footprint_kernel`) and
    its outline, centred on cell (0, 0)."""
    kernel = footprint_kernel(footprint, angle, resolution)
    radius = kernel.shape[0] // 2
    edge = (radius + 0.5) * resolution
    artists = [ax.imshow(np.where(kernel, 1.0, np.nan), origin="lower", extent=(-edge, edge, -edge, edge),
                         cmap="Oranges", vmin=0, vmax=1.5, interpolation="nearest")]
    artists.append(ax.add_patch(Polygon(footprint.corners(0.0, 0.0, angle), closed=True, fill=False,
                                        edgecolor="k", lw=1.2)))
    ticks = (np.arange(-radius, radius + 2) - 0.5) * resolution
    ax.set_xticks(ticks, minor=True)
    ax.set_yticks(ticks, minor=True)
    ax.grid(which="minor", color="0.8", lw=0.4)
    ax.tick_params(which="minor", length=0)
    ax.set_aspect("equal")
    ax.set_title(f"{math.degrees(angle):.1f}°: {int(kernel.sum())} cells", fontsize=9)
    return artists


def plot_field(ax, grid: np.ndarray, m: Map, *, cmap: str = "viridis", colorbar: bool = True,
               label: str = "h [s]", contours: int = 12, vmin: float | None = None, vmax: float | None = None,
               obstacle_shade: float = 0.0) -> list:
    """A per-cell field — the 2-D heuristic, a clearance, σ_loc — as an image with ``contours``
    contours (0: none) between ``vmin`` and ``vmax``; infinite cells blank, obstacles in the grey
    ``obstacle_shade`` (0 black)."""
    shown = np.where(np.isfinite(grid), grid, np.nan)
    artists = [ax.imshow(np.where(m.obstacle[..., None], obstacle_shade, np.nan).repeat(3, axis=2), origin="lower",
                         extent=(0, m.width, 0, m.height), interpolation="nearest")]
    image = ax.imshow(shown, origin="lower", extent=(0, m.width, 0, m.height), cmap=cmap, vmin=vmin, vmax=vmax,
                      interpolation="nearest")
    artists.append(image)
    if contours:
        centres_x = (np.arange(grid.shape[1]) + 0.5) * m.resolution
        centres_y = (np.arange(grid.shape[0]) + 0.5) * m.resolution
        artists.append(ax.contour(centres_x, centres_y, shown, levels=contours, colors="w", linewidths=0.4))
    if colorbar:
        artists.append(ax.figure.colorbar(image, ax=ax, label=label, shrink=0.8))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    return artists


def plot_expanded(ax, m: Map, states: Sequence[int], *, cmap: str = "magma_r") -> list:
    """How many headings ARA* expanded in each cell (``states`` are lattice state ids), with a colourbar.

    Returns the artists drawn (the colourbar last).
    """
    ny, nx = m.shape
    counts = np.bincount(np.asarray(states, dtype=np.int64) % (ny * nx), minlength=ny * nx).reshape(ny, nx)
    artists = plot_map(ax, m)
    image = ax.imshow(np.where(counts > 0, counts, np.nan), origin="lower", extent=(0, m.width, 0, m.height),
                      cmap=cmap, vmin=0, vmax=16, interpolation="nearest", alpha=0.85)
    artists.append(image)
    artists.append(ax.figure.colorbar(image, ax=ax, shrink=0.85, label="headings expanded (of 16)"))
    return artists


def plot_anytime(ax, solutions, *, x: str = "expansions", optimum: float | None = None, label: str = "ARA*",
                 colour: str = "tab:blue") -> list:
    """ARA*'s anytime curve: each solution's cost (solid) and its proven lower bound cost / ε'
    (dashed) against expansions or seconds (``x="elapsed"``)."""
    xs = [getattr(s, x) for s in solutions]
    costs = [s.cost for s in solutions]
    lower = [s.cost / s.bound for s in solutions]
    artists = ax.step(xs, costs, where="post", color=colour, marker="o", label=f"{label}: cost")
    artists += ax.step(xs, lower, where="post", color=colour, ls="--", marker=".", label=f"{label}: cost / ε'")
    span = (max(xs) - min(xs)) or 1.0
    last_x = None
    for i, (s, xv) in enumerate(zip(solutions, xs)):
        # label the solutions that have room (always the last)
        if last_x is None or xv - last_x > 0.06 * span or i == len(solutions) - 1:
            artists.append(ax.annotate(f"ε={s.eps:g}\nε'={s.bound:.2f}", (xv, s.cost), textcoords="offset points",
                                       xytext=(4, 6), fontsize=9))
            last_x = xv
    if optimum is not None:
        artists.append(ax.axhline(optimum, color="k", lw=0.8, ls=":", label="optimum"))
    ax.set_xlabel({"expansions": "states expanded (cumulative)", "elapsed": "planning time [s]"}.get(x, x))
    ax.set_ylabel("cost J (eq. 9)")
    return artists
