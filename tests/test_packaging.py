"""What a non-editable install ships (issue 10): every package, the shipped data as package data;
the licence and citation files agree with pyproject.toml and the paper."""

from __future__ import annotations

import fnmatch
import tomllib
from pathlib import Path

import yaml

from rdkbook import __version__
from rdkbook.paths import data_dir, is_shipped, shipped, source_checkout

ROOT = Path(__file__).resolve().parent.parent
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
SETUPTOOLS = PYPROJECT["tool"]["setuptools"]


def test_every_package_is_listed():
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "rdkbook").rglob("__init__.py")}
    assert found <= set(SETUPTOOLS["packages"]), "add the new package to [tool.setuptools] packages"


def test_every_shipped_data_file_is_package_data():
    assert SETUPTOOLS["package-dir"]["rdkbook.data"] == "data"
    patterns = {pkg: globs for pkg, globs in SETUPTOOLS["package-data"].items()}
    for path in (ROOT / "data").rglob("*"):
        if not path.is_file():
            continue
        rel = path.relative_to(ROOT / "data")
        pkg = ".".join(("rdkbook", "data", *rel.parts[:-1]))
        assert pkg in SETUPTOOLS["packages"], f"{rel}: its folder is not a listed package"
        assert any(fnmatch.fnmatch(rel.name, g) for g in patterns.get(pkg, ())), f"{rel} would not be installed"


def test_the_data_folder_of_a_checkout():
    assert source_checkout() and data_dir() == ROOT / "data"
    assert shipped("maps", "example_4x4.map").is_file()
    assert is_shipped(ROOT / "data" / "success.csv") and not is_shipped(ROOT / "README.md")


def test_licence_and_citation():
    assert PYPROJECT["project"]["license"] == "MIT" and PYPROJECT["project"]["version"] == __version__
    licence = (ROOT / "LICENSE").read_text()
    assert licence.startswith("MIT License") and "rdkbook contributors" in licence
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0" and cff["version"] == __version__ and cff["license"] == "MIT"
    (paper,) = cff["references"]
    text = (ROOT.parent / "shared" / "paper" / "mellinger-kumar-uncertainty-in-dynamics.txt")
    assert paper["title"] == "Control and Planning for Vehicles with Uncertainty in Dynamics"
    assert [(a["given-names"], a["family-names"]) for a in paper["authors"]] == [("Daniel", "Mellinger"),
                                                                                 ("Vijay", "Kumar")]
    if text.exists():  # the paper's own first lines
        head = text.read_text()[:300]
        assert paper["title"] in head and "Daniel Mellinger and Vijay Kumar" in head
    readme = (ROOT / "README.md").read_text()
    assert 'D. Mellinger and V. Kumar, "Control and Planning for Vehicles with Uncertainty in Dynamics"' in readme
