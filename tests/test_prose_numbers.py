"""Numbers in the notebooks' prose never drift from what the code computes (issue 12, issue 23).

Every number followed by a unit (m, cm, s, rad/s, %) in a markdown cell, and every dimensionless
decimal no greater than 1 (a probability, a tolerance, a ratio: ``0.02``, ``0.999``), must be listed
in ``tests/prose_numbers.txt`` as one of

- ``paper``: a value of the paper — every number of it occurs in the paper's text with its unit;
- ``code NAME``: a setting of the same notebook's code or its worked solutions': its value (in SI
  units — cm and % divided by 100) is a numeric literal bound to ``NAME`` there — assigned to it
  (``offset = 0.3``), passed as the keyword ``NAME=``, a default of a parameter ``NAME``, a value a
  ``for`` loop over a literal tuple gives ``NAME``, or an argument of a call of ``NAME(...)`` — so
  prose and code agree on *that* setting, not merely on a number that appears somewhere in the code;
- ``expr EXPRESSION``: a result, pinned here: the Python expression (with ``rdkbook``'s modules
  imported by their own names, e.g. ``examples.example_1().world.width``) evaluates to the stated number(s) in
  the stated unit, to the digits stated;
- ``pinned tests/FILE.py::TEST``: checked by that test, which states the number (in SI units, or as
  the prose writes it) as a numeric literal.

A result that is none of these belongs in a code cell (``IPython.display.Markdown``), not in prose.
Lines of the list read ``NN | the text as scanned | kind [argument]``; ``#`` starts a comment.
"""

from __future__ import annotations

import ast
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
#: A dimensionless decimal no greater than 1 (a probability, a tolerance, a ratio) with no unit after it.
FRACTION = re.compile(r"(?<![\w.\-−/×])(0\.\d+|1\.0+)(?![\w.%/°²]|\s*(?:rad|cm|m\b|s\b|×|°|Hz))")


def clean(markdown: str) -> str:
    """Markdown as a reader sees it: LaTeX units unwrapped, code spans dropped."""
    text = re.sub(r"\\text\{([^}]*)\}", r"\1", markdown)
    text = text.replace("\\,", " ").replace("$", "").replace("~", " ").replace("\\%", "%")
    return re.sub(r"`[^`]*`", " ", text)


def scan(markdown: str) -> list[str]:
    """The numbers-with-a-unit of a markdown text, as they read (``"28, 30.5 and 33 s"``), then its
    dimensionless fractions (``"0.02"``) outside those."""
    text = clean(markdown)
    with_units = [re.sub(r"\s+", " ", m.group(0)) for m in PATTERN.finditer(text)]
    rest = PATTERN.sub(" ", text)
    return with_units + [m.group(1) for m in FRACTION.finditer(rest)]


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


def _numbers(node) -> list[float]:
    """The numeric literals of an expression node: a number, a negated number, or any of a tuple's,
    list's or set's elements."""
    if isinstance(node, ast.Constant) and type(node.value) in (int, float):
        return [float(node.value)]
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        return [-x for x in _numbers(node.operand)]
    if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
        return [x for element in node.elts for x in _numbers(element)]
    return []


def _bindings(source: str) -> dict[str, list[float]]:
    """``name -> numeric literals`` bound to the name in a cell's code: assigned to it, passed as
    keyword ``name=``, a default of parameter ``name``, an argument of a call of ``name(...)``, or
    the values a ``for`` loop over a literal tuple gives it."""
    code = "\n".join("" if line.lstrip().startswith(("%", "!")) else line for line in source.splitlines())
    try:
        tree = ast.parse(code)
    except SyntaxError:
        return {}
    out: dict[str, list[float]] = {}

    def bind(name, value):
        out.setdefault(name, []).extend(_numbers(value))

    for node in ast.walk(tree):
        if isinstance(node, ast.Assign):
            for target in node.targets:
                if isinstance(target, ast.Name):
                    bind(target.id, node.value)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) and node.value is not None:
            bind(node.target.id, node.value)
        elif isinstance(node, ast.keyword) and node.arg:
            bind(node.arg, node.value)
        elif isinstance(node, ast.For) and isinstance(node.iter, (ast.Tuple, ast.List)):
            if isinstance(node.target, ast.Name):  # for d in (0.05, 0.10): d takes each
                bind(node.target.id, node.iter)
            elif isinstance(node.target, ast.Tuple):  # for a, every in ((x, 2.0), ...): element by element
                for item in node.iter.elts:
                    if isinstance(item, ast.Tuple) and len(item.elts) == len(node.target.elts):
                        for name, value in zip(node.target.elts, item.elts):
                            if isinstance(name, ast.Name):
                                bind(name.id, value)
        elif isinstance(node, ast.Call):
            name = node.func.id if isinstance(node.func, ast.Name) else getattr(node.func, "attr", None)
            for arg in node.args:
                if name:
                    bind(name, arg)
        elif isinstance(node, (ast.FunctionDef, ast.Lambda)):
            a = node.args
            for param, default in zip(a.args[len(a.args) - len(a.defaults):], a.defaults):
                bind(param.arg, default)
            for param, default in zip(a.kwonlyargs, a.kw_defaults):
                if default is not None:
                    bind(param.arg, default)
    return out


@cache
def code_settings(notebook: str) -> dict[str, tuple[float, ...]]:
    """``name -> literals`` (:func:`_bindings`) over the code cells of a notebook and of its worked
    solutions (exercise settings)."""
    paths = [p for p in notebooks() if p.name.startswith(notebook)]
    paths += sorted((ROOT / "notebooks" / "solutions").glob(f"{notebook}-*.ipynb"))
    settings: dict[str, list[float]] = {}
    for path in paths:
        for cell in json.loads(path.read_text())["cells"]:
            if cell["cell_type"] == "code":
                for name, values in _bindings("".join(cell["source"])).items():
                    settings.setdefault(name, []).extend(values)
    return {name: tuple(values) for name, values in settings.items()}


def in_code(notebook: str, name: str, number: str, unit: str) -> bool:
    return any(math.isclose(v, x, rel_tol=1e-9, abs_tol=1e-12)
               for v in si_values(number, unit)[:1] for x in code_settings(notebook).get(name, ()))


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
               "planning.lattice", "planning.maps", "planning.planner", "execution.results", "execution.validation",
               "execution.generalisation", "risk.success", "robot.terrain", "risk.trials", "robot.vehicle"]
    ns = {"math": math, "np": __import__("numpy")}
    ns.update({name.split(".")[1]: importlib.import_module(f"rdkbook.{name}") for name in modules})
    return ns


def agrees(stated: str, value: float) -> bool:
    decimals = len(stated.split(".")[1]) if "." in stated else 0
    return abs(float(stated) - value) <= 0.5 * 10**-decimals + 1e-9


def check(notebook: str, text: str, kind: str) -> str | None:
    """None if the entry holds, else why not."""
    unit = "" if FRACTION.fullmatch(text) else PATTERN.fullmatch(text).group(2) if PATTERN.fullmatch(text) else text.split()[-1]
    stated = numbers(text)
    word, _, argument = kind.partition(" ")
    if word == "paper":
        if not unit:
            return "a dimensionless number cannot be told apart in the paper's text: pin it (expr or pinned)"
        missing = [n for n in stated if not in_paper(n, unit)]
        return f"{missing} {unit} not in the paper's text" if missing else None
    if word == "code":
        if not argument:
            return "code needs the name of the setting: code NAME"
        missing = [n for n in stated if not in_code(notebook, argument, n, unit)]
        return (f"{missing} ({unit or 'no unit'}) not a literal bound to {argument!r} in notebook {notebook}'s code"
                if missing else None)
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
    return f"kind {kind!r}: expected paper, code NAME, expr … or pinned …"


def test_the_scanner_reads_numbers_with_units():
    assert scan("the RDK is 0.40 m wide, $L = 1$ m, $1\\,\\text{m}$, 28, 30.5 and 33 s; 0.39 m/s; 22.5°; `5 cm`") == [
        "0.40 m", "1 m", "1 m", "28, 30.5 and 33 s"]
    assert scan("a 95 % interval, 0.21 rad/s, 2–3 m, 12.5 cm, 5 cm/s") == ["95 %", "0.21 rad/s", "2–3 m", "12.5 cm"]
    assert scan("ms and 4 kg and 3 steps and x3 m") == []
    # probabilities and other fractions, but not numbers with a unit, ratios of sizes or speeds
    assert scan("P differs by more than 0.02, P = 0.75; 0.39 m/s, 0.50 × 0.40 m, 0.2 rad, 0.5–1.2 m") == [
        "0.40 m", "0.5–1.2 m", "0.02", "0.75"]


def test_the_checks_can_fail():
    assert check("06", "0.55 m", "expr 0.6") is not None
    assert check("06", "0.55 m", "expr 0.55") is None
    assert check("08", "1234.5 s", "paper") is not None
    assert check("08", "33 s", "paper") is None  # "33 seconds"
    assert check("08", "33 m", "paper") is not None  # the paper's 33 is seconds
    assert check("06", "1234.5 m", "code") is not None
    # a setting is the literal bound to its name, not any literal of the code
    assert check("03", "30 cm", "code offset") is None  # offset_trial(name, offset=0.3, ...)
    assert check("03", "30 cm", "code length") is not None  # 0.3 is in the code, but not as a length
    assert check("03", "5 m", "code length") is None
    assert check("03", "30 cm", "code") is not None
    assert check("06", "0.02", "expr examples.distinct_plans.__defaults__[0]") is None
    assert check("06", "0.03", "expr examples.distinct_plans.__defaults__[0]") is not None
    assert check("06", "0.02", "paper") is not None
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
