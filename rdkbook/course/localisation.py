"""Tables and paragraphs of chapter 10 (localisation that depends on where the robot is, §VI), rendered
from the buffer study (:func:`rdkbook.execution.localisation_study.buffer_study`).

Every number they state comes from the study passed in, so that the notebook's cells stay short:

- :func:`buffer_study_table`: every model's promises against the executions, on the tuning and the
  held-out maps;
- :func:`describe_conditioned`: whether the promises conditioned on σ_loc hold, held to the course's
  bounds (:data:`rdkbook.execution.validation.TARGETS`).
"""

from __future__ import annotations

from ..execution.validation import TARGETS

__all__ = ["buffer_study_table", "describe_conditioned"]

#: The study's two sets of maps, as a reader names them.
SETS = {"tuning": "tuning", "held_out": "held-out"}


def buffer_study_table(study) -> str:
    """Markdown: one row per set of maps and model — plans executed, mean and largest ``|ΔP|``, plans
    optimistic and pessimistic beyond their intervals, runs in which the localiser lost the robot."""
    summary = study.summary()
    lines = ["| maps | model | plans | mean abs ΔP | largest abs ΔP | optimistic | pessimistic | lost runs |",
             "|---|---|---|---|---|---|---|---|"]
    for name, label in SETS.items():
        for model, s in summary[name].items():
            lines.append(f"| {label} | {model} | {s['plans_checked']} | {s['mean_abs_dp']:.3f} | {s['max_abs_dp']:.3f} | "
                         f"{len(s['optimistic'])} | {len(s['pessimistic'])} | {s['lost_runs']} of {s['localised_runs']} |")
    return f"{study.runs} runs a plan, every plan executed:\n\n" + "\n".join(lines)


def describe_conditioned(study) -> str:
    """Markdown: on each set of maps, how far the promises conditioned on σ_loc miss their executions on average against the most a model's promises may miss in this course, how
    many promise more than their executions' interval allows, and so whether they hold."""
    summary, bound = study.summary(), TARGETS["mean_abs_dp"]
    out = []
    for name, label in SETS.items():
        s = summary[name]["conditioned"]
        holds = s["mean_abs_dp"] <= bound and not s["optimistic"]
        out.append(f"On the {label} maps the promises conditioned on σ_loc miss their executions by "
                   f"{s['mean_abs_dp']:.3f} on average (the course holds a model to {bound:g} at most), and "
                   f"{_how_many(len(s['optimistic']))} more than its execution allows: "
                   f"{'they hold' if holds else 'they do not hold'}.")
    return " ".join(out)


def _how_many(n: int) -> str:
    """``none promises`` / ``one promises`` / ``3 promise``."""
    return "none promises" if n == 0 else "one promises" if n == 1 else f"{n} promise"
