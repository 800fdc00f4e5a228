"""load_success_model reads a success table without pandas (issue 24): the same model as
read_success(path).model(), to the bit, and the same one-line errors."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rdkbook.paths import shipped
from rdkbook.risk.success import SUCCESS_COLUMNS, load_success_model, read_success

SHIPPED = [shipped(name) for name in ("success.csv", "success_laser.csv", "success_point.csv")]


def same_model(a, b) -> None:
    assert a.length == b.length and a.delta.tobytes() == b.delta.tobytes()
    assert a.controllers == b.controllers and a.terrains == b.terrains
    for name in ("p", "speeds", "corner_p", "corner_speeds", "turn_p", "switch_p", "sided", "sided_entry"):
        x, y = getattr(a, name) or {}, getattr(b, name) or {}
        assert list(x) == list(y), name
        for key in x:
            assert np.asarray(x[key]).tobytes() == np.asarray(y[key]).tobytes(), (name, key)
    assert (a.sided_delta is None) == (b.sided_delta is None)
    if a.sided_delta is not None:
        assert a.sided_delta.tobytes() == b.sided_delta.tobytes()
    x, y = a.turn_paths or {}, b.turn_paths or {}
    assert list(x) == list(y), "turn_paths"
    for key in x:
        for name in ("angle", "run", "x", "y", "theta"):
            u, v = getattr(x[key], name), getattr(y[key], name)
            assert u.dtype == v.dtype and u.tobytes() == v.tobytes(), ("turn_paths", key, name)
        assert x[key].trials == y[key].trials and x[key].trials is not None, ("turn_paths", key, "trials")


@pytest.mark.parametrize("path", SHIPPED, ids=[p.name for p in SHIPPED])
def test_the_shipped_tables_give_the_same_model_to_the_bit(path):
    same_model(load_success_model(path), read_success(path).model())


def test_loading_the_model_does_not_import_pandas():
    code = ("import sys; from rdkbook.risk.success import load_success_model; load_success_model(); "
            "print('pandas' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def _table(rng, n_delta: int, starts: tuple[str, ...], fmt: str) -> str:
    """A success table of two controllers on two terrains in ``fmt`` (rows shuffled within the file)."""
    delta = np.sort(rng.choice(np.arange(1, 400), n_delta, replace=False)) * 0.0025
    rows = []
    for start in starts:
        for c in ("slow", "fast"):
            for t in ("carpet", "rocky"):
                p = np.sort(rng.random(n_delta))
                speed = rng.uniform(0.1, 0.7)
                for d, pv in zip(delta, p):
                    rows.append([c, t, 1, fmt % float(d), 10, 5, "", 0, 1, fmt % float(pv), fmt % speed, start, 0.5, 0.4])
    order = rng.permutation(len(rows))
    header = ",".join(SUCCESS_COLUMNS + ("start", "footprint_length_m", "footprint_width_m"))
    return header + "\n" + "\n".join(",".join(str(v) for v in rows[i]) for i in order) + "\n"


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_delta=st.integers(1, 12),
       starts=st.sampled_from([("steady",), ("steady", "corner"), ("steady", "corner", "turn")]),
       fmt=st.sampled_from(["%.6g", "%r", "%.17g", "%.3f"]))
def test_random_tables_give_the_same_model(tmp_path_factory, seed, n_delta, starts, fmt):
    path = tmp_path_factory.mktemp("success") / "s.csv"
    path.write_text(_table(np.random.default_rng(seed), n_delta, starts, fmt))
    same_model(load_success_model(path), read_success(path).model())


def _bad(case: str) -> str:
    """The shipped table with one defect (the fields of its third data row changed by column)."""
    good = shipped("success.csv").read_text().splitlines()
    header = good[0].split(",")

    def with_field(column: str, value: str) -> str:
        fields = good[3].split(",")
        fields[header.index(column)] = value
        return "\n".join(good[:3] + [",".join(fields)] + good[4:]) + "\n"

    if case == "extra-field":
        return "\n".join(good[:5] + [good[5] + ",1"] + good[6:]) + "\n"
    if case == "text-in-p":
        return with_field("p_model", "soon")
    if case == "missing-p":
        return with_field("p_model", "")
    if case == "p-above-one":
        return with_field("p_model", "1.5")
    if case == "bad-start":
        return with_field("start", "middle")
    if case == "missing-start":
        return with_field("start", "")
    if case == "two-lengths":
        return with_field("length_m", "2")
    if case == "short-grid":
        return "\n".join(good[:3] + good[4:]) + "\n"
    if case == "no-rows":
        return good[0] + "\n"
    if case == "no-column":
        return "\n".join(",".join(line.split(",")[:-5]) for line in good) + "\n"
    if case == "sided-hole":  # one two-sided row missing from its square
        first = next(i for i, line in enumerate(good) if "-sided," in line)
        return "\n".join(good[:first + 3] + good[first + 4:]) + "\n"
    if case == "sided-no-outside":
        return "\n".join(",".join(line.split(",")[:-1]) for line in good) + "\n"
    if case == "blank-lines":
        return "\n\n" + "\n\n".join(good) + "\n\n"
    assert case == "empty"
    return "  \n"


BAD = [  # (case, what the one error says; None: a good table)
    ("extra-field", "not a well-formed CSV table (Error tokenizing data. C error: Expected 15 fields in line 6, saw 16)"),
    ("text-in-p", "could not convert string to float: 'soon'"),
    ("missing-p", "P for (slow, carpet) must lie in [0, 1]"),
    ("p-above-one", "P for (slow, carpet) must lie in [0, 1]"),
    ("bad-start", "column 'start' has 'middle'"),
    ("missing-start", "column 'start' has nan"),
    ("two-lengths", "must have one characteristic length, found [1.0, 2.0]"),
    ("short-grid", "the δ grid of"),
    ("no-rows", "the success table has no rows"),
    ("no-column", "missing column(s)"),
    ("sided-hole", "the two-sided rows of (steady-sided, slow, carpet) must fill one square grid"),
    ("sided-no-outside", "two-sided rows need the column delta_outside_m"),
    ("empty", "the file is empty"),
    ("blank-lines", None),
]


@pytest.mark.parametrize("case, says", BAD, ids=[c for c, _ in BAD])
def test_a_bad_table_gives_the_same_error_as_the_pandas_reader(tmp_path, case, says):
    path = tmp_path / "s.csv"
    path.write_text(_bad(case))
    if says is None:
        same_model(load_success_model(path), read_success(path).model())
        return
    with pytest.raises(ValueError) as pandas_error:
        read_success(path)
    with pytest.raises(ValueError) as our_error:
        load_success_model(path)
    assert str(our_error.value) == str(pandas_error.value)
    assert str(our_error.value).startswith(f"{path}: ") and says in str(our_error.value)


def test_the_turn_paths_are_read_when_first_used_and_checked_at_once(tmp_path):
    model = load_success_model()
    assert not model.turn_paths.loaded
    runs = model.turn_runs("carpet", 1.5707963)
    assert model.turn_paths.loaded and runs is not None and runs.runs > 0
    table = tmp_path / "s.csv"
    table.write_text(shipped("success.csv").read_text())
    (tmp_path / "s_turns.csv").write_text("start,terrain,controller,run,x_m\ncorner,carpet,slow,0,0.1\n")
    for read in (read_success, load_success_model):
        with pytest.raises(ValueError, match=r"s_turns.csv: missing column\(s\) turn_rad, y_m, theta_rad$"):
            read(table)


def test_each_turn_path_run_names_its_trial():
    """The exit and the turn of one corner run are the same trial (a controller and a run id of
    data/trials.csv): the arc runs are ids 152-189 of each controller, their turns pooled over both."""
    model = load_success_model()
    exits = model.transient_runs("fast", "carpet", "arc")
    assert exits.trials == tuple(("fast", r) for r in range(152, 190))
    turns = model.turn_paths[("arc-turn", "carpet")]
    assert sorted(turns.trials) == sorted([("fast", r) for r in range(152, 190)] + [("slow", r) for r in range(152, 190)])
    assert model.turn_runs("carpet", None, "arc-turn") is turns  # every angle
    assert model.turn_runs("carpet", 0.4, "arc-turn").runs < turns.runs  # the nearest angle class
    mine = turns.of_trials(exits.trials[:3])
    assert mine.trials == exits.trials[:3] and mine.runs == 3 and set(mine.run.tolist()) == {0, 1, 2}


# ---------------------------------------------------------------------- the turn paths, without pandas
def test_reading_the_turn_paths_does_not_import_pandas():
    code = ("import sys; from rdkbook.risk.success import load_success_model; m = load_success_model(); "
            "n = sum(len(m.turn_paths[k].x) for k in m.turn_paths); print(n > 100000, 'pandas' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["True", "False"]


def _turn_file(rng, fmt: str, shuffle: bool, header_order: tuple[int, ...], holes: str) -> str:
    """A turn-path file: lone-corner turns (pooled over controllers), arcs' and switches' transients;
    ``holes``: none, empty turn fields (the shipped files' switches), or other missing-value texts."""
    from rdkbook.risk.success import TURN_PATH_COLUMNS

    rows = []
    for start in ("turn", "arc-turn", "corner", "switch"):
        for terrain in ("carpet", "rocky"):
            for controller in ("slow", "fast"):
                for run in rng.choice(60, rng.integers(1, 5), replace=False).tolist():
                    turn = fmt % float(rng.uniform(-1.6, 1.6))
                    for _ in range(rng.integers(1, 6)):
                        rows.append([start, terrain, controller, str(run),
                                     "" if holes != "none" and start == "switch" else turn,
                                     *(fmt % float(v) for v in rng.normal(0, 0.05, 3))])
    if holes == "texts":  # what pandas also reads as missing, the fast reading does not
        rows[len(rows) // 2][5] = "NA"
        rows[-1][7] = "null"
    order = rng.permutation(len(rows)) if shuffle else np.arange(len(rows))
    names = [TURN_PATH_COLUMNS[i] for i in header_order]
    lines = [",".join(names)] + [",".join(rows[i][j] for j in header_order) for i in order]
    return "\n".join(lines) + "\n"


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), fmt=st.sampled_from(["%.4f", "%r", "%.17g", "%.3e"]), shuffle=st.booleans(),
       header_order=st.sampled_from([(0, 1, 2, 3, 4, 5, 6, 7), (2, 0, 1, 7, 3, 6, 5, 4), (3, 0, 1, 2, 4, 5, 6, 7)]),
       holes=st.sampled_from(["none", "empty", "texts"]))
def test_random_turn_files_give_the_pandas_reader_s_turn_paths(tmp_path_factory, seed, fmt, shuffle, header_order, holes):
    """The groups (their order too) and every array, to the bit: sorted or shuffled lines, any column
    order, empty fields and other missing-value texts (those read whole with csv)."""
    folder = tmp_path_factory.mktemp("turns")
    (folder / "s.csv").write_text(_table(np.random.default_rng(seed), 3, ("steady",), "%r"))
    (folder / "s_turns.csv").write_text(_turn_file(np.random.default_rng(seed), fmt, shuffle, header_order, holes))
    ours = load_success_model(folder / "s.csv")
    assert not ours.turn_paths.loaded
    same_model(ours, read_success(folder / "s.csv").model())
    assert ours.turn_paths._file.fast == (holes != "texts" and 3 not in header_order[:3])  # names first: fast


def test_the_turn_file_reader_knows_the_turn_path_columns():
    from rdkbook.risk.success import TURN_PATH_COLUMNS
    from rdkbook.risk.turn_file import NAME_COLUMNS, NUMBER_COLUMNS

    assert sorted(NAME_COLUMNS + NUMBER_COLUMNS) == sorted(TURN_PATH_COLUMNS)


# ---------------------------------------------------------------------- the plain reading (csv_bytes)
def _plain(text: str):
    from rdkbook.risk.csv_bytes import plain_columns
    from rdkbook.risk.success import _MISSING_TEXT, _MODEL_NUMBERS, _MODEL_TEXTS

    return plain_columns(text, _MODEL_NUMBERS, _MODEL_TEXTS, _MISSING_TEXT)


def _csv_and_plain(text: str):
    from rdkbook.risk.success import _csv_columns

    return _csv_columns(Path("t.csv"), text), _plain(text)


def _same_columns(ours, theirs) -> None:
    from rdkbook.risk.success import _MODEL_NUMBERS

    assert ours[:2] == theirs[:2] and sorted(ours[2]) == sorted(theirs[2])
    for name, values in theirs[2].items():
        if name in _MODEL_NUMBERS:  # csv's texts as the model reads them: floats, to the bit
            assert np.asarray(ours[2][name], dtype=float).tobytes() == np.asarray(values, dtype=float).tobytes(), name
        else:
            assert [repr(v) for v in ours[2][name]] == [repr(v) for v in values], name


@pytest.mark.parametrize("path", SHIPPED, ids=[p.name for p in SHIPPED])
def test_the_shipped_tables_are_plain_and_read_plainly_give_csv_s_columns(path):
    from rdkbook.risk.success import _success_text

    by_csv, plain = _csv_and_plain(_success_text(path))
    assert plain is not None  # the fast reading takes the shipped tables
    _same_columns(plain, by_csv)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_delta=st.integers(1, 12),
       fmt=st.sampled_from(["%.6g", "%r", "%.17g", "%.3f", "%.2e"]), holes=st.booleans())
def test_random_plain_tables_give_csv_s_columns(seed, n_delta, fmt, holes):
    rng = np.random.default_rng(seed)
    lines = _table(rng, n_delta, ("steady", "corner"), fmt).splitlines()
    if holes:  # empty fields: missing values, in a number column and a text column
        for i in rng.choice(np.arange(1, len(lines)), size=min(3, len(lines) - 1), replace=False):
            fields = lines[i].split(",")
            fields[int(rng.choice([0, 3, 9, 11]))] = ""
            lines[i] = ",".join(fields)
    by_csv, plain = _csv_and_plain("\n".join(lines) + "\n")
    assert plain is not None
    _same_columns(plain, by_csv)


NOT_PLAIN = {  # a table the plain reading leaves to csv: (what is changed, the changed third data row)
    "quoted field": lambda f: [f'"{f[0]}"'] + f[1:],
    "missing-value text in a number": lambda f: f[:9] + ["NA"] + f[10:],
    "blank in a number": lambda f: f[:3] + [" " + f[3]] + f[4:],
    "short row": lambda f: f[:-1],
    "long row": lambda f: f + ["1"],
    "inf": lambda f: f[:9] + ["inf"] + f[10:],
}


@pytest.mark.parametrize("case", list(NOT_PLAIN))
def test_a_table_that_is_not_plain_is_left_to_csv_with_the_same_result(tmp_path, case):
    good = shipped("success.csv").read_text().splitlines()
    good[3] = ",".join(NOT_PLAIN[case](good[3].split(",")))
    text = "\n".join(good) + "\n"
    assert _plain(text) is None
    path = tmp_path / "s.csv"
    path.write_text(text)
    try:
        theirs = read_success(path).model()
    except ValueError as exc:
        with pytest.raises(ValueError) as ours:
            load_success_model(path)
        assert str(ours.value) == str(exc)
    else:
        same_model(load_success_model(path), theirs)


def test_crlf_and_duplicate_columns_are_left_to_csv():
    text = shipped("success.csv").read_text()
    assert _plain(text.replace("\n", "\r\n")) is None
    lines = text.splitlines()
    assert _plain("\n".join([lines[0] + ",start"] + [line + ",x" for line in lines[1:]])) is None


@settings(max_examples=200, deadline=None)
@given(values=st.lists(st.one_of(st.integers(-3, 3).map(float), st.just(float("nan")), st.just(-0.0),
                                 st.floats(allow_nan=True, allow_infinity=True)), max_size=30),
       as_int=st.booleans())
def test_sorted_unique_is_np_unique(values, as_int):
    from rdkbook.risk.success import sorted_unique

    a = np.asarray(values, dtype=float)
    if as_int:
        a = np.nan_to_num(a, nan=7, posinf=9, neginf=-9).clip(-1e9, 1e9).astype(np.int64)
    ours, theirs = sorted_unique(a), np.unique(a)
    assert ours.dtype == theirs.dtype and ours.tobytes() == theirs.tobytes()


@settings(max_examples=100, deadline=None)
@given(parts=st.lists(st.sampled_from([b"", b"a", b"ab", b"abcdefgh", b"abcdefghi", b"abcdefghj", b"abcdefgh" * 2 + b"x",
                                       b"abcdefgh" * 2 + b"y", "ü-corner".encode()]), max_size=30),
       gaps=st.lists(st.binary(max_size=3), min_size=30, max_size=30))
def test_same_as_previous_compares_every_byte_of_each_stretch(parts, gaps):
    """The turn file's run detection (eight bytes at a time) against a comparison of the stretches."""
    from rdkbook.risk.csv_bytes import byte_words, same_as_previous

    data, starts, stops = b"", [], []
    for part, gap in zip(parts, gaps):
        starts.append(len(data))
        data += part
        stops.append(len(data))
        data += gap
    got = same_as_previous(byte_words(data), np.asarray(starts, dtype=np.int64), np.asarray(stops, dtype=np.int64))
    assert got.tolist() == [i > 0 and parts[i] == parts[i - 1] for i in range(len(parts))]


@settings(max_examples=150, deadline=None)
@given(rows=st.lists(st.tuples(st.integers(0, 4), st.binary(max_size=4).map(lambda b: b.replace(b",", b"").replace(b"\n", b""))),
                     max_size=25),
       blanks=st.lists(st.integers(0, 2), min_size=25, max_size=25), fields=st.integers(1, 4),
       header_commas=st.integers(0, 3))
def test_field_commas_takes_exactly_the_lines_of_the_header_s_width(rows, blanks, fields, header_commas):
    """Two gathers over the commas against counting each line's commas: the comma index of every
    line's first comma when every line has ``fields`` fields, ``None`` otherwise (blank lines, which
    byte_lines skips, between them)."""
    from rdkbook.risk.csv_bytes import byte_lines, field_commas

    lines = [b"h" + b",h" * header_commas] + [b",".join([text] * (commas + 1)) for commas, text in rows]
    data = b"".join(line + b"\n" * (1 + extra) for line, extra in zip(lines, [0] + blanks))
    buf, starts, ends = byte_lines(data)
    kept = [line for line in lines if line]  # a data row of one empty field is a blank line: skipped
    assert len(starts) == len(kept)
    starts, ends = starts[1:], ends[1:]
    comma, first = field_commas(buf, starts, ends, fields)
    counts = [data[a:b].count(b",") for a, b in zip(starts.tolist(), ends.tolist())]
    if all(n == fields - 1 for n in counts):
        every = [i for i, byte in enumerate(data) if byte == ord(",")]
        assert comma.tolist() == every
        assert first.tolist() == [next((j for j, p in enumerate(every) if p >= a), len(every)) for a in starts.tolist()]
    else:
        assert comma is None and first is None
