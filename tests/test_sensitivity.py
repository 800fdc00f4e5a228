"""rdkbook.sensitivity: the turn-rate study prints the same numbers computed or cached."""

from __future__ import annotations

import pandas as pd

from rdkbook.sensitivity import turn_rate_study


def test_turn_rate_study_is_the_same_table_computed_written_and_read_back(tmp_path):
    """A stale cache makes notebook 08 recompute the study in memory; its table must be the one the
    cache would have given (6 significant digits, the same types), or the notebook's committed output
    differs in its last digits."""
    path = tmp_path / "sensitivity.csv"
    kwargs = dict(rates=(0.6,), runs=2, trial_runs=2, path=path, jobs=1)
    computed = turn_rate_study(**kwargs)
    assert not path.exists()                                  # without write=True nothing is written
    written = turn_rate_study(**kwargs, fresh=True, write=True)
    cached = turn_rate_study(**kwargs)
    pd.testing.assert_frame_equal(computed, written, check_exact=True)
    pd.testing.assert_frame_equal(cached, written, check_exact=True)
    assert set(computed["rate"]) == {0.6} and computed["runs"].eq(2).all()
    assert computed["p_predicted"].between(0, 1).all() and computed["plan"].tolist() == list(range(1, len(computed) + 1))
