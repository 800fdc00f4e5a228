"""The planner: map + robot + success model + μ + start and goal → a plan (paper §IV, §V-B).

:class:`Planner` builds the lattice of a map and robot once (:mod:`rdkbook.planning.lattice`), re-costs its
edges for each μ with eq. 9 (milliseconds), computes the 2-D heuristic once per goal
(:mod:`rdkbook.planning.heuristic`) and runs ARA* (:func:`rdkbook.planning.search.arastar_ids`).  The result is a
:class:`Plan`: its segments, each with the controller that minimises its cost ``J_i`` (§IV-C), the
total time, the probability of success of eq. 7 (``∏ P(S̃_i)``), the cost (eq. 9), and the search's
ε, bound ε', expansions and time.

>>> from rdkbook.planning.maps import example_map, EXAMPLE_START, EXAMPLE_GOAL
>>> p = plan(example_map(), EXAMPLE_START, EXAMPLE_GOAL, mu=5.0)
>>> p.found, p.eps
(True, 1.0)
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..risk.success import SuccessModel, check_mu
from . import _twins  # noqa: F401  (a small map's configuration space without numba)
from .heuristic import heuristic_grid, lattice_heuristic
from .lattice import (
    CORNER,
    HEADING_ANGLES,
    N_HEADINGS,
    RDK_FOOTPRINT,
    TURN,
    TURN_CONTROLLER,
    EdgeCosts,
    Footprint,
    Lattice,
    LatticeParams,
    build_lattice,
    clearance_of,
    corner_turn_log_p,
    nearest_heading,
    state_pose,
    turn_risk,
)
from .lattice import state_id as lattice_state_id
from .lattice import state_of as lattice_state_of
from .maps import Map
from .search import Solution, arastar_ids

__all__ = [
    "Segment",
    "Plan",
    "Planner",
    "plan",
    "parse_pose",
    "terrain_roughness",
    "order_terrains",
    "ROUGHNESS_DELTAS",
    "synthetic_model",
    "default_model",
    "ENGINES",
    "AUTO_EAGER_CELLS",
    "engine_for",
    "PLAN_KERNELS",
    "kernels_cold",
    "warm_up",
]

#: The planner's engines: the lazy compiled path (default) and the eager reference.
ENGINES = ("fast", "eager")
#: Without an ahead-of-time build of the kernels (``rdkbook warmup``), ``engine="auto"`` plans a map of
#: at most this many cells with the eager engine, which needs no numba (its numpy twins stand in,
#: :mod:`rdkbook.planning._twins`): loading numba and its compiled kernels takes longer than the eager
#: engine's whole plan on a map that small.  With the build, loading takes milliseconds and the fast
#: engine plans every map (``benchmarks/bench_planner_scale.py`` measures both).
AUTO_EAGER_CELLS = 15_000
#: The compiled kernels every plan of the fast engine calls first (numba compiles them on a cold cache).
PLAN_KERNELS = ("grid_dijkstra", "start_search", "improve_path")
_KERNELS = "rdkbook.planning._kernels"


def engine_for(m: Map, engine: str = "auto") -> str:
    """The engine :class:`Planner` uses for ``engine`` on map ``m``: ``"auto"`` is ``"fast"`` when the
    kernels have an ahead-of-time build or the map has more than :data:`AUTO_EAGER_CELLS` cells, and
    ``"eager"`` otherwise."""
    if engine == "auto":
        from .._jit import ahead_built

        return "fast" if m.obstacle.size > AUTO_EAGER_CELLS or ahead_built(_KERNELS) else "eager"
    if engine not in ENGINES:
        raise ValueError(f"engine={engine!r} must be one of {', '.join(map(repr, ENGINES + ('auto',)))}")
    return engine


def kernels_cold() -> bool | None:
    """Whether the fast engine's first plan in this process will compile its kernels (numba's cache
    lacks them for the current source: seconds, once per machine); ``None`` if that cannot be told.
    Imports numba (:func:`rdkbook._jit.cold`)."""
    from .._jit import cold

    return cold(_KERNELS, PLAN_KERNELS)


def _warm_up_work() -> None:
    """Call every kernel of the planner with the argument types planning gives them: plan Example 1's
    map once with the fast engine (its configuration space too: the module must be bound, so that the
    numpy twins stand aside), list every edge, and a corner's."""
    from .maps import EXAMPLE_GOAL, EXAMPLE_START, example_map

    planner = Planner(example_map(), RDK_FOOTPRINT, synthetic_model(), engine="fast")
    planner.plan(EXAMPLE_START, EXAMPLE_GOAL, 5.0)
    lazy, table = planner.lazy_lattice, planner.cost_table(5.0)
    lazy.all_edges(table)
    s = planner.state(EXAMPLE_START)
    corner = next(t for t in lazy.successors(s, table)[0].tolist() if planner.state_of(t)[0] != planner.state_of(s)[0])
    lazy.edge(s, corner)  # a corner's edge and turn codes


def warm_up(ahead: bool = True, force: bool = False) -> dict:
    """Compile every kernel of the planner, as ``rdkbook warmup`` does (:func:`rdkbook._jit.warm_up`
    with :func:`_warm_up_work`): with numba's JIT into its cache (or load them from there); then, with
    ``ahead``, the ahead-of-time build of the same kernels for the same argument types, which later
    processes load without importing numba.  With ``ahead``, an existing build for the kernels'
    current source and these library versions is kept and nothing compiled, unless ``force``.

    Returns ``{"kernels": names, "ahead": path or None, "ahead_error": why not or None,
    "already_built": bool}``.
    """
    from .. import _jit

    return _jit.warm_up(_KERNELS, "rdkbook.planning.planner:_warm_up_work", ahead=ahead, force=force)


# ---------------------------------------------------------------------- success models
def synthetic_model() -> SuccessModel:
    """A **synthetic** success model for the slow and fast controllers on all six terrains.

    Speeds: Table II for carpet and rocky; easy as carpet, then 5 % slower per grade.  ``P(S̃(1 m); δ)
    = 1 − exp(−(δ/σ)²)`` with spreads ``σ`` chosen to look like Fig. 6 (fast worse than slow, rough
    worse than smooth).  A placeholder for development and tests, not data.
    """
    speeds = {("slow", "carpet"): 0.391, ("slow", "rocky"): 0.356,
              ("fast", "carpet"): 0.623, ("fast", "rocky"): 0.591}
    spread = {("slow", "carpet"): 0.04, ("slow", "rocky"): 0.07,
              ("fast", "carpet"): 0.06, ("fast", "rocky"): 0.12}
    for i, terrain in enumerate(("easy", "tough", "tougher", "toughest")):
        speeds[("slow", terrain)] = 0.391 * 0.95**i
        speeds[("fast", terrain)] = 0.623 * 0.95**i
        spread[("slow", terrain)] = 0.04 * 1.4**i
        spread[("fast", terrain)] = 0.06 * 1.4**i
    return SuccessModel.synthetic(spread, speeds)


def default_model() -> SuccessModel:
    """The success model ``rdkbook plan`` and :class:`Planner` use unless given one: the measured
    table ``data/success.csv`` (made from the characterisation trials by ``rdkbook success``).

    Raises ``FileNotFoundError`` with the command that makes it when the table is missing; the
    :func:`synthetic_model` is for tests and the ARA* notebook only.
    """
    from ..risk.success import load_success_model

    return load_success_model()


# ---------------------------------------------------------------------- which terrain is rough
#: The clearances [m] over which :func:`terrain_roughness` averages ``P(S̃(L); δ)``.
ROUGHNESS_DELTAS = np.linspace(0.005, 0.3, 60)


def terrain_roughness(model: SuccessModel, terrains: Sequence[str] | None = None) -> tuple[str, ...]:
    """Terrains ordered from smoothest to roughest by the data of a success model (§IV-C).

    "If any part of the segment touches rough terrain then that segment is on rough terrain": when
    a footprint covers several terrains the lattice charges the roughest, so "rough" must be an
    order.  It is taken from the data, not from a list of names: a terrain is rougher the lower the
    best controller's mean ``P(S̃(L); δ)`` over :data:`ROUGHNESS_DELTAS` (0.5–30 cm), i.e. the
    costlier eq. 9's risk term on it; ties go to the terrain where the fastest controller is slower,
    then to the name.

    Parameters
    ----------
    model : SuccessModel
    terrains : sequence of str, optional
        The terrains to order (default: the model's); each must be in the model.
    """
    terrains = tuple(model.terrains if terrains is None else terrains)
    missing = [t for t in terrains if t not in model.terrains]
    if missing:
        raise ValueError(f"the success model has no data for terrain(s) {', '.join(missing)}; "
                         f"it covers {', '.join(model.terrains)}")

    def key(t: str):
        p = max(float(np.mean(model.p_length(c, t, ROUGHNESS_DELTAS))) for c in model.controllers)
        v = max(model.speed(c, t) for c in model.controllers)
        return (-round(p, 12), -round(v, 12), t)

    return tuple(sorted(terrains, key=key))


def order_terrains(m: Map, model: SuccessModel, order: Sequence[str] | None = None) -> Map:
    """``m`` with its terrains re-indexed smoothest first: in the stated ``order`` (names,
    smoothest first) or, by default, by :func:`terrain_roughness` of ``model``."""
    if order is None:
        model_terrains = [t for t in m.terrains if t in model.terrains]
        missing = [t for t in m.terrains if t not in model.terrains]
        if missing:
            raise ValueError(f"the success model has no data for terrain(s) {', '.join(missing)} of map "
                             f"{m.name!r}; it covers {', '.join(model.terrains)}")
        order = terrain_roughness(model, model_terrains)
    return m.with_terrain_order(list(order))


# ---------------------------------------------------------------------- results
Pose = tuple[float, float, float]


def _pose_json(pose: Pose) -> list[float]:
    """``[x, y, θ°]`` rounded to the micrometre and microdegree."""
    return [round(pose[0], 6), round(pose[1], 6), round(math.degrees(pose[2]), 6)]


@dataclass(frozen=True)
class Segment:
    """One edge of a plan: a straight segment with its controller, or a turn in place.

    Attributes
    ----------
    start, end : (x, y, θ)
        Poses [m, m, rad].
    controller : str
        The controller minimising ``J_i`` (§IV-C), or ``"turn_in_place"``.
    terrain : str
        The roughest terrain under the footprint along the segment.
    clearance : float
        ``δ_i`` [m], the smallest clearance along the segment.
    length : float
        [m]; 0 for a turn.
    time : float
        ``t_i`` [s].
    p : float
        ``P(S̃_i)`` of eqs. 6–8, as the plan promises it (:mod:`rdkbook.planning.promise`: with a
        model's two-sided tables, the room on each side and the transients after corners and
        switches; else as the search priced it); a turn's from the turn table (1 when turns carry no
        risk, as in the paper).
    cost : float
        ``J_i = t_i − μ log P(S̃_i)`` (eq. 9) as the search priced it; a turn's time, or 0 when turns are free.
    clearance_left, clearance_right : float
        The free room [m] on each side of a walked segment, at its heading (NaN for a turn, or when
        the promise was not computed two-sided).
    """

    start: Pose
    end: Pose
    controller: str
    terrain: str
    clearance: float
    length: float
    time: float
    p: float
    cost: float
    clearance_left: float = math.nan
    clearance_right: float = math.nan

    def to_dict(self) -> dict:
        """The JSON form: ``start``, ``end`` (``[x m, y m, θ degrees]``, like the command line),
        ``controller``, ``terrain``, ``clearance``, ``length``, ``time_s``, ``p``, ``cost``."""
        def num(v):
            return None if isinstance(v, float) and not math.isfinite(v) else v
        return {"start": _pose_json(self.start), "end": _pose_json(self.end), "controller": self.controller,
                "terrain": self.terrain, "clearance": self.clearance, "clearance_left": num(self.clearance_left),
                "clearance_right": num(self.clearance_right), "length": self.length,
                "time_s": self.time, "p": self.p, "cost": self.cost}


@dataclass(frozen=True)
class Plan:
    """The planner's answer; ``found=False`` when the goal cannot be reached (``message`` says why).

    Attributes
    ----------
    found : bool
    segments : tuple of Segment
    time : float
        Total time [s] (turns included, even when they are free).
    p_success : float
        ``∏ P(S̃_i)`` (eq. 7, a lower bound on staying in the corridor): the plan's promise
        (:mod:`rdkbook.planning.promise`).
    cost : float
        ``Σ J_i`` (eq. 9), what ARA* minimised.
    p_search : float
        ``∏ P(S̃_i)`` as the search priced it (``cost = time − μ log p_search``); the promise itself
        when the model has no two-sided tables.
    eps, bound : float
        ε and ε' of the last ARA* iteration (1 and 1 when it ran to the end).
    expansions : int
        States expanded over all iterations.
    planning_s : float
        Wall time of the whole call [s] (re-costing, heuristic, search).
    mu : float
    start, goal : (x, y, θ)
        The lattice states planned from and to (cell centres, heading angles).
    solutions : tuple of Solution
        Every ARA* iteration (anytime history; paths are lattice state ids).
    message : str
    """

    found: bool
    segments: tuple[Segment, ...]
    time: float
    p_success: float
    cost: float
    eps: float
    bound: float
    expansions: int
    planning_s: float
    mu: float
    start: Pose
    goal: Pose
    solutions: tuple[Solution, ...] = field(repr=False, default=())
    message: str = ""
    p_search: float = math.nan

    @property
    def poses(self) -> np.ndarray:
        """``(n, 3)`` array of the poses along the plan."""
        if not self.segments:
            return np.empty((0, 3))
        return np.array([self.segments[0].start] + [s.end for s in self.segments])

    def to_dict(self) -> dict:
        """The JSON form (``rdkbook plan --json``): ``found``, ``time_s``, ``p_success``, ``cost``,
        ``eps``, ``bound``, ``expansions``, ``planning_s``, ``mu``, ``start``, ``goal``, ``message``
        and ``segments`` (:meth:`Segment.to_dict`); poses in degrees; the unknown quantities of a
        failed plan are ``None``."""
        def num(v):
            return v if self.found else None
        return {
            "found": self.found, "time_s": num(self.time), "p_success": num(self.p_success),
            "cost": num(self.cost), "p_search": num(self.p_search), "eps": num(self.eps), "bound": num(self.bound),
            "expansions": self.expansions, "planning_s": self.planning_s, "mu": self.mu,
            "start": _pose_json(self.start), "goal": _pose_json(self.goal), "message": self.message,
            "segments": [s.to_dict() for s in self.segments],
        }


def parse_pose(value: str | Sequence[float], what: str = "pose") -> Pose:
    """``"x,y,θ"`` (θ in degrees when given as a string, as on the command line) or ``(x, y, θ [rad])``."""
    if isinstance(value, str):
        parts = value.split(",")
        try:
            x, y, theta = (float(p) for p in parts)
        except ValueError:
            raise ValueError(f"{what} {value!r} must be 'x,y,θ' (metres, metres, degrees)") from None
        theta = math.radians(theta)
    else:
        try:
            x, y, theta = (float(v) for v in value)
        except (TypeError, ValueError):
            raise ValueError(f"{what} {value!r} must be three numbers (x [m], y [m], θ [rad])") from None
    if not all(math.isfinite(v) for v in (x, y, theta)):
        raise ValueError(f"{what} {value!r} must be finite")
    return (x, y, theta)


# ---------------------------------------------------------------------- the planner
class Planner:
    """Plans repeatedly on one map for one robot, reusing the lattice across μ, start and goal.

    Parameters
    ----------
    m : Map
    footprint : Footprint
        The robot; default the RDK's 0.50 × 0.40 m (§V-B); :data:`rdkbook.planning.lattice.POINT` for a
        point robot (§V-C).
    model : SuccessModel, optional
        Default :func:`default_model`.
    params : LatticeParams
    margin : float
        Localisation buffer [m] added around obstacles (§V-D); default 0.
    risk_heuristic : bool
        True (default): the 2-D Dijkstra heuristic also charges the least risk term a segment can
        have (:func:`rdkbook.planning.heuristic.cell_rates`), a tighter lower bound.  False: the paper's,
        time at the fastest controller's speed.  Both are admissible; the plans are the same.
    engine : {"fast", "eager", "auto"}
        ``"fast"`` (default): the lazy lattice (:mod:`rdkbook.planning.lazy`) and the compiled ARA*
        (:func:`rdkbook.planning.fastsearch.arastar_lazy`) — successors generated when a state is expanded.
        ``"eager"``: every edge built beforehand (:func:`rdkbook.planning.lattice.build_lattice`) and
        :func:`rdkbook.planning.search.arastar_ids`, the readable reference.  Both give the same plans (the
        tests check the same expansions in the same order).  ``"auto"`` (:func:`engine_for`):
        ``"eager"`` on a map of at most :data:`AUTO_EAGER_CELLS` cells unless the kernels have an
        ahead-of-time build, ``"fast"`` otherwise (``rdkbook plan`` uses it: a process planning once
        on a small map is done before numba would be loaded).  :attr:`engine` is the engine chosen.
    progress : callable, optional
        ``progress(stage, done, total)`` (fast engine): ``("build", headings done, headings in
        all)`` while the lazy lattice is built, ``("search", expansions, None)`` every few thousand
        expansions (the CLI draws a bar with it).
    terrain_order : sequence of str, optional
        Which terrain counts as rougher when a segment's footprint covers several (smoothest
        first).  Default: from the success model's data (:func:`terrain_roughness`).
    """

    def __init__(self, m: Map, footprint: Footprint = RDK_FOOTPRINT, model: SuccessModel | None = None,
                 params: LatticeParams = LatticeParams(), margin: float = 0.0, risk_heuristic: bool = True,
                 engine: str = "fast", progress=None, *, terrain_order: Sequence[str] | None = None) -> None:
        engine = engine_for(m, engine)
        self.engine = engine
        self.risk_heuristic = bool(risk_heuristic)
        self.progress = progress
        self.model = default_model() if model is None else model
        self._promises: dict = {}  # promised segments by the search's segments (:meth:`plan`)
        self._lazy_edges: dict = {}  # the lazy lattice's edges a path took, by their states (:meth:`_edges`)
        if min(footprint.length, footprint.width) > max(m.width, m.height):
            raise ValueError(f"the footprint {footprint.length:g} × {footprint.width:g} m fits on map {m.name!r} "
                             f"({m.width:g} × {m.height:g} m) in no heading: expected metres")
        self.map = order_terrains(m.inflated(margin), self.model, terrain_order)
        self.params = params
        self._lattice: Lattice | None = None
        self._lazy = None
        self._space = None
        if engine == "eager":
            self._lattice = build_lattice(self.map, footprint, params)
            self.cspace = self._lattice.cspace
            self._lattice.model_terrains(self.model)  # fail early on terrains the model lacks
        else:
            from .lazy import build_lazy_lattice

            build_progress = None if progress is None else (lambda done, total: progress("build", done, total))
            self._lazy = build_lazy_lattice(self.map, footprint, params, progress=build_progress)
            self.cspace = self._lazy.cspace
            self._lazy.model_terrains(self.model)
        self._costs: EdgeCosts | None = None
        self._table = None
        self._heuristic: tuple[tuple[int, float], list[float]] | None = None
        self._grid: tuple[tuple[tuple[int, int], float], np.ndarray] | None = None

    @property
    def footprint(self) -> Footprint:
        return self.cspace.footprint

    @property
    def lattice(self) -> Lattice:
        """The eager lattice (:func:`rdkbook.planning.lattice.build_lattice`); with the fast engine it is built
        on first access (seconds on a large map) from the planner's configuration space."""
        if self._lattice is None:
            self._lattice = build_lattice(self.map, self.footprint, self.params, cspace=self.cspace)
        return self._lattice

    @property
    def lazy_lattice(self):
        """The :class:`rdkbook.planning.lazy.LazyLattice` of the fast engine (built on first access otherwise)."""
        if self._lazy is None:
            from .lazy import build_lazy_lattice

            self._lazy = build_lazy_lattice(self.map, self.footprint, self.params, cspace=self.cspace)
        return self._lazy

    # ------------------------------------------------------------------ state ids
    def state_id(self, k: int, row: int, col: int) -> int:
        return lattice_state_id(self.map.shape, k, row, col)

    def state_of(self, s: int) -> tuple[int, int, int]:
        """``(k, row, col)`` of lattice state ``s`` (the same ids for both engines)."""
        return lattice_state_of(self.map.shape, s)

    def pose(self, s: int) -> Pose:
        """``(x, y, θ)`` of lattice state ``s``: its cell centre and heading angle."""
        return state_pose(self.map, s)

    # ------------------------------------------------------------------ pieces
    def costs(self, mu: float) -> EdgeCosts:
        """Eq. 9 for every edge class of the eager :attr:`lattice` at ``mu`` (the last μ is cached)."""
        mu = check_mu(mu)
        if self._costs is None or self._costs.mu != mu:
            self._costs = self.lattice.costs(self.model, mu)
        return self._costs

    def cost_table(self, mu: float):
        """Eq. 9 for every edge shape, terrain and clearance of the lazy lattice at ``mu``
        (:meth:`rdkbook.planning.lazy.LazyLattice.costs`; the last μ is cached)."""
        mu = check_mu(mu)
        if self._table is None or self._table.mu != mu:
            self._table = self.lazy_lattice.costs(self.model, mu)
        return self._table

    def heuristic_grid(self, goal: int, mu: float) -> np.ndarray:
        """The 2-D heuristic to the goal state's cell at ``mu`` (:func:`rdkbook.planning.heuristic.heuristic_grid`;
        the last one is cached)."""
        mu = check_mu(mu) if self.risk_heuristic else 0.0
        _, row, col = self.state_of(goal)
        key = ((row, col), mu)
        if self._grid is None or self._grid[0] != key:
            if self.engine == "fast":
                grid = self.lazy_lattice.heuristic_grid(self.model, (row, col), mu)
            else:
                grid = heuristic_grid(self.cspace, self.model, (row, col), mu)
            self._grid = (key, grid)
        return self._grid[1]

    def heuristic(self, goal: int, mu: float) -> list[float]:
        """``h`` of every lattice state for a goal state and μ (the last one is cached): the 2-D
        Dijkstra of :func:`rdkbook.planning.heuristic.heuristic_grid` plus the turn to the goal heading."""
        mu = check_mu(mu) if self.risk_heuristic else 0.0
        key = (goal, mu)
        if self._heuristic is None or self._heuristic[0] != key:
            k = self.state_of(goal)[0]
            self._heuristic = (key, lattice_heuristic(self.heuristic_grid(goal, mu), k, self.params).tolist())
        return self._heuristic[1]

    def state(self, pose: str | Sequence[float], what: str = "start") -> int:
        """The lattice state nearest to ``pose``; ``ValueError`` if off the map or in collision."""
        x, y, theta = parse_pose(pose, what)
        row, col = self.map.cell(x, y, what)
        k = nearest_heading(theta)
        if self.cspace.collision[k, row, col]:
            raise ValueError(
                f"{what} ({x:g}, {y:g}) m at {math.degrees(HEADING_ANGLES[k]):.1f}° is in collision: the "
                f"robot's footprint ({self.footprint.length:g} × {self.footprint.width:g} m) overlaps an "
                "obstacle or leaves the map there"
            )
        return self.state_id(k, row, col)

    def successors(self, mu: float):
        """``successors(s)`` of the lattice at ``mu`` for the generic :func:`rdkbook.planning.search.arastar`:
        the same graph the fast path searches, as ``(next state, edge cost)`` pairs."""
        if self.engine == "fast":
            lazy, table = self.lazy_lattice, self.cost_table(mu)

            def successors(s: int):
                targets, costs = lazy.successors(s, table)
                return zip(targets.tolist(), costs.tolist())

            return successors
        lat, cost = self.lattice, self.costs(mu).cost

        def successors(s: int):
            lo, hi = lat.indptr[s], lat.indptr[s + 1]
            return zip(lat.target[lo:hi].tolist(), cost[lat.edge_class[lo:hi]].tolist())

        return successors

    def search(self, start, goal, mu: float, *, eps: float = 3.0, eps_step: float = 0.5,
               time_budget: float | None = None) -> Iterator[Solution]:
        """ARA* on the lattice: an iterator of :class:`~rdkbook.planning.search.Solution` (paths of state ids)."""
        return self._search(self.state(start, "start"), self.state(goal, "goal"), mu, eps, eps_step, time_budget)

    def _search(self, s: int, t: int, mu: float, eps: float, eps_step: float,
                time_budget: float | None) -> Iterator[Solution]:
        if self.engine == "fast":
            from .fastsearch import SearchSpace, arastar_lazy
            from .heuristic import turn_bound

            lazy = self.lazy_lattice
            if self._space is None:
                self._space = SearchSpace(lazy.n_states)
            progress = None if self.progress is None else (lambda n: self.progress("search", n, None))
            return arastar_lazy(s, t, lazy, self.cost_table(mu), self.heuristic_grid(t, mu),
                                turn_bound(self.state_of(t)[0], self.params), eps=eps, eps_step=eps_step,
                                time_budget=time_budget, space=self._space, progress=progress)
        costs = self.costs(mu)
        indptr, target, edge_class = self.lattice.search_lists
        return arastar_ids(s, t, indptr, target, edge_class, costs.cost_list, self.heuristic(t, mu),
                           eps=eps, eps_step=eps_step, time_budget=time_budget)

    # ------------------------------------------------------------------ the plan
    def plan(self, start, goal, mu: float, *, eps: float = 3.0, eps_step: float = 0.5,
             time_budget: float | None = None) -> Plan:
        """Plan from ``start`` to ``goal`` (poses ``(x, y, θ [rad])`` or ``"x,y,θ°"`` strings).

        ``time_budget`` [s] bounds the whole call: re-costing, heuristic and search.

        Raises
        ------
        ValueError
            Start or goal off the map or in collision, μ < 0 or not a number, a bad ε schedule.
        """
        t0 = time.perf_counter()
        mu = check_mu(mu)
        s, t = self.state(start, "start"), self.state(goal, "goal")
        # the costs and the heuristic count against the budget too: it bounds the whole call
        if self.engine == "fast":
            self.cost_table(mu)
            self.heuristic_grid(t, mu)
        else:
            self.costs(mu)
            self.heuristic(t, mu)
        search_budget = time_budget
        if isinstance(time_budget, (int, float)) and time_budget >= 0:
            search_budget = max(0.0, time_budget - (time.perf_counter() - t0))
        solutions = tuple(self._search(s, t, mu, eps, eps_step, search_budget))
        poses = (self.pose(s), self.pose(t))
        elapsed = time.perf_counter() - t0
        if not solutions:
            out_of_time = time_budget is not None and elapsed >= time_budget
            message = ("the time budget ran out before a first solution" if out_of_time
                       else "the goal cannot be reached from the start")
            return Plan(False, (), math.inf, 0.0, math.inf, math.nan, math.nan, 0, elapsed, mu,
                        *poses, (), message)
        best = solutions[-1]
        costs = self.cost_table(mu) if self.engine == "fast" else self.costs(mu)
        segments = self.segments(best.path, costs)
        searched = _product(seg.p for seg in segments)
        plan = Plan(
            found=True, segments=segments, time=sum(seg.time for seg in segments),
            p_success=searched, cost=best.cost, eps=best.eps, bound=best.bound,
            expansions=best.expansions, planning_s=math.nan, mu=mu,
            start=poses[0], goal=poses[1], solutions=solutions,
            message="" if best.eps == 1 else "stopped by the time budget before ε = 1", p_search=searched,
        )
        if self.model.has_sided:  # the promise, with everything the trials measured
            from .promise import promised_segments

            # a sweep meets the same path at many μ: its promise depends on the path alone (where
            # each segment runs, with which controller on which terrain, on this planner's map and
            # model), so it is computed once per path and only the μ-dependent costs are the plan's
            key = (plan.start, tuple((g.start, g.end, g.controller, g.terrain) for g in segments))
            found = self._promises.get(key)
            if found is None:
                found = self._promises[key] = tuple(
                    (g.p, g.clearance_left, g.clearance_right) for g in promised_segments(plan, self.cspace, self.model))
            promised = tuple(replace(g, p=p, clearance_left=left, clearance_right=right)
                             for g, (p, left, right) in zip(segments, found))
            plan = replace(plan, segments=promised, p_success=_product(seg.p for seg in promised))
        return replace(plan, planning_s=time.perf_counter() - t0)

    def _edges(self, path: Sequence[int], costs) -> Iterator[tuple]:
        """``(a, b, kind, cost, time, log_p, controller, length, clearance, terrain, turn, turn_log_p)``
        of each edge of a path: from the eager lattice's classes (``costs`` an :class:`EdgeCosts`) or
        from the lazy lattice and a :class:`rdkbook.planning.lazy.CostTable` — the same numbers.  ``cost`` and
        ``log_p`` include a corner's turn in place, whose own ``log P`` is ``turn_log_p`` (0 otherwise)."""
        if isinstance(costs, EdgeCosts):
            lat = self.lattice
            terrains = lat.model_terrains(self.model)
            for a, b in zip(path, path[1:]):
                cls = int(lat.edge_class[lat.edge(a, b)])
                kind = int(lat.class_kind[cls])
                turn_log_p = (float(corner_turn_log_p(self.model, terrains[lat.class_turn_terrain[cls]],
                                                      lat.class_turn_clearance[cls])) if kind == CORNER else 0.0)
                yield (a, b, kind, float(costs.cost[cls]), float(costs.time[cls]),
                       float(costs.log_p[cls]), int(costs.controller[cls]), float(lat.class_length[cls]),
                       float(lat.class_clearance[cls]), int(lat.class_terrain[cls]), float(lat.class_turn[cls]),
                       turn_log_p)
            return
        lazy = self.lazy_lattice
        d2_rank = lazy.d2_rank
        if len(self._lazy_edges) > _KEPT_EDGES:
            self._lazy_edges.clear()
        for a, b in zip(path, path[1:]):
            # what an edge is does not depend on μ: a re-plan at a new μ mostly takes the edges of
            # the plans before it, and asks the lattice (two compiled calls each) only for new ones
            e = self._lazy_edges.get((a, b))
            if e is None:
                e = self._lazy_edges[(a, b)] = lazy.edge(a, b)
            i = (e["shape"], e["terrain"], int(d2_rank[e["d2"]]))
            cost, log_p, turn_log_p = float(costs.cost[i]), float(costs.log_p[i]), 0.0
            if e["kind"] == CORNER:
                t = (-1, e["turn_terrain"], int(d2_rank[e["turn_d2"]]))
                turn_log_p = float(costs.log_p[t])
                cost, log_p = cost + float(costs.cost[t]), log_p + turn_log_p
            yield (a, b, e["kind"], cost, float(costs.time[i]), log_p,
                   int(costs.controller[i]), e["length"], e["clearance"], e["terrain"], e["turn"], turn_log_p)

    def _state_clearance(self, k0: int, k1: int, row: int, col: int) -> float:
        """The smallest clearance of the states ``(k, row, col)`` for every heading ``k`` turned
        through from ``k0`` to ``k1`` the short way (a turn in place)."""
        d2 = self.cspace.distance2
        dk = (k1 - k0 + N_HEADINGS // 2) % N_HEADINGS - N_HEADINGS // 2
        sign = 1 if dk >= 0 else -1
        least = min(int(d2[(k0 + sign * h) % N_HEADINGS, row, col]) for h in range(abs(dk) + 1))
        return float(clearance_of(least, self.map.resolution))

    def segments(self, path: Sequence[int], costs) -> tuple[Segment, ...]:
        """Describe each edge of a lattice path (state ids) as :class:`Segment` s: a straight edge
        as one segment, a free turn as a turn in place, a corner as its turn in place (the time
        beyond ``θ_max``; its P from the turn table, :meth:`rdkbook.risk.success.SuccessModel.turn_log_p`)
        followed by its exit segment (the post-corner P).

        ``costs``: :meth:`costs` (the eager lattice's classes) or :meth:`cost_table` (the lazy one)."""
        cs = self.cspace
        terrains = self.map.terrains
        out = []
        for a, b, kind, cost, time_s, log_p, ctrl, length, clearance, terrain, turn, turn_log_p in self._edges(path, costs):
            (k0, row, col), k1 = self.state_of(a), self.state_of(b)[0]
            if kind == TURN:  # a turn in place: its clearance and terrain are those of its two states
                clear = self._state_clearance(k0, k1, row, col)
                terr = terrains[max(cs.terrain[k0, row, col], cs.terrain[k1, row, col])]
                out.append(Segment(self.pose(a), self.pose(b), TURN_CONTROLLER, terr, clear, 0.0, time_s, 1.0, cost))
                continue
            start = self.pose(a)
            if kind == CORNER:
                turned = (start[0], start[1], float(HEADING_ANGLES[k1]))
                turn_time = float(self.params.corner_time(turn))
                clear = self._state_clearance(k0, k1, row, col)
                terr = terrains[max(cs.terrain[k0, row, col], cs.terrain[k1, row, col])]
                turn_cost = turn_time + float(turn_risk(costs.mu, turn_log_p))
                out.append(Segment(start, turned, TURN_CONTROLLER, terr, clear, 0.0, turn_time,
                                   float(math.exp(turn_log_p)), turn_cost))
                if turn_log_p == -math.inf:  # a turn that cannot succeed (taken at μ = 0): the exit's own P
                    log_p = float(self.model.log_p(self.model.controllers[ctrl], terrains[terrain], clearance,
                                                   length, corner=True))
                else:
                    log_p -= turn_log_p
                start, time_s, cost = turned, time_s - turn_time, cost - turn_cost
            out.append(Segment(start, self.pose(b), self.model.controllers[ctrl], terrains[terrain], clearance,
                               length, time_s, float(math.exp(log_p)), cost))
        return tuple(out)


#: How many of the lazy lattice's edges a planner keeps (:meth:`Planner._edges`; about 400 bytes each).
_KEPT_EDGES = 100_000


def _product(ps) -> float:
    """``∏ p`` in log space (0 if any is 0)."""
    log_p = sum(math.log(p) if p > 0 else -math.inf for p in ps)
    return math.exp(log_p) if log_p > -745 else 0.0


def plan(m: Map, start, goal, mu: float, *, footprint: Footprint = RDK_FOOTPRINT,
         model: SuccessModel | None = None, params: LatticeParams = LatticeParams(), margin: float = 0.0,
         risk_heuristic: bool = True, eps: float = 3.0, eps_step: float = 0.5,
         time_budget: float | None = None, engine: str = "fast", progress=None,
         terrain_order: Sequence[str] | None = None) -> Plan:
    """Plan once: ``Planner(m, footprint, model, params, margin, risk_heuristic, engine,
    terrain_order=…).plan(start, goal, mu, …)``.

    ``time_budget`` [s] bounds the whole query, building the lattice included; ``progress`` is
    passed to the :class:`Planner`.  Use a :class:`Planner` to plan many times on one map (it keeps
    the lattice).
    """
    t0 = time.perf_counter()
    planner = Planner(m, footprint, model, params, margin, risk_heuristic, engine=engine, progress=progress,
                      terrain_order=terrain_order)
    if isinstance(time_budget, (int, float)) and time_budget >= 0:
        time_budget = max(0.0, time_budget - (time.perf_counter() - t0))
    return planner.plan(start, goal, mu, eps=eps, eps_step=eps_step, time_budget=time_budget)
