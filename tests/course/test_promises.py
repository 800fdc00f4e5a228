"""Notebook 08's paragraphs count what their inputs hold (rdkbook.course.promises, rdkbook.course.prose)."""

import pandas as pd

from rdkbook.course.promises import describe_turn_rates, describe_validation
from rdkbook.course.prose import describe_corner_sides
from rdkbook.execution.validation import PlanCheck, Validation


def _check(label, promised, executed, ci, t_planned=10.0, t_executed=10.0):
    return PlanCheck("example_1", label, 1.0, 200, promised, executed, ci, t_planned, t_executed, 4.0, 1.0)


def test_describe_validation_counts_the_points_below_the_diagonal_and_beyond_chance():
    checks = (_check("(1)", 0.90, 0.50, (0.43, 0.57)),  # below, far beyond its interval: optimistic
              _check("(2)", 0.50, 0.55, (0.48, 0.62)),  # above the diagonal
              _check("(3)", 0.70, 0.68, (0.61, 0.74), t_planned=13.0))  # below, within chance; time 30 % off
    text = describe_validation(Validation(checks, turn_rate=0.21))
    assert text.startswith("Of 3 plans, 2 lie below the diagonal")
    assert "and 1 on or above it; 1 of those below is further below than chance explains (optimistic: example_1 (1))" in text
    assert "2 of 3 planned times are within 15 %" in text and "largest error 30 %" in text
    assert "above the 0.08 we hold the plans to" in text  # mean |ΔP| = (0.40 + 0.05 + 0.02) / 3


def test_describe_turn_rates_says_at_which_rate_a_promise_fails():
    def row(rate, plan, promised, executed, lo, hi):
        return {"rate": rate, "turn_rate": rate, "plan": plan, "mu": 1.0, "corners": 3, "p_predicted": promised,
                "p_executed": executed, "ci_low": lo, "ci_high": hi, "time_planned_s": 10.0, "time_executed_s": 10.5}

    study = pd.DataFrame([row(0.2, 1, 0.50, 0.52, 0.45, 0.59), row(0.2, 2, 0.90, 0.91, 0.85, 0.95),
                          row(0.6, 1, 0.50, 0.51, 0.44, 0.58), row(0.6, 2, 0.95, 0.70, 0.63, 0.76)])
    text = describe_turn_rates(study)
    assert "- **0.2 rad/s** (measured 0.200 rad/s): 2 distinct plans, 6 corners in all" in text
    assert "0 plan(s) optimistic and 0 pessimistic" in text and "1 plan(s) optimistic and 0 pessimistic" in text
    assert "the probabilities do not: at 0.6 rad/s some plans promise" in text
    held = describe_turn_rates(study[study.rate == 0.2])
    assert "probabilities hold at every rate too" in held


def test_describe_corner_sides_reads_the_spans_and_the_inside_crossings():
    index = pd.MultiIndex.from_tuples([("slow", "carpet"), ("slow", "rocky"), ("fast", "carpet"), ("fast", "rocky")],
                                      names=["controller", "terrain"])
    table = pd.DataFrame({"outside": [0.84, 0.55, 0.71, 0.63], "e_outside_m": [0.058, 0.043, 0.068, 0.062],
                          "e_inside_m": [0.0, 0.001, 0.0, 0.0], "stray_m": [0.042, 0.069, 0.037, 0.082],
                          "along_m": [0.032, 0.026, 0.030, 0.030]}, index=index)
    text = describe_corner_sides(table)
    assert text.startswith("On carpet 71–84 % of corners push the robot outwards, 6–7 cm in the median run")
    assert "on rocks 55–63 % do, and the median run crosses to the inside only for slow/rocky, by 1 mm" in text
    assert "strays a median 4–8 cm from the corner, 3 cm of it along" in text
    table["e_inside_m"] = 0.0
    assert "at least half the runs never cross to the inside" in describe_corner_sides(table)
