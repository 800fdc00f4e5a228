"""The 2-D Dijkstra heuristic (rdkbook.planning.heuristic) never overestimates the true cost to go.

The truth is a full backward Dijkstra (scipy.sparse.csgraph) over the whole lattice, from the goal.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from rdkbook.planning.heuristic import NEIGHBOURS_8, NEIGHBOURS_16, cell_rates, heuristic_grid, lattice_heuristic, turn_bound
from rdkbook.planning.lattice import POINT, RDK_FOOTPRINT, LatticeParams, build_lattice, configuration_space
from rdkbook.planning.maps import EXAMPLE_GOAL, Map, example_map
from rdkbook.planning.planner import synthetic_model
from rdkbook.risk.success import SuccessModel


def lattice_graph(lat, model, mu) -> csr_matrix:
    costs = lat.edge_costs(lat.costs(model, mu))
    return csr_matrix((costs, lat.target, lat.indptr), shape=(lat.n_states, lat.n_states))


def cost_to_go(lat, model, mu, goal) -> np.ndarray:
    return dijkstra(lattice_graph(lat, model, mu).T, indices=goal)


def check_admissible(lat, model, mu, goal, risk=True):
    k, row, col = lat.state_of(goal)
    grid = heuristic_grid(lat.cspace, model, (row, col), mu if risk else 0.0)
    h = lattice_heuristic(grid, k, lat.params)
    truth = cost_to_go(lat, model, mu, goal)
    reachable = np.isfinite(truth)
    assert reachable.sum() > 1000
    assert np.all(h[reachable] <= truth[reachable] * (1 + 1e-12) + 1e-12)
    assert h[goal] == 0.0
    return h, truth


@pytest.mark.parametrize("footprint", [RDK_FOOTPRINT, POINT], ids=["rdk", "point"])
@pytest.mark.parametrize("charge_turns", [True, False], ids=["turn-time", "free-turns"])
@pytest.mark.parametrize("mu", [0.0, 5.0, 100.0])
def test_heuristic_is_admissible_on_the_example_map(footprint, charge_turns, mu):
    m = example_map()
    lat = build_lattice(m, footprint, LatticeParams(charge_turns=charge_turns))
    gx, gy, _ = EXAMPLE_GOAL
    goal = lat.state_id(0, *m.cell(gx, gy))
    h, truth = check_admissible(lat, synthetic_model(), mu, goal)
    if mu == 0 and charge_turns is False:
        # the paper's heuristic is exact along straight runs towards the goal
        start = lat.state_id(0, *m.cell(3.1, gy))  # on carpet all the way
        assert h[start] == pytest.approx(truth[start])


def test_paper_heuristic_is_admissible_and_looser():
    m = example_map()
    lat = build_lattice(m, RDK_FOOTPRINT)
    goal = lat.state_id(0, *m.cell(*EXAMPLE_GOAL[:2]))
    paper, truth = check_admissible(lat, synthetic_model(), 50.0, goal, risk=False)
    risk, _ = check_admissible(lat, synthetic_model(), 50.0, goal, risk=True)
    finite = np.isfinite(truth)
    assert np.all(paper[finite] <= risk[finite] + 1e-12) and np.any(paper[finite] < risk[finite])


def test_eight_connected_grid_overestimates_the_lattice():
    """Why the heuristic is 16-connected: along (2, 1) an 8-connected path is 1 + √2 cells for √5."""
    m = Map(np.zeros((30, 30), dtype=bool), np.zeros((30, 30), dtype=int), ("carpet",), 0.05)
    lat = build_lattice(m, POINT, LatticeParams(charge_turns=False))
    model = synthetic_model()
    goal = lat.state_id(1, 10, 20)
    truth = cost_to_go(lat, model, 0.0, goal)
    start = lat.state_id(1, 5, 10)                   # 5 (2, 1) steps from the goal, same heading
    for neighbours, over in ((NEIGHBOURS_16, False), (NEIGHBOURS_8, True)):
        grid = heuristic_grid(lat.cspace, model, (10, 20), 0.0, neighbours)
        h = lattice_heuristic(grid, 1, lat.params)
        assert (h[start] > truth[start] + 1e-9) == over
    assert truth[start] == pytest.approx(5 * math.sqrt(5) * 0.05 / 0.623)


def test_turn_bound():
    params = LatticeParams()
    tb = turn_bound(0, params)
    theta_max = params.max_heading_error
    # every heading step can absorb θ_max while walking: 180° in 8 steps, 90° in 4
    assert tb[0] == 0 and tb[8] == pytest.approx((math.pi - 8 * theta_max) / params.turn_rate)
    assert tb[4] == pytest.approx(tb[12]) == pytest.approx((math.pi / 2 - 4 * theta_max) / params.turn_rate)
    # the cheapest single corner (18.4°) bounds a heading one step away
    assert tb[1] == pytest.approx((math.atan2(1, 2) - theta_max) / params.turn_rate)
    assert not turn_bound(3, LatticeParams(charge_turns=False)).any()


def test_rates_at_mu_zero_are_the_fastest_speeds():
    m = example_map()
    cs = configuration_space(m, RDK_FOOTPRINT)
    model = synthetic_model()
    rates = cell_rates(cs, model, 0.0)
    assert rates[17, 4] == pytest.approx(1 / 0.623)     # carpet: the fast controller
    assert rates[17, 40] == pytest.approx(1 / 0.591)    # in the rocky gap
    assert np.isinf(rates[5, 40])                       # inside block A the robot fits nowhere


@st.composite
def graded_maps(draw):
    ny, nx = draw(st.integers(8, 16)), draw(st.integers(8, 16))
    cells = ny * nx
    obstacle = np.array(draw(st.lists(st.sampled_from([False] * 5 + [True]), min_size=cells,
                                      max_size=cells))).reshape(ny, nx)
    terrain = np.array(draw(st.lists(st.integers(0, 3), min_size=cells, max_size=cells))).reshape(ny, nx)
    goal = (draw(st.integers(0, 15)), draw(st.integers(0, ny - 1)), draw(st.integers(0, nx - 1)))
    obstacle[goal[1:]] = False
    # speeds need not fall with roughness: here "tougher" is the fastest terrain
    speed = draw(st.lists(st.floats(0.2, 0.8), min_size=4, max_size=4))
    spread = draw(st.lists(st.floats(0.02, 0.3), min_size=8, max_size=8))
    mu = draw(st.sampled_from([0.0, 1.0, 20.0]))
    return obstacle, terrain, goal, speed, spread, mu


@settings(max_examples=15, deadline=None)
@given(graded_maps())
def test_heuristic_is_admissible_on_random_graded_maps(case):
    obstacle, terrain, goal, speed, spread, mu = case
    names = ("easy", "tough", "tougher", "toughest")
    m = Map(obstacle, terrain, names, 0.05)
    model = SuccessModel.synthetic(
        {(c, t): spread[2 * i + j] for i, t in enumerate(names) for j, c in enumerate(("slow", "fast"))},
        {(c, t): speed[i] * (1.0 if c == "slow" else 1.5) for i, t in enumerate(names) for c in ("slow", "fast")})
    lat = build_lattice(m, POINT, LatticeParams(charge_turns=bool(mu)))
    g = lat.state_id(*goal)
    k, row, col = goal
    h = lattice_heuristic(heuristic_grid(lat.cspace, model, (row, col), mu), k, lat.params)
    truth = cost_to_go(lat, model, mu, g)
    finite = np.isfinite(truth)
    assert np.all(h[finite] <= truth[finite] * (1 + 1e-12) + 1e-12)


def test_goal_in_collision_is_an_error():
    m = example_map()
    cs = configuration_space(m, RDK_FOOTPRINT)
    with pytest.raises(ValueError, match="collision"):
        heuristic_grid(cs, synthetic_model(), (5, 40))


# ---------------------------------------------------------------------- without scipy (issue 24)
@settings(max_examples=40, deadline=None)
@given(st.data())
def test_relaxed_distances_are_scipys_dijkstra_to_the_bit(data):
    from rdkbook.planning.heuristic import grid_graph, relaxed_distances

    from strategies import small_maps

    m = data.draw(small_maps(max_cells=30))
    rates = np.where(m.obstacle, np.inf, 1.0 / np.array([0.6, 0.37, 0.21])[m.terrain])
    rates = rates * data.draw(st.sampled_from([1.0, 1.7, 13.3]))
    free = np.argwhere(np.isfinite(rates))
    if not len(free):
        return
    goal = tuple(int(v) for v in free[data.draw(st.integers(0, len(free) - 1))])
    neighbours = data.draw(st.sampled_from([NEIGHBOURS_16, NEIGHBOURS_8]))
    ours = relaxed_distances(rates, m.resolution, goal, neighbours)
    scipys = dijkstra(grid_graph(rates, m.resolution, neighbours), directed=True,
                      indices=goal[0] * m.shape[1] + goal[1]).reshape(m.shape)
    assert ours.tobytes() == scipys.tobytes()


@pytest.mark.parametrize("mu", [0.0, 10.0])
def test_the_example_heuristic_is_the_same_without_scipy(mu):
    from rdkbook.planning.heuristic import grid_graph, relaxed_distances

    m = example_map()
    cs = configuration_space(m, RDK_FOOTPRINT)
    goal = m.cell(*EXAMPLE_GOAL[:2])
    rates = cell_rates(cs, synthetic_model(), mu)
    scipys = dijkstra(grid_graph(rates, m.resolution), directed=True, indices=goal[0] * m.shape[1] + goal[1])
    assert relaxed_distances(rates, m.resolution, goal).tobytes() == scipys.reshape(m.shape).tobytes()
