"""Direct contracts of the planner's heuristic (paper §IV-A): admissible, consistent — and tight
enough that an inflated one (a heuristic × 1.3, an 8-connected grid) is caught.

Each test names the behaviour it protects; a plausible one-line bug in :mod:`rdkbook.planning.heuristic`
fails one of them by name (``tools/mutate.py`` keeps that true).  A small map, a full backward
Dijkstra over its lattice as the truth.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from rdkbook.planning.lattice import HEADING_ANGLES, HEADING_VECTORS, POINT, RDK_FOOTPRINT, LatticeParams
from rdkbook.planning.maps import map_from_boxes
from rdkbook.planning.planner import Planner, synthetic_model

MAP = map_from_boxes(2.0, 1.5, 0.05, ("carpet", "rocky"), obstacles=[(0.9, 1.1, 0.0, 0.6)],
                     patches=[("rocky", (0.2, 0.7, 0.9, 1.5))], name="small")
GOAL = (1.6, 0.9, 0.0)
MODEL = synthetic_model()


@pytest.fixture(scope="module", params=[(POINT, True, "fast"), (RDK_FOOTPRINT, True, "fast"), (POINT, False, "fast"),
                                        (RDK_FOOTPRINT, True, "eager")],
                ids=["point", "rdk", "point-free-turns", "rdk-eager"])
def planner(request) -> Planner:
    """Planners of both engines: the default's heuristic is the lazy lattice's compiled grid, the
    eager engine's :func:`rdkbook.planning.heuristic.heuristic_grid`."""
    footprint, charge, engine = request.param
    return Planner(MAP, footprint, MODEL, LatticeParams(charge_turns=charge), engine=engine)


def truth_and_h(planner: Planner, mu: float):
    lat = planner.lattice
    goal = planner.state(GOAL, "goal")
    costs = lat.edge_costs(planner.costs(mu))
    graph = csr_matrix((costs, lat.target, lat.indptr), shape=(lat.n_states,) * 2)
    truth = dijkstra(graph.T, indices=goal)
    return goal, truth, np.asarray(planner.heuristic(goal, mu)), costs


@pytest.mark.parametrize("mu", [0.0, 5.0, 100.0])
def test_heuristic_is_admissible_and_consistent(planner, mu):
    goal, truth, h, costs = truth_and_h(planner, mu)
    lat = planner.lattice
    reach = np.isfinite(truth)
    assert reach.sum() > 500 and h[goal] == 0.0
    assert np.all(h[reach] <= truth[reach] * (1 + 1e-12) + 1e-12)           # never overestimates
    source = np.repeat(np.arange(lat.n_states), np.diff(lat.indptr))
    finite = np.isfinite(h[source]) & np.isfinite(costs)
    assert np.all(h[source][finite] <= costs[finite] + h[lat.target][finite] + 1e-9)  # consistent


def test_heuristic_is_tight_where_the_robot_can_drive_straight_to_the_goal(planner):
    """At μ = 0 the heuristic is the time at the fastest speed: exact for a state straight behind
    the goal on carpet, so any inflation of it (× 1.3, a longer 2-D path) overestimates there."""
    goal, truth, h, _ = truth_and_h(planner, 0.0)
    behind = planner.state((GOAL[0] - 0.4, GOAL[1], 0.0))
    assert truth[behind] > 0
    assert h[behind] == pytest.approx(truth[behind], rel=1e-9)
    assert np.any((1.3 * h > truth * (1 + 1e-9)) & np.isfinite(truth))


@pytest.mark.parametrize("engine", ["eager", "fast"])
def test_heuristic_is_tight_along_every_lattice_direction(engine):
    """The 16-connected 2-D graph follows every heading's direction vector: from a state a few steps
    behind the goal along heading k, the lattice's straight run and the heuristic agree (the eager
    engine's heuristic.heuristic_grid and the lazy lattice's own)."""
    planner = Planner(MAP, POINT, MODEL, LatticeParams(charge_turns=False), engine=engine)
    lat = planner.lattice
    centre = (1.525, 1.125)  # open carpet
    for k in (0, 1, 2, 3):
        vx, vy = HEADING_VECTORS[k]
        goal = planner.state((centre[0], centre[1], HEADING_ANGLES[k]))
        start = planner.state((centre[0] - 2 * vx * 0.05, centre[1] - 2 * vy * 0.05, HEADING_ANGLES[k]))
        costs = lat.edge_costs(planner.costs(0.0))
        graph = csr_matrix((costs, lat.target, lat.indptr), shape=(lat.n_states,) * 2)
        truth = dijkstra(graph, indices=start)[goal]
        assert planner.heuristic(goal, 0.0)[start] == pytest.approx(truth, rel=1e-9), f"heading {k}"


def test_heuristic_depends_on_mu_and_grows_with_it(planner):
    goal = planner.state(GOAL, "goal")
    h0 = np.asarray(planner.heuristic(goal, 0.0))
    h100 = np.asarray(planner.heuristic(goal, 100.0))
    finite = np.isfinite(h0)
    assert np.all(h100[finite] >= h0[finite] - 1e-12) and np.any(h100[finite] > h0[finite] + 1e-6)
