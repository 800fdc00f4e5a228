"""P(S̃) conditioned on the localisation error (issue 25 item 4): the levels' trials, their tables and
the interpolation in log σ between them."""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np
import pytest

from rdkbook.risk.localised_success import (LOCALISATION_LEVELS, SHIPPED_LEVEL, LocalisedSuccess,
                                            interpolation_weights, level_table, level_trials,
                                            load_localised_success, main, monotone_in_sigma)
from rdkbook.risk.success import SuccessModel

SPEEDS = {("slow", "carpet"): 0.38, ("fast", "carpet"): 0.61}


def _synthetic(spread: float, speed_scale: float = 1.0) -> SuccessModel:
    return SuccessModel.synthetic({("slow", "carpet"): spread, ("fast", "carpet"): 2 * spread},
                                  {k: v * speed_scale for k, v in SPEEDS.items()})


def test_weights_are_linear_in_log_sigma_and_clamped():
    levels = (0.01, 0.04)
    lower, upper, w = interpolation_weights(levels, [0.02, 0.01, 0.04, 0.005, 0.2])
    assert list(lower) == [0, 0, 0, 0, 0] and list(upper) == [1, 1, 1, 1, 1]
    # 2 cm is halfway from 1 to 4 cm in log σ (not a third of the way, as it is in σ)
    assert w == pytest.approx([0.5, 0.0, 1.0, 0.0, 1.0])
    lower, upper, w = interpolation_weights((0.005, 0.01, 0.02, 0.05), [0.03])
    assert (int(lower[0]), int(upper[0])) == (2, 3)
    assert float(w[0]) == pytest.approx(math.log(1.5) / math.log(2.5))
    with pytest.raises(ValueError, match="positive"):
        interpolation_weights(levels, [0.0])


def test_the_model_between_two_levels_is_their_geometric_mean():
    a, b = _synthetic(0.05), _synthetic(0.2, speed_scale=0.5)
    localised = LocalisedSuccess((0.01, 0.04), (a, b))
    mid = localised.at(0.02)
    delta = a.delta
    expected = np.sqrt((1 - np.exp(-(delta / 0.05) ** 2)) * (1 - np.exp(-(delta / 0.2) ** 2)))
    assert np.allclose(mid.p[("slow", "carpet")], expected)
    assert mid.speed("fast", "carpet") == pytest.approx(0.61 * math.sqrt(0.5))
    assert np.array_equal(localised.at(0.01).p[("slow", "carpet")], a.p[("slow", "carpet")])
    assert np.array_equal(localised.at(0.5).p[("slow", "carpet")], b.p[("slow", "carpet")])
    # log P of a segment: interpolated the same way, per σ of an array
    clearance, length = np.array([0.05, 0.1]), np.array([0.7, 1.3])
    got = localised.log_p("slow", "carpet", clearance, length, np.array([0.02, 0.04]))
    want0 = 0.5 * (a.log_p("slow", "carpet", 0.05, 0.7) + b.log_p("slow", "carpet", 0.05, 0.7))
    assert got[0] == pytest.approx(float(want0))
    assert got[1] == pytest.approx(float(b.log_p("slow", "carpet", 0.1, 1.3)))


def test_level_weights_average_along_a_stretch():
    localised = LocalisedSuccess((0.01, 0.04), (_synthetic(0.05), _synthetic(0.2)))
    assert localised.level_weights([0.01, 0.04]) == pytest.approx([0.5, 0.5])
    assert localised.level_weights([0.02, 0.02, 0.04, 0.04]) == pytest.approx([0.25, 0.75])
    assert localised.level_weights(0.001) == pytest.approx([1.0, 0.0])


def test_monotone_in_sigma_pools_only_the_levels_that_rise():
    """A larger error cannot help: P rising with σ is pooled to its mean (least squares), the rest kept."""
    already = [0.99, 0.95, 0.95, 0.9, 0.7]
    assert monotone_in_sigma(already).tolist() == already
    # the generated map 2000 exit of the study: 0.5 cm level alone 0.807, the others mostly higher
    pooled = monotone_in_sigma([0.81, 0.90, 0.86, 0.88, 0.80])
    assert pooled == pytest.approx([0.8625, 0.8625, 0.8625, 0.8625, 0.80])
    assert monotone_in_sigma([0.5, 0.9, 1.0, 0.2, 0.0]) == pytest.approx([0.8, 0.8, 0.8, 0.2, 0.0])
    assert np.all(np.diff(monotone_in_sigma(np.random.default_rng(3).random(5))) <= 1e-12)


@pytest.mark.parametrize("bad", [[], [0.5, 1.2], [0.5, math.nan], [[0.5, 0.4]]])
def test_monotone_in_sigma_wants_probabilities(bad):
    with pytest.raises(ValueError, match="P by level"):
        monotone_in_sigma(bad)


def test_levels_must_increase_and_share_a_grid():
    a = _synthetic(0.05)
    with pytest.raises(ValueError, match="increasing"):
        LocalisedSuccess((0.04, 0.01), (a, a))
    with pytest.raises(ValueError, match="2 models for 3 levels"):
        LocalisedSuccess((0.01, 0.02, 0.04), (a, a))
    other = SuccessModel.synthetic({("slow", "carpet"): 0.1, ("fast", "carpet"): 0.1}, SPEEDS,
                                   delta=np.linspace(0.02, 0.5, 20))
    with pytest.raises(ValueError, match="share"):
        LocalisedSuccess((0.01, 0.02), (a, other))


def test_table_names():
    assert level_table(SHIPPED_LEVEL) == "success_laser.csv"
    assert level_table(0.005) == "success_laser_sigma5mm.csv"
    assert level_table(0.035) == "success_laser_sigma35mm.csv"
    with pytest.raises(ValueError, match="positive"):
        level_table(-0.01)


def test_every_level_draws_the_shipped_laser_trials_streams():
    """Common random numbers: at 5 cm the levels' trials are data/trials_laser.csv, run for run."""
    from rdkbook.paths import shipped
    from rdkbook.risk.trials import read_trials, write_trials

    with tempfile.TemporaryDirectory() as tmp:
        mine = read_trials(write_trials(level_trials(SHIPPED_LEVEL, 1, controllers=("slow",), terrains=("rocky",),
                                                     protocols=("steady",)), Path(tmp) / "t.csv"))
        other = read_trials(write_trials(level_trials(0.01, 1, controllers=("slow",), terrains=("rocky",),
                                                      protocols=("steady",)), Path(tmp) / "u.csv"))
    ship = read_trials(shipped("trials_laser.csv"))
    ship = ship[(ship.protocol == "steady") & (ship.controller == "slow") & (ship.terrain == "rocky")
                & (ship.run == 0)].reset_index(drop=True)
    assert len(mine) == len(ship) > 10
    assert np.array_equal(mine.to_numpy(), ship.to_numpy())
    n = min(len(other), len(mine))
    assert not np.allclose(other["cross_track_m"][:n], mine["cross_track_m"][:n])   # another error, another run


def test_the_shipped_levels_lose_safety_as_the_error_grows():
    """The slow controller's tables, at clearances where they are not yet 1: more error, less P
    (steady sections; a test of the regenerated data, and of which file stands for which level).  The
    fast controller's own sway dominates its error: its tables hardly depend on the level."""
    localised = load_localised_success()
    assert localised.levels == LOCALISATION_LEVELS
    for t, delta in (("carpet", 0.04), ("rocky", 0.08)):
        p = [float(m.p_length("slow", t, delta)) for m in localised.models]
        assert p[0] > p[-1] + 0.15, (t, p)
        assert all(x >= y for x, y in zip(p, p[1:])), (t, p)


def test_missing_table_names_the_command(tmp_path):
    with pytest.raises(FileNotFoundError, match="python -m rdkbook.risk.localised_success"):
        load_localised_success(folder=tmp_path)


@pytest.mark.parametrize("argv, word", [(["--jobs", "0"], "--jobs 0"), (["--out", "/no/such/folder"], "/no/such"),
                                        (["--bogus"], "--bogus"), ([], "--ship"), (["--ship", "--out", "."], "--ship")])
def test_bad_arguments_exit_2_with_one_line(argv, word, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and word in err and "Traceback" not in err
