"""The command line covers the Python API's choices (issue 10): plan's success table, footprint, turn
rate, free turns, picture, exit statuses, warnings; success and characterize write into the current
directory, never into the shipped data by default."""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import pandas as pd
import pytest

from rdkbook.cli import main
from rdkbook.planning.lattice import POINT, Footprint, LatticeParams
from rdkbook.planning.maps import parse_map
from rdkbook.planning.planner import Planner
from rdkbook.risk.success import load_success_model

ROOT = Path(__file__).resolve().parent.parent


def _tiny_map() -> str:
    """2 × 1 m at 5 cm: a small block, then a rocky patch, open carpet around them."""
    rows = []
    for r in range(20):
        rows.append("".join("#" if 10 <= c <= 11 and 8 <= r <= 11 else "r" if 20 <= c <= 27 and 6 <= r <= 13 else "."
                            for c in range(40)))
    return "resolution 0.05\nlegend # obstacle\nlegend . carpet\nlegend r rocky\ngrid\n" + "\n".join(rows[::-1]) + "\n"


TINY = _tiny_map()
START, GOAL = (0.325, 0.475, 0.0), (1.825, 0.825, 0.0)
POSES = ["--start", "0.325,0.475,0", "--goal", "1.825,0.825,0"]


def _data_digest() -> str:
    h = hashlib.sha1()
    for p in sorted((ROOT / "data").rglob("*")):
        if p.is_file():
            h.update(str(p).encode() + p.read_bytes())
    return h.hexdigest()


@pytest.fixture
def tiny(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "tiny.map").write_text(TINY)
    return tmp_path


def _plan_json(capsys, *argv):
    code = main(["plan", "--map", "tiny.map", *POSES, "--json", *argv])
    out, err = capsys.readouterr()
    return code, json.loads(out), err


def test_plan_options_reach_the_planner(tiny, capsys):
    code, d, err = _plan_json(capsys, "--mu", "1", "--footprint", "point", "--turn-rate", "0.5")
    assert code == 0 and err == ""
    expected = Planner(parse_map(TINY, name="tiny"), POINT, load_success_model(),
                       LatticeParams(turn_rate=0.5)).plan(START, GOAL, 1.0)
    assert d["cost"] == pytest.approx(expected.cost) and len(d["segments"]) == len(expected.segments)
    turns = [s for s in d["segments"] if s["controller"] == "turn_in_place"]
    assert turns, "the plan on the tiny map turns"
    _, fast_turns, _ = _plan_json(capsys, "--mu", "1", "--footprint", "point", "--turn-rate", "1.0")
    for s in turns:  # a charged turn costs its time, at most |Δθ| / turn rate
        angle = math.radians(abs((s["end"][2] - s["start"][2] + 180) % 360 - 180))
        assert 0 < s["time_s"] <= angle / 0.5 + 1e-9 and s["cost"] == pytest.approx(s["time_s"])
    quick = Planner(parse_map(TINY, name="tiny"), POINT, load_success_model(),
                    LatticeParams(turn_rate=1.0)).plan(START, GOAL, 1.0)
    assert fast_turns["cost"] == pytest.approx(quick.cost) and quick.cost != pytest.approx(expected.cost)
    code, free, _ = _plan_json(capsys, "--mu", "1", "--footprint", "point", "--turn-rate", "0.5", "--free-turns")
    assert code == 0 and all(s["cost"] == 0 for s in free["segments"] if s["controller"] == "turn_in_place")
    assert free["cost"] < d["cost"]
    # --footprint LxW is the Footprint(length, width) of the Python API
    # a small rectangle (with the paper's free turns: on this 1 m tall map the corners' exits leave
    # a rectangle no way round the block)
    code = main(["plan", "--map", "tiny.map", *POSES, "--mu", "1", "--footprint", "0.1x0.05", "--free-turns",
                 "--json"])
    box = json.loads(capsys.readouterr().out)
    p = Planner(parse_map(TINY, name="tiny"), Footprint(0.1, 0.05), load_success_model(),
                LatticeParams(charge_turns=False)).plan(START, GOAL, 1.0)
    assert code == 0 and p.found and box["cost"] == pytest.approx(p.cost)
    point = Planner(parse_map(TINY, name="tiny"), POINT, load_success_model()).plan(
        START, GOAL, 1.0)
    assert point.cost != pytest.approx(p.cost)                         # the footprint matters here
    assert d["terrain_order"] == ["carpet", "rocky"] and d["requested_start"] == [0.325, 0.475, 0.0]


def test_plan_with_another_success_table(tiny, capsys):
    table = pd.read_csv(ROOT / "data" / "success.csv")
    table.loc[table.controller == "fast", "speed_m_s"] *= 3     # a much faster fast gait
    table.to_csv(tiny / "quick.csv", index=False)
    _, shipped, _ = _plan_json(capsys, "--mu", "0", "--robot", "point")
    code, quick, _ = _plan_json(capsys, "--mu", "0", "--robot", "point", "--success", "quick.csv")
    def walking(d):
        return sum(s["time_s"] for s in d["segments"] if s["controller"] != "turn_in_place")

    assert code == 0 and walking(quick) == pytest.approx(walking(shipped) / 3, rel=0.05)


def test_no_plan_is_exit_1_with_json_and_text(tiny, capsys):
    (tiny / "walled.map").write_text("resolution 0.05\nlegend # obstacle\nlegend . carpet\ngrid\n..#..\n..#..\n")
    argv = ["plan", "--map", "walled.map", "--start", "0.025,0.025,0", "--goal", "0.225,0.025,0", "--mu", "1",
            "--robot", "point"]
    assert main(argv + ["--json"]) == 1
    d = json.loads(capsys.readouterr().out)
    assert d["found"] is False and d["time_s"] is None and d["message"]
    assert main(argv) == 1 and "no plan: the goal cannot be reached" in capsys.readouterr().out


def test_radians_warning_and_snapping_report(tiny, capsys):
    code = main(["plan", "--map", "tiny.map", "--start", "0.31,0.46,1.57", "--goal", "1.825,0.825,0", "--mu", "1",
                 "--robot", "point"])
    out, err = capsys.readouterr()
    assert code == 0
    assert err.splitlines() == ["rdkbook plan: warning: start θ = 1.57 is read as degrees, as --start expects; if "
                                "you meant radians, give 90.0"]
    assert "start (0.310, 0.460, 1.6°) snapped to the lattice state (0.325, 0.475, 0.0°)" in out
    assert not any(line.startswith("goal (") for line in out.splitlines())    # the goal is a lattice state
    code = main(["plan", "--map", "tiny.map", "--start", "0.325,0.475,45", "--goal", "1.825,0.825,0", "--mu", "1",
                 "--robot", "point"])
    out, err = capsys.readouterr()
    assert code == 0 and err == "" and "snapped" not in out                  # 45° is a heading, no warning


def test_plot_is_the_plan_on_its_map(tiny, capsys):
    code = main(["plan", "--map", "tiny.map", *POSES, "--mu", "1", "--robot", "point", "--plot", "p.png"])
    out = capsys.readouterr().out
    assert code == 0 and f"picture written to {tiny / 'p.png'}" in out
    assert (tiny / "p.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tiny.iterdir()) == ["p.png", "tiny.map"]  # no temporary file left


def test_plot_numbers_and_colours():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rdkbook.plots.planning import map_image, plot_segment_numbers

    m = parse_map(TINY.replace("legend r rocky", "legend r moss"), name="t")
    image = map_image(m)
    assert tuple(image[0, 0]) == (1.0, 1.0, 1.0)                      # carpet white
    assert tuple(image[9, 10]) == (0.0, 0.0, 0.0)                     # obstacles black
    assert tuple(image[7, 21]) not in {(1.0, 1.0, 1.0), (0.0, 0.0, 0.0)}  # a user's terrain has its own colour
    rocky = map_image(parse_map(TINY, name="t"))
    assert tuple(rocky[7, 21]) == pytest.approx(matplotlib.colors.to_rgb("#ffd700"))  # rocky yellow
    p = Planner(parse_map(TINY, name="t"), POINT, load_success_model()).plan(START, GOAL, 1)
    fig, ax = plt.subplots()
    labels = [a.get_text() for a in plot_segment_numbers(ax, p)]
    plt.close(fig)
    straight = [i for i, s in enumerate(p.segments, start=1) if s.controller != "turn_in_place"]
    numbers = []
    for text in labels:
        a, _, b = text.partition("–")
        numbers += list(range(int(a), int(b or a) + 1))
    assert numbers == straight                                         # every straight segment, in order, once


def test_success_and_characterize_write_into_the_current_directory(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    before = _data_digest()
    assert main(["characterize", "--runs", "1", "--terrains", "carpet", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["out"] == str(tmp_path / "trials.csv") and (tmp_path / "trials.csv").is_file()
    assert main(["success", "--trials", "trials.csv"]) == 0
    assert f"written to {tmp_path / 'success.csv'}" in capsys.readouterr().out
    assert set(pd.read_csv(tmp_path / "success.csv").terrain) == {"carpet"}
    assert _data_digest() == before
    # from inside the shipped data folder the default would overwrite it: refused, nothing written
    monkeypatch.chdir(ROOT / "data")
    assert main(["success", "--trials", str(tmp_path / "trials.csv")]) == 2
    assert "shipped data, which no command overwrites by default" in capsys.readouterr().err
    assert _data_digest() == before


def test_plan_turn_margin_reaches_the_lattice(tmp_path, capsys):
    """--turn-margin is LatticeParams(turn_margin=…): Example 1's fastest plan turns close to the wall
    at opening 1's mouth; with turns kept 15 cm clear of their sweep it is the Python API's other plan."""
    from rdkbook.planning.examples import example_1
    from rdkbook.planning.maps import save_map

    ex = example_1()
    save_map(ex.map, tmp_path / "ex1.map")
    argv = ["plan", "--map", str(tmp_path / "ex1.map"), "--start", "0.475,0.725,45", "--goal", "3.525,0.725,-45",
            "--mu", "0", "--json"]
    assert main(argv) == 0
    bare = json.loads(capsys.readouterr().out)
    assert main([*argv, "--turn-margin", "0.15"]) == 0
    out, err = capsys.readouterr()
    kept = json.loads(out)
    assert err == ""
    expected = Planner(ex.map, ex.footprint, load_success_model(), LatticeParams(turn_margin=0.15)).plan(
        ex.start, ex.goal, 0.0)
    assert kept["cost"] == pytest.approx(expected.cost) and len(kept["segments"]) == len(expected.segments)
    assert kept["cost"] > bare["cost"]      # the tight turn was the fastest way


@pytest.mark.parametrize("command", ["gaits", "characterize", "success", "reproduce", "regenerate", "validate", "plan",
                                     "warmup", "course"])
def test_the_parser_of_one_subcommand_is_that_of_the_whole_command_line(command):
    """``main`` builds only the subcommand it is given (``build_parser(command)``): that subcommand's
    options, defaults and help are the whole parser's, and the command line's own help lists every
    subcommand as before."""
    from rdkbook.cli import _SUBCOMMANDS, build_parser

    whole, one = build_parser(), build_parser(command)
    assert list(one.commands) == list(whole.commands) == list(_SUBCOMMANDS)
    assert one.format_help() == whole.format_help()
    assert one.commands[command].format_help() == whole.commands[command].format_help()
    argv = {"plan": ["plan", "--map", "m", "--start", "0,0,0", "--goal", "1,0,0", "--mu", "1"],
            "course": ["course", "folder"]}.get(command, [command])
    assert vars(one.parse_args(argv)) == vars(whole.parse_args(argv))
    others = [name for name in _SUBCOMMANDS if name != command]
    assert all(not one.commands[name]._actions[1:] for name in others)  # their -h alone: not built
