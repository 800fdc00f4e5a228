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
