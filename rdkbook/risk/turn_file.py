"""A success table's turn paths read without pandas, one group at a time (§IV-C, issue 24).

A plan's promise replays the corner trials' runs of the plan's corners and transients
(:meth:`rdkbook.risk.success.SuccessModel.turn_runs`, :meth:`~rdkbook.risk.success.SuccessModel.transient_runs`):
a few of the turn-path file's groups (kind, terrain and, for the transients, controller).  The shipped
file is 8.8 MB: importing pandas and reading it took longer than planning the 20 × 20 m field, and
the standard library's ``csv`` is slower still.  :class:`TurnFile`, which
:class:`rdkbook.risk.success.TurnPathsOnDemand` reads them with, therefore

- **indexes** the file the first time anyone looks at the paths: where its lines and fields are
  (numpy over the file's bytes) and which group each line belongs to (the three names of a line,
  compared with the line before it eight bytes at a time, :func:`~rdkbook.risk.csv_bytes.same_as_previous`: a Python step per
  run of lines of one group, not per line);
- **parses** a group's numbers when the group is first asked for: its lines' numeric fields joined
  into one text that ``numpy.fromstring`` reads (an empty field is a missing value, as pandas reads it).

The groups and their arrays are those :func:`rdkbook.risk.success.read_success` builds with pandas
(``tests/risk/test_success_reader.py`` compares them to the bit).  A file the fast reading does not
take — quoted fields, NUL bytes, a line with more or fewer fields, a missing-value text other than an empty
field — is read whole with ``csv`` instead, the same groups.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from .csv_bytes import byte_lines, byte_words, distinct_fields, field_commas, same_as_previous

__all__ = ["TurnFile", "NAME_COLUMNS", "NUMBER_COLUMNS"]

#: The columns that name a line's group, and the numbers of a line
#: (:data:`rdkbook.risk.success.TURN_PATH_COLUMNS` are these).
NAME_COLUMNS = ("start", "terrain", "controller")
NUMBER_COLUMNS = ("run", "turn_rad", "x_m", "y_m", "theta_rad")


class TurnFile:
    """A turn-path file's groups: ``groups[key] = (lines, controller codes)`` in the order
    :func:`rdkbook.risk.success._turn_paths_of` makes them (by first line; the kinds in ``pooled``
    keyed ``(start, terrain)`` over their controllers, the others ``(start, controller, terrain)``),
    and each group's numbers (:meth:`columns`).  ``missing``: the texts that are a missing value."""

    def __init__(self, path: Path, pooled: tuple[str, ...], missing: frozenset[str]) -> None:
        self.path, self.pooled, self.missing = Path(path), tuple(pooled), frozenset(missing)
        path = self.path
        data = path.read_bytes()
        if b"\r" in data:
            data = data.replace(b"\r\n", b"\n")
        from .table_cache import cache_key, recall, remember

        key = cache_key("turns", data, *self.pooled, *sorted(self.missing))
        index = recall(key)  # the same file indexed by an earlier process (rdkbook.risk.table_cache)
        if isinstance(index, dict) and index.get("fast"):
            self.__dict__.update(index)
            self.data = data
            return
        self.fast = b'"' not in data and b"\r" not in data and b"\x00" not in data and self._index_bytes(data)
        if not self.fast:
            self._index_csv(data.decode())
        self.groups = self._group()
        if self.fast:  # the index, without the file's bytes (read again to check the key)
            remember(key, {k: v for k, v in self.__dict__.items() if k not in ("data", "path", "pooled", "missing")})

    # ------------------------------------------------------------------ the index
    def _index_bytes(self, data: bytes) -> bool:
        """Lines, fields and each line's names from the bytes (False: not a file for this reading)."""
        buf, starts, ends = byte_lines(data)  # pandas skips blank lines
        if not len(starts):
            return False
        header = data[starts[0]:ends[0]].decode().split(",")
        if (sorted(header[:3]) != sorted(NAME_COLUMNS) or len(set(header)) != len(header)
                or not set(NUMBER_COLUMNS) <= set(header[3:])):
            return False
        starts, ends = starts[1:], ends[1:]
        comma, first = field_commas(buf, starts, ends, len(header))
        if comma is None:
            return False  # a line with more or fewer fields than the header
        bounds = [starts] + [comma[first + i] for i in range(3)]  # the three names: bounds[i] + (i > 0) … bounds[i + 1]
        self.data, self.numbers_from, self.ends = data, bounds[3] + 1, ends
        self.number_columns = header[3:]
        # the runs of lines whose names are the same bytes as the line before's, and one Python step
        # per distinct names (in the order they first appear), not per run
        words = byte_words(data)
        run_starts = np.flatnonzero(~same_as_previous(words, starts, bounds[3]))
        heads, which = distinct_fields(buf, starts[run_starts], bounds[3][run_starts], words)
        _, first_run = np.unique(which, return_index=True)
        order = [header.index(c) for c in NAME_COLUMNS]
        triples: dict[tuple, int] = {}
        head_triple = np.empty(len(heads), dtype=np.int64)
        for h in np.argsort(first_run, kind="stable").tolist():
            fields = heads[h].decode().split(",")
            named = tuple(fields[k] if fields[k] not in self.missing else math.nan for k in order)
            head_triple[h] = triples.setdefault(named, len(triples))
        self.triples = list(triples)
        self.line_triple = np.repeat(head_triple[which], np.diff(np.concatenate([run_starts, [len(starts)]])))
        return True

    def _index_csv(self, text: str) -> None:
        """The same with the standard library's ``csv``, the numbers parsed at once."""
        rows = [row for row in csv.reader(text.splitlines()) if row]
        header, rows = rows[0], rows[1:]
        missing = [c for c in NAME_COLUMNS + NUMBER_COLUMNS if c not in header]
        if missing:
            raise ValueError(f"{self.path}: missing column(s) {', '.join(missing)}")
        width = len(header)
        rows = [row + [""] * (width - len(row)) for row in rows]
        columns = dict(zip(header, zip(*rows))) if rows else {c: () for c in header}
        names = [tuple(math.nan if v in self.missing else v for v in columns[c]) for c in NAME_COLUMNS]
        triples: dict[tuple, int] = {}
        self.line_triple = np.asarray([triples.setdefault(t, len(triples)) for t in zip(*names)], dtype=np.int64)
        self.triples = list(triples)
        self.values = {c: np.asarray([math.nan if v in self.missing else v for v in columns[c]], dtype=float)
                        for c in NUMBER_COLUMNS}

    def _group(self) -> dict:
        """``key → (lines, controller codes)``, pandas' groups: rows with a missing start or terrain
        belong to none; the turn kinds pool their controllers."""
        by_pair: dict[tuple, list[int]] = {}
        for t in range(len(self.triples)):  # numbered in the order they first appear
            start, terrain, controller = self.triples[t]
            if isinstance(start, float) or isinstance(terrain, float):
                continue
            by_pair.setdefault((start, terrain), []).append(t)
        controller_code = {}
        codes = np.asarray([controller_code.setdefault(c if isinstance(c, str) else None, len(controller_code))
                            for _, _, c in self.triples], dtype=np.int64)
        self.controller_names = list(controller_code)  # each code's controller (None: missing)
        # the lines of each triple, in the file's order: one stable sort, not a pass over the lines per triple
        by_triple = np.argsort(self.line_triple, kind="stable")
        edges = np.concatenate([[0], np.cumsum(np.bincount(self.line_triple, minlength=len(self.triples)))])
        lines_of = lambda t: by_triple[edges[t]:edges[t + 1]]  # noqa: E731
        groups = {}
        for (start, terrain), members in by_pair.items():
            if start in self.pooled:  # a turn does not depend on the line after it: pooled
                lines = np.sort(np.concatenate([lines_of(t) for t in members]))
                groups[(start, terrain)] = (lines, codes[self.line_triple[lines]])
            else:
                for t in members:
                    if isinstance(self.triples[t][2], float):
                        continue
                    lines = lines_of(t)
                    groups[(start, self.triples[t][2], terrain)] = (lines, codes[self.line_triple[lines]])
        return groups

    # ------------------------------------------------------------------ the numbers
    def numbers(self, lines: np.ndarray) -> dict[str, np.ndarray] | None:
        """The numeric columns of ``lines`` (indices of data lines) as pandas reads them (float), or
        ``None`` when the fast reading cannot tell (a text other than a number or an empty field)."""
        if not self.fast:
            return {c: v[lines] for c, v in self.values.items()}
        text = b",".join([self.data[a:b] for a, b in zip(self.numbers_from[lines].tolist(), self.ends[lines].tolist())])
        while b",," in text:  # an empty field is a missing value
            text = text.replace(b",,", b",nan,")
        if text.startswith(b","):
            text = b"nan" + text
        if text.endswith(b","):
            text = text + b"nan"
        n = len(self.number_columns)
        try:
            values = np.fromstring(text, dtype=float, sep=",") if text else np.zeros(0)
        except ValueError:
            return None
        if values.size != n * len(lines):
            return None
        values = values.reshape(len(lines), n)
        return {c: values[:, self.number_columns.index(c)] for c in NUMBER_COLUMNS}

    def columns(self, key) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Group ``key``'s controller codes and numbers by column (``KeyError`` if no such group)."""
        lines, codes = self.groups[key]
        v = self.numbers(lines)
        if v is None:  # read the whole file with csv instead
            self.fast = False
            self._index_csv(self.data.decode())
            self.groups = self._group()
            return self.columns(key)
        return codes, v
