"""Every notebook is committed executed, top to bottom, without errors or stderr.

nbval passes a notebook whose outputs were cleared (there is nothing to compare), so this test
makes sure there is something to compare: each code cell ran, in order, in one kernel session.
"""

import json
from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parent.parent / "notebooks").glob("*.ipynb"))


def test_there_are_notebooks():
    assert len(NOTEBOOKS) >= 2


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_committed_executed(path):
    cells = json.loads(path.read_text())["cells"]
    code = [c for c in cells if c["cell_type"] == "code" and "".join(c["source"]).strip()]
    assert code, f"{path.name} has no code cells"
    counts = [c["execution_count"] for c in code]
    assert None not in counts, f"{path.name}: cells never executed: {[i for i, n in enumerate(counts) if n is None]}"
    assert counts == list(range(1, len(code) + 1)), f"{path.name}: not run top to bottom in one session: {counts}"
    outputs = [o for c in code for o in c["outputs"]]
    assert outputs, f"{path.name} has no outputs"
    for c in code:
        for o in c["outputs"]:
            assert o["output_type"] != "error", f"{path.name}: a cell shows {o.get('ename')}: {o.get('evalue')}"
            assert not (o["output_type"] == "stream" and o["name"] == "stderr"), (
                f"{path.name}: stderr output: {''.join(o['text'])[:200]}"
            )


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_opens_with_what_it_reproduces_and_ends_with_exercises(path):
    cells = json.loads(path.read_text())["cells"]
    first = "".join(cells[0]["source"])
    last_md = "".join([c for c in cells if c["cell_type"] == "markdown"][-1]["source"])
    assert first.startswith("# ") and "Reproduces" in first
    assert "Exercises" in last_md
    assert not any("sys.path" in "".join(c["source"]) for c in cells), "notebooks import the installed package"
