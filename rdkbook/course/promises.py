"""Paragraphs of notebook 08: the plans' promises held against their executions (§V-D, eq. 7).

Each helper takes what the notebook computed — a :class:`rdkbook.execution.validation.Validation`,
the examples' μ sweeps, the cached execution studies — and returns Markdown whose every number comes
from them, so that the notebook's cells stay short:

- :func:`describe_fig9_match`: Example 3's three plans as executed, beside the paper's findings;
- :func:`buffer_comparison` and :func:`describe_buffer`: the paper's 5 cm buffer against the success
  table measured with the localisation in the loop;
- :func:`describe_validation`: how many plans keep their promise of P (eq. 7) and of time;
- :func:`describe_pieces`: the promises piece by piece (a corner's turn, its exit, a straight);
- :func:`describe_fronts`: the time–safety front of each sweep;
- :func:`describe_turn_rates`: whether the promises hold when the robot turns faster.
"""

from __future__ import annotations

import math

import numpy as np

from ..execution.validation import TARGETS, TURN_REACH, clearance_along
from ..planning.examples import motion

__all__ = ["describe_fig9_match", "buffer_comparison", "describe_buffer", "describe_validation", "describe_pieces", "describe_fronts",
           "describe_turn_rates"]


def describe_fig9_match(plans, levels: dict, summary) -> str:
    """Markdown: what matches the paper's Fig. 9 (the order of success, the order of the times), how
    the planned times compare with the executed ones, and what differs (the seconds themselves, the
    relative spread), from ``summary`` (:func:`rdkbook.execution.results.study_summary` of ``plans``'
    study) and the paper's 28, 30.5 and 33 s (:data:`rdkbook.course.story.PAPER_FIG9_TIMES`)."""
    from .story import PAPER_FIG9_TIMES as paper

    rate = {r: summary.loc[i + 1, "success_rate"] for r, i in levels.items()}
    t_plan = {r: plans.plans[i].time for r, i in levels.items()}
    t_exec = {r: summary.loc[i + 1, "executed_time_s"] for r, i in levels.items()}
    ours = [t_exec[r] / t_exec["high"] for r in paper]
    theirs = [paper[r] / paper["high"] for r in paper]
    ordered = rate["high"] < rate["medium"] < rate["low"]
    high_length = sum(s.length for s in plans.plans[levels["high"]].segments)
    low = summary.loc[levels["low"] + 1]
    return (
        f"**What matches.** The order of success {'is the paper’s' if ordered else 'is **not** the paper’s'}: high "
        f"{rate['high']:.3f}, medium {rate['medium']:.3f}, low {rate['low']:.3f} (the low-risk plan succeeded in "
        f"{round(low.success_rate * low.runs)} of {int(low.runs)} runs; the paper: \"on all trials\" of a handful). "
        "The times come in the paper's order, fastest for the riskiest plan: "
        + ", ".join(f"{r} {t_exec[r]:.1f} s" for r in paper) + ".\n\n"
        "**Times are predicted.** Planned against executed (mean of the successful runs): "
        + "; ".join(f"{r} {t_plan[r]:.1f} s against {t_exec[r]:.1f} s ({round(100 * (t_plan[r] / t_exec[r] - 1)):+d} %)"
                    for r in paper)
        + ". The planner charges each corner what the controller does there (the turn beyond θ_max at the measured "
        "rate, plus a quarter of a turn-gait cycle on average for its half-cycle decisions), so the corners' seconds "
        "are in the plan.\n\n"
        f"**What differs.** Our seconds are fewer than the paper's ({t_exec['high']:.1f}–{max(t_exec.values()):.1f} s "
        f"against {paper['high']:.0f}–{paper['low']:.0f} s): our high-risk route is {high_length:.2f} m, walked at "
        f"{high_length / t_exec['high']:.2f} m/s on average; where the paper's seconds go is worked out above, from "
        "Table II's speeds. The relative spread, which does not depend on the map's scale, is 1 : "
        + " : ".join(f"{v:.2f}" for v in ours[1:]) + " for us against the paper's 1 : "
        + " : ".join(f"{v:.2f}" for v in theirs[1:])
        + f" (largest difference {max(abs(a - b) for a, b in zip(ours, theirs)):.2f})."
    )


def buffer_comparison(plans, levels: dict, summary, planner) -> "pd.DataFrame":
    """One row per risk level: the plan ``planner`` (the paper's way: buffered map, ground-truth
    table) makes at that level's μ — its P and time, whether it moves as our plan does — beside our
    plan's P and our plan's executed success rate with its 95 % interval (``summary``, a
    :func:`rdkbook.execution.results.study_summary` of ``plans``' study)."""
    import pandas as pd

    ex, rows = plans.example, []
    for risk, i in levels.items():
        q, ours = planner.plan(ex.start, ex.goal, plans.mus[i]), plans.plans[i]
        s = summary.loc[i + 1]
        rows.append({"risk": risk, "μ": plans.mus[i], "buffer + Vicon: P": q.p_success if q.found else math.nan,
                     "buffer + Vicon: t [s]": q.time if q.found else math.nan,
                     "same motion as ours": q.found and motion(q) == motion(ours),
                     "ours (laser table): P": ours.p_success, "executed": s.success_rate,
                     "95 % low": s.success_low, "95 % high": s.success_high})
    return pd.DataFrame(rows).set_index("risk")


def describe_buffer(table, buffer_m: float) -> str:
    """Markdown: the promises of :func:`buffer_comparison`'s two planners against what executed, and
    by how much each misses where both chose the same motion."""
    paper, ours = table["buffer + Vicon: P"], table["ours (laser table): P"]
    same = table["same motion as ours"].astype(bool)
    err_paper, err_ours = (paper - table["executed"]).abs(), (ours - table["executed"]).abs()
    listed = lambda column: ", ".join(f"{r} {table.loc[r, column]:.3f}" for r in table.index)  # noqa: E731
    cm = f"{100 * buffer_m:g} cm"
    return (
        f"Against the executed rates of our plans, the paper's way promises {listed('buffer + Vicon: P')}, ours "
        f"{listed('ours (laser table): P')}, executed {listed('executed')}. Where both planners chose the same motion "
        f"({', '.join(table.index[same]) or 'none'}), the buffer's promise is off "
        + (f"by {err_paper[same].mean():.3f} on average, ours by {err_ours[same].mean():.3f}. " if same.any()
           else "— not comparable. ")
        + f"A {cm} buffer shrinks every clearance by {cm}, but a localisation error does not push the robot by a "
        f"fixed {cm}: it wanders, and the controller steers the robot after the wandering estimate, so how much "
        "of the corridor it costs depends on the controller, the terrain and the clearance — which is what trials "
        "with the localisation in the loop measure."
    )


def describe_validation(validation) -> str:
    """Markdown: how the checked plans' promises (P of eq. 7, planned time) compare with their
    executions — how many lie below the diagonal of the calibration plot and how many beyond their
    interval, the mean and largest ``|P − executed|`` against the bounds the plans are held to, and
    the time errors."""
    checks, summary = validation.plans, validation.summary()
    bounds = summary["targets"]
    below = [c for c in checks if c.p_executed < c.p_predicted]
    n_time = sum(abs(c.time_error) <= bounds["time_rel"] for c in checks if math.isfinite(c.time_error))
    optimistic = summary["optimistic"]

    def held(value: float, bound: float) -> str:
        return f"within the {bound:g} we hold the plans to" if value <= bound else f"above the {bound:g} we hold the plans to"

    return (
        f"Of {len(checks)} plans, {len(below)} lie below the diagonal (they executed less often than they promised) "
        f"and {len(checks) - len(below)} on or above it; {len(optimistic)} of those below "
        f"{'is' if len(optimistic) == 1 else 'are'} further below than chance explains (optimistic"
        + (f": {', '.join(optimistic)})" if optimistic else ")")
        + f". The mean |P − executed| is {summary['mean_abs_dp']:.3f}, {held(summary['mean_abs_dp'], bounds['mean_abs_dp'])}; "
        f"the largest {summary['max_abs_dp']:.3f}, {held(summary['max_abs_dp'], bounds['max_abs_dp'])}. "
        f"{n_time} of {len(checks)} planned times are within {100 * bounds['time_rel']:.0f} % of the executed ones "
        f"(largest error {100 * summary['max_time_error']:.0f} %). Turns are charged at {validation.turn_rate:.3f} rad/s, "
        "the rate the simulated turn gait was measured to turn at."
    )


def _verdicts(frame) -> str:
    counts = frame.verdict.value_counts()
    return f"{len(frame)} pieces, {counts.get('pessimistic', 0)} pessimistic and {counts.get('optimistic', 0)} optimistic"


def _narrow_side(piece) -> str:
    """Where an exit's smallest clearance is: ahead (not within 2 δ sideways), or on one side of its turn."""
    if min(piece.inside_m, piece.outside_m) > 2 * piece.clearance_m:
        return "ahead"
    return "on the inside" if piece.inside_m < piece.outside_m else "on the outside"


def describe_pieces(validation, sweeps: dict, levels: dict, *, min_runs: int = 50) -> str:
    """Markdown: the promises piece by piece, over the pieces at least ``min_runs`` runs reached.

    ``sweeps`` maps each example's name to its :class:`rdkbook.execution.results.ExamplePlans`;
    ``levels`` names Example 3's risk levels (:func:`rdkbook.execution.results.risk_levels`).  The
    paragraph counts each kind's verdicts, names the tightest turn, and looks at the exits narrower
    than 0.1 m: whether they are narrowest at their far end and on which side of their turn.
    """
    pieces = validation.pieces_frame()
    reached = pieces[pieces.runs >= min_runs]
    turns, exits, straights = (reached[reached.kind == k] for k in ("turn", "exit", "straight"))
    tight_optimistic = turns[(turns.verdict == "optimistic") & (turns.clearance_m < 0.1)]
    wide_optimistic = turns[(turns.verdict == "optimistic") & (turns.clearance_m >= 0.1)]
    worst_turn = turns.loc[turns.success_rate.idxmin()]
    cspaces = {name: P.example.planner().cspace for name, P in sweeps.items()}
    narrow = []
    for c in validation.plans:
        P = sweeps[c.example]
        plan = P.plans[int(c.label.strip("()")) - 1 if c.label.startswith("(") else levels[c.label]]
        for q in c.pieces:
            if q.piece.kind == "exit" and q.piece.clearance_m < 0.1 and q.entered >= min_runs:
                along = clearance_along(cspaces[c.example], plan.segments[q.piece.segments[0]])
                narrow.append((along[0] > 2 * along.min(), q))
    far = [q for at_end, q in narrow if at_end]
    fast_rocks = straights[(straights.controller == "fast") & (straights.terrain != "carpet")]
    previous_kind = {(c.example, c.label, b.piece.line, b.piece.kind): a.piece.kind
                     for c in validation.plans for a, b in zip(c.pieces, c.pieces[1:])}
    after_exit = sum(previous_kind.get((r.example, r.plan, r.line, r.kind)) == "exit" for r in fast_rocks.itertuples())
    text = (
        f"Of the pieces at least {min_runs} runs reached: **turns** {_verdicts(turns)}; **exits** {_verdicts(exits)}; "
        f"**straights** {_verdicts(straights)}. Each turn is priced by replaying the trials' own turns there: at worst, "
        f"{worst_turn.example.replace('_', ' ')} plan {worst_turn.plan} turns on line {worst_turn.line} where its "
        f"footprint is {worst_turn.clearance_m:.3f} m from collision, and {worst_turn.passed} of the {worst_turn.runs} "
        f"runs that got there passed ($P$ = {worst_turn.predicted_p:.3f} planned). "
    )
    if len(tight_optimistic):
        text += (f"{len(tight_optimistic)} turns within 0.1 m of collision are optimistic as pieces: the replayed "
                 "turns are the trials' runs, which turned with nothing near them, and at these corners an obstacle lies "
                 "where the robot strays; the exits after them, priced at the same small δ, err the other way. ")
    if len(wide_optimistic):
        text += (f"{len(wide_optimistic)} {'more ' if len(tight_optimistic) else ''}optimistic turns, at δ ≥ 0.1 m, "
                 f"lose runs that touch within {TURN_REACH:.1f} m past the corner while still yawed more than θ_max from "
                 "the new line, which the pieces count against the turn. ")
    if far:
        text += (
            f"The exits err the safe way: {len(far)} of the {len(narrow)} exits narrower than 0.1 m are narrowest at "
            "their far end (their clearance at the start is more than twice their smallest) — they lead into a "
            f"passage, and the whole exit is priced at the passage's δ, at $P$ = "
            f"{', '.join(f'{q.piece.p_predicted:.3f}' for q in far)}; {sum(q.passed for q in far)} of the "
            f"{sum(q.entered for q in far)} runs that walked them passed. Sideways, their corridors are "
            f"{', '.join(f'{q.piece.inside_m:.2f}/{q.piece.outside_m:.2f}' for q in far)} m wide on the inside/outside "
            f"of their turn, so what is narrow lies {' / '.join(_narrow_side(q.piece) for q in far)}; a corner pushes "
            "the robot outwards (notebook 04), while the planner's δ is the nearest collision in any direction, on "
            "either side. ")
    return text + (
        f"The fast controller's straights on rocks ({_verdicts(fast_rocks)}; {after_exit} of them start where a "
        "corner's exit ends) are priced with the steady table.")


def describe_fronts(sweeps: dict) -> str:
    """Markdown: per example (``{title: ExamplePlans}``), its distinct plans' range of P and planned
    time, and what the first plan with P > 0.99 costs against the fastest."""
    lines = []
    for name, P in sweeps.items():
        safe = next((p for p in P.plans if p.p_success > 0.99), None)
        costs = (f"P > 0.99 first costs {safe.time / P.plans[0].time:.1f} × the fastest plan's time" if safe
                 else "no plan reaches P > 0.99")
        lines.append(f"- **{name}:** {len(P.plans)} distinct plans, P from {P.plans[0].p_success:.3f} to "
                     f"{P.plans[-1].p_success:.3f}, planned time from {P.plans[0].time:.1f} to {P.plans[-1].time:.1f} s; "
                     f"{costs}.")
    return "\n".join(lines)


def describe_turn_rates(sensitivity) -> str:
    """Markdown: the turn-rate study (:func:`rdkbook.execution.sensitivity.turn_rate_study`) rate by
    rate — its plans and corners, the safest plan, the P and time errors, and how many plans promise
    more (or less) than their executions' 95 % interval plus the allowance the plans are held to."""
    lines, allowance = [], TARGETS["optimism"]
    counts, worst_time = {}, 0.0
    for rate, g in sensitivity.groupby("rate"):
        dp = (g.p_predicted - g.p_executed).abs()
        dt = ((g.time_planned_s - g.time_executed_s) / g.time_executed_s).abs()
        safest = g.loc[g.p_predicted.idxmax()]
        over = int((g.p_predicted > g.ci_high + allowance).sum())
        under = int((g.p_predicted < g.ci_low - allowance).sum())
        counts[rate] = (over, under)
        worst_time = max(worst_time, float(np.nanmax(dt)))
        lines.append(f"- **{rate:g} rad/s** (measured {g.turn_rate.iloc[0]:.3f} rad/s): {len(g)} distinct plans, "
                     f"{int(g.corners.sum())} corners in all; the safest (P = {safest.p_predicted:.3f}) plans "
                     f"{safest.time_planned_s:.1f} s with {int(safest.corners)} corners; mean |ΔP| {dp.mean():.3f} "
                     f"(largest {dp.max():.3f}), largest time error {100 * np.nanmax(dt):.0f} %; {over} plan(s) "
                     f"optimistic and {under} pessimistic beyond their interval.")
    n = sensitivity.groupby("rate").size()
    safest_t = sensitivity.loc[sensitivity.groupby("rate").p_predicted.idxmax()].set_index("rate").time_planned_s
    missed = [f"{rate:g} rad/s" for rate, (over, under) in counts.items() if over or under]
    lines.append(
        f"\nA faster turn makes corners cheaper: the sweep finds {n.iloc[-1]} distinct plans at the fastest rate "
        f"against {n.iloc[0]} at Table I's, and the safest plan is planned at {safest_t.iloc[-1]:.1f} s against "
        f"{safest_t.iloc[0]:.1f} s, the corner table re-measured for each rate. The planned times "
        + (f"hold at every rate (within {100 * TARGETS['time_rel']:.0f} %); the " if worst_time <= TARGETS["time_rel"]
           else "miss by more than the plans are allowed at some rate; the ")
        + ("probabilities hold at every rate too." if not missed else
           "probabilities do not: at " + ("every rate" if len(missed) == len(counts) else ", ".join(missed))
           + " some plans promise a P outside their executions' interval (the counts above)."))
    return "\n".join(lines)
