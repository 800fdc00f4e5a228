"""A plain CSV table's columns read with numpy over its bytes, for a success table (§IV-C, issue 24).

``rdkbook plan`` reads the shipped success table (2.2 MB, about 26 000 rows) on every run: with the
standard library's ``csv`` and a Python step per row and column that took longer than planning
Example 1.  :func:`plain_columns` finds the table's lines and fields at once (numpy over the bytes),
reads each column asked for through its distinct fields (a sort of the fields' bytes; each distinct
number parsed once, by ``numpy.fromstring``: most columns hold a few values), and returns what :func:`rdkbook.risk.success.load_success_model`'s ``csv``
reading returns: per column one value per row, ``math.nan`` where the field is a missing-value text.

It takes only a *plain* table, one that the ``csv`` module and this reading cannot read differently:
no quotes, no carriage returns, no NUL bytes, every non-blank line with the header's number of fields, distinct
column names, numeric fields made of digits, ``.``, ``e``, ``E``, ``+``, ``-`` (or empty), and at
least one data row.  For anything else it returns ``None`` and the caller reads the table with
``csv`` (which also words the errors).  ``tests/risk/test_success_reader.py`` proves both readings
give the same columns and the same model as pandas' reader.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["plain_columns", "byte_lines", "field_commas", "distinct_fields", "byte_words", "same_as_previous",
           "NUMBER_BYTES"]

#: The bytes a numeric field of a plain table may hold.
NUMBER_BYTES = b"0123456789.eE+-"
_IS_NUMBER_BYTE = np.zeros(256, dtype=bool)
_IS_NUMBER_BYTE[np.frombuffer(NUMBER_BYTES, dtype=np.uint8)] = True


def plain_columns(text: str, numbers: tuple[str, ...], texts: tuple[str, ...],
                  missing: frozenset[str]) -> tuple[list[str], int, dict[str, list]] | None:
    """``(header, number of rows, columns)`` of a plain table (module docstring), or ``None``.

    ``columns[name]`` for each of ``numbers`` (floats, ``math.nan`` for an empty field) and ``texts``
    (strings, ``math.nan`` for a text in ``missing``) that the header has.
    """
    data = text.encode("utf-8")
    if b'"' in data or b"\r" in data or b"\x00" in data:
        return None
    buf, starts, ends = byte_lines(data)
    if len(starts) < 2:
        return None
    header = data[starts[0]:ends[0]].decode().split(",")
    if len(set(header)) != len(header):
        return None
    starts, ends = starts[1:], ends[1:]
    comma, first = field_commas(buf, starts, ends, len(header))
    if comma is None:
        return None  # a line with more or fewer fields than the header (or a line of blanks)

    def bounds(k: int) -> tuple[np.ndarray, np.ndarray]:  # where field k of every line begins and ends
        lo = starts if k == 0 else comma[first + k - 1] + 1
        hi = ends if k == len(header) - 1 else comma[first + k]
        return lo, hi

    columns: dict[str, list] = {}
    words = byte_words(data)
    for name in numbers:
        if name in header:
            values = _numbers(*distinct_fields(buf, *bounds(header.index(name)), words))
            if values is None:
                return None
            columns[name] = values
    for name in texts:
        if name in header:
            distinct, inverse = distinct_fields(buf, *bounds(header.index(name)), words)
            names = [v.decode() for v in distinct]
            names = [math.nan if v in missing else v for v in names]
            columns[name] = [names[i] for i in inverse.tolist()]
    return header, len(starts), columns


def byte_lines(data: bytes) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The bytes as ``uint8`` and where each line that is not empty starts and ends (blank lines are
    skipped, as pandas and ``csv`` skip them)."""
    buf = np.frombuffer(data, dtype=np.uint8)
    newline = np.flatnonzero(buf == ord("\n"))
    starts = np.concatenate([[0], newline + 1])
    ends = np.concatenate([newline, [len(buf)]])
    keep = ends > starts
    return buf, starts[keep], ends[keep]


def field_commas(buf: np.ndarray, starts: np.ndarray, ends: np.ndarray,
                 fields: int) -> tuple[np.ndarray, np.ndarray] | tuple[None, None]:
    """Where every comma is, and the index among them of each line's first: ``(None, None)`` unless
    every line ``starts … ends`` has ``fields`` fields.

    The lines are :func:`byte_lines`' (from the first line on, only newlines lie between one line's
    end and the next one's start, and after the last): every line has ``fields - 1`` commas exactly
    when the commas from the first line's start on number ``fields - 1`` per line and each line's
    share of them, taken in order, lies within the line — two gathers, not a search per line."""
    comma = np.flatnonzero(buf == ord(","))
    n, per_line = len(starts), fields - 1
    if not n:
        return comma, np.zeros(0, dtype=np.int64)
    before = int(np.searchsorted(comma, starts[0]))  # the commas of the lines before (a header's)
    if len(comma) - before != per_line * n:
        return None, None
    first = before + per_line * np.arange(n, dtype=np.int64)
    if per_line and not (np.all(comma[first] >= starts) and np.all(comma[first + per_line - 1] < ends)):
        return None, None
    return comma, first


def byte_words(data: bytes) -> np.ndarray:
    """``words[p]``: the eight bytes of ``data`` from ``p`` as a little-endian integer (zeros past its
    end), for every ``p`` up to ``len(data)``: a view of a padded copy, no word copied."""
    return np.ndarray((len(data) + 1,), dtype="<u8", buffer=data + bytes(8), strides=(1,))


def same_as_previous(words: np.ndarray, starts: np.ndarray, stops: np.ndarray) -> np.ndarray:
    """Whether the bytes ``starts[i] … stops[i]`` are the same as ``starts[i - 1] … stops[i - 1]``
    (``False`` for the first), compared eight bytes at a time (``words`` from :func:`byte_words`,
    the bytes past a stretch's end masked off)."""
    n = len(starts)
    same = np.zeros(n, dtype=bool)
    if n < 2:
        return same
    length = np.asarray(stops, dtype=np.int64) - np.asarray(starts, dtype=np.int64)
    same[1:] = length[1:] == length[:-1]
    for offset in range(0, int(np.max(length, initial=0)), 8):
        left = np.clip(length - offset, 0, 8)  # bytes of each stretch in this word
        word = words[np.minimum(starts + offset, len(words) - 1)] & _LOW_BYTES[left]
        same[1:] &= word[1:] == word[:-1]
    return same


#: ``_LOW_BYTES[n]``: the mask of a word's first ``n`` bytes (little-endian), ``n`` = 0 … 8.
_LOW_BYTES = np.array([(1 << (8 * n)) - 1 for n in range(9)], dtype=np.uint64)


def distinct_fields(buf: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                    words: np.ndarray | None = None) -> tuple[list[bytes], np.ndarray]:
    """The distinct fields among ``buf[lo[i]:hi[i]]`` (sorted) and which of them each field is.

    Only the first field of each run of equal ones (:func:`same_as_previous`) is sorted: a table's
    text columns, and many of its numbers, come in long runs.  ``words``: :func:`byte_words` of the
    bytes (made here if not given)."""
    width = int(np.max(hi - lo, initial=0))
    if width == 0:
        return [b""], np.zeros(len(lo), dtype=np.int64)
    words = byte_words(buf.tobytes()) if words is None else words
    runs = np.flatnonzero(~same_as_previous(words, lo, hi))
    lo_r, hi_r = lo[runs], hi[runs]
    at = lo_r[:, None] + np.arange(width)
    chars = np.where(at < hi_r[:, None], buf[np.minimum(at, len(buf) - 1)], 0).astype(np.uint8)
    distinct, inverse = np.unique(np.ascontiguousarray(chars).view(f"S{width}").ravel(), return_inverse=True)
    return distinct.tolist(), np.repeat(inverse.ravel(), np.diff(np.append(runs, len(lo))))


def _numbers(distinct: list[bytes], inverse: np.ndarray) -> list[float] | None:
    """The numbers of a column given as its distinct fields and which each row's is (an empty field:
    NaN), or ``None`` if a field holds another byte or is not one number.  Each distinct field is
    parsed once: most of a success table's columns hold a few values."""
    filled = [v for v in distinct if v]
    text = b",".join(filled)
    if not np.all(_IS_NUMBER_BYTE[np.frombuffer(b"".join(filled), dtype=np.uint8)]):
        return None
    try:
        parsed = np.fromstring(text, dtype=float, sep=",") if text else np.zeros(0)
    except ValueError:
        return None
    if parsed.size != len(filled):
        return None
    values = np.full(len(distinct), np.nan)
    values[[i for i, v in enumerate(distinct) if v]] = parsed
    return values[inverse].tolist()
