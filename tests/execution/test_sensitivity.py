"""rdkbook.execution.sensitivity: the turn-rate study re-measures what the turn-in-place rate touches
(§III-C, §IV-C) and prints the same numbers computed or cached.

One small study (the 0.6 rad/s gait, 2 trial runs and 2 executions per plan, a few seconds) is
computed once for the module."""

from __future__ import annotations

import io

import numpy as np
import pandas as pd
import pytest

from rdkbook.execution.sensitivity import turn_rate_study

KWARGS = dict(rates=(0.6,), runs=2, trial_runs=2, jobs=1)
#: The 95 % Clopper–Pearson interval of k successes in 2 runs (Clopper & Pearson's tables).
CP_2 = {0: (0.0, 0.841886), 1: (0.012579, 0.987421), 2: (0.158114, 1.0)}


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    path = tmp_path_factory.mktemp("sensitivity") / "sensitivity.csv"
    table = turn_rate_study(**KWARGS, path=path)
    assert not path.exists()                                  # without write=True nothing is written
    return table, path


def test_the_study_measures_the_faster_gait_and_plans_and_executes_with_it(study):
    """At the 0.6 rad/s gait: the measured ω is about 0.6 rad/s; the plans are charged that ω and the
    executions turn with that gait, so the planned times of the plans that succeeded are within 10 %
    of the executed ones (at Table I's 0.21 rad/s a 45° corner takes 1.7 s longer)."""
    table, _ = study
    assert table["turn_rate"].nunique() == 1 and table["turn_rate"].iloc[0] == pytest.approx(0.6, rel=0.05)
    assert table["plan"].tolist() == list(range(1, len(table) + 1)) and len(table) >= 3
    assert (table["corners"] >= 2).all()
    done = table.dropna(subset=["time_executed_s"])
    assert len(done) >= 2
    error = (done["time_planned_s"] - done["time_executed_s"]).abs() / done["time_executed_s"]
    assert (error <= 0.10).all(), done[["plan", "time_planned_s", "time_executed_s"]]


def test_each_row_counts_its_executions_with_their_clopper_pearson_interval(study):
    table, _ = study
    assert table["runs"].eq(2).all() and table["rate"].eq(0.6).all()
    assert table["p_predicted"].between(0, 1).all() and table["mu"].is_monotonic_increasing
    for _, row in table.iterrows():
        k = round(row["p_executed"] * 2)
        assert row["p_executed"] == k / 2
        assert (row["ci_low"], row["ci_high"]) == pytest.approx(CP_2[k], abs=1e-6)


def test_turn_rate_study_computed_in_memory_is_the_table_the_cache_holds(study):
    """A stale cache makes notebook 08 recompute the study in memory; its table must be the one the
    cache would hold (6 significant digits, the same types), or the notebook's committed output
    differs in its last digits.  Written once, the cache must also be what it reads back."""
    computed, path = study
    buffer = io.StringIO()
    computed.to_csv(buffer, index=False, float_format="%.6g")
    buffer.seek(0)
    pd.testing.assert_frame_equal(computed, pd.read_csv(buffer, dtype={"study_key": str}), check_exact=True)
    # a cache with this key is read, not recomputed: the same table
    computed.to_csv(path, index=False, float_format="%.6g")
    pd.testing.assert_frame_equal(turn_rate_study(**KWARGS, path=path), computed, check_exact=True)


def test_a_cache_with_another_key_is_recomputed_not_read(study):
    """The key covers the study's sizes: a table cached for other sizes, or changed by hand under
    another key, is never returned.  The table's key is the fingerprint of its own sizes, and each
    size changes it (read from the key itself rather than from a second study for other sizes: a
    study is the costly part, and the forged table below already shows that another key is
    recomputed, not read)."""
    from rdkbook.execution.sensitivity import _fingerprint

    computed, path = study
    key = computed["study_key"].iloc[0]
    assert (computed["study_key"] == key).all() and key == _fingerprint((0.6,), 2, 0, 2)
    others = [_fingerprint((0.6,), 1, 0, 2), _fingerprint((0.6,), 2, 1, 2), _fingerprint((0.6,), 2, 0, 1),
              _fingerprint((0.2,), 2, 0, 2), _fingerprint((0.2, 0.6), 2, 0, 2)]
    assert key not in others and len(set(others)) == len(others)
    forged = computed.assign(p_executed=np.where(computed["p_executed"] > 0.5, 0.0, 1.0), study_key="0" * 16)
    forged.to_csv(path, index=False, float_format="%.6g")
    pd.testing.assert_frame_equal(turn_rate_study(**KWARGS, path=path), computed, check_exact=True)
    path.unlink()


def test_the_study_s_key_follows_what_its_plans_promise(monkeypatch):
    """The table keeps each plan's promised P, so how plans are priced keys it: another promise, another
    key (a stale table is recomputed, not read)."""
    from rdkbook.execution import sensitivity
    from rdkbook.planning import fingerprint

    base = sensitivity._fingerprint((0.2,), 100, 0, 38)
    monkeypatch.setattr(fingerprint, "promise_fingerprint", lambda model=None: "another promise")
    assert sensitivity._fingerprint((0.2,), 100, 0, 38) != base
