"""Figs. 7–9 of the paper and the validation figures (§V): plans per μ, executed runs, calibration."""

from __future__ import annotations

import numpy as np

from .planning import plot_map, plot_plan

__all__ = ["plan_label", "plot_plans_panel", "plot_time_probability", "plot_executions", "plot_calibration",
           "plot_pareto"]

RUN_STYLES = (("tab:red", "-"), ("tab:blue", "--"), ("tab:green", ":"))


def plan_label(number: int, plan, turning: float | None = None) -> str:
    """``"(n) P = 0.78, t = 9.3 s"`` — with ``(+x s turning)`` when given."""
    text = f"({number}) P = {plan.p_success:.2f}, t = {plan.time:.1f} s"
    if turning:
        text = f"({number}) P = {plan.p_success:.2f}, t = {plan.time - turning:.1f} s walking + {turning:.1f} s turning"
    return text


def plot_plans_panel(ax, world, plans, *, numbers=None, title: str | None = None, footprint=None, lw: float = 1.8,
                     legend: bool = False, turning=None):
    """One map with one or more plans drawn on it (Fig. 7 / Fig. 9 panels).

    ``numbers`` labels the plans (default 1, 2, …); ``turning`` optionally gives each plan's
    turning time for the label.  Returns the artists drawn.
    """
    artists = plot_map(ax, world)
    numbers = numbers or list(range(1, len(plans) + 1))
    labels = []
    for k, (n, plan) in enumerate(zip(numbers, plans)):
        artists += plot_plan(ax, plan, lw=lw, footprint=footprint, footprints=0)
        mid = plan.segments[len(plan.segments) // 2].end if plan.segments else None
        if mid is not None and 1 < len(plans) <= 4:  # more labels than that pile up
            artists.append(ax.text(mid[0], mid[1] + 0.06, f"({n})", fontsize=8, ha="center", weight="bold"))
        labels.append(plan_label(n, plan, None if turning is None else turning[k]))
    if title:
        ax.set_title(title, fontsize=9)
    elif len(plans) == 1:
        ax.set_title(labels[0], fontsize=9)
    if legend:
        ax.plot([], [], color="tab:red", label="fast controller")
        ax.plot([], [], color="tab:blue", label="slow controller")
        ax.legend(fontsize=7, loc="upper right", framealpha=0.9)
    return artists


def plot_time_probability(ax, plans, *, numbers=None, color="tab:purple", time=None, xlabel="planned time [s]"):
    """Probability of success against time of each plan (Fig. 8, right).

    ``time`` maps a plan to the time to plot (default ``Plan.time``, turns included); for plans made
    with free turns pass :func:`rdkbook.examples.walking_time`, the ``t`` their cost charged.
    """
    t = [p.time if time is None else time(p) for p in plans]
    p = [p.p_success for p in plans]
    artists = [ax.plot(t, p, "o-", color=color)[0]]
    for n, (ti, pi) in enumerate(zip(t, p), start=1):
        artists.append(ax.annotate(str(numbers[n - 1] if numbers else n), (ti, pi), textcoords="offset points",
                                   xytext=(4, -10), fontsize=8))
    ax.set_xlabel(xlabel)
    ax.set_ylabel("P(success) (eq. 7)")
    ax.set_ylim(-0.02, 1.05)
    ax.grid(alpha=0.3)
    return artists


def plot_executions(ax, world, runs_by_plan, *, labels=None, lw: float = 1.0):
    """Executed trajectories of several plans overlaid on the map (Fig. 9, panel 4).

    ``runs_by_plan`` is a list (one entry per plan) of lists of :class:`rdkbook.vehicle.Trajectory`;
    plan 1 is drawn solid red, plan 2 dashed blue, plan 3 dotted green, as in the paper.
    """
    artists = plot_map(ax, world)
    for k, trajectories in enumerate(runs_by_plan):
        colour, style = RUN_STYLES[k % len(RUN_STYLES)]
        for j, traj in enumerate(trajectories):
            label = (labels[k] if labels else f"plan ({k + 1})") if j == 0 else None
            artists.append(ax.plot(traj.x, traj.y, color=colour, ls=style, lw=lw, label=label)[0])
    ax.legend(fontsize=7, loc="upper right", framealpha=0.9)
    return artists


def plot_calibration(ax, summary, *, label: str | None = None, color="tab:blue"):
    """Predicted probability of success against the executed success rate, with exact 95 % intervals.

    ``summary`` is :func:`rdkbook.results.study_summary`'s table.
    """
    x = summary["predicted_p"].to_numpy()
    y = summary["success_rate"].to_numpy()
    err = np.vstack([y - summary["success_low"].to_numpy(), summary["success_high"].to_numpy() - y])
    artists = [ax.errorbar(x, y, yerr=err, fmt="o", color=color, capsize=3, label=label)]
    for k, (plan, xi, yi) in enumerate(zip(summary.index, x, y)):
        offset = (5, 3) if k % 2 == 0 else (-18, -11)  # alternate sides so neighbours do not overlap
        artists.append(ax.annotate(f"({plan})", (xi, yi), textcoords="offset points", xytext=offset, fontsize=8,
                                   color=color))
    artists.append(ax.plot([0, 1], [0, 1], "k--", lw=0.8)[0])
    ax.set_xlim(-0.03, 1.08)
    ax.set_ylim(-0.03, 1.08)
    ax.set_aspect("equal")
    ax.set_xlabel("planner's P(success) = ∏ P(S̃_i)  (eq. 7)")
    ax.set_ylabel("executed success rate")
    ax.grid(alpha=0.3)
    return artists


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
