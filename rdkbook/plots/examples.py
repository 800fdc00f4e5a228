"""Figs. 7–9 of the paper and the validation figures (§V): plans per μ, executed runs, calibration."""

from __future__ import annotations

import numpy as np
from matplotlib.collections import LineCollection

from .planning import plot_map, plot_plan
from .robot import draw_robot

__all__ = ["plan_label", "plot_plans_panel", "plot_time_probability", "plot_executions", "plot_calibration",
           "plot_pareto", "plot_validated_front", "plot_contacts", "place_label"]

RUN_STYLES = (("tab:red", "-"), ("tab:blue", "--"), ("tab:green", ":"))


def plan_label(number: int, plan, turning: float | None = None) -> str:
    """``"(n) P = 0.78, t = 9.3 s"`` — with ``(+x s turning)`` when given."""
    text = f"({number}) P = {plan.p_success:.2f}, t = {plan.time:.1f} s"
    if turning:
        text = f"({number}) P = {plan.p_success:.2f}, t = {plan.time - turning:.1f} s walking + {turning:.1f} s turning"
    return text


def plot_plans_panel(ax, world, plans, *, numbers=None, title: str | None = None, footprint=None, lw: float = 1.8,
                     legend: bool | str = False, turning=None, halo: bool = True):
    """One map with one or more plans drawn on it (Fig. 7 / Fig. 8 / Fig. 9 panels).

    ``numbers`` labels the plans (default 1, 2, …); with more than one plan each is numbered where
    it is half-way, the numbers placed clear of each other (:func:`place_label`). ``turning``
    optionally gives each plan's turning time for the label. ``halo`` draws each plan over a dark
    line so that the slow controller's blue stays visible on dark terrain (cyan, green). ``legend``
    True puts the legend in the map's upper right corner, ``"below"`` under the axes, outside the
    map, where it hides nothing (for maps whose plans fill the map). Returns the artists drawn.
    """
    artists = plot_map(ax, world)
    numbers = numbers or list(range(1, len(plans) + 1))
    labels = []
    for plan in plans:
        if halo and plan.segments:
            poses = np.asarray(plan.poses)
            artists.append(ax.plot(poses[:, 0], poses[:, 1], color="0.1", lw=lw + 2.2, solid_joinstyle="round",
                                   solid_capstyle="round", zorder=1.9)[0])
    for k, (n, plan) in enumerate(zip(numbers, plans)):
        artists += plot_plan(ax, plan, lw=lw, footprint=footprint, footprints=0)
        labels.append(plan_label(n, plan, None if turning is None else turning[k]))
    if len(plans) > 1:
        placer = _LabelPlacer(ax)
        for n, plan in zip(numbers, plans):
            if plan.segments:
                mid = plan.segments[len(plan.segments) // 2].end
                artists.append(placer.place(f"({n})", (mid[0], mid[1]), weight="bold",
                                            bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.8)))
    if title:
        ax.set_title(title, fontsize=9)
    elif len(plans) == 1:
        ax.set_title(labels[0], fontsize=9)
    if legend:
        ax.plot([], [], color="tab:red", label="fast controller")
        ax.plot([], [], color="tab:blue", label="slow controller")
        if legend == "below":  # outside the map, where it can hide no plan and no label
            ax.legend(fontsize=9, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=4, framealpha=0.9)
        else:
            ax.legend(fontsize=9, loc="upper right", framealpha=0.9)
    return artists


def plot_time_probability(ax, plans, *, numbers=None, color="tab:purple", time=None, xlabel="planned time [s]"):
    """Probability of success against time of each plan (Fig. 8, right).

    ``time`` maps a plan to the time to plot (default ``Plan.time``, turns included); for plans made
    with free turns pass :func:`rdkbook.planning.examples.walking_time`, the ``t`` their cost charged.
    """
    t = [p.time if time is None else time(p) for p in plans]
    p = [p.p_success for p in plans]
    artists = [ax.plot(t, p, "o-", color=color)[0]]
    for n, (ti, pi) in enumerate(zip(t, p), start=1):
        artists.append(ax.annotate(str(numbers[n - 1] if numbers else n), (ti, pi), textcoords="offset points",
                                   xytext=(4, -10), fontsize=9))
    ax.set_xlabel(xlabel)
    ax.set_ylabel("P(success) (eq. 7)")
    ax.set_ylim(-0.02, 1.05)
    ax.grid(alpha=0.3)
    return artists


def plot_executions(ax, world, runs_by_plan, *, labels=None, lw: float = 1.0, collided=None):
    """Executed trajectories of several plans overlaid on the map (Fig. 9, panel 4).

    ``runs_by_plan`` is a list (one entry per plan) of lists of :class:`rdkbook.robot.vehicle.Trajectory`;
    plan 1 is drawn solid red, plan 2 dashed blue, plan 3 dotted green, as in the paper.
    ``collided``, of the same shape, says which runs touched an obstacle: a black × marks where
    each of them stopped.
    """
    artists = plot_map(ax, world)
    touched = []
    for k, trajectories in enumerate(runs_by_plan):
        colour, style = RUN_STYLES[k % len(RUN_STYLES)]
        for j, traj in enumerate(trajectories):
            label = (labels[k] if labels else f"plan ({k + 1})") if j == 0 else None
            artists.append(ax.plot(traj.x, traj.y, color=colour, ls=style, lw=lw, label=label)[0])
            if collided is not None and collided[k][j]:
                touched.append((traj.x[-1], traj.y[-1]))
    if touched:
        xs, ys = zip(*touched)
        artists.append(ax.plot(xs, ys, "kx", ms=10, mew=2.5, ls="none", zorder=6,
                               label=f"touched an obstacle ({len(touched)})")[0])
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3, fontsize=9, framealpha=0.9)
    return artists


def plot_calibration(ax, summary, *, label: str | None = None, color="tab:blue", marker: str = "o",
                     annotate=True, label_format: str = "({})"):
    """Predicted probability of success against the executed success rate, with exact 95 % intervals.

    ``summary`` is :func:`rdkbook.execution.results.study_summary`'s table (or
    :meth:`rdkbook.execution.validation.Validation.pieces_frame`).  ``annotate``: label every point (True),
    none (False) or those where a boolean sequence is true, with ``label_format`` of its index.
    """
    x = summary["predicted_p"].to_numpy()
    y = summary["success_rate"].to_numpy()
    err = np.vstack([y - summary["success_low"].to_numpy(), summary["success_high"].to_numpy() - y])
    artists = [ax.errorbar(x, y, yerr=err, fmt=marker, color=color, capsize=3, label=label)]
    artists.append(ax.plot([0, 1], [0, 1], "k--", lw=0.8)[0])
    ax.set_xlim(-0.03, 1.08)
    ax.set_ylim(-0.03, 1.08)
    ax.set_aspect("equal")
    ax.set_xlabel("planner's P(success) = ∏ P(S̃_i)  (eq. 7)")
    ax.set_ylabel("executed success rate")
    ax.grid(alpha=0.3)
    which = np.broadcast_to(np.asarray(annotate, dtype=bool), x.shape)
    placer = _LabelPlacer(ax) if which.any() else None
    for plan, xi, yi, on in zip(summary.index, x, y, which):
        if on:
            artists.append(placer.place(label_format.format(plan), (xi, yi), color=color))
    return artists


LABEL_OFFSETS = ((6, 4), (6, -14), (-26, 4), (-26, -14), (8, -5), (-30, -5), (-10, 9), (-10, -20),
                 (16, 12), (16, -24), (-36, 12), (-36, -24), (24, -5), (-46, -5), (-10, 22), (-10, -34))
"""Where :func:`place_label` tries a label, in points from its anchor, nearest first."""


class _LabelPlacer:
    """Places labels on ``ax`` one after another, each clear of the others (:func:`place_label`).

    What a label must avoid -- every text of the axes, the data points' markers, the error bars, in
    display coordinates -- is measured once, when the placer is made, as an ``(n, 4)`` array of
    boxes ``(x0, y0, x1, y1)``; each label placed is added to it.  Placing several labels with one
    placer is the same as calling :func:`place_label` for each in turn (nothing but the labels is
    drawn in between; ``tests/plots/test_plots.py`` compares the two), without re-measuring every
    text of the axes for every label.
    """

    def __init__(self, ax):
        from matplotlib.text import Text

        self.ax, fig = ax, ax.figure
        self.renderer = renderer = fig.canvas.get_renderer()
        ax.apply_aspect()
        self._text_extent = Text.get_window_extent
        boxes = [self._box(t) for t in ax.texts if t.get_visible() and t.get_text()]
        for line in ax.lines:  # the markers of the data points (the errorbars' dots)
            if line.get_marker() in (None, "None", "", " "):
                continue
            r = line.get_markersize() * fig.dpi / 72 / 2 + 1
            points = line.get_transform().transform(line.get_xydata())
            boxes += list(np.column_stack([points - r, points + r]))
        for collection in ax.collections:  # the error bars
            if isinstance(collection, LineCollection):
                for segment in collection.get_segments():
                    if len(segment):
                        points = collection.get_transform().transform(segment)
                        boxes.append(np.concatenate([points.min(axis=0) - 1, points.max(axis=0) + 1]))
        self.boxes = np.array(boxes, dtype=float).reshape(-1, 4)
        self.frame = ax.get_window_extent(renderer)

    def _box(self, t) -> np.ndarray:
        """A text's box ``(x0, y0, x1, y1)``: the text alone (an annotation's own extent includes its
        leader line)."""
        if hasattr(t, "update_positions"):
            t.update_positions(self.renderer)
        return self._text_extent(t, self.renderer).extents

    def _score(self, box: np.ndarray, pad: float = 1.0) -> int:
        """How many boxes ``box`` overlaps (closer than ``pad`` pixels), plus one if it leaves the axes."""
        o, (x0, y0, x1, y1), f = self.boxes, box, self.frame
        overlaps = (x0 < o[:, 2] + pad) & (o[:, 0] < x1 + pad) & (y0 < o[:, 3] + pad) & (o[:, 1] < y1 + pad)
        inside = f.x0 <= x0 and x1 <= f.x1 and f.y0 <= y0 and y1 <= f.y1
        return int(np.count_nonzero(overlaps)) + (0 if inside else 1)

    def place(self, text: str, xy, *, fontsize: float = 9, **style):
        best, best_score, best_box = None, None, None
        for offset in LABEL_OFFSETS:
            leader = dict(arrowstyle="-", lw=0.6, color=style.get("color", "black"), shrinkA=0, shrinkB=4)
            label = self.ax.annotate(text, xy, textcoords="offset points", xytext=offset, fontsize=fontsize,
                                     arrowprops=leader if abs(offset[0]) + abs(offset[1]) > 24 else None, **style)
            box = self._box(label)
            score = self._score(box)
            if score == 0:
                if best is not None:
                    best.remove()
                best, best_box = label, box
                break
            if best_score is None or score < best_score:
                if best is not None:
                    best.remove()
                best, best_score, best_box = label, score, box
            else:
                label.remove()
        self.boxes = np.vstack([self.boxes, best_box])
        return best


def place_label(ax, text: str, xy, *, fontsize: float = 9, **style):
    """Annotate ``xy`` with ``text`` where it overlaps no other text of the axes, if there is a place.

    Tries the offsets of :data:`LABEL_OFFSETS` in turn and keeps the first whose bounding box, on the
    axes as they are now (limits and aspect set), is clear of every text already on the axes, of the
    data points' markers and of the error bars, and inside the axes; if none is, the one that overlaps
    least. Labels placed far from their point get a thin leader line. Returns the annotation.
    """
    return _LabelPlacer(ax).place(text, xy, fontsize=fontsize, **style)


def plot_pareto(ax, sweep_results, distinct=None, *, label: str | None = None, color="tab:orange"):
    """The time–safety front of a μ sweep: every plan's (time, P), the distinct ones joined."""
    found = [p for _, p in sweep_results if p.found]
    artists = [ax.scatter([p.time for p in found], [p.p_success for p in found], s=10, color=color, alpha=0.4)]
    if distinct:
        artists.append(ax.plot([p.time for p in distinct], [p.p_success for p in distinct], "o-", color=color,
                               label=label)[0])
    ax.set_xlabel("planned time [s]")
    ax.set_ylabel("P(success)")
    ax.set_ylim(-0.02, 1.05)
    ax.grid(alpha=0.3)
    return artists


def plot_validated_front(ax, plans, frame, *, color="tab:blue", runs: int | None = None):
    """The time–safety front of a sweep (:func:`plot_pareto`) with its validated plans as executed.

    ``plans`` is an :class:`rdkbook.execution.results.ExamplePlans`; ``frame`` its validation frame
    (:meth:`rdkbook.execution.validation.Validation.frame`).  Each validated plan is a square at its
    executed success rate (with its 95 % interval) against the mean time of its successful runs,
    joined to its planned point by a dashed line and labelled.  Returns the artists drawn."""
    artists = plot_pareto(ax, plans.sweep, list(plans.plans), label="planned: distinct plans", color=color)
    err = np.vstack([frame.success_rate - frame.success_low, frame.success_high - frame.success_rate])
    label = "executed (95 %)" if runs is None else f"executed ({runs} runs, 95 %)"
    artists.append(ax.errorbar(frame.executed_time_s, frame.success_rate, yerr=err, fmt="s", mfc="white", color="k",
                               capsize=3, label=label))
    for k, (name, row) in enumerate(frame.iterrows()):
        artists += ax.plot([row.predicted_time_s, row.executed_time_s], [row.predicted_p, row.success_rate],
                           color="0.5", lw=0.8, ls="--")
        artists.append(ax.annotate(name, (row.executed_time_s, row.success_rate), textcoords="offset points",
                                   xytext=(6, 5 if k % 2 == 0 else -13), fontsize=9))
    ax.set_xlabel("time [s]: planned (dots, line) and executed (squares)")
    ax.legend(fontsize=9, loc="lower right")
    return artists


def plot_contacts(ax, plans, runs, *, plans_shown: int = 3, per_plan: int = 12):
    """Where failed runs touched: the ``plans_shown`` plans of a sweep that lost the most runs, each
    drawn with the robot's centre at contact for its first ``per_plan`` failed runs (and the robot
    at the first), on the example's world.

    ``plans`` is an :class:`rdkbook.execution.results.ExamplePlans`, ``runs`` its execution study
    (:func:`rdkbook.execution.results.execution_study`: ``plan``, ``collided``, ``end_x_m``,
    ``end_y_m``, ``end_theta_rad``).  Returns the artists drawn."""
    artists = plot_map(ax, plans.example.world)
    failures = runs.groupby("plan").collided.sum()
    riskiest = sorted(int(p) for p in failures[failures > 0].sort_values(ascending=False).index[:plans_shown])
    for plan, colour in zip(riskiest, ("tab:purple", "tab:cyan", "tab:orange")):
        artists += plot_plan(ax, plans.plans[plan - 1], lw=0.8)
        failed = runs[(runs.plan == plan) & runs.collided.astype(bool)].head(per_plan)
        poses = failed[["end_x_m", "end_y_m", "end_theta_rad"]].to_numpy().reshape(-1, 3)
        artists.append(ax.scatter(poses[:, 0], poses[:, 1], s=14, color=colour, zorder=4,
                                  label=f"plan ({plan}): robot centre at contact"))
        if len(poses):
            artists += draw_robot(ax, tuple(poses[0]), color=colour, alpha=0.7)
    if riskiest:
        ax.legend(fontsize=9, loc="upper right", framealpha=0.9)
    return artists
