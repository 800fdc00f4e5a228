"""The planner that prices every segment with σ_loc where the robot is (issue 25 item 4)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rdkbook.planning.examples import example_3
from rdkbook.planning.lines import plan_segments
from rdkbook.planning.localisation_error import LocalisationErrorMap
from rdkbook.planning.localised_planner import (BAND_SIGMAS, LocalisedPlanner, band_of, band_terrain, banded_map,
                                                 segment_sigmas)
from rdkbook.planning.planner import Planner
from rdkbook.risk.localised_success import LocalisedSuccess, load_localised_success, monotone_in_sigma

EX = example_3()
MU = 3.0


def _error_map(sigma: np.ndarray) -> LocalisationErrorMap:
    sigma = np.where(EX.world.obstacle, np.nan, sigma)
    return LocalisationErrorMap(sigma, np.broadcast_to(sigma, (8, *sigma.shape)).copy(), EX.world.resolution, 5.0, 0.39)


def _constant(value: float) -> LocalisationErrorMap:
    return _error_map(np.full(EX.world.shape, value))


@pytest.fixture(scope="module")
def localised() -> LocalisedSuccess:
    return load_localised_success()


def _motion(plan):
    return [(tuple(np.round(s.start, 3)), tuple(np.round(s.end, 3)), s.controller) for s in plan_segments(plan)]


def test_bands_are_nearest_in_log_sigma():
    assert list(band_of([0.004, 0.006, 0.007, 0.0075, 0.02, 0.04, 0.2, math.nan])) == [0, 0, 0, 1, 2, 3, 3, 0]
    world = banded_map(EX.world, _constant(0.02))
    free = ~EX.world.obstacle
    names = np.array(world.terrains)[world.terrain[free]]
    assert set(names) == {band_terrain("carpet", 2), band_terrain("rocky", 2)}


@pytest.mark.parametrize("level", [0, 4])
def test_at_a_level_everywhere_it_plans_and_promises_as_that_levels_table(localised, level):
    """σ_loc the same everywhere and equal to a level (and a band): without the monotone fit the
    planner is the ordinary one on the unbuffered map with that level's table — the same route, the
    same promise."""
    sigma = localised.levels[level]
    assert any(math.isclose(sigma, b) for b in BAND_SIGMAS)
    mine = LocalisedPlanner(EX.world, _constant(sigma), localised, monotone=False).plan(EX.start, EX.goal, MU)
    theirs = Planner(EX.world, model=localised.models[level]).plan(EX.start, EX.goal, MU)
    assert _motion(mine) == _motion(theirs)
    assert mine.p_success == pytest.approx(theirs.p_success, rel=1e-9)
    assert [s.terrain for s in mine.segments] == [s.terrain for s in theirs.segments]   # real terrain names


def test_the_promise_uses_the_sigma_where_each_segment_runs(localised):
    """Half the map at 0.5 cm, half at 5 cm: each segment is promised with its own half's table."""
    x = (np.arange(EX.world.shape[1]) + 0.5) * EX.world.resolution
    split = 2.65                       # the middle of the wall: the crossing is where the halves meet
    sigma = np.where(x[None, :] < split, 0.005, 0.05) * np.ones(EX.world.shape)
    planner = LocalisedPlanner(EX.world, _error_map(sigma), localised, monotone=False)
    plan = planner.plan(EX.start, EX.goal, 0.3)       # through the rock of opening 1, near its walls
    low = Planner(EX.world, model=localised.models[0])
    high = Planner(EX.world, model=localised.models[-1])
    from rdkbook.planning.promise import promised_segments

    p_low = [g.p for g in promised_segments(plan, low.cspace, localised.models[0])]
    p_high = [g.p for g in promised_segments(plan, high.cspace, localised.models[-1])]
    checked = {"left": 0, "right": 0}
    for seg, a, b in zip(plan.segments, p_low, p_high):
        xs = (seg.start[0], seg.end[0])
        if max(xs) < split - 0.05:
            assert seg.p == pytest.approx(a, rel=1e-9)
            checked["left"] += a != b
        elif min(xs) > split + 0.05:
            assert seg.p == pytest.approx(b, rel=1e-9)
            checked["right"] += a != b
    assert checked["left"] and checked["right"]          # segments on both sides where the tables differ
    both = plan.p_success
    assert np.prod(p_high) < both < np.prod(p_low)


@pytest.mark.parametrize("level", [0, 2])
def test_the_monotone_promise_pools_the_levels_that_rise_with_sigma(localised, level):
    """With the monotone fit (the default) every segment is promised the isotonic fit of the five
    levels' own promises of it, at its σ: where the levels' P rise with σ (trial noise) the promise
    differs from that level's own, elsewhere it is the level's own; the route is the same."""
    from rdkbook.planning.promise import promised_segments

    sigma = localised.levels[level]
    fitted = LocalisedPlanner(EX.world, _constant(sigma), localised).plan(EX.start, EX.goal, MU)
    own = LocalisedPlanner(EX.world, _constant(sigma), localised, monotone=False).plan(EX.start, EX.goal, MU)
    assert _motion(fitted) == _motion(own)
    cspace = Planner(EX.world, model=localised.models[0]).cspace
    levels = np.array([[g.p for g in promised_segments(own, cspace, m)] for m in localised.models])
    rising = np.any(np.diff(levels, axis=0) > 0, axis=0)
    assert rising.any() and (~rising).any()          # both kinds of segment on Example 3
    for i, (a, b) in enumerate(zip(fitted.segments, own.segments)):
        expected = monotone_in_sigma(levels[:, i])[level]
        assert a.p == pytest.approx(expected, rel=1e-9, abs=1e-12)
        assert b.p == pytest.approx(levels[level, i], rel=1e-9)
    changed = [abs(a.p - b.p) > 1e-9 for a, b in zip(fitted.segments, own.segments)]
    assert any(changed)


def test_segment_sigmas_sample_every_cell_crossed():
    sigma = np.full(EX.world.shape, 0.01)
    sigma[:, 60:] = 0.03                                  # x ≥ 3 m
    m = _error_map(sigma)
    values = segment_sigmas(m, (2.0, 2.6, 0.0), (4.0, 2.6, 0.0))   # through opening 2
    assert len(values) == 41 and values[0] == 0.01 and values[-1] == 0.03
    assert (values == 0.03).sum() == pytest.approx(21, abs=1)
    assert list(segment_sigmas(m, (3.5, 0.5, 0.0), (3.5, 0.5, 1.0))) == [0.03, 0.03]   # a turn: its cell


def test_too_many_terrains_for_the_bands():
    with pytest.raises(ValueError, match="at most 8"):
        banded_map(EX.world, _constant(0.01), bands=(0.005, 0.01, 0.02, 0.03, 0.05))
