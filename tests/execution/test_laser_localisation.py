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
    plans = json.loads(out)["plans"]
    assert plans and all(p["runs"] == 3 for p in plans)
    assert _data_digest() == before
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
    assert {r["buffer"] for r in rows} == {"constant", "local"}
    assert all(r["runs"] == 2 for r in rows)
    constant, local = (next(r for r in rows if r["buffer"] == b) for b in ("constant", "local"))
    assert local["p_predicted"] > constant["p_predicted"]     # more room planned where the laser localises well
    assert _data_digest() == before
