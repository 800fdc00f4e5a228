"""Tables and paragraphs for the chapter on generalisation (notebook 09), rendered from validations.

The notebook keeps its cells short and its prose true: every number a paragraph states comes from a
:class:`rdkbook.execution.generalisation.MapValidation` passed in, through these helpers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["validation_table", "describe_generalisation", "worst_pieces", "misses_by_kind", "map_plans_table",
           "NEVER_P", "describe_log_error", "Dominated", "dominated_plans", "describe_dominated"]

#: A promise below this says the plan all but never succeeds: its log error measures the floor a
#: promise of 0 is counted at (``1e-12`` in :attr:`rdkbook.execution.validation.PlanCheck.log_error`)
#: more than the model.
NEVER_P = 1e-3


def validation_table(validations: dict) -> "pd.DataFrame":
    """One row per validation (``{name: MapValidation}``): maps, plans, mean and largest ``|ΔP|``, the
    mean log error, optimistic and pessimistic plans, the lowest and mean Spearman of the maps with
    three plans or more, the largest time error, and the pieces at risk with their mean ``|ΔP|``."""
    import pandas as pd

    rows = []
    for name, v in validations.items():
        s = v.summary()
        rows.append({"model": name, "maps": s["maps"], "plans": s["plans_checked"],
                     "mean |ΔP|": s["mean_abs_dp"], "largest |ΔP|": s["max_abs_dp"],
                     "mean log error": s["mean_log_error"], "optimistic": len(s["optimistic"]),
                     "pessimistic": len(s["pessimistic"]), "lowest Spearman": s["spearman_min"],
                     "mean Spearman": s["spearman_mean"], "largest time error": s["max_time_error"],
                     "safer but worse": s["safety_violations"], "pieces at risk": s["pieces"]["at_risk"],
                     "pieces mean |ΔP|": s["pieces"]["mean_abs_dp"]})
    return pd.DataFrame(rows).set_index("model")


def _fmt(x: float, digits: int = 2) -> str:
    return "—" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.{digits}f}"


def describe_generalisation(measured, paper, *, what: str = "the test set") -> str:
    """A paragraph setting the two models' promises on ``what`` side by side (Markdown)."""
    m, p = measured.summary(), paper.summary()
    return (
        f"On {what} ({m['maps']} maps, {m['plans_checked']} plans executed under the measured model and "
        f"{p['plans_checked']} under the paper's), the paper's model misses execution by "
        f"{_fmt(p['mean_abs_dp'])} on average and by up to {_fmt(p['max_abs_dp'])}, with "
        f"{len(p['optimistic'])} plans promising more than their executions' 95 % interval allows and "
        f"{len(p['pessimistic'])} promising less; the measured model misses by {_fmt(m['mean_abs_dp'])} on "
        f"average and by up to {_fmt(m['max_abs_dp'])}, with {len(m['optimistic'])} optimistic and "
        f"{len(m['pessimistic'])} pessimistic plans. On the maps with three plans or more, the planner ranks "
        f"its plans as execution does with a Spearman correlation of {_fmt(m['spearman_mean'])} on average "
        f"(lowest {_fmt(m['spearman_min'])}) against {_fmt(p['spearman_mean'])} (lowest "
        f"{_fmt(p['spearman_min'])}) for the paper's model.{_spearman_noise(m)} Times hold for both: the "
        f"largest error is {100 * m['max_time_error']:.1f} % and {100 * p['max_time_error']:.1f} %."
    )


def _spearman_noise(summary: dict) -> str:
    """How many of the maps below the Spearman target could not have shown it at their runs
    (:func:`rdkbook.execution.generalisation.spearman_ceiling`): a sentence, or nothing."""
    from ..execution.validation import TARGETS

    below, measurable = summary["maps_below_spearman"], summary["maps_below_spearman_measurable"]
    if not below:
        return ""
    noise = len(below) - len(measurable)
    return (f" Under the measured model {len(below)} of those maps rank below {_fmt(TARGETS['spearman'])}; on "
            f"{noise} of them not even a model that knew each plan's P exactly would reach "
            f"{_fmt(TARGETS['spearman'])} at this many runs: their plans' executed P lie within each other's "
            f"sampling noise (the Spearman ceiling).")


def worst_pieces(validation, n: int = 10, *, min_runs: int = 20) -> "pd.DataFrame":
    """The ``n`` pieces (a corner's turn, its exit, a straight stretch) whose promise missed their
    executions most, with what they were: map, plan, line, kind, controller, terrain, clearance,
    length, the promise and what the runs that reached them gave.  Only misses that are more than
    chance count: pieces reached by at least ``min_runs`` runs, whose promise lies outside the
    executed interval by more than the allowance (a verdict)."""
    import pandas as pd

    rows = []
    for c in validation.plans:
        for q in c.pieces:
            if q.entered < min_runs or not q.verdict:
                continue
            p = q.piece
            rows.append({"map": c.example, "plan": c.label, "line": p.line, "kind": p.kind,
                         "controller": p.controller, "terrain": p.terrain, "δ [m]": p.clearance_m,
                         "length [m]": p.length_m, "P promised": p.p_predicted, "runs": q.entered,
                         "passed": q.passed, "P executed": q.p_executed, "verdict": q.verdict})
    table = pd.DataFrame(rows)
    if table.empty:
        return table
    table["|ΔP|"] = (table["P promised"] - table["P executed"]).abs()
    return table.sort_values("|ΔP|", ascending=False).head(n).reset_index(drop=True)


def misses_by_kind(validation, *, min_runs: int = 20) -> "pd.DataFrame":
    """How many pieces of each kind (turn, exit, straight) missed beyond chance, optimistic and
    pessimistic, out of those reached by at least ``min_runs`` runs (:func:`worst_pieces`)."""
    import pandas as pd

    rows = [{"kind": q.piece.kind, "verdict": q.verdict or "held"}
            for c in validation.plans for q in c.pieces if q.entered >= min_runs]
    table = pd.DataFrame(rows, columns=["kind", "verdict"])
    counts = pd.crosstab(table["kind"], table["verdict"]).reindex(columns=["held", "optimistic", "pessimistic"],
                                                                  fill_value=0)
    counts.columns.name = None
    return counts


def map_plans_table(check) -> "pd.DataFrame":
    """One map's plans (a :class:`rdkbook.execution.generalisation.MapCheck`): μ, promised and
    executed P with its interval, planned and executed time, and the verdict."""
    import pandas as pd

    return pd.DataFrame([{"plan": c.label, "μ": c.mu, "P promised": c.p_predicted, "P executed": c.p_executed,
                          "95 % interval": f"[{c.p_executed_ci[0]:.2f}, {c.p_executed_ci[1]:.2f}]",
                          "t planned [s]": c.time_planned_s, "t executed [s]": c.time_executed_s,
                          "verdict": "optimistic" if c.optimistic else "pessimistic" if c.pessimistic else ""}
                         for c in check.plans]).set_index("plan")


def describe_log_error(validations: dict, *, within: float | None = None) -> str:
    """What the *mean log error* column of :func:`validation_table` says, on ``validations``
    (``{name: MapValidation}``), as a paragraph (Markdown).

    The plan that shows why the column stands beside ``|ΔP|``: of the plans whose ``|ΔP|`` is within
    ``within`` (default the target for the largest ``|ΔP|``, :data:`rdkbook.execution.validation.TARGETS`)
    and whose promise is not below :data:`NEVER_P`, the one with the largest log error; then per
    validation the plans below it, how many decades they add, and the mean without them.
    """
    from ..execution.validation import TARGETS

    within = TARGETS["max_abs_dp"] if within is None else within
    plans = [(name, c) for name, v in validations.items() for c in v.plans]
    quiet = [(name, c) for name, c in plans
             if abs(c.p_predicted - c.p_executed) <= within and c.p_predicted >= NEVER_P]
    text = []
    if quiet:
        name, c = max(quiet, key=lambda nc: nc[1].log_error)
        k = round(c.p_executed * c.runs)
        text.append(f"For example, {_model(name)}'s plan {c.label} of {c.example} promised {c.p_predicted:.3f} "
                    f"and succeeded in {k} of {c.runs} runs: |ΔP| = {abs(c.p_predicted - c.p_executed):.2f}, "
                    f"within the target of {within:g} for the largest |ΔP|, but {c.log_error:.2f} decades, a "
                    f"factor of {10 ** c.log_error:.1f}.")
    for name, v in validations.items():
        errors = [c.log_error for c in v.plans]
        never = [c for c in v.plans if c.p_predicted < NEVER_P]
        if not never:
            text.append(f"No plan of {_model(name)} promises less than {NEVER_P:g}; its mean log error is "
                        f"{_mean(errors):.3f}.")
            continue
        rest = [c.log_error for c in v.plans if c.p_predicted >= NEVER_P]
        succeeded = sum(round(c.p_executed * c.runs) for c in never)
        low, high = min(c.log_error for c in never), max(c.log_error for c in never)
        off = f"{low:.1f}" if f"{low:.1f}" == f"{high:.1f}" else f"{low:.1f} to {high:.1f}"
        which = ", ".join(f"{c.example} {c.label}" for c in never)
        text.append(f"{len(never)} of {_model(name)}'s {len(v.plans)} plans "
                    f"{'promises' if len(never) == 1 else 'promise'} less than {NEVER_P:g} ({which}) and "
                    f"succeeded in {succeeded} of {sum(c.runs for c in never)} runs, {off} decades off; "
                    f"without {'it' if len(never) == 1 else 'them'} the mean log error of {_model(name)} is "
                    f"{_mean(rest):.3f} instead of {_mean(errors):.3f}.")
    return " ".join(text)


def _model(name: str) -> str:
    """``"the paper's model"``, ``"the measured model"``: a validation's name in a sentence."""
    return "the paper's model" if name == "paper" else f"the {name} model"


def _mean(values) -> float:
    return sum(values) / len(values) if values else math.nan


@dataclass(frozen=True)
class Dominated:
    """Plan ``label`` of a map is dominated by plan ``by``: ``by`` takes no longer and promises more.

    ``reason`` is ``"tie"`` (``label`` was planned at μ = 0, where eq. 9 weighs the time alone, and
    the two take the same time), ``"pricing"`` (the search priced ``label`` at least as safe as ``by``:
    ``Plan.p_search`` differs from the promise ``Plan.p_success``) or ``"search"`` (neither: the
    search's cost prefers ``by`` at ``label``'s μ too)."""

    label: str
    by: str
    reason: str


def _cost_at(plan, mu: float) -> float:
    """What the search would charge ``plan`` at ``mu`` (``time − μ ln p_search``, eq. 9)."""
    if mu == 0:
        return plan.time
    return plan.time - mu * math.log(plan.p_search) if plan.p_search > 0 else math.inf


def dominated_plans(plans, labels) -> list[Dominated]:
    """The plans of one map (:class:`rdkbook.planning.planner.Plan`, labelled ``labels``) that another of
    them dominates — takes no longer (to a relative 1e-9) and promises a larger P — each with the plan
    dominating it that is fastest (then safest), and why the sweep kept it (:class:`Dominated`)."""
    out = []
    for a, la in zip(plans, labels):
        better = [(b, lb) for b, lb in zip(plans, labels)
                  if b is not a and b.time <= a.time * (1 + 1e-9) and b.p_success > a.p_success]
        if not better:
            continue
        b, lb = min(better, key=lambda bl: (bl[0].time, -bl[0].p_success))
        if a.mu == 0 and math.isclose(a.time, b.time, rel_tol=1e-9):
            reason = "tie"
        elif a.p_search >= b.p_search:
            reason = "pricing"
        else:
            reason = "search"
        out.append(Dominated(la, lb, reason))
    return out


def describe_dominated(plans, labels) -> str:
    """Which of one map's plans are dominated and why (:func:`dominated_plans`), from the plans' own
    times, promises, search prices and costs (Markdown)."""
    by_label = dict(zip(labels, plans))
    found = dominated_plans(plans, labels)
    if not found:
        return "No plan of this map is dominated: each one that takes longer promises more."
    text = []
    for d in found:
        a, b = by_label[d.label], by_label[d.by]
        head = (f"Plan {d.label} (μ = {a.mu:g}) is dominated by {d.by} (μ = {b.mu:g}): it takes "
                f"{a.time:.3f} s against {b.time:.3f} s and promises {a.p_success:.3f} against {b.p_success:.3f}.")
        if d.reason == "tie":
            why = (f" At μ = 0 the search minimises the time alone (eq. 9, J = t): the two take the same time, so "
                   f"both are optimal to it, and which one it returns is up to the order of its search, not to P: it "
                   f"prices the one it returned at P = "
                   f"{a.p_search:.3f} against {b.p_search:.3f}. Any μ > 0 breaks the tie: at μ = {b.mu:g} the search "
                   f"charges {d.label} {_cost_at(a, b.mu):.2f} and {d.by} {_cost_at(b, b.mu):.2f}.")
        elif d.reason == "pricing":
            why = (f" The search priced {d.label} at P = {a.p_search:.3f} and {d.by} at {b.p_search:.3f} (its edge "
                   f"costs); the promise prices what they leave out — the room on each side, the corners and "
                   f"switches replayed from the trials — and reverses the order.")
        else:
            why = (f" The search's own cost prefers {d.by} at μ = {a.mu:g} too ({_cost_at(b, a.mu):.2f} against "
                   f"{_cost_at(a, a.mu):.2f}); it kept {d.label} at ε = {a.eps:g}.")
        text.append(head + why)
    return " ".join(text)
