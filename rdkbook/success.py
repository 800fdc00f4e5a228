"""Success models and the planning cost (paper §IV-B, §IV-C, eqs. 5–9, Fig. 6).

A :class:`SuccessModel` holds, for every controller κ and terrain ρ, the probability
``P_κ,ρ(S̃(L); δ)`` that the robot, starting within ``δ`` of a line, stays within ``δ`` of it for
a characteristic length ``L`` (the paper's Fig. 6, ``L = 1 m``), tabulated on a grid of ``δ``,
and the controller's speed on that terrain (Table II).  Eq. 8 scales it to any segment length,
``P(S̃(l)) ≈ P(S̃(L))^(l/L)``, and eq. 9 turns it into the additive cost
``J_i = t_i − μ log P(S̃_i)`` that the planner minimises, choosing the best controller per segment.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["SuccessModel", "SegmentCosts", "segment_costs", "check_mu", "Sections", "cut_sections", "raw_success"]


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
    delta : array, shape (n,)
        Strictly increasing grid of clearances ``δ > 0`` [m].
    p : dict[(str, str), array (n,)]
        ``P(S̃(L))`` at each ``δ`` for each ``(controller, terrain)``; non-decreasing in ``δ``,
        within ``[0, 1]``.  Between grid points it is interpolated linearly; below the first point
        linearly down to 0 at ``δ = 0``; beyond the last it keeps the last value.
    speeds : dict[(str, str), float]
        Mean speed [m/s] of each controller on each terrain (Table II).
    """

    length: float
    delta: np.ndarray
    p: dict
    speeds: dict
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

    # ------------------------------------------------------------------ queries
    def speed(self, controller: str, terrain: str) -> float:
        """Mean speed ``v(κ, ρ)`` [m/s]."""
        self._check(controller, terrain)
        return float(self.speeds[(controller, terrain)])

    def p_length(self, controller: str, terrain: str, clearance) -> np.ndarray:
        """``P(S̃(L); δ)`` at the model's own length ``L`` (Fig. 6), for an array of ``δ``."""
        self._check(controller, terrain)
        clearance = np.asarray(clearance, dtype=float)
        if np.any(np.isnan(clearance)):
            raise ValueError("clearance δ contains NaN")
        grid = np.concatenate([[0.0], self.delta])
        table = np.concatenate([[0.0], self.p[(controller, terrain)]])
        return np.where(clearance <= 0, 0.0, np.interp(clearance, grid, table))

    def log_p(self, controller: str, terrain: str, clearance, length) -> np.ndarray:
        """``log P(S̃(l); δ)`` for segments of length ``l`` (eq. 8: ``(l/L) log P(S̃(L))``).

        ``-inf`` where the probability is 0 (``δ ≤ 0``: the segment touches an obstacle).
        """
        length = np.asarray(length, dtype=float)
        if np.any(np.isnan(length)) or np.any(length < 0):
            raise ValueError("segment lengths must be ≥ 0 and not NaN")
        p = self.p_length(controller, terrain, clearance)
        with np.errstate(divide="ignore"):
            logp = np.log(p)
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


@dataclass(frozen=True)
class SegmentCosts:
    """Eq. 9 costs of many segments, each with its best controller.

    Attributes (arrays of the segments' shape)
    ----------
    cost : J = t − μ log P of the best controller (``inf`` where no controller can succeed)
    controller : index into ``model.controllers`` of the best controller
    time : t = l / v(κ*, ρ) [s]
    log_p : log P(S̃_i) of the best controller
    """

    cost: np.ndarray
    controller: np.ndarray
    time: np.ndarray
    log_p: np.ndarray


def segment_costs(model: SuccessModel, mu: float, length, terrain, clearance) -> SegmentCosts:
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
        inv_speed = np.array([1.0 / model.speed(controller, t) for t in model.terrains])
        time = length * inv_speed[terrain]
        logp = np.full(shape, -np.inf)
        for ti, t in enumerate(model.terrains):
            sel = np.broadcast_to(terrain == ti, shape)
            if sel.any():
                logp[sel] = model.log_p(controller, t, np.broadcast_to(clearance, shape)[sel],
                                        np.broadcast_to(length, shape)[sel])
        with np.errstate(invalid="ignore"):
            cost = time - mu * logp if mu > 0 else time + np.where(np.isneginf(logp), np.inf, 0.0)
        better = cost < best_cost
        best_cost = np.where(better, cost, best_cost)
        best_ctrl = np.where(better, ci, best_ctrl).astype(np.int8)
        best_time = np.where(better, time, best_time)
        best_logp = np.where(better, logp, best_logp)
    return SegmentCosts(best_cost, best_ctrl, best_time, best_logp)


# --------------------------------------------------------------------------- estimation from trials
@dataclass(frozen=True)
class Sections:
    """The characteristic-length sections of a trial table (paper §V-A).

    Every run is cut into consecutive sections ``[kL, (k+1)L)`` along its line; a run that does not
    reach the end of a section does not contribute it.  For each section the table keeps the
    cross-track error where it starts (interpolated at ``along = kL``) and the largest ``|e|`` over
    it (ends included).

    Attributes (arrays, one entry per section)
    ----------
    controller, terrain : object arrays of names
    run, index : int arrays: the run and the section's number within it
    start_error : |e| at the start of the section [m]
    max_error : max |e| over the section [m]
    length : L [m]
    """

    controller: np.ndarray
    terrain: np.ndarray
    run: np.ndarray
    index: np.ndarray
    start_error: np.ndarray
    max_error: np.ndarray
    length: float


def cut_sections(df, length: float = 1.0) -> Sections:
    """Cut every run of a trial table into sections of length ``L`` (paper §V-A: 38 runs of 2 m
    give 76 sections of 1 m).

    Raises
    ------
    ValueError
        ``L ≤ 0`` or NaN, or no run reaches the length ``L``.
    """
    from .trials import validate_trials

    if not (isinstance(length, (int, float)) and math.isfinite(length) and length > 0):
        raise ValueError(f"characteristic length L={length!r} must be a positive number of metres")
    df = validate_trials(df)
    cols = {k: [] for k in ("controller", "terrain", "run", "index", "start", "max")}
    for (c, t, r), g in df.groupby(["controller", "terrain", "run"], sort=False):
        along = g["along_m"].to_numpy()
        e = np.abs(g["cross_track_m"].to_numpy())
        # positions must increase for interpolation: keep the running maximum of progress
        progress = np.maximum.accumulate(along)
        n = int(np.floor((progress[-1] + 1e-9) / length))
        for k in range(n):
            a0, a1 = k * length, (k + 1) * length
            if progress[0] > a0 + 1e-9:
                continue  # the run starts after this section's beginning
            inside = (along >= a0) & (along <= a1)
            e0 = float(np.interp(a0, progress, e))
            e1 = float(np.interp(a1, progress, e))
            emax = max(e0, e1, float(e[inside].max()) if inside.any() else 0.0)
            for key, val in zip(cols, (c, t, r, k, e0, emax)):
                cols[key].append(val)
    if not cols["run"]:
        raise ValueError(f"no run reaches the characteristic length L={length} m: runs are shorter than L")
    return Sections(
        np.array(cols["controller"], dtype=object), np.array(cols["terrain"], dtype=object),
        np.array(cols["run"], dtype=np.int64), np.array(cols["index"], dtype=np.int64),
        np.array(cols["start"]), np.array(cols["max"]), float(length),
    )


def raw_success(sections: Sections, controller: str, terrain: str, delta) -> tuple[np.ndarray, np.ndarray]:
    """Counts behind ``P(S̃(L); δ)``: sections that start within ``δ`` and those that also stay within it.

    Returns
    -------
    (n_start, n_stay) : int arrays of the shape of ``delta``
    """
    delta = np.asarray(delta, dtype=float)
    if np.any(np.isnan(delta)):
        raise ValueError("δ contains NaN")
    sel = (sections.controller == controller) & (sections.terrain == terrain)
    if not sel.any():
        raise ValueError(f"no sections of controller {controller!r} on terrain {terrain!r}")
    start = sections.start_error[sel]
    stay = sections.max_error[sel]
    n_start = (start[None, :] < delta.reshape(-1, 1)).sum(axis=1).reshape(delta.shape)
    n_stay = (stay[None, :] < delta.reshape(-1, 1)).sum(axis=1).reshape(delta.shape)
    return n_start, n_stay
