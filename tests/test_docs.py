"""The documentation: a README a newcomer reads in two minutes, and the site built from ``docs/``.

The site is built once per session by the ``docs_site`` fixture (``tests/conftest.py``) exactly as CI
builds it, ``sphinx-build -W --keep-going -b html docs <tmp>``: a warning fails the build.  These tests
read what it wrote: a page for every committed notebook showing the figures it was committed with
(nothing executed), and an API page for every wing with every public name of its ``__all__``.
``tests/test_browser.py`` opens a notebook's page in Chromium.
"""

from __future__ import annotations

import base64
import hashlib
import html
import importlib
import inspect
import json
import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
CHAPTERS = sorted((ROOT / "notebooks").glob("[0-9][0-9]-*.ipynb"))
SOLUTIONS = sorted((ROOT / "notebooks" / "solutions").glob("*.ipynb"))
WINGS = ("rdkbook.robot", "rdkbook.risk", "rdkbook.planning", "rdkbook.execution", "rdkbook.course",
         "rdkbook.plots")


# ---------------------------------------------------------------------------------------- README
def test_the_readme_is_short():
    size = len(README.read_bytes())
    assert size < 12_000, f"README.md is {size} bytes: move reference material into docs/"


def test_every_relative_link_in_the_readme_exists():
    links = re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", README.read_text())
    local = [link for link in links if "://" not in link]
    assert "docs/index.md" in local and any(link.startswith("notebooks/") for link in local)
    missing = [link for link in local if not (ROOT / link).exists()]
    assert not missing, f"README links to files that do not exist: {missing}"


def test_the_readme_keeps_the_chapters_contents_heading():
    # tools/nav.py links every chapter's "Contents" to ../README.md#the-notebooks
    assert "\n## The notebooks\n" in README.read_text()
    for chapter in CHAPTERS:
        assert f"(notebooks/{chapter.name})" in README.read_text(), f"{chapter.name} is not in the README's table"


# ---------------------------------------------------------------------------------------- the build
def _page(site, relative: str) -> str:
    path = site.html / relative
    assert path.is_file(), f"the site has no page {relative}"
    return path.read_text()


def test_the_site_builds_with_warnings_as_errors(docs_site):
    assert docs_site.returncode == 0, f"sphinx-build -W failed:\n{docs_site.output[-5000:]}"
    assert "WARNING" not in docs_site.output and "ERROR" not in docs_site.output, docs_site.output[-5000:]


def test_every_warning_let_through_is_still_met(docs_site):
    # docs/conf.py's known_warnings: each must still occur, so that it is dropped once it is fixed
    known = json.loads((docs_site.html / ".doctrees" / "known-warnings.json").read_text())
    assert all(why for _where, _message, why in known["known"])
    assert known["met"] == known["known"], f"not met any more, remove from known_warnings: " \
        f"{[k for k in known['known'] if k not in known['met']]}"


def test_building_the_site_writes_nothing_into_the_checkout(docs_site):
    assert docs_site.sources_after == docs_site.sources_before  # the notebooks above all: never executed


def _committed_figures(path: Path) -> list[bytes]:
    nb = nbformat.read(path, as_version=4)
    return [base64.b64decode(out["data"]["image/png"]) for cell in nb.cells for out in cell.get("outputs", [])
            if "image/png" in out.get("data", {})]


def _page_images(site, relative: str) -> set[str]:
    """The sha256 of every image the page shows."""
    page = site.html / relative
    sources = re.findall(r'<img [^>]*src="([^"]+)"', _page(site, relative))
    return {hashlib.sha256((page.parent / src).read_bytes()).hexdigest() for src in sources if "://" not in src}


@pytest.mark.parametrize("notebook", CHAPTERS + SOLUTIONS, ids=lambda p: str(p.relative_to(ROOT / "notebooks")))
def test_every_notebook_is_a_page_showing_the_figures_it_was_committed_with(docs_site, notebook):
    relative = notebook.relative_to(ROOT).with_suffix(".html").as_posix()
    page = _page(docs_site, relative)
    title = nbformat.read(notebook, as_version=4).cells[0].source.splitlines()[0].lstrip("# ").strip()
    assert html.escape(title, quote=False) in page
    shown = _page_images(docs_site, relative)
    committed = [hashlib.sha256(png).hexdigest() for png in _committed_figures(notebook)]
    assert set(committed) <= shown, f"{notebook.name}: {len(set(committed) - shown)} committed figures not shown"
    if notebook in CHAPTERS:
        assert committed, f"{notebook.name} has no figure"  # every chapter has (so the check above bites)


def test_a_chapters_contents_link_opens_the_course_page_at_its_table(docs_site):
    chapter = _page(docs_site, "notebooks/01-the-problem.html")
    assert 'href="../course.html#the-notebooks"' in chapter
    course = _page(docs_site, "course.html")
    assert 'id="the-notebooks"' in course
    for notebook in CHAPTERS + SOLUTIONS:
        assert f'href="{notebook.relative_to(ROOT).with_suffix(".html").as_posix()}"' in course, notebook.name


def test_the_bring_your_own_data_walkthrough_is_on_its_page(docs_site):
    page = re.sub(r"<[^>]+>", "", _page(docs_site, "own-data.html"))
    assert "mkdir -p /tmp/my-robot" in html.unescape(page)  # tests/test_own_data.py runs it from docs/own-data.md


# ---------------------------------------------------------------------------------------- the API
def _entry(page: str, name: str) -> str:
    """The text of the documentation of ``name`` on an API page."""
    match = re.search(rf'id="{re.escape(name)}".*?</dt>(.*?)</dd>', page, re.S)
    assert match, f"{name} is not documented"
    return " ".join(html.unescape(re.sub(r"<[^>]+>", "", match.group(1))).split())


@pytest.mark.parametrize("wing", WINGS)
def test_every_public_name_of_a_wing_is_in_the_api_reference(docs_site, wing):
    module = importlib.import_module(wing)
    page = _page(docs_site, f"api/{wing.split('.')[1]}.html")
    missing = [name for name in module.__all__ if f'id="{wing}.{name}"' not in page]
    assert not missing, f"{wing}: not in the API reference: {missing}"
    assert f'href="{wing.split(".")[1]}.html' in _page(docs_site, "api/index.html")


def _comment_above(source: str, name: str) -> str:
    """The ``#:`` comment just above ``name``'s assignment, read from the module's source."""
    lines = source.splitlines()
    for i, line in enumerate(lines):
        if re.match(rf"(\w+, )*{name}(, \w+)*\s*(:[^=]*)?=", line):
            comment = []
            while i > 0 and lines[i - 1].startswith("#:"):
                i -= 1
                comment.insert(0, lines[i][2:].strip())
            return " ".join(comment)
    return ""


def _plain(rst: str) -> str:
    """Roughly what reStructuredText shows: a role by its target (its last name after ``~``, with
    ``()`` for a function), no literal quotes."""
    def role(match: re.Match) -> str:
        kind, short, target = match.groups()
        return (target.rsplit(".", 1)[-1] if short else target) + ("()" if kind in ("func", "meth") else "")

    rst = re.sub(r":(\w+):`(~?)([^`]*)`", role, rst)
    return " ".join(rst.replace("``", "").replace("*", "").split())


def test_a_constant_is_documented_by_its_own_comment_not_by_its_type(docs_site):
    checked = 0
    for wing in WINGS:
        module = importlib.import_module(wing)
        page = _page(docs_site, f"api/{wing.split('.')[1]}.html")
        for name in module.__all__:
            value = getattr(module, name)
            if inspect.isclass(value) or inspect.isfunction(value):
                continue
            text = _entry(page, f"{wing}.{name}").replace("’", "'").replace("‘", "'")
            type_doc = (type(value).__doc__ or "").strip().splitlines()
            if type_doc:
                assert type_doc[0].strip() not in text, f"{wing}.{name} shows the docstring of {type(value).__name__}"
            home = next(m for m, names in module._PUBLIC.items() if name in names)
            comment = _plain(_comment_above((ROOT / (f"{wing}.{home}".replace(".", "/") + ".py")).read_text(), name))
            if comment:
                assert comment[:40] in text, f"{wing}.{name}: its comment {comment[:40]!r} is not shown"
                checked += 1
    assert checked >= 20


def test_the_api_reference_shows_nothing_of_the_machine_that_built_it(docs_site):
    for page in sorted((docs_site.html / "api").glob("*.html")):
        text = page.read_text()
        assert str(ROOT) not in text and " at 0x" not in text, page.name


def _tiny_site(folder: Path, pages: dict[str, str]) -> subprocess.CompletedProcess:
    """Build a site of ``pages`` with docs/_ext/known_warnings.py letting one warning of known.rst through."""
    src = folder / "src"
    src.mkdir(parents=True)
    (src / "conf.py").write_text(f"import sys\nsys.path.insert(0, {str(ROOT / 'docs' / '_ext')!r})\n"
                                 "extensions = ['known_warnings']\n"
                                 "known_warnings = [('known.rst', 'Title underline too short', 'a test')]\n")
    toctree = "".join(f"   {name}\n" for name in pages)
    (src / "index.rst").write_text(f"Index\n=====\n\n.. toctree::\n\n{toctree}")
    for name, text in pages.items():
        (src / f"{name}.rst").write_text(text)
    return subprocess.run([sys.executable, "-m", "sphinx", "-q", "-W", "--keep-going", "-b", "html", str(src),
                           str(folder / "html")], capture_output=True, text=True, timeout=120)


SHORT_UNDERLINE = "A page\n======\n\nA longer section\n----\n\nText.\n"  # docutils: "Title underline too short."


def test_only_the_listed_warning_is_let_through(tmp_path):
    proc = _tiny_site(tmp_path / "both", {"known": SHORT_UNDERLINE, "other": SHORT_UNDERLINE})
    assert proc.returncode != 0                               # the other page's warning fails the build
    assert "other.rst" in proc.stderr and "known.rst" not in proc.stderr
    proc = _tiny_site(tmp_path / "known", {"known": SHORT_UNDERLINE})
    assert proc.returncode == 0, proc.stderr
    met = json.loads((tmp_path / "known" / "html" / ".doctrees" / "known-warnings.json").read_text())["met"]
    assert met == [["known.rst", "Title underline too short", "a test"]]
