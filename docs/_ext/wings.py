"""The API reference of a wing: its docstring, a table of its public names, each name documented.

A wing (``rdkbook.robot``, ``rdkbook.risk``, …) offers its public names lazily (``rdkbook._face``):
its ``__all__`` lists them in reading order and its ``__getattr__`` loads each from its module.  The
page of a wing is written by the directive (in a Markdown page, inside an ``{eval-rst}`` block) ::

    .. wing:: rdkbook.planning

from the wing itself, so it cannot drift from ``__all__``: the wing's docstring, an autosummary table of
every public name, then each name with autodoc (``autoclass`` with its members, ``autofunction``,
``autodata``), then the docstring of each of the wing's modules.  Every object is documented under the
wing's name (``rdkbook.planning.Planner``), the name a reader imports it by.

A constant's documentation is the ``#:`` comment above it in the module that defines it; autodoc, which
looks for it in the wing's ``__init__``, would otherwise show the docstring of the value's type.  Its
value is shown when it is short and the same on every machine (no file paths, no memory addresses).
"""

from __future__ import annotations

import importlib
import inspect
from pathlib import Path
from types import ModuleType

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.pycode import ModuleAnalyzer
from sphinx.util.docutils import SphinxDirective
from sphinx.util.parsing import nested_parse_to_nodes

ROOT = Path(__file__).resolve().parents[2]
LONGEST_VALUE = 60  # characters of a constant's repr shown beside its name


def wing_modules(wing: ModuleType) -> list[str]:
    """The full names of a wing's modules that offer its public names, in reading order."""
    public = getattr(wing, "_PUBLIC", None)
    if public is not None:
        return [f"{wing.__name__}.{module}" for module in public]
    modules: list[str] = []
    for name in wing.__all__:
        module = getattr(getattr(wing, name), "__module__", None)
        if module and module.startswith(wing.__name__ + ".") and module not in modules:
            modules.append(module)
    return modules


def defining_module(wing: ModuleType, name: str) -> str | None:
    """The module a lazily offered name comes from (``None`` when the wing does not say)."""
    for module, names in getattr(wing, "_PUBLIC", {}).items():
        if name in names:
            return f"{wing.__name__}.{module}"
    return None


def constant_comment(wing: ModuleType, name: str) -> list[str]:
    """The ``#:`` documentation of a constant, from the module that defines it."""
    module = defining_module(wing, name)
    if module is None:
        return []
    analyzer = ModuleAnalyzer.for_module(module)
    analyzer.analyze()
    return list(analyzer.attr_docs.get(("", name), []))


def shows_value(value: object) -> bool:
    """Whether a constant's value is short and machine-independent enough to print."""
    text = repr(value)
    return len(text) <= LONGEST_VALUE and " at 0x" not in text and str(ROOT) not in text


def wing_rst(wing: ModuleType) -> list[str]:
    """The reStructuredText of a wing's page (autodoc and autosummary directives)."""
    name = wing.__name__
    lines = [f".. automodule:: {name}", "", ".. rubric:: Public names", "", ".. autosummary::",
             "   :nosignatures:", ""]
    lines += [f"   {public}" for public in wing.__all__]
    lines.append("")
    for public in wing.__all__:
        value = getattr(wing, public)
        if inspect.isclass(value):
            lines += [f".. autoclass:: {name}.{public}", "   :members:", ""]
        elif inspect.isfunction(value):
            lines += [f".. autofunction:: {name}.{public}", ""]
        else:
            lines += [f".. autodata:: {name}.{public}"] + ([] if shows_value(value) else ["   :no-value:"]) + [""]
    lines += [".. rubric:: Modules", ""]
    for module in wing_modules(wing):
        lines += [f".. automodule:: {module}", ""]
    return lines


class WingDirective(SphinxDirective):
    """``.. wing:: rdkbook.<wing>``: the whole API page of one wing."""

    required_arguments = 1
    has_content = False

    def run(self) -> list[nodes.Node]:
        wing = importlib.import_module(self.arguments[0])
        source, _ = self.get_source_info()
        content = StringList(wing_rst(wing), source=f"{source}:<wing {wing.__name__}>")
        return nested_parse_to_nodes(self.state, content, allow_section_headings=False)


def _constant_docs(app, what: str, name: str, obj, options, lines: list[str]) -> None:
    """A wing's constant documented by its own ``#:`` comment, not by its type's docstring."""
    if what != "data":
        return
    wing_name, _, public = name.rpartition(".")
    try:
        wing = importlib.import_module(wing_name)
    except ImportError:
        return
    if public in getattr(wing, "__all__", ()) and hasattr(wing, "_PUBLIC"):
        lines[:] = constant_comment(wing, public)


def setup(app):
    app.add_directive("wing", WingDirective)
    # after napoleon (500), which would read "Table I of the paper: the gaits" as "type: description"
    app.connect("autodoc-process-docstring", _constant_docs, priority=600)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
