"""Success tables and turn-path indexes remembered between processes, keyed by what they are read from.

``rdkbook plan`` needs the planner's :class:`~rdkbook.risk.success.SuccessModel` (§IV-B's tables) and,
for a plan's promise, the index of its turn paths (:class:`~rdkbook.risk.turn_file.TurnFile`).  Reading
the shipped 3 MB table and indexing its 12 MB of turn paths took about 0.13 s of Example 1's
0.35 s process on an idle machine (0.37 s under load), for files that do not change between runs.
So the first process that reads them keeps what it read — the model's arrays, the file's index — in
the user's cache, and later processes take it from there:

- **keyed by what changes the result**: the bytes read (all of them: a file edited, replaced or
  restored to the same time stamp is read afresh), the source of the code that reads them (this
  module, :mod:`rdkbook.risk.success`, :mod:`~rdkbook.risk.turn_file`,
  :mod:`~rdkbook.risk.csv_bytes`; an edit re-keys, at the cost of one reading) and numpy's version;
- ``$RDKBOOK_CACHE_DIR/success-tables`` (an empty variable: nowhere), else
  ``$XDG_CACHE_HOME/rdkbook/success-tables`` or ``~/.cache/rdkbook/success-tables`` — never ``data/``;
- written atomically, the :data:`MAX_ENTRIES` most recently used kept; an entry that cannot be read (truncated, from another Python) is read afresh,
  and a cache that cannot be written (a read-only home) only costs the reading.

What is kept is what the files *say* — never a prediction: plans are priced afresh from it.  A model
taken from here equals the one read afresh to the bit (``tests/risk/test_table_cache.py``).
"""

from __future__ import annotations

import functools
import hashlib
import os
import pickle
from pathlib import Path

__all__ = ["table_cache_dir", "cache_key", "recall", "remember"]

#: Bumped when what an entry holds changes shape.
CACHE_FORMAT = 1
#: The modules whose source keys an entry: the readers of the tables and of their turn paths.
READERS = ("csv_bytes", "success", "turn_file", "table_cache")
#: How many entries are kept: the least recently used beyond it are removed (each table a researcher
#: edits is a new entry; the shipped turn paths' index is about 9 MB).
MAX_ENTRIES = 12


def table_cache_dir() -> Path | None:
    """Where read tables are remembered (module docstring), or ``None``: nowhere."""
    from ..paths import user_cache_dir

    return user_cache_dir("success-tables")


@functools.lru_cache(maxsize=1)
def _readers() -> bytes:
    """A digest of the readers' source and numpy's version (what else changes what is read)."""
    import numpy as np

    h = hashlib.sha1(f"{CACHE_FORMAT}|{np.__version__}|".encode())
    for module in READERS:  # beside this file (read, not imported: success.py imports this module)
        h.update(Path(__file__).with_name(f"{module}.py").read_bytes())
    return h.digest()


def cache_key(kind: str, data: bytes, *parts: str) -> str:
    """The key of what is read from ``data`` as ``kind`` (``"success"``, ``"turns"``) with the
    readers' options ``parts``."""
    h = hashlib.sha1(_readers())
    h.update("|".join((kind, *parts)).encode())
    h.update(data)
    return f"{kind}-{h.hexdigest()}"


def recall(key: str):
    """What was remembered under ``key``, or ``None``."""
    folder = table_cache_dir()
    if folder is None:
        return None
    entry = folder / f"{key}.pickle"
    try:
        with open(entry, "rb") as f:
            value = pickle.load(f)
        os.utime(entry)  # used: the last to be removed
        return value
    except Exception:  # missing, truncated, unreadable: read afresh
        return None


def remember(key: str, value) -> None:
    """Keep ``value`` under ``key`` (silently nothing when the cache cannot be written)."""
    import tempfile

    folder = table_cache_dir()
    if folder is None:
        return
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{key}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as f:
                pickle.dump(value, f, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(tmp, folder / f"{key}.pickle")
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
        entries = sorted(folder.glob("*.pickle"), key=lambda e: e.stat().st_mtime, reverse=True)
        for old in entries[MAX_ENTRIES:]:
            old.unlink(missing_ok=True)
    except OSError:
        return
