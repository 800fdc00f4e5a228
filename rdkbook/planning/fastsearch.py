"""ARA* over the lazy lattice, compiled: the planner's fast path (§IV-A).

:func:`arastar_lazy` runs exactly the lines, yields, tie-breaking and bounds of
:func:`rdkbook.planning.search.arastar` and :func:`rdkbook.planning.search.arastar_ids` — the tests check that it
expands the same states in the same order with the same costs — but

- a state's successors and their eq. 9 costs are generated when it is expanded
  (:func:`rdkbook.planning._kernels.expand` over the arrays of :class:`rdkbook.planning.lazy.LazyLattice` and a
  :class:`~rdkbook.planning.lazy.CostTable`), not stored for all states beforehand;
- the heuristic is the 2-D grid plus the turn bound of the state's heading, added when a state is
  first queued (``h(s) = grid[cell] + turn_bound[k]``, the same sum
  :func:`rdkbook.planning.heuristic.lattice_heuristic` makes), not a list over all states;
- ImprovePath (lines 02–13) is compiled with numba and runs in chunks of expansions; between chunks
  Python reads the clock (the time budget), reports progress and enlarges the containers when
  needed.  Lines 01'–14' stay in Python below.

The per-state records (:class:`SearchSpace`: g, back-pointer, heap position and flags in 16 bytes)
are allocated once per planner with ``np.zeros``, so the operating system only commits the pages a
search writes to, and a new search clears just the states the previous one touched.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator

import numpy as np

from . import _kernels
from .lazy import CostTable, LazyLattice
from .search import Solution, _bound, _check_schedule, _decrease

__all__ = ["SearchSpace", "arastar_lazy"]

#: Expansions per compiled chunk between two looks at the clock (a few milliseconds).
CHUNK = 1 << 12


class SearchSpace:
    """The containers of one search at a time over ``n`` states: g, back-pointers, OPEN keys and
    flags per state (zero-initialised, committed by the OS page by page as the search writes), and
    the heap, INCONS and touched-state lists (grown by doubling)."""

    def __init__(self, n: int, capacity: int = 1 << 15) -> None:
        self.n = int(n)
        if self.n >= 1 << 31:
            raise ValueError(f"{self.n} states: the search's records hold state ids below 2³¹")
        # one 16-byte record per state (see rdkbook.planning._kernels): g, back-pointer, heap position | flags;
        # in small pages, so a search commits (and zeroes) only the pages of the states it touches
        self.records = _zeros_small_pages((self.n, 2))
        self.g = self.records[:, 0]
        self.meta = self.records.view(np.int32).reshape(self.n, 4)
        self.heap = np.empty((capacity, 4))
        self.incons = np.empty(capacity, dtype=np.int64)
        self.touched = np.empty(capacity, dtype=np.int64)
        self.ctr = np.zeros(5, dtype=np.int64)  # counter, expansions, heap size, incons size, touched size
        self.owner: object | None = None

    def reset(self) -> None:
        _kernels.reset(self.meta, self.touched, self.ctr)

    def ensure(self, heap: int, incons: int, touched: int) -> None:
        """Room for at least this many heap entries, INCONS states and touched states."""
        def grown(a: np.ndarray, need: int) -> np.ndarray:
            if a.shape[0] >= need:
                return a
            b = np.empty(max(need, 2 * a.shape[0]), dtype=a.dtype)
            b[:a.shape[0]] = a
            return b
        if self.heap.shape[0] < heap:
            new = np.empty((max(heap, 2 * self.heap.shape[0]), 4))
            new[:self.heap.shape[0]] = self.heap
            self.heap = new
        self.incons = grown(self.incons, incons)
        self.touched = grown(self.touched, touched)

    @property
    def expansions(self) -> int:
        return int(self.ctr[1])


def _zeros_small_pages(shape) -> np.ndarray:
    """``np.zeros(shape)`` without numpy's transparent-huge-page advice: a first touch then zeroes a
    4 KiB page, not 2 MiB (faster first solutions, and the peak memory is what the search touched)."""
    try:
        from numpy._core import multiarray
        toggle = multiarray._set_madvise_hugepage
    except (ImportError, AttributeError):
        return np.zeros(shape)
    previous = toggle(False)
    try:
        return np.zeros(shape)
    finally:
        toggle(previous)


def arastar_lazy(start: int, goal: int, lattice: LazyLattice, costs: CostTable, grid: np.ndarray,
                 turn: np.ndarray, *, eps: float = 3.0, eps_step: float = 0.5, time_budget: float | None = None,
                 space: SearchSpace | None = None,
                 progress: Callable[[int], None] | None = None) -> Iterator[Solution]:
    """:func:`rdkbook.planning.search.arastar_ids` on a :class:`~rdkbook.planning.lazy.LazyLattice`: one
    :class:`~rdkbook.planning.search.Solution` per ε iteration, best last.

    Parameters
    ----------
    start, goal : int
        Lattice state ids.
    lattice : LazyLattice
    costs : CostTable
        Eq. 9 at the query's μ (:meth:`LazyLattice.costs`).
    grid : float array (ny, nx)
        The 2-D heuristic to the goal (:meth:`LazyLattice.heuristic_grid`).
    turn : float array (16,)
        The turn bound to the goal heading (:func:`rdkbook.planning.heuristic.turn_bound`).
    eps, eps_step, time_budget
        As :func:`rdkbook.planning.search.arastar`.
    space : SearchSpace, optional
        Containers to reuse (a planner keeps one); one search at a time may use them.
    progress : callable, optional
        Called with the cumulative expansions every few thousand expansions.
    """
    eps, eps_step, time_budget, max_searches = _check_schedule(eps, eps_step, time_budget)
    n = lattice.n_states
    for name, s in (("start", start), ("goal", goal)):
        if not 0 <= s < n:
            raise ValueError(f"{name}={s} is not a state of this graph (0 … {n - 1})")
    grid = np.ascontiguousarray(grid, dtype=float).ravel()
    turn = np.ascontiguousarray(turn, dtype=float)
    if space is None:
        space = SearchSpace(n)
    elif space.n != n:
        raise ValueError(f"the search space holds {space.n} states, the lattice {n}")
    return _arastar_lazy(int(start), int(goal), lattice, costs, grid, turn, eps, eps_step, time_budget,
                         space, progress, max_searches)


def _arastar_lazy(start, goal, lattice, costs, grid, turn, eps, eps_step, time_budget, space,
                  progress, max_searches) -> Iterator[Solution]:
    t0 = time.perf_counter()
    deadline = None if time_budget is None else t0 + time_budget
    lat, cost = lattice.kernel_args, costs.cost
    room = lattice.n_primitives
    out_t = np.empty(room, dtype=np.int64)
    out_c = np.empty(room)
    token = object()
    space.owner = token
    space.reset()                                       # forget the previous search
    _kernels.start_search(start, eps, grid, turn, space.g, space.meta, space.heap, space.touched, space.ctr)  # 01'–03'
    best: Solution | None = None

    def check_owner() -> None:
        if space.owner is not token:
            raise RuntimeError("another search started on these containers; run one search at a time per planner")

    def improve_path(eps: float) -> bool:             # lines 02–13, compiled, in chunks
        while True:
            check_owner()
            if deadline is not None and time.perf_counter() > deadline:
                return False
            status = _kernels.improve_path(goal, eps, grid, turn, lat, cost, space.g, space.meta, space.heap,
                                           space.incons, space.touched, space.ctr, CHUNK, out_t, out_c)
            if status == _kernels.GROW:
                size, n_incons, n_touched = (int(v) for v in space.ctr[2:5])
                space.ensure(2 * (size + room), 2 * (n_incons + room), 2 * (n_touched + room))
            elif status == _kernels.PAUSED:
                if progress is not None:
                    progress(space.expansions)
            else:
                return True

    def g_goal() -> float:
        return float(space.g[goal]) if space.meta[goal, 3] & _kernels.TOUCHED else math.inf

    def publish(eps: float) -> Solution:               # 05'/13' and 06'/14'
        nonlocal best
        lower = _kernels.lower_bound(grid, turn, space.g, space.heap, space.incons, space.ctr)
        bound = _bound(eps, g_goal(), float(lower))
        path, path_cost = _kernels.back_path(goal, space.meta, lat, cost, out_t, out_c)
        path, path_cost = tuple(path.tolist()), float(path_cost)
        if best is not None and best.cost <= path_cost:
            path, path_cost = best.path, best.cost
        best = Solution(path, path_cost, eps, bound, space.expansions, time.perf_counter() - t0)
        return best

    if not improve_path(eps) or g_goal() == math.inf:  # 04'
        return
    solution = publish(eps)                            # 05'
    yield solution                                     # 06'
    searches = 1
    while eps > 1.0 and searches < max_searches:       # 07' (bounded as rdkbook.planning.search's)
        searches += 1
        check_owner()
        if deadline is not None and time.perf_counter() > deadline:
            return
        eps = _decrease(eps, eps_step, solution.bound)  # 08'
        size, n_incons = int(space.ctr[2]), int(space.ctr[3])
        space.ensure(size + n_incons + room, n_incons + room, int(space.ctr[4]) + room)
        _kernels.reopen(eps, grid, turn, space.g, space.meta, space.heap, space.incons,
                        space.touched, space.ctr)      # 09'–11'
        if not improve_path(eps):                      # 12'
            return
        solution = publish(eps)                        # 13'
        yield solution                                 # 14'
