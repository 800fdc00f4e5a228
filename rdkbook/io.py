"""Writing the shipped data tables (``data/*.csv``) safely."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["write_csv_atomic"]


def write_csv_atomic(df, path: str | Path, float_format: str) -> Path:
    """Write a DataFrame as CSV atomically: to a temporary file beside ``path``, then renamed.

    A reader never sees a half-written table, and an interrupted write leaves the old file.  The
    file gets mode 0644 and ``\\n`` line ends, so the same table always gives the same bytes.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    try:
        with os.fdopen(fd, "w", newline="") as fh:
            df.to_csv(fh, index=False, float_format=float_format, lineterminator="\n")
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path
