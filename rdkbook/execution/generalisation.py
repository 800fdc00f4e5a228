"""Does the model generalise?  Promises held to executions on maps nobody tuned for (§IV-B, §V-D).

Examples 1 and 3 are where the model's choices were made: a development set.  This module holds the
planner to the same standard on maps it has never seen — generated paper-style maps
(:func:`rdkbook.planning.generated.generate`) or a researcher's own — with Example 3's set-up (the
RDK, the laser localisation's 5 cm error, the success table of trials steered by it):

1. sweep μ on the map (:data:`GENERATED_MUS`) and keep its distinct plans, at most
   :data:`MAX_PLANS` spread from fastest to safest (:func:`chosen_plans`);
2. execute each one ``runs`` times (streams of its own: :func:`rdkbook.execution.results.study_stream`), reusing the cached
   executions whose key matches (``data/executions_generated.csv``; predictions are always the live
   plans');
3. set every promise beside its executions, plan by plan and piece by piece
   (:class:`rdkbook.execution.validation.PlanCheck`), and per map the rank correlation of predicted
   and executed P (:class:`MapCheck`).

The seeds are written down once: :data:`DEVELOPMENT_SEEDS` may be looked at while choosing a model;
:data:`TEST_SEEDS` are only measured.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..paths import data_dir

__all__ = ["DEVELOPMENT_SEEDS", "TEST_SEEDS", "GENERATED_MUS", "MAX_PLANS", "GENERATED_STUDY_PATH",
           "generated_example", "map_example", "chosen_plans", "MapCheck", "MapValidation",
           "validate_maps", "spearman", "spearman_ceiling", "CEILING_DRAWS",
           "safety_order_violations"]

#: Seeds of the maps a model may be tuned on: 1000–1011, and from the sixth round of model choices on
#: (the approach to a corner) also 1012–1023, drawn before any choice was made on them.
DEVELOPMENT_SEEDS: tuple[int, ...] = tuple(range(1000, 1024))
#: Seeds of the test maps: measured, never tuned on.
TEST_SEEDS: tuple[int, ...] = tuple(range(2000, 2020))
#: The μ of a generated map's sweep.
GENERATED_MUS: tuple[float, ...] = (0.0, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0)
#: Plans executed per map, at most.
MAX_PLANS = 5
#: The cached executions of the generated maps.
GENERATED_STUDY_PATH = data_dir() / "executions_generated.csv"


def generated_example(seed: int):
    """The :class:`rdkbook.planning.examples.Example` of generated map ``seed``, with Example 3's set-up."""
    from ..planning.generated import generate

    g = generate(seed)
    return map_example(g.map, g.start, g.goal, name=f"generated_{seed}",
                       description=f"generated map {seed} ({g.layout}): {'; '.join(g.features)}")


def map_example(m, start, goal, *, name: str | None = None, description: str = "", success_table: str | None = None,
                localisation_sigma: float | None = None):
    """A planning problem on any map, with Example 3's set-up unless told otherwise: the RDK's
    footprint, the default lattice, the laser localisation's error and its success table
    (``success_table`` may name another table: a file in ``data/`` or a path).  With another table
    the robot localises exactly (as the shipped ``success.csv``'s trials were steered) unless
    ``localisation_sigma`` [m] says otherwise: give the error your table's trials were steered with."""
    from ..planning.examples import Example
    from ..planning.lattice import RDK_FOOTPRINT, LatticeParams
    from ..robot.controller import LOCALISATION_SIGMA

    laser = success_table is None
    return Example(name or m.name or "map", m, m, tuple(start), tuple(goal), RDK_FOOTPRINT, LatticeParams(), 0.0,
                   description, LOCALISATION_SIGMA if localisation_sigma is None and laser
                   else float(localisation_sigma or 0.0), "success_laser.csv" if laser else str(success_table))


def chosen_plans(n: int, k: int = MAX_PLANS) -> list[int]:
    """Which of ``n`` distinct plans (fastest first) to execute: all when ``n ≤ k``, else the fastest,
    the safest and evenly spaced ones between."""
    if n <= k:
        return list(range(n))
    return sorted({int(round(v)) for v in np.linspace(0, n - 1, k)})


def spearman(predicted, executed) -> float:
    """Spearman's rank correlation (average ranks for ties); NaN for fewer than 3 plans or no spread."""
    x, y = np.asarray(predicted, dtype=float), np.asarray(executed, dtype=float)
    if len(x) < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return math.nan
    from scipy.stats import rankdata

    rx, ry = rankdata(x), rankdata(y)
    # to 12 places: a few plans' ranks give exact fractions (five plans, one pair swapped: 0.9), which
    # the correlation's floating point misses by an ulp or two (0.8999999999999998, "below 0.9")
    return round(float(np.corrcoef(rx, ry)[0, 1]), 12)


#: How many re-executions :func:`spearman_ceiling` draws.
CEILING_DRAWS = 400


def spearman_ceiling(executed, runs, *, key: str = "", draws: int = CEILING_DRAWS) -> float:
    """How high Spearman's correlation can be measured with these executions: the median, over
    ``draws`` re-executions (each plan's successes drawn again, binomially, at its executed rate,
    with as many runs), of the correlation of a model that knew every plan's rate exactly with what
    the re-execution measured.  Plans whose rates lie within each other's sampling noise score below
    1 even so: a map below the target :data:`rdkbook.execution.validation.TARGETS` ``"spearman"``
    whose ceiling is also below it cannot tell a good model from a bad one at this many runs.
    ``key`` names the map's stream (domain ``"spearman ceiling"``); NaN as :func:`spearman`."""
    from ..seeding import generator

    p = np.clip(np.asarray(executed, dtype=float), 0.0, 1.0)
    n = np.broadcast_to(np.asarray(runs, dtype=int), p.shape)
    if len(p) < 3 or np.ptp(p) == 0:
        return math.nan
    rng = generator("spearman ceiling", key, *(int(k) for k in n))
    again = rng.binomial(n[None, :], p[None, :], size=(draws, len(p))) / n[None, :]
    rhos = [spearman(p, row) for row in again]
    finite = [r for r in rhos if math.isfinite(r)]
    return round(float(np.median(finite)), 12) if finite else math.nan


def safety_order_violations(checks, alpha: float = 0.05) -> list[tuple[str, str]]:
    """Pairs ``(faster, safer)`` of one map's plans in which the plan the planner calls safer (higher
    predicted P) executed significantly worse than the faster one: a one-sided Fisher exact test at
    ``alpha`` of ``P_safer < P_faster``."""
    from scipy.stats import fisher_exact

    out = []
    ordered = sorted(checks, key=lambda c: c.p_predicted)
    for i, a in enumerate(ordered):
        for b in ordered[i + 1:]:
            if b.p_predicted <= a.p_predicted:
                continue
            ka, kb = round(a.p_executed * a.runs), round(b.p_executed * b.runs)
            table = [[kb, b.runs - kb], [ka, a.runs - ka]]
            if fisher_exact(table, alternative="less").pvalue < alpha:
                out.append((a.label, b.label))
    return out


@dataclass(frozen=True)
class MapCheck:
    """One map's plans against their executions."""

    name: str
    seed: int | None
    plans: tuple  # of PlanCheck

    @property
    def mean_abs_dp(self) -> float:
        return float(np.mean([abs(c.p_predicted - c.p_executed) for c in self.plans])) if self.plans else math.nan

    @property
    def max_abs_dp(self) -> float:
        return float(np.max([abs(c.p_predicted - c.p_executed) for c in self.plans])) if self.plans else math.nan

    @property
    def spearman(self) -> float:
        return spearman([c.p_predicted for c in self.plans], [c.p_executed for c in self.plans])

    @property
    def spearman_ceiling(self) -> float:
        """:func:`spearman_ceiling` of its executions."""
        return spearman_ceiling([c.p_executed for c in self.plans], [c.runs for c in self.plans], key=self.name)

    @property
    def safety_violations(self) -> list[tuple[str, str]]:
        return safety_order_violations(self.plans)

    @property
    def lost_runs(self) -> int | None:
        """In how many of its plans' runs the laser localiser lost the robot (None without the laser)."""
        lost = [c.lost_runs for c in self.plans if c.lost_runs is not None]
        return sum(lost) if lost else None

    def to_dict(self) -> dict:
        return {"name": self.name, "seed": self.seed, "plans": len(self.plans), "mean_abs_dp": self.mean_abs_dp,
                "max_abs_dp": self.max_abs_dp, "spearman": self.spearman,
                "spearman_ceiling": self.spearman_ceiling,
                "safety_violations": [list(v) for v in self.safety_violations], "lost_runs": self.lost_runs}


@dataclass(frozen=True)
class MapValidation:
    """Every map's checks, and their summary (:meth:`summary`)."""

    maps: tuple[MapCheck, ...]
    model: str

    @property
    def plans(self) -> tuple:
        return tuple(c for m in self.maps for c in m.plans)

    def summary(self) -> dict:
        from .validation import TARGETS, summarise_checks

        out = summarise_checks(self.plans)
        rhos = [m.spearman for m in self.maps if len(m.plans) >= 3]
        finite = [r for r in rhos if math.isfinite(r)]
        out.update({"maps": len(self.maps), "model": self.model,
                    "spearman_min": min(finite) if finite else math.nan,
                    "spearman_mean": float(np.mean(finite)) if finite else math.nan,
                    "maps_below_spearman": [m.name for m in self.maps if len(m.plans) >= 3
                                            and not (m.spearman >= TARGETS["spearman"])],
                    # of those, the maps whose executions could show the target (:func:`spearman_ceiling`)
                    "maps_below_spearman_measurable": [
                        m.name for m in self.maps if len(m.plans) >= 3 and not (m.spearman >= TARGETS["spearman"])
                        and m.spearman_ceiling >= TARGETS["spearman"]],
                    "safety_violations": sum(len(m.safety_violations) for m in self.maps)})
        return out

    def frame(self):
        """The plans as one table in the columns of :meth:`rdkbook.execution.validation.Validation.frame`
        (for :func:`rdkbook.plots.plot_calibration`), indexed by ``map plan``."""
        from .validation import Validation

        table = Validation(self.plans, math.nan).frame()
        table.index = [f"{c.example} {c.label}" for c in self.plans]
        return table

    def to_dict(self) -> dict:
        plans = [dict(c.to_dict(), map=c.example) for c in self.plans]
        return {"plans": plans, "maps": [m.to_dict() for m in self.maps], "summary": self.summary()}


def validate_maps(examples, *, runs: int = 100, seed: int = 0, mus=GENERATED_MUS, model: str = "measured",
                  jobs: int | None = None, executor=None, cache: bool = True, fresh: bool = False,
                  write: bool = False, path=None, seeds=None, pieces: bool = True,
                  localisation: str = "gaussian", localiser=None) -> MapValidation:
    """Sweep μ on every map of ``examples``, execute its chosen plans and check every promise.

    Parameters
    ----------
    examples : sequence of Example
        The maps (:func:`generated_example`, :func:`map_example`).
    runs, seed : int
        Executions per plan and their base seed.
    mus : sequence of float
        The sweep.
    model : str
        ``"measured"`` (default) or ``"paper"`` (:data:`rdkbook.planning.examples.MODELS`).
    jobs, executor
        Where the executions run (:func:`rdkbook.execution.execute.monte_carlo`).
    cache, fresh, write, path
        The cached executions (default ``data/executions_generated.csv``): read where the key
        matches unless ``fresh``; ``write`` rewrites the file with every execution of this call.
    seeds : sequence of int, optional
        The maps' seeds, for the report.
    pieces : bool
        Check every plan piece by piece too.
    localisation : str
        What the executed robot follows (:data:`rdkbook.execution.execute.LOCALISATIONS`; default the
        Gaussian error of each example).
    localiser : rdkbook.robot.localiser.LocaliserParams, optional
        The laser localiser's settings (default its defaults).
    """
    import pandas as pd

    from ..io import write_csv_atomic
    from .results import example_plans, execution_study
    from .validation import plan_checks

    if not (isinstance(runs, (int, np.integer)) and runs >= 1):
        raise ValueError(f"runs={runs!r} must be a positive integer")
    if write and path is None and localisation != "gaussian":
        raise ValueError(f"the shipped execution studies are the Gaussian localisation's; write the "
                         f"{localisation!r} study to a path of its own")
    path = GENERATED_STUDY_PATH if path is None else Path(path)
    seeds = list(seeds) if seeds is not None else [None] * len(examples)
    maps, tables = [], []
    # one pool of workers for every map's executions, not one per plan: a worker loads the simulator
    # and the batched engine's compiled step once
    own = executor is None and jobs != 1
    pool = ProcessPoolExecutor(max_workers=jobs or os.cpu_count() or 1) if own else executor
    try:
        for ex, map_seed in zip(examples, seeds):
            plans = example_plans(ex, mus, planner=ex.planner(model=model))
            if not plans.plans:
                maps.append(MapCheck(ex.name, map_seed, ()))
                continue
            chosen = chosen_plans(len(plans.plans))
            table = execution_study(plans, chosen, runs=runs, seed=seed, executor=pool, jobs=jobs, cache=cache,
                                    fresh=fresh, path=path, localisation=localisation, localiser=localiser)
            tables.append(table)
            checks = plan_checks(plans, chosen, [f"({i + 1})" for i in chosen], table, pieces=pieces)
            maps.append(MapCheck(ex.name, map_seed, tuple(checks)))
    finally:
        if own:
            pool.shutdown()
    if write and tables:
        keep = []
        if path.exists() and not fresh:  # the other model's executions stay beside these
            old = pd.read_csv(path, dtype={"study_key": str})
            keep = [old[~old["study_key"].isin(set().union(*(set(t["study_key"]) for t in tables)))]]
        write_csv_atomic(pd.concat(keep + tables, ignore_index=True), path, "%.6g")
    return MapValidation(tuple(maps), model)
