"""A personal copy of the course for a student: ``rdkbook course DIR``.

Working in the repository's ``notebooks/`` lets JupyterLab's autosave rewrite tracked files (widget
state, outputs, the kernel's display name) and tempts exercises into editing shipped data, which the
tests check. ``copy_course`` copies what a student opens and may change into a folder of their own:
the chapter notebooks (executed, with their figures) and the map files they read (``maps/``), so an
exercise that edits a map edits the copy. Everything else the notebooks read (the trial, success and
execution tables) comes from the installed package and stays read-only.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path

__all__ = ["COURSE_DIR", "CourseCopy", "course_files", "copy_course"]

from ..paths import SOURCE_ROOT as _ROOT

COURSE_DIR = _ROOT / "notebooks"
"""The course's notebooks, in the repository beside the package."""
MAP_DIR = _ROOT / "data" / "maps"


@dataclass(frozen=True)
class CourseCopy:
    """What :func:`copy_course` wrote: the folder and the files in it (relative paths)."""

    folder: Path
    files: tuple[Path, ...]


def course_files(solutions: bool = False) -> list[tuple[Path, Path]]:
    """(source, destination relative to the copy) for every file of the course.

    The chapter notebooks ``NN-title.ipynb``, the shipped maps and their description under ``maps/``,
    and with ``solutions`` the worked solutions under ``solutions/`` (for teachers).
    """
    if not COURSE_DIR.is_dir():
        raise FileNotFoundError(f"the course's notebooks are not installed beside the package (looked in {COURSE_DIR})")
    files = [(p, Path(p.name)) for p in sorted(COURSE_DIR.glob("[0-9][0-9]-*.ipynb"))]
    if not files:
        raise FileNotFoundError(f"no notebooks in {COURSE_DIR}")
    files += [(p, Path("maps") / p.name) for p in sorted(MAP_DIR.glob("*.map")) + sorted(MAP_DIR.glob("*.md"))]
    if solutions:
        files += [(p, Path("solutions") / p.name) for p in sorted((COURSE_DIR / "solutions").glob("*.ipynb"))]
    return files


def copy_course(folder: str | Path, *, force: bool = False, solutions: bool = False) -> CourseCopy:
    """Copy the course into ``folder`` (created if needed) for a student to work in.

    Raises
    ------
    ValueError
        If ``folder`` is a file, or an existing folder that is not empty and ``force`` is not given
        (with ``force`` the course's files in it are overwritten, nothing else is touched).
    """
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"{str(folder)!r} is a file, expected a folder for the course")
    if folder.is_dir() and any(folder.iterdir()) and not force:
        raise ValueError(f"{str(folder)!r} is not empty; give an empty or new folder, or --force to overwrite "
                         "the course's files in it")
    files = course_files(solutions)
    written = []
    for source, relative in files:
        target = folder / relative
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(source, target)  # contents only: the copy is the student's, writable
        written.append(relative)
    return CourseCopy(folder, tuple(written))
