"""Tables and paragraphs of chapter 10 (localisation that depends on where the robot is, §VI), rendered
from the buffer study (:func:`rdkbook.execution.localisation_study.buffer_study`).

Every number they state comes from the study passed in, so that the notebook's cells stay short:

- :func:`buffer_study_table`: every model's promises against the executions, on the tuning and the
  held-out maps;
- :func:`describe_conditioned`: whether the promises conditioned on σ_loc hold, held to the course's
  bounds (:data:`rdkbook.execution.validation.TARGETS`);
- :func:`piece_levels_table` and :func:`describe_diagnosis`: where they miss on the tuning maps, piece
  by piece (:mod:`rdkbook.execution.localisation_diagnosis`).
"""

from __future__ import annotations

from ..execution.validation import TARGETS

__all__ = ["buffer_study_table", "describe_conditioned", "piece_levels_table", "describe_diagnosis"]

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


def piece_levels_table(pieces, levels) -> str:
    """Markdown: one row per at-risk piece (:func:`rdkbook.execution.localisation_diagnosis.piece_levels`)
    — its clearance and σ_loc, each level's own promise of it (``levels`` [m], the columns), the
    promise made (the fitted levels at σ_loc) and the runs that passed it of those that reached it."""
    head = " | ".join(f"{100 * s:g} cm" for s in levels)
    lines = [f"| map | plan | piece | δ [cm] | σ_loc [cm] | {head} | promised | passed |",
             "|---|---|---|---|---|" + "---|" * len(levels) + "---|---|"]
    for q in pieces:
        own = " | ".join(f"{p:.3f}" for p in q.own)
        lines.append(f"| {q.map} | {q.label} | {q.kind}, {q.controller} | {100 * q.clearance_m:.1f} | "
                     f"{100 * q.sigma_mean_m:.2f} | {own} | {q.promised:.3f} | {q.passed} of {q.entered} |")
    return "\n".join(lines)


def _pooled(errors):
    """Per σ_loc band over several :class:`LocaliserErrors`: ``{band: (scans, rms σ_loc, rms error)}``."""
    out: dict = {}
    for e in errors:
        for band, n, p, m in zip(e.bands, e.scans, e.predicted, e.measured):
            a = out.setdefault(band, [0, 0.0, 0.0])
            a[0] += n
            a[1] += n * p * p
            a[2] += n * m * m
    return {b: (n, (sp / n) ** 0.5, (sm / n) ** 0.5) for b, (n, sp, sm) in sorted(out.items())}


def _band_name(band) -> str:
    lo, hi = band
    if lo == 0:
        return f"under {100 * hi:g} cm"
    return f"over {100 * lo:g} cm" if hi == float("inf") else f"{100 * lo:g}–{100 * hi:g} cm"


def describe_diagnosis(errors, checks, trial_correlation_time: float | None = None) -> str:
    """Markdown: σ_loc against the laser localiser's measured error band by band and the error's
    correlation time (``errors``, :class:`rdkbook.execution.localisation_diagnosis.LocaliserErrors`,
    pooled), then each level's own promise against executions steered by that level's own error
    (``checks``, :class:`~rdkbook.execution.localisation_diagnosis.GaussianCheck`), and what follows."""
    import inspect

    from ..robot.controller import Localisation

    if trial_correlation_time is None:
        trial_correlation_time = inspect.signature(Localisation).parameters["correlation_time"].default
    pooled = _pooled(errors)
    bands = "; ".join(f"σ_loc {_band_name(b)}: {100 * p:.2f} cm predicted, {100 * m:.2f} cm measured ({n} scans)"
                      for b, (n, p, m) in pooled.items())
    times = [e.correlation_time for e in errors]
    runs = sum(e.runs for e in errors)
    out = [f"Along {runs} laser executions of the tuning maps' fastest plans, per position component: {bands}."]
    held = [b for b, (n, p, m) in pooled.items() if 0.8 <= m / p <= 1.25]
    strays = [(b, m / p) for b, (n, p, m) in pooled.items() if m / p > 1.25]
    if held:
        out.append(f"σ_loc is within a quarter of the measured error in {len(held)} of the {len(pooled)} bands"
                   + (f"; where σ_loc is {_band_name(strays[-1][0])}, in the open, the localiser strays "
                      f"{strays[-1][1]:.1f} times further than it says (there it can lose the robot)." if strays else "."))
    longest = max(times)
    out.append(f"Beside walls the error forgets itself in {min(times):.2f}–{longest:.2f} s (its autocorrelation "
               f"falls below 1/e), against the {trial_correlation_time:g} s of the error the trials were steered by"
               + (": noise more than a bias over a gap." if longest < trial_correlation_time else "."))
    below = [c for c in checks if c.promised < c.interval[0]]
    parts = [f"{c.map} {c.label} at {100 * c.sigma:g} cm made it in {c.successes} of {c.runs} runs "
             f"[{c.interval[0]:.2f}, {c.interval[1]:.2f}] where that level promises {c.promised:.3f}" for c in checks]
    out.append("Steered by the trials' own error, one level's Gaussian everywhere: " + "; ".join(parts) + ".")
    if checks and len(below) == len(checks):
        out.append(f"{'Each of these promises lies' if len(checks) > 1 else 'That promise lies'} below what "
                   "executions steered by the level's own error give: the pessimism left is the promise's at that "
                   "σ (its trials and their replay), not σ_loc's, and not the interpolation between the levels.")
    else:
        out.append(f"{len(below)} of {len(checks)} of these promises lie below their executions' interval.")
    return " ".join(out)
