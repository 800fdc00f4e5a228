"""Where the conditioned promises miss (rdkbook.execution.localisation_diagnosis), on a tuning map."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rdkbook.execution import localisation_study as study
from rdkbook.execution.execute import execute_plan
from rdkbook.execution.localisation_diagnosis import (SIGMA_BANDS, _autocorrelation_time, gaussian_check,
                                                      localiser_errors, piece_levels)
from rdkbook.execution.results import study_stream
from rdkbook.execution.validation import AT_RISK_P
from rdkbook.planning.promise import promised_segments


def _ar1(tau: float, period: float, n: int, series: int, seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    a = math.exp(-period / tau)
    out = []
    for _ in range(series):
        x = np.empty((n, 2))
        x[0] = rng.normal(size=2)
        for k in range(1, n):
            x[k] = a * x[k - 1] + math.sqrt(1 - a * a) * rng.normal(size=2)
        out.append(x + 3.0)    # an offset: the mean is removed series by series
    return out


def test_the_correlation_time_of_an_ar1_error_is_found():
    for tau in (0.35, 1.0):
        found = _autocorrelation_time(_ar1(tau, 0.1, 400, 30, seed=1), 0.1, max_lag=40)
        assert found == pytest.approx(tau, rel=0.15)
    white = _autocorrelation_time([np.random.default_rng(2).normal(size=(400, 2)) for _ in range(10)], 0.1)
    assert white < 0.1                          # below 1/e at the first lag already
    assert math.isnan(_autocorrelation_time([np.zeros((5, 2))], 0.1))   # too short for any lag


@pytest.fixture(scope="module")
def generated_2000():
    """The conditioned model on the tuning map generated 2000, its executions the shipped study's."""
    world, start, goal = study.study_worlds(["generated 2000"])["generated 2000"]
    comparison = study.compare_buffers([(world, start, goal)], runs=study.STUDY_RUNS, models=("conditioned",),
                                       path=study.LOCALISATION_STUDY_PATH, write=False, pieces=False, jobs=1)
    (cm,) = comparison.conditioned_maps
    return cm


def test_every_at_risk_piece_with_each_levels_own_promise(generated_2000):
    cm = generated_2000
    pieces = piece_levels(cm)
    assert pieces and all(q.map == "generated 2000" for q in pieces)
    models = cm.planner.localised.models
    for q in pieces:
        assert q.promised < AT_RISK_P or q.passed < q.entered
        assert 0 <= q.passed <= q.entered <= study.STUDY_RUNS
        assert np.all(np.diff(q.fitted) <= 1e-12)                    # the fit never rises with σ
    # each level's own promise of a piece is what that level's table promises the plan's segments
    i = cm.chosen[0]
    plan = cm.plans.plans[i]
    own = [[g.p for g in promised_segments(plan, cm.planner.cspace, m)] for m in models]
    mine = [q for q in pieces if q.label == f"({i + 1})"]
    assert mine
    for q in mine:
        for j in range(len(models)):
            assert q.own[j] == pytest.approx(math.prod(own[j][k] for k in q.segments), rel=1e-9)
        assert q.promised == pytest.approx(math.prod(plan.segments[k].p for k in q.segments), rel=1e-12)


def test_a_plan_steered_by_a_levels_own_error_against_that_levels_promise(generated_2000):
    cm = generated_2000
    i = cm.chosen[0]
    plan = cm.plans.plans[i]
    check = gaussian_check(cm, i, 0, runs=40)
    expected = math.prod(g.p for g in promised_segments(plan, cm.planner.cspace, cm.planner.localised.models[0]))
    assert check.promised == pytest.approx(expected, rel=1e-9)
    assert check.sigma == cm.planner.localised.levels[0] and check.runs == 40
    assert check.interval[0] <= check.p_executed <= check.interval[1]
    assert gaussian_check(cm, i, 0, runs=40) == check                 # the plan's own stream: the same runs
    with pytest.raises(ValueError, match="plan index 99"):
        gaussian_check(cm, 99, 0)
    with pytest.raises(ValueError, match="level 7"):
        gaussian_check(cm, i, 7)


def test_the_localisers_error_beside_sigma_loc_scan_by_scan(generated_2000):
    cm = generated_2000
    plan = cm.plans.plans[cm.chosen[0]]
    stream = study_stream(cm.name, plan)
    found = localiser_errors(cm.world, cm.planner.error_map, plan, runs=2, stream=stream)
    logs = [execute_plan(plan, cm.world, run=r, stream=stream, localisation="laser").localisation_log for r in range(2)]
    distances = np.concatenate([log.errors() for log in logs])
    assert sum(found.scans) == distances.size                            # every scan in one band (no obstacle cell)
    pooled = math.sqrt(sum(n * m * m for n, m in zip(found.scans, found.measured)) / sum(found.scans))
    assert pooled == pytest.approx(math.sqrt(np.mean(distances ** 2) / 2), rel=1e-9)   # per component
    assert all(lo in SIGMA_BANDS for lo, _ in found.bands)
    assert 0.05 < found.correlation_time < 2.0 and found.runs == 2
    with pytest.raises(ValueError, match="runs=0"):
        localiser_errors(cm.world, cm.planner.error_map, plan, runs=0)
