"""ARA*, Anytime Repairing A* (Likhachev, Gordon & Thrun 2003): the paper's search (§IV-A).

The paper plans with ARA* (§IV-A): weighted A* with its heuristic inflated by ``ε`` finds a first
solution quickly, at most ``ε`` times the optimal cost; ARA* then lowers ``ε`` step by step to 1,
and every new search *repairs* the previous one (it keeps all g-values and back-pointers and only
re-expands the states whose g-values improved) instead of starting again.  Each search publishes a
solution with a proven sub-optimality bound ``ε'``.

The code below follows the pseudo-code of Likhachev, Gordon & Thrun (2003), *ARA\\*: Anytime A\\*
with Provable Bounds on Sub-Optimality* (NIPS 16).  Its line numbers appear in the comments::

    procedure fvalue(s)
    01  return g(s) + ε·h(s)
    procedure ImprovePath()
    02  while fvalue(s_goal) > min_{s ∈ OPEN} fvalue(s)
    03      remove s with the smallest fvalue(s) from OPEN
    04      CLOSED = CLOSED ∪ {s}
    05      for each successor s' of s
    06          if s' was never visited by ARA* before then
    07              g(s') = ∞
    08          if g(s') > g(s) + c(s, s')
    09              g(s') = g(s) + c(s, s')
    10              if s' ∉ CLOSED
    11                  insert s' into OPEN with fvalue(s')
    12              else
    13                  insert s' into INCONS
    procedure Main()
    01' g(s_goal) = ∞; g(s_start) = 0
    02' OPEN = CLOSED = INCONS = ∅
    03' insert s_start into OPEN with fvalue(s_start)
    04' ImprovePath()
    05' ε' = min(ε, g(s_goal) / min_{s ∈ OPEN ∪ INCONS} (g(s) + h(s)))
    06' publish current ε'-suboptimal solution
    07' while ε' > 1
    08'     decrease ε
    09'     move states from INCONS into OPEN
    10'     update the priorities for all s ∈ OPEN according to fvalue(s)
    11'     CLOSED = ∅
    12'     ImprovePath()
    13'     ε' = min(ε, g(s_goal) / min_{s ∈ OPEN ∪ INCONS} (g(s) + h(s)))
    14'     publish current ε'-suboptimal solution

Choices this implementation makes where the pseudo-code leaves room (all documented in
:func:`arastar`):

- OPEN is a binary heap with *lazy deletion*: "insert s' into OPEN" when ``s'`` is already there
  pushes a second, smaller key and the stale one is skipped when it surfaces.  Ties in ``fvalue``
  go to the smaller ``h`` (the deeper state), then to the earlier insertion.
- Line 08' lowers ε by ``eps_step`` but never below 1.  Line 07' stops, as in the paper, once
  ``ε' ≤ 1`` has *proved* the solution optimal; if that happens while ``ε > 1`` we make one more,
  free step straight to ``ε = 1`` (it expands nothing: with ``h(goal) = 0`` line 02's test fails at
  once, because ``g(goal) ≤ min (g + h) ≤ min fvalue``), so every complete run ends with an
  ``ε = 1`` solution.
- The loop of line 07' cannot run forever.  The schedule is checked at the call (``eps ≥ 1``
  finite, ``eps_step ≥`` :data:`MIN_EPS_STEP`, at most :data:`MAX_SEARCHES` values of ε), and the
  loop stops after the schedule's ``⌈(ε − 1)/eps_step⌉ + 1`` searches (one more for rounding).  A
  correct run reaches ``ε = 1`` within them; the bound only turns a broken decrease of ε into a
  run that ends with ``ε > 1`` (which the tests catch) instead of a hang.
- ``ε'`` is clamped to at least 1 (line 05' would give 0 when OPEN ∪ INCONS is empty: every state
  is then consistent and the solution optimal).
- "Publish the solution" follows the back-pointers from the goal.  Its cost is summed along that
  path; it can be *below* ``g(goal)`` when a state on it improved after its successor was reached
  (line 09 updates back-pointers of closed states too).  Should a later path ever cost more than
  an earlier one, the earlier one is published again with the new bound (which covers it as well),
  so published costs never increase.
- A time budget interrupts ImprovePath (the clock is read every 1024 expansions and between
  searches); the iterator then stops, and the best solution so far is the last one it yielded.

Two implementations share these semantics exactly (same expansions, same tie-breaking):
:func:`arastar` for any hashable states and a ``successors`` function — the one to read — and
:func:`arastar_ids`, the same lines over integer states and flat Python lists, which the lattice
planner uses because it is several times faster in CPython.
"""

from __future__ import annotations

import heapq
import math
import time
from collections.abc import Callable, Hashable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from itertools import chain

__all__ = ["Solution", "arastar", "arastar_ids", "MAX_SEARCHES", "MIN_EPS_STEP"]

INF = math.inf
#: The most searches (values of ε) a schedule may ask for, ``eps`` lowered by ``eps_step`` to 1.  Far
#: above any useful schedule (the default, 3 by 0.5, has 5); it rejects schedules that would run
#: practically forever (a huge ε, a tiny step).
MAX_SEARCHES = 10_000
#: The smallest ``eps_step``.  ε is rounded to 12 decimals after each decrease (so that 3 − 5 × 0.4
#: is exactly 1); a step near that rounding could leave ε unchanged.
MIN_EPS_STEP = 1e-6
#: Read the clock every this many expansions (reading it costs about as much as an expansion).
_CLOCK_EVERY = 1024


@dataclass(frozen=True)
class Solution:
    """One published ARA* solution (pseudo-code lines 06' and 14').

    Attributes
    ----------
    path : tuple
        The states from start to goal.
    cost : float
        The cost of ``path`` (sum of its edge costs).  It is at most ``g(s_goal)``; ARA* can lower
        a state's g-value after a successor was reached through it, which makes the path cheaper
        than ``g(s_goal)`` says.  Never larger than the previous solution's cost.
    eps : float
        The inflation ``ε`` of the search that found it.
    bound : float
        The sub-optimality bound ``ε'`` of line 05'/13': ``cost ≤ bound × optimal cost``,
        ``1 ≤ bound ≤ eps``.
    expansions : int
        States expanded since the start of the run, over all iterations (cumulative).
    elapsed : float
        Seconds from the start of the run to this solution.
    """

    path: tuple
    cost: float
    eps: float
    bound: float
    expansions: int
    elapsed: float


def _check_schedule(eps: float, eps_step: float,
                    time_budget: float | None) -> tuple[float, float, float | None, int]:
    """Validate a schedule; return it with the most searches the loop of line 07' may make."""
    try:
        eps = float(eps)
        eps_step = float(eps_step)
    except (TypeError, ValueError):
        raise ValueError(f"eps={eps!r} and eps_step={eps_step!r} must be numbers") from None
    if not (math.isfinite(eps) and eps >= 1):
        raise ValueError(f"eps={eps!r} must be a finite number ≥ 1 (the heuristic's inflation ε)")
    if not (math.isfinite(eps_step) and eps_step >= MIN_EPS_STEP):
        raise ValueError(f"eps_step={eps_step!r} must be a finite number ≥ {MIN_EPS_STEP:g} "
                         "(how much line 08' lowers ε)")
    decreases = (eps - 1.0) / eps_step
    if decreases > MAX_SEARCHES - 1:
        raise ValueError(f"eps={eps!r} lowered by eps_step={eps_step!r} would take {math.ceil(decreases) + 1:.3g} "
                         f"searches to reach ε = 1; at most {MAX_SEARCHES} are allowed (raise eps_step)")
    if time_budget is not None:
        time_budget = float(time_budget)
        if not (time_budget >= 0 and math.isfinite(time_budget)):
            raise ValueError(f"time_budget={time_budget!r} s must be None or a finite number ≥ 0")
    # ε takes at most ⌈(ε − 1)/step⌉ + 1 values; one more covers the rounding in _decrease
    return eps, eps_step, time_budget, math.ceil(decreases) + 2


def _decrease(eps: float, eps_step: float, eps_prime: float) -> float:
    """Line 08': lower ε by ``eps_step``, never below 1; straight to 1 once ε' ≤ 1 proved optimality."""
    if eps_prime <= 1.0:
        return 1.0
    return max(1.0, round(eps - eps_step, 12))


def _bound(eps: float, g_goal: float, lower: float) -> float:
    """Lines 05'/13': ``ε' = min(ε, g(goal) / min_{OPEN ∪ INCONS}(g + h))``, clamped to ≥ 1."""
    if g_goal == 0.0 or lower == INF:
        return 1.0
    return max(1.0, min(eps, g_goal / lower))


def _check_cost(cost: float, s, t) -> float:
    cost = float(cost)
    if not cost >= 0:  # also catches NaN
        raise ValueError(f"edge {s!r} → {t!r} has cost {cost!r}; ARA* needs edge costs ≥ 0")
    return cost


def arastar(
    start: Hashable,
    goal: Hashable,
    successors: Callable[[Hashable], Iterable[tuple[Hashable, float]]],
    heuristic: Callable[[Hashable], float],
    *,
    eps: float = 3.0,
    eps_step: float = 0.5,
    time_budget: float | None = None,
) -> Iterator[Solution]:
    """Anytime Repairing A* over any graph: one :class:`Solution` per ε iteration, best last.

    Parameters
    ----------
    start, goal : hashable
        Start and goal states; the goal test is ``state == goal``.
    successors : callable
        ``successors(s)`` yields ``(next_state, edge_cost)`` pairs with ``edge_cost ≥ 0``
        (``inf`` means no edge).  A negative or NaN cost raises ``ValueError`` when met.
    heuristic : callable
        ``heuristic(s)`` estimates the cost from ``s`` to the goal; it is called at most once per
        state.  The bounds hold when it is consistent (``h(s) ≤ c(s, s') + h(s')``, ``h(goal) = 0``),
        as the paper's 2-D Dijkstra heuristic is (§IV-A).
    eps : float
        The first inflation ``ε ≥ 1``.  ``eps=1`` is plain A*; with ``heuristic = 0`` it is Dijkstra.
    eps_step : float
        How much each iteration lowers ``ε`` (line 08'); the last iteration always has ``ε = 1``.
    time_budget : float, optional
        Seconds after which the search stops, even inside an iteration; the solutions already
        yielded stand (the last is the best so far).  A budget that runs out before the first
        solution yields nothing.

    Yields
    ------
    Solution
        After every ImprovePath (lines 06', 14'), with the bound ``ε'``.  Nothing at all if the goal
        cannot be reached (ImprovePath then empties OPEN, and ``g(goal)`` stays ∞).

    Raises
    ------
    ValueError
        For ``eps < 1``, ``eps_step <`` :data:`MIN_EPS_STEP`, a schedule of more than
        :data:`MAX_SEARCHES` searches, a negative budget (at the call), or a negative edge cost or a
        negative/NaN heuristic value (when met).

    Examples
    --------
    >>> graph = {"a": [("b", 1.0), ("c", 4.0)], "b": [("c", 1.0)], "c": []}
    >>> [s.cost for s in arastar("a", "c", lambda s: graph[s], lambda s: 0.0, eps=1.0)]
    [2.0]
    """
    eps, eps_step, time_budget, max_searches = _check_schedule(eps, eps_step, time_budget)
    return _arastar(start, goal, successors, heuristic, eps, eps_step, time_budget, max_searches)


def _arastar(start, goal, successors, heuristic, eps, eps_step, time_budget, max_searches) -> Iterator[Solution]:
    t0 = time.perf_counter()
    deadline = None if time_budget is None else t0 + time_budget
    h_of: dict = {}

    def h(s) -> float:
        """The heuristic, evaluated once per state and checked."""
        value = h_of.get(s)
        if value is None:
            value = float(heuristic(s))
            if not value >= 0:
                raise ValueError(f"heuristic({s!r}) = {value!r}; it must be a number ≥ 0")
            h_of[s] = value
        return value

    g: dict = {start: 0.0}        # 01': g(s_start) = 0; g(s_goal) = ∞ (absent = never visited)
    parent: dict = {start: None}  # back-pointers, reused across iterations like g …
    step: dict = {start: 0.0}     # … and the cost of the edge each one stands for
    open_: dict = {}              # 02': OPEN, as {state: key number of its live heap entry}
    heap: list = []               #      its heap of (fvalue, h, key number, state); stale keys skipped
    closed: set = set()           # 02': CLOSED
    incons: dict = {}             # 02': INCONS (a dict keeps insertion order: deterministic runs)
    counter = 0
    expansions = 0
    best: Solution | None = None

    def insert_open(s) -> None:
        """"Insert s into OPEN with fvalue(s)" (lines 03', 11), fvalue being line 01."""
        nonlocal counter
        counter += 1
        hs = h(s)
        open_[s] = counter
        heapq.heappush(heap, (g[s] + eps * hs, hs, counter, s))

    def improve_path() -> bool:
        """Lines 02–13.  False if the time budget ran out first."""
        nonlocal expansions
        h_goal = h(goal)
        while heap:
            f_min, _, key, s = heap[0]
            if open_.get(s) != key:          # a stale entry: s was re-inserted or left OPEN
                heapq.heappop(heap)
                continue
            if not g.get(goal, INF) + eps * h_goal > f_min:  # 02 (fvalue(goal) vs min over OPEN)
                break
            if deadline is not None and expansions % _CLOCK_EVERY == 0 and time.perf_counter() > deadline:
                return False
            heapq.heappop(heap)              # 03: remove s with the smallest fvalue from OPEN
            del open_[s]
            closed.add(s)                    # 04
            expansions += 1
            g_s = g[s]
            for s2, cost in successors(s):   # 05
                cost = _check_cost(cost, s, s2)
                new = g_s + cost
                if new < g.get(s2, INF):     # 06–08 (never visited ⇔ absent ⇔ g = ∞)
                    g[s2] = new              # 09
                    parent[s2], step[s2] = s, cost
                    if s2 not in closed:     # 10
                        insert_open(s2)      # 11
                    else:
                        incons[s2] = None    # 12–13
        return True

    def publish() -> Solution:
        """Lines 05'/13' and 06'/14': the bound ε' and the solution found by the back-pointers."""
        nonlocal best
        lower = min((g[s] + h(s) for s in chain(open_, incons)), default=INF)
        bound = _bound(eps, g[goal], lower)
        path = [goal]
        while parent[path[-1]] is not None:
            path.append(parent[path[-1]])
        path.reverse()
        cost = sum(step[s] for s in path)  # in path order, as g was summed
        if best is not None and best.cost <= cost:  # keep the better path of an earlier iteration
            path, cost = best.path, best.cost
        best = Solution(tuple(path), cost, eps, bound, expansions, time.perf_counter() - t0)
        return best

    insert_open(start)                       # 03'
    if not improve_path() or g.get(goal, INF) == INF:  # 04'
        return                               # out of time, or the goal is unreachable
    solution = publish()                     # 05'
    yield solution                           # 06'
    searches = 1
    while eps > 1.0 and searches < max_searches:  # 07' (on to ε = 1; bounded, see the module notes)
        searches += 1
        if deadline is not None and time.perf_counter() > deadline:
            return
        eps = _decrease(eps, eps_step, solution.bound)  # 08'
        for s in incons:                     # 09': move states from INCONS into OPEN
            open_[s] = None
        incons.clear()
        keys = list(open_)                   # 10': new priorities fvalue(s) = g + ε h for OPEN
        heap = []
        for s in keys:
            key = open_[s]
            if key is None:
                counter += 1
                key = open_[s] = counter
            heap.append((g[s] + eps * h(s), h(s), key, s))
        heapq.heapify(heap)
        closed.clear()                       # 11'
        if not improve_path():               # 12'
            return
        solution = publish()                 # 13'
        yield solution                       # 14'


def arastar_ids(
    start: int,
    goal: int,
    indptr: Sequence[int],
    targets: Sequence[int],
    edge_class: Sequence[int],
    class_cost: Sequence[float],
    h: Sequence[float],
    *,
    eps: float = 3.0,
    eps_step: float = 0.5,
    time_budget: float | None = None,
) -> Iterator[Solution]:
    """:func:`arastar` over integer states ``0 … n−1`` stored as flat lists: the planner's fast path.

    The graph is in compressed sparse row form: the edges leaving state ``s`` are
    ``j = indptr[s] … indptr[s + 1] − 1``, edge ``j`` goes to ``targets[j]`` and costs
    ``class_cost[edge_class[j]]``.  Edges share a *cost class* when they cost the same for every
    μ (the lattice's straight segments of equal length, terrain and clearance, see
    :mod:`rdkbook.planning.lattice`), so a new μ only re-costs the classes; for a plain graph use
    ``edge_class = range(n_edges)``.  ``h[s] ≥ 0`` is the heuristic (not checked, for speed).

    The lines, the yields, the tie-breaking and the time budget are exactly those of
    :func:`arastar` (the tests check that both expand the same states); only the containers
    differ: lists indexed by state instead of dictionaries.  Pass Python lists, not numpy arrays:
    indexing a numpy array from Python is several times slower.

    Raises
    ------
    ValueError
        For a bad schedule (as :func:`arastar`), a negative or NaN class cost, or a start/goal out of
        range.
    """
    eps, eps_step, time_budget, max_searches = _check_schedule(eps, eps_step, time_budget)
    n = len(indptr) - 1
    for name, s in (("start", start), ("goal", goal)):
        if not 0 <= s < n:
            raise ValueError(f"{name}={s} is not a state of this graph (0 … {n - 1})")
    if any(not c >= 0 for c in class_cost):
        bad = next(c for c in class_cost if not c >= 0)
        raise ValueError(f"an edge has cost {bad!r}; ARA* needs edge costs ≥ 0")
    return _arastar_ids(start, goal, indptr, targets, edge_class, class_cost, h, eps, eps_step, time_budget,
                        max_searches)


def _arastar_ids(start, goal, indptr, targets, edge_class, class_cost, h, eps, eps_step,
                 time_budget, max_searches) -> Iterator[Solution]:
    t0 = time.perf_counter()
    deadline = None if time_budget is None else t0 + time_budget
    n = len(indptr) - 1
    g = [INF] * n          # 01' (every state starts "never visited", g = ∞)
    g[start] = 0.0
    parent = [-1] * n
    key_of = [-1] * n      # OPEN: key number of a state's live heap entry, −1 when not in OPEN
    heap: list = []
    closed = bytearray(n)  # CLOSED
    in_incons = bytearray(n)
    incons: list[int] = []  # INCONS, in insertion order
    state = {"counter": 1, "expansions": 0}
    best: Solution | None = None
    heappush, heappop = heapq.heappush, heapq.heappop

    key_of[start] = 1                                  # 03'
    heap.append((eps * h[start], h[start], 1, start))

    def improve_path(eps: float) -> bool:
        """Lines 02–13 with local names (CPython's fastest lookups)."""
        counter, expansions = state["counter"], state["expansions"]
        h_goal = h[goal]
        complete = True
        while heap:
            f_min, _, key, s = heap[0]
            if key_of[s] != key:                       # stale entry
                heappop(heap)
                continue
            if not g[goal] + eps * h_goal > f_min:     # 02
                break
            if deadline is not None and expansions % _CLOCK_EVERY == 0 and time.perf_counter() > deadline:
                complete = False
                break
            heappop(heap)                              # 03
            key_of[s] = -1
            closed[s] = 1                              # 04
            expansions += 1
            g_s = g[s]
            lo, hi = indptr[s], indptr[s + 1]
            for t, c in zip(targets[lo:hi], edge_class[lo:hi]):  # 05
                new = g_s + class_cost[c]
                if new < g[t]:                         # 06–08
                    g[t] = new                         # 09
                    parent[t] = s
                    if not closed[t]:                  # 10–11
                        counter += 1
                        key_of[t] = counter
                        h_t = h[t]
                        heappush(heap, (new + eps * h_t, h_t, counter, t))
                    elif not in_incons[t]:             # 12–13
                        in_incons[t] = 1
                        incons.append(t)
        state["counter"], state["expansions"] = counter, expansions
        return complete

    def edge_cost(a: int, b: int) -> float:
        return min(class_cost[edge_class[j]] for j in range(indptr[a], indptr[a + 1]) if targets[j] == b)

    def publish(eps: float) -> Solution:
        nonlocal best
        live = (s for _, _, key, s in heap if key_of[s] == key)
        lower = min((g[s] + h[s] for s in chain(live, incons)), default=INF)
        bound = _bound(eps, g[goal], lower)
        path = [goal]
        while parent[path[-1]] != -1:
            path.append(parent[path[-1]])
        path.reverse()
        cost = sum((edge_cost(a, b) for a, b in zip(path, path[1:])), 0.0)
        if best is not None and best.cost <= cost:
            path, cost = list(best.path), best.cost
        best = Solution(tuple(path), cost, eps, bound, state["expansions"], time.perf_counter() - t0)
        return best

    if not improve_path(eps) or g[goal] == INF:        # 04'
        return
    solution = publish(eps)                            # 05'
    yield solution                                     # 06'
    searches = 1
    while eps > 1.0 and searches < max_searches:       # 07'
        searches += 1
        if deadline is not None and time.perf_counter() > deadline:
            return
        eps = _decrease(eps, eps_step, solution.bound)  # 08'
        live = [(s, key) for _, _, key, s in heap if key_of[s] == key]
        counter = state["counter"]
        for s in incons:                               # 09'
            counter += 1
            live.append((s, counter))
            key_of[s] = counter
            in_incons[s] = 0
        incons.clear()
        state["counter"] = counter
        heap[:] = [(g[s] + eps * h[s], h[s], key, s) for s, key in live]  # 10'
        heapq.heapify(heap)
        closed[:] = bytes(n)                           # 11'
        if not improve_path(eps):                      # 12'
            return
        solution = publish(eps)                        # 13'
        yield solution                                 # 14'
