"""Validation on maps nobody tuned for (rdkbook.execution.generalisation, issue 22)."""

from __future__ import annotations

import json
import math

import pytest

from rdkbook.execution.generalisation import (DEVELOPMENT_SEEDS, TEST_SEEDS, MapCheck, chosen_plans,
                                              safety_order_violations, spearman, generated_example)
from rdkbook.execution.results import study_stream
from rdkbook.execution.validation import PlanCheck


def check(label, p, k, n=100, example="m"):
    from rdkbook.risk.success import clopper_pearson

    lo, hi = clopper_pearson(k, n)
    return PlanCheck(example, label, 0.0, n, p, k / n, (float(lo), float(hi)), 10.0, 10.0, 1.0, 0.0)


def test_the_test_set_is_written_down_and_apart_from_the_development_set():
    assert len(TEST_SEEDS) >= 20 and not set(TEST_SEEDS) & set(DEVELOPMENT_SEEDS)


def test_chosen_plans_keep_the_fastest_and_the_safest():
    assert chosen_plans(3) == [0, 1, 2]
    picked = chosen_plans(9, 5)
    assert picked[0] == 0 and picked[-1] == 8 and len(picked) == 5 and picked == sorted(set(picked))


def test_spearman_is_rank_correlation():
    assert spearman([0.1, 0.5, 0.9], [0.2, 0.6, 0.95]) == pytest.approx(1.0)
    assert spearman([0.1, 0.5, 0.9], [0.9, 0.6, 0.2]) == pytest.approx(-1.0)
    assert math.isnan(spearman([0.1, 0.5], [0.2, 0.3]))


def test_five_plans_with_one_neighbouring_pair_swapped_meet_the_spearman_floor():
    """1 − 6·2/(5·24) = 0.9 exactly: the floor is met, not missed by floating point."""
    from rdkbook.execution.generalisation import MapValidation

    assert spearman([0.1, 0.3, 0.5, 0.7, 0.9], [0.1, 0.3, 0.5, 0.9, 0.7]) == 0.9
    plans = tuple(check(f"({k})", p, e) for k, (p, e) in enumerate([(0.1, 10), (0.3, 30), (0.5, 50), (0.7, 90),
                                                                     (0.9, 70)], start=1))
    summary = MapValidation((MapCheck("generated_7", 7, plans),), "measured").summary()
    assert summary["maps_below_spearman"] == []


def test_the_spearman_ceiling_tells_plans_apart_only_beyond_their_sampling_noise():
    """Five plans executing 0.1 … 0.9 at 100 runs can always be ranked (ceiling 1); four executing
    0.89–0.97 cannot, even by a model that knew their rates (the development map 1006's executions):
    a map below 0.9 with such a ceiling is not counted among the measurable misses, one with a high
    ceiling is."""
    from rdkbook.execution.generalisation import MapValidation, spearman_ceiling

    assert spearman_ceiling([0.1, 0.3, 0.5, 0.7, 0.9], 100, key="spread") == 1.0
    tied = spearman_ceiling([0.96, 0.97, 0.92, 0.89], 100, key="tied")
    assert tied < 0.9 and tied == spearman_ceiling([0.96, 0.97, 0.92, 0.89], 100, key="tied")
    assert spearman_ceiling([0.96, 0.97, 0.92, 0.89], 10_000, key="tied") == 1.0  # more runs resolve them
    assert math.isnan(spearman_ceiling([0.5, 0.5, 0.5], 100))
    noisy = tuple(check(f"({k})", p, e) for k, (p, e) in enumerate([(0.8, 96), (0.9, 97), (0.95, 92), (0.99, 89)], 1))
    clear = tuple(check(f"({k})", p, e) for k, (p, e) in enumerate([(0.9, 10), (0.7, 30), (0.5, 50), (0.3, 70)], 1))
    summary = MapValidation((MapCheck("generated_6", 6, noisy), MapCheck("generated_7", 7, clear)),
                            "measured").summary()
    assert summary["maps_below_spearman"] == ["generated_6", "generated_7"]
    assert summary["maps_below_spearman_measurable"] == ["generated_7"]
    assert MapCheck("generated_6", 6, noisy).to_dict()["spearman_ceiling"] < 0.9


def test_a_safer_plan_that_executes_significantly_worse_is_flagged():
    faster, safer = check("(1)", 0.5, 80), check("(2)", 0.9, 50)
    assert safety_order_violations([faster, safer]) == [("(1)", "(2)")]
    assert safety_order_violations([faster, check("(2)", 0.9, 77)]) == []  # not significant


def test_a_map_check_reports_the_contract_keys():
    m = MapCheck("generated_7", 7, (check("(1)", 0.2, 30), check("(2)", 0.6, 55), check("(3)", 0.9, 88)))
    d = m.to_dict()
    assert set(d) >= {"name", "seed", "plans", "mean_abs_dp", "max_abs_dp", "spearman"}
    assert d["plans"] == 3 and d["mean_abs_dp"] == pytest.approx((0.1 + 0.05 + 0.02) / 3)
    assert d["max_abs_dp"] == pytest.approx(0.1) and d["spearman"] == pytest.approx(1.0)


def test_the_same_plan_has_the_same_stream_whoever_found_it():
    ex = generated_example(DEVELOPMENT_SEEDS[0])
    a = ex.planner().plan(ex.start, ex.goal, 0.0)
    b = ex.planner(model="paper").plan(ex.start, ex.goal, 0.0)
    assert study_stream(ex.name, a) == study_stream(ex.name, a)
    if [(s.start, s.end) for s in a.segments] == [(s.start, s.end) for s in b.segments]:
        assert study_stream(ex.name, a) == study_stream(ex.name, b)


def test_validate_generated_json_contract(tmp_path, monkeypatch, capsys):
    """Through ``rdkbook.cli.main`` in this process, in an empty folder (a new process would add only
    the interpreter's start and the imports; tests/test_bad_input.py runs ``python -m rdkbook`` end to
    end): the JSON's keys, one map, the seed asked for, and nothing left in the folder."""
    from rdkbook.cli import main

    monkeypatch.chdir(tmp_path)
    code = main(["validate", "--generated", "1", "--seed", str(DEVELOPMENT_SEEDS[0]), "--runs", "3", "--jobs", "1",
                 "--mu", "0,100", "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert list(tmp_path.iterdir()) == []
    data = json.loads(out)
    assert set(data) >= {"plans", "maps", "summary"}
    assert data["plans"] and all(p["map"] == f"generated_{DEVELOPMENT_SEEDS[0]}" for p in data["plans"])
    assert {"name", "seed", "plans", "mean_abs_dp", "max_abs_dp", "spearman"} <= set(data["maps"][0])
    assert data["maps"][0]["seed"] == DEVELOPMENT_SEEDS[0]
    assert {"mean_abs_dp", "max_abs_dp", "optimistic", "spearman_min", "model"} <= set(data["summary"])


@pytest.mark.parametrize("args, message", [
    (["--map", "x.map"], "--map FILE needs --start"),
    (["--generated", "1", "--map", "x.map"], "not both"),
    (["--start", "0,0,0"], "--start is for --map"),
    (["--generated", "0"], "must be an integer ≥ 1"),
    (["--generated", "1", "--mu", "1,-2"], "≥ 0"),
])
def test_bad_validate_options_are_one_line(args, message, capsys):
    """Through ``rdkbook.cli.main`` in this process, as tests/test_bad_input.py runs its table (a
    traceback would escape as an exception and fail the test); tests/test_bad_input.py also runs a
    few bad inputs end to end as real processes."""
    from rdkbook.cli import main

    try:
        code = main(["validate", *args])
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1 and out == "", err


def test_validate_maps_writes_its_executions_to_a_path_given_as_text(tmp_path):
    """``path`` as the CLI passes it (a string), not only a Path: the table is written there."""
    from rdkbook.execution.generalisation import map_example, validate_maps
    from rdkbook.planning.maps import map_from_boxes

    world = map_from_boxes(3.0, 1.5, 0.05, ("carpet",), [(1.4, 1.6, 0.0, 0.4)], name="strip")
    ex = map_example(world, (0.425, 0.775, 0.0), (2.575, 0.775, 0.0))
    out = tmp_path / "sub" / "executions.csv"
    v = validate_maps([ex], runs=2, mus=(0.0,), jobs=1, cache=False, pieces=False, write=True, path=str(out))
    import pandas as pd

    table = pd.read_csv(out)
    assert len(table) == 2 and set(table["example"]) == {"strip"} and v.plans[0].runs == 2
