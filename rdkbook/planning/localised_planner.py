"""A planner that prices every segment with the localisation error where the robot is (beyond the paper).

The paper buffers every obstacle by the localiser's 5 cm and prices segments with trials steered by a
5 cm error (§V-D).  Issue 25's item 4, second way: P(S̃) conditioned on σ_loc
(:class:`rdkbook.risk.localised_success.LocalisedSuccess`, trials at several localisation errors),
with σ_loc from the map of :func:`rdkbook.planning.localisation_error.localisation_error_map`.  The
trials measure the robot's true clearance while it steers by an estimate with that error, so the map
is planned **unbuffered**: the error is in P, not in the obstacles.

- **Search.**  The lattice prices an edge by its class: length, clearance and the roughest terrain
  under its footprint (§IV-C).  :func:`banded_map` gives every free cell a terrain of its own per
  σ band — ``carpet-loc3`` is carpet where σ_loc lies in band 3 of :data:`BAND_SIGMAS` — and
  :func:`banded_model` a success model whose tables for it are the interpolated tables at the band's
  σ (:meth:`LocalisedSuccess.at`).  The bands are ordered like terrains (a larger σ prices as rougher),
  so an edge is priced at the worst σ band under its footprint, with the compiled search unchanged.
- **Promise.**  The plan found is given its real terrains back and promised by
  :func:`rdkbook.planning.promise.promised_segments` with every level's model; each segment's ``log P``
  is the levels' ``log P`` weighted by :meth:`LocalisedSuccess.level_weights` of σ_loc sampled along it
  (every cell it crosses; a turn in place at its cell): eq. 8's ``log P`` of a stretch is the sum of its
  parts', and log P is linear in log σ between levels.  With ``monotone`` (the default), each
  segment's levels' P are first made non-increasing in σ
  (:func:`rdkbook.risk.localised_success.monotone_in_sigma`): where σ_loc is small (beside walls,
  in gaps) the levels' tables differ by their trials' noise alone, and one level's 38 runs would
  decide the promise; a larger error cannot help, so the levels that say it does are pooled
  (the diagnosis on the study's tuning maps: :mod:`rdkbook.course.localisation`).

:class:`LocalisedPlanner` has :meth:`~LocalisedPlanner.plan` as :class:`rdkbook.planning.planner.Planner`
has, so a μ sweep (:func:`rdkbook.planning.examples.sweep`) takes it as it is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..risk.localised_success import LocalisedSuccess, monotone_in_sigma
from ..risk.success import SuccessModel
from .lattice import RDK_FOOTPRINT, Footprint, LatticeParams
from .localisation_error import LocalisationErrorMap
from .maps import Map
from .planner import Plan, Planner

__all__ = ["BAND_SIGMAS", "band_of", "band_terrain", "banded_map", "banded_model", "segment_sigmas",
           "LevelPromises", "LocalisedPlanner"]

#: The σ [m] each band of the search stands for: log-spaced from 0.5 to 5 cm, a factor 2.15 apart
#: (σ_loc outside is clamped, as the levels' tables are).  Four, because the compiled lazy lattice
#: takes at most 8 terrains (:mod:`rdkbook.planning.lazy`) and Example 3's maps have two.
BAND_SIGMAS: tuple[float, ...] = tuple(float(v) for v in np.geomspace(0.005, 0.05, 4))


def band_of(sigma, bands=BAND_SIGMAS) -> np.ndarray:
    """The band of each σ [m]: the nearest of ``bands`` in log σ (NaN, an obstacle's, → band 0)."""
    sigma = np.asarray(sigma, dtype=float)
    logs = np.log(np.asarray(bands, dtype=float))
    safe = np.where(np.isfinite(sigma) & (sigma > 0), sigma, bands[0])
    return np.argmin(np.abs(np.log(safe)[..., None] - logs), axis=-1)


def band_terrain(terrain: str, band: int) -> str:
    """The search's name of ``terrain`` in σ band ``band``: ``carpet-loc3``."""
    return f"{terrain}-loc{int(band)}"


def banded_map(world: Map, error_map: LocalisationErrorMap, bands=BAND_SIGMAS) -> Map:
    """``world`` with one terrain per (terrain, σ band) of its free cells (module docstring)."""
    if len(world.terrains) * len(bands) > 8:
        raise ValueError(f"{len(world.terrains)} terrains × {len(bands)} σ bands: the lazy lattice takes at most 8")
    if error_map.sigma.shape != world.shape:
        raise ValueError(f"σ_loc map of shape {error_map.sigma.shape} for a map of shape {world.shape}")
    band = band_of(error_map.sigma, bands)
    names = tuple(band_terrain(t, b) for t in world.terrains for b in range(len(bands)))
    return Map(world.obstacle, world.terrain.astype(np.int64) * len(bands) + band, names, world.resolution,
               f"{world.name} (σ_loc bands)")


def banded_model(localised: LocalisedSuccess, terrains, bands=BAND_SIGMAS) -> SuccessModel:
    """The search's success model: for every terrain of ``terrains`` and band, the tables of
    ``localised`` at the band's σ (no two-sided tables or turn paths: the search does not use them)."""
    tables: dict[str, dict] = {k: {} for k in ("p", "speeds", "corner_p", "corner_speeds", "turn_p", "switch_p")}
    first = None
    for b, sigma in enumerate(bands):
        m = localised.at(sigma, sided=False)
        first = first or m
        for name in tables:
            for (c, t), value in getattr(m, name).items():
                if t in terrains:
                    tables[name][(c, band_terrain(t, b))] = value
    return SuccessModel(first.length, first.delta, tables["p"], tables["speeds"], tables["corner_p"],
                        tables["corner_speeds"], tables["turn_p"], tables["switch_p"] or None)


def segment_sigmas(error_map: LocalisationErrorMap, start, end) -> np.ndarray:
    """σ_loc [m] along a segment from ``start`` to ``end`` (poses or points): at points a cell apart,
    both ends included; one value for a turn in place.  Cells inside an obstacle (NaN) are left out,
    and a segment with no free cell takes the map's smallest σ."""
    (x0, y0), (x1, y1) = start[:2], end[:2]
    n = max(1, int(math.ceil(math.hypot(x1 - x0, y1 - y0) / error_map.resolution)))
    t = np.linspace(0.0, 1.0, n + 1)
    values = np.array([error_map.at(x0 + s * (x1 - x0), y0 + s * (y1 - y0)) for s in t])
    values = values[np.isfinite(values)]
    return values if values.size else np.array([float(np.nanmin(error_map.sigma))])


@dataclass(frozen=True, eq=False)
class LevelPromises:
    """What :meth:`LocalisedPlanner.level_promises` found for one plan.

    Attributes
    ----------
    own : (levels, segments) array
        Each level's promise of each segment (:func:`rdkbook.planning.promise.promised_segments`
        with that level's table); NaN for a level not computed (one that weighs 0 everywhere, without
        the monotone fit).
    fitted : (levels, segments) array
        The same made non-increasing in σ segment by segment
        (:func:`rdkbook.risk.localised_success.monotone_in_sigma`), or ``own`` without the fit.
    weights : (segments, levels) array
        The levels' weights of σ_loc along each segment (:meth:`LocalisedSuccess.level_weights`).
    clearance_left, clearance_right : (segments,) arrays
        Each segment's room on either side [m].
    """

    own: np.ndarray
    fitted: np.ndarray
    weights: np.ndarray
    clearance_left: np.ndarray
    clearance_right: np.ndarray

    @property
    def p(self) -> np.ndarray:
        """Each segment's promise: ``exp Σ_j w_j log P_j`` over the fitted levels (eq. 8 at σ_loc)."""
        out = np.empty(self.fitted.shape[1])
        for i in range(out.size):
            w = self.weights[i]
            on = w > 0
            p = self.fitted[on, i]
            out[i] = 0.0 if np.any(p <= 0) else math.exp(float(np.sum(w[on] * np.log(p))))
        return out


class LocalisedPlanner:
    """Plans on an unbuffered map with P(S̃) conditioned on σ_loc where the robot is (module docstring).

    Parameters
    ----------
    world : Map
        The map as it is (no buffer).
    error_map : LocalisationErrorMap
        σ_loc of ``world``.
    localised : LocalisedSuccess
        The levels' success models (:func:`rdkbook.risk.localised_success.load_localised_success`).
    footprint, params
        As :class:`rdkbook.planning.planner.Planner`'s.
    bands : sequence of float
        The search's σ bands [m] (:data:`BAND_SIGMAS`).
    monotone : bool
        Make every segment's levels' P non-increasing in σ before interpolating (module docstring);
        False: each level's own promise, as the levels' tables give it.
    """

    def __init__(self, world: Map, error_map: LocalisationErrorMap, localised: LocalisedSuccess,
                 footprint: Footprint = RDK_FOOTPRINT, params: LatticeParams = LatticeParams(),
                 bands=BAND_SIGMAS, monotone: bool = True) -> None:
        self.world, self.error_map, self.localised = world, error_map, localised
        self.monotone = bool(monotone)
        self.bands = tuple(float(b) for b in bands)
        self.search_planner = Planner(banded_map(world, error_map, self.bands), footprint,
                                      banded_model(localised, world.terrains, self.bands), params)
        self.real_terrain = {band_terrain(t, b): t for t in world.terrains for b in range(len(self.bands))}
        self.cspace = self.search_planner.cspace   # the same obstacles: the same clearances
        self._promises: dict = {}
        self._levels: dict = {}

    @property
    def map(self) -> Map:
        """The map planned on (σ bands as terrains)."""
        return self.search_planner.map

    def plan(self, start, goal, mu: float, **kwargs) -> Plan:
        """:meth:`rdkbook.planning.planner.Planner.plan` on the banded map, then the σ-conditioned
        promise (module docstring): ``p_success`` the product of the segments' interpolated ``P``,
        ``p_search`` the search's own."""
        found = self.search_planner.plan(start, goal, mu, **kwargs)
        if not found.found:
            return found
        segments = tuple(replace(s, terrain=self.real_terrain.get(s.terrain, s.terrain)) for s in found.segments)
        plan = replace(found, segments=segments)
        key = self._key(plan)
        promised = self._promises.get(key)
        if promised is None:
            promised = self._promises[key] = self.promise(plan)
        segments = tuple(replace(g, p=p, clearance_left=left, clearance_right=right)
                         for g, (p, left, right) in zip(segments, promised))
        return replace(plan, segments=segments, p_success=float(np.prod([g.p for g in segments])),
                       p_search=found.p_search)

    def _key(self, plan: Plan) -> tuple:
        return (tuple(plan.start), tuple((g.start, g.end, g.controller, g.terrain) for g in plan.segments))

    def level_promises(self, plan: Plan) -> LevelPromises:
        """Every level's promise of every segment of ``plan`` (real terrain names), the monotone fit
        of them and the weights of σ_loc along each segment (:class:`LevelPromises`); remembered by
        the plan's segments, so that asking again after :meth:`plan` costs nothing."""
        from .promise import promised_segments

        key = self._key(plan)
        found = self._levels.get(key)
        if found is not None:
            return found
        levels = len(self.localised.levels)
        weights = np.array([self.localised.level_weights(segment_sigmas(self.error_map, seg.start, seg.end))
                            for seg in plan.segments]).reshape(len(plan.segments), levels)
        used = (list(range(levels)) if self.monotone   # every level enters the fit
                else [j for j in range(levels) if np.any(weights[:, j] > 0)])   # the rest weigh 0
        by_level = {j: promised_segments(plan, self.cspace, self.localised.models[j]) for j in used}
        own = np.full((levels, len(plan.segments)), np.nan)
        for j in used:
            own[j] = [g.p for g in by_level[j]]
        fitted = own.copy()
        if self.monotone:
            for i in range(len(plan.segments)):
                fitted[:, i] = monotone_in_sigma(own[:, i])
        g = by_level[used[0]]
        found = self._levels[key] = LevelPromises(own, fitted, weights, np.array([s.clearance_left for s in g]),
                                                  np.array([s.clearance_right for s in g]))
        return found

    def promise(self, plan: Plan) -> tuple[tuple[float, float, float], ...]:
        """``(P, room left, room right)`` of every segment of ``plan`` (real terrain names): every
        level's promise (made non-increasing in σ with :attr:`monotone`), ``log P`` weighted by the
        levels' weights of σ_loc along the segment (:meth:`level_promises`)."""
        levels = self.level_promises(plan)
        return tuple((float(p), float(left), float(right))
                     for p, left, right in zip(levels.p, levels.clearance_left, levels.clearance_right))
