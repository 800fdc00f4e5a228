"""Direct contracts of the validation verdicts (:mod:`rdkbook.execution.validation`, §V): on
constructed cases, a plan or a piece is *optimistic* exactly when its prediction lies more than 0.03
above the executed interval's top, *pessimistic* (a piece) more than 0.03 below its bottom.

Each test names the behaviour it protects; a plausible one-line bug in the module fails one of them
by name (``tools/mutate.py`` keeps that true).
"""

import math

import pytest

from rdkbook.execution.validation import Piece, PieceCheck, PlanCheck, Validation, rough_length
from rdkbook.planning.planner import Plan
from rdkbook.planning.planner import Segment as PlanSegment

CI = (0.50, 0.60)  # the executed 95 % interval of the constructed cases


def plan_check(p_predicted: float, *, label: str = "(1)", executed_time: float = 20.0) -> PlanCheck:
    return PlanCheck("example_1", label, 1.0, 200, p_predicted, 0.55, CI, 21.0, executed_time, 4.0, 1.0)


def piece_check(p_predicted: float, entered: int = 40) -> PieceCheck:
    piece = Piece(0, "straight", (0,), (0.0, 1.0), p_predicted, "slow", "carpet", 0.1, 1.0)
    return PieceCheck(piece, entered, 22, 0.55, CI)


@pytest.mark.parametrize("p_predicted, optimistic", [(0.55, False), (0.60, False), (0.625, False),
                                                      (0.64, True), (0.70, True), (0.95, True)])
def test_a_plan_is_optimistic_when_its_prediction_is_above_the_executed_interval_plus_0_03(p_predicted, optimistic):
    assert plan_check(p_predicted).optimistic is optimistic


@pytest.mark.parametrize("p_predicted, verdict", [(0.55, ""), (0.625, ""), (0.64, "optimistic"), (0.9, "optimistic"),
                                                  (0.475, ""), (0.46, "pessimistic"), (0.1, "pessimistic")])
def test_a_piece_is_optimistic_or_pessimistic_beyond_the_interval_by_more_than_0_03(p_predicted, verdict):
    assert piece_check(p_predicted).verdict == verdict
    assert piece_check(p_predicted).to_dict()["verdict"] == verdict
    assert piece_check(p_predicted, entered=0).verdict == ""  # no run reached it: no verdict


def test_the_summary_names_the_optimistic_plans_and_the_worst_errors():
    plans = (plan_check(0.58, label="(1)"), plan_check(0.70, label="(2)", executed_time=25.0),
             plan_check(0.30, label="(3)"))
    summary = Validation(plans, 0.21).summary()
    assert summary["optimistic"] == ["example_1 (2)"]
    assert summary["mean_abs_dp"] == pytest.approx((0.03 + 0.15 + 0.25) / 3)
    assert summary["max_abs_dp"] == pytest.approx(0.25)
    assert summary["max_time_error"] == pytest.approx(4 / 25)          # |21 − 25| / 25
    assert plan_check(0.5).time_error == pytest.approx(0.05)            # (21 − 20) / 20: planned longer


def test_rough_length_counts_the_walked_length_off_the_smoothest_terrain():
    def seg(terrain, length):
        return PlanSegment((0.0, 0.0, 0.0), (length, 0.0, 0.0), "slow", terrain, 0.1, length, 1.0, 1.0, 1.0)

    segments = (seg("carpet", 1.0), seg("rocky", 0.75), seg("rocky", 0.0), seg("carpet", 0.5), seg("rocky", 0.25))
    plan = Plan(True, segments, 5.0, 1.0, 5.0, 1.0, 1.0, 0, 0.0, 1.0, segments[0].start, segments[-1].end)
    assert rough_length(plan, "carpet") == pytest.approx(1.0)
    assert rough_length(plan, "rocky") == pytest.approx(1.5)
    assert math.isclose(rough_length(plan, "sand"), 2.5)
