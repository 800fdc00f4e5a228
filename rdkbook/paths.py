"""Where the shipped data live, in a source checkout and in an installed package.

In the git repository the shipped tables and maps are the top-level ``data/`` folder; ``pip install .``
(not editable) copies that folder into the installed package as ``rdkbook/data`` (package data, see
``[tool.setuptools]`` in ``pyproject.toml``).  :func:`data_dir` finds whichever exists, so every
module reads shipped files through one helper.  Shipped data are read-only to every command except
an explicit regeneration; :func:`is_shipped` lets a command refuse a default that would overwrite them.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["PACKAGE_DIR", "SOURCE_ROOT", "data_dir", "shipped", "source_checkout", "is_shipped", "user_cache_dir"]

PACKAGE_DIR = Path(__file__).resolve().parent
#: The repository root when running from a source checkout (it may not exist in an install).
SOURCE_ROOT = PACKAGE_DIR.parent


def source_checkout() -> bool:
    """True when this package runs from the git repository (``data/`` and ``pyproject.toml`` beside it)."""
    return (SOURCE_ROOT / "pyproject.toml").is_file() and (SOURCE_ROOT / "data").is_dir()


def data_dir() -> Path:
    """The folder of the shipped data: ``<repository>/data`` in a checkout, else the installed
    package data ``rdkbook/data``."""
    if source_checkout():
        return SOURCE_ROOT / "data"
    installed = PACKAGE_DIR / "data"
    if installed.is_dir():
        return installed
    from importlib.resources import files  # a zipped or otherwise unusual install

    return Path(str(files("rdkbook") / "data"))


def shipped(*parts: str) -> Path:
    """A shipped file, e.g. ``shipped("maps", "example_4x4.map")``."""
    return data_dir().joinpath(*parts)


def is_shipped(path: str | Path) -> bool:
    """True when ``path`` lies inside the shipped data folder."""
    try:
        Path(path).resolve().relative_to(data_dir().resolve())
    except ValueError:
        return False
    return True


def user_cache_dir(name: str) -> Path | None:
    """Where what is kept between processes under ``name`` lives: ``$RDKBOOK_CACHE_DIR/name`` (an empty
    variable: nowhere, ``None``), else ``$XDG_CACHE_HOME/rdkbook/name`` or ``~/.cache/rdkbook/name``
    (``None`` without a home directory) — never the shipped ``data/``."""
    env = os.environ.get("RDKBOOK_CACHE_DIR")
    if env is not None:
        return Path(env) / name if env else None
    base = os.environ.get("XDG_CACHE_HOME")
    if not base:
        try:
            base = str(Path.home() / ".cache")
        except RuntimeError:
            return None
    return Path(base) / "rdkbook" / name
