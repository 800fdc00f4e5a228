"""The lattice (rdkbook.planning.lattice) against brute-force geometry: footprints, collision, clearance, edges."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rdkbook.planning.lattice import (
    HEADING_ANGLES,
    HEADING_VECTORS,
    POINT,
    RDK_FOOTPRINT,
    TURN_IN_PLACE_RATE,
    CORNER,
    STRAIGHT,
    TURN,
    Footprint,
    LatticeParams,
    build_lattice,
    configuration_space,
    footprint_kernel,
    footprint_kernels,
    nearest_heading,
    supercover,
    swept_kernel,
)
from rdkbook.planning.maps import Map, example_map
from rdkbook.planning.planner import synthetic_model
from rdkbook.risk.success import segment_costs

from strategies import small_maps


# ---------------------------------------------------------------------- brute-force geometry
def clip_area(polygon: list[tuple[float, float]], x0: float, x1: float, y0: float, y1: float) -> float:
    """Area of a convex polygon inside the box [x0, x1] × [y0, y1] (Sutherland–Hodgman, shoelace)."""
    def clip(points, inside, cross):
        out = []
        for i, p in enumerate(points):
            q = points[(i + 1) % len(points)]
            if inside(p):
                out.append(p)
                if not inside(q):
                    out.append(cross(p, q))
            elif inside(q):
                out.append(cross(p, q))
        return out

    def at_x(x):
        return lambda p, q: (x, p[1] + (q[1] - p[1]) * (x - p[0]) / (q[0] - p[0]))

    def at_y(y):
        return lambda p, q: (p[0] + (q[0] - p[0]) * (y - p[1]) / (q[1] - p[1]), y)

    pts = list(polygon)
    for inside, cross in ((lambda p: p[0] >= x0, at_x(x0)), (lambda p: p[0] <= x1, at_x(x1)),
                          (lambda p: p[1] >= y0, at_y(y0)), (lambda p: p[1] <= y1, at_y(y1))):
        pts = clip(pts, inside, cross)
        if not pts:
            return 0.0
    return 0.5 * abs(sum(p[0] * q[1] - q[0] * p[1] for p, q in zip(pts, pts[1:] + pts[:1])))


def overlaps(footprint: Footprint, x: float, y: float, theta: float, row: int, col: int, res: float) -> bool:
    """Does the footprint at (x, y, θ) share positive area with cell (row, col)?"""
    if footprint.is_point:
        return math.floor(x / res) == col and math.floor(y / res) == row
    corners = [tuple(c) for c in footprint.corners(x, y, theta)]
    return clip_area(corners, col * res, (col + 1) * res, row * res, (row + 1) * res) > 1e-9 * res * res


def brute_collision(m: Map, footprint: Footprint) -> np.ndarray:
    ny, nx = m.shape
    res = m.resolution
    out = np.zeros((16, ny, nx), dtype=bool)
    obstacles = list(zip(*np.nonzero(m.obstacle)))
    for k, theta in enumerate(HEADING_ANGLES):
        for row in range(ny):
            for col in range(nx):
                x, y = m.centre(row, col)
                corners = footprint.corners(x, y, theta)
                off_map = (corners.min(axis=0) < -1e-9).any() or corners[:, 0].max() > m.width + 1e-9 \
                    or corners[:, 1].max() > m.height + 1e-9
                out[k, row, col] = off_map or any(overlaps(footprint, x, y, theta, r, c, res) for r, c in obstacles
                                                   if abs(r - row) * res < 0.4 and abs(c - col) * res < 0.4)
    return out


def brute_clearance(collision: np.ndarray, res: float) -> np.ndarray:
    """δ = distance from the cell centre to the nearest colliding centre (the ring just off the map
    collides), less half a cell."""
    _, ny, nx = collision.shape
    ring = [(r, c) for r in range(-1, ny + 1) for c in range(-1, nx + 1) if r in (-1, ny) or c in (-1, nx)]
    out = np.zeros(collision.shape)
    for k in range(16):
        bad = np.array(list(zip(*np.nonzero(collision[k]))) + ring, dtype=float)
        for row in range(ny):
            for col in range(nx):
                if not collision[k, row, col]:
                    out[k, row, col] = (np.hypot(bad[:, 0] - row, bad[:, 1] - col).min() - 0.5) * res
    return out


# ---------------------------------------------------------------------- headings, supercover
def test_headings_are_the_lattice_direction_vectors():
    assert len(HEADING_VECTORS) == 16 and len(set(HEADING_VECTORS)) == 16
    assert np.degrees(HEADING_ANGLES[:5]) == pytest.approx([0.0, 26.565051, 45.0, 63.434949, 90.0])
    assert np.all(np.diff(np.unwrap(HEADING_ANGLES)) > 0)       # counter-clockwise order
    assert nearest_heading(math.radians(22.5)) == 1 and nearest_heading(math.radians(-170)) == 8
    assert nearest_heading(2 * math.pi) == 0


@pytest.mark.parametrize("k", range(16))
def test_supercover_is_exactly_the_cells_the_centre_line_touches(k):
    dx, dy = HEADING_VECTORS[k]
    cover = supercover(3 * dx, 3 * dy)
    assert cover[0] == (0, 0) and cover[-1] == (3 * dy, 3 * dx)
    t = np.linspace(0, 1, 20001)
    x, y = 3 * dx * t, 3 * dy * t
    sampled = set(zip(np.floor(y + 0.5).astype(int), np.floor(x + 0.5).astype(int)))
    assert sampled <= set(cover)
    for r, c in cover:  # every cell in the cover is within reach of the line (corner touches count)
        gap = np.maximum(np.abs(x - c) - 0.5, 0) ** 2 + np.maximum(np.abs(y - r) - 0.5, 0) ** 2
        assert gap.min() < 1e-6
    assert set(supercover(1, 1)) == {(0, 0), (0, 1), (1, 0), (1, 1)}
    assert supercover(2, 1) == [(0, 0), (0, 1), (1, 1), (1, 2)]


# ---------------------------------------------------------------------- footprints
def check_kernel(footprint: Footprint, angle: float, res: float) -> None:
    kernel = footprint_kernel(footprint, angle, res)
    radius = kernel.shape[0] // 2
    for dr in range(-radius - 2, radius + 3):
        for dc in range(-radius - 2, radius + 3):
            expected = (dr == 0 and dc == 0) or overlaps(footprint, 0.5 * res, 0.5 * res, angle, dr, dc, res)
            inside = abs(dr) <= radius and abs(dc) <= radius
            got = bool(kernel[radius + dr, radius + dc]) if inside else False
            assert got == expected, (footprint, math.degrees(angle), dr, dc)


@pytest.mark.parametrize("k", range(16))
def test_rdk_footprint_at_every_heading_matches_polygon_rasterisation(k):
    check_kernel(RDK_FOOTPRINT, HEADING_ANGLES[k], 0.05)


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 40), st.integers(1, 40), st.integers(-180, 180), st.sampled_from([0.03, 0.05, 0.1]))
def test_any_footprint_matches_polygon_rasterisation(length_cm, width_cm, angle_deg, res):
    check_kernel(Footprint(length_cm / 100, width_cm / 100), math.radians(angle_deg), res)


@settings(max_examples=12, deadline=None)
@given(st.floats(0.05, 0.8), st.floats(0.05, 0.8), st.sampled_from([0.025, 0.05, 0.1]),
       st.lists(st.floats(-7.0, 7.0), min_size=1, max_size=9))
def test_footprint_kernels_at_many_angles_match_polygon_rasterisation(length, width, res, angles):
    """All angles in one array expression (:func:`footprint_kernels`): each slice is its angle's cells."""
    footprint = Footprint(length, width)
    kernels = footprint_kernels(footprint, angles, res)
    radius = kernels.shape[1] // 2
    assert kernels.shape == (len(angles), 2 * radius + 1, 2 * radius + 1)
    for angle, kernel in zip(angles, kernels):
        for dr in range(-radius, radius + 1):
            for dc in range(-radius, radius + 1):
                expected = (dr == 0 and dc == 0) or overlaps(footprint, 0.5 * res, 0.5 * res, angle, dr, dc, res)
                assert bool(kernel[radius + dr, radius + dc]) == expected, (footprint, angle, dr, dc)


def test_point_robot_kernel_is_its_cell():
    assert footprint_kernel(POINT, 0.3, 0.05).sum() == 1


def test_swept_kernel_covers_both_ends():
    a, b = HEADING_ANGLES[1], HEADING_ANGLES[2]
    sweep = swept_kernel(RDK_FOOTPRINT, a, b, 0.05)
    for angle in (a, b):
        end = footprint_kernel(RDK_FOOTPRINT, angle, 0.05)
        pad = (sweep.shape[0] - end.shape[0]) // 2
        assert np.all(sweep[pad:pad + end.shape[0], pad:pad + end.shape[0]] >= end)
    finer = swept_kernel(RDK_FOOTPRINT, a, b, 0.05, samples=64)
    assert np.array_equal(sweep, finer)  # 8 samples of a 18° turn already cover the whole sweep


@pytest.mark.parametrize("kwargs", [{"length": -1.0}, {"width": math.nan}])
def test_bad_footprint(kwargs):
    with pytest.raises(ValueError, match="footprint"):
        Footprint(**kwargs)


# ---------------------------------------------------------------------- C-space
@settings(max_examples=6, deadline=None)
@given(small_maps(max_cells=12), st.sampled_from([Footprint(0.2, 0.1), POINT]))
def test_collision_and_clearance_match_brute_force(m, footprint):
    cs = configuration_space(m, footprint)
    assert np.array_equal(cs.collision, brute_collision(m, footprint))
    assert np.allclose(cs.clearance, brute_clearance(cs.collision, m.resolution))


def test_rdk_collision_and_clearance_on_a_small_map():
    obstacle = np.zeros((16, 18), dtype=bool)
    obstacle[6:9, 9] = True
    obstacle[0, 3] = True
    m = Map(obstacle, np.zeros(obstacle.shape, dtype=int), ("carpet",), 0.05)
    cs = configuration_space(m, RDK_FOOTPRINT)
    assert np.array_equal(cs.collision, brute_collision(m, RDK_FOOTPRINT))
    assert np.allclose(cs.clearance, brute_clearance(cs.collision, 0.05))


def test_point_robot_clearance_is_the_distance_to_the_nearest_obstacle():
    obstacle = np.zeros((9, 9), dtype=bool)
    obstacle[4, 4] = True
    cs = configuration_space(Map(obstacle, np.zeros((9, 9), dtype=int), ("carpet",), 0.05), POINT)
    assert cs.clearance[0, 4, 5] == pytest.approx(0.025)    # 2.5 cm from the cell centre to the obstacle
    assert cs.clearance[3, 4, 2] == pytest.approx(0.075)
    assert cs.clearance[0, 4, 4] == 0.0 and cs.collision[:, 4, 4].all()
    assert cs.clearance[0, 0, 4] == pytest.approx(0.025)    # the map's edge is an obstacle too


def test_segment_terrain_is_that_under_its_centre_line():
    """§IV-C: a segment is rough when its centre line touches rough terrain — not when a rock lies
    anywhere under the outline (a footfall on one rock is not the rough-terrain table's six feet)."""
    terrain = np.zeros((40, 40), dtype=int)
    terrain[20, 25] = 1
    m = Map(np.zeros((40, 40), dtype=bool), terrain, ("carpet", "rocky"), 0.05)
    cs = configuration_space(m, RDK_FOOTPRINT)
    assert cs.terrain[:, 20, 20].tolist() == [0] * 16      # the rock is under the outline, not the centre
    assert cs.terrain[:, 20, 25].tolist() == [1] * 16
    lat = build_lattice(m, RDK_FOOTPRINT, LatticeParams(steps=(1, 4)), cspace=cs)
    for col, rough in ((22, 1), (20, 0)):   # heading 0, 4 steps: through col 25, or up to col 24
        s = lat.state_id(0, 20, col)
        four = [e for e in range(lat.indptr[s], lat.indptr[s + 1]) if lat.primitive[e] == 1]
        assert len(four) == 1 and lat.class_terrain[lat.edge_class[four[0]]] == rough


# ---------------------------------------------------------------------- edges
def brute_edges(lat):
    """Every edge the lattice should have, from geometry alone: {(source, primitive): attributes}."""
    cs = lat.cspace
    m = cs.map
    ny, nx = m.shape
    steps = lat.params.steps
    expected = {}
    for k, (dx, dy) in enumerate(HEADING_VECTORS):
        for row in range(ny):
            for col in range(nx):
                s = lat.state_id(k, row, col)
                for i, n in enumerate(steps):
                    cells = [(row + r, col + c) for r, c in supercover(n * dx, n * dy)]
                    if all(0 <= r < ny and 0 <= c < nx and not cs.collision[k, r, c] for r, c in cells):
                        expected[(s, i)] = (lat.state_id(k, row + n * dy, col + n * dx), n * math.hypot(dx, dy) * m.resolution,
                                            min(cs.clearance[k, r, c] for r, c in cells),
                                            max(cs.terrain[k, r, c] for r, c in cells), 0.0)
    return expected


@settings(max_examples=5, deadline=None)
@given(small_maps(max_cells=10), st.sampled_from([Footprint(0.15, 0.1), POINT]))
def test_straight_edges_match_brute_force(m, footprint):
    lat = build_lattice(m, footprint, LatticeParams(steps=(1, 2, 3)))
    expected = brute_edges(lat)
    got = {}
    for s in range(lat.n_states):
        for e in range(lat.indptr[s], lat.indptr[s + 1]):
            i, c = int(lat.primitive[e]), int(lat.edge_class[e])
            if i < 3:
                got[(s, i)] = (int(lat.target[e]), lat.class_length[c], lat.class_clearance[c],
                               int(lat.class_terrain[c]), lat.class_turn[c])
    assert got.keys() == expected.keys()
    for key, value in expected.items():
        assert got[key][0] == value[0] and got[key][3] == value[3] and got[key][4] == 0.0
        assert got[key][1:3] == pytest.approx(value[1:3])


def _sweep_hits(m: Map, footprint: Footprint, row: int, col: int, k0: int, k1: int, near: int) -> bool:
    """Brute force: does ``footprint`` turning in place in cell ``(row, col)`` from heading ``k0`` to
    ``k1`` (33 sampled angles) leave the map or overlap an obstacle cell within ``near`` cells?"""
    x, y = m.centre(row, col)
    obstacles = list(zip(*np.nonzero(m.obstacle)))
    a0 = HEADING_ANGLES[k0]
    delta = (HEADING_ANGLES[k1] - a0 + math.pi) % (2 * math.pi) - math.pi
    for theta in a0 + delta * np.linspace(0, 1, 33):
        corners = footprint.corners(x, y, theta)
        if corners.min() < 0 or corners[:, 0].max() > m.width or corners[:, 1].max() > m.height:
            return True
        if any(overlaps(footprint, x, y, theta, r, c, m.resolution) for r, c in obstacles
               if abs(r - row) < near and abs(c - col) < near):
            return True
    return False


def _left_turns(lat) -> np.ndarray:
    """``(16, ny, nx)``: the states with a turn in place to heading ``k + 1`` (free-turn lattice)."""
    left = lat.primitive == len(lat.params.steps)
    has = np.zeros(lat.n_states, dtype=bool)
    has[np.repeat(np.arange(lat.n_states), np.diff(lat.indptr))[left]] = True
    return has.reshape(lat.cspace.collision.shape)


def test_turn_edges():
    """The paper's free turns in place (the ablation lattice)."""
    m = example_map()
    lat = build_lattice(m, RDK_FOOTPRINT, LatticeParams(charge_turns=False))
    cs = lat.cspace
    turns = lat.primitive >= len(lat.params.steps)
    source = np.repeat(np.arange(lat.n_states), np.diff(lat.indptr))[turns]
    target = lat.target[turns]
    ks, kt = source // (80 * 80), target // (80 * 80)
    assert np.all(source % 6400 == target % 6400)                 # in place
    assert np.all(((kt - ks) % 16 == 1) | ((kt - ks) % 16 == 15))  # to a neighbouring heading
    assert not cs.collision.ravel()[source].any() and not cs.collision.ravel()[target].any()
    angles = lat.class_turn[lat.edge_class[turns]]
    assert set(np.round(np.degrees(angles), 3)) == {18.435, 26.565}
    # turns between two free states: allowed exactly when the rotating footprint stays clear
    def sweep_hits(row, col, k0, k1):
        return _sweep_hits(m, RDK_FOOTPRINT, row, col, k0, k1, near=8)

    has_left = _left_turns(lat)
    both_free = ~cs.collision & ~np.roll(cs.collision, -1, axis=0)
    rng = np.random.default_rng(0)
    blocked = np.argwhere(both_free & ~has_left)
    assert len(blocked), "the example map has turns that only the sweep blocks"
    for k, row, col in blocked[rng.choice(len(blocked), size=min(15, len(blocked)), replace=False)]:
        assert sweep_hits(row, col, k, (k + 1) % 16)
    near = np.argwhere(both_free & has_left & (cs.clearance < 0.1))
    for k, row, col in near[rng.choice(len(near), size=15, replace=False)]:
        assert not sweep_hits(row, col, k, (k + 1) % 16)


def test_corner_edges_match_geometry():
    """A corner k → k + Δ at a cell exists exactly when every sweep between the headings and the
    exit segment at the new heading are free; it ends an exit length further along."""
    m = example_map()
    params = LatticeParams()
    lat = build_lattice(m, RDK_FOOTPRINT, params)
    free = build_lattice(m, RDK_FOOTPRINT, LatticeParams(charge_turns=False), cspace=lat.cspace)
    cs = lat.cspace
    ny, nx = m.shape
    # the free lattice's turn edges tell which unit sweeps are clear
    unit = {}
    for s in range(free.n_states):
        for e in range(free.indptr[s], free.indptr[s + 1]):
            if free.primitive[e] >= len(params.steps):
                unit[(s, int(free.target[e]) // (ny * nx))] = True
    n_steps = len(params.steps)
    rng = np.random.default_rng(1)
    states = rng.choice(lat.n_states, size=400, replace=False)
    checked = 0
    for s in states:
        k, row, col = lat.state_of(s)
        if cs.collision[k, row, col]:
            continue
        edges = {int(lat.primitive[e]): e for e in range(lat.indptr[s], lat.indptr[s + 1])}
        for j, d in enumerate(params.corner_turns):
            k1 = (k + d) % 16
            sign = 1 if d > 0 else -1
            sweeps_ok = all(unit.get((lat.state_id((k + sign * h) % 16, row, col), (k + sign * (h + 1)) % 16), False)
                            for h in range(abs(d)))
            n = params.exit_steps(k1, m.resolution)
            dx, dy = HEADING_VECTORS[k1]
            cells = [(row + r, col + c) for r, c in supercover(n * dx, n * dy)]
            exit_ok = all(0 <= r < ny and 0 <= c < nx and not cs.collision[k1, r, c] for r, c in cells)
            e = edges.get(n_steps + j)
            assert (e is not None) == (sweeps_ok and exit_ok), (k, row, col, d)
            if e is None:
                continue
            checked += 1
            cls = int(lat.edge_class[e])
            assert lat.class_kind[cls] == CORNER
            assert int(lat.target[e]) == lat.state_id(k1, row + n * dy, col + n * dx)
            assert lat.class_length[cls] == pytest.approx(n * math.hypot(dx, dy) * m.resolution)
            assert abs(lat.class_length[cls] - params.exit_length) < 0.06
            assert lat.class_clearance[cls] == pytest.approx(min(cs.clearance[k1, r, c] for r, c in cells))
            assert lat.class_terrain[cls] == max(cs.terrain[k1, r, c] for r, c in cells)
            assert lat.class_turn[cls] == pytest.approx(abs((HEADING_ANGLES[k1] - HEADING_ANGLES[k] + math.pi)
                                                            % (2 * math.pi) - math.pi))
    assert checked > 50
    # no turn in place survives in the charged lattice: every change of heading is a corner
    assert not np.any(lat.class_kind == TURN)


def test_costs_are_eq9_per_edge_and_turn_times():
    m = example_map()
    model = synthetic_model()
    lat = build_lattice(m, RDK_FOOTPRINT)
    params = lat.params
    for mu in (0.0, 3.0, 100.0):
        costs = lat.costs(model, mu)
        per_edge = lat.edge_costs(costs)
        cls = lat.edge_class
        straight = lat.class_kind[cls] == STRAIGHT
        direct = segment_costs(model, mu, lat.class_length[cls][straight],
                               lat.model_terrains(model)[lat.class_terrain[cls][straight]],
                               lat.class_clearance[cls][straight])
        assert np.array_equal(per_edge[straight], direct.cost)
        corner = lat.class_kind[cls] == CORNER
        exits = segment_costs(model, mu, lat.class_length[cls][corner],
                              lat.model_terrains(model)[lat.class_terrain[cls][corner]],
                              lat.class_clearance[cls][corner], corner=True)
        turn_s = (np.abs(lat.class_turn[cls][corner]) - math.radians(15)) / TURN_IN_PLACE_RATE + params.turn_overhead
        assert np.allclose(per_edge[corner], exits.cost + turn_s)
        assert costs.cost_list == costs.cost.tolist()
    free = build_lattice(m, RDK_FOOTPRINT, LatticeParams(charge_turns=False), cspace=lat.cspace)
    fc = free.costs(model, 3.0)
    assert np.all(fc.cost[free.class_turn != 0] == 0) and np.all(fc.time[free.class_turn != 0] > 1.5)


def test_a_corner_costs_only_what_it_turns_beyond_theta_max():
    params = LatticeParams(turn_rate=0.5, turn_overhead=0.0)
    assert params.corner_time(math.radians(15.0)) == 0.0
    assert params.corner_time(math.radians(45.0)) == pytest.approx(math.radians(30.0) / 0.5)
    assert params.corner_time(-math.radians(90.0)) == pytest.approx(math.radians(75.0) / 0.5)
    assert LatticeParams(turn_overhead=0.25).corner_time(math.radians(45.0)) == pytest.approx(
        math.radians(30.0) / TURN_IN_PLACE_RATE + 0.25)


def test_ids_and_poses():
    lat = build_lattice(example_map(), POINT)
    s = lat.state_id(5, 17, 8)
    assert lat.state_of(s) == (5, 17, 8)
    assert lat.pose(s) == pytest.approx((0.425, 0.875, HEADING_ANGLES[5]))
    with pytest.raises(ValueError, match="no edge"):
        lat.edge(s, s)


def test_model_must_cover_the_map_terrains():
    lat = build_lattice(example_map(), POINT)
    from rdkbook.risk.success import SuccessModel
    carpet_only = SuccessModel.synthetic({("fast", "carpet"): 0.1}, {("fast", "carpet"): 0.6})
    with pytest.raises(ValueError, match="rocky"):
        lat.costs(carpet_only, 1.0)


@pytest.mark.parametrize("kwargs, word", [({"steps": ()}, "steps"), ({"steps": (0, 1)}, "steps"),
                                          ({"steps": (1, 1)}, "steps"), ({"turn_rate": 0.0}, "turn_rate")])
def test_bad_lattice_params(kwargs, word):
    with pytest.raises(ValueError, match=word):
        LatticeParams(**kwargs)


def test_a_turn_margin_keeps_turns_that_far_from_obstacles():
    """With ``turn_margin`` a turn in place exists exactly when the footprint grown by the margin on
    every side sweeps clear (brute force on sampled turns); the turns it removes are turns that the
    bare footprint could make, next to an obstacle."""
    m = example_map()
    margin = 0.05
    bare = build_lattice(m, RDK_FOOTPRINT, LatticeParams(charge_turns=False))
    kept = build_lattice(m, RDK_FOOTPRINT, LatticeParams(charge_turns=False, turn_margin=margin), cspace=bare.cspace)
    grown = Footprint(RDK_FOOTPRINT.length + 2 * margin, RDK_FOOTPRINT.width + 2 * margin)
    assert LatticeParams(turn_margin=margin).turning_footprint(RDK_FOOTPRINT) == grown
    def sweep_hits(row, col, k0, k1):
        return _sweep_hits(m, grown, row, col, k0, k1, near=9)

    with_bare, with_margin = _left_turns(bare), _left_turns(kept)
    assert not np.any(with_margin & ~with_bare)          # a margin only removes turns
    removed = np.argwhere(with_bare & ~with_margin)
    assert len(removed) > 100
    rng = np.random.default_rng(3)
    for k, row, col in removed[rng.choice(len(removed), size=12, replace=False)]:
        assert sweep_hits(row, col, k, (k + 1) % 16)
    # kept turns close to an obstacle: the grown outline still sweeps clear
    near = np.argwhere(with_margin & (bare.cspace.clearance < 0.15))
    for k, row, col in near[rng.choice(len(near), size=12, replace=False)]:
        assert not sweep_hits(row, col, k, (k + 1) % 16)


@pytest.mark.parametrize("margin", [-0.01, float("nan"), float("inf"), True])
def test_bad_turn_margin(margin):
    with pytest.raises(ValueError, match="turn_margin"):
        LatticeParams(turn_margin=margin)
