"""Sphinx configuration of rdkbook's documentation site.

Build it from the repository root (``tests/test_docs.py`` does, with warnings as errors)::

    sphinx-build -W --keep-going -b html docs docs/_build/html

The pages are Markdown (MyST). The course's notebooks are the committed ones (``docs/notebooks`` is a
link to ``notebooks/``), rendered with the outputs they were committed with and never executed. The
API reference is autodoc over each wing's public face (its ``__all__``), from the numpydoc docstrings.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # the checkout's rdkbook, installed or not
sys.path.insert(0, str(ROOT / "docs" / "_ext"))

import rdkbook  # noqa: E402

_spec = importlib.util.spec_from_file_location("rdkbook_nav_tool", ROOT / "tools" / "nav.py")
_nav = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_nav)

project = "rdkbook"
author = "rdkbook contributors"
copyright = "rdkbook contributors, MIT licence"
version = release = rdkbook.__version__

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "wings",  # docs/_ext/wings.py: a wing's API page from its __all__
    "known_warnings",  # docs/_ext/known_warnings.py: the warnings below, and no other, are let through
]

#: ``(where, message, why)``: warnings that must wait, each for a reason (docs/_ext/known_warnings.py).
#: None must wait now: the caches are keyed by behaviour, not by source text.
known_warnings: list[tuple[str, str, str]] = []

exclude_patterns = ["_build", "**/.ipynb_checkpoints"]
html_theme = "alabaster"
html_theme_options = {"description": "Mellinger & Kumar, reproduced", "page_width": "1100px"}
html_static_path: list[str] = []

# ---------------------------------------------------------------- MyST and the notebooks
myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 3  # so that [text](page.md#a-heading) links resolve
nb_execution_mode = "off"  # the committed outputs are what the reader sees; nothing is executed
# A widget's output also carries the picture of its default values (rdkbook.course.widgets): show that
# picture, not a view that needs a kernel and JavaScript from elsewhere.
nb_mime_priority_overrides = [("html", "application/vnd.jupyter.widget-view+json", None)]
nb_ipywidgets_js: dict = {}
# The chapters' navigation cell (tools/nav.py) links "Contents" to the README's table of notebooks; on
# the site that table is on the course page.
NOTEBOOK_LINKS = {f"({_nav.CONTENTS})": "(../course.md#the-notebooks)"}

# ---------------------------------------------------------------- the API reference
autodoc_member_order = "bysource"  # a wing's __all__ lists its names in reading order
autodoc_typehints = "description"
autodoc_preserve_defaults = True  # a default shows as written (MAP_DIR), not as this machine's path
autosummary_generate = False  # the wing pages come from the wing directive; nothing is written into docs/
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_rtype = False
napoleon_preprocess_types = True


def _notebook_links(app, docname: str, source: list[str]) -> None:
    """A notebook's links to the README, pointed at the site's pages (the notebook is not changed)."""
    if docname.startswith("notebooks/"):
        for old, new in NOTEBOOK_LINKS.items():
            source[0] = source[0].replace(old, new)


def setup(app):
    app.connect("source-read", _notebook_links)
