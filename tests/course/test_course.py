"""`rdkbook course DIR`: a student's own copy of the notebooks and the maps they read."""

from __future__ import annotations

from pathlib import Path

import pytest

from rdkbook.cli import main
from rdkbook.course.student_copy import COURSE_DIR, MAP_DIR

CHAPTERS = sorted(COURSE_DIR.glob("[0-9][0-9]-*.ipynb"))


def test_course_copies_every_notebook_and_map_byte_for_byte(tmp_path, capsys):
    target = tmp_path / "my course"
    assert main(["course", str(target)]) == 0
    out = capsys.readouterr().out
    assert f"jupyter lab {target}" in out
    for nb in CHAPTERS:
        assert (target / nb.name).read_bytes() == nb.read_bytes()
    for m in MAP_DIR.glob("*.map"):
        assert (target / "maps" / m.name).read_bytes() == m.read_bytes()
    assert not (target / "solutions").exists()  # the solutions are for teachers: --solutions
    assert len(CHAPTERS) >= 8


def test_course_refuses_a_non_empty_folder_without_force(tmp_path, capsys):
    (tmp_path / "notes.txt").write_text("mine")
    assert main(["course", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not empty" in err[0] and str(tmp_path) in err[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]  # nothing written


def test_course_force_overwrites_the_course_files_and_keeps_the_rest(tmp_path):
    assert main(["course", str(tmp_path)]) == 0
    edited = tmp_path / CHAPTERS[0].name
    edited.write_text("{}")
    (tmp_path / "notes.txt").write_text("mine")
    assert main(["course", str(tmp_path), "--force"]) == 0
    assert edited.read_bytes() == CHAPTERS[0].read_bytes()
    assert (tmp_path / "notes.txt").read_text() == "mine"


def test_course_refuses_a_file(tmp_path, capsys):
    path = tmp_path / "a.txt"
    path.write_text("x")
    assert main(["course", str(path)]) == 2
    assert "is a file" in capsys.readouterr().err


def test_course_copy_is_writable_and_the_repository_is_untouched(tmp_path):
    before = {p: p.read_bytes() for p in CHAPTERS}
    assert main(["course", str(tmp_path / "c"), "--solutions"]) == 0
    copied = tmp_path / "c" / "maps" / "example_4x4.map"
    copied.write_text(copied.read_text().replace("#", ".", 1))  # a student's edit
    assert {p: p.read_bytes() for p in CHAPTERS} == before
    solutions = sorted((COURSE_DIR / "solutions").glob("*.ipynb"))
    assert [p.name for p in sorted((tmp_path / "c" / "solutions").glob("*.ipynb"))] == [p.name for p in solutions]
    assert Path(MAP_DIR / "example_4x4.map").read_text() != copied.read_text()
