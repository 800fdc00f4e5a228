"""Chapter 09's tables (rdkbook.course.report): what a constructed validation's pieces give."""

from __future__ import annotations

import math

from rdkbook.course.report import (Dominated, describe_dominated, describe_log_error, dominated_plans, misses_by_kind,
                                   worst_pieces)
from rdkbook.execution.generalisation import MapCheck, MapValidation
from rdkbook.execution.validation import Piece, PieceCheck, PlanCheck
from rdkbook.planning.planner import Plan


def _check(kind: str, promised: float, entered: int, passed: int, ci: tuple[float, float]) -> PieceCheck:
    piece = Piece(0, kind, (0,), (0.0, 1.0), promised, "fast", "carpet", 0.1, 1.0)
    return PieceCheck(piece, entered, passed, passed / entered if entered else float("nan"), ci)


def _validation(*pieces: PieceCheck) -> MapValidation:
    plan = PlanCheck("m", "(1)", 0.0, 100, 0.5, 0.5, (0.4, 0.6), 10.0, 10.0, 3.0, 0.0, tuple(pieces))
    return MapValidation((MapCheck("m", 1, (plan,)),), "measured")


def test_only_misses_beyond_chance_and_reached_by_enough_runs_are_worst():
    held = _check("straight", 0.90, 100, 88, (0.80, 0.94))           # inside its interval
    optimistic = _check("turn", 1.00, 100, 46, (0.36, 0.56))         # 0.44 above the top
    pessimistic = _check("exit", 0.50, 40, 39, (0.87, 1.00))         # 0.37 below the bottom
    few = _check("exit", 0.10, 4, 4, (0.40, 1.00))                   # a larger miss, but 4 runs
    table = worst_pieces(_validation(held, optimistic, pessimistic, few), 10)
    assert list(table["kind"]) == ["turn", "exit"] and list(table["verdict"]) == ["optimistic", "pessimistic"]
    assert table["|ΔP|"].iloc[0] > table["|ΔP|"].iloc[1]
    assert len(worst_pieces(_validation(held, optimistic, pessimistic, few), 10, min_runs=1)) == 3


def test_misses_are_counted_by_kind_and_verdict():
    v = _validation(_check("straight", 0.90, 100, 88, (0.80, 0.94)), _check("turn", 1.00, 100, 46, (0.36, 0.56)),
                    _check("turn", 0.95, 50, 48, (0.86, 0.99)), _check("exit", 0.50, 40, 39, (0.87, 1.00)),
                    _check("exit", 0.10, 4, 4, (0.40, 1.00)))
    counts = misses_by_kind(v)
    assert list(counts.columns) == ["held", "optimistic", "pessimistic"]
    assert counts.loc["turn"].tolist() == [1, 1, 0]
    assert counts.loc["exit"].tolist() == [0, 0, 1]  # the 4-run exit is not counted
    assert counts.loc["straight"].tolist() == [1, 0, 0]


# ------------------------------------------------------------------ the mean log error, in words
def _plan_check(example: str, label: str, promised: float, passed: int, runs: int = 100) -> PlanCheck:
    return PlanCheck(example, label, 0.0, runs, promised, passed / runs, (0.0, 1.0), 10.0, 10.0, 3.0, 0.0)


def _maps(*plans: PlanCheck, model: str = "measured") -> MapValidation:
    return MapValidation((MapCheck("m", 1, tuple(plans)),), model)


def test_the_log_error_paragraph_names_the_quiet_miss_and_the_never_plans():
    # 0.01 promised, 10/100 executed: |ΔP| 0.09 but log10(0.01) against log10(10.5/101): 1.02 decades
    quiet = _plan_check("a", "(1)", 0.01, 10)
    loud = _plan_check("a", "(2)", 0.5, 90)           # |ΔP| 0.4: beyond the 0.2 target, not the example
    never = _plan_check("b", "(1)", 0.0, 5)           # counted at 1e-12 against 5.5/101: 10.74 decades
    text = describe_log_error({"measured": _maps(quiet, loud, never), "paper": _maps(loud, model="paper")})
    assert "the measured model's plan (1) of a promised 0.010 and succeeded in 10 of 100 runs: |ΔP| = 0.09" in text
    assert "1.02 decades, a factor of 10.4" in text
    assert "1 of the measured model's 3 plans promises less than 0.001 (b (1)) and succeeded in 5 of 100 runs, " \
           "10.7 decades off" in text
    mean_all = (quiet.log_error + loud.log_error + never.log_error) / 3
    mean_rest = (quiet.log_error + loud.log_error) / 2
    assert f"is {mean_rest:.3f} instead of {mean_all:.3f}" in text and mean_all > 3 * mean_rest
    assert f"No plan of the paper's model promises less than 0.001; its mean log error is {loud.log_error:.3f}" in text


# ------------------------------------------------------------------------- dominated plans
def _plan(mu: float, time: float, promised: float, searched: float) -> Plan:
    return Plan(True, (), time, promised, time - mu * math.log(searched) if searched > 0 else math.inf, 1.0, 1.0, 0,
                0.0, mu, (0.0, 0.0, 0.0), (1.0, 0.0, 0.0), p_search=searched)


def test_a_mu_zero_plan_tied_on_time_is_dominated_by_the_tie_and_the_cost_shows_the_break():
    tied, safer, slow = _plan(0.0, 11.0, 0.6, 0.06), _plan(1.0, 11.0, 0.8, 0.9), _plan(30.0, 12.0, 1.0, 1.0)
    found = dominated_plans([tied, safer, slow], ["(1)", "(2)", "(3)"])
    assert found == [Dominated("(1)", "(2)", "tie")]
    text = describe_dominated([tied, safer, slow], ["(1)", "(2)", "(3)"])
    assert "Plan (1) (μ = 0) is dominated by (2) (μ = 1)" in text and "the same time" in text
    # at μ = 1 the search would charge (1) 11 − ln 0.06 = 13.81 and (2) 11 − ln 0.9 = 11.11
    assert "at μ = 1 the search charges (1) 13.81 and (2) 11.11" in text


def test_a_slower_plan_the_search_priced_safer_is_dominated_by_pricing():
    fast, slow = _plan(1.0, 13.0, 0.98, 0.7), _plan(300.0, 18.0, 0.88, 1.0)
    assert dominated_plans([fast, slow], ["(1)", "(2)"]) == [Dominated("(2)", "(1)", "pricing")]
    assert "reverses the order" in describe_dominated([fast, slow], ["(1)", "(2)"])
    # the search priced (2) less safe and it is slower: the search's own cost prefers (1) at μ = 300
    odd = _plan(300.0, 18.0, 0.88, 0.6)
    assert dominated_plans([fast, odd], ["(1)", "(2)"]) == [Dominated("(2)", "(1)", "search")]


def test_plans_that_trade_time_for_promise_are_not_dominated():
    plans = [_plan(0.0, 10.0, 0.5, 0.4), _plan(1.0, 11.0, 0.7, 0.6), _plan(10.0, 11.0 * (1 + 1e-12), 0.7, 0.6)]
    assert dominated_plans(plans, ["(1)", "(2)", "(3)"]) == []   # equal P is not more
    assert describe_dominated(plans, ["(1)", "(2)", "(3)"]).startswith("No plan of this map is dominated")


def test_the_generalisation_paragraph_says_which_spearman_misses_the_runs_could_not_show():
    """Two maps below 0.9: one whose four plans executed 0.89–0.97 (no model could be measured at 0.9
    with 100 runs each), one whose plans were ranked backwards though far apart (a real miss)."""
    from rdkbook.course.report import describe_generalisation
    from rdkbook.risk.success import clopper_pearson

    def plan(label, p, k):
        lo, hi = clopper_pearson(k, 100)
        return PlanCheck("m", label, 0.0, 100, p, k / 100, (float(lo), float(hi)), 10.0, 10.0, 1.0, 0.0)

    noisy = MapCheck("generated_6", 6, tuple(plan(f"({i})", p, k) for i, (p, k) in
                                             enumerate([(0.8, 96), (0.9, 97), (0.95, 92), (0.99, 89)], 1)))
    backwards = MapCheck("generated_7", 7, tuple(plan(f"({i})", p, k) for i, (p, k) in
                                                 enumerate([(0.9, 10), (0.7, 30), (0.5, 50), (0.3, 70)], 1)))
    spread = MapCheck("generated_8", 8, tuple(plan(f"({i})", p, k) for i, (p, k) in
                                              enumerate([(0.1, 10), (0.3, 30), (0.5, 50)], 1)))
    text = describe_generalisation(MapValidation((noisy, backwards), "measured"),
                                   MapValidation((spread,), "paper"))
    assert "2 of those maps rank below 0.90; on 1 of them not even a model" in text
    assert "sampling noise" not in describe_generalisation(MapValidation((spread,), "measured"),
                                                           MapValidation((spread,), "paper"))
