#!/usr/bin/env python
"""Write the navigation cell at the end of every chapter notebook: links to the previous and the next.

One convention for the whole course (that of Jake VanderPlas's *Python Data Science Handbook*): the
last cell of ``notebooks/NN-title.ipynb`` is a markdown cell that starts with ``<!--NAVIGATION-->`` and
links ``< previous | contents | next >`` by the notebooks' own titles (their first heading). Run it
after adding, renaming or retitling a notebook::

    python tools/nav.py           # rewrite the cells
    python tools/nav.py --check   # exit 1, naming the notebooks whose cell differs

``tests/test_notebooks.py`` checks that every notebook ends with exactly the cell this script writes.
Only that cell changes: the file is written the way nbformat writes it, outputs untouched.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import nbformat

MARKER = "<!--NAVIGATION-->"
NOTEBOOK_DIR = Path(__file__).resolve().parent.parent / "notebooks"
CONTENTS = "../README.md#the-notebooks"


def chapters(folder: Path = NOTEBOOK_DIR) -> list[Path]:
    """The chapter notebooks, in course order (their file names start with the chapter number)."""
    return sorted(folder.glob("[0-9][0-9]-*.ipynb"))


def title(path: Path) -> str:
    """A notebook's title: the text of its first ``# `` heading."""
    nb = nbformat.read(path, as_version=4)
    for line in nb.cells[0].source.splitlines():
        if line.startswith("# "):
            return line[2:].strip()
    raise ValueError(f"{path.name}: the first cell has no '# ' heading")


def navigation(paths: list[Path], i: int) -> str:
    """The markdown of the navigation cell of ``paths[i]``."""
    parts = []
    if i > 0:
        parts.append(f"< [{title(paths[i - 1])}]({paths[i - 1].name})")
    parts.append(f"[Contents]({CONTENTS})")
    if i + 1 < len(paths):
        parts.append(f"[{title(paths[i + 1])}]({paths[i + 1].name}) >")
    return f"{MARKER}\n" + " | ".join(parts)


def is_navigation(cell) -> bool:
    return cell.cell_type == "markdown" and cell.source.startswith(MARKER)


def with_navigation(nb, text: str):
    """``nb`` with every navigation cell removed and one holding ``text`` appended."""
    nb.cells = [c for c in nb.cells if not is_navigation(c)]
    cell = nbformat.v4.new_markdown_cell(text)
    cell.id = "navigation"
    nb.cells.append(cell)
    return nb


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="change nothing; exit 1 if a cell is out of date")
    parser.add_argument("--dir", type=Path, default=NOTEBOOK_DIR, help="the notebooks' folder")
    args = parser.parse_args(argv)
    paths = chapters(args.dir)
    stale = []
    for i, path in enumerate(paths):
        text = navigation(paths, i)
        nb = nbformat.read(path, as_version=4)
        last = nb.cells[-1] if nb.cells else None
        if last is not None and is_navigation(last) and last.source == text and sum(map(is_navigation, nb.cells)) == 1:
            continue
        stale.append(path.name)
        if not args.check:
            nbformat.write(with_navigation(nb, text), path)
    if args.check and stale:
        print("navigation out of date in: " + ", ".join(stale) + " (run python tools/nav.py)", file=sys.stderr)
        return 1
    if not args.check:
        print(f"{len(stale)} of {len(paths)} notebooks updated")
    return 0


if __name__ == "__main__":
    sys.exit(main())
