"""Numbers in the notebooks' prose never drift from what the code computes (issue 12).

Every number followed by a unit (m, cm, s, rad/s, %) in a markdown cell must be listed in
``tests/prose_numbers.txt`` as one of

- ``paper``: a value of the paper — every number of it occurs in the paper's text;
- ``code``: a setting written in the same notebook's code or its worked solutions' (its value, in SI
  units — cm and % divided by 100 — is a numeric literal of one of their code cells), so prose and
  code agree;
- ``expr EXPRESSION``: a result, pinned here: the Python expression (with ``rdkbook``'s modules
  imported by their own names, e.g. ``examples.example_1().world.width``) evaluates to the stated number(s) in
  the stated unit, to the digits stated;
- ``pinned tests/FILE.py::TEST``: checked by that test, which states the number (in SI units, or as
  the prose writes it) as a numeric literal.

A result that is none of these belongs in a code cell (``IPython.display.Markdown``), not in prose.
Lines of the list read ``NN | the text as scanned | kind [argument]``; ``#`` starts a comment.
"""

from __future__ import annotations

import json
import math
import re
from functools import cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
LIST = Path(__file__).resolve().parent / "prose_numbers.txt"
PAPER = Path("/work/shared/paper/mellinger-kumar-uncertainty-in-dynamics.txt")
PAPER_COPY = ROOT / "tests" / "paper_numbers.txt"  # the paper's numbers, for machines without the paper

UNIT = r"(?:rad/s|cm|m|s|%)"
NUM = r"\d+(?:\.\d+)?"
PATTERN = re.compile(rf"(?<![\w.\-−])({NUM}(?:\s*(?:–|-|to|and|or|,)\s*{NUM})*)\s*({UNIT})(?![\w/²])")
NUMBER = re.compile(NUM)


def clean(markdown: str) -> str:
    """Markdown as a reader sees it: LaTeX units unwrapped, code spans dropped."""
    text = re.sub(r"\\text\{([^}]*)\}", r"\1", markdown)
    text = text.replace("\\,", " ").replace("$", "").replace("~", " ").replace("\\%", "%")
    return re.sub(r"`[^`]*`", " ", text)


def scan(markdown: str) -> list[str]:
    """The numbers-with-a-unit of a markdown text, as they read (``"28, 30.5 and 33 s"``)."""
    return [re.sub(r"\s+", " ", m.group(0)) for m in PATTERN.finditer(clean(markdown))]


def notebooks() -> list[Path]:
    return sorted((ROOT / "notebooks").glob("[0-9][0-9]-*.ipynb"))


def found() -> dict[tuple[str, str], int]:
    """(notebook number, text) -> how often it occurs in that notebook's markdown."""
    counts: dict[tuple[str, str], int] = {}
    for path in notebooks():
        for cell in json.loads(path.read_text())["cells"]:
            if cell["cell_type"] == "markdown" and not "".join(cell["source"]).startswith("<!--NAVIGATION"):
                for text in scan("".join(cell["source"])):
                    key = (path.name[:2], text)
                    counts[key] = counts.get(key, 0) + 1
    return counts


def whitelist() -> dict[tuple[str, str], str]:
    entries = {}
    for n, line in enumerate(LIST.read_text().splitlines(), start=1):
        line = line.split("#", 1)[0].strip() if not line.lstrip().startswith("#") else ""
        if not line:
            continue
        notebook, text, kind = (part.strip() for part in line.split("|", 2))
        assert (notebook, text) not in entries, f"prose_numbers.txt line {n}: {notebook} {text!r} listed twice"
        entries[(notebook, text)] = kind
    return entries


def numbers(text: str) -> list[str]:
    return NUMBER.findall(text)


PAPER_UNITS = {"cm": "cm", "m": "m", "meter": "m", "meters": "m", "s": "s", "sec": "s", "secs": "s", "second": "s",
               "seconds": "s", "%": "%", "percent": "%", "rad/s": "rad/s"}
PAPER_PATTERN = re.compile(r"(?<![\d.])(\d+(?:\.\d+)?)\s*(rad/s|cm|meters?|m|seconds?|secs?|s|%|percent)(?![\w/])")


def quantities_of(text: str) -> set[str]:
    """Every number-with-a-unit of a text as ``"value unit"`` (``"0.39 m"``, ``"30.5 s"``, ``"75 %"``)."""
    return {f"{v} {PAPER_UNITS[u]}" for v, u in PAPER_PATTERN.findall(text)}


@cache
def paper_quantities() -> frozenset[str]:
    """The paper's numbers with a unit; from ``tests/paper_numbers.txt`` where the paper is not at hand."""
    if PAPER.exists():
        return frozenset(quantities_of(PAPER.read_text()))
    return frozenset(line.strip() for line in PAPER_COPY.read_text().splitlines() if line.strip())


def in_paper(number: str, unit: str) -> bool:
    return f"{number} {unit}" in paper_quantities()


@cache
def code_literals(notebook: str) -> tuple[float, ...]:
    """The numeric literals of a notebook's code cells and of its worked solutions' (exercise settings)."""
    paths = [p for p in notebooks() if p.name.startswith(notebook)]
    paths += sorted((ROOT / "notebooks" / "solutions").glob(f"{notebook}-*.ipynb"))
    code = "\n".join("".join(c["source"]) for path in paths for c in json.loads(path.read_text())["cells"]
                     if c["cell_type"] == "code")
    return tuple(float(x) for x in re.findall(r"(?<![\w.])\d+(?:\.\d+)?(?:e-?\d+)?", code))


def in_code(notebook: str, number: str, unit: str) -> bool:
    value = float(number) / (100 if unit in ("cm", "%") else 1)
    return any(math.isclose(value, x, rel_tol=1e-9, abs_tol=1e-12) for x in code_literals(notebook))


def si_values(number: str, unit: str) -> tuple[float, ...]:
    """The stated number in SI units (cm and % divided by 100), and as stated."""
    return (float(number) / (100 if unit in ("cm", "%") else 1), float(number))


def literals_of_test(path: Path, name: str) -> tuple[float, ...] | None:
    """The numeric literals of test function ``name`` in ``path`` (None: no such test), so that a
    pinned number is one the test checks, not one it merely sits beside."""
    import ast

    if not path.exists():
        return None
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.FunctionDef) and node.name == name:
            return tuple(float(n.value) for n in ast.walk(node)
                         if isinstance(n, ast.Constant) and type(n.value) in (int, float))
    return None


@cache
def namespace() -> dict:
    import importlib

    modules = ["course.analysis", "robot.calibration", "robot.controller", "planning.examples", "robot.gait",
               "planning.lattice", "planning.maps", "planning.planner", "execution.results", "risk.success",
               "robot.terrain", "risk.trials", "robot.vehicle"]
    ns = {"math": math, "np": __import__("numpy")}
    ns.update({name.split(".")[1]: importlib.import_module(f"rdkbook.{name}") for name in modules})
    return ns


def agrees(stated: str, value: float) -> bool:
    decimals = len(stated.split(".")[1]) if "." in stated else 0
    return abs(float(stated) - value) <= 0.5 * 10**-decimals + 1e-9


def check(notebook: str, text: str, kind: str) -> str | None:
    """None if the entry holds, else why not."""
    unit = PATTERN.fullmatch(text).group(2) if PATTERN.fullmatch(text) else text.split()[-1]
    stated = numbers(text)
    word, _, argument = kind.partition(" ")
    if word == "paper":
        missing = [n for n in stated if not in_paper(n, unit)]
        return f"{missing} {unit} not in the paper's text" if missing else None
    if word == "code":
        missing = [n for n in stated if not in_code(notebook, n, unit)]
        return f"{missing} ({unit}) not a literal of notebook {notebook}'s code" if missing else None
    if word == "expr":
        value = eval(argument, dict(namespace()))  # noqa: S307 - the list is part of the repository
        values = [float(v) for v in (value if isinstance(value, (tuple, list)) else [value])]
        if len(values) != len(stated) or not all(agrees(s, v) for s, v in zip(stated, values)):
            return f"{argument} = {values}, the prose says {stated}"
        return None
    if word == "pinned":
        file, _, test = argument.partition("::")
        literals = literals_of_test(ROOT / file, test)
        if literals is None:
            return f"no test {argument}"
        missing = [n for n in stated if not any(math.isclose(v, x, rel_tol=1e-9, abs_tol=1e-12)
                                                 for v in si_values(n, unit) for x in literals)]
        return f"{missing} ({unit}) not a literal of {argument}" if missing else None
    return f"kind {kind!r}: expected paper, code, expr … or pinned …"


def test_the_scanner_reads_numbers_with_units():
    assert scan("the RDK is 0.40 m wide, $L = 1$ m, $1\\,\\text{m}$, 28, 30.5 and 33 s; 0.39 m/s; 22.5°; `5 cm`") == [
        "0.40 m", "1 m", "1 m", "28, 30.5 and 33 s"]
    assert scan("a 95 % interval, 0.21 rad/s, 2–3 m, 12.5 cm, 5 cm/s") == ["95 %", "0.21 rad/s", "2–3 m", "12.5 cm"]
    assert scan("ms and 4 kg and 3 steps and x3 m") == []


def test_the_checks_can_fail():
    assert check("06", "0.55 m", "expr 0.6") is not None
    assert check("06", "0.55 m", "expr 0.55") is None
    assert check("08", "1234.5 s", "paper") is not None
    assert check("08", "33 s", "paper") is None  # "33 seconds"
    assert check("08", "33 m", "paper") is not None  # the paper's 33 is seconds
    assert check("06", "1234.5 m", "code") is not None
    assert check("06", "1 m", "pinned tests/test_prose_numbers.py::no_such_test") is not None
    # a pinned number must be a literal of its test: Table I's η within rel=0.15, not 16 %
    eta = "pinned tests/robot/test_vehicle.py::test_turning_gain_eta_matches_table_i"
    assert check("02", "15 %", eta) is None and check("02", "16 %", eta) is not None


@pytest.mark.skipif(not PAPER.exists(), reason="the paper's text is not on this machine")
def test_the_copy_of_the_papers_numbers_is_the_papers():
    copy = {line.strip() for line in PAPER_COPY.read_text().splitlines() if line.strip()}
    assert copy == quantities_of(PAPER.read_text())


def test_every_number_with_a_unit_in_the_prose_is_accounted_for():
    listed = whitelist()
    unlisted = sorted(set(found()) - set(listed))
    assert not unlisted, ("numbers with a unit in the notebooks' prose that tests/prose_numbers.txt does not list "
                          f"(render them from code or list them): {unlisted}")


def test_the_list_has_no_stale_entries():
    stale = sorted(set(whitelist()) - set(found()))
    assert not stale, f"tests/prose_numbers.txt lists numbers no notebook says any more: {stale}"


ENTRIES = sorted(whitelist().items())


@pytest.mark.parametrize(("key", "kind"), ENTRIES, ids=[f"{nb}-{text}" for (nb, text), _ in ENTRIES])
def test_listed_number_is_a_paper_value_or_pinned(key, kind):
    notebook, text = key
    problem = check(notebook, text, kind)
    assert problem is None, f"notebook {notebook}, {text!r} ({kind}): {problem}"
