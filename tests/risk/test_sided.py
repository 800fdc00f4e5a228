"""Two-sided success tables and turn strays (issue 22): what the trials' signed errors say about an
obstacle on one side, and how a corner's turn strays in each direction."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rdkbook.risk.success import (SIDED_GRID, cut_sections, fit_sided_surface,
                                  lateral_deviation, lateral_reach, raw_success, read_success, sided_counts,
                                  turns_path, write_success)
from rdkbook.risk.trials import read_trials


@pytest.fixture(scope="module")
def sections():
    return cut_sections(read_trials())


def test_each_side_reaches_at_most_the_deviation_and_one_of_them_reaches_it():
    e = np.array([0.1, -0.05, 0.0, 0.02])
    theta = np.array([0.0, 0.2, -0.3, 0.1])
    left, right = lateral_reach(e, theta)
    assert np.allclose(np.maximum(left, right), lateral_deviation(np.abs(e), theta))
    assert np.allclose(left - right, 2 * e)  # the outline's yaw adds the same to both sides


def test_the_two_sided_diagonal_counts_are_the_symmetric_ones(sections):
    for start, mirrored in (("steady", 2), ("corner", 1), ("switch", 2), ("arc", 1)):
        n_start, n_stay = sided_counts(sections, "fast", "rocky", SIDED_GRID, start)
        s1, k1 = raw_success(sections, "fast", "rocky", SIDED_GRID, start)
        # the same sections, but for a start interpolated between two samples either side of the line
        assert np.abs(np.diag(n_start) - mirrored * s1).max() <= 2 * mirrored, start
        assert np.abs(np.diag(n_stay) - mirrored * k1).max() <= 2 * mirrored, start
        assert np.diag(n_start)[-1] == mirrored * s1[-1], start


def test_room_on_one_side_is_safer_than_the_same_room_on_both(sections):
    n_start, n_stay = sided_counts(sections, "fast", "rocky", SIDED_GRID, "steady")
    p = fit_sided_surface(SIDED_GRID, n_start, n_stay)
    assert np.all(np.diff(p, axis=0) >= -1e-12) and np.all(np.diff(p, axis=1) >= -1e-12)
    assert np.allclose(p, p.T)  # steady sections: left and right alike
    i = int(np.searchsorted(SIDED_GRID, 0.1))
    assert p[i, -1] > p[i, i] + 0.2  # 10 cm on one side, open on the other: much safer than 10 cm both


def test_a_corner_pushes_outwards(sections):
    """After a corner the outline reaches further to the outside of the turn than to the inside, so
    the same room is worth less outside."""
    corner = sections.start == "corner"
    inside, outside = sections.max_side[corner].T
    assert np.median(outside) > 1.5 * np.median(inside)
    n_start, n_stay = sided_counts(sections, "slow", "carpet", SIDED_GRID, "corner")
    p = fit_sided_surface(SIDED_GRID, n_start, n_stay)
    i = int(np.searchsorted(SIDED_GRID, 0.05))
    assert p[i, -1] > p[-1, i] + 0.3  # 5 cm inside is fine, 5 cm outside is not


def test_the_sided_tables_and_turn_paths_round_trip(tmp_path, shipped_estimate):
    est = shipped_estimate
    path = write_success(est, tmp_path / "s.csv")
    assert turns_path(path).name == "s_turns.csv" and turns_path(path).is_file()
    model = read_success(path).model()
    fresh = est.model()
    for key in [("steady", "fast", "rocky"), ("switch", "slow", "carpet")]:
        assert np.allclose(model.sided[key], fresh.sided[key], atol=5e-6), key
    for key in [("turn", "rocky"), ("arc", "fast", "carpet"), ("switch", "slow", "rocky")]:
        read, made = model.turn_paths[key], fresh.turn_paths[key]
        assert np.array_equal(read.run, made.run) and np.allclose(read.x, made.x, atol=1e-4), key
    g = model.sided_delta
    assert model.sided_p("fast", "rocky", g[3], g[7]) == pytest.approx(model.sided[("steady", "fast", "rocky")][3, 7])
    mid = model.sided_p("fast", "rocky", (g[3] + g[4]) / 2, g[7])
    assert mid == pytest.approx((model.sided[("steady", "fast", "rocky")][3, 7]
                                 + model.sided[("steady", "fast", "rocky")][4, 7]) / 2)
    assert model.sided_p("fast", "rocky", 0.0, 0.3) == 0.0 and model.sided_p("fast", "rocky", 0.3, -0.01) == 0.0


def test_turn_paths_are_the_corner_runs_in_the_corners_frame(sections, shipped_estimate):
    """Each corner run's turn, from arriving to the end of the turn, kept sample by sample: the
    centre as far along and across the new line as the trial logged it, mirrored so that the
    outside of the turn is +y; the runs grouped by the angle the trials turned."""
    model = shipped_estimate.model()
    paths = model.turn_paths[("turn", "carpet")]
    turns = (sections.start == "turn") & (sections.terrain == "carpet")
    assert paths.runs == turns.sum() and len(paths.x) == sum(len(p) for p in np.asarray(sections.turn_path, dtype=object)[turns])
    wide = paths.near(math.radians(45))
    assert 0 < wide.runs < paths.runs and np.all(np.abs(np.degrees(wide.angle) - 45) < 11.25)
    assert wide.run.max() == wide.runs - 1
    # arriving heading towards the outside (mirrored: positive), the turn brings the heading to about 0
    first = np.array([wide.theta[wide.run == r][0] for r in range(wide.runs)])
    last = np.array([wide.theta[wide.run == r][-1] for r in range(wide.runs)])
    assert np.all(first > 0.5) and np.all(np.abs(last) <= math.radians(15) + 1e-9)
    for kind in ("arc-turn", "zigzag-turn", "start-turn"):
        assert (kind, "carpet") in model.turn_paths


def test_the_transients_are_the_runs_after_their_turn(sections, shipped_estimate):
    """The first L after a corner, as the trials walked it, in the line's frame with the outside of
    the turn to +y: along an arc of corners the robot cuts wide, outwards, more than after a lone
    corner; from rest it hardly strays."""
    model = shipped_estimate.model()
    wide = {}
    for kind in ("corner", "arc", "zigzag", "start"):
        runs = model.transient_runs("fast", "carpet", kind)
        assert runs.runs == 38 and runs.x.max() <= 1.2 and runs.x.min() > -0.2
        wide[kind] = np.median([runs.y[runs.run == r].max() for r in range(runs.runs)])
    assert wide["arc"] > wide["corner"] > wide["start"]
    assert model.transient_runs("slow", "rocky", "switch").runs == 38


def test_the_paper_model_has_none_of_it(shipped_estimate):
    model = shipped_estimate.model()
    paper = model.paper()
    assert model.has_sided and not paper.has_sided and not paper.turn_paths and not paper.switch_p
    assert paper.p_length("fast", "rocky", 0.1) == model.p_length("fast", "rocky", 0.1)
