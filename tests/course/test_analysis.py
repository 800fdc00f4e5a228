"""rdkbook.course.analysis: gaps of a wall, which gap a plan takes, calibration verdicts, turning in place."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from rdkbook.course.analysis import calibration_table, gap_of, turn_beyond_theta_max, wall_gaps
from rdkbook.planning.examples import example_1, example_2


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
    assert [(round(g.start, 2), round(g.end, 2)) for g in gaps] == [(0.85, 1.45), (1.6, 2.2), (2.8, 4.0)]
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


def _corner_run(points, heading_errors, run=38, controller="slow", terrain="carpet"):
    """A corner run in the trial schema: the new line along +x from the origin (the corner)."""
    rows = []
    for i, ((x, y), h) in enumerate(zip(points, heading_errors)):
        rows.append({"run": run, "controller": controller, "terrain": terrain, "time_s": 0.5 * i, "x_m": x,
                     "y_m": y, "theta_rad": h, "along_m": x, "cross_track_m": y, "heading_error_rad": h,
                     "protocol": "corner"})
    return rows


def test_turn_stray_splits_the_farthest_displacement_along_and_across_the_arriving_line():
    from rdkbook.course.analysis import turn_stray

    up = math.radians(45.0)
    # arrives at 45°, overshoots 10 cm along that line, then 3 cm sideways of it, turns to 10°;
    # the rows after the end of the turn (heading within θ_max) do not count, however far they go
    u, w = (math.cos(up), math.sin(up)), (-math.sin(up), math.cos(up))
    over = (0.10 * u[0], 0.10 * u[1])
    side = (over[0] + 0.03 * w[0], over[1] + 0.03 * w[1])
    rows = _corner_run([(0, 0), over, side, side, (1.0, 0.4)], [up, up, math.radians(30), math.radians(10), 0.0])
    # a second run on rocks strays only across the line it arrived on
    rows += _corner_run([(0, 0), (0.05 * w[0], 0.05 * w[1]), (0.05 * w[0], 0.05 * w[1])],
                        [up, up, math.radians(5)], run=39, terrain="rocky")
    out = turn_stray(pd.DataFrame(rows)).set_index("terrain")
    assert out.loc["carpet", "runs"] == 1
    assert out.loc["carpet", "stray_m"] == pytest.approx(math.hypot(0.10, 0.03))
    assert out.loc["carpet", "along_m"] == pytest.approx(0.10)
    assert out.loc["carpet", "across_m"] == pytest.approx(0.03)
    assert out.loc["rocky", "along_m"] == pytest.approx(0.0, abs=1e-12)
    assert out.loc["rocky", "across_m"] == pytest.approx(0.05)


@pytest.fixture(scope="module")
def shipped_trials():
    """``data/trials.csv``, read once for the module's tests of it (none changes it)."""
    from rdkbook.risk.trials import read_trials

    return read_trials()


def test_turn_stray_of_the_shipped_trials(shipped_trials):
    """The numbers data/SUCCESS.md quotes: with the follower landing on corners the median stray is
    about 4 cm on carpet and 7–8 cm on rocks, and on carpet no longer mostly along the arriving line
    (walking one gait it overshot by about 10 cm along it)."""
    from rdkbook.course.analysis import turn_stray

    out = turn_stray(shipped_trials).set_index(["controller", "terrain"])
    assert (out["runs"] == 38).all() and len(out) == 12
    for controller in ("slow", "fast"):
        assert 0.035 <= out.loc[(controller, "carpet"), "stray_m"] < 0.045
        assert 0.065 <= out.loc[(controller, "rocky"), "stray_m"] < 0.085
        assert out.loc[(controller, "carpet"), "along_m"] < 0.035


def test_turn_stray_needs_corner_runs():
    from rdkbook.course.analysis import turn_stray

    rows = _corner_run([(0, 0), (0.1, 0)], [0.0, 0.0])
    for r in rows:
        r["protocol"] = "steady"
    with pytest.raises(ValueError, match="no corner runs"):
        turn_stray(pd.DataFrame(rows))


def test_corner_side_reads_the_outside_of_the_turn_from_where_the_robot_came_from():
    from rdkbook.course.analysis import corner_side

    up, t = math.radians(45.0), math.radians(10.0)
    # run 38 arrives from the left (+45°, a right turn): it drifts 8 cm left, the outside
    rows = _corner_run([(0, 0), (0, 0), (0.2, 0.08), (0.4, 0.03), (0.7, 0.0)], [up, t, t, 0.0, 0.0])
    # run 39 arrives from the right (−45°, a left turn): 5 cm right is its outside, 1 cm left its inside
    rows += _corner_run([(0, 0), (0, 0), (0.2, -0.05), (0.4, 0.01), (0.7, 0.0)], [-up, -t, -t, 0.0, 0.0], run=39)
    # run 40 arrives from the left but is pushed 10 cm right: its largest e′ is on the inside
    rows += _corner_run([(0, 0), (0, 0), (0.2, -0.10), (0.7, 0.0)], [up, t, 0.0, 0.0], run=40)
    out = corner_side(pd.DataFrame(rows)).iloc[0]
    assert out["runs"] == 3
    assert out["outside"] == pytest.approx(2 / 3)
    assert out["e_outside_m"] == pytest.approx(0.05)          # median of 0.08, 0.05 and 0
    assert out["e_inside_m"] == pytest.approx(0.01)           # median of 0, 0.01 and 0.10
    # scored over the first 0.1 m only, run 38 has not drifted yet: the sample at 0.2 m is beyond it
    short = corner_side(pd.DataFrame(rows), length=0.1).iloc[0]
    assert short["e_outside_m"] == 0.0


def test_corner_side_of_the_shipped_trials(shipped_trials):
    """After a corner the robot drifts to the turn's outside: on carpet in about three corners of
    four, and the median run never crosses to the inside (the numbers notebook 04 shows)."""
    from rdkbook.course.analysis import corner_side

    out = corner_side(shipped_trials).set_index(["controller", "terrain"])
    assert (out["runs"] == 38).all()
    for controller in ("slow", "fast"):
        assert out.loc[(controller, "carpet"), "outside"] > 0.65
        assert out.loc[(controller, "carpet"), "e_inside_m"] == 0.0
        assert out.loc[(controller, "carpet"), "e_outside_m"] > 0.05
    assert (out["outside"] > 0.5).sum() >= 11


@pytest.mark.parametrize("length", [0, -0.5, float("nan")])
def test_corner_side_bad_length(length):
    """Refused by name on a table it could score (a corner run that drifts, as in the test above):
    without the check a zero or negative length scores the turn's first sample alone and a NaN one
    none (numpy's error on an empty argmax, not one naming the length)."""
    from rdkbook.course.analysis import corner_side

    up, t = math.radians(45.0), math.radians(10.0)
    rows = _corner_run([(0, 0), (0, 0), (0.2, 0.08), (0.4, 0.03), (0.7, 0.0)], [up, t, t, 0.0, 0.0])
    assert corner_side(pd.DataFrame(rows))["runs"].iloc[0] == 1
    with pytest.raises(ValueError, match="length"):
        corner_side(pd.DataFrame(rows), length=length)
