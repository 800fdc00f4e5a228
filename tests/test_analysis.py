"""rdkbook.analysis: gaps of a wall, which gap a plan takes, calibration verdicts, turning in place."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from rdkbook.analysis import calibration_table, gap_of, turn_beyond_theta_max, wall_gaps
from rdkbook.examples import example_1, example_2


def _segment(a, b, controller="fast", clearance=0.1):
    return SimpleNamespace(start=(*a, 0.0), end=(*b, 0.0), controller=controller, clearance=clearance,
                           length=math.dist(a, b))


def _plan(points, controllers=None, turns=0, clearance=0.1):
    controllers = controllers or ["fast"] * (len(points) - 1)
    segments = [_segment(a, b, c, clearance) for a, b, c in zip(points, points[1:], controllers)]
    segments += [SimpleNamespace(start=(*points[-1], 0.0), end=(*points[-1], 0.0), controller="turn_in_place",
                                 clearance=clearance, length=0.0)] * turns
    return SimpleNamespace(found=True, segments=tuple(segments))


def test_wall_gaps_of_example_2_are_its_three_gaps_left_to_right():
    gaps = wall_gaps(example_2().world, 2.5)
    assert [round(g.start, 3) for g in gaps] == [1.4, 3.4, 5.3]
    assert [round(g.width, 3) for g in gaps] == [0.15, 0.15, 0.25]
    assert [round(g.centre, 3) for g in gaps] == [1.475, 3.475, 5.425]


def test_wall_gaps_along_a_column_of_example_1():
    gaps = wall_gaps(example_1().world, x=2.0)
    assert [(round(g.start, 2), round(g.end, 2)) for g in gaps] == [(0.95, 1.6), (2.2, 2.8), (3.2, 4.0)]
    with pytest.raises(ValueError, match="exactly one"):
        wall_gaps(example_1().world)


def test_gap_of_picks_the_gap_nearest_the_crossing():
    centres = [1.475, 3.475, 5.425]
    through = lambda x: _plan([(0.5, 0.5), (x, 2.0), (x, 2.5), (x, 3.0), (0.5, 4.5)])  # noqa: E731
    assert [gap_of(through(x), centres) for x in (1.45, 3.5, 5.4, 4.3)] == [1, 2, 3, 2]
    with pytest.raises(ValueError, match="no segment"):
        gap_of(_plan([(0.5, 0.5), (6.0, 0.5)]), centres)


def test_calibration_table_says_where_eq_7_over_and_under_promises():
    summary = pd.DataFrame({"predicted_p": [0.9, 0.5, 0.1], "success_rate": [0.6, 0.5, 0.4],
                            "success_low": [0.5, 0.4, 0.3], "success_high": [0.7, 0.6, 0.5]},
                           index=pd.Index([1, 2, 3], name="plan"))
    plans = [_plan([(0, 0), (1, 0)], turns=2, clearance=0.05), _plan([(0, 0), (1, 0)]), _plan([(0, 0), (1, 0)])]
    table = calibration_table(summary, plans)
    assert list(table["eq. 7 is"]) == ["optimistic", "within the 95 % interval", "pessimistic"]
    assert list(table["turns"]) == [2, 0, 0]
    assert table["min δ [cm]"].iloc[0] == pytest.approx(5.0)
    with pytest.raises(ValueError, match="2 plans for a summary of 3"):
        calibration_table(summary, plans[:2])


def test_turn_beyond_theta_max_counts_only_the_part_beyond_theta_max():
    plan = _plan([(0, 0), (1, 0), (1, 1), (2, 1 + math.tan(math.radians(10)))])  # corners of 90° and 80°
    estimate = turn_beyond_theta_max(plan, math.radians(15), 0.2)
    assert np.degrees(estimate.corners) == pytest.approx([90, 80])
    assert np.degrees(estimate.in_place) == pytest.approx([75, 65])
    assert estimate.seconds == pytest.approx(math.radians(140) / 0.2)
    # a corner below θ_max costs nothing; collinear segments of one controller are one line
    gentle = turn_beyond_theta_max(_plan([(0, 0), (1, 0), (2, 0), (3, 0.1)]), math.radians(15), 0.2)
    assert len(gentle.corners) == 1 and gentle.seconds == 0.0
    with pytest.raises(ValueError, match="turn_rate"):
        turn_beyond_theta_max(plan, 0.26, 0.0)
