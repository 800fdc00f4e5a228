"""Direct contracts of the success model and the planning cost (paper §IV-B, §IV-C, eqs. 7–9).

Each test names the behaviour it protects; a plausible one-line bug in :mod:`rdkbook.risk.success`
fails one of them by name (``tools/mutate.py`` keeps that true).
"""

import math

import numpy as np
import pytest

from rdkbook.risk.success import SuccessModel, check_mu, fit_success_curve, segment_costs, trajectory_success

from oracles import synthetic_p_length

SPEEDS = {("slow", "carpet"): 0.4, ("fast", "carpet"): 0.6}
SPREAD = {("slow", "carpet"): 0.05, ("fast", "carpet"): 0.1}
MODEL = SuccessModel.synthetic(SPREAD, SPEEDS, length=1.0)
GRID = np.linspace(0.01, 0.5, 50)  # SuccessModel.synthetic's δ grid


def closed_form(controller: str, delta) -> np.ndarray:
    """P(S̃(L); δ) = 1 − exp(−(δ/σ)²) on the grid, linear in between (tests/oracles.py)."""
    return np.array([synthetic_p_length(SPREAD[(controller, "carpet")], d, GRID) for d in np.atleast_1d(delta)])


@pytest.mark.parametrize("length", [0.25, 0.5, 2.0, 3.0])
def test_eq8_probability_of_a_segment_is_p_of_L_to_the_power_l_over_L(length):
    """P(S̃(l)) = P(S̃(L))^(l/L): a longer segment is less likely to stay in its corridor."""
    delta = np.array([0.03, 0.08, 0.2, 0.125])
    p_L = closed_form("fast", delta)
    assert np.all((p_L > 0) & (p_L < 1))
    assert MODEL.p_length("fast", "carpet", delta) == pytest.approx(p_L, rel=1e-12)
    log_p = MODEL.log_p("fast", "carpet", delta, np.full(4, length))
    assert log_p == pytest.approx(length / MODEL.length * np.log(p_L), rel=1e-12)
    if length > MODEL.length:
        assert np.all(np.exp(log_p) < p_L)
    assert MODEL.log_p("fast", "carpet", delta, np.zeros(4)) == pytest.approx(np.zeros(4))


def test_eq8_uses_the_models_own_characteristic_length():
    half = SuccessModel.synthetic(SPREAD, SPEEDS, length=0.5)
    delta = np.array([0.05])
    assert half.log_p("slow", "carpet", delta, [1.0]) == pytest.approx(2 * np.log(closed_form("slow", delta)))


def test_eq9_cost_is_time_minus_mu_log_p_with_the_cheapest_controller():
    length, clearance = np.array([0.5, 0.5, 2.0]), np.array([0.03, 0.3, 0.1])
    for mu in (0.0, 1.0, 30.0):
        costs = segment_costs(MODEL, mu, length, np.zeros(3, dtype=int), clearance)
        by_controller = {c: length / SPEEDS[(c, "carpet")] - mu * length * np.log(closed_form(c, clearance))
                         for c in MODEL.controllers}
        best = np.minimum(by_controller["slow"], by_controller["fast"])
        assert costs.cost == pytest.approx(best, rel=1e-12)
        assert np.all(costs.cost >= costs.time - 1e-12)         # −μ log P ≥ 0: risk only adds
        chosen = [MODEL.controllers[i] for i in costs.controller]
        for j, c in enumerate(chosen):
            assert by_controller[c][j] == pytest.approx(best[j], rel=1e-12)
            assert costs.time[j] == pytest.approx(length[j] / SPEEDS[(c, "carpet")])
            assert costs.log_p[j] == pytest.approx(length[j] * np.log(closed_form(c, clearance[j]))[0], rel=1e-12)


def test_mu_zero_picks_the_fastest_controller_and_large_mu_the_safest_at_small_clearance():
    one = np.array([1.0])
    fast = segment_costs(MODEL, 0.0, one, np.array([0]), np.array([0.03]))
    assert MODEL.controllers[int(fast.controller[0])] == "fast" and fast.cost[0] == pytest.approx(1 / 0.6)
    safe = segment_costs(MODEL, 100.0, one, np.array([0]), np.array([0.03]))
    assert MODEL.controllers[int(safe.controller[0])] == "slow"


def test_a_segment_touching_an_obstacle_cannot_succeed():
    costs = segment_costs(MODEL, 5.0, np.array([1.0]), np.array([0]), np.array([0.0]))
    assert costs.cost[0] == math.inf and costs.log_p[0] == -math.inf
    at_zero = segment_costs(MODEL, 0.0, np.array([1.0]), np.array([0]), np.array([0.0]))
    assert at_zero.cost[0] == math.inf  # even at μ = 0


@pytest.mark.parametrize("bad", [-1.0, -1e-9, math.nan, math.inf, "x"])
def test_mu_must_be_a_finite_number_at_least_0(bad):
    with pytest.raises(ValueError, match="μ="):
        check_mu(bad)
    assert check_mu(0) == 0.0 and check_mu("2.5") == 2.5


def test_eq7_success_of_a_trajectory_is_the_product_of_its_segments():
    log_p = np.log([0.9, 0.8, 0.5])
    total, p = trajectory_success(log_p)
    assert total == pytest.approx(np.log(0.36)) and p == pytest.approx(0.36)


def test_fitted_curve_follows_the_raw_fractions_and_never_decreases():
    delta = np.array([0.01, 0.02, 0.05, 0.1, 0.2])
    n_start = np.array([10, 20, 40, 40, 40])
    n_stay = np.array([0, 5, 20, 30, 40])
    p = fit_success_curve(delta, n_start, n_stay)
    assert p[1:] == pytest.approx([0.25, 0.5, 0.75, 1.0])
    assert p[0] == pytest.approx(0.25 * 0.01 / 0.02)  # linear to 0 at δ = 0 below the first success
