"""Chapter 09's tables (rdkbook.course.report): what a constructed validation's pieces give."""

from __future__ import annotations

from rdkbook.course.report import misses_by_kind, worst_pieces
from rdkbook.execution.generalisation import MapCheck, MapValidation
from rdkbook.execution.validation import Piece, PieceCheck, PlanCheck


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
