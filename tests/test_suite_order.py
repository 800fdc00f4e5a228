"""The order the files go to the xdist workers in (tests/conftest.py, LONGEST_FIRST): it names files
that exist, once each, so a renamed or removed file cannot silently drop out of the long files that
start first."""

from pathlib import Path

from conftest import LONGEST_FIRST

ROOT = Path(__file__).resolve().parent.parent


def test_the_longest_files_listed_exist_once_each():
    assert len(set(LONGEST_FIRST)) == len(LONGEST_FIRST)
    missing = [name for name in LONGEST_FIRST if not (ROOT / name).is_file()]
    assert missing == [], f"LONGEST_FIRST names files that are gone: {missing}"
    assert all(name.startswith(("tests/", "notebooks/")) and name.endswith((".py", ".ipynb")) for name in LONGEST_FIRST)
