"""The notebooks' rendered paragraphs say what the plans and the map compute (rdkbook.course.prose)."""

import re

import pytest

from rdkbook.course.prose import corners, describe_free_turns, describe_map, describe_plans
from rdkbook.course.story import opening_of
from rdkbook.execution.results import example_plans
from rdkbook.planning.examples import example_1
from rdkbook.planning.lattice import LatticeParams
from rdkbook.planning.planner import Planner


def test_describe_map_reads_example_1s_openings_off_its_grid():
    text = describe_map(example_1())
    # the map's design (rdkbook.planning.examples): opening 1 rocky for 1.4 m, opening 2 rocky in its
    # 0.4 m throat, opening 3 the way round above the wall, 2.8–4 m
    assert "The wall spans x = 1.60–2.40 m" in text
    assert "**opening 1**: y = 0.85–1.45 m, 0.60 m wide (10.0 cm either side" in text
    assert "1.40 m of rocky terrain" in text and "0.40 m of rocky terrain" in text
    assert "**opening 3**: y = 2.80–4.00 m, 1.20 m wide (40.0 cm either side" in text
    assert "**opening 4**" not in text


def test_describe_plans_has_one_line_per_plan_with_its_opening(example_1_plans):
    text = describe_plans(example_1_plans)
    numbered = re.findall(r"^(\d+)\. from μ = .*?through \*\*opening (\d)", text, flags=re.M)
    assert [int(n) for n, _ in numbered] == list(range(1, len(example_1_plans.plans) + 1))
    assert numbered[0][1] == "1"  # the fastest plan takes the opening in line with start and goal
    assert [int(k) for _, k in numbered] == [opening_of(q, example_1_plans.example) for q in example_1_plans.plans]
    used = len({k for _, k in numbered})
    assert text.endswith(f"{len(numbered)} distinct plans through {used} of the wall's 3 openings.")


@pytest.fixture(scope="module")
def free_and_charged(example_1_plans):
    ex = example_1_plans.example
    mus = (0.0, 1.0, 10.0, 100.0)
    free = example_plans(ex, mus, Planner(ex.map, ex.footprint, ex.model(), LatticeParams(charge_turns=False)))
    return free, example_plans(ex, mus, ex.planner())


def test_describe_free_turns_says_the_controller_turns_less_than_the_whole_angles(free_and_charged):
    free, charged = free_and_charged
    text = describe_free_turns(free, charged, lambda q: opening_of(q, free.example))
    assert f"finds **{len(free.plans)}** distinct plans (corners charged: {len(charged.plans)})" in text
    whole = re.search(r"adds ([\d.]+)(?:–([\d.]+))? s \(`turning_s`\)", text)
    actual = re.search(r"would turn in place for ([\d.]+)(?:–([\d.]+))? s", text)
    assert whole and actual
    # free turns zig-zag: more turns than corners, and the controller's corners cost less than the angles
    assert max(corners(q) for q in free.plans) > max(corners(q) for q in charged.plans)
    assert float(actual.group(2) or actual.group(1)) < float(whole.group(2) or whole.group(1))
    assert float(actual.group(1)) < float(whole.group(1))
