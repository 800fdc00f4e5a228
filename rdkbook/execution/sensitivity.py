"""How the plans and their calibration depend on the turn-in-place rate (§III-C, §IV-C).

The simulated turn-in-place gait of Table I turns at about 0.21 rad/s — a 45° corner takes 2.5 s
beyond θ_max — which makes corners the dearest thing in our plans.  :func:`turn_rate_study` swaps
in two faster turn-in-place gaits (same Buehler clock, shorter period and wider stance sweep), and
for each rate re-measures everything the rate touches: the yaw rate ω itself, the post-corner
trials (the corner table of the success model), the plans of Example 1 (corners charged at the
measured ω) and their executions.  The steady sections do not involve turning in place and are
shared.

The study is cached in ``data/sensitivity_turn_rate.csv``, keyed by behaviour (:func:`_fingerprint`:
the robot, the executor, the trials, the success estimate and the planner, each from canonical
runs); ``rdkbook reproduce --fresh`` rewrites it.  Unlike the execution studies, the cached rows
hold the plans' predictions too: re-planning needs each rate's corner trials (456 runs), more than a
notebook can afford, and the key covers everything the predictions depend on.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd

from ..paths import data_dir
from ..robot.gait import TURN_IN_PLACE, GaitParams

__all__ = ["TURN_GAITS", "turn_rate_study", "SENSITIVITY_PATH"]

#: Turn-in-place gaits by nominal yaw rate [rad/s]: Table I's, and two faster ones found by a search
#: over period, stance time and stance angle with :func:`rdkbook.robot.calibration.measure_turn_in_place`.
TURN_GAITS: dict[float, GaitParams] = {
    0.2: TURN_IN_PLACE,
    0.6: GaitParams("turn_in_place_0.6", stance_time=0.36, period=0.6, stance_angle=0.68, leg_offset=-0.2),
    1.2: GaitParams("turn_in_place_1.2", stance_time=0.36, period=0.6, stance_angle=1.11, leg_offset=-0.2),
}
SENSITIVITY_PATH = data_dir() / "sensitivity_turn_rate.csv"


def _model_with_corners(turn_gait: GaitParams, seed: int, runs: int):
    """The shipped steady, switch and enter sections (carpet and rocky) with every kind of corner run (lone, in an
    arc or a zig-zag, from rest) measured with ``turn_gait``."""
    from ..risk.success import estimate_success
    from ..risk.trials import CORNER_PROTOCOLS, characterize, read_trials

    corner_trials = characterize(runs, terrains=("carpet", "rocky"), seed=seed, turn_gait=turn_gait,
                                 protocols=CORNER_PROTOCOLS)
    corner_trials["run"] += 1000  # apart from the shipped runs' ids
    shipped = read_trials()
    steady = shipped[shipped["terrain"].isin(["carpet", "rocky"]) & shipped["protocol"].isin(["steady", "switch", "enter"])]
    return estimate_success(pd.concat([steady, corner_trials], ignore_index=True)).model()


def _fingerprint(rates, runs: int, seed: int, trial_runs: int) -> str:
    """What the whole study depends on, by behaviour: how the robot and the executor behave with each
    rate's controllers (:func:`rdkbook.execution.fingerprint.executor_fingerprint`), how trials
    become a success table (:func:`rdkbook.risk.fingerprint.risk_fingerprint`), how the planner
    plans (:func:`rdkbook.planning.fingerprint.planner_fingerprint`) and what its plans promise
    (:func:`rdkbook.planning.fingerprint.promise_fingerprint`: the table keeps them), the shipped trials, the turn
    gaits and the study's sizes."""
    import hashlib

    from ..planning.fingerprint import planner_fingerprint, promise_fingerprint
    from ..risk.fingerprint import risk_fingerprint
    from ..risk.trials import DEFAULT_TRIALS_PATH
    from .fingerprint import executor_fingerprint

    h = hashlib.sha256()
    for rate in rates:
        h.update(executor_fingerprint(_controllers(TURN_GAITS[rate])).encode())
    h.update(risk_fingerprint().encode())
    h.update(planner_fingerprint().encode())
    h.update(promise_fingerprint().encode())
    h.update(Path(DEFAULT_TRIALS_PATH).read_bytes())
    h.update(repr(([TURN_GAITS[r] for r in rates], tuple(rates), runs, seed, trial_runs)).encode())
    return h.hexdigest()[:16]


def _controllers(gait: GaitParams) -> dict:
    """The shipped controllers with another turn-in-place gait."""
    from ..robot.controller import CONTROLLERS

    return {name: dataclasses.replace(c, turn_gait=gait) for name, c in CONTROLLERS.items()}


def study_stream(rate: float, plan: int) -> str:
    """The random stream of plan ``plan`` (1-based) at turn rate ``rate`` (:mod:`rdkbook.seeding`)."""
    return f"turn-rate study {rate:g} rad/s, plan {plan}"


def turn_rate_study(rates=(0.2, 0.6, 1.2), *, runs: int = 100, seed: int = 0, trial_runs: int = 38,
                    fresh: bool = False, write: bool = False, path: str | Path | None = None,
                    jobs: int | None = None) -> pd.DataFrame:
    """Example 1's distinct plans and their executions at each turn-in-place rate.

    Returns one row per (rate, plan): ``rate`` (nominal), ``turn_rate`` (measured ω), ``plan``,
    ``mu``, ``runs``, ``p_predicted``, ``p_executed``, ``ci_low``, ``ci_high``, ``time_planned_s``,
    ``time_executed_s``, ``corners`` (turns in place of the plan), ``study_key`` (everything the
    study depends on; a cached table with another key is recomputed, never used).
    """
    from ..planning.examples import example_1
    from ..risk.success import clopper_pearson
    from ..robot.calibration import measure_turn_in_place
    from .execute import monte_carlo
    from .results import example_plans

    rates = tuple(rates)
    unknown = [r for r in rates if r not in TURN_GAITS]
    if unknown:
        raise ValueError(f"turn rates {unknown} have no gait; choose from {sorted(TURN_GAITS)}")
    path = Path(path) if path is not None else SENSITIVITY_PATH
    key = _fingerprint(rates, runs, seed, trial_runs)
    if path.exists() and not fresh:
        cached = pd.read_csv(path, dtype={"study_key": str})
        if len(cached) and (cached["study_key"] == key).all() and tuple(sorted(set(cached["rate"]))) == tuple(sorted(rates)):
            return cached
    rows = []
    ex = example_1()
    for rate in rates:
        gait = TURN_GAITS[rate]
        controllers = _controllers(gait)
        omega = measure_turn_in_place(gait, seed=400).yaw_rate
        params = dataclasses.replace(ex.params, turn_rate=float(omega), turn_overhead=gait.period / 4)
        model = _model_with_corners(gait, seed, trial_runs)
        plans = example_plans(dataclasses.replace(ex, params=params), planner=ex.planner(model, params))
        for i, (mu, p) in enumerate(zip(plans.mus, plans.plans)):
            executions = monte_carlo(p, ex.world, runs, seed=seed, stream=study_stream(rate, i + 1), localisation_sigma=0.0,
                                     controllers=controllers, jobs=jobs)
            ok = [e for e in executions if e.success]
            lo, hi = clopper_pearson(len(ok), runs)
            rows.append({"rate": rate, "turn_rate": float(omega), "plan": i + 1, "mu": mu, "runs": runs,
                         "p_predicted": p.p_success, "p_executed": len(ok) / runs, "ci_low": float(lo),
                         "ci_high": float(hi), "time_planned_s": p.time,
                         "time_executed_s": float(np.mean([e.time for e in ok])) if ok else float("nan"),
                         "corners": sum(1 for s in p.segments if s.controller == "turn_in_place"),
                         "study_key": key})
    table = pd.DataFrame(rows)
    if write:
        from ..io import write_csv_atomic

        write_csv_atomic(table, path, "%.6g")
        return pd.read_csv(path, dtype={"study_key": str})
    # the same numbers as the table read back from the cache, so a notebook prints the same whether the
    # study was cached or recomputed
    from ..io import as_written

    return as_written(table, "%.6g", dtype={"study_key": str})
