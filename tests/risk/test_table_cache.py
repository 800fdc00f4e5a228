"""Success tables and turn-path indexes remembered between processes (rdkbook.risk.table_cache): what a
later process takes from the cache is what it would have read, an edited file is read afresh, and a
broken or absent cache only costs the reading."""

from __future__ import annotations

import shutil

import pytest

from rdkbook.paths import shipped
from rdkbook.risk import success, table_cache, turn_file
from test_success_reader import same_model


def read(path, tag):
    """The table at ``path`` read as a new process would (the in-process memo keyed by ``tag``)."""
    model = success._load_success_model((tag, str(path)), (tag, str(path)), path)
    _ = list(model.turn_paths)  # the turn paths' index
    return model


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("RDKBOOK_CACHE_DIR", str(folder))
    return folder / "success-tables"


def test_a_table_taken_from_the_cache_is_the_table_read_afresh(cache, monkeypatch):
    first = read(shipped("success.csv"), "first")
    assert sorted(p.name.split("-")[0] for p in cache.glob("*.pickle")) == ["success", "turns"]

    def never(*args, **kwargs):
        raise AssertionError("read afresh")

    with monkeypatch.context() as m:  # the second process reads neither file's contents again
        m.setattr(success, "_model_from_columns", never)
        m.setattr(turn_file.TurnFile, "_index_bytes", never)
        again = read(shipped("success.csv"), "again")
        same_model(again, first)
    monkeypatch.setenv("RDKBOOK_CACHE_DIR", "")
    same_model(again, read(shipped("success.csv"), "afresh"))


def test_an_edited_table_is_read_afresh(cache, tmp_path):
    table = tmp_path / "s.csv"
    shutil.copy(shipped("success.csv"), table)
    shutil.copy(shipped("success_turns.csv"), success.turns_path(table))
    before = read(table, "before")
    text = table.read_text().splitlines(keepends=True)
    fields = text[1].split(",")
    speed = text[0].split(",").index("speed_m_s")
    fields[speed] = f"{float(fields[speed]) * 0.5:.6g}"  # the first row's group walks at half the speed
    text[1] = ",".join(fields)
    table.write_text("".join(text))
    turns = success.turns_path(table)
    lines = turns.read_text().splitlines(keepends=True)
    turns.write_text("".join(lines[:1] + lines[1:][::-1]))  # the same rows backwards: other first runs
    after = read(table, "after")
    group = (fields[text[0].split(",").index("controller")], fields[text[0].split(",").index("terrain")])
    assert after.speeds[group] != before.speeds[group]
    key = next(iter(after.turn_paths))
    assert after.turn_paths[key].x.tobytes() != before.turn_paths[key].x.tobytes()
    assert len(list(cache.glob("*.pickle"))) == 4


def test_a_broken_entry_or_no_cache_only_costs_the_reading(cache, monkeypatch):
    first = read(shipped("success.csv"), "first")
    for entry in cache.glob("*.pickle"):
        entry.write_bytes(entry.read_bytes()[:100])  # truncated
    same_model(read(shipped("success.csv"), "truncated"), first)
    monkeypatch.setenv("RDKBOOK_CACHE_DIR", "")
    assert table_cache.table_cache_dir() is None
    table_cache.remember("x", 1)
    assert table_cache.recall("x") is None


def test_the_key_follows_the_bytes_and_the_readers(monkeypatch, tmp_path):
    key = table_cache.cache_key("success", b"a,b\n1,2\n")
    assert table_cache.cache_key("success", b"a,b\n1,3\n") != key
    assert table_cache.cache_key("turns", b"a,b\n1,2\n") != key
    from pathlib import Path

    for name in table_cache.READERS:  # a copy of the readers, one of them edited
        (tmp_path / f"{name}.py").write_bytes(Path(table_cache.__file__).with_name(f"{name}.py").read_bytes())
    (tmp_path / "csv_bytes.py").write_bytes((tmp_path / "csv_bytes.py").read_bytes() + b"\n# an edit\n")
    monkeypatch.setattr(table_cache, "__file__", str(tmp_path / "table_cache.py"))
    table_cache._readers.cache_clear()
    try:
        assert table_cache.cache_key("success", b"a,b\n1,2\n") != key
        (tmp_path / "csv_bytes.py").write_bytes(Path(success.__file__).with_name("csv_bytes.py").read_bytes())
        table_cache._readers.cache_clear()
        assert table_cache.cache_key("success", b"a,b\n1,2\n") == key  # the same readers: the same key
    finally:
        table_cache._readers.cache_clear()


def test_only_the_most_recently_used_entries_are_kept(cache, monkeypatch):
    import os

    monkeypatch.setattr(table_cache, "MAX_ENTRIES", 3)
    for k in range(5):
        table_cache.remember(f"k{k}", k)
        os.utime(cache / f"k{k}.pickle", (1000 + k, 1000 + k))  # used in this order, whatever the clock's grain
    assert sorted(p.stem for p in cache.glob("*.pickle")) == ["k2", "k3", "k4"]
    assert table_cache.recall("k4") == 4 and table_cache.recall("k0") is None
