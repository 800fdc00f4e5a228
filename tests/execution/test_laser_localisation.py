"""Executions with the laser localiser: the controller follows its estimate, deterministically, and
the command line offers it without touching the shipped studies."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from rdkbook.cli import main
from rdkbook.execution.execute import LOCALISATIONS, execute_segments
from rdkbook.planning.maps import example_map, map_from_boxes, save_map
from rdkbook.robot.controller import Segment, follow_segments
from rdkbook.robot.localiser import LaserLocalisation
from rdkbook.robot.vehicle import Hexapod
from rdkbook.seeding import spawn

from test_cli_options import _data_digest

LINE = [Segment((0.4, 0.875), (1.5, 0.875), "slow")]


def test_a_laser_run_is_localised_and_deterministic():
    world = example_map()
    a = execute_segments(LINE, world, (0.4, 0.875, 0.0), run=3, stream="laser test", localisation="laser")
    b = execute_segments(LINE, world, (0.4, 0.875, 0.0), run=3, stream="laser test", localisation="laser")
    c = execute_segments(LINE, world, (0.4, 0.875, 0.0), run=4, stream="laser test", localisation="laser")
    assert a.success and not a.lost
    assert 0.0 < a.localisation_error < 0.08
    assert len(a.localisation_log.t) == pytest.approx(a.time * 10, abs=2)
    assert (a.end_pose, a.localisation_error) == (b.end_pose, b.localisation_error)
    assert a.end_pose != c.end_pose
    g = execute_segments(LINE, world, (0.4, 0.875, 0.0), run=3, stream="laser test")
    assert math.isnan(g.localisation_error) and g.localisation_log is None


def test_none_follows_the_truth():
    world = example_map()
    none = execute_segments(LINE, world, (0.4, 0.875, 0.0), run=1, stream="t", localisation="none")
    zero = execute_segments(LINE, world, (0.4, 0.875, 0.0), run=1, stream="t", localisation_sigma=0.0)
    gauss = execute_segments(LINE, world, (0.4, 0.875, 0.0), run=1, stream="t")
    assert none.end_pose == zero.end_pose != gauss.end_pose


def test_the_controller_follows_the_estimate_not_the_truth():
    room = map_from_boxes(12.0, 12.0, 0.05, ("carpet",))   # open: nothing corrects a wrong belief
    start = (5.0, 6.0, 0.0)
    segments = [Segment((5.0, 6.0), (6.5, 6.0), "slow")]
    ends = []
    for believed_y in (6.0, 6.12):
        robot = Hexapod(spawn("notebook", "test_laser_localisation", n=1)[0], terrain=room.terrain_map(),
                        obstacles=room.obstacles(), start=start)
        estimator = LaserLocalisation(room.obstacle, room.resolution, start,
                                      spawn("notebook", "test_laser_localisation", "loc", n=3),
                                      believed_start=(5.0, believed_y, 0.0))
        follow_segments(robot, segments, localisation=estimator)
        ends.append(robot.pose[1])
    # believing itself 12 cm to the left, the robot steers 12 cm to the right of the line
    assert ends[0] - ends[1] == pytest.approx(0.12, abs=0.04)


def test_bad_localisation_is_refused():
    assert LOCALISATIONS == ("gaussian", "laser", "none")
    with pytest.raises(ValueError, match="localisation='lidar'"):
        execute_segments(LINE, example_map(), (0.4, 0.875, 0.0), localisation="lidar")
    with pytest.raises(ValueError, match="not both"):
        follow_segments(None, LINE, localisation_sigma=0.05, pose_rng=np.random.default_rng(0),
                        localisation=object())


def test_validate_localisation_laser_on_a_map(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    save_map(map_from_boxes(3.0, 1.5, 0.05, ("carpet",), [(1.4, 1.6, 0.0, 0.4)]), tmp_path / "strip.map")
    poses = ["--start", "0.425,0.775,0", "--goal", "2.575,0.775,0"]
    before = _data_digest()
    code = main(["validate", "--map", "strip.map", *poses, "--mu", "0", "--runs", "3", "--localisation", "laser",
                 "--jobs", "1", "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    report = json.loads(out)
    plans = report["plans"]
    assert plans and all(p["runs"] == 3 for p in plans)
    assert all(isinstance(p["lost_runs"], int) and 0 <= p["lost_runs"] <= 3 for p in plans)
    assert report["summary"]["localised_runs"] == 3 * len(plans)
    assert report["summary"]["lost_runs"] == sum(p["lost_runs"] for p in plans)
    assert _data_digest() == before
    assert main(["validate", "--map", "strip.map", *poses, "--mu", "0", "--runs", "2", "--jobs", "1", "--json"]) == 0
    gaussian = json.loads(capsys.readouterr().out)
    assert all(p["lost_runs"] is None for p in gaussian["plans"])   # no localiser ran, none lost
    assert not {"lost_runs", "localised_runs", "lost_fraction"} & set(gaussian["summary"])
    with pytest.raises(SystemExit) as exit_:
        main(["validate", "--map", "strip.map", *poses, "--runs", "3", "--localisation", "lidar"])
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and "'lidar'" in err and len(err.strip().splitlines()) == 1


def test_compare_buffers_plans_both_and_executes_with_the_laser(tmp_path, monkeypatch):
    from rdkbook.execution.localisation_study import compare_buffers

    monkeypatch.setenv("RDKBOOK_CACHE_DIR", str(tmp_path))
    # a corridor 0.6 m wide: the constant buffer leaves the RDK 5 cm a side, the local one more
    world = map_from_boxes(3.0, 1.6, 0.05, ("carpet",), [(1.0, 2.0, 0.0, 0.5), (1.0, 2.0, 1.1, 1.6)], name="narrows")
    before = _data_digest()
    c = compare_buffers([(world, (0.425, 0.825, 0.0), (2.575, 0.825, 0.0))], runs=2, mus=(1.0,), jobs=1)
    rows = c.rows()
    assert {r["buffer"] for r in rows} == {"constant", "local", "conditioned"}   # the study's three models
    assert all(r["runs"] == 2 for r in rows)
    constant, local = (next(r for r in rows if r["buffer"] == b) for b in ("constant", "local"))
    assert local["p_predicted"] > constant["p_predicted"]     # more room planned where the laser localises well
    assert _data_digest() == before


def _strip():
    from rdkbook.execution.generalisation import map_example

    world = map_from_boxes(3.0, 1.5, 0.05, ("carpet",), [(1.4, 1.6, 0.0, 0.4)], name="strip")
    return map_example(world, (0.425, 0.775, 0.0), (2.575, 0.775, 0.0))


def test_the_runs_the_localiser_lost_are_counted_per_plan_and_in_the_summary(tmp_path):
    from rdkbook.execution.generalisation import validate_maps
    from rdkbook.robot.localiser import LocaliserParams

    ex, path = _strip(), tmp_path / "laser.csv"
    first = validate_maps([ex], runs=6, mus=(0.0,), jobs=1, localisation="laser", path=path, cache=False, pieces=False)
    assert first.plans[0].lost_runs == 0          # a short walk beside walls: never lost at 25 cm
    from rdkbook.execution.results import example_plans, execution_study

    plans = example_plans(ex, (0.0,))
    errors = execution_study(plans, [0], runs=6, jobs=1, cache=False, localisation="laser")["localisation_error_m"]
    assert errors.gt(0).all() and errors.nunique() == 6
    threshold = float(errors.median())   # the same runs, judged lost beyond their median error
    v = validate_maps([ex], runs=6, mus=(0.0,), jobs=1, localisation="laser", cache=False, pieces=False,
                      localiser=LocaliserParams(lost_distance=threshold))
    assert v.plans[0].lost_runs == int((errors > threshold).sum()) == 3
    s = v.summary()
    assert (s["lost_runs"], s["localised_runs"], s["lost_fraction"]) == (3, 6, 0.5)
    assert v.maps[0].to_dict()["lost_runs"] == 3
    assert validate_maps([ex], runs=2, mus=(0.0,), jobs=1, cache=False, pieces=False).plans[0].lost_runs is None


def test_a_laser_study_is_keyed_by_the_localisers_behaviour_and_cached_with_its_columns(tmp_path):
    from rdkbook.execution.results import LASER_COLUMNS, example_plans, execution_study, study_key
    from rdkbook.robot.localiser import LocaliserParams

    ex = _strip()
    plans = example_plans(ex, (0.0,))
    plan = plans.plans[0]
    key = lambda **kw: study_key(plan, ex.world, runs=2, seed=0, localisation_sigma=0.0, **kw)  # noqa: E731
    assert key(localisation="laser") == key(localisation="laser", localiser=LocaliserParams())
    assert key(localisation="laser") != key(localisation="laser", localiser=LocaliserParams(particles=100))
    assert key() == key(localiser=LocaliserParams(particles=100))   # the Gaussian studies have no localiser
    path = tmp_path / "laser.csv"
    table = execution_study(plans, runs=2, jobs=1, localisation="laser", path=path, write=True)
    assert list(table.columns[-2:]) == list(LASER_COLUMNS) and table["lost"].dtype == bool
    again = execution_study(plans, runs=2, jobs=1, localisation="laser", path=path)
    assert again.equals(table)
    path.write_text(table.drop(columns=["lost"]).to_csv(index=False))    # a cache without the column: executed again
    assert execution_study(plans, runs=2, jobs=1, localisation="laser", path=path).equals(table)
