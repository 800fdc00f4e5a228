"""rdkbook.execution.sensitivity: the turn-rate study prints the same numbers computed or cached."""

from __future__ import annotations

import io

import pandas as pd

from rdkbook.execution.sensitivity import turn_rate_study


def test_turn_rate_study_computed_in_memory_is_the_table_the_cache_holds(tmp_path):
    """A stale cache makes notebook 08 recompute the study in memory; its table must be the one the
    cache would hold (6 significant digits, the same types), or the notebook's committed output
    differs in its last digits.  Written once, the cache must also be what it reads back."""
    path = tmp_path / "sensitivity.csv"
    kwargs = dict(rates=(0.6,), runs=2, trial_runs=2, path=path, jobs=1)
    computed = turn_rate_study(**kwargs)
    assert not path.exists()                                  # without write=True nothing is written
    buffer = io.StringIO()
    computed.to_csv(buffer, index=False, float_format="%.6g")
    buffer.seek(0)
    pd.testing.assert_frame_equal(computed, pd.read_csv(buffer, dtype={"study_key": str}), check_exact=True)
    assert set(computed["rate"]) == {0.6} and computed["runs"].eq(2).all()
    assert computed["p_predicted"].between(0, 1).all() and computed["plan"].tolist() == list(range(1, len(computed) + 1))
    # a cache with this key is read, not recomputed: the same table
    computed.to_csv(path, index=False, float_format="%.6g")
    pd.testing.assert_frame_equal(turn_rate_study(**kwargs), computed, check_exact=True)
