"""Do plans keep their promises?  Predicted against executed success and time (§IV-B, §IV-C, §V).

A plan *says* how likely it is to succeed (eq. 7, ``∏ P(S̃_i)``) and how long it takes (``Σ t_i``,
corners included).  :func:`validate` executes every distinct plan of Example 1 (Fig. 7) and the
high-, medium- and low-risk plans of Example 3 (Fig. 9) on the simulator (cached studies,
:func:`rdkbook.execution.results.execution_study`) and sets each promise beside what execution gave:

- ``p_executed`` with its 95 % Clopper–Pearson interval; a plan is **optimistic** when its
  prediction lies above the interval's top (plus 0.03);
- ``time_executed_s``, the mean time of the successful runs, against ``time_planned_s``.

A plan's P is a product (eq. 7), so it can be right while its factors are wrong: every plan is also
checked **piece by piece** (:func:`plan_pieces`, :func:`piece_checks`).  Each corner's turn (arriving
and turning in place, the turn table), its exit (the post-corner table) and each straight stretch
(the steady table) is held to its own promise: of the runs that reached it, the fraction that passed it.
An execution records the line it failed on and where it touched
(:attr:`rdkbook.execution.execute.Execution.lines_completed`, ``end_pose``), which places the failure.

``rdkbook validate`` prints the same object (:func:`validation_json`); ``--pieces`` the pieces too.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..risk.success import MAX_HEADING_ERROR

__all__ = ["PlanCheck", "PieceCheck", "Piece", "PIECE_KINDS", "AT_RISK_P", "plan_pieces", "failed_piece", "TURN_REACH", "piece_checks",
           "sideways_clearance", "clearance_along", "plan_checks", "summarise_checks", "Validation", "validate",
           "turn_rate_verdicts", "validation_json", "json_safe", "rough_length", "TARGETS"]

#: What a model's promises are held to: the allowance over the executed interval's top before a
#: promise counts as optimistic, the mean and the largest ``|ΔP|``, the largest relative time error and
#: the smallest rank correlation of predicted and executed P on a map with three plans or more.
TARGETS = {"optimism": 0.03, "mean_abs_dp": 0.08, "max_abs_dp": 0.20, "time_rel": 0.15, "spearman": 0.9}


def rough_length(plan, smoothest: str) -> float:
    """Planned length [m] on terrain other than ``smoothest`` (the map's smoothest terrain)."""
    return float(sum(s.length for s in plan.segments if s.length > 0 and s.terrain != smoothest))


# ---------------------------------------------------------------------- promises piece by piece
#: The kinds of piece: arriving at a corner and turning in place there, the exit after a corner,
#: and the rest of a line.
PIECE_KINDS: tuple[str, ...] = ("turn", "exit", "straight")
#: A piece is *at risk* when it promised less than this or lost a run (:meth:`Validation.pieces_frame`).
AT_RISK_P = 0.999


def _along(line, x: float, y: float) -> float:
    """How far along ``line`` (a :class:`rdkbook.robot.controller.Segment`) the point ``(x, y)`` projects [m]."""
    (x0, y0), (x1, y1) = line.start, line.end
    length = math.hypot(x1 - x0, y1 - y0)
    return ((x - x0) * (x1 - x0) + (y - y0) * (y1 - y0)) / length if length > 0 else 0.0


@dataclass(frozen=True)
class Piece:
    """A stretch of a plan whose promise can be checked on its own.

    Each executed line (:func:`rdkbook.execution.execute.plan_lines`) is one to three pieces.  A line that
    starts at a corner begins with its **turn** — arriving at the corner and turning in place there,
    which the planner charges its time and its risk (the turn table,
    :meth:`rdkbook.risk.success.SuccessModel.turn_log_p`) — and its **exit**, the segment after
    the turn, priced with the post-corner table; the rest of the line is one **straight** piece
    (the steady table, eq. 7 over its segments).  A line that does not start at a corner (the first,
    unless the plan starts by turning; or one that only changes controller) is one straight piece.

    Attributes
    ----------
    line : int
        The executed line it lies on (from 0).
    kind : str
        One of :data:`PIECE_KINDS`.
    segments : tuple of int
        Indices into ``plan.segments``.
    along : (float, float)
        Its stretch along the line [m] from the line's start (a turn: up to 0).
    p_predicted : float
        ``∏ P(S̃_i)`` over its segments.
    controller, terrain : str
        The controller (a turn: the turn-in-place gait's name), and the roughest terrain of its segments.
    clearance_m, length_m : float
        The smallest clearance δ of its segments and its walked length (a turn: 0).
    inside_m, outside_m : float
        An exit's smallest **sideways** clearance [m] on the inside and on the outside of its turn
        (:func:`sideways_clearance`; NaN for other pieces, for a corner the plan starts with, or when no
        configuration space was given).
        A corner pushes the robot to the outside (:func:`rdkbook.course.analysis.corner_side`), while the
        planner's ``δ`` is the nearest collision in any direction and on either side.
    """

    line: int
    kind: str
    segments: tuple[int, ...]
    along: tuple[float, float]
    p_predicted: float
    controller: str
    terrain: str
    clearance_m: float
    length_m: float
    inside_m: float = math.nan
    outside_m: float = math.nan


def plan_pieces(plan, terrains=None, cspace=None) -> tuple[Piece, ...]:
    """The turn, exit and straight pieces of a plan, in the order the robot meets them (see :class:`Piece`).

    ``terrains``: the map's terrains, smoothest first (to name the roughest of a piece); default the
    order in which the plan's segments name them.  ``cspace``: the configuration space the plan was
    made on (:func:`rdkbook.planning.lattice.configuration_space`); with it, each exit gets its sideways
    clearances on the inside and the outside of its turn (:attr:`Piece.inside_m`, :attr:`Piece.outside_m`).
    """
    from ..planning.lines import plan_lines

    out: list[Piece] = []
    lines = plan_lines(plan)
    for j, (line, members) in enumerate(lines):
        first_walk = next((n for n, i in enumerate(members) if plan.segments[i].length > 0), None)
        if first_walk is None:  # plan_lines attaches turns in place to a walked segment
            continue
        groups = []
        rest = list(members)
        if first_walk > 0:  # the line starts at a corner: its turn, then the exit
            exit_index = members[first_walk]
            groups.append(("turn", tuple(members[:first_walk]), -math.inf, 0.0))
            end = plan.segments[exit_index].end
            groups.append(("exit", (exit_index,), 0.0, _along(line, end[0], end[1])))
            rest = list(members[first_walk + 1:])
        if any(plan.segments[i].length > 0 for i in rest):
            a0 = groups[-1][3] if groups else -math.inf
            groups.append(("straight", tuple(rest), a0, math.inf))
        elif rest:  # only turns in place left (at the plan's end, never executed): with the last piece
            kind, idx, a0, a1 = groups[-1]
            groups[-1] = (kind, idx + tuple(rest), a0, a1)
        for kind, idx, a0, a1 in groups:
            segs = [plan.segments[i] for i in idx]
            moving = [s for s in segs if s.length > 0] or segs
            names = [s.terrain for s in moving]
            order = list(terrains) if terrains is not None else list(dict.fromkeys(names))
            sides = (math.nan, math.nan)
            if kind == "exit" and cspace is not None and j > 0:
                sides = _exit_sides(cspace, plan.segments[idx[0]], lines[j - 1][0].heading, line.heading)
            out.append(Piece(j, kind, idx, (a0, a1), float(math.prod(s.p for s in segs)), moving[0].controller,
                             max(names, key=order.index), float(min(s.clearance for s in moving)),
                             float(sum(s.length for s in segs)), *sides))
    return tuple(out)


def sideways_clearance(cspace, x: float, y: float, heading: float, side: int, reach: float = 0.6,
                       step: float = 0.005) -> float:
    """How far [m] the robot at ``(x, y)`` and the lattice heading nearest ``heading`` can be pushed
    sideways — to its left (``side = 1``) or right (``side = −1``), perpendicular to the heading —
    before it collides (or leaves the map): the corridor's half-width on that side, the quantity
    ``e′`` is compared with (§IV-B).  Scanned in ``step`` increments up to ``reach``:
    the first push ``t`` (of ``0, step, 2 step, …``) that leaves the map or collides, every push at once
    with numpy, the cells as :meth:`rdkbook.planning.maps.Map.cell` finds them (``tests/oracles.py``
    scans one push after the other; a test compares the two).
    """
    from ..planning.lattice import HEADING_ANGLES, nearest_heading

    if side not in (1, -1):
        raise ValueError(f"side={side!r} must be 1 (left) or -1 (right)")
    k = nearest_heading(heading)
    theta = float(HEADING_ANGLES[k])
    nx, ny = -math.sin(theta) * side, math.cos(theta) * side
    m = cspace.map
    t = np.arange(0.0, reach, step)
    px, py = x + t * nx, y + t * ny
    blocked = ~((0 <= px) & (px < m.width) & (0 <= py) & (py < m.height))
    on = ~blocked
    rows = np.minimum(np.floor(py[on] / m.resolution + 1e-9).astype(np.intp), m.shape[0] - 1)
    cols = np.minimum(np.floor(px[on] / m.resolution + 1e-9).astype(np.intp), m.shape[1] - 1)
    blocked[on] = cspace.collision[k, rows, cols]
    first = int(np.argmax(blocked)) if blocked.size else 0
    return float(t[first]) if blocked.size and blocked[first] else float(reach)


def _points_along(segment, samples: int) -> list[tuple[float, float]]:
    """``samples`` evenly spaced points from a plan segment's start to its end."""
    (x0, y0), (x1, y1) = segment.start[:2], segment.end[:2]
    return [(x0 + t * (x1 - x0), y0 + t * (y1 - y0)) for t in np.linspace(0.0, 1.0, samples)]


def _exit_sides(cspace, segment, arriving: float, leaving: float, samples: int = 11) -> tuple[float, float]:
    """``(inside, outside)``: an exit segment's smallest sideways clearance on each side of its turn.
    The outside is the side the robot arrives from (left when it turns right)."""
    outside = 1 if math.remainder(arriving - leaving, 2 * math.pi) > 0 else -1
    points = _points_along(segment, samples)
    return (min(sideways_clearance(cspace, x, y, leaving, -outside) for x, y in points),
            min(sideways_clearance(cspace, x, y, leaving, outside) for x, y in points))


def clearance_along(cspace, segment, samples: int = 11) -> np.ndarray:
    """The clearance δ [m] (:attr:`rdkbook.planning.lattice.ConfigurationSpace.clearance`, at the segment's
    heading) at ``samples`` evenly spaced points from a plan segment's start to its end: where along
    an exit or a straight its smallest clearance lies."""
    from ..planning.lattice import nearest_heading

    k = nearest_heading(segment.end[2])
    cells = [cspace.map.cell(x, y) for x, y in _points_along(segment, samples)]
    return np.array([float(cspace.clearance[k, row, col]) for row, col in cells])


@dataclass(frozen=True)
class PieceCheck:
    """A piece's promise and what execution gave: of the runs that reached it, how many passed it."""

    piece: Piece
    entered: int
    passed: int
    p_executed: float
    p_executed_ci: tuple[float, float]

    @property
    def verdict(self) -> str:
        """``"optimistic"`` / ``"pessimistic"`` when the piece's P lies above / below the executed
        interval by more than the plans' allowance (:data:`TARGETS` ``"optimism"``), else ``""``
        (also when no run reached it)."""
        if not self.entered:
            return ""
        allowance = TARGETS["optimism"]
        if self.piece.p_predicted > self.p_executed_ci[1] + allowance:
            return "optimistic"
        if self.piece.p_predicted < self.p_executed_ci[0] - allowance:
            return "pessimistic"
        return ""

    def to_dict(self) -> dict:
        p = self.piece
        return {"line": p.line, "kind": p.kind, "segments": list(p.segments), "controller": p.controller,
                "terrain": p.terrain, "clearance_m": p.clearance_m, "inside_m": p.inside_m,
                "outside_m": p.outside_m, "length_m": p.length_m, "p_predicted": p.p_predicted,
                "entered": self.entered, "passed": self.passed, "p_executed": self.p_executed, "p_executed_ci": list(self.p_executed_ci), "verdict": self.verdict}


#: How far [m] along its new line the centre of a robot turning in place gets: 99 % of the corner
#: runs' turns end within it (0.15 m in the ground-truth trials, 0.18 m in the laser-localised ones;
#: pinned by a test on the shipped turn paths).  A run that touched farther along had walked off.
TURN_REACH = 0.2


def failed_piece(pieces, lines, row, max_heading_error: float = MAX_HEADING_ERROR,
                 turn_reach: float = TURN_REACH) -> int | None:
    """Index into ``pieces`` where an execution (a row of an execution table) failed; None if it
    succeeded.

    The line is the row's ``lines_completed``, the piece where on that line the run ended: a run
    that ended before the start of a line that starts at a corner, or within ``turn_reach`` of it
    still heading more than ``θ_max`` away from it, failed in the **turn** (arriving at the corner
    or turning in place; a touch on the last half cycle of the line before counts that line as
    passed, and the robot is then at the corner too); otherwise the exit or straight piece whose
    stretch holds the position along the line (a robot that walked off swings by more than
    ``θ_max`` in its exit, as the promise's replayed transients do).
    """
    if bool(row["success"]):
        return None
    j = int(row["lines_completed"])
    on_line = [q for q, p in enumerate(pieces) if p.line == j]
    if not on_line:  # passed every line, touching on the very last half cycle: the last piece
        return len(pieces) - 1
    a = _along(lines[j], row["end_x_m"], row["end_y_m"])
    if pieces[on_line[0]].kind == "turn":
        off = abs(math.remainder(row["end_theta_rad"] - lines[j].heading, 2 * math.pi))
        if a <= 0 or (off > max_heading_error and a <= turn_reach):
            return on_line[0]
    for q in on_line:
        if pieces[q].kind != "turn" and a <= pieces[q].along[1]:
            return q
    return on_line[-1]


def piece_checks(plan, executions, terrains=None, confidence: float = 0.95, cspace=None) -> tuple[PieceCheck, ...]:
    """Each piece of ``plan`` (:func:`plan_pieces`, with ``cspace`` for the exits' sideways
    clearances) against the executions of it: ``executions`` is its rows of an execution table
    (:func:`rdkbook.execution.results.execution_study`, with ``lines_completed`` and the end pose)."""
    from ..planning.lines import plan_segments
    from ..risk.success import clopper_pearson

    missing = {"success", "lines_completed", "end_x_m", "end_y_m", "end_theta_rad"} - set(executions.columns)
    if missing:
        raise ValueError(f"the execution table has no column(s) {', '.join(sorted(missing))}")
    pieces = plan_pieces(plan, terrains, cspace)
    lines = plan_segments(plan)
    failed = [failed_piece(pieces, lines, row) for _, row in executions.iterrows()]
    out = []
    for q, piece in enumerate(pieces):
        entered = sum(f is None or f >= q for f in failed)
        passed = sum(f is None or f > q for f in failed)
        low, high = clopper_pearson(passed, entered, confidence) if entered else (0.0, 1.0)
        out.append(PieceCheck(piece, entered, passed, passed / entered if entered else math.nan,
                              (float(low), float(high))))
    return tuple(out)


@dataclass(frozen=True)
class PlanCheck:
    """One plan's promise and what execution gave; ``lost_runs``: in how many of its ``runs`` the
    laser localiser lost the robot (:attr:`rdkbook.execution.execute.Execution.lost`), None when the
    executions had no localiser (the Gaussian error, or the truth)."""

    example: str
    label: str
    mu: float
    runs: int
    p_predicted: float
    p_executed: float
    p_executed_ci: tuple[float, float]
    time_planned_s: float
    time_executed_s: float
    length_m: float
    rough_length_m: float
    pieces: tuple[PieceCheck, ...] = ()
    risk: str = ""
    lost_runs: int | None = None

    @property
    def optimistic(self) -> bool:
        """The prediction lies above the executed interval's top by more than the allowance."""
        return self.p_predicted > self.p_executed_ci[1] + TARGETS["optimism"]

    @property
    def pessimistic(self) -> bool:
        """The prediction lies below the executed interval's bottom by more than the allowance."""
        return self.p_predicted < self.p_executed_ci[0] - TARGETS["optimism"]

    @property
    def log_error(self) -> float:
        """``|log10 P_predicted − log10 P_executed|`` [decades], the executed P as ``(k + ½)/(n + 1)`` so
        that none is 0: on small P a difference of 0.14 can be a factor of 70."""
        k = self.p_executed * self.runs
        return abs(math.log10(max(self.p_predicted, 1e-12)) - math.log10((k + 0.5) / (self.runs + 1)))

    @property
    def time_error(self) -> float:
        """``(planned − executed) / executed`` (NaN when no run succeeded)."""
        return (self.time_planned_s - self.time_executed_s) / self.time_executed_s

    def to_dict(self) -> dict:
        return {"example": self.example, "label": self.label, "risk": self.risk, "mu": self.mu, "runs": self.runs,
                "p_predicted": self.p_predicted, "p_executed": self.p_executed,
                "p_executed_ci": list(self.p_executed_ci), "time_planned_s": self.time_planned_s,
                "time_executed_s": self.time_executed_s, "length_m": self.length_m,
                "rough_length_m": self.rough_length_m, "optimistic": self.optimistic,
                "pessimistic": self.pessimistic, "log_error": self.log_error, "lost_runs": self.lost_runs,
                "pieces": [p.to_dict() for p in self.pieces]}


def summarise_checks(checks) -> dict:
    """Plans against :data:`TARGETS`: which were optimistic or pessimistic, the mean and largest
    ``|ΔP|`` and log error, the largest time error; the at-risk pieces (:data:`AT_RISK_P`) held to
    the same measures; and when plans were executed with the laser localiser, in how many of their
    runs it lost the robot (``lost_runs`` of ``localised_runs``, ``lost_fraction``; keys absent
    without the laser)."""
    checks = list(checks)
    dp = [abs(c.p_predicted - c.p_executed) for c in checks]
    pieces = [q for c in checks for q in c.pieces if q.entered
              and (q.piece.p_predicted < AT_RISK_P or q.passed < q.entered)]
    piece_dp = [abs(q.piece.p_predicted - q.p_executed) for q in pieces]
    times = [abs(c.time_error) for c in checks if math.isfinite(c.time_error)]
    name = lambda c: f"{c.example} {c.label}"  # noqa: E731
    localised = [c for c in checks if c.lost_runs is not None]
    lost = sum(c.lost_runs for c in localised)
    localised_runs = sum(c.runs for c in localised)
    laser = {"lost_runs": lost, "localised_runs": localised_runs,
             "lost_fraction": lost / localised_runs} if localised else {}
    return {"plans_checked": len(checks),
            "optimistic": [name(c) for c in checks if c.optimistic],
            "pessimistic": [name(c) for c in checks if c.pessimistic],
            "mean_abs_dp": float(np.mean(dp)) if dp else math.nan,
            "max_abs_dp": float(np.max(dp)) if dp else math.nan,
            "mean_log_error": float(np.mean([c.log_error for c in checks])) if checks else math.nan,
            "max_log_error": float(np.max([c.log_error for c in checks])) if checks else math.nan,
            "max_time_error": float(np.max(times)) if times else math.nan,
            "pieces": {"at_risk": len(pieces),
                       "mean_abs_dp": float(np.mean(piece_dp)) if piece_dp else math.nan,
                       "max_abs_dp": float(np.max(piece_dp)) if piece_dp else math.nan,
                       "optimistic": sum(q.verdict == "optimistic" for q in pieces),
                       "pessimistic": sum(q.verdict == "pessimistic" for q in pieces)},
            **laser, "targets": dict(TARGETS)}


@dataclass(frozen=True)
class Validation:
    """Every checked plan, the turn-in-place rate the planner charged, and the turn-rate study's
    plans with their verdicts (:func:`turn_rate_verdicts`)."""

    plans: tuple[PlanCheck, ...]
    turn_rate: float
    turn_rate_plans: tuple[dict, ...] = ()

    @property
    def mean_abs_dp(self) -> float:
        return float(np.mean([abs(c.p_predicted - c.p_executed) for c in self.plans]))

    @property
    def max_abs_dp(self) -> float:
        return float(np.max([abs(c.p_predicted - c.p_executed) for c in self.plans]))

    @property
    def max_time_error(self) -> float:
        return float(np.nanmax([abs(c.time_error) for c in self.plans]))

    def summary(self) -> dict:
        """The targets and how close the plans came (:func:`summarise_checks`), and the turn-rate
        study's optimistic plans."""
        out = summarise_checks(self.plans)
        out["turn_rate_optimistic"] = [f"{r['rate']:g} rad/s ({r['plan']})" for r in self.turn_rate_plans
                                       if r["verdict"] == "optimistic"]
        return out

    def to_dict(self) -> dict:
        return {"plans": [c.to_dict() for c in self.plans], "turn_rate": self.turn_rate,
                "turn_rate_plans": list(self.turn_rate_plans), "summary": self.summary()}

    def pieces_frame(self, example: str | None = None, *, at_risk: bool = True):
        """Every plan's pieces (:attr:`PlanCheck.pieces`) as one table, in the columns of
        :func:`rdkbook.execution.results.study_summary` (``predicted_p``, ``success_rate``, ``success_low``,
        ``success_high``, ``runs`` = the runs that reached the piece) plus ``example``, ``plan``,
        ``line``, ``kind``, ``controller``, ``terrain``, ``clearance_m``, ``inside_m``, ``outside_m``
        (an exit's sideways clearances, :attr:`Piece.inside_m`), ``length_m``, ``passed`` and
        ``verdict`` (:attr:`PieceCheck.verdict`).  ``at_risk``: only pieces that promised less than
        :data:`AT_RISK_P` or lost a run."""
        import pandas as pd

        rows = []
        for c in self.plans:
            if example is not None and c.example != example:
                continue
            for q in c.pieces:
                p = q.piece
                if at_risk and p.p_predicted >= AT_RISK_P and q.passed == q.entered:
                    continue
                rows.append({"example": c.example, "plan": c.label, "line": p.line, "kind": p.kind,
                             "controller": p.controller, "terrain": p.terrain, "clearance_m": p.clearance_m,
                             "inside_m": p.inside_m, "outside_m": p.outside_m, "length_m": p.length_m,
                             "predicted_p": p.p_predicted, "passed": q.passed,
                             "runs": q.entered, "success_rate": q.p_executed, "success_low": q.p_executed_ci[0],
                             "success_high": q.p_executed_ci[1], "verdict": q.verdict})
        return pd.DataFrame(rows, columns=["example", "plan", "line", "kind", "controller", "terrain", "clearance_m",
                                           "inside_m", "outside_m", "length_m", "predicted_p", "passed", "runs",
                                           "success_rate", "success_low", "success_high", "verdict"])

    def frame(self, example: str | None = None):
        """The checks as a table indexed by label, in the columns of
        :func:`rdkbook.execution.results.study_summary` (for :func:`rdkbook.plots.plot_calibration`) plus
        ``example``, ``time_error`` and ``optimistic``."""
        import pandas as pd

        rows = [{"plan": c.label, "example": c.example, "mu": c.mu, "predicted_p": c.p_predicted,
                 "success_rate": c.p_executed, "success_low": c.p_executed_ci[0],
                 "success_high": c.p_executed_ci[1], "runs": c.runs, "predicted_time_s": c.time_planned_s,
                 "executed_time_s": c.time_executed_s, "time_error": c.time_error,
                 "length_m": c.length_m, "rough_length_m": c.rough_length_m, "optimistic": c.optimistic}
                for c in self.plans if example is None or c.example == example]
        return pd.DataFrame(rows).set_index("plan")


def plan_checks(plans, indices, labels, table, *, pieces: bool = True) -> list[PlanCheck]:
    """:class:`PlanCheck` of plans ``indices`` of ``plans`` (an :class:`rdkbook.execution.results.ExamplePlans`),
    labelled ``labels``, against their rows of an execution table (with their pieces unless ``pieces`` is false)."""
    from ..planning.lattice import configuration_space
    from .results import study_summary

    summary = study_summary(table)
    out = []
    ex = plans.example
    smoothest = ex.world.terrains[0]
    cspace = configuration_space(ex.map, ex.footprint)  # the planner's (ex.map is buffered where it plans with one)
    for i, label in zip(indices, labels):
        row = summary.loc[i + 1]
        plan = plans.plans[i]
        rough = rough_length(plan, smoothest)
        checked = (piece_checks(plan, table[table["plan"] == i + 1], ex.world.terrains, cspace=cspace)
                   if pieces else ())
        lost = int(row["lost_runs"]) if "lost_runs" in row.index else None
        out.append(PlanCheck(ex.name, label, float(plans.mus[i]), int(row["runs"]), float(plan.p_success),
                             float(row["success_rate"]), (float(row["success_low"]), float(row["success_high"])),
                             float(plan.time), float(row["executed_time_s"]),
                             float(sum(s.length for s in plan.segments)), rough, checked, lost_runs=lost))
    return out


def validate(runs: int = 200, *, fresh: bool = False, seed: int = 0, executor=None, jobs: int | None = None,
             write: bool = False, model: str = "measured", turn_rates: bool = True,
             localisation: str = "gaussian") -> Validation:
    """Predicted against executed success and time for Examples 1 and 3 (see the module docstring).

    Parameters
    ----------
    runs : int
        Executions per plan (≥ 200 for the issue's targets).
    fresh : bool
        Execute again even where a cached study matches.
    seed : int
    executor, jobs
        Where the Monte Carlo runs (:func:`rdkbook.execution.execute.monte_carlo`).
    write : bool
        Rewrite the shipped studies in ``data/`` (``rdkbook reproduce --fresh`` does).
    model : str
        ``"measured"`` (default) or ``"paper"`` (:data:`rdkbook.planning.examples.MODELS`).
    turn_rates : bool
        Also give the turn-rate study's plans their verdicts (the measured model and the Gaussian
        localisation only).
    localisation : str
        What the executed robot follows (:data:`rdkbook.execution.execute.LOCALISATIONS`): the
        paper's Gaussian error (default, the shipped studies), the laser localiser or the truth;
        the plans are the same.
    """
    from ..planning.examples import example_1, example_3
    from .results import example_plans, execution_study, risk_levels
    from .sensitivity import turn_rate_study

    if not (isinstance(runs, (int, np.integer)) and runs >= 1):
        raise ValueError(f"runs={runs!r} must be a positive integer")
    checks: list[PlanCheck] = []
    for example in (example_1(), example_3()):
        plans = example_plans(example, planner=example.planner(model=model))
        table = execution_study(plans, runs=runs, seed=seed, fresh=fresh, write=write, executor=executor,
                                jobs=jobs, localisation=localisation)
        indices = range(len(plans.plans))
        found = plan_checks(plans, indices, [f"({i + 1})" for i in indices], table)
        if example.name == "example_3":  # every executed plan, the paper's three risk levels marked
            risk = {i: level for level, i in risk_levels(plans).items()}
            found = [dataclasses.replace(c, risk=risk.get(i, "")) for i, c in zip(indices, found)]
        checks += found
    study = turn_rate_verdicts(turn_rate_study(runs=100, seed=seed, fresh=fresh, write=write, jobs=jobs)) \
        if turn_rates and model == "measured" and localisation == "gaussian" else ()
    return Validation(tuple(checks), float(example_1().params.turn_rate), study)


def turn_rate_verdicts(table) -> tuple[dict, ...]:
    """The turn-rate study's plans (:func:`rdkbook.execution.sensitivity.turn_rate_study`) with the
    plans' verdict: ``"optimistic"`` / ``"pessimistic"`` when the prediction lies above / below the
    executed interval by more than the allowance (:data:`TARGETS`)."""
    out = []
    for r in table.itertuples():
        verdict = ("optimistic" if r.p_predicted > r.ci_high + TARGETS["optimism"]
                   else "pessimistic" if r.p_predicted < r.ci_low - TARGETS["optimism"] else "")
        out.append({"rate": float(r.rate), "turn_rate": float(r.turn_rate), "plan": f"({int(r.plan)})",
                    "mu": float(r.mu), "runs": int(r.runs), "p_predicted": float(r.p_predicted),
                    "p_executed": float(r.p_executed), "p_executed_ci": [float(r.ci_low), float(r.ci_high)],
                    "time_planned_s": float(r.time_planned_s), "time_executed_s": float(r.time_executed_s),
                    "verdict": verdict})
    return tuple(out)


def json_safe(x):
    """``x`` (dicts, lists, numbers) with every NaN or infinite float as None, as JSON has them."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: json_safe(val) for k, val in x.items()}
    if isinstance(x, list):
        return [json_safe(val) for val in x]
    return x


def validation_json(v: Validation) -> dict:
    """The ``rdkbook validate --json`` object."""
    return json_safe(v.to_dict())
