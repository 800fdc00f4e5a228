"""Paragraphs the notebooks render from computed numbers (§V-B, §V-C, §IV-C).

A notebook's prose may state only numbers its code produced.  The longer paragraphs are built here,
from the example, its plans and the planner's own functions, so that a notebook cell stays a few
lines that call them and the wording is tested once:

- :func:`describe_map`: an example's map, its start and goal, and the openings of its wall (notebook 06);
- :func:`describe_plans`: the distinct plans of a μ sweep, each with the opening it takes (notebook 06);
- :func:`describe_free_turns`: what the paper's free turns (§IV-C) change, and what their turns would
  cost the controller (notebooks 06 and 07);
- :func:`describe_risk_levels`: Example 3's high-, medium- and low-risk plans beside the paper's words
  (Fig. 9, notebook 08);
- :func:`describe_corner_sides`, :func:`describe_approximations`: notebook 04's corners and its checks
  of eqs. 5–8;
- :func:`describe_graded_terrains`: notebook 07's four graded terrains.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..execution.results import ExamplePlans
from ..execution.validation import rough_length
from ..planning.examples import Example, corner_turning_time, crossing, slow_length, turning_time, walking_time
from ..planning.lattice import TURN_CONTROLLER
from ..planning.planner import Plan
from .story import opening_of, openings, smallest_clearance

__all__ = ["corners", "describe_map", "describe_plans", "describe_free_turns", "FIG9_WORDS_SHORT",
           "describe_risk_levels", "describe_corner_sides", "describe_approximations", "describe_graded_terrains"]

#: The paper's words for its three plans of Fig. 9 (§V-D), as :func:`describe_risk_levels` quotes them.
FIG9_WORDS_SHORT = {"high": "fast throughout", "medium": "a slightly longer path, slow near obstacles",
                    "low": "no rocky terrain at all, long but safe"}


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


def describe_risk_levels(plans: ExamplePlans, levels: dict) -> str:
    """Markdown: one line per risk level (``levels``, :func:`rdkbook.execution.results.risk_levels`)
    with the paper's words for it, the opening it takes, its length against the high-risk route, its
    metres on the slow controller and off the smoothest terrain, its corners, and its P and planned
    time; then which distinct plans lie in between."""
    example = plans.example
    smoothest = example.world.terrains[0]
    high_length = sum(s.length for s in plans.plans[levels["high"]].segments)
    lines = []
    for k, (risk, i) in enumerate(levels.items(), start=1):
        q = plans.plans[i]
        length = sum(s.length for s in q.segments)
        longer = "" if risk == "high" else f" ({100 * (length / high_length - 1):+.0f} % against the high-risk route)"
        lines.append(f"- **({k}) {risk} risk** (plan {i + 1}, μ = {plans.mus[i]:.3g}; the paper: "
                     f"*{FIG9_WORDS_SHORT[risk]}*): through opening {opening_of(q, example)}, {length:.2f} m{longer}, "
                     f"{slow_length(q):.2f} m on the slow controller, {rough_length(q, smoothest):.2f} m off {smoothest}, "
                     f"{corners(q)} corners turned in place; P = {q.p_success:.3f}, {q.time:.1f} s planned "
                     f"({walking_time(q):.1f} s walking + {turning_time(q):.1f} s turning in place).")
    others = [n + 1 for n in range(len(plans.plans)) if n not in levels.values()]
    if others:
        lines.append(f"\nThe other distinct plans ({', '.join(map(str, others))}) lie in between on the table's P and time.")
    return "\n".join(lines)


def _cm_span(values, scale: float = 100) -> str:
    lo, hi = round(scale * min(values)), round(scale * max(values))
    return f"{lo}" if lo == hi else f"{lo}–{hi}"


def describe_corner_sides(corners_table) -> str:
    """Markdown: which way corners push the robot and how far its centre strays while it turns.

    ``corners_table`` is :func:`rdkbook.course.analysis.corner_side` joined with the ``stray_m`` and
    ``along_m`` of :func:`rdkbook.course.analysis.turn_stray`, indexed by (controller, terrain), for
    carpet and rocky."""
    carpet, rocky = (corners_table.xs(t, level="terrain") for t in ("carpet", "rocky"))
    crossing_ = corners_table[corners_table["e_inside_m"] > 0]
    inside = ("at least half the runs never cross to the inside" if crossing_.empty else
              "the median run crosses to the inside only for " + ", ".join(f"{c}/{t}" for c, t in crossing_.index)
              + f", by {_cm_span(crossing_['e_inside_m'], 1000)} mm")
    return (f"On carpet {_cm_span(carpet['outside'])} % of corners push the robot outwards, "
            f"{_cm_span(carpet['e_outside_m'])} cm in the median run; on rocks {_cm_span(rocky['outside'])} % do, and "
            f"{inside}. While it turns, the centre strays a median {_cm_span(corners_table['stray_m'])} cm from the "
            f"corner, {_cm_span(corners_table['along_m'])} cm of it along the line it arrived on.")


def describe_approximations(lengths, chain) -> str:
    """Markdown: how often the approximations of eqs. 7 and 8 fall inside the direct estimates'
    intervals, and which way they err at small δ (:func:`rdkbook.risk.approximations.chain_check`,
    :func:`rdkbook.risk.approximations.length_scaling_check`)."""
    inside = ((chain.p_pooled >= chain.direct_low) & (chain.p_pooled <= chain.direct_high)).mean()
    small = chain[(chain.delta_m <= 0.05) & (chain.p_direct < 1)]
    half = lengths[(lengths.length_m == 0.5) & (lengths.delta_m <= 0.05) & (lengths.p_direct < 1)]
    return (f"The pooled product lies inside the direct 95 % interval at {100 * inside:.0f} % of the (combination, δ) "
            f"points. At δ ≤ 5 cm it is above the direct 2 m value at {100 * (small.p_pooled > small.p_direct).mean():.0f} % "
            f"of the points and below at {100 * (small.p_pooled < small.p_direct).mean():.0f} %; for l = 0.5 m the direct "
            f"estimate is above eq. 8 at {100 * (half.p_direct > half.p_scaled).mean():.0f} % of the points and below at "
            f"{100 * (half.p_direct < half.p_scaled).mean():.0f} %.")


def describe_graded_terrains(model, terrains, deltas, clearances=(0.075, 0.125)) -> str:
    """Markdown: whether ``model``'s P(S̃(1 m); δ) falls from the first of ``terrains`` to the last at
    every δ of ``deltas`` (the paper's "each progressively worse", §V-C), how the speeds fall, and
    the probabilities at the two ``clearances`` the map's gaps offer (slow at the first, fast at the
    second on the second terrain)."""
    p = {c: np.array([[float(model.p_length(c, t, d)) for t in terrains] for d in deltas]) for c in model.controllers}
    rises = [(c, deltas[k], terrains[j], terrains[j + 1]) for c in model.controllers for k in range(len(deltas))
             for j in range(len(terrains) - 1) if p[c][k, j + 1] > p[c][k, j] + 1e-12]
    v = {c: [model.speed(c, t) for t in terrains] for c in model.controllers}
    k1, k2 = deltas.index(clearances[0]), deltas.index(clearances[1])
    return (
        "Along every row of the table the probability "
        + ("never rises from easiest to roughest, for both controllers" if not rises else
           f"never rises from {terrains[0]} to {terrains[-1]} except "
           + ", ".join(f"{c} at δ = {100 * d:g} cm ({a} → {b})" for c, d, a, b in rises)
           + ", where both are small and rest on few sections or on notebook 04's linear fall to 0 rather than on data")
        + " — the paper's \"each progressively worse\". The speeds fall too: "
        + "; ".join(f"{c} {v[c][0]:.2f} → {v[c][-1]:.2f} m/s ({100 * (1 - v[c][-1] / v[c][0]):.0f} % slower)" for c in v)
        + f". What matters for the planner is the spread at the clearances it can get: at {100 * clearances[0]:g} cm a "
        "metre on the slow controller is kept with "
        + ", ".join(f"{p['slow'][k1, j]:.2f} on {t}" for j, t in reversed(list(enumerate(terrains))))
        + f"; at {100 * clearances[1]:g} cm the fast controller keeps a metre of {terrains[1]} ground with "
        f"{p['fast'][k2, 1]:.2f}."
    )
