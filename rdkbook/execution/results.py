"""The paper's results, computed: the examples' distinct plans and their executions (§V, Figs. 7–9).

Executing plans many times is the expensive part, so :func:`execution_study` reads its results
from ``data/executions_<example>.csv`` (schema in ``data/EXECUTIONS.md``).  Each plan's rows carry a
:func:`study_key`: a hash of everything that changes an execution — how the simulated robot and the
executor behave (:func:`simulator_fingerprint`, from canonical rollouts, not from source text), the
world (obstacles, terrain, resolution), the plan's lines and start, the localisation error, the
random stream, the seed and the number of runs.  A cached plan whose key differs is **never used**:
it is executed again in memory.  Predictions are never read from the cache: every row's predicted
P and time are the live plan's.  The shipped tables are written only when asked (``write=True``;
``rdkbook reproduce --fresh``).
"""

from __future__ import annotations

import hashlib
import math
import os
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..io import as_written, write_csv_atomic
from ..paths import data_dir
from ..planning.examples import Example, distinct_plans, sweep, turning_time, walking_time
from ..planning.planner import Plan
from ..risk.success import clopper_pearson
from .execute import monte_carlo

__all__ = ["ExamplePlans", "example_plans", "risk_levels", "execution_study", "study_summary", "DATA_DIR",
           "EXECUTION_COLUMNS", "LASER_COLUMNS", "study_key", "simulator_fingerprint", "study_stream", "study_run",
           "study_batch", "STUDY_BATCH_MAX"]

DATA_DIR = data_dir()
EXECUTION_COLUMNS = ("example", "plan", "mu", "plan_key", "predicted_p", "predicted_time_s", "seed",
                     "localisation_sigma", "run", "success", "collided", "completed", "time_s", "lines_completed",
                     "end_x_m", "end_y_m", "end_theta_rad", "study_key")
#: The columns a study executed with the laser localiser has besides :data:`EXECUTION_COLUMNS`: the
#: largest distance [m] between its estimate and the truth at a scan, and whether that exceeded
#: :attr:`rdkbook.robot.localiser.LocaliserParams.lost_distance` (the localiser lost the robot).
LASER_COLUMNS = ("localisation_error_m", "lost")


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
    """Sweep μ on an example and keep the distinct plans (:func:`rdkbook.planning.examples.distinct_plans`)."""
    from ..planning.examples import MU_SWEEP

    planner = planner if planner is not None else example.planner()
    results = sweep(planner, example.start, example.goal, MU_SWEEP if mus is None else mus)
    kept = distinct_plans(results)
    return ExamplePlans(example, tuple(m for m, _ in kept), tuple(p for _, p in kept), tuple(results))


def risk_levels(plans: ExamplePlans) -> dict[str, int]:
    """Indices of the high-, medium- and low-risk plans (Fig. 9) as the paper describes them (§V-D):
    **high** the fastest ("the fast controller is used throughout"), **low** the safest, and
    **medium** the first plan in between that uses the slow controller ("the slow controller is used
    when moving close to obstacles"); where none does, the one whose P lies closest to halfway
    between the other two."""
    p = np.array([q.p_success for q in plans.plans])
    if len(p) < 3:
        raise ValueError(f"{plans.example.name}: the sweep found {len(p)} distinct plans; three are needed")
    slow = [i for i in range(1, len(p) - 1) if any(s.controller == "slow" for s in plans.plans[i].segments)]
    if slow:
        middle = slow[0]
    else:
        target = (p[0] + p[-1]) / 2
        middle = 1 + int(np.argmin(np.abs(p[1:-1] - target)))
    return {"high": 0, "medium": middle, "low": len(p) - 1}


def _plan_key(mu: float, plan: Plan) -> str:
    return f"{mu:.6g}|{plan.p_success:.6f}|{plan.time:.4f}"


def simulator_fingerprint(controllers=None) -> str:
    """How plans execute, as a hash: :func:`rdkbook.robot.fingerprint.robot_fingerprint` and
    :func:`rdkbook.execution.fingerprint.executor_fingerprint` (canonical rollouts through the
    executor on a small world: a plan with a corner and a change of controller under the laser's
    error, touches of an obstacle and of each of the world's edges)."""
    from .fingerprint import executor_fingerprint

    return executor_fingerprint(controllers)


def study_stream(example: str, plan: Plan) -> str:
    """The random stream of ``plan``'s executions on the map of ``example``: the map's name and the
    lines the robot follows, so that no two plans and no two maps share noise (:mod:`rdkbook.seeding`),
    and the same plan is executed with the same noise whichever model or sweep found it."""
    from ..planning.lines import plan_segments

    lines = repr([(tuple(round(v, 6) for v in s.start), tuple(round(v, 6) for v in s.end), s.controller)
                  for s in plan_segments(plan)])
    return f"{example}, plan {hashlib.sha256(lines.encode()).hexdigest()[:12]}"


def study_key(plan: Plan, world, *, runs: int, seed: int, localisation_sigma: float, controllers=None,
              stream: str = "", localisation: str = "gaussian", localiser=None) -> str:
    """The cache key of one plan's execution study (16 hex digits): :func:`simulator_fingerprint`,
    the world's grids, the plan's execution lines (:func:`rdkbook.planning.lines.plan_segments`) and
    start, ``localisation_sigma``, ``stream``, ``seed`` and ``runs``, and ``localisation`` when it is
    not the Gaussian (:data:`rdkbook.execution.execute.LOCALISATIONS`; the Gaussian studies keep the keys
    they had before there was a choice); with the laser, how the localiser behaves with ``localiser``
    (:func:`rdkbook.execution.fingerprint.localiser_fingerprint`, default settings when None)."""
    from ..planning.lines import plan_segments

    h = hashlib.sha256(simulator_fingerprint(controllers).encode())
    h.update(np.ascontiguousarray(world.obstacle).tobytes())
    h.update(np.ascontiguousarray(world.terrain).tobytes())
    h.update(repr((tuple(world.terrains), float(world.resolution), world.shape)).encode())
    lines = [(s.start, s.end, s.controller) for s in plan_segments(plan)]
    h.update(repr((lines, tuple(plan.start), float(localisation_sigma), str(stream), int(seed), int(runs))).encode())
    if localisation != "gaussian":
        from .execute import LOCALISATIONS

        if localisation not in LOCALISATIONS:
            raise ValueError(f"localisation={localisation!r}; expected one of {', '.join(LOCALISATIONS)}")
        h.update(f"localisation {localisation}".encode())
        if localisation == "laser":
            from .fingerprint import localiser_fingerprint

            h.update(localiser_fingerprint(localiser).encode())
    return h.hexdigest()[:16]


def study_run(plans: ExamplePlans, index: int, run: int, *, seed: int = 0, keep_trajectory: bool = True):
    """Run ``run`` of plan ``index`` (0-based) of ``plans``' execution study, executed again: the same
    stream, seed and localisation error as :func:`execution_study`, so it is that study's row."""
    from .execute import execute_plan

    ex = plans.example
    return execute_plan(plans.plans[index], ex.world, seed=seed, run=run, stream=study_stream(ex.name, plans.plans[index]),
                        localisation_sigma=ex.localisation_sigma, keep_trajectory=keep_trajectory)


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
    write: bool = False,
    path: str | Path | None = None,
    controllers=None,
    stream_of=None,
    localisation: str = "gaussian",
    localiser=None,
    engine: str | None = None,
) -> pd.DataFrame:
    """Execute the chosen plans ``runs`` times each on the example's world, with the example's
    localisation error (:attr:`rdkbook.planning.examples.Example.localisation_sigma`), reusing a cached
    table where its :func:`study_key` matches.

    Parameters
    ----------
    plans : ExamplePlans
    indices : sequence of int, optional
        Which of ``plans.plans`` (default: all).
    runs, seed : int
        Runs per plan; run ``r`` of plan ``i`` draws from the stream :func:`study_stream` of
        ``(seed, r)``.
    executor, jobs
        Passed to :func:`rdkbook.execution.execute.monte_carlo`.
    cache : bool
        Read the cached table (``data/executions_<example>.csv`` or ``path``).
    fresh : bool
        Ignore the cache: execute every plan.
    write : bool
        Write the table to ``path`` (default the shipped cache) — an explicit regeneration.
    path : path, optional
        Another cache file.
    controllers : dict, optional
        Controllers by name for the execution (default :data:`rdkbook.robot.controller.CONTROLLERS`).
    stream_of : callable, optional
        ``stream_of(i)``: the random stream of plan ``i`` (default :func:`study_stream` of the
        example and the plan).
    localisation : str
        The position estimate the robot follows (:data:`rdkbook.execution.execute.LOCALISATIONS`):
        the example's Gaussian error (default), the laser localiser (its ``localisation_sigma``
        column is NaN) or the ground truth (0).  Only the Gaussian studies are shipped; ``write``
        with another must name its own ``path``.
    localiser : rdkbook.robot.localiser.LocaliserParams, optional
        The laser localiser's settings (default its defaults); part of the key.
    engine : {"batched", "robot"}, optional
        How the runs are executed (:func:`rdkbook.execution.execute.monte_carlo`): by default the
        batched engine, many robots in one ``Space`` (:func:`study_batch` of them), and one robot at
        a time with the laser localiser, which the batch does not have.  Both give the same runs to
        the bit, so the engine is not part of the key.

    Returns
    -------
    pandas.DataFrame
        One row per execution, columns :data:`EXECUTION_COLUMNS`, and with the laser
        :data:`LASER_COLUMNS` after them (how far the localiser strayed, and whether it lost the robot).
    """
    from .execute import LOCALISATIONS

    ex = plans.example
    if localisation not in LOCALISATIONS:
        raise ValueError(f"localisation={localisation!r}; expected one of {', '.join(LOCALISATIONS)}")
    if write and path is None and localisation != "gaussian":
        raise ValueError(f"the shipped execution studies are the Gaussian localisation's; write the "
                         f"{localisation!r} study to a path of its own")
    sigma = {"gaussian": ex.localisation_sigma, "none": 0.0, "laser": math.nan}[localisation]
    engine = engine if engine is not None else "robot" if localisation == "laser" else "batched"
    indices = list(range(len(plans.plans))) if indices is None else list(indices)
    path = Path(path) if path is not None else DATA_DIR / f"executions_{ex.name}.csv"
    streams = {i: (stream_of(i) if stream_of is not None else study_stream(ex.name, plans.plans[i])) for i in indices}
    keys = {i: study_key(plans.plans[i], ex.world, runs=runs, seed=seed,
                         localisation_sigma=0.0 if localisation == "laser" else sigma,
                         controllers=controllers, stream=streams[i], localisation=localisation, localiser=localiser)
            for i in indices}
    columns = list(EXECUTION_COLUMNS) + (list(LASER_COLUMNS) if localisation == "laser" else [])
    cached = None
    if cache and not fresh and path.exists():
        cached = pd.read_csv(path, dtype={"study_key": str})
        if not set(columns) <= set(cached.columns):  # a table without a column of this study
            cached = None
    frames = []
    for i in indices:
        if cached is not None:
            # by key alone: the key covers everything the executions depend on, so the same path
            # found by another model or at another place in a sweep reuses them
            rows = cached[cached["study_key"] == keys[i]].drop_duplicates("run").loc[:, columns]
            if len(rows) == runs and set(rows["run"]) == set(range(runs)):
                # the executions are the cache's; the predictions are the live plan's
                plan = plans.plans[i]
                frames.append(rows.assign(plan=i + 1, mu=plans.mus[i], plan_key=_plan_key(plans.mus[i], plan),
                                          predicted_p=plan.p_success, predicted_time_s=plan.time))
                continue
        plan = plans.plans[i]
        executions = monte_carlo(plan, ex.world, runs, seed=seed, stream=streams[i], executor=executor, jobs=jobs,
                                 localisation_sigma=0.0 if localisation == "laser" else sigma, controllers=controllers,
                                 localisation=localisation, localiser=localiser, engine=engine,
                                 batch=study_batch(runs, jobs, executor) if engine == "batched" else 10)
        laser = ({"localisation_error_m": [e.localisation_error for e in executions],
                  "lost": [e.lost for e in executions]} if localisation == "laser" else {})
        frames.append(pd.DataFrame({
            "example": ex.name, "plan": i + 1, "mu": plans.mus[i], "plan_key": _plan_key(plans.mus[i], plan),
            "predicted_p": plan.p_success, "predicted_time_s": plan.time, "seed": seed,
            "localisation_sigma": sigma, "run": [e.run for e in executions],
            "success": [e.success for e in executions], "collided": [e.collided for e in executions],
            "completed": [e.completed for e in executions], "time_s": [e.time for e in executions],
            "lines_completed": [e.lines_completed for e in executions],
            "end_x_m": [e.end_pose[0] for e in executions], "end_y_m": [e.end_pose[1] for e in executions],
            "end_theta_rad": [e.end_pose[2] for e in executions],
            "study_key": keys[i], **laser,
        }))
    table = pd.concat(frames, ignore_index=True).loc[:, columns]
    if write:
        write_csv_atomic(table, path, "%.6g")
        return pd.read_csv(path, dtype={"study_key": str})  # the same types whether computed now or read from the cache
    return as_written(table, "%.6g", dtype={"study_key": str})  # the same types as a table read back from CSV


#: The most robots the batched engine puts in one ``Space`` for a study (``docs/benchmarks.md``: 32 to 64
#: run fastest per core; with more the broad phase pairs every robot with every other).
STUDY_BATCH_MAX = 64


def study_batch(runs: int, jobs: int | None = None, executor=None) -> int:
    """Robots per ``Space`` for a study of ``runs`` runs on ``jobs`` workers: the runs split evenly into
    as few batches as keep every worker busy, each of at most :data:`STUDY_BATCH_MAX` (100 runs on 2
    workers: 2 batches of 50; 200 runs: 4 of 50).  With an ``executor`` of unknown size, or ``jobs``
    unset, as many workers as this machine has cores."""
    workers = 1 if jobs == 1 and executor is None else (jobs or os.cpu_count() or 1)
    tasks = workers * math.ceil(runs / (workers * STUDY_BATCH_MAX))
    return max(1, math.ceil(runs / tasks))


def study_summary(table: pd.DataFrame, confidence: float = 0.95) -> pd.DataFrame:
    """Per plan: predicted P and time, executed success rate with its exact interval, times; with the
    laser localiser's columns (:data:`LASER_COLUMNS`), how many runs it lost the robot in
    (``lost_runs``) and the largest error of the estimate (``localisation_error_m``)."""
    rows = []
    for plan, g in table.groupby("plan"):
        k, n = int(g["success"].sum()), len(g)
        low, high = clopper_pearson(k, n, confidence)
        ok = g[g["success"].astype(bool)]
        rows.append({"plan": plan, "mu": float(g["mu"].iloc[0]), "predicted_p": float(g["predicted_p"].iloc[0]),
                     "success_rate": k / n, "success_low": float(low), "success_high": float(high), "runs": int(n),
                     "predicted_time_s": float(g["predicted_time_s"].iloc[0]),
                     "executed_time_s": float(ok["time_s"].mean()) if len(ok) else float("nan"),
                     "executed_time_sd": float(ok["time_s"].std()) if len(ok) > 1 else float("nan"),
                     **({"lost_runs": int(g["lost"].astype(bool).sum()),
                         "localisation_error_m": float(g["localisation_error_m"].max())} if "lost" in g else {})})
    return pd.DataFrame(rows).set_index("plan")

