"""The planner's heuristic: a 2-D Dijkstra from the goal at the fastest controller's speed (§IV-A).

"To obtain a good heuristic function we run a 2D Dijkstra's search from the goal state using the
fastest controller over the 2D discretization of C_free.  This heuristic gives an underestimate of
the cost for the full 3D planning problem" (§IV-A).

The 2-D graph
-------------
Its nodes are the cells where the robot fits at some heading.  Its edges are the **16-connected**
moves (0, ±1), (±1, 0), (±1, ±1), (±1, ±2), (±2, ±1) — exactly the direction vectors of the
lattice's headings.  That is what makes the heuristic admissible: every straight lattice segment is
a chain of these moves between cells it passes through, so it is also a path of the 2-D graph.  An
8-connected grid would *overestimate* the 22.5° family of headings: a (2, 1) step, √5 ≈ 2.24 cells
long, would cost a diagonal plus an axis move, 1 + √2 ≈ 2.41 cells.

Edge costs
----------
A 2-D move of ``d`` metres between cells ``a`` and ``b`` costs ``d · max(w(a), w(b))``, where
``w(c)`` (:func:`cell_rates`) is the least cost per metre that any lattice segment through ``c`` can
have.  The paper's heuristic is time at the fastest controller's speed: ``w(c) = 1 / u(c)`` with
``u(c)`` the fastest speed of any controller on any terrain at least as rough as the smoothest terrain
the footprint can stand on in ``c`` (a segment's terrain is the roughest its footprint touches, so
it is at least that rough).  That is ``μ = 0`` here.  For ``μ > 0`` we also charge the least risk
term ``−μ log P`` a segment through ``c`` can have — the one at the largest clearance ``c`` has at
any heading — which leaves the bound valid and makes it much tighter where the gaps are narrow
(the search then expands far fewer states at large μ; notebook 05 compares the two).

Each lattice edge costs at least the 2-D path it covers (turns cost ≥ 0), so the Dijkstra distance is
a lower bound on the cost to go (admissible) and satisfies ``h(s) ≤ c(s, s') + h(s')`` (consistent),
as ARA*'s bounds need.  ``tests/planning/test_heuristic.py`` checks it against a full backward Dijkstra over
the lattice.
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING

import numpy as np

from ..risk.success import SuccessModel, segment_costs
from .lattice import HEADING_ANGLES, ConfigurationSpace, LatticeParams

if TYPE_CHECKING:  # pragma: no cover
    from scipy.sparse import csr_matrix

__all__ = ["NEIGHBOURS_16", "NEIGHBOURS_8", "cell_rates", "grid_graph", "heuristic_grid", "RELAX_CELLS",
           "relaxed_distances", "turn_bound", "lattice_heuristic"]

#: The 16-connected moves ``(drow, dcol)``: the lattice's direction vectors.
NEIGHBOURS_16: tuple[tuple[int, int], ...] = (
    (0, 1), (1, 2), (1, 1), (2, 1), (1, 0), (2, -1), (1, -1), (1, -2),
    (0, -1), (-1, -2), (-1, -1), (-2, -1), (-1, 0), (-2, 1), (-1, 1), (-1, 2),
)
#: The 8-connected moves, for comparison (they overestimate (2, 1) lines).
NEIGHBOURS_8: tuple[tuple[int, int], ...] = ((0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1))


def cell_rates(cspace: ConfigurationSpace, model: SuccessModel, mu: float = 0.0) -> np.ndarray:
    """``w(c)`` [s/m]: the least eq. 9 cost per metre of any lattice segment through cell ``c``.

    A segment's cost is proportional to its length, ``J = l · J₁(ρ, δ)`` with ``J₁`` the cost of a
    1 m segment (:func:`rdkbook.risk.success.segment_costs` with ``l = 1``), and ``J₁`` can only fall as
    the clearance ``δ`` grows.  A segment through ``c`` has a clearance at most ``δ_max(c)``, the
    largest clearance of ``c`` over the headings, and a terrain at least as rough as the smoothest
    terrain the footprint can stand on in ``c``; so ``w(c)`` is the least ``J₁(ρ', δ_max(c))`` over
    those terrains ``ρ'``.  With ``μ = 0`` this is ``1 / (fastest speed)``: the paper's heuristic.
    ``inf`` where the robot fits at no heading.
    """
    m = cspace.map
    missing = [t for t in m.terrains if t not in model.terrains]
    if missing:
        raise ValueError(f"the success model has no data for terrain(s) {', '.join(missing)}")
    fits = cspace.fits
    widest = cspace.clearance.max(axis=0)[fits]
    smoothest = np.where(cspace.collision, len(m.terrains), cspace.terrain).min(axis=0)[fits]
    per_terrain = np.array([segment_costs(model, mu, 1.0, model.terrains.index(t), widest).cost
                            for t in m.terrains])
    # least over this terrain and every rougher one (rougher is usually costlier, but need not be)
    at_least_as_rough = np.minimum.accumulate(per_terrain[::-1], axis=0)[::-1]
    rates = np.full(m.shape, np.inf)
    rates[fits] = np.take_along_axis(at_least_as_rough, smoothest[None, :], axis=0)[0]
    return rates


def grid_graph(rates: np.ndarray, resolution: float, neighbours=NEIGHBOURS_16) -> csr_matrix:
    """The 2-D graph: a sparse matrix of costs between neighbouring cells of finite ``rates``.

    A move of ``d`` metres between cells ``a`` and ``b`` costs ``d · max(w(a), w(b))``: a segment
    passes through both, so its cost per metre is at least either rate.
    """
    from scipy.sparse import csr_matrix

    fits = np.isfinite(rates)
    ny, nx = fits.shape
    ids = np.arange(ny * nx).reshape(ny, nx)
    rows, cols, times = [], [], []
    for dr, dc in neighbours:
        r0, r1 = max(0, -dr), min(ny, ny - dr)
        c0, c1 = max(0, -dc), min(nx, nx - dc)
        a = (slice(r0, r1), slice(c0, c1))
        b = (slice(r0 + dr, r1 + dr), slice(c0 + dc, c1 + dc))
        ok = fits[a] & fits[b]
        rows.append(ids[a][ok])
        cols.append(ids[b][ok])
        times.append(np.hypot(dr, dc) * resolution * np.maximum(rates[a][ok], rates[b][ok]))
    return csr_matrix((np.concatenate(times), (np.concatenate(rows), np.concatenate(cols))), shape=(ny * nx, ny * nx))


def heuristic_grid(cspace: ConfigurationSpace, model: SuccessModel, goal_cell: tuple[int, int],
                   mu: float = 0.0, neighbours=NEIGHBOURS_16) -> np.ndarray:
    """Cost to go from every cell to ``goal_cell`` on the 2-D graph (``inf`` where it cannot be reached).

    scipy's Dijkstra over :func:`grid_graph`, or on a small grid while scipy's graph module is not
    loaded :func:`relaxed_distances`, which gives the same numbers without importing scipy.

    Parameters
    ----------
    cspace : ConfigurationSpace
    model : SuccessModel
        Supplies the controllers' speeds (and probabilities) per terrain.
    goal_cell : (row, col)
    mu : float
        ``0``: the paper's heuristic, time at the fastest controller's speed.  ``μ > 0`` adds the
        least risk term a segment through each cell can have (:func:`cell_rates`), a tighter bound
        for the same μ of eq. 9.
    neighbours : sequence of (drow, dcol)
        The connectivity; keep the default :data:`NEIGHBOURS_16` (see the module docstring).
    """
    m = cspace.map
    row, col = goal_cell
    if not cspace.fits[row, col]:
        raise ValueError(f"goal cell {goal_cell} is in collision at every heading")
    rates = cell_rates(cspace, model, mu)
    if rates.size <= RELAX_CELLS and "scipy.sparse.csgraph" not in sys.modules:  # the same numbers
        return relaxed_distances(rates, m.resolution, goal_cell, neighbours)
    from scipy.sparse.csgraph import dijkstra

    graph = grid_graph(rates, m.resolution, neighbours)
    ny, nx = m.shape
    # the graph is symmetric, so distances from the goal are the costs to go
    return dijkstra(graph, directed=True, indices=row * nx + col).reshape(ny, nx)


#: Grids of at most this many cells get their distances from :func:`relaxed_distances` (numpy alone)
#: rather than scipy's Dijkstra when scipy's graph module is not loaded yet: its import takes longer
#: than a small map's whole plan.
RELAX_CELLS = 20_000


def relaxed_distances(rates: np.ndarray, resolution: float, goal_cell: tuple[int, int],
                      neighbours=NEIGHBOURS_16) -> np.ndarray:
    """The distances of :func:`heuristic_grid` without scipy: every move of :func:`grid_graph`, whole
    grid at a time, lowers ``d(b)`` to ``d(a) + w(a, b)`` until nothing changes (Bellman–Ford).

    The same numbers as Dijkstra's, to the last bit: both end at ``d(b) = min over a of d(a) + w(a, b)``
    (in floating point; Dijkstra's later neighbours cannot lower it, since ``d(a) ≥ d(b)`` for them), and
    with positive weights that system has one solution — at the least ``d`` where two solutions
    differed, the neighbour giving it would differ at a smaller one.  The rounds grow with the map's
    size, so it serves small maps (:data:`RELAX_CELLS`).
    """
    ny, nx = rates.shape
    fits = np.isfinite(rates)
    row, col = goal_cell
    dist = np.full((ny, nx), np.inf)
    dist[row, col] = 0.0
    moves = []
    for dr, dc in neighbours:  # the weights exactly as grid_graph computes them
        r0, r1 = max(0, -dr), min(ny, ny - dr)
        c0, c1 = max(0, -dc), min(nx, nx - dc)
        a = (slice(r0, r1), slice(c0, c1))
        b = (slice(r0 + dr, r1 + dr), slice(c0 + dc, c1 + dc))
        ok = fits[a] & fits[b]
        w = np.full(ok.shape, np.inf)
        w[ok] = np.hypot(dr, dc) * resolution * np.maximum(rates[a][ok], rates[b][ok])
        moves.append((a, b, w))
    changed = True
    while changed:
        changed = False
        for a, b, w in moves:
            through = dist[a] + w
            here = dist[b]
            lower = through < here
            if lower.any():
                here[lower] = through[lower]
                changed = True
    return dist


def turn_bound(goal_heading: int, params: LatticeParams) -> np.ndarray:
    """``(16,)``: a lower bound on the turning cost from each heading to the goal's.

    Free turns (the paper): 0.  Charged corners: a corner of ``d`` heading steps turning ``|Δθ|``
    costs ``max(0, |Δθ| − θ_max) / ω ≥ (|Δθ| − d θ_max) / ω``, and the right side adds up along
    any sequence of corners; so from a heading ``K`` steps and ``Θ`` radians from the goal's (the
    short way) every path pays at least ``max(0, Θ − K θ_max) / ω`` — the most the controller can
    absorb while walking is ``θ_max`` per step.  It is a cost of the corners' turns only, and the
    2-D heuristic one of straight travel only (a corner's exit included), so their sum is still a
    lower bound, and it falls by at most a corner's turning cost along a corner edge and not at all
    along a straight one, so the sum stays consistent.
    """
    if not params.charge_turns:
        return np.zeros(len(HEADING_ANGLES))
    delta = np.abs((HEADING_ANGLES - HEADING_ANGLES[goal_heading] + np.pi) % (2 * np.pi) - np.pi)
    k = np.arange(len(HEADING_ANGLES))
    steps = np.minimum((k - goal_heading) % len(k), (goal_heading - k) % len(k))
    return np.maximum(0.0, delta - steps * params.max_heading_error) / params.turn_rate


def lattice_heuristic(grid: np.ndarray, goal_heading: int, params: LatticeParams) -> np.ndarray:
    """``h`` of every lattice state ``(k, row, col)``: ``heuristic_grid[row, col] + turn_bound[k]``,
    flattened in the lattice's state order."""
    return (grid[None, :, :] + turn_bound(goal_heading, params)[:, None, None]).ravel()
