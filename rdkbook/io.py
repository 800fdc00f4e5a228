"""Reading users' files with clear errors, and writing data tables (``data/*.csv``) safely."""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["write_atomic", "write_csv_atomic", "as_written", "read_text_file", "check_csv_delimiter", "header_line", "data_line_numbers", "plain"]


def write_atomic(path: str | Path, write) -> Path:
    """Write a file atomically: ``write(tmp)`` fills a temporary file beside ``path`` (same
    directory, so the rename cannot cross file systems), which then gets mode 0644 and replaces
    ``path``.  A reader never sees a half-written file; an interrupted or failed write leaves the old
    one and no temporary file.
    """
    import tempfile  # here: reading a user's file (the planner's path) needs none of it

    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def write_csv_atomic(df, path: str | Path, float_format: str) -> Path:
    """Write a DataFrame as CSV atomically: to a temporary file beside ``path``, then renamed.

    A reader never sees a half-written table, and an interrupted write leaves the old file.  The
    file gets mode 0644 and ``\\n`` line ends, so the same table always gives the same bytes.
    """
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{path} is a directory; expected a file name for the table (e.g. {path / 'table.csv'})")
    path.parent.mkdir(parents=True, exist_ok=True)

    def write(tmp: str) -> None:
        with open(tmp, "w", newline="") as fh:
            df.to_csv(fh, index=False, float_format=float_format, lineterminator="\n")

    return write_atomic(path, write)


def as_written(df, float_format: str, dtype=None):
    """``df`` as :func:`write_csv_atomic` would store it and ``pandas.read_csv`` read it back (the
    same rounding and types), without touching a file: a study computed in memory then prints the
    same numbers as its cached table."""
    import io

    import pandas as pd

    buffer = io.StringIO()
    df.to_csv(buffer, index=False, float_format=float_format, lineterminator="\n")
    buffer.seek(0)
    return pd.read_csv(buffer, dtype=dtype)


def read_text_file(path: str | Path, what: str = "file") -> str:
    """The text of a user's input file, or one clear error naming it.

    Raises
    ------
    FileNotFoundError
        No such file.
    ValueError
        ``path`` is a directory, cannot be read, or is not UTF-8 text (a binary file).
    """
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{path} is a directory; expected a {what}")
    if not path.exists():
        raise FileNotFoundError(f"no {what} at {path}")
    try:
        data = path.read_bytes()
    except PermissionError:
        raise ValueError(f"{path}: permission denied; cannot read this {what}") from None
    except OSError as exc:
        raise ValueError(f"{path}: cannot read this {what} ({exc.strerror or exc})") from None
    if b"\x00" in data:
        raise ValueError(f"{path} is a binary file (it contains NUL bytes); expected a {what} as text")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path} is not UTF-8 text (byte {exc.start} is 0x{data[exc.start]:02x}); "
                         f"expected a {what} as text") from None


def header_line(text: str) -> str:
    """The first line of ``text`` after its leading whitespace: ``text.lstrip().splitlines()[0]``,
    without splitting every other line of the file (13 ms of a 3 MB success table on the loaded
    machine, for its header).  ``IndexError`` when ``text`` is only whitespace, as that expression."""
    head = text.lstrip()
    end = head.find("\n")  # a line ends at its first "\n" or earlier (splitlines' other breaks)
    return (head if end < 0 else head[:end + 1]).splitlines()[0]


def check_csv_delimiter(header: str, source: str, expected: tuple[str, ...]) -> None:
    """Raise ``ValueError`` naming the delimiter when a CSV header is separated by something else
    than ``,`` (``;``, a tab or ``|``) but would hold the ``expected`` columns with it."""
    names = {";": "';'", "\t": "tab", "|": "'|'"}
    commas = {c.strip() for c in header.split(",")}
    if sum(c in commas for c in expected) >= 2:
        return
    for sep, label in names.items():
        fields = {c.strip().strip('"') for c in header.split(sep)}
        if sum(c in fields for c in expected) >= 2:
            raise ValueError(f"{source}: the columns are separated by {label}, not commas; "
                             "expected a comma-separated file (CSV)")


def data_line_numbers(text: str) -> list[int]:
    """The 1-based line of the file each data row of a CSV comes from (header = first non-blank
    line; blank lines are skipped, as pandas does)."""
    nonblank = [i for i, line in enumerate(text.splitlines(), start=1) if line.strip()]
    return nonblank[1:]


def plain(value) -> str:
    """A value as a reader would write it: ``nan``, ``1.5``, ``'abc'`` (not ``np.float64(nan)``)."""
    if isinstance(value, str):
        return repr(value)
    try:
        import numpy as np

        if isinstance(value, np.generic):
            value = value.item()
    except ImportError:  # pragma: no cover
        pass
    if value is None:
        return "nan"
    return str(value)
