"""The lattice without its edges: arrays to generate a state's successors when ARA* expands it.

:func:`rdkbook.planning.lattice.build_lattice` stores every edge of every state before the search starts —
the readable reference, and what the tests compare against.  At scale that is most of the time and
memory of a query, and most of those edges are never looked at.  :class:`LazyLattice` keeps instead,
per map and robot, what an edge's validity, clearance and terrain are made of, all computed once
(§IV-B), each array in one compiled pass over the map, row by row, in time linear in its cells
(:func:`rdkbook.planning._kernels.cover_codes`, :func:`~rdkbook.planning._kernels.turn_codes`):

- per heading ``k``, the minimum ``d²`` and the maximum terrain index over the :func:`supercover`
  of **one step** from every cell (``d² = 0``: that step collides or leaves the map).  An ``m``-step
  segment is valid when its ``m`` steps are, and its clearance and terrain are the minimum and the
  maximum over them — looked up when the state is expanded;
- per heading, the same over a whole corner **exit** segment (:meth:`LatticeParams.exit_steps`
  steps), since exits are long (10 steps along an axis at 5 cm, 50 at 1 cm): over the union of its
  steps' supercovers, whose minimum and maximum are those over the steps;
- per cell, 16 bits: turning in place between headings ``k`` and ``k + 1`` sweeps into an obstacle
  (the sweep is the same area both ways, computed once).

An edge's eq. 9 cost depends on its *shape* (straight, free turn or corner; its length; its angle),
its terrain and its clearance ``d²``: :meth:`LazyLattice.costs` fills one dense table
``cost[shape, terrain, d² rank]`` for a μ (vectorised, :func:`rdkbook.risk.success.segment_costs`
exactly as :meth:`Lattice.costs` prices the classes), and the compiled successor generator
(:func:`rdkbook.planning._kernels.expand`) reads it.  The tests check that the lazy successors are the eager
lattice's edges, in the same order, at the same costs.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..risk.success import SuccessModel, check_mu, segment_costs
from . import _kernels
from .heuristic import NEIGHBOURS_16, turn_bound
from .lattice import (
    CORNER,
    HEADING_ANGLES,
    HEADING_VECTORS,
    N_HEADINGS,
    RDK_FOOTPRINT,
    STRAIGHT,
    TURN,
    ConfigurationSpace,
    Footprint,
    LatticeParams,
    _dilate_max_each,
    _nearest,
    _turn_angle,
    clearance_of,
    configuration_space,
    corner_turn_log_p,
    model_terrains,
    state_id,
    state_of,
    state_pose,
    supercover,
    swept_kernel,
    turn_d2_cap_of,
    turn_risk,
)
from .maps import Map

__all__ = ["LazyLattice", "CostTable", "build_lazy_lattice"]


@dataclass(frozen=True, eq=False)
class CostTable:
    """Eq. 9 for every edge shape, terrain and clearance at one μ (arrays ``(n_shapes + 1, n_terrains, n_d2)``).

    ``cost``, ``time`` [s], ``log_p`` and ``controller`` (index into ``model.controllers``, −1 for a
    turn) are those :meth:`rdkbook.planning.lattice.Lattice.costs` gives the cost class of the same edge, less
    a corner's turn in place: the last row holds that, ``−μ log P_turn`` and ``log P_turn`` by the
    terrain and clearance of the turn (time 0), which a corner's cost adds to its exit's row.
    """

    mu: float
    cost: np.ndarray
    time: np.ndarray
    log_p: np.ndarray
    controller: np.ndarray


@dataclass(frozen=True, eq=False)
class LazyLattice:
    """What the lattice's edges are made of, per heading and cell; build with :func:`build_lazy_lattice`.

    Attributes
    ----------
    cspace : ConfigurationSpace
    params : LatticeParams
    step : int32 array (ny, nx, 16)
        One step of heading ``k`` from each cell, packed ``d² << 3 | terrain``: the min ``d²`` and
        the max terrain index over the step's supercover; 0 when it is blocked.  Cell-major, so the
        16 headings of a cell share a cache line.
    exit : int32 array (ny, nx, 16)
        The same over the exit segment of a corner ending at heading ``k`` (``(1, 1, 16)`` zeros
        with free turns).
    exit_n : int64 array (16,)
    sweep : uint16 array (ny, nx)
        Bit ``k``: the turn between headings ``k`` and ``k + 1`` collides in this cell.
    turn : int32 array (ny, nx, 16)
        Turning between headings ``k`` and ``k + 1`` in this cell, packed ``d² << 3 | terrain``:
        the smaller ``d²`` of the two headings (capped by :func:`rdkbook.planning.lattice.turn_d2_cap`) and
        the terrain under the cell (corners only).
    shape : int64 array (16, n_primitives)
        The cost-table row of primitive ``i`` at heading ``k``.
    shape_kind, shape_length, shape_turn : arrays (n_shapes,)
        :data:`~rdkbook.planning.lattice.STRAIGHT` / ``TURN`` / ``CORNER``; length [m] of the segment or exit
        (0 for a free turn); the size of the turn [rad] (0 for a straight).
    d2_values : int64 array (n_d2,)
        The distinct ``d²`` of the configuration space, ascending (the table's columns).
    d2_rank : int32 array (max d² + 1,)
        Column of each ``d²``.
    widest_d2 : int32 (ny, nx), smoothest : int8 (ny, nx)
        Per cell, the largest ``d²`` over the headings and the smoothest terrain the footprint can
        stand on (the heuristic's :func:`~rdkbook.planning.heuristic.cell_rates`, without the 16 headings).
    """

    cspace: ConfigurationSpace
    params: LatticeParams
    step: np.ndarray
    exit: np.ndarray
    exit_n: np.ndarray
    sweep: np.ndarray
    turn: np.ndarray
    shape: np.ndarray
    shape_kind: np.ndarray
    shape_length: np.ndarray
    shape_turn: np.ndarray
    d2_values: np.ndarray
    d2_rank: np.ndarray
    widest_d2: np.ndarray
    smoothest: np.ndarray

    def __post_init__(self) -> None:
        p = self.params
        lat = (np.array([v[0] for v in HEADING_VECTORS], dtype=np.int64),
               np.array([v[1] for v in HEADING_VECTORS], dtype=np.int64),
               np.array(p.steps, dtype=np.int64), np.array(p.corner_turns, dtype=np.int64),
               self.exit_n, self.step, self.exit, self.sweep, self.turn,
               self.shape, self.d2_rank, bool(p.charge_turns))
        object.__setattr__(self, "kernel_args", lat)

    # ------------------------------------------------------------------ sizes and ids
    @property
    def map(self) -> Map:
        return self.cspace.map

    @property
    def n_states(self) -> int:
        ny, nx = self.map.shape
        return N_HEADINGS * ny * nx

    @property
    def n_primitives(self) -> int:
        return self.params.n_primitives

    def state_id(self, k: int, row: int, col: int) -> int:
        return state_id(self.map.shape, k, row, col)

    def state_of(self, s: int) -> tuple[int, int, int]:
        return state_of(self.map.shape, s)

    def pose(self, s: int) -> tuple[float, float, float]:
        return state_pose(self.map, s)

    # ------------------------------------------------------------------ costs and successors
    def model_terrains(self, model: SuccessModel) -> np.ndarray:
        """Index into ``model.terrains`` of each of the map's terrains (``ValueError`` if missing)."""
        return model_terrains(self.map, model)

    def costs(self, model: SuccessModel, mu: float) -> CostTable:
        """Eq. 9 for every (shape, terrain, clearance) at ``mu``, priced as :meth:`Lattice.costs`
        prices the classes: straight shapes with :func:`segment_costs`, corners with the post-corner
        table plus :meth:`LatticeParams.corner_time`, free turns 0 (their time ``|Δθ| / ω``)."""
        mu = check_mu(mu)
        terrains = self.model_terrains(model)
        n_shapes, n_terr, n_d2 = len(self.shape_kind), len(terrains), len(self.d2_values)
        shape3 = (n_shapes + 1, n_terr, n_d2)  # the last row: a corner's turn in place
        cost, time = np.zeros(shape3), np.zeros(shape3)
        log_p = np.zeros(shape3)
        controller = np.full(shape3, -1, dtype=np.int8)
        clearance = clearance_of(self.d2_values, self.map.resolution)
        for kind, is_corner in ((STRAIGHT, False), (CORNER, True)):
            rows = np.flatnonzero(self.shape_kind == kind)
            if not rows.size:
                continue
            length = np.broadcast_to(self.shape_length[rows, None, None], (len(rows), n_terr, n_d2)).ravel()
            terr = np.broadcast_to(terrains[None, :, None], (len(rows), n_terr, n_d2)).ravel()
            clear = np.broadcast_to(clearance[None, None, :], (len(rows), n_terr, n_d2)).ravel()
            seg = segment_costs(model, mu, np.ascontiguousarray(length), np.ascontiguousarray(terr),
                                np.ascontiguousarray(clear), corner=is_corner)
            if is_corner:
                extra = self.params.corner_time(
                    np.broadcast_to(self.shape_turn[rows, None, None], (len(rows), n_terr, n_d2)).ravel())
            else:
                extra = 0.0
            block = (len(rows), n_terr, n_d2)
            cost[rows] = (seg.cost + extra).reshape(block)
            time[rows] = (seg.time + extra).reshape(block)
            log_p[rows] = seg.log_p.reshape(block)
            controller[rows] = seg.controller.reshape(block)
        turn = self.shape_kind == TURN
        time[:-1][turn] = (np.abs(self.shape_turn[turn]) / self.params.turn_rate)[:, None, None]
        if self.params.charge_turns:  # the risk of a corner's turn in place, added to its exit's cost
            turn_log_p = corner_turn_log_p(model, np.broadcast_to(terrains[:, None], (n_terr, n_d2)),
                                           np.broadcast_to(clearance[None, :], (n_terr, n_d2)))
            log_p[-1] = turn_log_p
            cost[-1] = turn_risk(mu, turn_log_p)
        if np.isnan(cost).any():
            raise ValueError("an edge has cost nan; ARA* needs edge costs ≥ 0")
        if (cost < 0).any():
            raise ValueError(f"an edge has cost {cost.min()!r}; ARA* needs edge costs ≥ 0")
        return CostTable(mu, cost, time, log_p, controller)

    def successors(self, s: int, costs: CostTable) -> tuple[np.ndarray, np.ndarray]:
        """``(targets, costs)`` of the edges leaving state ``s``, in the eager lattice's order."""
        out_t = np.empty(self.n_primitives, dtype=np.int64)
        out_c = np.empty(self.n_primitives)
        n = _kernels.expand(int(s), self.kernel_args, costs.cost, out_t, out_c)
        return out_t[:n], out_c[:n]

    def all_edges(self, costs: CostTable) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(indptr, targets, costs)`` of every state's successors in compressed sparse rows: what
        :func:`rdkbook.planning.lattice.build_lattice` stores (``indptr``, ``target``, the edge costs) —
        for tests and figures, not for planning."""
        return _kernels.expand_all(self.n_states, self.kernel_args, costs.cost, self.n_primitives)

    def edge(self, a: int, b: int) -> dict:
        """What the edge ``a → b`` is: ``primitive``, ``kind``, ``shape``, ``d2``, ``terrain`` (map
        index), ``length`` [m], ``clearance`` [m], ``turn`` [rad]; ``ValueError`` if there is none."""
        prim, d2, terr = _kernels.edge_info(int(a), int(b), self.kernel_args)
        if prim < 0:
            raise ValueError(f"the lattice has no edge from state {a} to state {b}")
        k, row, col = self.state_of(a)
        shape = int(self.shape[k, prim])
        kind = int(self.shape_kind[shape])
        out = {"primitive": int(prim), "kind": kind, "shape": shape, "d2": int(d2), "terrain": int(terr),
               "length": float(self.shape_length[shape]), "turn": float(self.shape_turn[shape]),
               "clearance": float(clearance_of(d2, self.map.resolution)) if kind != TURN else 0.0}
        if kind == CORNER:  # its turn in place: d², terrain and clearance
            d = int(self.params.corner_turns[prim - len(self.params.steps)])
            tcode = int(_kernels.turn_code(self.kernel_args, k, row, col, d))
            out.update(turn_d2=tcode >> 3, turn_terrain=tcode & 7,
                       turn_clearance=float(clearance_of(tcode >> 3, self.map.resolution)))
        return out

    # ------------------------------------------------------------------ the heuristic
    def heuristic_grid(self, model: SuccessModel, goal_cell: tuple[int, int], mu: float = 0.0) -> np.ndarray:
        """:func:`rdkbook.planning.heuristic.heuristic_grid` (the same numbers), computed from the per-cell
        widest clearance and smoothest terrain with a compiled Dijkstra on the implicit 16-connected
        grid (no sparse matrix)."""
        row, col = goal_cell
        fits = self.smoothest < len(self.map.terrains)
        if not fits[row, col]:
            raise ValueError(f"goal cell {goal_cell} is in collision at every heading")
        rates = self.cell_rates(model, mu)
        moves = np.array(NEIGHBOURS_16, dtype=np.int64)
        move_len = np.array([np.hypot(dr, dc) * self.map.resolution for dr, dc in NEIGHBOURS_16])
        return _kernels.grid_dijkstra(rates, row * self.map.shape[1] + col, moves, move_len)

    @functools.cached_property
    def _widest_levels(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The cells the footprint fits in, the distinct widest ``d²`` over them and each one's index
        among those: the same at every μ, so a planner re-planning at a new μ does not sort them again."""
        fits = self.smoothest < len(self.map.terrains)
        values, inverse = np.unique(self.widest_d2[fits], return_inverse=True)
        return fits, values, inverse

    def cell_rates(self, model: SuccessModel, mu: float = 0.0) -> np.ndarray:
        """:func:`rdkbook.planning.heuristic.cell_rates` (the same numbers), pricing each distinct widest
        clearance once."""
        m = self.map
        missing = [t for t in m.terrains if t not in model.terrains]
        if missing:
            raise ValueError(f"the success model has no data for terrain(s) {', '.join(missing)}")
        fits, values, inverse = self._widest_levels
        widest = clearance_of(values, m.resolution)
        per_terrain = np.array([segment_costs(model, mu, 1.0, model.terrains.index(t), widest).cost
                                for t in m.terrains])
        at_least_as_rough = np.minimum.accumulate(per_terrain[::-1], axis=0)[::-1]
        rates = np.full(m.shape, np.inf)
        rates[fits] = at_least_as_rough[self.smoothest[fits], inverse.ravel()]
        return rates

    def turn_bound(self, goal_heading: int) -> np.ndarray:
        return turn_bound(goal_heading, self.params)


def _cover_table(covers: list[list[tuple[int, int]]]) -> tuple[np.ndarray, np.ndarray]:
    """The cells ``(dr, dc)`` of each heading's cover, stacked, and where each heading's start."""
    cells = np.array([rc for cover in covers for rc in cover], dtype=np.int64).reshape(-1, 2)
    return cells, np.cumsum([0] + [len(cover) for cover in covers]).astype(np.int64)


def build_lazy_lattice(m: Map, footprint: Footprint = RDK_FOOTPRINT, params: LatticeParams = LatticeParams(),
                       cspace: ConfigurationSpace | None = None, progress=None) -> LazyLattice:
    """The per-cell step, exit, turn and sweep arrays of a map and robot (once, linear in its cells).

    The shapes and their lengths and angles are those :func:`rdkbook.planning.lattice.build_lattice` gives
    its cost classes (the same rounding), so the costs come out identical.  ``progress(done,
    total)``, if given, is called as the stages finish (configuration space, steps, exits, sweeps).
    """
    total = 4

    def report(done: int) -> None:
        if progress is not None:
            progress(done, total)

    cs = configuration_space(m, footprint) if cspace is None else cspace
    report(1)
    if cs.map is not m or cs.footprint != footprint:
        raise ValueError("cspace was computed for another map or footprint")
    ny, nx = m.shape
    steps, turns_dk, corners = params.steps, params.corner_turns, params.charge_turns
    exit_n = [params.exit_steps(k, m.resolution) for k in range(N_HEADINGS)] if corners else [0] * N_HEADINGS
    vlen = [math.hypot(vx, vy) for vx, vy in HEADING_VECTORS]
    lengths = sorted({round(j * v, 12) for j in steps for v in vlen}
                     | {round(exit_n[k] * vlen[k], 12) for k in range(N_HEADINGS) if corners})
    turns = sorted({round(abs(_turn_angle(k, (k + d) % N_HEADINGS)), 12) for k in range(N_HEADINGS) for d in turns_dk})

    # one pass over the map per array, row by row, writing the cell-major arrays the search reads
    # (rdkbook.planning._kernels): no array of the whole configuration space transposed or converted
    counts = _kernels.d2_histogram(cs.distance2)
    if len(counts) > 1 << 28 or len(m.terrains) > 8:
        raise ValueError("the map is too large (d² ≥ 2²⁸ cells²) or has more than 8 terrains for the lazy lattice")
    # one step of heading k: the cells of its supercover; a corner's exit segment of n steps: the
    # cells of its n steps' supercovers (min and max over the union are those over the steps)
    steps_cover = [supercover(vx, vy) for vx, vy in HEADING_VECTORS]
    step = np.empty((ny, nx, N_HEADINGS), dtype=np.int32)  # cell-major: the 16 headings of a cell in one line
    _kernels.cover_codes(cs.distance2, cs.terrain, *_cover_table(steps_cover), step)
    report(2)
    d2_values = np.flatnonzero(counts).astype(np.int64)
    if corners:
        exit_cover = [sorted({(t * vy + dr, t * vx + dc) for t in range(exit_n[k]) for dr, dc in steps_cover[k]})
                      for k, (vx, vy) in enumerate(HEADING_VECTORS)]
        exit, turn = np.empty_like(step), np.empty_like(step)
        _kernels.cover_codes(cs.distance2, cs.terrain, *_cover_table(exit_cover), exit)
        # turning between k and k + 1: the smaller d² of the two headings, the terrain under the cell
        _kernels.turn_codes(cs.distance2, cs.terrain, turn_d2_cap_of(d2_values, m.resolution), turn)
    else:
        exit = np.zeros((1, 1, N_HEADINGS), dtype=np.int32)
        turn = np.zeros((1, 1, N_HEADINGS), dtype=np.int32)
    report(3)
    obstacle = m.obstacle.astype(np.uint8)
    sweep = np.zeros((ny, nx), dtype=np.uint16)
    turning = params.turning_footprint(footprint)
    kernels = [swept_kernel(turning, HEADING_ANGLES[k], HEADING_ANGLES[(k + 1) % N_HEADINGS], m.resolution)
               for k in range(N_HEADINGS)]
    for k, swept in enumerate(_dilate_max_each(obstacle, kernels, 1)):
        sweep |= swept.astype(np.uint16) << k
    report(4)

    # the shapes: (kind, length code, turn code), numbered in order of first appearance
    shapes: dict[tuple[int, int, int], int] = {}
    shape = np.zeros((N_HEADINGS, params.n_primitives), dtype=np.int64)
    for k in range(N_HEADINGS):
        for i, j in enumerate(steps):
            key = (STRAIGHT, _nearest(lengths, j * vlen[k]), 0)
            shape[k, i] = shapes.setdefault(key, len(shapes))
        for i, d in enumerate(turns_dk, start=len(steps)):
            k1 = (k + d) % N_HEADINGS
            tcode = _nearest(turns, abs(_turn_angle(k, k1)))
            key = (CORNER, _nearest(lengths, exit_n[k1] * vlen[k1]), tcode) if corners else (TURN, 0, tcode)
            shape[k, i] = shapes.setdefault(key, len(shapes))
    keys = list(shapes)
    shape_kind = np.array([kd for kd, _, _ in keys], dtype=np.int8)
    shape_length = np.where(shape_kind != TURN, np.asarray(lengths)[[lc for _, lc, _ in keys]] * m.resolution, 0.0)
    shape_turn = np.where(shape_kind == STRAIGHT, 0.0, np.asarray(turns)[[tc for _, _, tc in keys]])

    if not counts[0]:
        d2_values = np.concatenate([[0], d2_values])
    d2_rank = np.zeros(len(counts), dtype=np.int32)
    d2_rank[d2_values] = np.arange(len(d2_values), dtype=np.int32)
    widest_d2 = cs.distance2.max(axis=0)
    smoothest = np.full(m.shape, len(m.terrains), dtype=np.int8)
    for k in range(N_HEADINGS):
        np.minimum(smoothest, np.where(cs.collision[k], np.int8(len(m.terrains)), cs.terrain[k]), out=smoothest)
    arrays = dict(step=step, exit=exit, exit_n=np.array(exit_n, dtype=np.int64), sweep=sweep, turn=turn, shape=shape, shape_kind=shape_kind,
                  shape_length=shape_length, shape_turn=shape_turn, d2_values=d2_values, d2_rank=d2_rank,
                  widest_d2=widest_d2, smoothest=smoothest)
    for a in arrays.values():
        a.flags.writeable = False
    return LazyLattice(cspace=cs, params=params, **arrays)
