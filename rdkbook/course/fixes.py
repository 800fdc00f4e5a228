"""What each fix of the first, literal model is worth, computed now (notebook 08, §V-D).

The course's first model followed the paper literally and its plans over-promised.  Notebook 08
lists the seven causes and what fixing each is worth; :func:`describe_fixes` computes every number
of that list from the trials, the success table, Example 1's plans and their validation.  It runs
38 fresh trials from rest and 32 short corner runs (a few seconds).
"""

from __future__ import annotations

import math

import numpy as np

from ..execution.validation import TARGETS
from ..planning.examples import walking_time
from ..risk.success import cut_sections, lateral_deviation
from ..risk.trials import characterize
from .analysis import corner_overshoot

__all__ = ["describe_fixes"]


def _p_stay(pairs, delta: float) -> tuple[float, int]:
    """Of the sections (start error, largest error) that start within ``delta``, the fraction that
    stay within it, and how many started."""
    started = [m for s, m in pairs if s < delta]
    return sum(m < delta for m in started) / max(1, len(started)), len(started)


def describe_fixes(trials, model, plans1, frame1, checks, footprint) -> str:
    """Markdown: one bullet per fix — the rectangle's reach ``e′``, the post-corner table, the map's
    walls, charged corners, the run-up, landing on corners and priced turns — each with its number.

    Parameters
    ----------
    trials : pandas.DataFrame
        The trial table (:func:`rdkbook.risk.trials.read_trials`).
    model : SuccessModel
        The ground-truth success model (``data/success.csv``).
    plans1 : ExamplePlans
        Example 1's distinct plans; ``frame1`` their validation frame
        (:meth:`rdkbook.execution.validation.Validation.frame`).
    checks : sequence of PlanCheck
        Every checked plan (:attr:`rdkbook.execution.validation.Validation.plans`).
    footprint : Footprint
        The RDK's footprint.
    """
    steady = trials[(trials.protocol == "steady") & (trials.along_m >= 0)]
    q95 = steady.groupby(["controller", "terrain"]).heading_error_rad.apply(lambda h: np.percentile(np.abs(h), 95))
    worst = q95.loc[[k for k in q95.index if k[1] in ("carpet", "rocky")]].idxmax()
    reach = float(lateral_deviation(0.0, q95[worst], footprint))
    d, d5 = 0.10, 0.05
    corner = {c: (float(model.p_length(c, "rocky", d)), float(model.p_length(c, "rocky", d, corner=True)))
              for c in model.controllers}
    world = plans1.example.world
    edge = min(min(min(cx, world.width - cx, cy, world.height - cy) for cx, cy in plans1.example.footprint.corners(*pose))
               for q in plans1.plans for pose in q.poses)
    free_err = max(abs(walking_time(q) / t - 1) for q, t in zip(plans1.plans, frame1.executed_time_s) if math.isfinite(t))
    charged_err = float(np.nanmax(np.abs(frame1.time_error)))
    rest = cut_sections(characterize(38, controllers=("fast",), terrains=("carpet",), protocols=("rest",)))
    first = [(a, b) for a, b, k in zip(rest.start_error, rest.max_error, rest.index) if k == 0]
    later = cut_sections(trials[(trials.protocol == "steady") & (trials.controller == "fast")
                                & (trials.terrain == "carpet")])
    p_first, n_first = _p_stay(first, d5)
    p_later, n_later = _p_stay(list(zip(later.start_error, later.max_error)), d5)
    one_gait = corner_overshoot((1.0, 0.78))
    landed = corner_overshoot((1.0, 0.78), land_on_corners=True)
    turn_p = [math.prod(q.piece.p_predicted for q in ch.pieces if q.piece.kind == "turn") for ch in checks]
    unpriced = [(ch.p_predicted / t, ch) for ch, t in zip(checks, turn_p)]
    worst_unpriced = max(abs(p - ch.p_executed) for p, ch in unpriced)
    optimistic_unpriced = sum(p > ch.p_executed_ci[1] + TARGETS["optimism"] for p, ch in unpriced)
    return "\n".join([
        f"- **e′:** the 95th percentile of |heading error| in the steady trials is largest for {worst[0]}/{worst[1]}, "
        f"{math.degrees(q95[worst]):.1f}°; at that yaw, with the line exactly under its centre, the "
        f"{footprint.length:.2f} × {footprint.width:.2f} m rectangle reaches {100 * reach:.1f} cm further to the side "
        "than the planner's δ assumed.",
        f"- **Corners:** a metre on rocky at δ = {100 * d:.0f} cm succeeds with "
        + ", ".join(f"{p:.2f} ({c}, mid-line) against {pc:.2f} (after a corner)" for c, (p, pc) in corner.items()) + ".",
        f"- **The map's edge:** Example 1's plans come within {100 * edge:.1f} cm of the map's edge (a corner of the "
        "footprint); a run that gets closer now fails in the simulator exactly as the planner assumes.",
        "- **Charged corners:** leaving the corners' seconds out (walking time only, as free turns do), Example 1's "
        f"plans would be off the executed times by up to {100 * free_err:.0f} %; with corners charged, by up to "
        f"{100 * charged_err:.0f} %.",
        f"- **Run-up:** fast/carpet at δ = {100 * d5:.0f} cm, the first metre from rest on the line stays in the "
        f"corridor {p_first:.2f} of the time ({n_first} sections), a metre after a run-up {p_later:.2f} ({n_later} "
        "sections).",
        f"- **Landing:** walking one gait (slow/carpet, 45°, 8 runs each), the largest $e'$ after a corner averages "
        f"{one_gait[1.0]:.3f} m from a 1 m run-up and {one_gait[0.78]:.3f} m from 0.78 m; landing on the corner, "
        f"{landed[1.0]:.3f} and {landed[0.78]:.3f} m (`rdkbook.course.corner_overshoot`).",
        f"- **Priced turns:** the same plans with their turns at $P = 1$ would miss their executed success by up to "
        f"{worst_unpriced:.3f}, and {optimistic_unpriced} of them would be optimistic.",
    ])
