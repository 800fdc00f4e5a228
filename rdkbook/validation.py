"""Do plans keep their promises?  Predicted against executed success and time (§IV-B, §IV-C, §V).

A plan *says* how likely it is to succeed (eq. 7, ``∏ P(S̃_i)``) and how long it takes (``Σ t_i``,
corners included).  :func:`validate` executes every distinct plan of Example 1 (Fig. 7) and the
high-, medium- and low-risk plans of Example 3 (Fig. 9) on the simulator (cached studies,
:func:`rdkbook.results.execution_study`) and sets each promise beside what execution gave:

- ``p_executed`` with its 95 % Clopper–Pearson interval; a plan is **optimistic** when its
  prediction lies above the interval's top (plus 0.03);
- ``time_executed_s``, the mean time of the successful runs, against ``time_planned_s``.

``rdkbook validate`` prints the same object (:func:`validation_json`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["PlanCheck", "Validation", "validate", "validation_json", "rough_length", "TARGETS"]

#: The issue's targets: optimism allowance over the interval's top, mean and largest |ΔP|, and the
#: largest relative time error.
TARGETS = {"optimism": 0.03, "mean_abs_dp": 0.08, "max_abs_dp": 0.15, "time_rel": 0.15}


def rough_length(plan, smoothest: str) -> float:
    """Planned length [m] on terrain other than ``smoothest`` (the map's smoothest terrain)."""
    return float(sum(s.length for s in plan.segments if s.length > 0 and s.terrain != smoothest))


@dataclass(frozen=True)
class PlanCheck:
    """One plan's promise and what execution gave."""

    example: str
    label: str
    mu: float
    runs: int
    p_predicted: float
    p_executed: float
    p_executed_ci: tuple[float, float]
    time_planned_s: float
    time_executed_s: float
    length_m: float
    rough_length_m: float

    @property
    def optimistic(self) -> bool:
        """The prediction lies above the executed interval's top by more than the allowance."""
        return self.p_predicted > self.p_executed_ci[1] + TARGETS["optimism"]

    @property
    def time_error(self) -> float:
        """``(planned − executed) / executed`` (NaN when no run succeeded)."""
        return (self.time_planned_s - self.time_executed_s) / self.time_executed_s

    def to_dict(self) -> dict:
        return {"example": self.example, "label": self.label, "mu": self.mu, "runs": self.runs,
                "p_predicted": self.p_predicted, "p_executed": self.p_executed,
                "p_executed_ci": list(self.p_executed_ci), "time_planned_s": self.time_planned_s,
                "time_executed_s": self.time_executed_s, "length_m": self.length_m,
                "rough_length_m": self.rough_length_m}


@dataclass(frozen=True)
class Validation:
    """Every checked plan, and the turn-in-place rate the planner charged."""

    plans: tuple[PlanCheck, ...]
    turn_rate: float

    @property
    def mean_abs_dp(self) -> float:
        return float(np.mean([abs(c.p_predicted - c.p_executed) for c in self.plans]))

    @property
    def max_abs_dp(self) -> float:
        return float(np.max([abs(c.p_predicted - c.p_executed) for c in self.plans]))

    @property
    def max_time_error(self) -> float:
        return float(np.nanmax([abs(c.time_error) for c in self.plans]))

    def summary(self) -> dict:
        """The targets and how close the plans came."""
        return {"optimistic": [f"{c.example} {c.label}" for c in self.plans if c.optimistic],
                "mean_abs_dp": self.mean_abs_dp, "max_abs_dp": self.max_abs_dp,
                "max_time_error": self.max_time_error, "targets": dict(TARGETS)}

    def to_dict(self) -> dict:
        return {"plans": [c.to_dict() for c in self.plans], "turn_rate": self.turn_rate,
                "summary": self.summary()}


def _checks(plans, indices, labels, summary) -> list[PlanCheck]:
    out = []
    ex = plans.example
    smoothest = ex.world.terrains[0]
    for i, label in zip(indices, labels):
        row = summary.loc[i + 1]
        plan = plans.plans[i]
        rough = rough_length(plan, smoothest)
        out.append(PlanCheck(ex.name, label, float(plans.mus[i]), int(row["runs"]), float(plan.p_success),
                             float(row["success_rate"]), (float(row["success_low"]), float(row["success_high"])),
                             float(plan.time), float(row["executed_time_s"]),
                             float(sum(s.length for s in plan.segments)), rough))
    return out


def validate(runs: int = 200, *, fresh: bool = False, seed: int = 0, executor=None, jobs: int | None = None,
             write: bool = False) -> Validation:
    """Predicted against executed success and time for Examples 1 and 3 (see the module docstring).

    Parameters
    ----------
    runs : int
        Executions per plan (≥ 200 for the issue's targets).
    fresh : bool
        Execute again even where a cached study matches.
    seed : int
    executor, jobs
        Where the Monte Carlo runs (:func:`rdkbook.execute.monte_carlo`).
    write : bool
        Rewrite the shipped studies in ``data/`` (``rdkbook reproduce --fresh`` does).
    """
    from .examples import example_1, example_3
    from .results import example_plans, execution_study, risk_levels, study_summary

    if not (isinstance(runs, (int, np.integer)) and runs >= 1):
        raise ValueError(f"runs={runs!r} must be a positive integer")
    checks: list[PlanCheck] = []
    ex1 = example_plans(example_1())
    s1 = study_summary(execution_study(ex1, runs=runs, seed=seed, fresh=fresh, write=write, executor=executor,
                                       jobs=jobs))
    checks += _checks(ex1, range(len(ex1.plans)), [f"({i + 1})" for i in range(len(ex1.plans))], s1)
    ex3 = example_plans(example_3())
    levels = risk_levels(ex3)
    s3 = study_summary(execution_study(ex3, runs=runs, seed=seed, fresh=fresh, write=write, executor=executor,
                                       jobs=jobs))
    checks += _checks(ex3, list(levels.values()), list(levels), s3)
    return Validation(tuple(checks), float(ex1.example.params.turn_rate))


def validation_json(v: Validation) -> dict:
    """The ``rdkbook validate --json`` object."""
    d = v.to_dict()
    for c in d["plans"]:
        for k, val in c.items():
            if isinstance(val, float) and not math.isfinite(val):
                c[k] = None
    return d
