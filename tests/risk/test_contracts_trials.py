"""Direct contracts of the characterisation trials' summary (paper §III-D, Table II).

Each test names the behaviour it protects; a plausible one-line bug in :mod:`rdkbook.risk.trials`
fails one of them by name (``tools/mutate.py`` keeps that true).  Hand-made trial tables only.
"""

import numpy as np
import pandas as pd
import pytest

from rdkbook.risk.trials import COLUMNS, summarize_trials, validate_trials


def run_from_rest(run: int, speed: float, accel_time: float = 0.5, duration: float = 6.0, dt: float = 0.05,
                  controller: str = "slow", terrain: str = "carpet", wobble: float = 0.0) -> pd.DataFrame:
    """A run that accelerates uniformly from rest to ``speed`` in ``accel_time`` and then holds it."""
    t = np.round(np.arange(0.0, duration + dt / 2, dt), 9)
    a = speed / accel_time
    along = np.where(t < accel_time, 0.5 * a * t**2, speed * (t - accel_time / 2))
    e = wobble * np.sin(t)
    return pd.DataFrame({"run": run, "controller": controller, "terrain": terrain, "time_s": t, "x_m": along,
                         "y_m": e, "theta_rad": 0.0, "along_m": along, "cross_track_m": e,
                         "heading_error_rad": 0.0})


def test_speed_of_a_run_that_starts_from_rest_is_its_steady_speed():
    """Table II is the steady walking speed: the start from rest must not pull it down."""
    table = run_from_rest(0, 0.391)
    assert summarize_trials(table)["speeds"]["slow"]["carpet"] == pytest.approx(0.391, rel=1e-9)


def test_speed_is_averaged_over_runs_per_controller_and_terrain():
    table = pd.concat([run_from_rest(0, 0.3), run_from_rest(1, 0.5),
                       run_from_rest(0, 0.6, controller="fast"), run_from_rest(0, 0.2, terrain="rocky")],
                      ignore_index=True)
    summary = summarize_trials(table)
    assert summary["speeds"]["slow"]["carpet"] == pytest.approx(0.4, rel=1e-9)
    assert summary["speeds"]["fast"]["carpet"] == pytest.approx(0.6, rel=1e-9)
    assert summary["speeds"]["slow"]["rocky"] == pytest.approx(0.2, rel=1e-9)
    assert summary["runs"] == 1


def test_tracking_error_summary_is_rms_and_max_of_the_cross_track_error():
    table = run_from_rest(0, 0.4, wobble=0.02)
    e = table["cross_track_m"].to_numpy()
    summary = summarize_trials(table)
    assert summary["rms_cross_track"]["slow"]["carpet"] == pytest.approx(np.sqrt(np.mean(e**2)), rel=1e-12)
    assert summary["max_cross_track"]["slow"]["carpet"] == pytest.approx(np.abs(e).max(), rel=1e-12)


def test_validation_rejects_time_going_backwards_and_degrees():
    table = run_from_rest(0, 0.4)
    assert list(validate_trials(table).columns)[:len(COLUMNS)] == list(COLUMNS)
    back = table.copy()
    back.loc[5, "time_s"] = back.loc[3, "time_s"]
    with pytest.raises(ValueError, match="strictly increasing"):
        validate_trials(back)
    degrees = table.assign(heading_error_rad=10.0)
    with pytest.raises(ValueError, match="degrees"):
        validate_trials(degrees)
