#!/usr/bin/env python
"""Execute notebooks in place the way the course commits them.

    PYTHONPATH=. python tools/run_notebooks.py notebooks/06-example-1.ipynb [more.ipynb ...]
    PYTHONPATH=. python tools/run_notebooks.py --all      # every chapter and every solution

Each notebook runs top to bottom in a fresh ``python3`` kernel started in its own folder (as
``jupyter nbconvert --to notebook --execute --inplace`` does), without per-cell timing metadata, and is
saved with the course's stable kernelspec (name ``python3``, display name ``Python 3 (ipykernel)``), so
that re-running a notebook changes only what its code computes. The widget state is saved with it
(the live figures of ``rdkbook.course.widgets.show``).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parent.parent
KERNELSPEC = {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"}


def run(path: Path, timeout: int = 1200) -> float:
    """Execute ``path`` in place; returns the seconds it took."""
    nb = nbformat.read(path, as_version=4)
    start = time.perf_counter()
    NotebookClient(nb, timeout=timeout, kernel_name="python3", record_timing=False,
                   resources={"metadata": {"path": str(path.parent)}}).execute()  # fmt: skip
    nb.metadata["kernelspec"] = dict(KERNELSPEC)
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
    nbformat.write(nb, path)
    return time.perf_counter() - start


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("paths", nargs="*", type=Path)
    parser.add_argument("--all", action="store_true", help="every notebook under notebooks/")
    args = parser.parse_args(argv)
    paths = list(args.paths)
    if args.all:
        paths += sorted((ROOT / "notebooks").glob("*.ipynb")) + sorted((ROOT / "notebooks" / "solutions").glob("*.ipynb"))
    if not paths:
        parser.error("give notebooks or --all")
    for path in paths:
        print(f"{path}: {run(path):.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
