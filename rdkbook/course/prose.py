"""Paragraphs the notebooks render from computed numbers (§V-B, §V-C, §IV-C).

A notebook's prose may state only numbers its code produced.  The longer paragraphs are built here,
from the example, its plans and the planner's own functions, so that a notebook cell stays a few
lines that call them and the wording is tested once:

- :func:`describe_map`: an example's map, its start and goal, and the openings of its wall (notebook 06);
- :func:`describe_plans`: the distinct plans of a μ sweep, each with the opening it takes (notebook 06);
- :func:`describe_free_turns`: what the paper's free turns (§IV-C) change, and what their turns would
  cost the controller (notebooks 06 and 07).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..execution.results import ExamplePlans
from ..planning.examples import Example, corner_turning_time, crossing, slow_length, turning_time, walking_time
from ..planning.lattice import TURN_CONTROLLER
from ..planning.planner import Plan
from .story import opening_of, openings, smallest_clearance

__all__ = ["corners", "describe_map", "describe_plans", "describe_free_turns"]


def corners(plan: Plan) -> int:
    """How many turns in place ``plan`` makes (its corners, or the paper's free turns)."""
    return sum(s.controller == TURN_CONTROLLER for s in plan.segments)


def _rock_across(example: Example, y0: float, y1: float) -> float:
    """Metres of the roughest terrain a horizontal line through the middle of ``(y0, y1)`` crosses."""
    m = example.world
    if len(m.terrains) < 2:
        return 0.0
    row = m.cell(0.0, (y0 + y1) / 2)[0]
    return float(np.count_nonzero(m.terrain[row] == len(m.terrains) - 1) * m.resolution)


def describe_map(example: Example) -> str:
    """Markdown: ``example``'s description, start and goal, and every opening of its wall, bottom
    first (:func:`rdkbook.course.story.openings`) — its width, the room either side of the centred
    robot and the metres of the roughest terrain across its middle."""
    (x0, x1), width = example.wall, example.footprint.width
    s, g = example.start, example.goal
    lines = [f"{example.description}.", "",
             f"Start ({s[0]:.3f}, {s[1]:.3f}) m heading {math.degrees(s[2]):.1f}°, goal ({g[0]:.3f}, {g[1]:.3f}) m "
             f"heading {math.degrees(g[2]):.1f}°. The wall spans x = {x0:.2f}–{x1:.2f} m; its openings, bottom to top "
             "(where the whole width of the wall is free):"]
    terrain = example.world.terrains[-1]
    for k, (y0, y1) in enumerate(openings(example), start=1):
        lines.append(f"- **opening {k}**: y = {y0:.2f}–{y1:.2f} m, {y1 - y0:.2f} m wide "
                     f"({100 * (y1 - y0 - width) / 2:.1f} cm either side of the centred robot), "
                     f"{_rock_across(example, y0, y1):.2f} m of {terrain} terrain across its middle")
    return "\n".join(lines)


def _route(plan: Plan, example: Example) -> str:
    k = opening_of(plan, example)
    if k is None:
        return "no opening of the wall"
    y0, y1 = openings(example)[k - 1]
    return f"opening {k} (y = {y0:.2f}–{y1:.2f} m)"


def describe_plans(plans: ExamplePlans) -> str:
    """Markdown: one line per distinct plan of the sweep (numbered as in its table), with the opening
    it takes, its P and time, its corners and the time it turns in place, its metres on the slow
    controller and its smallest clearance; then where the safest plan crosses the middle of the
    wall, and how many openings the plans use."""
    example = plans.example
    lines = []
    for k, (mu, q) in enumerate(zip(plans.mus, plans.plans), start=1):
        lines.append(f"{k}. from μ = {mu:.3g}: through **{_route(q, example)}**, P = {q.p_success:.3f}, "
                     f"{q.time:.2f} s ({corners(q)} corners, {turning_time(q):.2f} s of it turning in place), slow for "
                     f"{slow_length(q):.2f} m, smallest clearance {100 * smallest_clearance(q):.1f} cm")
    safest, x = plans.plans[-1], sum(example.wall) / 2
    k, y = opening_of(safest, example), crossing(safest, x)
    if k is not None and y is not None:
        (y0, y1), half = openings(example)[k - 1], example.footprint.width / 2
        lines.append(f"\nThe safest plan crosses the middle of the wall (x = {x:.3f} m) at y = {y:.3f} m, in the "
                     f"opening from {y0:.2f} to {y1:.2f} m: the {2 * half:.2f} m wide robot leaves "
                     f"{100 * (y - half - y0):.1f} cm below it and {100 * (y1 - y - half):.1f} cm above.")
    used = {opening_of(q, example) for q in plans.plans} - {None}
    lines.append(f"\n{len(plans.plans)} distinct plans through {len(used)} of the wall's "
                 f"{len(openings(example))} openings.")
    return "\n".join(lines)


def _span(values, digits: int = 1) -> str:
    lo, hi = f"{min(values):.{digits}f}", f"{max(values):.{digits}f}"
    return lo if lo == hi else f"{lo}–{hi}"


def describe_free_turns(free: ExamplePlans, charged: ExamplePlans, where: Callable[[Plan], object],
                        passage: str = "opening") -> str:
    """Markdown: what planning with the paper's free turns changes, against corners charged.

    ``where(plan)`` names the opening (or gap) a plan takes.  The paragraph counts the distinct plans
    and the openings they use, the turns each makes, and their times three ways: the walking the
    free-turn planner weighs, every free turn through its whole angle at the turn-in-place rate (the
    table's ``turning_s``), and what the controller would spend turning in place at the plan's corners
    (:func:`rdkbook.planning.examples.corner_turning_time`), which the executions of notebook 08's
    solutions bear out.
    """
    params = charged.example.params
    walking = [walking_time(q) for q in free.plans]
    whole = [turning_time(q) for q in free.plans]
    actual = [corner_turning_time(q, params) for q in free.plans]
    by_time = [walking_time(q) + corner_turning_time(q, params) for q in free.plans]
    grows = all(b >= a for a, b in zip(by_time, by_time[1:]))
    return (
        f"With free turns the sweep finds **{len(free.plans)}** distinct plans (corners charged: {len(charged.plans)}), "
        f"through {len({where(q) for q in free.plans})} {passage}(s) (charged: {len({where(q) for q in charged.plans})}). "
        f"They turn {_span([corners(q) for q in free.plans], 0)} times each, against "
        f"{_span([corners(q) for q in charged.plans], 0)} corners when corners are charged: when turns are free, a "
        "lateral jog that buys a little clearance costs nothing, so the plans zig-zag. The planner weighs only their "
        f"walking, {_span(walking)} s. Counting every free turn through its whole angle at the turn-in-place rate "
        f"({params.turn_rate:.2f} rad/s) adds {_span(whole)} s (`turning_s`), but that overstates what the robot "
        "spends: the controller turns in place only while its heading error exceeds θ_max and takes the rest of a "
        f"turn while walking, so at these plans' corners it would turn in place for {_span(actual)} s. Walked and "
        f"turned that way, the plans' times {'still grow' if grows else 'no longer grow'} with their P."
    )
