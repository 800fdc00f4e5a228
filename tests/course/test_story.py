"""rdkbook.course.story: the features the paper's story tells plans apart by (issue 23)."""

import dataclasses

import pytest

from rdkbook.course.story import STORY_MODEL, features, fig7_indices, opening_of, openings, slow_in_opening
from rdkbook.execution.results import example_plans
from rdkbook.planning.examples import example_1, example_2, example_3


@pytest.fixture(scope="module")
def fig7():
    ex = example_1()
    return example_plans(ex, planner=ex.planner(model=STORY_MODEL))


@pytest.fixture(scope="module")
def fig9():
    ex = example_3()
    return example_plans(ex, planner=ex.planner(model=STORY_MODEL))


def test_openings_are_numbered_from_the_bottom():
    # the gaps of example_1's docstring: y = 0.85–1.45, 1.6–2.2 and above 2.8 m (a flipped map breaks this)
    flat = lambda gaps: [y for gap in gaps for y in gap]  # noqa: E731
    assert flat(openings(example_1())) == pytest.approx([0.85, 1.45, 1.6, 2.2, 2.8, 4.0])
    assert flat(openings(example_3())) == pytest.approx([1.2, 1.8, 2.0, 3.2])


def test_an_example_without_a_wall_has_no_openings():
    with pytest.raises(ValueError, match="example_2 has no wall"):
        openings(example_2())


def test_each_plan_is_told_by_its_opening_and_controller(fig7):
    ex = fig7.example
    got = [(opening_of(p, ex), slow_in_opening(p, ex)) for p in fig7.plans]
    assert got[0] == (1, False) and got[-1][1] is False and got[-1][0] == 3
    assert (1, True) in got and (2, True) in got
    safest = features(fig7.plans[-1], ex)
    assert safest.rough_length_m == 0.0 and safest.slow_length_m == 0.0


def test_a_paper_plan_without_its_counterpart_is_left_out(fig7):
    full = fig7_indices(fig7)
    assert sorted(full) == [1, 2, 3, 4, 5]
    three = full[3]
    keep = [i for i in range(len(fig7.plans)) if i != three]
    without = dataclasses.replace(fig7, mus=tuple(fig7.mus[i] for i in keep), plans=tuple(fig7.plans[i] for i in keep))
    found = fig7_indices(without)
    # with no slow plan through the first opening there is no (3), and neither (2) nor (4) can be placed
    assert sorted(found) == [1, 5]


def test_time_budget_counts_the_turns_a_plan_makes(fig9):
    """Example 3 starts heading 45° up and ends heading 45° down: every route turns through at least
    90° in all, in turns in place (the lattice changes heading nowhere else)."""
    import math

    from rdkbook.course.story import time_budget

    for plan in fig9.plans:
        b = time_budget(plan)
        assert b.corners == sum(s.controller == "turn_in_place" for s in plan.segments) >= 2
        assert math.pi / 2 - 1e-9 <= b.turn_rad < 2 * math.pi
        assert b.walking_s > 0 and b.turning_s > 0 and b.length_m > 0


def test_fig9_s_medium_route_needs_the_narrow_first_opening(fig9):
    """describe_fig9_map's claim: in a wider opening 1 (0.75 m, as the map had it before) the slow
    controller is the cheaper buy, and the medium-risk plan is the high-risk route driven slowly."""
    from rdkbook.course.story import fig9_indices
    from rdkbook.planning.maps import map_from_boxes

    ex, narrow = fig9.example, fig9
    levels = fig9_indices(narrow)
    high, medium = (features(narrow.plans[levels[k]], ex) for k in ("high", "medium"))
    assert (high.opening, medium.opening) == (1, 2) and medium.length_m > high.length_m + 0.5
    obstacles = [(2.5, 2.8, 0.0, 1.1), (2.5, 2.8, 1.85, 2.0), (2.5, 2.8, 3.2, 4.0)]   # opening 1: y = 1.1–1.85 m
    patches = [("rocky", (2.275, 3.025, 1.1, 1.85)), ("rocky", (2.5, 2.8, 2.0, 2.5))]
    world = map_from_boxes(5.0, 4.0, 0.05, ("carpet", "rocky"), obstacles, patches, name="example_3")
    wide_ex = dataclasses.replace(ex, world=world, map=world)
    wide = example_plans(wide_ex, planner=wide_ex.planner(model=STORY_MODEL))
    levels = fig9_indices(wide)
    high, medium = (features(wide.plans[levels[k]], wide_ex) for k in ("high", "medium"))
    assert medium.opening == high.opening == 1 and medium.slow_in_opening
    assert medium.length_m == pytest.approx(high.length_m, abs=0.05)


def test_rocky_stretch_reads_the_throat_of_each_opening():
    from rdkbook.course.story import rocky_stretch

    ex = example_3()
    one, two = openings(ex)
    assert rocky_stretch(ex, one) == pytest.approx(one)           # opening 1 rocky across its width
    assert rocky_stretch(ex, two) == pytest.approx((2.0, 2.5))    # opening 2 only in its lower part
    assert rocky_stretch(example_1(), openings(example_1())[2]) is None
