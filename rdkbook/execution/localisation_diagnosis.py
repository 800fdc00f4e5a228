"""Where the promises conditioned on σ_loc miss, piece by piece (beyond the paper: its §VI, issue 25 item 5).

:func:`rdkbook.execution.localisation_study.buffer_study` holds the conditioned model
(:class:`rdkbook.planning.localised_planner.LocalisedPlanner`) to its executions plan by plan.  A miss
can come from three places, and this module looks at each on the maps it is given (the study's
**tuning** maps: what may be looked at while the model is fixed):

1. **σ_loc itself** (:func:`localiser_errors`): the laser localiser's error along executions of a
   plan, at every scan, set beside σ_loc of the cell the robot truly was in, band by band of σ_loc —
   is the map of :mod:`rdkbook.planning.localisation_error` too high beside walls and in gaps? — and the
   error's **correlation time** (the lag at which its autocorrelation falls below 1/e): the trials
   steer by an AR(1) error of correlation time 1 s (:class:`rdkbook.robot.controller.Localisation`); a
   localiser whose error lasted longer would be a bias over a gap, not noise.
2. **The levels' tables** (:func:`piece_levels`): every at-risk piece (promised less than
   :data:`rdkbook.execution.validation.AT_RISK_P`, or lost a run) with each level's own promise of it,
   the monotone fit's (:func:`rdkbook.risk.localised_success.monotone_in_sigma`), the promise made,
   and the runs that reached and passed it (:func:`rdkbook.execution.validation.piece_checks`).
3. **The promise at a level** (:func:`gaussian_check`): the same plan executed with the error the
   trials were steered by — the Gaussian AR(1) of one level's σ, everywhere — against that level's own
   promise of it.  Where these disagree, the miss is neither σ_loc's nor the interpolation's but the
   promise's at that σ (the trials and their replay, :mod:`rdkbook.planning.promise`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["SIGMA_BANDS", "LocaliserErrors", "localiser_errors", "PieceLevels", "piece_levels", "GaussianCheck",
           "gaussian_check"]

#: The bands of σ_loc [m] in which :func:`localiser_errors` compares σ_loc with the measured error:
#: beside walls and in gaps, along them, across the open.
SIGMA_BANDS: tuple[float, ...] = (0.0, 0.006, 0.015, 0.035, math.inf)


@dataclass(frozen=True)
class LocaliserErrors:
    """The laser localiser's errors along executions of one plan (:func:`localiser_errors`).

    Attributes
    ----------
    bands : tuple of (float, float)
        The σ_loc bands [m] (:data:`SIGMA_BANDS`) that held scans.
    scans : tuple of int
        Scans in each band.
    predicted, measured : tuple of float
        Root mean square of σ_loc, and of the estimate's error per position component, in each band [m].
    correlation_time : float
        [s]: the lag at which the error's autocorrelation (per component, over every run's scans where
        σ_loc lies in the first band) first falls below 1/e, linearly interpolated between scans.
    runs : int
    """

    bands: tuple[tuple[float, float], ...]
    scans: tuple[int, ...]
    predicted: tuple[float, ...]
    measured: tuple[float, ...]
    correlation_time: float
    runs: int


def _autocorrelation_time(series, period: float, max_lag: int = 40) -> float:
    """The lag [s] at which the mean autocorrelation of ``series`` (a list of ``(n, 2)`` arrays, the
    mean removed from each) first falls below 1/e; NaN when no series is long enough."""
    series = [s - s.mean(axis=0) for s in series if len(s) > max_lag]
    if not series:
        return math.nan
    var = np.mean([np.mean(s * s) for s in series])
    acf = [1.0] + [float(np.mean([np.mean(s[:-k] * s[k:]) for s in series]) / var) for k in range(1, max_lag)]
    threshold = math.exp(-1.0)
    for k in range(1, len(acf)):
        if acf[k] < threshold:
            a, b = acf[k - 1], acf[k]
            return period * (k - 1 + (a - threshold) / (a - b))
    return math.inf


def localiser_errors(world, error_map, plan, *, runs: int = 8, seed: int = 0, stream: str = "",
                     bands=SIGMA_BANDS) -> LocaliserErrors:
    """Execute ``plan`` ``runs`` times on ``world`` with the laser localiser
    (:func:`rdkbook.execution.execute.execute_plan`, its log kept; the study's own streams when
    ``stream`` is the plan's :func:`rdkbook.execution.results.study_stream`) and compare the error at
    every scan with σ_loc (``error_map``) where the robot truly was (module docstring)."""
    from ..robot.laser import URG_04LX
    from .execute import execute_plan

    if runs < 1:
        raise ValueError(f"runs={runs!r}: expected a positive number of executions")
    sigma, error, near = [], [], []
    for run in range(runs):
        log = execute_plan(plan, world, seed=seed, run=run, stream=stream, localisation="laser",
                           keep_trajectory=True).localisation_log
        truth, estimate = np.asarray(log.truth, dtype=float), np.asarray(log.estimate, dtype=float)
        s = np.array([error_map.at(x, y) for x, y in truth[:, :2]])
        e = estimate[:, :2] - truth[:, :2]
        sigma.append(s)
        error.append(e)
        inside = np.isfinite(s) & (s < bands[1])
        edges = np.flatnonzero(np.diff(np.concatenate([[0], inside.astype(np.int8), [0]])))
        near += [e[a:b] for a, b in zip(edges[::2], edges[1::2])]   # each stretch beside walls, unbroken
    sigma_all, error_all = np.concatenate(sigma), np.concatenate(error)
    out_bands, scans, predicted, measured = [], [], [], []
    for lo, hi in zip(bands, bands[1:]):
        on = np.isfinite(sigma_all) & (sigma_all >= lo) & (sigma_all < hi)
        if not on.any():
            continue
        out_bands.append((float(lo), float(hi)))
        scans.append(int(on.sum()))
        predicted.append(float(np.sqrt(np.mean(sigma_all[on] ** 2))))
        measured.append(float(np.sqrt(np.mean(error_all[on] ** 2))))
    return LocaliserErrors(tuple(out_bands), tuple(scans), tuple(predicted), tuple(measured),
                           _autocorrelation_time(near, URG_04LX.period), runs)


@dataclass(frozen=True)
class PieceLevels:
    """One at-risk piece of a conditioned plan (:func:`piece_levels`).

    Attributes
    ----------
    map, label : str
        The map and the plan (``(1)`` the fastest).
    kind, controller : str
        The piece's (:class:`rdkbook.execution.validation.Piece`).
    segments : tuple of int
        Its segments (indices into the plan's).
    clearance_m, length_m : float
    sigma_mean_m : float
        σ_loc along the piece, mean over the cells it crosses [m].
    own : tuple of float
        Each level's own promise of the piece (the product over its segments).
    fitted : tuple of float
        The same after the monotone fit.
    promised : float
        The piece's promise (the fitted levels interpolated at σ_loc along it).
    entered, passed : int
        Runs that reached the piece, and that passed it.
    """

    map: str
    label: str
    kind: str
    controller: str
    segments: tuple[int, ...]
    clearance_m: float
    length_m: float
    sigma_mean_m: float
    own: tuple[float, ...]
    fitted: tuple[float, ...]
    promised: float
    entered: int
    passed: int

    @property
    def p_executed(self) -> float:
        """The fraction of the runs that reached the piece that passed it (NaN when none reached it)."""
        return self.passed / self.entered if self.entered else math.nan


def piece_levels(conditioned_map, at_risk: float | None = None) -> tuple[PieceLevels, ...]:
    """Every at-risk piece of every executed plan of one map of the conditioned model
    (:class:`rdkbook.execution.localisation_study.ConditionedMap`) with its levels' promises (module
    docstring); ``at_risk`` defaults to :data:`rdkbook.execution.validation.AT_RISK_P`."""
    from ..planning.localised_planner import segment_sigmas
    from .validation import AT_RISK_P, piece_checks

    at_risk = AT_RISK_P if at_risk is None else float(at_risk)
    cm = conditioned_map
    planner = cm.planner
    out = []
    for i in cm.chosen:
        plan = cm.plans.plans[i]
        levels = planner.level_promises(plan)
        rows = cm.table[cm.table["plan"] == i + 1]
        for q in piece_checks(plan, rows, cm.world.terrains, cspace=planner.cspace):
            piece = q.piece
            if piece.p_predicted >= at_risk and q.passed == q.entered:
                continue
            idx = list(piece.segments)
            sigma = np.concatenate([segment_sigmas(planner.error_map, plan.segments[k].start, plan.segments[k].end)
                                    for k in idx])
            out.append(PieceLevels(cm.name, f"({i + 1})", piece.kind, piece.controller, tuple(idx), piece.clearance_m,
                                   piece.length_m, float(sigma.mean()),
                                   tuple(float(v) for v in np.prod(levels.own[:, idx], axis=1)),
                                   tuple(float(v) for v in np.prod(levels.fitted[:, idx], axis=1)),
                                   piece.p_predicted, q.entered, q.passed))
    return tuple(out)


@dataclass(frozen=True)
class GaussianCheck:
    """One plan executed with one level's Gaussian error against that level's own promise
    (:func:`gaussian_check`)."""

    map: str
    label: str
    sigma: float
    promised: float
    runs: int
    successes: int
    interval: tuple[float, float]

    @property
    def p_executed(self) -> float:
        """The fraction of the runs that succeeded."""
        return self.successes / self.runs


def gaussian_check(conditioned_map, index: int, level: int, *, runs: int = 100, seed: int = 0) -> GaussianCheck:
    """Plan ``index`` (into the map's distinct plans) of one map of the conditioned model, executed
    ``runs`` times steered by the trials' own error — the Gaussian AR(1) of level ``level``'s σ,
    everywhere (:func:`rdkbook.execution.execute.execute_batch`, the plan's study stream) — against
    that level's own promise of the whole plan (module docstring)."""
    from ..planning.lines import plan_segments
    from ..risk.success import clopper_pearson
    from .execute import execute_batch
    from .results import study_stream

    cm = conditioned_map
    if not 0 <= index < len(cm.plans.plans):
        raise ValueError(f"plan index {index!r}: the map {cm.name!r} has {len(cm.plans.plans)} distinct plans")
    levels = cm.planner.localised.levels
    if not 0 <= level < len(levels):
        raise ValueError(f"level {level!r}: expected 0 to {len(levels) - 1}")
    plan = cm.plans.plans[index]
    own = cm.planner.level_promises(plan).own[level]
    if np.any(np.isnan(own)):
        raise ValueError(f"level {level} was not promised for this plan (a planner without the monotone fit)")
    sigma = float(levels[level])
    done = execute_batch(plan_segments(plan), cm.world, plan.start, range(runs), localisation="gaussian",
                         localisation_sigma=sigma, seed=seed, stream=study_stream(cm.name, plan))
    k = sum(e.success for e in done)
    low, high = clopper_pearson(k, runs, 0.95)
    return GaussianCheck(cm.name, f"({index + 1})", sigma, float(np.prod(own)), runs, int(k), (float(low), float(high)))
