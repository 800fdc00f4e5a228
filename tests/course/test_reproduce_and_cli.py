"""`rdkbook reproduce`, the CLI contracts, and the reproduced numbers the README and docs/ quote."""

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from rdkbook.cli import main
from rdkbook.course.reproduction import format_rows, reproduce

ROOT = Path(__file__).resolve().parents[2]

#: `reproduce` (the `result` fixture, in the setup of the first test that asks for it) is about a minute
#: of CPU: on a 2-core machine shared at a load of 7-10 it took more than the 300 s every test gets
#: (pyproject.toml), so this file's tests get the longer limit the ahead-of-time builds have.
pytestmark = pytest.mark.timeout(900)


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    return reproduce(tmp_path_factory.mktemp("figures"), seed=0, progress=False)


def test_reproduce_writes_every_figure(result):
    names = {Path(p).name for p in result["figures"]}
    assert {"fig1_control_structure.png", "fig2_gait.png", "fig3_left_achievable_motion.png"} <= names
    assert "example_3_run.gif" in names
    for p in result["figures"]:
        data = Path(p).read_bytes()
        magic = b"GIF89a" if p.endswith(".gif") else b"\x89PNG\r\n\x1a\n"
        assert data[:len(magic)] == magic and len(data) > 10_000


def test_reproduce_rows_are_numbers_beside_the_paper(result):
    rows = result["rows"]
    assert any("η" in r["quantity"] for r in rows)
    for r in rows:
        assert isinstance(r["reproduced"], float)
        assert r["paper"] is None or isinstance(r["paper"], float)


def test_readme_table_is_what_reproduce_prints(result):
    """The README quotes the numbers the paper gives beside ours: the lines `rdkbook reproduce` prints
    for every row with a paper value, under its header, in its order."""
    readme = (ROOT / "README.md").read_text()
    lines = format_rows(result["rows"]).split("\n")
    header, body = lines[:2], lines[2:]
    headline = [line for row, line in zip(result["rows"], body, strict=True) if row["paper"] is not None]
    assert len(headline) >= 10
    assert "\n".join(header + headline) in readme, (
        "README's headline numbers are stale: paste the header and the rows with a paper value of `rdkbook reproduce`")


def test_docs_table_is_what_reproduce_prints(result):
    """docs/reproduction.md quotes the whole table: it must be the one the code produces."""
    page = (ROOT / "docs" / "reproduction.md").read_text()
    table = format_rows(result["rows"])
    assert table in page, "docs/reproduction.md's table is stale: paste `rdkbook reproduce` output"


def test_gaits_json_contract(capsys):
    assert main(["gaits", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for gait in ("slow", "fast"):
        assert set(out[gait]) >= {"speed", "eta", "min_turn_radius"}
        assert all(isinstance(v, float) for v in out[gait].values())
    assert set(out["turn_in_place"]) >= {"yaw_rate", "drift_per_turn"}


def test_python_dash_m_and_console_script_agree():
    proc = subprocess.run([sys.executable, "-m", "rdkbook", "--help"], capture_output=True, text=True, check=True)
    assert "reproduce" in proc.stdout and "gaits" in proc.stdout


def test_bad_cli_input_is_a_clear_error(capsys):
    with pytest.raises(SystemExit):
        main(["gaits", "--seed", "x"])
    assert re.search(r"invalid int value: 'x'", capsys.readouterr().err)


# ---------------------------------------------------------------- the paper's story (issue 23), from the JSON
PAPER_TIMES = {"high": 28.0, "medium": 30.5, "low": 33.0}  # §V-D


@pytest.fixture(scope="module")
def story_json(result):
    """The story as `rdkbook reproduce --json` prints it (through JSON, as a reader gets it)."""
    from rdkbook.course.reproduction import to_json

    return json.loads(to_json(result))["story"]


def test_story_json_has_the_issue_keys(story_json):
    assert [e["paper_plan"] for e in story_json["fig7"]] == [1, 2, 3, 4, 5]
    assert [e["paper_plan"] for e in story_json["fig9"]] == ["high", "medium", "low"]
    assert set(story_json["fig7"][0]) == {"paper_plan", "label", "mu", "opening", "slow_in_opening", "clearance_m",
                                          "rough_length_m", "p_predicted", "p_executed", "time_s"}
    assert set(story_json["fig9"][0]) == {"paper_plan", "label", "mu", "length_m", "rough_length_m", "slow_length_m",
                                          "p_predicted", "p_executed", "time_executed_s"}
    for entries in story_json.values():
        labels = [int(e["label"].strip("()")) for e in entries]
        assert labels == sorted(set(labels)), "the paper's plans are distinct plans of the sweep, fastest first"


def test_fig7_tells_the_papers_five_plans(story_json):
    """§V-B: (1)–(3) through one opening, clearance rising from (1) to (2), the slow controller in it
    for (3); (4) slow through another opening with less rock, P ≈ 0.75; (5) safe, clear of everything."""
    one, two, three, four, five = story_json["fig7"]
    assert one["opening"] == two["opening"] == three["opening"] == 1  # numbered from the bottom
    assert one["clearance_m"] < two["clearance_m"]
    assert not one["slow_in_opening"] and not two["slow_in_opening"] and three["slow_in_opening"]
    assert one["p_predicted"] < two["p_predicted"] < three["p_predicted"]
    assert four["slow_in_opening"] and four["opening"] not in (None, one["opening"])
    assert four["rough_length_m"] < three["rough_length_m"]
    assert abs(four["p_predicted"] - 0.75) <= 0.10 and abs(four["p_executed"] - 0.75) <= 0.10
    assert five["p_executed"] >= 0.97
    assert five["clearance_m"] > max(e["clearance_m"] for e in (one, two, three, four))
    times = [e["time_s"] for e in story_json["fig7"]]
    assert times == sorted(times)


def test_fig9_tells_the_papers_three_routes(story_json):
    """§V-D: high fast throughout across rock; medium a longer route, slow near obstacles, still on
    some rock; low no rock, the longest; executed success high < medium < low, low ≥ 0.97; executed
    time ratios as the paper's 28, 30.5 and 33 s within 0.05."""
    high, medium, low = story_json["fig9"]
    assert high["slow_length_m"] == 0.0 and high["rough_length_m"] > 0.0
    assert medium["slow_length_m"] > 0.0 and medium["rough_length_m"] > 0.0
    # "a slightly longer path": not the high route driven slower (the same 4.27 m before the map's redesign)
    assert medium["length_m"] > high["length_m"] + 0.1
    assert low["rough_length_m"] == 0.0
    assert low["length_m"] > max(high["length_m"], medium["length_m"])
    assert high["p_executed"] < medium["p_executed"] < low["p_executed"]
    assert low["p_executed"] >= 0.97
    for risk in ("medium", "low"):
        e = next(x for x in story_json["fig9"] if x["paper_plan"] == risk)
        ratio = e["time_executed_s"] / high["time_executed_s"]
        assert abs(ratio - PAPER_TIMES[risk] / PAPER_TIMES["high"]) <= 0.05, (risk, ratio)


# ---------------------------------------------------------------- the sweeps one run shares
def test_a_run_shares_a_sweep_only_between_equal_examples_and_models():
    """`reproduce` plans each sweep once (`_sweep`, used by the `result` fixture's run, whose tables
    the tests above compare with the README's): the key must tell apart every input that changes the
    plans — the model, either map, the start, the lattice — and nothing is shared outside a run."""
    import dataclasses

    from rdkbook.course.reproduction import _SWEEPS, _sweep_key
    from rdkbook.planning.examples import example_1, example_3

    one = _sweep_key(example_1(), "paper")
    assert one == _sweep_key(example_1(), "paper")
    others = [_sweep_key(example_1(), "measured"), _sweep_key(example_3(), "paper"),
              _sweep_key(dataclasses.replace(example_1(), start=(0.5, 0.5, 0.0)), "paper"),
              _sweep_key(dataclasses.replace(example_1(), params=dataclasses.replace(example_1().params, turn_rate=0.5)),
                         "paper")]
    assert one not in others and len(set(others)) == len(others)
    ex = example_1()
    walls = ex.world.obstacle.copy()
    walls[0, 0] = not walls[0, 0]  # one cell of the world
    moved = dataclasses.replace(ex, world=dataclasses.replace(ex.world, obstacle=walls))
    assert _sweep_key(moved, "paper") != one  # the map it executes on too
    assert _SWEEPS.get() is None  # outside a run: no memo, every call plans (a run's memo dies with it)
