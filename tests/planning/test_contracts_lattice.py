"""Direct contracts of the lattice (paper §IV-A–C): clearance, headings, and what edges cost.

Each test names the behaviour it protects; a plausible one-line bug in :mod:`rdkbook.planning.lattice`
fails one of them by name (``tools/mutate.py`` keeps that true).  Written against behaviour that
holds whatever the turn model (turns in place or corners), not against the shipped data.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rdkbook.planning.lattice import (
    HEADING_ANGLES,
    HEADING_VECTORS,
    POINT,
    RDK_FOOTPRINT,
    CORNER,
    STRAIGHT,
    LatticeParams,
    build_lattice,
    clearance_of,
    configuration_space,
    nearest_heading,
)
from rdkbook.planning.maps import map_from_boxes
from rdkbook.planning.planner import synthetic_model
from rdkbook.risk.success import SuccessModel

MAP = map_from_boxes(2.0, 1.5, 0.05, ("carpet", "rocky"), obstacles=[(0.9, 1.1, 0.0, 0.6)],
                     patches=[("rocky", (0.2, 0.7, 0.9, 1.5))], name="small")
MODEL = synthetic_model()


def test_clearance_is_the_distance_to_the_nearest_collision_cell_less_half_a_cell():
    assert clearance_of(np.array([0, 1, 4, 2]), 0.05) == pytest.approx([0.0, 0.025, 0.075, (math.sqrt(2) - 0.5) * 0.05])
    cs = configuration_space(MAP, POINT)
    row, col = MAP.cell(0.825, 0.3)                # the cell centre 7.5 cm left of the obstacle's face
    assert cs.clearance[0, row, col] == pytest.approx(0.075)
    assert cs.collision[0][MAP.obstacle].all() and not cs.collision[0][~MAP.obstacle].any()


def test_rdk_footprint_collides_where_its_rectangle_overlaps_an_obstacle():
    cs = configuration_space(MAP, RDK_FOOTPRINT)
    k = nearest_heading(0.0)
    # 0.25 m half-length: at x = 0.625 the front edge is at 0.875 < 0.9 (free), at 0.675 it overlaps
    assert not cs.collision[k][MAP.cell(0.625, 0.3)] and cs.collision[k][MAP.cell(0.675, 0.3)]
    # 0.20 m half-width across: turned by 90° the robot is 0.4 m along x
    k90 = nearest_heading(math.pi / 2)
    assert not cs.collision[k90][MAP.cell(0.675, 0.3)]


def test_headings_point_along_their_direction_vectors():
    for k, (vx, vy) in enumerate(HEADING_VECTORS):
        assert HEADING_ANGLES[k] == pytest.approx(math.atan2(vy, vx))
        assert nearest_heading(HEADING_ANGLES[k] + 0.01) == k and nearest_heading(HEADING_ANGLES[k] + 2 * math.pi) == k


def test_state_ids_and_poses_round_trip():
    lat = build_lattice(MAP, POINT)
    for k, row, col in ((0, 0, 0), (5, 7, 11), (15, 29, 39)):
        s = lat.state_id(k, row, col)
        assert lat.state_of(s) == (k, row, col)
        assert lat.pose(s) == pytest.approx((*MAP.centre(row, col), HEADING_ANGLES[k]))


SPREAD = {("slow", "carpet"): 0.04, ("fast", "carpet"): 0.06, ("slow", "rocky"): 0.07, ("fast", "rocky"): 0.12}
SPEEDS = {("slow", "carpet"): 0.391, ("fast", "carpet"): 0.623, ("slow", "rocky"): 0.356, ("fast", "rocky"): 0.591}


@pytest.mark.parametrize("mu", [0.0, 4.0, 60.0])
def test_straight_edges_cost_eq9_of_their_length_terrain_and_clearance(mu):
    """A sample of a point robot's straight edges, each against the map itself (tests/oracles.py):
    it joins two cell centres a whole number of its heading's steps apart, and its length,
    clearance (brute force over the cells under it), terrain (the roughest under it), time, P and
    eq. 9 cost are what that geometry and the synthetic model's closed form give."""
    from oracles import point_clearance, roughest_terrain, synthetic_segment

    grid = np.linspace(0.01, 0.5, 50)
    model = SuccessModel.synthetic(SPREAD, SPEEDS, delta=grid)
    lat = build_lattice(MAP, POINT)
    costs = lat.costs(model, mu)
    edge_cost = lat.edge_costs(costs)
    assert costs.cost_list == costs.cost.tolist()
    source = np.repeat(np.arange(lat.n_states), np.diff(lat.indptr))
    ny, nx = MAP.shape
    straight = np.flatnonzero(lat.class_kind[lat.edge_class] == STRAIGHT)
    sample = np.random.default_rng(7).choice(straight, 80, replace=False)
    assert set(lat.primitive[sample]) == set(range(len(lat.params.steps)))
    for j in sample:
        (k, r0, c0), (k1, r1, c1) = (np.unravel_index(int(x), (16, ny, nx)) for x in (source[j], lat.target[j]))
        vx, vy = HEADING_VECTORS[k]
        steps = lat.params.steps[lat.primitive[j]]
        assert (k1, c1 - c0, r1 - r0) == (k, steps * vx, steps * vy)
        a = ((c0 + 0.5) * MAP.resolution, (r0 + 0.5) * MAP.resolution)
        b = ((c1 + 0.5) * MAP.resolution, (r1 + 0.5) * MAP.resolution)
        length, delta = math.hypot(b[0] - a[0], b[1] - a[1]), point_clearance(MAP, a, b)
        terrain = roughest_terrain(MAP, a, b)
        controller, time, p, cost = synthetic_segment(SPREAD, SPEEDS, terrain, length, delta, mu, grid)
        cls = lat.edge_class[j]
        assert lat.class_length[cls] == pytest.approx(length, rel=1e-12)
        assert lat.class_clearance[cls] == pytest.approx(delta, abs=1e-12)
        assert MAP.terrains[lat.class_terrain[cls]] == terrain
        assert model.controllers[costs.controller[cls]] == controller
        assert (costs.time[cls], math.exp(costs.log_p[cls]), edge_cost[j]) == pytest.approx((time, p, cost), rel=1e-9)


def test_turns_cost_time_when_charged_and_nothing_when_free():
    """With charged turns (the default) no change of heading is free; with the paper's free turns
    (§IV-C) a turn costs nothing but still reports the time it takes."""
    charged = build_lattice(MAP, POINT)
    costs = charged.costs(MODEL, 0.0)
    turning = charged.class_turn != 0
    assert turning.any() and np.all(costs.cost[turning] > 0) and np.all(costs.time[turning] > 0)
    # a corner takes its exit's walk plus the turn in place beyond θ_max = 15° at ω = 0.2096 rad/s and
    # the 0.25 s overhead (the synthetic model's corner speeds are its speeds)
    model = SuccessModel.synthetic(SPREAD, SPEEDS)
    at_mu_0 = charged.costs(model, 0.0)
    for cls in np.flatnonzero(charged.class_kind == CORNER):
        controller, terrain = model.controllers[at_mu_0.controller[cls]], MAP.terrains[charged.class_terrain[cls]]
        beyond = abs(charged.class_turn[cls]) - math.radians(15.0)
        turn_time = beyond / 0.2096 + 0.25 if beyond > 0 else 0.0
        walk = charged.class_length[cls] / SPEEDS[(controller, terrain)]
        assert at_mu_0.time[cls] == pytest.approx(walk + turn_time, rel=1e-12)
        assert at_mu_0.cost[cls] == pytest.approx(walk + turn_time, rel=1e-12)  # μ = 0: J = t
    assert (np.abs(charged.class_turn[charged.class_kind == CORNER]) > math.radians(15.0)).any()
    free = build_lattice(MAP, POINT, LatticeParams(charge_turns=False))
    fc = free.costs(MODEL, 0.0)
    turning = free.class_turn != 0
    assert turning.any() and np.all(fc.cost[turning] == 0) and np.all(fc.time[turning] > 0)


def test_segments_are_on_the_roughest_terrain_their_footprint_touches():
    lat = build_lattice(MAP, POINT)
    rocky = MAP.terrains.index("rocky")
    cs = lat.cspace
    row, col = MAP.cell(0.725, 1.2)   # the cell just right of the rocky patch
    k = nearest_heading(math.pi)      # heading left, into the rocks
    s = lat.state_id(k, row, col)
    for j in range(lat.indptr[s], lat.indptr[s + 1]):
        if lat.class_turn[lat.edge_class[j]] == 0:
            assert lat.class_terrain[lat.edge_class[j]] == rocky
    assert cs.terrain[k, row, col] == 0   # the start cell itself is carpet
