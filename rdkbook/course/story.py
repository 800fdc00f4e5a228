"""The paper's story, figure by figure: which computed plan is which of the paper's (§V-B, §V-D).

The paper tells its examples as stories.  Fig. 7 (§V-B): (1) the fastest plan, passing very close to
the leftmost obstacle; (2) P slightly higher, through the middle of the first gap; (3) the slow
controller through the first gap; (4) "around 75 percent", the slow controller through a gap with a
shorter section of rocky terrain; (5) 100 percent, far from every obstacle.  Fig. 9 (§V-D): high
risk, the fast controller throughout; medium risk, a slightly longer path with the slow controller
near obstacles; low risk, avoiding the rocky terrain entirely on a long path.

This module finds those plans among the distinct plans of each example's μ sweep, planned with the
paper's model (``model="paper"``, :data:`rdkbook.planning.examples.MODELS`), by features computed
from the plans — never by hand:

- :func:`openings`: the openings of an example's wall (:attr:`rdkbook.planning.examples.Example.wall`),
  numbered from the bottom of the map;
- :func:`opening_of`: the opening a plan crosses the wall through;
- :func:`slow_in_opening`: whether the slow controller drives the whole stretch inside it;
- :func:`smallest_clearance`: the smallest clearance ``δ`` along the plan (§IV-B);
- :func:`rocky_stretch`: where the throat of an opening is rocky.

:func:`paper_story` returns what ``rdkbook reproduce --json`` prints under ``"story"``: one entry per paper
plan with its features and its predicted and executed success (the cached execution studies,
:func:`rdkbook.execution.results.execution_study`, 200 runs a plan).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..execution.results import ExamplePlans, example_plans, execution_study, risk_levels, study_summary
from ..execution.validation import rough_length
from ..planning.examples import Example, example_1, example_3, slow_length
from ..planning.planner import Plan

__all__ = ["STORY_MODEL", "FIG7_PLANS", "FIG9_PLANS", "PlanFeatures", "openings", "opening_of", "slow_in_opening",
           "smallest_clearance", "features", "fig7_indices", "fig9_indices", "fig7_story", "fig9_story", "paper_story",
           "FIG7_WORDS", "FIG9_WORDS", "describe_fig7", "describe_fig9", "PAPER_FIG9_TIMES", "TimeBudget",
           "time_budget", "describe_paper_times", "rocky_stretch", "describe_fig9_map"]

#: The model the story's plans are planned with: the paper's (§IV-B).
STORY_MODEL = "paper"
#: The paper's plans of Fig. 7, fastest first.
FIG7_PLANS: tuple[int, ...] = (1, 2, 3, 4, 5)
#: The paper's plans of Fig. 9, riskiest first.
FIG9_PLANS: tuple[str, ...] = ("high", "medium", "low")


def openings(example: Example) -> tuple[tuple[float, float], ...]:
    """The openings of ``example``'s wall, bottom first: the ``(y0, y1)`` [m] stretches where every
    cell of the wall's x-extent is free.

    Raises
    ------
    ValueError
        If the example has no wall.
    """
    if example.wall is None:
        raise ValueError(f"{example.name} has no wall whose openings the story numbers")
    m = example.world
    r = m.resolution
    columns = [c for c in range(m.shape[1]) if example.wall[0] <= (c + 0.5) * r <= example.wall[1]]
    free = ~np.asarray(m.obstacle)[:, columns].any(axis=1)  # row 0 is the bottom of the map
    out, start = [], None
    for row, ok in enumerate(list(free) + [False]):
        if ok and start is None:
            start = row
        elif not ok and start is not None:
            out.append((start * r, row * r))
            start = None
    return tuple(out)


def _inside_wall(plan: Plan, wall: tuple[float, float]):
    """The plan's moving segments that overlap the wall's x-extent."""
    for s in plan.segments:
        if s.length <= 0:
            continue
        lo, hi = sorted((s.start[0], s.end[0]))
        if hi > wall[0] and lo < wall[1]:
            yield s


def opening_of(plan: Plan, example: Example) -> int | None:
    """The number (from 1, bottom first, :func:`openings`) of the opening ``plan`` crosses the wall
    through: the one holding the middle of its stretch inside the wall; ``None`` if it never enters it."""
    inside = list(_inside_wall(plan, example.wall))
    if not inside:
        return None
    ys = [y for s in inside for y in (s.start[1], s.end[1])]
    y = (min(ys) + max(ys)) / 2
    for k, (y0, y1) in enumerate(openings(example), start=1):
        if y0 <= y <= y1:
            return k
    return None


def slow_in_opening(plan: Plan, example: Example) -> bool:
    """True when the slow controller drives every segment of ``plan`` inside the wall's x-extent."""
    inside = list(_inside_wall(plan, example.wall))
    return bool(inside) and all(s.controller == "slow" for s in inside)


def smallest_clearance(plan: Plan) -> float:
    """The smallest clearance ``δ`` [m] of the plan's moving segments (§IV-B)."""
    return float(min(s.clearance for s in plan.segments if s.length > 0))


@dataclass(frozen=True)
class PlanFeatures:
    """What the story tells a plan by (:func:`features`); lengths in metres."""

    opening: int | None
    slow_in_opening: bool
    clearance_m: float
    length_m: float
    rough_length_m: float
    slow_length_m: float


def features(plan: Plan, example: Example) -> PlanFeatures:
    """The computed features of ``plan`` on ``example``: its opening, whether it is slow in it, its
    smallest clearance, its length, its length on rougher terrain than the map's smoothest, and its
    length under the slow controller."""
    return PlanFeatures(opening_of(plan, example), slow_in_opening(plan, example), smallest_clearance(plan),
                        float(sum(s.length for s in plan.segments)), rough_length(plan, example.world.terrains[0]),
                        float(slow_length(plan)))


def fig7_indices(plans: ExamplePlans) -> dict[int, int]:
    """Which of ``plans`` (0-based) is each of the paper's Fig. 7 plans, as §V-B tells them apart:
    plan (1) is the fastest; (3) the first plan through (1)'s opening with the slow controller in it;
    (2), of the plans between (1) and (3) through the same opening without the slow controller, the
    one with the largest clearance (the middle of the gap); (4) the first plan after (3) with the
    slow controller through a different opening; (5) the safest.  A paper plan with no counterpart
    is left out.
    """
    feats = [features(p, plans.example) for p in plans.plans]
    n = len(feats)
    found = {1: 0, 5: n - 1} if n else {}
    if n < 3:
        return found
    first = feats[0].opening
    three = next((i for i in range(1, n - 1) if feats[i].opening == first and feats[i].slow_in_opening), None)
    if three is not None:
        found[3] = three
        between = [i for i in range(1, three) if feats[i].opening == first and not feats[i].slow_in_opening]
        if between:
            found[2] = max(between, key=lambda i: (feats[i].clearance_m, -i))
        four = next((i for i in range(three + 1, n - 1)
                     if feats[i].opening not in (None, first) and feats[i].slow_in_opening), None)
        if four is not None:
            found[4] = four
    return dict(sorted(found.items()))


def fig9_indices(plans: ExamplePlans) -> dict[str, int]:
    """Which of ``plans`` (0-based) is each of the paper's Fig. 9 plans
    (:func:`rdkbook.execution.results.risk_levels`)."""
    return risk_levels(plans)


def _executed(plans: ExamplePlans, indices, seed: int) -> dict:
    summary = study_summary(execution_study(plans, sorted(set(indices)), runs=200, seed=seed))
    return {i: summary.loc[i + 1] for i in indices}


def _planned(make) -> ExamplePlans:
    """The μ sweep of the example ``make()`` builds, planned with :data:`STORY_MODEL`."""
    ex = make()
    return example_plans(ex, planner=ex.planner(model=STORY_MODEL))


def fig7_story(plans: ExamplePlans | None = None, seed: int = 0) -> list[dict]:
    """Fig. 7's entries of :func:`paper_story` for the sweep ``plans`` (default: Example 1 planned with
    :data:`STORY_MODEL`)."""
    plans = _planned(example_1) if plans is None else plans
    chosen = fig7_indices(plans)
    executed = _executed(plans, chosen.values(), seed)
    out = []
    for paper, i in chosen.items():
        plan, f, r = plans.plans[i], features(plans.plans[i], plans.example), executed[i]
        out.append({"paper_plan": paper, "label": f"({i + 1})", "mu": float(plans.mus[i]), "opening": f.opening,
                    "slow_in_opening": f.slow_in_opening, "clearance_m": f.clearance_m,
                    "rough_length_m": f.rough_length_m, "p_predicted": float(plan.p_success),
                    "p_executed": float(r["success_rate"]), "time_s": float(plan.time)})
    return out


def fig9_story(plans: ExamplePlans | None = None, seed: int = 0) -> list[dict]:
    """Fig. 9's entries of :func:`paper_story` for the sweep ``plans`` (default: Example 3 planned with
    :data:`STORY_MODEL`)."""
    plans = _planned(example_3) if plans is None else plans
    chosen = fig9_indices(plans)
    executed = _executed(plans, chosen.values(), seed)
    out = []
    for paper in FIG9_PLANS:
        i = chosen[paper]
        plan, f, r = plans.plans[i], features(plans.plans[i], plans.example), executed[i]
        out.append({"paper_plan": paper, "label": f"({i + 1})", "mu": float(plans.mus[i]),
                    "length_m": f.length_m, "rough_length_m": f.rough_length_m,
                    "slow_length_m": f.slow_length_m, "p_predicted": float(plan.p_success),
                    "p_executed": float(r["success_rate"]), "time_executed_s": float(r["executed_time_s"])})
    return out


def paper_story(seed: int = 0, fig7: ExamplePlans | None = None, fig9: ExamplePlans | None = None) -> dict:
    """The paper's story as computed: ``{"fig7": [...], "fig9": [...]}``, one entry per paper plan.

    Each ``fig7`` entry: ``paper_plan`` (1–5), ``label`` (the plan's number in the sweep, ``"(k)"``),
    ``mu``, ``opening`` (numbered from the bottom), ``slow_in_opening``, ``clearance_m`` (the smallest
    along the plan), ``rough_length_m``, ``p_predicted``, ``p_executed`` and ``time_s`` (planned).
    Each ``fig9`` entry: ``paper_plan`` (``"high"``, ``"medium"``, ``"low"``), ``label``, ``mu``,
    ``length_m``, ``rough_length_m``, ``slow_length_m``, ``p_predicted``, ``p_executed`` and
    ``time_executed_s`` (the mean of the successful runs).

    Parameters
    ----------
    seed : int
        The execution studies' seed (their cache holds seed 0).
    fig7, fig9 : ExamplePlans, optional
        The sweeps of Examples 1 and 3 (default: planned now with :data:`STORY_MODEL`).
    """
    return {"fig7": fig7_story(fig7, seed), "fig9": fig9_story(fig9, seed)}


#: How §V-B describes each of Fig. 7's plans.
FIG7_WORDS = {1: "the fastest, passing very close to the leftmost obstacle",
              2: "P slightly higher, through the middle of the first gap",
              3: "the slow controller through the first gap",
              4: "around 75 percent: the slow controller through a gap with a shorter section of rocky terrain",
              5: "100 percent, far from all obstacles"}
#: How §V-D describes each of Fig. 9's plans.
FIG9_WORDS = {"high": "the fast controller throughout",
              "medium": "a slightly longer path, the slow controller near obstacles",
              "low": "avoids the rocky terrain entirely, on a long path"}


def describe_fig7(entries: list[dict], runs: int = 200) -> str:
    """A Markdown list: each of :func:`fig7_story`'s entries beside what the paper says of its plan."""
    lines = []
    for e in entries:
        lines.append(f"- **the paper's ({e['paper_plan']})**, {FIG7_WORDS[e['paper_plan']]} — our plan {e['label']} "
                     f"(from μ = {e['mu']:.3g}): opening {e['opening']}, "
                     + ("the slow controller all through it" if e["slow_in_opening"] else "fast in it")
                     + f", {100 * e['clearance_m']:.1f} cm of clearance at its closest, {e['rough_length_m']:.2f} m "
                     f"on rock; P = {e['p_predicted']:.3f} planned, {e['p_executed']:.3f} in {runs} runs; "
                     f"{e['time_s']:.1f} s planned")
    return "\n".join(lines)


def describe_fig9(entries: list[dict], runs: int = 200) -> str:
    """A Markdown list: each of :func:`fig9_story`'s entries beside what the paper says of its plan."""
    high = next(e for e in entries if e["paper_plan"] == "high")
    lines = []
    for e in entries:
        ratio = e["time_executed_s"] / high["time_executed_s"]
        lines.append(f"- **{e['paper_plan']} risk**, {FIG9_WORDS[e['paper_plan']]} — our plan {e['label']} "
                     f"(from μ = {e['mu']:.3g}): {e['length_m']:.2f} m long, {e['rough_length_m']:.2f} m on rock, "
                     f"{e['slow_length_m']:.2f} m with the slow controller; P = {e['p_predicted']:.3f} planned, "
                     f"{e['p_executed']:.3f} in {runs} runs; {e['time_executed_s']:.1f} s executed"
                     + ("" if e is high else f", {ratio:.2f} × the high-risk plan's"))
    return "\n".join(lines)


#: Fig. 9's executed times in the paper [s] (§V-D: "28 seconds … 30.5 seconds … 33 seconds").
PAPER_FIG9_TIMES: dict[str, float] = {"high": 28.0, "medium": 30.5, "low": 33.0}


@dataclass(frozen=True)
class TimeBudget:
    """Where a plan's time goes (eq. 9's ``t``, §IV-C): walking and turning in place.

    Attributes
    ----------
    length_m : float
        Path length.
    walking_s, turning_s : float
        Planned time walking and turning in place at the measured rate.
    corners : int
        Turns in place.
    turn_rad : float
        The heading change of all its turns in place together.
    """

    length_m: float
    walking_s: float
    turning_s: float
    corners: int
    turn_rad: float


def time_budget(plan: Plan) -> TimeBudget:
    """:class:`TimeBudget` of ``plan``."""
    import math

    from ..planning.examples import turning_time, walking_time
    from ..planning.lattice import TURN_CONTROLLER

    turns = [s for s in plan.segments if s.controller == TURN_CONTROLLER]
    angle = sum(abs(math.remainder(s.end[2] - s.start[2], 2 * math.pi)) for s in turns)
    return TimeBudget(float(sum(s.length for s in plan.segments)), walking_time(plan), turning_time(plan), len(turns),
                      float(angle))


def describe_paper_times(plans: ExamplePlans, entries: list[dict]) -> str:
    """A Markdown paragraph setting Fig. 9's executed times beside the paper's 28, 30.5 and 33 s: the
    paths' lengths, their turns at the measured turn-in-place rate, and the average speed the paper's
    times imply on paths this long (§V-D, Table II)."""
    from ..planning.lattice import LatticeParams
    from ..risk.trials import PAPER_TABLE_II

    rate = LatticeParams().turn_rate
    fast = PAPER_TABLE_II["fast"]["carpet"]
    lines, factors = [], []
    for e in entries:
        b = time_budget(plans.plans[int(e["label"].strip("()")) - 1])
        paper = PAPER_FIG9_TIMES[e["paper_plan"]]
        factors.append(paper / e["time_executed_s"])
        lines.append(f"- **{e['paper_plan']} risk**: {b.length_m:.2f} m, planned as {b.walking_s:.1f} s walking and "
                     f"{b.turning_s:.1f} s turning in place ({b.corners} turns at {rate:.3f} rad/s); executed in "
                     f"{e['time_executed_s']:.1f} s. The paper's {paper:g} s over this length is "
                     f"{b.length_m / paper:.2f} m/s on average, {100 * b.length_m / paper / fast:.0f} % of Table II's "
                     f"fast speed on carpet ({fast:.3f} m/s): at that speed {paper - b.length_m / fast:.1f} s of the "
                     f"run would be spent not walking, {(paper - b.length_m / fast) / max(b.turning_s, 1e-9):.1f} "
                     "times our turning.")
    return ("\n".join(lines) + f"\n\nThe paper's times are {min(factors):.2f}–{max(factors):.2f} times ours, plan for "
            "plan, so their ratios can be reproduced and the seconds cannot. Walking at Table II's speeds and turning at "
            "the rate measured here, the paper's robot would have spent most of each run neither walking nor turning "
            "as ours does; the paper does not say what it did (a much slower turn in place, or stops for the laser "
            "localisation, would each account for it).")


def rocky_stretch(example: Example, opening: tuple[float, float]) -> tuple[float, float] | None:
    """The ``(y0, y1)`` [m] of ``opening`` (one of :func:`openings`) whose cells in the wall's x-extent
    are rougher than the map's smoothest terrain, from its lowest such row to its highest; ``None``
    if the opening's throat is all smooth."""
    m = example.world
    r = m.resolution
    terrain = np.asarray(m.terrain)
    columns = [c for c in range(m.shape[1]) if example.wall[0] <= (c + 0.5) * r <= example.wall[1]]
    rows = [row for row in range(round(opening[0] / r), round(opening[1] / r)) if (terrain[row, columns] != 0).any()]
    return (rows[0] * r, (rows[-1] + 1) * r) if rows else None


def describe_fig9_map(plans: ExamplePlans, entries: list[dict]) -> str:
    """A Markdown paragraph: how Example 3's map gives Fig. 9's three routes (§V-D) — its openings and
    their rock, and where each of :func:`fig9_story`'s plans (``entries``, of the sweep ``plans``)
    crosses the wall, how close to an obstacle and how much longer than the high-risk route."""
    ex = plans.example
    by = {e["paper_plan"]: e for e in entries}
    plan = {k: plans.plans[int(e["label"].strip("()")) - 1] for k, e in by.items()}
    gaps = openings(ex)

    def gap(k: int) -> str:
        (y0, y1), rock = gaps[k - 1], rocky_stretch(ex, gaps[k - 1])
        where = ("all of it rocky" if rock == (y0, y1) else "smooth throughout" if rock is None else
                 f"rocky only for y = {rock[0]:.2f}–{rock[1]:.2f} m of it")
        return f"opening {k} (y = {y0:.2f}–{y1:.2f} m) is {y1 - y0:.2f} m wide, {where}"

    def slow_clearance(p: Plan) -> float:
        return min(s.clearance for s in p.segments if s.controller == "slow" and s.length > 0)

    high, medium, low = by["high"], by["medium"], by["low"]
    return (f"**The map.** The paper's medium-risk route is \"a slightly longer path\" than the high-risk one, "
            f"so the wall gives it one: " + "; ".join(gap(k) for k in range(1, len(gaps) + 1)) + ". "
            f"The high-risk plan {high['label']} takes opening {opening_of(plan['high'], ex)} fast, "
            f"{100 * smallest_clearance(plan['high']):.1f} cm from its sides at the closest and "
            f"{high['rough_length_m']:.2f} m on rock (P = {high['p_predicted']:.3f}). The opening is so narrow that "
            f"the slow controller buys less safety there per second than the detour does: the medium-risk plan "
            f"{medium['label']} goes through opening {opening_of(plan['medium'], ex)}, "
            f"{medium['length_m'] - high['length_m']:.2f} m further, along the top of its rock "
            f"({medium['rough_length_m']:.2f} m) with the slow controller, "
            f"{100 * slow_clearance(plan['medium']):.1f} cm from the obstacle at its closest; the low-risk plan "
            f"{low['label']} passes above the rock on carpet, {low['length_m'] - high['length_m']:.2f} m further "
            f"than the high-risk one. In a wider opening 1 the slow controller would be the cheaper buy, and the "
            f"medium-risk plan would be the high-risk route driven slowly, no longer.")
