"""The paper's results, computed: the examples' distinct plans and their executions (§V, Figs. 7–9).

Executing plans many times is the expensive part, so :func:`execution_study` keeps its results in
``data/executions_<example>.csv`` (schema in ``data/EXECUTIONS.md``).  A cached table is used only
when it was made for exactly the same plans (each plan's μ, probability and time), the same number
of runs and the same seed; otherwise the study is run again and the file rewritten.  Pass
``fresh=True`` (``rdkbook reproduce --fresh``) to always recompute.
"""

from __future__ import annotations

from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .examples import Example, distinct_plans, sweep, turning_time, walking_time
from .execute import monte_carlo
from .io import write_csv_atomic
from .paths import data_dir
from .planner import Plan
from .success import clopper_pearson

__all__ = ["ExamplePlans", "example_plans", "risk_levels", "execution_study", "study_summary", "DATA_DIR",
           "EXECUTION_COLUMNS"]

DATA_DIR = data_dir()
EXECUTION_COLUMNS = ("example", "plan", "mu", "plan_key", "predicted_p", "predicted_time_s", "seed",
                     "localisation_sigma", "run", "success", "collided", "completed", "time_s")


@dataclass(frozen=True)
class ExamplePlans:
    """The distinct plans of an example's μ sweep, fastest first.

    Attributes
    ----------
    example : Example
    mus : tuple of float
        The μ at which each plan first appeared.
    plans : tuple of Plan
    sweep : tuple of (μ, Plan)
        Every plan of the sweep (for Pareto fronts and sliders).
    """

    example: Example
    mus: tuple[float, ...]
    plans: tuple[Plan, ...]
    sweep: tuple[tuple[float, Plan], ...]

    def table(self) -> pd.DataFrame:
        """One row per distinct plan: μ, time (walking, turning, total), P, cost, segments."""
        rows = []
        for i, (mu, p) in enumerate(zip(self.mus, self.plans), start=1):
            rows.append({"plan": i, "mu": mu, "p_success": p.p_success, "time_s": p.time,
                         "walking_s": walking_time(p), "turning_s": turning_time(p),
                         "slow_m": sum(s.length for s in p.segments if s.controller == "slow"),
                         "fast_m": sum(s.length for s in p.segments if s.controller == "fast")})
        return pd.DataFrame(rows).set_index("plan")


def example_plans(example: Example, mus=None, planner=None) -> ExamplePlans:
    """Sweep μ on an example and keep the distinct plans (:func:`rdkbook.examples.distinct_plans`)."""
    from .examples import MU_SWEEP

    planner = planner if planner is not None else example.planner()
    results = sweep(planner, example.start, example.goal, MU_SWEEP if mus is None else mus)
    kept = distinct_plans(results)
    return ExamplePlans(example, tuple(m for m, _ in kept), tuple(p for _, p in kept), tuple(results))


def risk_levels(plans: ExamplePlans) -> dict[str, int]:
    """Indices of the high-, medium- and low-risk plans (Fig. 9): the fastest, the safest, and the
    distinct plan whose probability of success lies closest to halfway between them."""
    p = np.array([q.p_success for q in plans.plans])
    if len(p) < 3:
        raise ValueError(f"{plans.example.name}: the sweep found {len(p)} distinct plans; three are needed")
    target = (p[0] + p[-1]) / 2
    middle = 1 + int(np.argmin(np.abs(p[1:-1] - target)))
    return {"high": 0, "medium": middle, "low": len(p) - 1}


def _plan_key(mu: float, plan: Plan) -> str:
    return f"{mu:.6g}|{plan.p_success:.6f}|{plan.time:.4f}"


def execution_study(
    plans: ExamplePlans,
    indices=None,
    *,
    runs: int = 200,
    seed: int = 0,
    executor: Executor | None = None,
    jobs: int | None = None,
    cache: bool = True,
    fresh: bool = False,
    path: str | Path | None = None,
) -> pd.DataFrame:
    """Execute the chosen plans ``runs`` times each on the example's world (cached), with the
    example's localisation error (:attr:`rdkbook.examples.Example.localisation_sigma`).

    Parameters
    ----------
    plans : ExamplePlans
    indices : sequence of int, optional
        Which of ``plans.plans`` (default: all).
    runs, seed : int
        Runs per plan; run ``r`` of plan ``i`` is seeded from ``(seed + 1000 i, r)``.
    executor, jobs
        Passed to :func:`rdkbook.execute.monte_carlo`.
    cache : bool
        Read and write ``data/executions_<example>.csv``.
    fresh : bool
        Ignore a cached table.
    path : path, optional
        Another cache file.

    Returns
    -------
    pandas.DataFrame
        One row per execution, columns :data:`EXECUTION_COLUMNS`.
    """
    ex = plans.example
    indices = list(range(len(plans.plans))) if indices is None else list(indices)
    keys = {i: _plan_key(plans.mus[i], plans.plans[i]) for i in indices}
    path = Path(path) if path is not None else DATA_DIR / f"executions_{ex.name}.csv"
    if cache and not fresh and path.exists():
        cached = pd.read_csv(path)
        ok = (set(cached["plan"]) == {i + 1 for i in indices}
              and all(set(cached.loc[cached["plan"] == i + 1, "plan_key"]) == {keys[i]} for i in indices)
              and (cached.groupby("plan")["run"].nunique() == runs).all() and set(cached["seed"]) == {seed}
              and "localisation_sigma" in cached and set(cached["localisation_sigma"]) == {ex.localisation_sigma})
        if ok:
            return cached
    frames = []
    for i in indices:
        plan = plans.plans[i]
        executions = monte_carlo(plan, ex.world, runs, seed=seed + 1000 * i, executor=executor, jobs=jobs,
                                 localisation_sigma=ex.localisation_sigma)
        frames.append(pd.DataFrame({
            "example": ex.name, "plan": i + 1, "mu": plans.mus[i], "plan_key": keys[i],
            "predicted_p": plan.p_success, "predicted_time_s": plan.time, "seed": seed,
            "localisation_sigma": ex.localisation_sigma, "run": [e.run for e in executions], "success": [e.success for e in executions],
            "collided": [e.collided for e in executions], "completed": [e.completed for e in executions],
            "time_s": [e.time for e in executions],
        }))
    table = pd.concat(frames, ignore_index=True)
    if cache:
        write_csv_atomic(table, path, "%.6g")
        return pd.read_csv(path)  # the same types whether computed now or read from the cache
    return table


def study_summary(table: pd.DataFrame, confidence: float = 0.95) -> pd.DataFrame:
    """Per plan: predicted P and time, executed success rate with its exact interval, times."""
    rows = []
    for plan, g in table.groupby("plan"):
        k, n = int(g["success"].sum()), len(g)
        low, high = clopper_pearson(k, n, confidence)
        ok = g[g["success"].astype(bool)]
        rows.append({"plan": plan, "mu": float(g["mu"].iloc[0]), "predicted_p": float(g["predicted_p"].iloc[0]),
                     "success_rate": k / n, "success_low": float(low), "success_high": float(high), "runs": int(n),
                     "predicted_time_s": float(g["predicted_time_s"].iloc[0]),
                     "executed_time_s": float(ok["time_s"].mean()) if len(ok) else float("nan"),
                     "executed_time_sd": float(ok["time_s"].std()) if len(ok) > 1 else float("nan")})
    return pd.DataFrame(rows).set_index("plan")

