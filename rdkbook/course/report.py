"""Tables and paragraphs for the chapter on generalisation (notebook 09), rendered from validations.

The notebook keeps its cells short and its prose true: every number a paragraph states comes from a
:class:`rdkbook.execution.generalisation.MapValidation` passed in, through these helpers.
"""

from __future__ import annotations

import math

__all__ = ["validation_table", "describe_generalisation", "worst_pieces", "map_plans_table"]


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
        f"{_fmt(p['spearman_min'])}) for the paper's model. Times hold for both: the largest error is "
        f"{100 * m['max_time_error']:.1f} % and {100 * p['max_time_error']:.1f} %."
    )


def worst_pieces(validation, n: int = 10) -> "pd.DataFrame":
    """The ``n`` pieces (a corner's turn, its exit, a straight stretch) whose promise missed their
    executions most, with what they were: map, plan, line, kind, controller, terrain, clearance,
    length, the promise and what the runs that reached them gave."""
    import pandas as pd

    rows = []
    for c in validation.plans:
        for q in c.pieces:
            if not q.entered:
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


def map_plans_table(check) -> "pd.DataFrame":
    """One map's plans (a :class:`rdkbook.execution.generalisation.MapCheck`): μ, promised and
    executed P with its interval, planned and executed time, and the verdict."""
    import pandas as pd

    return pd.DataFrame([{"plan": c.label, "μ": c.mu, "P promised": c.p_predicted, "P executed": c.p_executed,
                          "95 % interval": f"[{c.p_executed_ci[0]:.2f}, {c.p_executed_ci[1]:.2f}]",
                          "t planned [s]": c.time_planned_s, "t executed [s]": c.time_executed_s,
                          "verdict": "optimistic" if c.optimistic else "pessimistic" if c.pessimistic else ""}
                         for c in check.plans]).set_index("plan")
