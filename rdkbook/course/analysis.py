"""Reading plans and executions the way notebooks 07 and 08 discuss them (§V-C, §V-D).

Small computations the notebooks used to define in long cells: which gap of a wall a plan crosses
(Example 2, Fig. 8), the calibration table of planned against executed success (Example 3, Fig. 9 and
beyond), and how much of a plan's planned turning the hybrid controller actually does in place (§III-C:
it turns in place only while the heading error exceeds θ_max and takes the rest while walking).
No plotting here.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

__all__ = ["WallGap", "wall_gaps", "gap_of", "calibration_table", "TurnEstimate", "turn_beyond_theta_max",
           "corner_overshoot", "turn_stray", "corner_side"]


@dataclass(frozen=True)
class WallGap:
    """A run of free cells along one row (or column) of a map: from ``start`` to ``end`` [m] along it.

    ``cells`` are the run's column indices (row indices for a column).
    """

    start: float
    end: float
    cells: tuple[int, ...]

    @property
    def centre(self) -> float:
        return 0.5 * (self.start + self.end)

    @property
    def width(self) -> float:
        return self.end - self.start


def wall_gaps(world, y: float | None = None, *, x: float | None = None) -> list[WallGap]:
    """The gaps of a wall: the runs of free cells in the row at height ``y`` [m], left to right, or
    with ``x`` in the column at ``x`` [m], bottom to top.

    ``world`` is a :class:`rdkbook.planning.maps.Map`.
    """
    if (y is None) == (x is None):
        raise ValueError("give exactly one of y (a row) or x (a column)")
    if y is not None:
        line = ~world.obstacle[world.cell(0.0, y)[0]]
    else:
        line = ~world.obstacle[:, world.cell(x, 0.0)[1]]
    free = np.flatnonzero(line)
    if free.size == 0:
        return []
    runs = np.split(free, np.flatnonzero(np.diff(free) > 1) + 1)
    r = world.resolution
    return [WallGap(float(c[0] * r), float((c[-1] + 1) * r), tuple(int(i) for i in c)) for c in runs]


def gap_of(plan, centres: Sequence[float], band: tuple[float, float] = (2.0, 3.0)) -> int:
    """The number (1, 2, …) of the gap whose centre is nearest to where ``plan`` crosses the wall.

    The crossing is the mean x of the starts of the plan's segments with ``band[0] ≤ y ≤ band[1]``
    (the wall's extent in y; Example 2's wall is 2–3 m).

    Raises
    ------
    ValueError
        If no segment of the plan starts inside the band (the plan does not cross it).
    """
    xs = [s.start[0] for s in plan.segments if band[0] <= s.start[1] <= band[1]]
    if not xs:
        raise ValueError(f"the plan has no segment starting at {band[0]:g} ≤ y ≤ {band[1]:g} m")
    return 1 + int(np.argmin(np.abs(np.asarray(centres, dtype=float) - float(np.mean(xs)))))


def calibration_table(summary: pd.DataFrame, plans: Sequence) -> pd.DataFrame:
    """Planned P beside the executed success rate, per distinct plan, with the verdict on eq. 7.

    ``summary`` is :func:`rdkbook.execution.results.study_summary` of an execution study (indexed by plan number,
    1-based) and ``plans`` the distinct plans it executed, in the same order. Columns:
    ``predicted_p``, ``success_rate``, ``success_low``, ``success_high`` (exact 95 % interval),
    ``turns`` (turns in place), ``min δ [cm]`` (the smallest planned clearance) and ``eq. 7 is``:
    "optimistic" when the planned P is above the interval, "pessimistic" below it.
    """
    plans = list(plans)
    if len(plans) != len(summary):
        raise ValueError(f"{len(plans)} plans for a summary of {len(summary)}")
    table = summary[["predicted_p", "success_rate", "success_low", "success_high"]].copy()
    table["turns"] = [sum(s.controller == "turn_in_place" for s in p.segments) for p in plans]
    table["min δ [cm]"] = [100 * min(s.clearance for s in p.segments if s.length > 0) for p in plans]
    table["eq. 7 is"] = np.select(
        [table.predicted_p > table.success_high, table.predicted_p < table.success_low],
        ["optimistic", "pessimistic"],
        "within the 95 % interval",
    )
    return table


@dataclass(frozen=True)
class TurnEstimate:
    """A plan's corners and the turning the hybrid controller does in place at them.

    ``corners`` [rad] are the heading changes between consecutive executed lines; ``in_place`` [rad]
    what is left of each beyond θ_max; ``seconds`` that remainder at the turn-in-place rate.
    """

    corners: tuple[float, ...]
    in_place: tuple[float, ...]
    turn_rate: float
    max_heading_error: float

    @property
    def planned_angle(self) -> float:
        return float(sum(self.corners))

    @property
    def in_place_angle(self) -> float:
        return float(sum(self.in_place))

    @property
    def seconds(self) -> float:
        return self.in_place_angle / self.turn_rate


def turn_beyond_theta_max(plan, max_heading_error: float, turn_rate: float) -> TurnEstimate:
    """Estimate the turning in place of executing ``plan`` with the hybrid controller (§III-C).

    At each corner between the plan's executed lines (:func:`rdkbook.execution.execute.plan_segments`) the
    controller turns in place while the heading error exceeds ``max_heading_error`` (θ_max, rad) and
    walks the rest of the turn; at ``turn_rate`` [rad/s] that takes ``Σ max(0, |Δθ| − θ_max) / rate``.
    """
    from ..planning.lines import plan_segments

    if turn_rate <= 0:
        raise ValueError(f"turn_rate must be > 0 rad/s, got {turn_rate!r}")
    lines = plan_segments(plan)
    corners = [abs(math.remainder(b.heading - a.heading, 2 * math.pi)) for a, b in zip(lines, lines[1:])]
    in_place = [max(0.0, c - max_heading_error) for c in corners]
    return TurnEstimate(tuple(corners), tuple(in_place), float(turn_rate), float(max_heading_error))


def corner_overshoot(run_ups: Sequence[float] = (1.0, 0.78), controller: str = "slow", terrain: str = "carpet",
                     heading_offset: float = math.radians(45.0), runs: int = 8, seed: int = 0,
                     length: float = 1.2, land_on_corners: bool = False) -> dict[float, float]:
    """Mean largest ``e′`` [m] over the line after a corner, by the distance walked from rest to it.

    Each run is a ``corner`` trial (:func:`rdkbook.risk.trials.run_trial`: a run-up with the fastest
    controller meeting a ``length``-metre line at ``heading_offset``, the turn in place, the line with
    ``controller``), runs ``38 … 38 + runs − 1`` of ``seed``, scored from the end of the turn.  The
    controller decides only at half-cycle instants, so the distance walked from rest sets the gait phase
    the robot reaches the corner in, and with it how far it overshoots; ``land_on_corners`` (off
    here, to show the effect; on in the shipped trials and executions) lets the follower mix slow
    and fast steps to stop on the corner instead (:func:`rdkbook.robot.controller.landing_step`).
    """
    from ..risk.success import lateral_deviation, turn_end
    from ..risk.trials import TrialSpec, run_trial

    if runs < 1:
        raise ValueError(f"runs={runs!r} must be at least 1")
    out = {}
    for run_up in run_ups:
        worst = []
        for r in range(38, 38 + runs):
            df = run_trial(TrialSpec(controller, terrain, r, seed, length, "corner", heading_offset, run_up=run_up,
                                     land_on_corners=land_on_corners))
            h = df["heading_error_rad"].to_numpy()
            i0 = turn_end(h)
            if i0 is None:  # the turn never ended: no line after the corner to score
                continue
            worst.append(float(lateral_deviation(df["cross_track_m"].to_numpy()[i0:], h[i0:]).max()))
        out[float(run_up)] = float(np.mean(worst))
    return out


def _theta_max(max_heading_error: float | None) -> float:
    """``θ_max`` [rad]: the controllers' 15° unless given."""
    from ..risk.success import MAX_HEADING_ERROR

    return MAX_HEADING_ERROR if max_heading_error is None else float(max_heading_error)


def _corner_runs(trials, what: str):
    """The ``corner`` runs of a trial table (validated), grouped by ``(controller, terrain)``;
    ``ValueError`` when there are none to measure ``what`` on."""
    from ..risk.trials import validate_trials

    df = validate_trials(trials)
    corner = df[df["protocol"] == "corner"]
    if corner.empty:
        raise ValueError(f"the trial table has no corner runs (protocol = corner) to measure {what} on")
    return corner.groupby(["controller", "terrain"], sort=False)


def turn_stray(trials, max_heading_error: float | None = None) -> pd.DataFrame:
    """How far the robot's centre strays from the corner while it turns there (§III-C, §IV-C).

    The planner checks a turn in place at the corner itself (the sweep of the footprint turning
    about the corner point, :func:`rdkbook.planning.lattice.swept_kernel`) and prices it ``P = 1``.  For every
    ``corner`` run of a trial table this takes the rows from the corner (the first logged row: the
    end of the line before it) to the end of the turn (:func:`rdkbook.risk.success.turn_end`), finds the
    one farthest from the corner and splits that displacement into its parts along and across the
    line the robot arrived on (taken as the robot's heading on the corner's row).

    Parameters
    ----------
    trials : pandas.DataFrame
        A trial table with ``corner`` runs (:mod:`rdkbook.risk.trials`).
    max_heading_error : float, optional
        ``θ_max`` [rad] that ends the turn (default the controllers' 15°).

    Returns
    -------
    pandas.DataFrame
        One row per ``(controller, terrain)``: ``runs`` (corner runs whose turn ended),
        ``stray_m`` (median largest distance from the corner), ``stray_q90_m`` (its 90th
        percentile), ``along_m`` and ``across_m`` (medians of that displacement's parts along and
        across the arriving line).

    Raises
    ------
    ValueError
        The table has no ``corner`` runs.
    """
    from ..risk.success import turn_end

    theta_max = _theta_max(max_heading_error)
    rows = []
    for (controller, terrain), group in _corner_runs(trials, "turns"):
        stray, along, across = [], [], []
        for _, run in group.groupby("run", sort=False):
            end = turn_end(run["heading_error_rad"].to_numpy(), theta_max)
            if end is None:
                continue
            x = run["along_m"].to_numpy()[:end + 1]
            y = run["cross_track_m"].to_numpy()[:end + 1]
            far = int(np.argmax(np.hypot(x, y)))
            # the robot's heading at the corner, in the new line's frame, stands for the arriving line's
            phi = float(run["heading_error_rad"].iloc[0])
            stray.append(math.hypot(x[far], y[far]))
            along.append(abs(x[far] * math.cos(phi) + y[far] * math.sin(phi)))
            across.append(abs(-x[far] * math.sin(phi) + y[far] * math.cos(phi)))
        if stray:
            rows.append({"controller": controller, "terrain": terrain, "runs": len(stray),
                         "stray_m": float(np.median(stray)), "stray_q90_m": float(np.quantile(stray, 0.9)),
                         "along_m": float(np.median(along)), "across_m": float(np.median(across))})
    return pd.DataFrame(rows, columns=["controller", "terrain", "runs", "stray_m", "stray_q90_m", "along_m", "across_m"])


def corner_side(trials, length: float = 0.5, footprint=None, max_heading_error: float | None = None) -> pd.DataFrame:
    """Which way a corner pushes the robot: to the outside of the turn (§III-C, §IV-B).

    The hybrid controller stops turning in place when the heading error falls to ``θ_max``, so the
    robot walks off a corner still yawed towards the line it came from and drifts to the turn's
    outside until the line controller pulls it back.  The planner's clearance ``δ`` is symmetric
    (the nearest collision on either side), so an exit that is narrow only on the inside of its turn
    is priced as if the corner pushed that way too.

    For every ``corner`` run this scores the first ``length`` metres after the turn
    (:func:`rdkbook.risk.success.turn_end`) as the corner table does, on ``e′``
    (:func:`rdkbook.risk.success.lateral_deviation`), and reads the side of the largest ``e′`` from the
    sign of ``e`` there.  The turn's outside is the side the robot arrived from: the sign of the
    heading error on the corner's row (the first logged row).

    Returns
    -------
    pandas.DataFrame
        One row per ``(controller, terrain)``: ``runs``, ``outside`` (fraction of runs whose
        largest ``e′`` lies on the turn's outside), ``e_outside_m`` and ``e_inside_m`` (medians of
        the largest cross-track error towards each side, 0 for a run that never went that way).

    Raises
    ------
    ValueError
        ``length`` is not a positive distance, or the table has no ``corner`` runs.
    """
    from ..risk.success import lateral_deviation, turn_end

    if not (isinstance(length, (int, float)) and math.isfinite(length) and length > 0):
        raise ValueError(f"length={length!r} m must be a positive distance")
    theta_max = _theta_max(max_heading_error)
    rows = []
    for (controller, terrain), group in _corner_runs(trials, "corners"):
        outside, towards, away = [], [], []
        for _, run in group.groupby("run", sort=False):
            heading = run["heading_error_rad"].to_numpy()
            start = turn_end(heading, theta_max)
            if start is None or heading[0] == 0:
                continue
            side = math.copysign(1.0, heading[0])
            progress = np.maximum.accumulate(run["along_m"].to_numpy()[start:])
            inside = progress <= progress[0] + length
            e = side * run["cross_track_m"].to_numpy()[start:][inside]   # > 0: towards the outside
            dev = lateral_deviation(e, heading[start:][inside], footprint)
            outside.append(bool(e[int(np.argmax(dev))] > 0))
            towards.append(max(0.0, float(e.max())))
            away.append(max(0.0, float(-e.min())))
        if outside:
            rows.append({"controller": controller, "terrain": terrain, "runs": len(outside),
                         "outside": float(np.mean(outside)), "e_outside_m": float(np.median(towards)),
                         "e_inside_m": float(np.median(away))})
    return pd.DataFrame(rows, columns=["controller", "terrain", "runs", "outside", "e_outside_m", "e_inside_m"])
