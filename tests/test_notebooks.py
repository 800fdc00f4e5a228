"""Every notebook is committed executed, top to bottom, without errors or stderr.

nbval passes a notebook whose outputs were cleared (there is nothing to compare), so this test
makes sure there is something to compare: each code cell ran, in order, in one kernel session.
"""

import importlib.util
import json
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parent.parent
CHAPTERS = sorted((ROOT / "notebooks").glob("*.ipynb"))
SOLUTIONS = sorted((ROOT / "notebooks" / "solutions").glob("*.ipynb"))
NOTEBOOKS = CHAPTERS + SOLUTIONS
KERNELSPEC = {"name": "python3", "display_name": "Python 3 (ipykernel)", "language": "python"}


def _load_tool(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "tools" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _rel(path: Path) -> str:
    return str(path.relative_to(ROOT / "notebooks"))


def test_there_are_notebooks():
    assert len(NOTEBOOKS) >= 2


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_rel)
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


@pytest.mark.parametrize("path", CHAPTERS, ids=_rel)
def test_notebook_opens_with_what_it_reproduces_and_ends_with_exercises(path):
    cells = json.loads(path.read_text())["cells"]
    first = "".join(cells[0]["source"])
    markdown = [c for c in cells if c["cell_type"] == "markdown" and not "".join(c["source"]).startswith("<!--NAV")]
    last_md = "".join(markdown[-1]["source"])
    assert first.startswith("# ") and "Reproduces" in first
    assert "Exercises" in last_md
    assert not any("sys.path" in "".join(c["source"]) for c in cells), "notebooks import the installed package"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_rel)
def test_notebook_kernelspec_is_stable(path):
    """Re-executing or saving must not flip the kernelspec between machines (``git status`` clean)."""
    assert json.loads(path.read_text())["metadata"]["kernelspec"] == KERNELSPEC


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_rel)
def test_every_cell_has_a_unique_id(path):
    """nbformat 4.5 cells carry ids (a missing one is a warning today and an error in later nbformat)."""
    nb = json.loads(path.read_text())
    ids = [c.get("id") for c in nb["cells"]]
    assert (nb["nbformat"], nb["nbformat_minor"]) >= (4, 5)
    assert all(ids) and len(set(ids)) == len(ids), [i for i, c in enumerate(nb["cells"]) if not c.get("id")]


def _text(output) -> str:
    text = output.get("data", {}).get("text/plain", output.get("text", ""))
    return "".join(text) if isinstance(text, list) else text


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_rel)
def test_notebook_opened_cold_shows_figures_not_widget_reprs(path):
    """A widget cell's saved output carries the figure of the default values as an image; no cell
    shows a bare ``interactive(...)`` repr or echoes a function (``<function __main__.replan ...>``)."""
    cells = json.loads(path.read_text())["cells"]
    for i, cell in enumerate(cells):
        for output in cell.get("outputs", []):
            data = output.get("data", {})
            text = _text(output)
            has_image = "image/png" in data
            where = f"{path.name}, cell {i}"
            assert not text.startswith("<function "), f"{where} echoes {text[:60]!r}"
            assert "interactive(children=" not in text or has_image, f"{where} shows a bare {text[:40]!r}"
            if "application/vnd.jupyter.widget-view+json" in data:
                assert has_image, f"{where}: a widget without the figure of its default values"


def test_every_chapter_ends_with_the_navigation_that_tools_nav_writes():
    nav = _load_tool("nav")
    chapters = nav.chapters(ROOT / "notebooks")
    assert chapters == CHAPTERS
    for i, path in enumerate(chapters):
        cells = nbformat.read(path, as_version=4).cells
        expected = nav.navigation(chapters, i)
        assert cells[-1].cell_type == "markdown" and cells[-1].source == expected, f"{path.name}: run tools/nav.py"
        assert sum(nav.is_navigation(c) for c in cells) == 1, f"{path.name}: more than one navigation cell"
        links = [name for name in (p.name for p in chapters) if f"]({name})" in expected]
        neighbours = [p.name for p in chapters[max(0, i - 1) : i + 2] if p != path]
        assert links == neighbours, f"{path.name} links {links}, expected {neighbours}"


def test_nav_check_fails_on_a_stale_cell(tmp_path):
    nav = _load_tool("nav")
    for path in CHAPTERS[:3]:
        (tmp_path / path.name).write_bytes(path.read_bytes())
    assert nav.main(["--check", "--dir", str(tmp_path)]) == 1  # links to notebooks 04 that is missing here
    assert nav.main(["--dir", str(tmp_path)]) == 0
    assert nav.main(["--check", "--dir", str(tmp_path)]) == 0
    last = nbformat.read(tmp_path / CHAPTERS[2].name, as_version=4).cells[-1].source
    assert CHAPTERS[3].name not in last and CHAPTERS[1].name in last


#: The longest code cell a notebook may have (issue 23): a student reads a cell, so a longer computation
#: or a paragraph rendered from numbers belongs in a helper of the package, called from a short cell.
MAX_CELL_LINES = 15


def long_code_cells(notebook: dict) -> list[tuple[int, int]]:
    """``(cell index, lines)`` of the code cells of a notebook (as JSON) longer than :data:`MAX_CELL_LINES`."""
    cells = notebook["cells"]
    lengths = [(i, len("".join(c["source"]).splitlines())) for i, c in enumerate(cells) if c["cell_type"] == "code"]
    return [(i, n) for i, n in lengths if n > MAX_CELL_LINES]


def test_the_cell_length_check_sees_a_long_cell():
    notebook = {"cells": [{"cell_type": "code", "source": ["x = 1\n"] * 16},
                          {"cell_type": "markdown", "source": ["text\n"] * 40},
                          {"cell_type": "code", "source": "\n".join(["y = 2"] * 15)}]}
    assert long_code_cells(notebook) == [(0, 16)]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_rel)
def test_no_code_cell_is_longer_than_fifteen_lines(path):
    long = long_code_cells(json.loads(path.read_text()))
    assert not long, (f"{_rel(path)}: code cells (index, lines) longer than {MAX_CELL_LINES} lines: {long} — "
                      "move the computation or the paragraph into an rdkbook helper")
