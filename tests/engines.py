"""The two planning engines side by side, for the tests that prove them equal: the readable one (the
eager :func:`rdkbook.planning.lattice.build_lattice` searched by :func:`rdkbook.planning.search.arastar_ids`
and, for the order of expansions, the generic :func:`rdkbook.planning.search.arastar`) and the
default one (:mod:`rdkbook.planning.lazy` searched by :func:`rdkbook.planning.fastsearch.arastar_lazy`,
whose successors and eq. 9 costs :mod:`rdkbook.planning._kernels` computes)."""

from __future__ import annotations

from dataclasses import dataclass

from rdkbook.planning import _kernels, fastsearch
from rdkbook.planning.fastsearch import SearchSpace, arastar_lazy
from rdkbook.planning.heuristic import heuristic_grid, lattice_heuristic, turn_bound
from rdkbook.planning.lattice import Lattice, build_lattice, configuration_space
from rdkbook.planning.lazy import LazyLattice, build_lazy_lattice
from rdkbook.planning.search import Solution, arastar, arastar_ids


@dataclass(frozen=True)
class Searches:
    """One query searched by both engines."""

    eager: Lattice
    lazy: LazyLattice
    reference: list[Solution]          # arastar_ids on the eager lattice
    fast: list[Solution]               # arastar_lazy on the lazy lattice
    reference_order: list[int] | None  # the states the generic arastar expanded, in order
    fast_order: list[int] | None       # … and the fast path, paused after every expansion


def same_solutions(a: list[Solution], b: list[Solution]) -> None:
    """The same ε iterations: path, cost, ε, bound and expansions, exactly."""
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert (x.path, x.cost, x.eps, x.bound, x.expansions) == (y.path, y.cost, y.eps, y.bound, y.expansions)


def search_both(m, footprint, params, model, start: int, goal: int, mu: float, *, eps: float = 3.0,
                eps_step: float = 0.5, order: bool = False) -> Searches:
    """Search from state ``start`` to state ``goal`` at ``mu`` with both engines (and, with
    ``order``, record which state each expanded, in order)."""
    cs = configuration_space(m, footprint)
    eager = build_lattice(m, footprint, params, cspace=cs)
    lazy = build_lazy_lattice(m, footprint, params, cspace=cs)
    k_goal, row, col = eager.state_of(goal)
    grid = heuristic_grid(cs, model, (row, col), mu)
    h = lattice_heuristic(grid, k_goal, params).tolist()
    costs = eager.costs(model, mu)
    indptr, target, edge_class = eager.search_lists
    reference = list(arastar_ids(start, goal, indptr, target, edge_class, costs.cost_list, h, eps=eps,
                                 eps_step=eps_step))
    table = lazy.costs(model, mu)
    turn = turn_bound(k_goal, params)
    if not order:
        fast = list(arastar_lazy(start, goal, lazy, table, grid, turn, eps=eps, eps_step=eps_step))
        return Searches(eager, lazy, reference, fast, None, None)

    edge_cost = eager.edge_costs(costs)
    reference_order: list[int] = []

    def successors(state):
        reference_order.append(state)
        lo, hi = eager.indptr[state], eager.indptr[state + 1]
        return zip(eager.target[lo:hi].tolist(), edge_cost[lo:hi].tolist())

    generic = list(arastar(start, goal, successors, h.__getitem__, eps=eps, eps_step=eps_step))
    same_solutions(generic, reference)

    space = SearchSpace(lazy.n_states)
    fast_order: list[int] = []
    previous: set[int] = set()

    def look(_=None):
        nonlocal previous
        closed = {int(x) for x in space.touched[:space.ctr[4]] if space.meta[x, 3] & _kernels.CLOSED}
        new = closed - previous if previous <= closed else closed  # CLOSED is emptied between iterations
        assert len(new) <= 1
        fast_order.extend(new)
        previous = closed

    saved = fastsearch.CHUNK
    fast = []
    try:
        fastsearch.CHUNK = 1  # a pause after every expansion
        for solution in arastar_lazy(start, goal, lazy, table, grid, turn, eps=eps, eps_step=eps_step,
                                     space=space, progress=look):
            look()
            fast.append(solution)
        look()  # the expansion before a search that ends without a solution (the goal unreachable)
    finally:
        fastsearch.CHUNK = saved
    return Searches(eager, lazy, reference, fast, reference_order, fast_order)
