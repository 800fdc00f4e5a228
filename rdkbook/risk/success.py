"""Success models and the planning cost (paper §IV-B, §IV-C, eqs. 5–9, Fig. 6).

A :class:`SuccessModel` holds, for every controller κ and terrain ρ, the probability
``P_κ,ρ(S̃(L); δ)`` that the robot, starting within ``δ`` of a line, stays within ``δ`` of it for
a characteristic length ``L`` (the paper's Fig. 6, ``L = 1 m``), tabulated on a grid of ``δ``,
and the controller's speed on that terrain (Table II).  Eq. 8 scales it to any segment length,
``P(S̃(l)) ≈ P(S̃(L))^(l/L)``, and eq. 9 turns it into the additive cost
``J_i = t_i − μ log P(S̃_i)`` that the planner minimises, choosing the best controller per segment.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..paths import shipped

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

__all__ = [
    "SuccessModel", "SegmentCosts", "segment_costs", "check_mu", "Sections", "cut_sections", "raw_success",
    "DELTA_GRID", "JSON_DELTAS", "DEFAULT_SUCCESS_PATH", "SUCCESS_COLUMNS", "clopper_pearson",
    "isotonic_increasing", "fit_success_curve", "SuccessEstimate", "estimate_success", "write_success",
    "read_success", "load_success_model", "trajectory_success", "controller_crossover", "corner_transient",
    "turn_end", "SECTION_STARTS", "SIDED_STARTS", "SIDED_GRID", "SIDED_SUFFIX", "lateral_reach", "sided_counts",
    "fit_sided_surface", "TURN_PATH_COLUMNS", "turns_path", "TURN_STARTS", "TurnPaths", "PATH_STARTS", "CORNER_KINDS",
    "LINE_TRANSIENTS", "sorted_unique",
]


def check_mu(mu: float) -> float:
    """Validate the risk weight ``μ`` of eq. 9: a finite number ``≥ 0``."""
    try:
        value = float(mu)
    except (TypeError, ValueError):
        raise ValueError(f"μ={mu!r} must be a number ≥ 0") from None
    if not math.isfinite(value) or value < 0:
        raise ValueError(f"μ={mu!r} must be a finite number ≥ 0 (eq. 9 weighs −μ log P)")
    return value


@dataclass(frozen=True)
class SuccessModel:
    """Tabulated ``P_κ,ρ(S̃(L); δ)`` and speeds ``v(κ, ρ)`` for the planner.

    Parameters
    ----------
    length : float
        The characteristic length ``L`` [m] the probabilities refer to.
    delta : (n,) array
        Strictly increasing grid of clearances ``δ > 0`` [m].
    p : dict[(str, str), array (n,)]
        ``P(S̃(L))`` at each ``δ`` for each ``(controller, terrain)``; non-decreasing in ``δ``,
        within ``[0, 1]``.  Between grid points it is interpolated linearly; below the first point
        linearly down to 0 at ``δ = 0``; beyond the last it keeps the last value.
    speeds : dict[(str, str), float]
        Mean speed [m/s] of each controller on each terrain (Table II).
    corner_p : dict[(str, str), array (n,)], optional
        ``P(S̃(L); δ)`` of the section that starts at a corner: from rest, with the heading error
        the turn in place leaves (``corner`` trials, :mod:`rdkbook.risk.trials`).  Capped by ``p``
        (a section after a corner is never safer than one in the middle of a line).  Default: the
        same as ``p`` (the paper's model, which does not tell the two apart).
    corner_speeds : dict[(str, str), float], optional
        Mean speed [m/s] over the post-corner section, from the end of the turn in place; capped
        by ``speeds`` (it starts from rest), which keeps the planner's heuristic admissible.
    turn_p : dict[(str, str), array (n,)], optional
        ``P`` that the **turn in place** at a corner stays clear of an obstacle ``δ`` away: the
        chance that the centre's stray from the corner towards it, from arriving to the end of the
        turn, stays below ``δ`` (``corner`` trials, :func:`turn_direction`).  Not per length: one
        turn.  The turn does not depend on the line after it: the model keeps, for every
        controller, the smallest over the controllers given.  Default ``P = 1`` (the paper's free turns).
    switch_p : dict[(str, str), array (n,)], optional
        ``P(S̃(L); δ)`` of the section after a change of controller (``switch`` trials): the first
        ``L`` of ``controller`` after the other one handed over.  Not capped by ``p``: the fast
        controller taking over from the slow one starts with the slow one's smaller error.
    sided : dict[(str, str, str), array (m, m)], optional
        Two-sided tables ``P(S̃(L); δ_inside, δ_outside)`` by ``(start, controller, terrain)``, for
        ``start`` in :data:`SIDED_STARTS`, on the grid ``sided_delta`` squared (:func:`sided_counts`;
        after a corner the inside and outside of its turn, elsewhere either side).
    sided_delta : array (m,), optional
        Their grid [m].
    turn_paths : dict[(str, str), TurnPaths], optional
        By ``(start, terrain)`` (``start`` in :data:`TURN_STARTS`: a lone corner's turn, one in an arc
        or a zig-zag of corners, one from rest), the path of every corner run's centre and heading from arriving at the corner to the
        end of its turn (:class:`TurnPaths`), which a planner replays against a corner's surroundings.
    sided_entry : dict[(str, str, str), array (m, m)], optional
        By the keys of ``sided``, the fraction of the trials' sections that *started* within each
        two-sided corridor (``n_start`` over all): how likely the robot is to be inside a corridor
        that narrows where it is (:meth:`sided_entry_p`).
    """

    length: float
    delta: np.ndarray
    p: dict
    speeds: dict
    corner_p: dict | None = None
    corner_speeds: dict | None = None
    turn_p: dict | None = None
    switch_p: dict | None = None
    sided: dict | None = None
    sided_delta: np.ndarray | None = None
    turn_paths: dict | None = None
    sided_entry: dict | None = None
    controllers: tuple[str, ...] = field(init=False)
    terrains: tuple[str, ...] = field(init=False)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.length) and self.length > 0):
            raise ValueError(f"characteristic length L={self.length} m must be positive")
        delta = np.asarray(self.delta, dtype=float)
        if delta.ndim != 1 or delta.size < 1 or not np.all(np.isfinite(delta)) or delta[0] <= 0 or np.any(np.diff(delta) <= 0):
            raise ValueError("δ grid must be a non-empty, strictly increasing array of positive clearances")
        object.__setattr__(self, "delta", delta)
        keys = list(self.p)
        controllers = tuple(dict.fromkeys(k[0] for k in keys))
        terrains = tuple(dict.fromkeys(k[1] for k in keys))
        tables = {}
        for c in controllers:
            for t in terrains:
                if (c, t) not in self.p:
                    raise ValueError(f"success model has no probabilities for controller {c!r} on terrain {t!r}")
                if (c, t) not in self.speeds:
                    raise ValueError(f"success model has no speed for controller {c!r} on terrain {t!r}")
                arr = np.asarray(self.p[(c, t)], dtype=float)
                if arr.shape != delta.shape:
                    raise ValueError(f"P for ({c}, {t}) has shape {arr.shape}, expected {delta.shape}")
                if np.any(~np.isfinite(arr)) or arr.min() < 0 or arr.max() > 1:
                    raise ValueError(f"P for ({c}, {t}) must lie in [0, 1]")
                if np.any(np.diff(arr) < -1e-12):
                    raise ValueError(f"P for ({c}, {t}) must be non-decreasing in δ")
                v = float(self.speeds[(c, t)])
                if not (math.isfinite(v) and v > 0):
                    raise ValueError(f"speed of ({c}, {t}) = {v} m/s must be positive")
                tables[(c, t)] = arr
        object.__setattr__(self, "p", tables)
        object.__setattr__(self, "controllers", controllers)
        object.__setattr__(self, "terrains", terrains)
        corner, corner_speeds = {}, {}
        for c in controllers:
            for t in terrains:
                arr = np.asarray((self.corner_p or {}).get((c, t), tables[(c, t)]), dtype=float)
                if arr.shape != delta.shape or np.any(~np.isfinite(arr)) or arr.min() < 0 or arr.max() > 1:
                    raise ValueError(f"corner P for ({c}, {t}) must be {delta.shape} probabilities in [0, 1]")
                corner[(c, t)] = np.minimum(arr, tables[(c, t)])
                v = float((self.corner_speeds or {}).get((c, t), self.speeds[(c, t)]))
                if not (math.isfinite(v) and v > 0):
                    raise ValueError(f"corner speed of ({c}, {t}) = {v} m/s must be positive")
                corner_speeds[(c, t)] = min(v, float(self.speeds[(c, t)]))
        object.__setattr__(self, "corner_p", corner)
        object.__setattr__(self, "corner_speeds", corner_speeds)
        turn = {}
        for t in terrains:
            arrs = [np.asarray((self.turn_p or {}).get((c, t), np.ones(delta.shape)), dtype=float) for c in controllers]
            for c, arr in zip(controllers, arrs):
                if arr.shape != delta.shape or np.any(~np.isfinite(arr)) or arr.min() < 0 or arr.max() > 1:
                    raise ValueError(f"turn P for ({c}, {t}) must be {delta.shape} probabilities in [0, 1]")
            for c in controllers:
                turn[(c, t)] = np.minimum.reduce(arrs)
        object.__setattr__(self, "turn_p", turn)
        object.__setattr__(self, "_free_turns", all(a.min() == 1 for a in turn.values()))
        switch = {}
        for key, arr in (self.switch_p or {}).items():
            arr = np.asarray(arr, dtype=float)
            if arr.shape != delta.shape or np.any(~np.isfinite(arr)) or arr.min() < 0 or arr.max() > 1:
                raise ValueError(f"switch P for {key} must be {delta.shape} probabilities in [0, 1]")
            switch[key] = arr
        object.__setattr__(self, "switch_p", switch)
        sided = {}
        if self.sided:
            grid = np.asarray(self.sided_delta, dtype=float)
            if grid.ndim != 1 or grid.size < 2 or grid[0] <= 0 or np.any(np.diff(grid) <= 0):
                raise ValueError("the two-sided tables need a strictly increasing grid of positive clearances")
            object.__setattr__(self, "sided_delta", grid)
            for (start, c, t), arr in self.sided.items():
                arr = np.asarray(arr, dtype=float)
                if start not in SIDED_STARTS:
                    raise ValueError(f"a two-sided table for {start!r} sections; expected {', '.join(SIDED_STARTS)}")
                if arr.shape != (grid.size, grid.size) or np.any(~np.isfinite(arr)) or arr.min() < 0 or arr.max() > 1:
                    raise ValueError(f"two-sided P for ({start}, {c}, {t}) must be {grid.size}² probabilities in [0, 1]")
                if np.any(np.diff(arr, axis=0) < -1e-9) or np.any(np.diff(arr, axis=1) < -1e-9):
                    raise ValueError(f"two-sided P for ({start}, {c}, {t}) must be non-decreasing in both clearances")
                sided[(start, c, t)] = arr
            for c in controllers:
                for t in terrains:
                    if ("steady", c, t) not in sided:
                        raise ValueError(f"two-sided tables without the steady one of ({c}, {t})")
        object.__setattr__(self, "sided", sided)

    # ------------------------------------------------------------------ queries
    def speed(self, controller: str, terrain: str, corner: bool = False) -> float:
        """Mean speed ``v(κ, ρ)`` [m/s] (``corner``: over the section after a corner)."""
        self._check(controller, terrain)
        return float((self.corner_speeds if corner else self.speeds)[(controller, terrain)])

    def p_length(self, controller: str, terrain: str, clearance, corner: bool = False) -> np.ndarray:
        """``P(S̃(L); δ)`` at the model's own length ``L`` (Fig. 6), for an array of ``δ``
        (``corner``: of the section that starts at a corner)."""
        self._check(controller, terrain)
        return self._at((self.corner_p if corner else self.p)[(controller, terrain)], clearance)

    def _at(self, table, clearance) -> np.ndarray:
        """A table on the δ grid at ``clearance``: linear between grid points and down to 0 at δ = 0."""
        clearance = np.asarray(clearance, dtype=float)
        if np.any(np.isnan(clearance)):
            raise ValueError("clearance δ contains NaN")
        grid = np.concatenate([[0.0], self.delta])
        return np.where(clearance <= 0, 0.0, np.interp(clearance, grid, np.concatenate([[0.0], table])))

    def log_p(self, controller: str, terrain: str, clearance, length, corner: bool = False) -> np.ndarray:
        """``log P(S̃(l); δ)`` for segments of length ``l`` (eq. 8: ``(l/L) log P(S̃(L))``).

        ``-inf`` where the probability is 0 (``δ ≤ 0``: the segment touches an obstacle).
        ``corner``: the segment starts at a corner (the post-corner table).
        """
        length = np.asarray(length, dtype=float)
        if np.any(np.isnan(length)) or np.any(length < 0):
            raise ValueError("segment lengths must be ≥ 0 and not NaN")
        p = self.p_length(controller, terrain, clearance, corner)
        with np.errstate(divide="ignore"):
            logp = np.log(p)
        return np.where(length == 0, 0.0, (length / self.length) * logp)

    def turn_log_p(self, terrain: str, clearance) -> np.ndarray:
        """``log P`` of turning in place at a corner on ``terrain`` with clearance ``δ`` (the
        nearest collision in any direction, every heading turned through); ``-inf`` at ``δ ≤ 0``."""
        self._check(self.controllers[0], terrain)
        p = self._at(self.turn_p[(self.controllers[0], terrain)], clearance)
        if self._free_turns:  # no turn table: every turn that fits is sure (the paper)
            p = np.where(p > 0, 1.0, 0.0)
        with np.errstate(divide="ignore"):
            return np.log(p)

    def paper(self) -> "SuccessModel":
        """The paper's model of the same trials (§IV-B): every section priced from steady state (no
        post-corner or switch table), turns without risk (no turn table), one clearance for both
        sides."""
        return SuccessModel(self.length, self.delta, self.p, self.speeds)

    def transient_runs(self, controller: str, terrain: str, start: str) -> "TurnPaths | None":
        """The paths of the trials' first ``L`` after a corner of kind ``start`` (or after a switch,
        ``"switch"``, or onto new ground, ``"enter"``) walked by ``controller`` on ``terrain`` (the lone
        corners' for a corner kind the table lacks; ``None`` without paths)."""
        if not self.turn_paths:
            return None
        key = (start, controller, terrain)
        if key not in self.turn_paths and start in KIND_STANDS_IN:  # a table without long-arc trials
            key = (KIND_STANDS_IN[start], controller, terrain)
        if key not in self.turn_paths and start not in LINE_TRANSIENTS:
            key = ("corner", controller, terrain)
        return self.turn_paths.get(key)

    def turn_runs(self, terrain: str, turn: float | None, start: str = "turn") -> "TurnPaths | None":
        """The corner runs of about the angle ``turn`` [rad] (the nearest the trials turned; ``None``:
        of every angle) on ``terrain``, of kind ``start`` (:data:`TURN_STARTS`; the lone corners'
        ``"turn"`` when the table has none of that kind).  ``None`` without turn paths."""
        if not self.turn_paths:
            return None
        if (start, terrain) not in self.turn_paths and start in KIND_STANDS_IN:  # a table without long-arc trials
            start = KIND_STANDS_IN[start]
        key = (start, terrain) if (start, terrain) in self.turn_paths else ("turn", terrain)
        paths = self.turn_paths.get(key)
        return paths if paths is None or turn is None else paths.near(turn)

    @property
    def has_sided(self) -> bool:
        """Whether the model has two-sided tables (:attr:`sided`)."""
        return bool(self.sided)

    def sided_p(self, controller: str, terrain: str, inside, outside, start: str = "steady") -> np.ndarray:
        """Two-sided ``P(S̃(L); δ_inside, δ_outside)`` for arrays of clearances: bilinear on the grid,
        down to 0 at a side's ``δ = 0``, constant beyond the grid.  A kind without a table of its own
        (no ``switch`` trials, say) uses the steady table."""
        self._check(controller, terrain)
        if not self.sided:
            raise ValueError("this success model has no two-sided tables (estimate it with sided=True)")
        table = self.sided.get((start, controller, terrain), self.sided[("steady", controller, terrain)])
        return _bilinear(self.sided_delta, table, inside, outside)

    def sided_entry_p(self, controller: str, terrain: str, inside, outside, start: str = "steady") -> np.ndarray:
        """The fraction of sections of kind ``start`` that started within ``(δ_inside, δ_outside)``
        (bilinear on the grid, 0 at a side's ``δ ≤ 0``, 1 beyond it): the chance that the robot is
        inside a corridor that narrows where it is, which eq. 7's product of conditional ``P(S̃)``
        leaves out.  1 when the model has no entry tables."""
        if not self.sided_entry:
            return np.ones(np.broadcast(np.asarray(inside), np.asarray(outside)).shape)
        table = self.sided_entry.get((start, controller, terrain), self.sided_entry[("steady", controller, terrain)])
        return _bilinear(self.sided_delta, table, inside, outside)

    def sided_log_p(self, controller: str, terrain: str, inside, outside, length, start: str = "steady") -> np.ndarray:
        """``log P`` of segments of length ``l`` with two-sided clearances (eq. 8 on :meth:`sided_p`)."""
        length = np.asarray(length, dtype=float)
        with np.errstate(divide="ignore"):
            logp = np.log(self.sided_p(controller, terrain, inside, outside, start))
        return np.where(length == 0, 0.0, (length / self.length) * logp)

    def _check(self, controller: str, terrain: str) -> None:
        if controller not in self.controllers:
            raise ValueError(f"unknown controller {controller!r}; the model has {', '.join(self.controllers)}")
        if terrain not in self.terrains:
            raise ValueError(f"unknown terrain {terrain!r}; the model has {', '.join(self.terrains)}")

    # ------------------------------------------------------------------ construction
    @classmethod
    def synthetic(cls, spread: dict, speeds: dict, length: float = 1.0,
                  delta=np.linspace(0.01, 0.5, 50)) -> "SuccessModel":
        """A smooth model for tests and examples: ``P(S̃(L); δ) = 1 − exp(−(δ/σ)²)``.

        Parameters
        ----------
        spread : dict[(str, str), float]
            ``σ`` [m] for each (controller, terrain): larger is noisier.
        speeds : dict[(str, str), float]
            Speeds [m/s].
        """
        delta = np.asarray(delta, dtype=float)
        p = {k: 1.0 - np.exp(-((delta / float(s)) ** 2)) for k, s in spread.items()}
        return cls(length, delta, p, dict(speeds))


def _bilinear(grid, table, inside, outside) -> np.ndarray:
    """A two-sided table on ``grid`` squared at ``(inside, outside)``: bilinear, 0 where a side is
    ``≤ 0`` (the table falls linearly to 0 there), constant beyond the grid."""
    g = np.concatenate([[0.0], grid])
    full = np.zeros((g.size, g.size))
    full[1:, 1:] = table
    a = np.clip(np.asarray(inside, dtype=float), 0.0, g[-1])
    b = np.clip(np.asarray(outside, dtype=float), 0.0, g[-1])
    i = np.clip(np.searchsorted(g, a, side="right") - 1, 0, g.size - 2)
    j = np.clip(np.searchsorted(g, b, side="right") - 1, 0, g.size - 2)
    u = (a - g[i]) / (g[i + 1] - g[i])
    v = (b - g[j]) / (g[j + 1] - g[j])
    p = ((1 - u) * (1 - v) * full[i, j] + u * (1 - v) * full[i + 1, j] + (1 - u) * v * full[i, j + 1]
         + u * v * full[i + 1, j + 1])
    return np.where((np.asarray(inside) <= 0) | (np.asarray(outside) <= 0), 0.0, p)


@dataclass(frozen=True)
class SegmentCosts:
    """Eq. 9 costs of many segments, each with its best controller.

    Every attribute is an array of the segments' shape.

    Attributes
    ----------
    cost : numpy.ndarray
        ``J = t − μ log P`` of the best controller (``inf`` where no controller can succeed).
    controller : numpy.ndarray
        Index into ``model.controllers`` of the best controller.
    time : numpy.ndarray
        ``t = l / v(κ*, ρ)`` [s].
    log_p : numpy.ndarray
        ``log P(S̃_i)`` of the best controller.
    """

    cost: np.ndarray
    controller: np.ndarray
    time: np.ndarray
    log_p: np.ndarray


def segment_costs(model: SuccessModel, mu: float, length, terrain, clearance, corner: bool = False) -> SegmentCosts:
    """Eq. 9 for many segments at once: ``J(κ) = l / v(κ, ρ) − μ log P_κ,ρ(S̃(l); δ)``, min over κ.

    Parameters
    ----------
    model : SuccessModel
    mu : float
        Risk weight ``μ ≥ 0``.  With ``μ = 0`` the fastest controller wins (ties: the first).
    length : array
        Segment lengths ``l`` [m].
    terrain : array of int
        Index into ``model.terrains`` for each segment.
    clearance : array
        Clearance ``δ`` [m] of each segment.
    corner : bool
        The segments start at a corner: the post-corner probabilities and speeds.
    """
    mu = check_mu(mu)
    length = np.asarray(length, dtype=float)
    terrain = np.asarray(terrain)
    clearance = np.asarray(clearance, dtype=float)
    if terrain.size and (terrain.min() < 0 or terrain.max() >= len(model.terrains)):
        raise ValueError(f"terrain indices must lie in [0, {len(model.terrains) - 1}]")
    shape = np.broadcast_shapes(length.shape, terrain.shape, clearance.shape)
    best_cost = np.full(shape, np.inf)
    best_ctrl = np.zeros(shape, dtype=np.int8)
    best_time = np.full(shape, np.inf)
    best_logp = np.full(shape, -np.inf)
    for ci, controller in enumerate(model.controllers):
        inv_speed = np.array([1.0 / model.speed(controller, t, corner) for t in model.terrains])
        time = length * inv_speed[terrain]
        logp = np.full(shape, -np.inf)
        for ti, t in enumerate(model.terrains):
            sel = np.broadcast_to(terrain == ti, shape)
            if sel.any():
                logp[sel] = model.log_p(controller, t, np.broadcast_to(clearance, shape)[sel],
                                        np.broadcast_to(length, shape)[sel], corner)
        with np.errstate(invalid="ignore"):
            cost = time - mu * logp if mu > 0 else time + np.where(np.isneginf(logp), np.inf, 0.0)
        better = cost < best_cost
        best_cost = np.where(better, cost, best_cost)
        best_ctrl = np.where(better, ci, best_ctrl).astype(np.int8)
        best_time = np.where(better, time, best_time)
        best_logp = np.where(better, logp, best_logp)
    return SegmentCosts(best_cost, best_ctrl, best_time, best_logp)


# --------------------------------------------------------------------------- estimation from trials
#: Section kinds: in the middle of a line, the first section after a corner, and the turn in place
#: at a corner (arriving at it and turning; scored on the stray from the corner, not per length).
#: The sections of the runs that start at a corner, by protocol: the first ``L`` after the turn and the
#: turn itself (:data:`rdkbook.risk.trials.CORNER_PROTOCOLS`).
CORNER_KINDS: dict[str, tuple[str, str]] = {"corner": ("corner", "turn"), "arc": ("arc", "arc-turn"),
                                            "zigzag": ("zigzag", "zigzag-turn"), "start": ("start", "start-turn"),
                                            "longarc": ("longarc", "longarc-turn")}
SECTION_STARTS: tuple[str, ...] = ("steady", "switch", "enter") + tuple(k for pair in CORNER_KINDS.values() for k in pair)
#: The corner kinds whose runs stand in for another's where a table lacks them: a long arc's are an arc's.
KIND_STANDS_IN: dict[str, str] = {"longarc": "arc", "longarc-turn": "arc-turn"}
#: The turns in place among them (one per corner run, pooled over the controllers).
TURN_STARTS: tuple[str, ...] = tuple(turn for _, turn in CORNER_KINDS.values())
#: Where the sections of a run cut along its line start, by the run's protocol: a ``rest`` run's are
#: kept apart for comparison, a ``switch`` run's follow a change of controller, an ``enter`` run's come
#: onto the line's terrain from other ground.
SECTION_OF_PROTOCOL: dict[str, str] = {"steady": "steady", "rest": "rest", "switch": "switch", "enter": "enter"}
#: The section kinds of runs whose first ``L`` is a transient along the line itself (not after a corner).
LINE_TRANSIENTS: tuple[str, ...] = ("switch", "enter")
#: θ_max [rad] of the controllers (§III-C): a corner run's section starts when the turn in place ends.
MAX_HEADING_ERROR = math.radians(15.0)


def turn_end(heading_error, max_heading_error: float = MAX_HEADING_ERROR) -> int | None:
    """Index of the first sample of a ``corner`` run whose heading error is within ``θ_max``: where
    the turn in place is over and the section after the corner starts (``None``: it never is)."""
    walking = np.flatnonzero(np.abs(np.asarray(heading_error, dtype=float)) <= max_heading_error + 1e-9)
    return int(walking[0]) if walking.size else None


#: The golden ratio's fractional part: run ``r``'s turn is scored against an obstacle in direction
#: ``2π · frac(r · GOLDEN)``, equidistributed over the runs and independent of ``r mod 4`` (which
#: sets the corner's angle, :data:`rdkbook.risk.trials.CORNER_OFFSETS`).
GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


def turn_direction(run: int) -> float:
    """The direction [rad, in the exit line's frame] of the obstacle a corner run's turn is scored
    against.  The planner knows a turn's clearance ``δ`` (the distance to the nearest collision,
    :attr:`rdkbook.planning.lattice.ConfigurationSpace.distance2`) but not its direction, so the section
    after a corner counts the turn as passed when the centre's displacement *towards* an obstacle
    in that direction stays below ``δ`` — in expectation over the runs, the chance for an obstacle
    in a uniformly random direction."""
    return 2.0 * math.pi * ((run * GOLDEN) % 1.0)


def _half_extents(footprint) -> tuple[float, float]:
    """``(a, b)``: half the length and half the width [m] of a footprint given as an object with
    ``length``/``width`` (a :class:`rdkbook.planning.lattice.Footprint`, a :class:`~rdkbook.robot.vehicle.VehicleParams`
    via its ``footprint_*``) or a ``(length, width)`` pair; ``None``: the RDK's."""
    if footprint is None:
        from ..robot.vehicle import RDK

        return RDK.footprint_length / 2, RDK.footprint_width / 2
    if hasattr(footprint, "length") and hasattr(footprint, "width"):
        length, width = footprint.length, footprint.width
    else:
        length, width = footprint
    length, width = float(length), float(width)
    if not (math.isfinite(length) and math.isfinite(width) and length >= 0 and width >= 0):
        raise ValueError(f"footprint ({length!r} × {width!r} m) must be two finite lengths ≥ 0")
    return length / 2, width / 2


def lateral_deviation(cross_track, heading_error, footprint=None) -> np.ndarray:
    """``e′`` [m]: how far the robot's outline reaches beyond where it would be on the line (§IV-B).

    The planner's clearance ``δ`` of a state is how far the robot may be displaced **at the
    line's heading** before it touches an obstacle.  The real robot is displaced by its cross-track
    error ``e`` *and* yawed by its heading error ``θ_e``; a rectangle of half-length ``a`` and
    half-width ``b`` turned by ``θ_e`` reaches ``a |sin θ_e| + b |cos θ_e|`` to each side of its
    centre instead of ``b``.  So against an obstacle edge parallel to the line it keeps clear while

        e′ = |e| + a |sin θ_e| + b |cos θ_e| − b  <  δ,

    the corridor condition of the paper (``|e| < δ``) for a rectangle whose heading wobbles; for a
    point robot ``e′ = |e|``.  (For the RDK, ``a`` = 25 cm: 5° of yaw adds 2.1 cm.)
    """
    a, b = _half_extents(footprint)
    theta = np.asarray(heading_error, dtype=float)
    return np.abs(np.asarray(cross_track, dtype=float)) + a * np.abs(np.sin(theta)) + b * np.abs(np.cos(theta)) - b


@dataclass(frozen=True)
class Sections:
    """The characteristic-length sections of a trial table (paper §V-A), scored on ``e′``.

    ``steady`` runs (and, for comparison, ``rest`` runs: their sections are labelled ``rest``) are
    cut into consecutive sections ``[kL, (k+1)L)`` along their line; a run that
    does not reach the end of a section does not contribute it.  A ``switch`` run contributes its
    first section, ``[0, L)`` after the change of controller (labelled ``switch``).  A ``corner`` run contributes one
    section: from the first sample at which its heading error is within ``θ_max`` (the turn in
    place is over) to ``L`` further along; and one ``turn``: from the end of the line before the
    corner to the end of the turn, scored on the stray of the centre from the corner towards an
    obstacle in the run's direction (:func:`turn_direction`; ``start_error`` 0, no length).  For
    each section the table keeps where it starts —
    ``e′`` at its start for a steady section, ``|e|`` for a corner section (the robot has just
    turned on the line's start, inside the area the turn sweeps, which the planner checks
    separately) — and the largest ``e′`` over it (:func:`lateral_deviation`, ends included).

    The arrays have one entry per section.

    Attributes
    ----------
    controller, terrain : object array
        Names.
    run, index : int array
        The run and the section's number within it.
    start_error : numpy.ndarray
        Deviation at the start of the section [m].
    max_error : numpy.ndarray
        Max ``e′`` over the section [m].
    length : float
        ``L`` [m], the length of every section.
    start : object array
        ``"steady"``, ``"rest"``, ``"switch"``, or the section and the turn of a run that starts at a
        corner (:data:`CORNER_KINDS`: ``"corner"`` and ``"turn"``, ``"arc"`` and ``"arc-turn"`` …).
    duration : numpy.ndarray
        Time [s] from the section's start to its end.
    start_side, max_side : numpy.ndarray
        ``(n, 2)``: the same on each side separately (:func:`lateral_reach`), how far the outline
        reaches to the **inside** and the **outside** of the turn for a section after a corner, to the
        **left** and the **right** for any other (NaN for a turn).  A corner section starts with the
        centre's displacement ``±e`` (as ``|e|`` above).
    turn_path : list
        ``(k, 3)`` arrays or None: the robot's path over a turn (from arriving at the corner to the end
        of the turn), over the section after a corner (from the end of its turn to ``L`` further) or
        over a switch section, the centre ``(x, y)`` [m] and heading [rad] in the line's frame (along
        the line from the corner or the switch; after a corner, the outside of the turn to +y); None
        for other sections.
    turn_angle : numpy.ndarray
        The corner's angle [rad] (NaN for other sections).
    """

    controller: np.ndarray
    terrain: np.ndarray
    run: np.ndarray
    index: np.ndarray
    start_error: np.ndarray
    max_error: np.ndarray
    length: float
    start: np.ndarray | None = None
    duration: np.ndarray | None = None
    start_side: np.ndarray | None = None
    max_side: np.ndarray | None = None
    turn_path: list | None = None
    turn_angle: np.ndarray | None = None


def lateral_reach(cross_track, heading_error, footprint=None) -> tuple[np.ndarray, np.ndarray]:
    """``(left, right)`` [m]: how far the outline reaches beyond its place on the line to the left
    and to the right — :func:`lateral_deviation` on each side, ``±e + a |sin θ_e| + b |cos θ_e| − b``,
    so that ``e′ = max(left, right)``.  The two-sided clearance of a segment (the free room on each
    side) is compared with these."""
    a, b = _half_extents(footprint)
    e = np.asarray(cross_track, dtype=float)
    theta = np.asarray(heading_error, dtype=float)
    extra = a * np.abs(np.sin(theta)) + b * np.abs(np.cos(theta)) - b
    return e + extra, -e + extra


def cut_sections(df, length: float = 1.0, footprint=None, max_heading_error: float = MAX_HEADING_ERROR) -> Sections:
    """Cut every run of a trial table into sections of length ``L`` (paper §V-A: 38 runs of 2 m
    give 76 sections of 1 m), scored on the footprint's lateral deviation ``e′``.

    Parameters
    ----------
    df : pandas.DataFrame
        A trial table (:mod:`rdkbook.risk.trials`).
    length : float
        ``L`` [m].
    footprint : Footprint or tuple of float, optional
        The robot whose corridor is scored, or its ``(length, width)`` [m] (default the RDK's
        0.50 × 0.40 m; ``(0, 0)`` for a point robot, which gives the paper's ``|e|``).
    max_heading_error : float
        ``θ_max`` [rad]: where a corner run's section starts.

    Raises
    ------
    ValueError
        ``L ≤ 0`` or NaN, or no run reaches the length ``L``.
    """
    from .trials import validate_trials

    if not (isinstance(length, (int, float)) and math.isfinite(length) and length > 0):
        raise ValueError(f"characteristic length L={length!r} must be a positive number of metres")
    df = validate_trials(df)
    _half_extents(footprint)
    cols = {k: [] for k in ("controller", "terrain", "run", "index", "start", "max", "kind", "duration",
                            "start_side", "max_side", "turn_path", "turn_angle")}
    no_turn = (None, math.nan)

    def add(*values) -> None:
        for key, val in zip(cols, values):
            cols[key].append(val)

    for (c, t, r), g in df.groupby(["controller", "terrain", "run"], sort=False):
        along = g["along_m"].to_numpy()
        time = g["time_s"].to_numpy()
        signed = g["cross_track_m"].to_numpy()
        e = np.abs(signed)
        heading = g["heading_error_rad"].to_numpy()
        dev = lateral_deviation(e, heading, footprint)
        left, right = lateral_reach(signed, heading, footprint)
        protocol = str(g["protocol"].iloc[0])
        if protocol in CORNER_KINDS:
            exit_kind, turn_kind = CORNER_KINDS[protocol]
            i0 = turn_end(heading, max_heading_error)
            if i0 is None:
                continue
            progress = np.maximum.accumulate(along[i0:])
            a0, a1 = progress[0], progress[0] + length
            if progress[-1] + 1e-9 < a1:
                continue
            inside = progress <= a1
            d1 = float(np.interp(a1, progress, dev[i0:]))
            t1 = float(np.interp(a1, progress, time[i0:]))
            # the outside of the turn is the side the robot arrived heading to (θ_e > 0: the left)
            out = 1 if heading[0] > 0 else -1
            sides = (right, left) if out > 0 else (left, right)  # (inside, outside)
            reach = [max(float(np.interp(a1, progress, s[i0:])), float(s[i0:][inside].max())) for s in sides]
            centre = (-out * float(signed[i0]), out * float(signed[i0]))
            # its path over the first L after the turn, in the line's frame, the outside to +y
            upto = i0 + int(np.searchsorted(progress, a1, side="right")) + 1
            window = np.column_stack([along[i0:upto], out * signed[i0:upto], out * heading[i0:upto]])
            add(c, t, r, 0, float(e[i0]), max(d1, float(dev[i0:][inside].max())), exit_kind, t1 - time[i0],
                centre, tuple(reach), window, abs(float(heading[0])))
            # the turn: how far the centre strays from the corner (the line's start) towards an
            # obstacle in the run's direction (:func:`turn_direction`) until the turn ends
            phi = turn_direction(int(r))
            cross = g["cross_track_m"].to_numpy()
            stray = max(0.0, float((along[:i0 + 1] * math.cos(phi) + cross[:i0 + 1] * math.sin(phi)).max()))
            # the path in the corner's frame, the outside of the turn to +y
            path = np.column_stack([along[:i0 + 1], out * cross[:i0 + 1], out * heading[:i0 + 1]])
            add(c, t, r, 0, 0.0, stray, turn_kind, time[i0] - time[0], (math.nan, math.nan), (math.nan, math.nan),
                path, abs(float(heading[0])))
            continue
        # positions must increase for interpolation: keep the running maximum of progress
        progress = np.maximum.accumulate(along)
        n = int(np.floor((progress[-1] + 1e-9) / length))
        kind = SECTION_OF_PROTOCOL.get(str(g["protocol"].iloc[0]), "steady")
        if kind in LINE_TRANSIENTS:  # the first section after the change of controller or ground
            n = min(n, 1)
        for k in range(n):
            a0, a1 = k * length, (k + 1) * length
            if progress[0] > a0 + 1e-9:
                continue  # the run starts after this section's beginning
            inside = (along >= a0) & (along <= a1)
            e0 = float(np.interp(a0, progress, dev))
            e1 = float(np.interp(a1, progress, dev))
            emax = max(e0, e1, float(dev[inside].max()) if inside.any() else 0.0)
            duration = float(np.interp(a1, progress, time) - np.interp(a0, progress, time))
            side0 = tuple(float(np.interp(a0, progress, s)) for s in (left, right))
            side_max = tuple(max(s0, float(np.interp(a1, progress, s)), float(s[inside].max()) if inside.any() else s0)
                             for s0, s in zip(side0, (left, right)))
            path = None
            if kind in LINE_TRANSIENTS:  # its path over the section, in the line's frame
                upto = int(np.searchsorted(progress, a1, side="right")) + 1
                path = np.column_stack([along[:upto], signed[:upto], heading[:upto]])
            add(c, t, r, k, e0, emax, kind, duration, side0, side_max, path, math.nan)
    if not cols["run"]:
        raise ValueError(f"no run reaches the characteristic length L={length} m: runs are shorter than L")
    return Sections(
        np.array(cols["controller"], dtype=object), np.array(cols["terrain"], dtype=object),
        np.array(cols["run"], dtype=np.int64), np.array(cols["index"], dtype=np.int64),
        np.array(cols["start"]), np.array(cols["max"]), float(length),
        np.array(cols["kind"], dtype=object), np.array(cols["duration"]),
        np.array(cols["start_side"], dtype=float).reshape(-1, 2), np.array(cols["max_side"], dtype=float).reshape(-1, 2),
        cols["turn_path"], np.array(cols["turn_angle"]),
    )


def raw_success(sections: Sections, controller: str | None, terrain: str, delta,
                start: str = "steady") -> tuple[np.ndarray, np.ndarray]:
    """Counts behind ``P(S̃(L); δ)``: sections that start within ``δ`` and those that also stay within it.

    ``start`` picks the sections in the middle of lines (``"steady"``), after corners (``"corner"``)
    or the turns at corners (``"turn"``); ``controller=None`` pools every controller's.

    Returns
    -------
    (n_start, n_stay) : int arrays of the shape of ``delta``
    """
    delta = np.asarray(delta, dtype=float)
    if np.any(np.isnan(delta)):
        raise ValueError("δ contains NaN")
    kinds = sections.start if sections.start is not None else np.full(len(sections.run), "steady", dtype=object)
    sel = (sections.terrain == terrain) & (kinds == start)
    if controller is not None:
        sel &= sections.controller == controller
    if not sel.any():
        raise ValueError(f"no {start} sections of controller {controller!r} on terrain {terrain!r}")
    first = sections.start_error[sel]
    stay = sections.max_error[sel]
    n_start = (first[None, :] < delta.reshape(-1, 1)).sum(axis=1).reshape(delta.shape)
    n_stay = ((stay[None, :] < delta.reshape(-1, 1)) & (first[None, :] < delta.reshape(-1, 1))).sum(axis=1).reshape(delta.shape)
    return n_start, n_stay


#: Section kinds with a two-sided table: the middle of a line, after a corner, after a switch.
SIDED_STARTS: tuple[str, ...] = ("steady", "switch", "enter")
#: The grid [m] of each side of a two-sided table (coarser than :data:`DELTA_GRID`: it is squared).
SIDED_GRID = np.round(np.concatenate([np.arange(0.005, 0.0501, 0.005), np.arange(0.06, 0.1001, 0.01),
                                      np.arange(0.12, 0.3001, 0.03), [0.4, 0.5, 0.6]]), 6)


def sided_counts(sections: Sections, controller: str | None, terrain: str, grid=SIDED_GRID,
                 start: str = "steady") -> tuple[np.ndarray, np.ndarray]:
    """Counts behind the two-sided ``P(S̃(L); δ_1, δ_2)``: of the sections that start within the
    corridor ``(−δ_2, δ_1)`` (``δ_1`` of room to the inside/left, ``δ_2`` to the outside/right:
    :attr:`Sections.start_side`), those that also stay within it (:attr:`Sections.max_side`).

    After a corner the two sides are the inside and the outside of the turn; elsewhere they are
    interchangeable (the robot is symmetric), so each section also counts mirrored and the table is
    symmetric.  On the diagonal ``δ_1 = δ_2 = δ`` the counts are those of :func:`raw_success`
    (doubled where mirrored) but for a section whose start lies between two samples either side of
    the line (each side's reach is interpolated on its own): the symmetric table is, to those, the
    two-sided one's diagonal.

    Returns
    -------
    (n_start, n_stay) : int arrays (len(grid), len(grid)), indexed ``[δ_1, δ_2]``
    """
    grid = np.asarray(grid, dtype=float)
    kinds = sections.start if sections.start is not None else np.full(len(sections.run), "steady", dtype=object)
    sel = (sections.terrain == terrain) & (kinds == start)
    if controller is not None:
        sel &= sections.controller == controller
    if not sel.any():
        raise ValueError(f"no {start} sections of controller {controller!r} on terrain {terrain!r}")
    s, m = sections.start_side[sel], sections.max_side[sel]
    if start not in CORNER_KINDS:  # mirrored: left and right are alike (not so after a corner)
        s, m = np.vstack([s, s[:, ::-1]]), np.vstack([m, m[:, ::-1]])
    below = lambda v: (v[:, None] < grid[None, :]).astype(np.int64)  # noqa: E731
    starts = (below(s[:, 0]).T @ below(s[:, 1]))
    stays = ((below(m[:, 0]) * below(s[:, 0])).T @ (below(m[:, 1]) * below(s[:, 1])))
    return starts, stays


def fit_sided_surface(grid, n_start, n_stay) -> np.ndarray:
    """The two-sided model from raw counts: non-decreasing in both clearances, in ``[0, 1]``.

    Each row and each column is fitted as :func:`fit_success_curve` fits a symmetric table (isotonic,
    linear to 0 below the smallest success, 1 beyond the largest deviation); the surface is the mean
    of the largest monotone surface below the smaller of the two fits and the smallest monotone
    surface above it (both monotone in both clearances, so their mean is too).
    """
    grid = np.asarray(grid, dtype=float)
    n_start, n_stay = np.asarray(n_start, dtype=float), np.asarray(n_stay, dtype=float)
    g = len(grid)

    def fits(starts, stays):
        out = np.zeros(g)
        if stays.max() > 0:
            out = fit_success_curve(grid, starts, stays)
        return out

    rows = np.array([fits(n_start[i], n_stay[i]) for i in range(g)])
    cols = np.array([fits(n_start[:, j], n_stay[:, j]) for j in range(g)]).T
    p = np.minimum(rows, cols)
    below = np.flip(np.minimum.accumulate(np.minimum.accumulate(np.flip(p), axis=0), axis=1))
    above = np.maximum.accumulate(np.maximum.accumulate(p, axis=0), axis=1)
    return np.clip((below + above) / 2, 0.0, 1.0)


#: The δ grid [m] of the saved success tables: fine near the line, to well past any deviation.
DELTA_GRID = np.round(np.concatenate([np.arange(0.0025, 0.1, 0.0025), np.arange(0.1, 0.6001, 0.01)]), 6)
#: The six clearances of ``rdkbook success --json``.
JSON_DELTAS = (0.02, 0.05, 0.1, 0.15, 0.2, 0.3)
DEFAULT_SUCCESS_PATH = shipped("success.csv")
SUCCESS_COLUMNS = ("controller", "terrain", "length_m", "delta_m", "n_start", "n_stay", "p_raw",
                   "p_low", "p_high", "p_model", "speed_m_s")
#: Optional columns: the section kind (``steady`` when absent), the footprint the corridor was scored
#: for, and the second side of a two-sided row.
SUCCESS_OPTIONAL_COLUMNS = ("start", "footprint_length_m", "footprint_width_m", "delta_outside_m")
#: The ``start`` of a two-sided row: its section kind and this suffix (``steady-sided`` …).
SIDED_SUFFIX = "-sided"


def clopper_pearson(k, n, confidence: float = 0.95) -> tuple[np.ndarray, np.ndarray]:
    """Exact (Clopper–Pearson) binomial confidence interval for ``k`` successes in ``n`` trials.

    ``n = 0`` gives the uninformative interval ``[0, 1]``.
    """
    from scipy.stats import beta

    k = np.asarray(k, dtype=float)
    n = np.asarray(n, dtype=float)
    alpha = 1.0 - confidence
    with np.errstate(invalid="ignore", divide="ignore"):
        low = np.where(k > 0, beta.ppf(alpha / 2, k, n - k + 1), 0.0)
        high = np.where(k < n, beta.ppf(1 - alpha / 2, k + 1, n - k), 1.0)
    return np.nan_to_num(low, nan=0.0), np.nan_to_num(high, nan=1.0)


def isotonic_increasing(y, weights) -> np.ndarray:
    """Weighted least-squares non-decreasing fit (pool-adjacent-violators)."""
    y = np.asarray(y, dtype=float)
    w = np.asarray(weights, dtype=float)
    blocks: list[list[float]] = []  # [mean, weight, count]
    for yi, wi in zip(y, w):
        blocks.append([yi, wi, 1])
        while len(blocks) > 1 and blocks[-2][0] > blocks[-1][0]:
            m2, w2, c2 = blocks.pop()
            m1, w1, c1 = blocks.pop()
            wt = w1 + w2
            blocks.append([(m1 * w1 + m2 * w2) / wt if wt > 0 else (m1 + m2) / 2, wt, c1 + c2])
    return np.concatenate([np.full(c, m) for m, _, c in blocks])


def fit_success_curve(delta, n_start, n_stay) -> np.ndarray:
    """The success model ``P(S̃(L); δ)`` from raw counts on a ``δ`` grid (paper Fig. 6).

    - Where sections stayed (``n_stay > 0``) the model is the weighted isotonic (non-decreasing)
      fit of the raw fractions ``n_stay / n_start``, weighted by ``n_start``.
    - **Below the smallest δ at which any section stayed** the raw estimate is 0 from a handful of
      sections, which would make ``log P = −∞`` and forbid the planner a clearance the robot can
      in fact use.  The model instead falls linearly from the first non-zero value to 0 at
      ``δ = 0`` — the one place where the physics does say ``P = 0`` (a segment touching an
      obstacle).  So ``log P`` is finite for every ``δ > 0``.
    - **Tail:** beyond the largest deviation any section showed, every section stayed, and the
      model is 1 (the planner's "100 % safe", §V-B); the confidence interval shows how sure 76
      sections can make us of that.

    Returns
    -------
    numpy.ndarray
        Model probabilities on ``delta``, non-decreasing, in ``[0, 1]``.
    """
    delta = np.asarray(delta, dtype=float)
    n_start = np.asarray(n_start, dtype=float)
    n_stay = np.asarray(n_stay, dtype=float)
    if delta.ndim != 1 or np.any(np.diff(delta) <= 0) or delta[0] <= 0:
        raise ValueError("δ grid must be a strictly increasing array of positive clearances")
    nonzero = np.flatnonzero(n_stay > 0)
    if nonzero.size == 0:
        raise ValueError(
            f"no section stayed within δ ≤ {delta[-1]} m: extend the δ grid or check the trial data"
        )
    first = int(nonzero[0])
    p = np.zeros_like(delta)
    with np.errstate(invalid="ignore", divide="ignore"):
        raw = n_stay[first:] / n_start[first:]
    p[first:] = isotonic_increasing(raw, n_start[first:])
    p[:first] = p[first] * delta[:first] / delta[first]
    return np.clip(p, 0.0, 1.0)


@dataclass(frozen=True)
class SuccessEstimate:
    """``P(S̃(L); δ)`` estimated from trials, with counts and confidence intervals (Fig. 6).

    Attributes
    ----------
    length : float
        ``L`` [m].
    delta : numpy.ndarray
        The δ grid [m].
    table : pandas.DataFrame
        One row per (controller, terrain, δ) with the columns of :data:`SUCCESS_COLUMNS`.
    turns : pandas.DataFrame, optional
        The corner runs' turn paths (:data:`TURN_PATH_COLUMNS`, one row per logged sample), saved
        beside the table (:func:`turns_path`).
    """

    length: float
    delta: np.ndarray
    table: "pd.DataFrame"
    turns: "pd.DataFrame | None" = None

    def model(self) -> SuccessModel:
        """The :class:`SuccessModel` the planner uses (column ``p_model``, ``speed_m_s``; the turn
        paths of :attr:`turns` when there are any)."""
        return _model_from_table(self.table, self.turns)

    def curve(self, controller: str, terrain: str, start: str = "steady") -> "pd.DataFrame":
        """The rows of one (controller, terrain) and section kind, in δ order."""
        table = self.table
        kind = table["start"] if "start" in table.columns else "steady"
        rows = table[(table["controller"] == controller) & (table["terrain"] == terrain) & (kind == start)]
        if rows.empty:
            raise ValueError(f"no estimate for controller {controller!r} on terrain {terrain!r}")
        return rows.sort_values("delta_m")


def estimate_success(trials, length: float = 1.0, delta=DELTA_GRID, confidence: float = 0.95,
                     footprint=None, max_heading_error: float = MAX_HEADING_ERROR,
                     sided: bool = True) -> SuccessEstimate:
    """Estimate ``P(S̃(L); δ)`` for every (controller, terrain) of a trial table (paper §IV-B, §V-A).

    Every run is cut into sections of length ``L`` (:func:`cut_sections`, scored on the
    footprint's lateral deviation ``e′``); at each ``δ`` the estimate is the fraction of the
    sections that start within ``δ`` of the line which stay within ``δ`` over their whole length,
    with a Clopper–Pearson interval, and the model of :func:`fit_success_curve` — separately for
    sections in the middle of a line (``start = "steady"``) and, when the table has ``corner``
    runs, for the first section after a corner (``start = "corner"``).  Steady speeds are those of
    Table II (:func:`rdkbook.risk.trials.summarize_trials`); a corner row's speed is ``L`` over the
    mean time of its sections, from the end of the turn in place.  With ``sided`` (default) the
    steady, corner and switch sections also get a **two-sided** table on :data:`SIDED_GRID` squared
    (``start`` ``steady-sided`` …, the room on the inside in ``delta_m`` and on the outside in
    ``delta_outside_m``: :func:`sided_counts`, :func:`fit_sided_surface`).

    Raises
    ------
    ValueError
        A malformed trial table (see :func:`rdkbook.risk.trials.validate_trials`), ``L ≤ 0``, runs
        shorter than ``L``, or a ``δ`` grid with NaN or non-positive values.
    """
    import pandas as pd

    from .trials import summarize_trials

    delta = np.asarray(delta, dtype=float)
    if delta.ndim != 1 or delta.size == 0:
        raise ValueError("δ grid must be a non-empty 1-D array")
    if np.any(np.isnan(delta)):
        raise ValueError("δ grid contains NaN")
    if delta[0] <= 0 or np.any(np.diff(delta) <= 0):
        raise ValueError("δ grid must be strictly increasing and positive")
    a, b = _half_extents(footprint)
    sections = cut_sections(trials, length, footprint, max_heading_error)
    speeds = summarize_trials(trials)["speeds"]
    frames = []
    combos = dict.fromkeys(zip(sections.controller, sections.terrain))
    for start in SECTION_STARTS:
        for controller, terrain in combos:
            sel = (sections.controller == controller) & (sections.terrain == terrain) & (sections.start == start)
            if not sel.any():
                if start == "steady":
                    raise ValueError(f"no steady sections of controller {controller!r} on terrain {terrain!r}")
                continue
            # the turn does not depend on the line after it: every corner run on the terrain counts
            n_start, n_stay = raw_success(sections, None if start in TURN_STARTS else controller, terrain, delta,
                                          start)
            low, high = clopper_pearson(n_stay, n_start, confidence)
            with np.errstate(invalid="ignore", divide="ignore"):
                raw = np.where(n_start > 0, n_stay / np.maximum(n_start, 1), np.nan)
            speed = (speeds[controller][terrain] if start not in CORNER_KINDS
                     else float(length / np.mean(sections.duration[sel])))
            frames.append(pd.DataFrame({
                "controller": controller, "terrain": terrain, "length_m": float(length), "delta_m": delta,
                "n_start": n_start.astype(np.int64), "n_stay": n_stay.astype(np.int64), "p_raw": raw,
                "p_low": low, "p_high": high, "p_model": fit_success_curve(delta, n_start, n_stay),
                "speed_m_s": speed, "start": start, "footprint_length_m": 2 * a, "footprint_width_m": 2 * b,
            }))
            if sided and start in SIDED_STARTS:
                frames.append(_sided_rows(sections, controller, terrain, start, float(length), speed, confidence,
                                          (2 * a, 2 * b)))
    return SuccessEstimate(float(length), delta, pd.concat(frames, ignore_index=True), _turn_rows(sections))


def _turn_rows(sections) -> "pd.DataFrame | None":
    """Every logged sample of the sections' paths (:data:`PATH_STARTS`) as one table: each path's
    kind, terrain, controller, run and turn repeated over its samples (None without any path)."""
    import pandas as pd

    idx = np.flatnonzero(np.isin(sections.start, PATH_STARTS))
    if not idx.size:
        return None
    paths = [np.asarray(sections.turn_path[i], dtype=float).reshape(-1, 3) for i in idx]
    counts = [len(path) for path in paths]
    xyz = np.concatenate(paths)
    each = lambda values: np.repeat(np.asarray(values)[idx], counts)  # noqa: E731
    return pd.DataFrame({"start": each(sections.start), "terrain": each(sections.terrain),
                         "controller": each(sections.controller), "run": each(sections.run).astype(np.int64),
                         "turn_rad": each(sections.turn_angle).astype(float), "x_m": xyz[:, 0], "y_m": xyz[:, 1],
                         "theta_rad": xyz[:, 2]})


def _sided_rows(sections, controller, terrain, start, length, speed, confidence, footprint):
    """The two-sided rows of one section kind (:func:`sided_counts`, :func:`fit_sided_surface`)."""
    import pandas as pd

    n_start, n_stay = sided_counts(sections, controller, terrain, SIDED_GRID, start)
    low, high = clopper_pearson(n_stay, n_start, confidence)
    with np.errstate(invalid="ignore", divide="ignore"):
        raw = np.where(n_start > 0, n_stay / np.maximum(n_start, 1), np.nan)
    inside, outside = np.meshgrid(SIDED_GRID, SIDED_GRID, indexing="ij")
    return pd.DataFrame({
        "controller": controller, "terrain": terrain, "length_m": length, "delta_m": inside.ravel(),
        "n_start": n_start.ravel().astype(np.int64), "n_stay": n_stay.ravel().astype(np.int64),
        "p_raw": raw.ravel(), "p_low": np.asarray(low).ravel(), "p_high": np.asarray(high).ravel(),
        "p_model": fit_sided_surface(SIDED_GRID, n_start, n_stay).ravel(), "speed_m_s": speed,
        "start": start + SIDED_SUFFIX, "footprint_length_m": footprint[0], "footprint_width_m": footprint[1],
        "delta_outside_m": outside.ravel(),
    })


def sorted_unique(values) -> np.ndarray:
    """``np.unique(values)`` of a real array (its sorted distinct values, one NaN for all NaNs), by
    sorting: ``np.unique`` without indices asks ``np.ma.is_masked`` first, which imports ``numpy.ma``
    (40–160 ms, longer than planning Example 1) on ``rdkbook plan``'s path."""
    a = np.sort(np.asarray(values).ravel())
    if a.dtype.kind not in "biuf":
        raise TypeError(f"sorted_unique takes a real array, got dtype {a.dtype}")
    keep = np.empty(a.size, dtype=bool)
    keep[:1] = True
    np.not_equal(a[1:], a[:-1], out=keep[1:])
    if a.dtype.kind == "f" and a.size and np.isnan(a[-1]):  # NaNs sort last: keep the first
        keep[int(np.searchsorted(a, np.nan)) + 1:] = False
    return a[keep]


def _sided_square(sided: dict, entry: dict, grid, key: tuple, inside, outside, p, n_start):
    """One ``(start, controller, terrain)`` group of two-sided rows (either reader's columns, as
    sequences) into ``sided[key]`` (P on the square grid) and ``entry[key]`` (the share of sections
    starting in each corridor); returns the grid, which every group must share."""
    start, c, t = key
    inside, outside = np.asarray(inside, dtype=float), np.asarray(outside, dtype=float)
    g = sorted_unique(inside)
    if grid is None:
        grid = g
    if not (np.array_equal(g, grid) and np.array_equal(sorted_unique(outside), g) and len(inside) == g.size ** 2):
        raise ValueError(f"the two-sided rows of ({start}, {c}, {t}) must fill one square grid")
    at = (np.searchsorted(g, inside), np.searchsorted(g, outside))
    p2, n2 = np.empty((g.size, g.size)), np.empty((g.size, g.size))
    p2[at] = np.asarray(p, dtype=float)
    n2[at] = np.asarray(n_start, dtype=float)
    sided[(start.removesuffix(SIDED_SUFFIX), c, t)] = p2
    entry[(start.removesuffix(SIDED_SUFFIX), c, t)] = n2 / max(n2[-1, -1], 1.0)
    return grid


def _model_from_table(table, turns=None) -> SuccessModel:
    lengths = table["length_m"].unique()
    if len(lengths) != 1:
        raise ValueError(f"a success table must have one characteristic length, found {sorted(map(float, lengths))}")
    starts = table["start"].astype(str) if "start" in table.columns else None
    allowed = SECTION_STARTS + tuple(s + SIDED_SUFFIX for s in SIDED_STARTS)
    if starts is not None and not starts.isin(allowed).all():
        bad = starts[~starts.isin(allowed)].iloc[0]
        raise ValueError(f"column 'start' has {bad!r}; expected one of {', '.join(allowed)}")
    is_sided = starts.str.endswith(SIDED_SUFFIX) if starts is not None else np.zeros(len(table), dtype=bool)
    if is_sided.any() and "delta_outside_m" not in table.columns:
        raise ValueError("two-sided rows need the column delta_outside_m")
    tables = {k: ({}, {}) for k in SECTION_STARTS}
    grid = None
    one = table[~np.asarray(is_sided)]
    groups = one.assign(start=starts[~np.asarray(is_sided)] if starts is not None else "steady").groupby(
        ["start", "controller", "terrain"], sort=False)
    for (start, c, t), rows in groups:
        rows = rows.sort_values("delta_m")
        d = rows["delta_m"].to_numpy(dtype=float)
        if grid is None:
            grid = d
        elif not np.array_equal(grid, d):
            raise ValueError(f"the δ grid of ({c}, {t}) differs from the others")
        tables[start][0][(c, t)] = rows["p_model"].to_numpy(dtype=float)
        tables[start][1][(c, t)] = float(rows["speed_m_s"].iloc[0])
    sided, sided_grid, entry = {}, None, {}
    for (start, c, t), rows in table[np.asarray(is_sided)].groupby(["start", "controller", "terrain"], sort=False):
        sided_grid = _sided_square(sided, entry, sided_grid, (start, c, t), rows["delta_m"], rows["delta_outside_m"],
                                   rows["p_model"], rows["n_start"])
    (p, speeds), (corner_p, corner_speeds), (turn_p, _) = tables["steady"], tables["corner"], tables["turn"]
    strays = _turn_paths_of(turns) if turns is not None and len(turns) else None
    return SuccessModel(float(lengths[0]), grid, p, speeds, corner_p or None, corner_speeds or None, turn_p or None,
                        tables["switch"][0] or None, sided or None, sided_grid, strays, entry or None)



def _turn_paths_of(turns) -> dict:
    """:attr:`SuccessModel.turn_paths` from a turn-path table (a DataFrame in :data:`TURN_PATH_COLUMNS`)."""
    strays = {}
    for (start, terrain), g in turns.groupby(["start", "terrain"], sort=False):
        if start in TURN_STARTS:  # a turn does not depend on the line after it: pooled
            strays[(str(start), str(terrain))] = TurnPaths.from_table(g)
        else:
            for controller, h in g.groupby("controller", sort=False):
                strays[(str(start), str(controller), str(terrain))] = TurnPaths.from_table(h)
    return strays


def _codes(values: list, distinct: list) -> np.ndarray:
    """Which of ``distinct`` each of ``values`` is (every value among them), as integers."""
    index = {v: j for j, v in enumerate(distinct)}
    return np.fromiter(map(index.__getitem__, values), dtype=np.int64, count=len(values))


def _model_from_columns(columns: dict, turn_paths=None) -> SuccessModel:
    """:func:`_model_from_table` without pandas: the same :class:`SuccessModel` from a success table
    given as columns of text, one value per row (``math.nan`` where a field is missing; every column
    of the table, ``start`` and ``delta_outside_m`` optional), and the turn paths as they are.

    The one-sided rows of each (section kind, controller, terrain), in the order they first appear,
    sorted by ``δ``, every group on the same ``δ`` grid; the two-sided rows of each (kind, controller,
    terrain) filling one square grid (:data:`SIDED_SUFFIX`).  Rows whose controller or terrain is
    missing belong to no group, as in pandas' ``groupby``.
    """
    lengths = list(dict.fromkeys(np.asarray(columns["length_m"], dtype=float).tolist()))
    if len(lengths) != 1:
        raise ValueError(f"a success table must have one characteristic length, found {sorted(lengths)}")
    n = len(columns["length_m"])
    starts = list(columns["start"]) if "start" in columns else ["steady"] * n
    allowed = SECTION_STARTS + tuple(s + SIDED_SUFFIX for s in SIDED_STARTS)
    kinds = list(dict.fromkeys(starts))  # the distinct starts, in the order they first appear
    bad = [s for s in kinds if s not in allowed]
    if "start" in columns and bad:
        raise ValueError(f"column 'start' has {bad[0]!r}; expected one of {', '.join(allowed)}")
    is_sided = np.asarray([s.endswith(SIDED_SUFFIX) for s in kinds], dtype=bool)[_codes(starts, kinds)]
    if is_sided.any() and "delta_outside_m" not in columns:
        raise ValueError("two-sided rows need the column delta_outside_m")
    # each (start, controller, terrain)'s rows in the table's order, the groups in the order they first appear
    keys = list(zip(starts, columns["controller"], columns["terrain"]))
    distinct = list(dict.fromkeys(keys))
    code = _codes(keys, distinct)
    by_key = np.argsort(code, kind="stable")
    edges = np.concatenate([[0], np.cumsum(np.bincount(code, minlength=len(distinct)))]).tolist()
    one_groups: dict[tuple, list[int]] = {}
    sided_groups: dict[tuple, list[int]] = {}
    for j, key in enumerate(distinct):
        if isinstance(key[1], float) or isinstance(key[2], float):  # missing: no group
            continue
        (sided_groups if key[0].endswith(SIDED_SUFFIX) else one_groups)[key] = by_key[edges[j]:edges[j + 1]].tolist()
    one = np.flatnonzero(~is_sided).tolist()
    delta_all = np.full(n, np.nan)
    delta_all[one] = np.asarray([columns["delta_m"][i] for i in one], dtype=float)
    tables = {k: ({}, {}) for k in SECTION_STARTS}
    grid = None
    for (start, c, t), rows in one_groups.items():
        rows = np.asarray(rows)[np.argsort(delta_all[rows], kind="stable")]
        d = delta_all[rows]
        if grid is None:
            grid = d
        elif not np.array_equal(grid, d):
            raise ValueError(f"the δ grid of ({c}, {t}) differs from the others")
        tables[start][0][(c, t)] = np.asarray([columns["p_model"][i] for i in rows], dtype=float)
        tables[start][1][(c, t)] = float(columns["speed_m_s"][rows[0]])
    sided, sided_grid, entry = {}, None, {}
    for key, rows in sided_groups.items():
        sided_grid = _sided_square(sided, entry, sided_grid, key, *([columns[name][i] for i in rows] for name in
                                                                     ("delta_m", "delta_outside_m", "p_model", "n_start")))
    (p, speeds), (corner_p, corner_speeds), (turn_p, _) = tables["steady"], tables["corner"], tables["turn"]
    return SuccessModel(float(lengths[0]), grid, p, speeds, corner_p or None, corner_speeds or None, turn_p or None,
                        tables["switch"][0] or None, sided or None, sided_grid, turn_paths, entry or None)

#: The columns of a turn-stray table (:attr:`SuccessEstimate.turns`).
TURN_PATH_COLUMNS = ("start", "terrain", "controller", "run", "turn_rad", "x_m", "y_m", "theta_rad")
#: The section kinds whose paths a success table keeps: the turns, the first ``L`` after a corner of
#: every kind, and after a switch (:meth:`SuccessModel.transient_runs`).
PATH_STARTS: tuple[str, ...] = TURN_STARTS + tuple(exit for exit, _ in CORNER_KINDS.values()) + LINE_TRANSIENTS


@dataclass(frozen=True, eq=False)
class TurnPaths:
    """The corner runs' turn paths of one kind and terrain: every logged sample from arriving at the
    corner to the end of the turn, in the corner's frame (:attr:`Sections.turn_path`).

    Attributes
    ----------
    angle : float array (r,)
        Each run's turn [rad].
    run : int array (m,)
        Which run (0 … r − 1) each sample belongs to.
    x, y, theta : float arrays (m,)
        The samples.
    trials : tuple of (str, int), optional
        Each run's trial: its controller and its run id in the trials (``None`` when not known), so
        that a corner's turn and the walk after it can be taken from the same runs
        (:meth:`of_trials`).
    """

    angle: np.ndarray
    run: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    trials: tuple | None = None

    @classmethod
    def from_table(cls, rows) -> "TurnPaths":
        keys = list(dict.fromkeys(zip(rows["controller"], rows["run"])))
        index = {k: i for i, k in enumerate(keys)}
        first = rows.groupby(["controller", "run"], sort=False)["turn_rad"].first()
        return cls(np.array([first[k] for k in keys], dtype=float),
                   np.array([index[k] for k in zip(rows["controller"], rows["run"])], dtype=np.int64),
                   rows["x_m"].to_numpy(dtype=float), rows["y_m"].to_numpy(dtype=float),
                   rows["theta_rad"].to_numpy(dtype=float), tuple((str(c), int(r)) for c, r in keys))

    @classmethod
    def from_columns(cls, controller, run, turn, x, y, theta, names=None) -> "TurnPaths":
        """:meth:`from_table` with numpy: the same arrays from one group's columns (``controller``
        as integer codes, ``names`` the controller of each code), without a Python loop over the
        samples."""
        key = np.asarray(controller, dtype=np.int64) * (int(np.max(run, initial=0)) + 1) + np.asarray(run)
        _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
        order = np.argsort(first, kind="stable")  # the runs in the order they first appear
        rank = np.empty_like(order)
        rank[order] = np.arange(len(order))
        turn = np.asarray(turn, dtype=float)
        angle = np.full(len(order), np.nan)
        known = ~np.isnan(turn)  # pandas' first(): each run's first turn that is not missing
        runs, first_known = np.unique(inverse[known], return_index=True)
        angle[rank[runs]] = turn[np.flatnonzero(known)[first_known]]
        trials = None
        if names is not None:  # each run's (controller, run id), in the order the runs first appear
            codes = np.asarray(controller, dtype=np.int64)[first[order]].tolist()
            ids = np.asarray(run)[first[order]].tolist()
            trials = tuple((str(names[c]), int(r)) for c, r in zip(codes, ids))
        return cls(angle, rank[inverse].astype(np.int64), np.asarray(x, dtype=float), np.asarray(y, dtype=float),
                   np.asarray(theta, dtype=float), trials)

    @property
    def runs(self) -> int:
        return len(self.angle)

    def near(self, turn: float) -> "TurnPaths":
        """The runs whose turn is the trials' angle nearest ``turn`` (22.5° classes)."""
        classes = sorted_unique(np.round(np.degrees(self.angle) / 22.5) * 22.5)
        nearest = classes[np.argmin(np.abs(classes - math.degrees(abs(turn))))]
        keep = np.flatnonzero(np.abs(np.degrees(self.angle) - nearest) < 11.25)
        return self._subset(keep)

    def of_trials(self, trials) -> "TurnPaths":
        """The runs among ``trials`` (``(controller, run id)`` pairs), in this table's order (none when
        the runs' trials are not known)."""
        wanted = set(trials)
        mine = self.trials or ()
        return self._subset(np.asarray([i for i, t in enumerate(mine) if t in wanted], dtype=np.int64))

    def _subset(self, keep: np.ndarray) -> "TurnPaths":
        """Runs ``keep`` (indices, in order) renumbered 0 … k − 1."""
        new = -np.ones(self.runs, dtype=np.int64)
        new[keep] = np.arange(len(keep))
        samples = np.isin(self.run, keep)
        trials = None if self.trials is None else tuple(self.trials[i] for i in keep.tolist())
        return TurnPaths(self.angle[keep], new[self.run[samples]], self.x[samples], self.y[samples],
                         self.theta[samples], trials)


def turns_path(path: str | Path) -> Path:
    """Where a success table's turn paths live: ``success.csv`` → ``success_turns.csv`` beside it."""
    path = Path(path)
    return path.with_name(f"{path.stem}_turns{path.suffix}")


def write_success(estimate: SuccessEstimate, path: str | Path) -> Path:
    """Save a success table as CSV (atomically; the schema is documented in ``data/SUCCESS.md``), and
    its turn paths beside it (:func:`turns_path`) when it has any.  ``path`` has no default, as
    :func:`rdkbook.risk.trials.write_trials`'s has none: the shipped tables are rewritten only by a
    regeneration that names them."""
    from ..io import write_csv_atomic

    if estimate.turns is not None:
        write_csv_atomic(estimate.turns.loc[:, list(TURN_PATH_COLUMNS)], turns_path(path), "%.6g")
    return write_csv_atomic(estimate.table, path, "%.6g")


def _success_text(path: Path) -> str:
    """The text of a success table file, after the checks both readers share: it exists, is text,
    is not empty and is comma-separated."""
    from ..io import check_csv_delimiter, header_line, read_text_file

    if not path.exists() and not path.is_dir():
        raise FileNotFoundError(f"no success table at {path}; run `rdkbook success` to make one")
    text = read_text_file(path, "success table (CSV)")
    if not text.strip():
        raise ValueError(f"{path}: the file is empty; expected a success table (see data/SUCCESS.md)")
    check_csv_delimiter(header_line(text), str(path), SUCCESS_COLUMNS)
    return text


def _check_success_columns(path: Path, columns, n_rows: int) -> None:
    missing = [c for c in SUCCESS_COLUMNS if c not in columns]
    if missing:
        raise ValueError(f"{path}: missing column(s) {', '.join(missing)}; expected {', '.join(SUCCESS_COLUMNS)}")
    if n_rows == 0:
        raise ValueError(f"{path}: the success table has no rows")


def _check_turn_columns(path: Path, columns) -> None:
    missing = [c for c in TURN_PATH_COLUMNS if c not in columns]
    if missing:
        raise ValueError(f"{path}: missing column(s) {', '.join(missing)}")


def read_success(path: str | Path = DEFAULT_SUCCESS_PATH) -> SuccessEstimate:
    """Load a success table saved by :func:`write_success` (or written by hand in its schema)."""
    import io

    import pandas as pd

    path = Path(path)
    text = _success_text(path)
    try:
        table = pd.read_csv(io.StringIO(text))
    except pd.errors.ParserError as exc:
        detail = str(exc).strip().splitlines()[-1]
        raise ValueError(f"{path}: not a well-formed CSV table ({detail})") from None
    _check_success_columns(path, table.columns, len(table))
    turns = None
    if turns_path(path).is_file():
        turns = pd.read_csv(turns_path(path))
        _check_turn_columns(turns_path(path), turns.columns)
    try:
        model = _model_from_table(table, turns)  # validates probabilities, monotonicity and speeds
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{path}: {exc}") from None
    return SuccessEstimate(model.length, model.delta, table, turns)


class TurnPathsOnDemand(Mapping):
    """:attr:`SuccessModel.turn_paths` read from a turn-path file (:func:`turns_path`) the first time
    anyone looks at them (:meth:`SuccessModel.turn_runs`, :meth:`SuccessModel.transient_runs`, a
    plan's promise of its turns and transients): the same mapping as :func:`read_success` builds,
    without pandas.  The file is indexed when first looked at and each group's numbers parsed when the
    group is first asked for (:class:`rdkbook.risk.turn_file.TurnFile`): a plan's promise needs a few
    of the shipped file's 84 groups."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self._file = None
        self._paths: dict = {}

    def _index(self):
        if self._file is None:
            from .turn_file import TurnFile

            self._file = TurnFile(self.path, TURN_STARTS, _MISSING_TEXT)
        return self._file

    @property
    def loaded(self) -> bool:
        """Whether the file has been read (indexed)."""
        return self._file is not None

    def __getitem__(self, key) -> TurnPaths:
        if key not in self._paths:
            codes, v = self._index().columns(key)  # KeyError for a group the file lacks
            self._paths[key] = TurnPaths.from_columns(codes, v["run"], v["turn_rad"], v["x_m"], v["y_m"], v["theta_rad"],
                                                      self._index().controller_names)
        return self._paths[key]

    def __contains__(self, key) -> bool:
        return key in self._index().groups

    def __iter__(self):
        return iter(self._index().groups)

    def __len__(self) -> int:
        return len(self._index().groups)


#: The texts ``pandas.read_csv`` reads as a missing value by default (:func:`load_success_model` too).
_MISSING_TEXT = frozenset({"", "#N/A", "#N/A N/A", "#NA", "-1.#IND", "-1.#QNAN", "-NaN", "-nan", "1.#IND",
                           "1.#QNAN", "<NA>", "N/A", "NA", "NULL", "NaN", "None", "n/a", "nan", "null"})


def load_success_model(path: str | Path = DEFAULT_SUCCESS_PATH) -> SuccessModel:
    """The planner's :class:`SuccessModel` from a saved success table (no simulation needed).

    The same model as ``read_success(path).model()`` and the same errors, read with the standard
    library's ``csv`` instead of pandas: ``rdkbook plan`` needs the model, not the table, and
    pandas takes longer to import than the planner takes to plan a small map.  The turn paths beside
    the table are read when first used (:class:`TurnPathsOnDemand`), without pandas.

    A process reads each table once: the model is kept by the files' identity (the table's and its
    turn paths' resolved path, size and modification time), so planning many maps with one table
    (chapter 09, ``validate --generated``) does not parse its turn paths again for each map, and an
    edited table is read afresh."""
    path = Path(path)
    return _load_success_model(_file_identity(path), _file_identity(turns_path(path)), path)


def _file_identity(path: Path) -> tuple:
    try:
        st = path.resolve().stat()
    except OSError:  # missing: read_success says so (the turn paths are optional)
        return (str(path), None)
    return (str(path.resolve()), st.st_size, st.st_mtime_ns)


@functools.lru_cache(maxsize=8)
def _load_success_model(table: tuple, turns: tuple, path: Path) -> SuccessModel:
    """The model of the table at ``path`` (the files' identities ``table`` and ``turns`` key the
    cache): :func:`load_success_model`'s reading, with ``csv``."""
    import csv

    from .csv_bytes import plain_columns

    import copy

    from .table_cache import cache_key, recall, remember

    path = Path(path)
    text = _success_text(path)
    key = cache_key("success", text.encode())
    model = recall(key)  # the same table read by an earlier process (rdkbook.risk.table_cache)
    if not isinstance(model, SuccessModel):
        model = None
        plain = plain_columns(text, _MODEL_NUMBERS, _MODEL_TEXTS, _MISSING_TEXT)
        header, n_rows, columns = plain if plain is not None else _csv_columns(path, text)
        _check_success_columns(path, header, n_rows)
    turn_paths = None
    if turns_path(path).is_file():
        with open(turns_path(path), newline="") as f:
            _check_turn_columns(turns_path(path), next(csv.reader(f), []))
        turn_paths = TurnPathsOnDemand(turns_path(path))
    if model is None:
        try:
            model = _model_from_columns(columns, None)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{path}: {exc}") from None
        remember(key, model)
        model = copy.copy(model)  # the table's own, to give its turn paths (the kept one has none)
    object.__setattr__(model, "turn_paths", turn_paths)  # a fresh object: its own, unpickled or copied
    return model


#: The columns of a success table :func:`_model_from_columns` reads: numbers, and texts.
_MODEL_NUMBERS = ("length_m", "delta_m", "p_model", "speed_m_s", "n_start", "delta_outside_m")
_MODEL_TEXTS = ("controller", "terrain", "start")


def _csv_columns(path: Path, text: str) -> tuple[list[str], int, dict[str, list]]:
    """``(header, number of rows, columns)`` of a success table read with ``csv``: the columns
    :func:`_model_from_columns` reads, one text per row, ``math.nan`` for a missing-value text (any
    table; :func:`rdkbook.risk.csv_bytes.plain_columns` reads a plain one faster, the same columns)."""
    import csv
    import io

    rows = [row for row in csv.reader(io.StringIO(text)) if row and not (len(row) == 1 and not row[0].strip())]
    header, rows = rows[0], rows[1:]
    if rows and max(map(len, rows)) > len(header):
        line_of = [i for i, line in enumerate(text.splitlines(), start=1) if line.strip()][1:]
        line, row = next((line, row) for row, line in zip(rows, line_of) if len(row) > len(header))
        raise ValueError(f"{path}: not a well-formed CSV table (Error tokenizing data. C error: Expected "
                         f"{len(header)} fields in line {line}, saw {len(row)})")
    if rows and min(map(len, rows)) < len(header):  # a short row: its missing fields are missing values
        rows = [row + [""] * (len(header) - len(row)) for row in rows]
    fields = dict(zip(header, zip(*rows))) if rows else {}
    columns = {}
    for name in _MODEL_NUMBERS + _MODEL_TEXTS:
        if name in fields:
            values = fields[name]
            if not _MISSING_TEXT.isdisjoint(values):
                values = [math.nan if v in _MISSING_TEXT else v for v in values]
            columns[name] = list(values)
    return header, len(rows), columns


def trajectory_success(log_p) -> tuple[float, float]:
    """Eq. 7: ``P(S_cor) ≥ ∏ P(S̃_i)``, computed in log space.

    Returns
    -------
    (log_p, p) : the sum of the segments' ``log P(S̃_i)`` and its exponential.
    """
    total = float(np.sum(np.asarray(log_p, dtype=float)))
    return total, math.exp(total) if total > -745 else 0.0


def controller_crossover(model: SuccessModel, mu: float, terrain: str, length: float = 1.0,
                         delta=np.linspace(0.005, 0.5, 1000), slow: str = "slow", fast: str = "fast") -> float | None:
    """The clearance below which the slow controller's ``J`` beats the fast one's (eq. 9).

    Returns the largest ``δ`` on the grid at which ``J(slow) < J(fast)``, or ``None`` if the fast
    controller is better everywhere on the grid.
    """
    mu = check_mu(mu)
    delta = np.asarray(delta, dtype=float)
    j = {}
    for c in (slow, fast):
        j[c] = length / model.speed(c, terrain) - mu * model.log_p(c, terrain, delta, np.full_like(delta, length))
    better = np.flatnonzero(j[slow] < j[fast])
    return float(delta[better[-1]]) if better.size else None


def corner_transient(trials, split: float = 0.5, length: float = 1.0, footprint=None,
                     max_heading_error: float = MAX_HEADING_ERROR) -> "pd.DataFrame":
    """How long a corner lasts: the median largest ``e′`` [m] over the first ``split`` metres after
    the turn in place (``corner_first``), over the next ``length − split`` metres (``corner_second``),
    and over the same stretch ``[split, length]`` of the steady runs (``steady``), per controller
    and terrain.

    The planner prices a corner's exit (about ``split`` = 0.5 m, :class:`rdkbook.planning.lattice.LatticeParams`)
    with the post-corner table and everything after it with the steady one; where ``corner_second``
    is well above ``steady`` the corner's deviation outlasts the exit (the controller's rise time is
    3 s, §III-C), and a passage that narrows within ``length`` of a corner is riskier than planned.

    Raises
    ------
    ValueError
        ``0 < split < length`` does not hold, or the table has no corner runs.
    """
    import pandas as pd

    from .trials import validate_trials

    if not (0 < split < length and math.isfinite(length)):
        raise ValueError(f"need 0 < split < length, got split={split!r} m, length={length!r} m")
    df = validate_trials(trials)
    if "corner" not in set(df["protocol"]):
        raise ValueError("the trial table has no corner runs (protocol 'corner')")
    worst: dict = {}
    for (c, t, r), g in df.groupby(["controller", "terrain", "run"], sort=False):
        along = g["along_m"].to_numpy()
        heading = g["heading_error_rad"].to_numpy()
        dev = lateral_deviation(np.abs(g["cross_track_m"].to_numpy()), heading, footprint)
        entry = worst.setdefault((c, t), {"corner_first": [], "corner_second": [], "steady": []})
        if str(g["protocol"].iloc[0]) == "corner":
            i0 = turn_end(heading, max_heading_error)
            if i0 is None:
                continue
            a = along - along[i0]
            after = np.arange(len(a)) >= i0
            first, second = after & (a <= split), after & (a >= split) & (a <= length)
            if first.any() and second.any() and a[after].max() >= length - 1e-9:
                entry["corner_first"].append(dev[first].max())
                entry["corner_second"].append(dev[second].max())
        elif str(g["protocol"].iloc[0]) == "steady":
            stretch = (along >= split) & (along <= length)
            if stretch.any():
                entry["steady"].append(dev[stretch].max())
    rows = [{"controller": c, "terrain": t, **{k: float(np.median(v)) if v else math.nan for k, v in e.items()}}
            for (c, t), e in worst.items()]
    return pd.DataFrame(rows)
