"""The buffer study's maps, its hold-out sets, its cache and its command (beyond the paper: its §VI)."""

from __future__ import annotations

import pytest

from rdkbook.execution import localisation_study as study
from rdkbook.execution.generalisation import DEVELOPMENT_SEEDS, TEST_SEEDS
from rdkbook.planning.generated import generate
from rdkbook.planning.maps import map_from_boxes

from test_cli_options import _data_digest


def _free_rows(world, x: float) -> int:
    """Free cells across the corridor at ``x``."""
    col = world.cell(x, 5.0)[1]
    rows = range(world.cell(x, 4.0)[0], world.cell(x, 7.0)[0])
    return sum(not world.obstacle[r, col] for r in rows)


def test_room_and_corridor_moves_its_upper_wall_and_takes_pillars():
    default, wide = study.room_and_corridor(), study.room_and_corridor(upper_wall=5.55)
    assert _free_rows(default, 13.35) == 14 and _free_rows(wide, 13.35) == 18   # 0.7 m and 0.9 m
    assert not default.obstacle[default.cell(11.6, 5.45)] and default.obstacle[default.cell(11.6, 5.6)]  # a niche
    assert not wide.obstacle[wide.cell(11.6, 5.6)] and wide.obstacle[wide.cell(11.6, 5.75)]            # moved up
    assert (wide.obstacle[:, : wide.cell(9.9, 0)[1]] == default.obstacle[:, : default.cell(9.9, 0)[1]]).all()
    pillared = study.room_and_corridor(pillars=[(4.8, 5.2, 4.8, 5.2)])
    assert pillared.obstacle.sum() - default.obstacle.sum() == 64 and pillared.obstacle[pillared.cell(5.0, 5.0)]
    with pytest.raises(ValueError, match="upper_wall=4.5"):
        study.room_and_corridor(upper_wall=4.5)


def test_room_beside_puts_the_open_room_before_the_generated_map():
    seed = study.HELD_OUT_SEEDS[0]
    g = generate(seed)
    world, start, goal = study.room_beside(seed)
    ny, nx = g.map.shape
    room = int(round(study.ROOM_SIZE / world.resolution))
    assert world.shape == (room, room + nx)
    assert not world.obstacle[:, :room].any()                  # the room is open (its walls are the map's edge)
    row0 = (room - ny) // 2
    assert (world.obstacle[row0:row0 + ny, room:] == g.map.obstacle).all()
    assert (world.terrain[row0:row0 + ny, room:] == g.map.terrain).all()
    assert world.obstacle[:row0, room:].all() and world.obstacle[row0 + ny:, room:].all()
    assert start == study.ROOM_START
    assert goal == pytest.approx((study.ROOM_SIZE + g.goal[0], row0 * world.resolution + g.goal[1], g.goal[2]))
    assert world.cell(*goal[:2]) == (row0 + g.map.cell(*g.goal[:2])[0], room + g.map.cell(*g.goal[:2])[1])


def test_the_held_out_maps_are_development_maps_nobody_tuned_k_on():
    assert set(study.HELD_OUT_SEEDS) <= set(DEVELOPMENT_SEEDS) and not set(study.HELD_OUT_SEEDS) & set(TEST_SEEDS)
    names = list(study.study_worlds())
    assert names[:2] == list(study.TUNING_MAPS)
    assert names[2:] == [f"room + generated {s}" for s in study.HELD_OUT_SEEDS]
    assert list(study.study_worlds(["generated 2000"])) == ["generated 2000"]
    with pytest.raises(ValueError, match="no study map"):
        study.study_worlds(["atlantis"])


def test_the_study_cache_lives_beside_the_error_maps_never_in_data(tmp_path, monkeypatch):
    monkeypatch.setenv("RDKBOOK_CACHE_DIR", str(tmp_path))
    assert study.study_cache_path() == tmp_path / "localisation-study" / "executions_laser.csv"
    monkeypatch.setenv("RDKBOOK_CACHE_DIR", "")
    assert study.study_cache_path() is None


def test_compare_buffers_reads_its_executions_back_from_the_cache(tmp_path, monkeypatch):
    import rdkbook.execution.results as results

    monkeypatch.setenv("RDKBOOK_CACHE_DIR", str(tmp_path))
    world = map_from_boxes(3.0, 1.6, 0.05, ("carpet",), [(1.0, 2.0, 0.0, 0.5), (1.0, 2.0, 1.1, 1.6)], name="narrows")
    problem = [(world, (0.425, 0.825, 0.0), (2.575, 0.825, 0.0))]
    path = tmp_path / "laser.csv"
    before = _data_digest()
    first = study.compare_buffers(problem, runs=2, mus=(1.0,), jobs=1, path=path)
    assert path.is_file() and _data_digest() == before

    def no_more_executions(*args, **kwargs):
        raise AssertionError("executed again although the cache holds these executions")

    monkeypatch.setattr(results, "monte_carlo", no_more_executions)
    again = study.compare_buffers(problem, runs=2, mus=(1.0,), jobs=1, path=path)
    assert again.rows() == first.rows()
    assert all(r["lost_runs"] == 0 for r in again.rows())
    with pytest.raises(AssertionError, match="executed again"):   # more runs: not in the cache
        study.compare_buffers(problem, runs=3, mus=(1.0,), jobs=1, path=path)


def test_the_study_command_refuses_bad_input_in_one_line(capsys):
    for argv in (["--runs", "0"], ["--runs", "x"], ["--jobs", "0"], ["--bogus"], ["--out", "x.csv", "--ship"]):
        assert study.main(argv) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and "error" in err, argv
        assert argv[-1].lstrip("-") in err


def test_the_summary_reports_both_sets_and_every_plan(tmp_path, monkeypatch):
    """A BufferStudy of two tiny comparisons: every plan a row, each set's buffers summarised."""
    monkeypatch.setenv("RDKBOOK_CACHE_DIR", str(tmp_path))
    world = map_from_boxes(3.0, 1.6, 0.05, ("carpet",), [(1.0, 2.0, 0.0, 0.5), (1.0, 2.0, 1.1, 1.6)], name="narrows")
    c = study.compare_buffers([(world, (0.425, 0.825, 0.0), (2.575, 0.825, 0.0))], runs=2, mus=(1.0,), jobs=1)
    s = study.BufferStudy(c, c, 2, 0)
    assert [r["set"] for r in s.rows()] == ["tuning"] * len(c.rows()) + ["held out"] * len(c.rows())
    summary = s.summary()
    assert summary["k"] == study.BUFFER_K and summary["held_out_seeds"] == list(study.HELD_OUT_SEEDS)
    for name in ("tuning", "held_out"):
        assert summary[name]["local"]["localised_runs"] == 2 * len(c.local.plans)
        assert summary[name]["constant"]["plans_checked"] == len(c.constant.plans)
        assert summary[name]["conditioned"]["plans_checked"] == len(c.conditioned.plans) >= 1
    assert {r["buffer"] for r in s.rows()} == set(study.STUDY_MODELS)


def test_the_conditioned_model_plans_unbuffered_and_prices_with_the_levels(tmp_path, monkeypatch):
    """The σ-conditioned model's plans come from LocalisedPlanner on the map as it is: with every
    level's table replaced by the 5 cm one, its plans and promises are the ordinary planner's on the
    unbuffered map (not the constant buffer's, which plans on a map thickened by 5 cm)."""
    from rdkbook.planning.planner import Planner
    from rdkbook.risk.localised_success import LocalisedSuccess
    from rdkbook.risk.success import load_success_model
    from rdkbook.paths import shipped

    monkeypatch.setenv("RDKBOOK_CACHE_DIR", str(tmp_path))
    world = map_from_boxes(3.0, 1.6, 0.05, ("carpet",), [(1.0, 2.0, 0.0, 0.5), (1.0, 2.0, 1.1, 1.6)], name="narrows")
    start, goal = (0.425, 0.825, 0.0), (2.575, 0.825, 0.0)
    five = load_success_model(shipped("success_laser.csv"))
    same = LocalisedSuccess((0.01, 0.05), (five, five))
    v = study.validate_conditioned([(world, start, goal)], same, runs=2, mus=(1.0,))
    plain = Planner(world, model=five).plan(start, goal, 1.0)
    buffered = Planner(study.buffered_map(world, "constant"), model=five).plan(start, goal, 1.0)
    (check,) = v.plans
    assert check.p_predicted == pytest.approx(plain.p_success, rel=1e-9)
    assert abs(check.p_predicted - buffered.p_success) > 0.01
    assert check.lost_runs is not None                    # executed with the laser localiser


@pytest.mark.timeout(900)  # every plan of the study planned afresh: over a minute of CPU, 300 s at a load of 7-10
def test_the_shipped_study_holds_every_plans_executions(monkeypatch):
    """Notebook 10 reads the shipped study: every plan of the three models must find its executions
    there (nothing executed), and the file must not change by being read."""
    import rdkbook.execution.results as results

    def refuse(*args, **kwargs):
        raise AssertionError("the shipped localisation study is stale: "
                             "run `python -m rdkbook.execution.localisation_study --ship`")

    monkeypatch.setattr(results, "monte_carlo", refuse)
    before = study.LOCALISATION_STUDY_PATH.read_bytes()
    s = study.buffer_study(path=study.LOCALISATION_STUDY_PATH, write=False)
    assert study.LOCALISATION_STUDY_PATH.read_bytes() == before
    summary = s.summary()
    for name in ("tuning", "held_out"):
        assert set(summary[name]) == set(study.STUDY_MODELS)
        for model in study.STUDY_MODELS:
            assert summary[name][model]["plans_checked"] >= 2
            assert summary[name][model]["localised_runs"] == study.STUDY_RUNS * summary[name][model]["plans_checked"]
