"""The package's folders tell the paper's outline: five wings, imports only downwards, a public face each.

robot (§III) → risk (§IV-B) → planning (§IV-A/C) → execution (§V-D) → course → cli, on a floor of
files (``io``, ``paths``) and private helpers; ``plots`` draws robot, risk and planning objects and is
imported only by the course and the command line.
"""

from __future__ import annotations

import ast
import importlib
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "rdkbook"
WINGS = ("robot", "risk", "planning", "execution", "course")
#: How high each part of the package stands: a module may import from its own part or a lower one.
RANK = {"floor": 0, "robot": 1, "risk": 2, "planning": 3, "plots": 3.5, "execution": 4, "course": 5, "cli": 6}


def part_of(module: str) -> str:
    """``rdkbook.planning.lattice`` → ``planning``; top-level files are the floor but the command line."""
    parts = module.split(".")
    if len(parts) > 1 and parts[1] in (*WINGS, "plots"):
        return parts[1]
    if len(parts) > 1 and parts[1] in ("cli", "__main__"):
        return "cli"
    return "floor"


def modules() -> dict[str, Path]:
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(ROOT).with_suffix("")
        name = ".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts)
        found[name] = path
    return found


def imports_of(name: str, path: Path) -> set[str]:
    """Every rdkbook module ``name`` imports, at module level or inside a function."""
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("rdkbook")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if not target.startswith("rdkbook"):
                continue
            out.add(target)
            for alias in node.names:  # ``from ..planning import lattice`` imports a module
                if f"{target}.{alias.name}" in modules():
                    out.add(f"{target}.{alias.name}")
    return out


def test_every_module_lives_in_a_wing_or_on_the_floor():
    floor = sorted(n for n in modules() if part_of(n) == "floor")
    assert floor == ["rdkbook", "rdkbook._face", "rdkbook._jit", "rdkbook.io", "rdkbook.paths",
                     "rdkbook.seeding"], floor


@pytest.mark.parametrize("name", sorted(modules()))
def test_imports_run_only_downwards(name):
    mine = RANK[part_of(name)]
    climbing = sorted(t for t in imports_of(name, modules()[name]) if RANK[part_of(t)] > mine)
    assert not climbing, f"{name} ({part_of(name)}) imports from higher up: {climbing}"


def test_the_checker_sees_a_climbing_import(tmp_path):
    fake = tmp_path / "lattice.py"
    fake.write_text("def f():\n    from ..execution.results import study_key\n")
    assert "rdkbook.execution.results" in imports_of("rdkbook.planning.lattice", fake)


def test_modules_do_not_import_each_other_in_a_cycle():
    graph = {n: sorted(t for t in imports_of(n, p) if t in modules() and t != n) for n, p in modules().items()}
    done: set[str] = set()

    def visit(n, trail):
        if n in trail:
            raise AssertionError(f"import cycle: {' → '.join(trail[trail.index(n):] + [n])}")
        if n not in done:
            for t in graph[n]:
                visit(t, trail + [n])
            done.add(n)

    for n in sorted(graph):
        visit(n, [])


def public_names(path: Path) -> list[str]:
    tree = ast.parse(path.read_text())
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "__all__" for t in node.targets):
            return list(ast.literal_eval(node.value))
    raise AssertionError(f"{path} has no __all__")


@pytest.mark.parametrize("wing", WINGS)
def test_each_wing_offers_exactly_its_modules_public_names(wing):
    face = importlib.import_module(f"rdkbook.{wing}")
    folder = PACKAGE / wing
    public_modules = sorted(p for p in folder.glob("*.py") if not p.name.startswith("_"))
    offered = {n: m for m, names in face._PUBLIC.items() for n in names}
    assert sorted(face._PUBLIC) == sorted(p.stem for p in public_modules), "every public module, and only those"
    for path in public_modules:
        assert face._PUBLIC[path.stem] == tuple(public_names(path)), f"{wing}.{path.stem}: its __all__ changed"
    assert face.__all__ == list(offered)
    for name in face.__all__:
        assert getattr(face, name) is getattr(importlib.import_module(f"rdkbook.{wing}.{offered[name]}"), name)
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        face.no_such_name  # noqa: B018


def test_no_old_flat_module_paths_remain():
    for old in ("gait", "vehicle", "success", "lattice", "planner", "execute", "results", "examples", "widgets"):
        with pytest.raises(ModuleNotFoundError):
            importlib.import_module(f"rdkbook.{old}")


def _modules_loaded_by(code: str) -> set[str]:
    out = subprocess.run([sys.executable, "-c", code + "\nimport sys; print(' '.join(sorted(sys.modules)))"],
                         capture_output=True, text=True, check=True).stdout
    return set(out.split())


def test_importing_a_wing_loads_only_what_its_names_need():
    loaded = _modules_loaded_by("import rdkbook.planning, rdkbook.risk, rdkbook.execution, rdkbook.course")
    assert not {m for m in loaded if m.count(".") >= 2 and m.startswith("rdkbook.")}, "a wing loaded a module eagerly"
    loaded = _modules_loaded_by("from rdkbook.planning import load_map")
    assert "rdkbook.planning.maps" in loaded
    assert not {"numba", "rdkbook.planning._kernels", "rdkbook.planning.lattice", "matplotlib", "pandas"} & loaded


def test_computation_never_imports_matplotlib():
    names = [n for n in modules() if part_of(n) not in ("plots", "cli") and n != "rdkbook.course.widgets"]
    loaded = _modules_loaded_by("".join(f"import {n}\n" for n in names))
    assert set(names) <= loaded
    assert "matplotlib" not in loaded
