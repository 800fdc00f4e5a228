"""The simulated URG-04LX: its data sheet, and its ray cast against brute-force geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rdkbook.robot.laser import MISS_FACE, URG_04LX, RangeFinder, scan, true_ranges
from rdkbook.seeding import generator


def brute_force(occupied, resolution, pose, angles, max_range, edges=True):
    """Every beam against every occupied cell's box (slab method), and the four outside walls."""
    ny, nx = occupied.shape
    boxes = [(c * resolution, (c + 1) * resolution, r * resolution, (r + 1) * resolution)
             for r, c in zip(*np.nonzero(occupied))]
    if edges:
        w, h, big = nx * resolution, ny * resolution, 100.0
        boxes += [(-big, 0.0, -big, h + big), (w, w + big, -big, h + big),
                  (-big, w + big, -big, 0.0), (-big, w + big, h, h + big)]
    x, y, th = pose
    out = np.full(len(angles), np.inf)
    for i, a in enumerate(angles):
        dx, dy = math.cos(th + a), math.sin(th + a)
        for x0, x1, y0, y1 in boxes:
            t0, t1 = -np.inf, np.inf
            for p, d, lo, hi in ((x, dx, x0, x1), (y, dy, y0, y1)):
                if abs(d) < 1e-15:
                    if not (lo <= p <= hi):
                        t0, t1 = np.inf, -np.inf
                    continue
                ta, tb = sorted(((lo - p) / d, (hi - p) / d))
                t0, t1 = max(t0, ta), min(t1, tb)
            if t0 <= t1 and t1 >= 0:
                out[i] = min(out[i], max(t0, 0.0))
    out[out > max_range] = np.inf
    return out


def test_the_data_sheet():
    f = URG_04LX
    assert f.beams == 683
    assert math.degrees(f.step) == pytest.approx(0.3515625)
    assert math.degrees(f.field_of_view) == pytest.approx(240.0, abs=0.25)
    assert (f.min_range, f.max_range, f.noise, f.rate) == (0.02, 4.0, 0.01, 10.0)
    assert f.angles[341] == 0.0 and f.angles[0] == -f.angles[-1]


@pytest.mark.parametrize("case", range(6))
def test_ray_cast_equals_brute_force_geometry(case):
    rng = generator("notebook", "test_laser", case)
    occupied = rng.random((30, 40)) < 0.04
    occupied[10:12, 5:30] = True
    res = 0.05
    for _ in range(5):
        while True:
            pose = (rng.uniform(0, 2.0), rng.uniform(0, 1.5), rng.uniform(-math.pi, math.pi))
            if not occupied[int(pose[1] / res), int(pose[0] / res)]:
                break
        finder = RangeFinder(max_range=1.2) if case % 2 else URG_04LX
        got, face = true_ranges(occupied, res, pose, finder, edges=case < 4)
        want = brute_force(occupied, res, pose, finder.angles, finder.max_range, edges=case < 4)
        assert np.array_equal(np.isinf(got), np.isinf(want))
        np.testing.assert_allclose(got[np.isfinite(got)], want[np.isfinite(want)], atol=1e-9)
        assert np.array_equal(face == MISS_FACE, np.isinf(got))


def test_face_is_the_wall_the_beam_hit():
    occupied = np.zeros((20, 20), dtype=bool)
    occupied[:, 15] = True    # a wall normal to x at x = 0.75 m
    occupied[2, :] = True     # a wall normal to y at y = 0.15 m
    got, face = true_ranges(occupied, 0.05, (0.3, 0.5, 0.0), angles=np.array([0.0, -math.pi / 2]))
    np.testing.assert_allclose(got, [0.45, 0.35])
    assert face.tolist() == [0, 1]


def test_misses_and_too_near_read_max_range():
    occupied = np.zeros((200, 200), dtype=bool)   # 10 × 10 m, empty
    readings = scan(occupied, 0.05, (5.0, 5.0, 0.0))
    assert np.all(readings == 4.0)                 # nothing within 4 m
    occupied[100, 101] = True                      # a cell 1–6 cm ahead
    readings = scan(occupied, 0.05, (5.04, 5.025, 0.0))
    assert readings[341] == 4.0                    # 0.01 m < min range 0.02 m
    readings = scan(occupied, 0.05, (4.9, 5.025, 0.0))
    assert readings[341] == pytest.approx(0.15)


def test_noise_is_one_percent_and_seeded():
    occupied = np.zeros((60, 60), dtype=bool)
    pose = (1.5, 1.5, 0.3)
    exact, _ = true_ranges(occupied, 0.05, pose)
    a = scan(occupied, 0.05, pose, generator("notebook", "test_laser", "noise"))
    b = scan(occupied, 0.05, pose, generator("notebook", "test_laser", "noise"))
    assert a.tobytes() == b.tobytes()
    relative = (a - exact) / exact
    assert 0.008 < relative.std() < 0.012
    assert abs(relative.mean()) < 0.002


def test_bad_grid_is_refused():
    with pytest.raises(ValueError, match="2-D"):
        true_ranges(np.zeros(5, dtype=bool), 0.05, (0, 0, 0))
    with pytest.raises(ValueError, match="resolution"):
        true_ranges(np.zeros((5, 5), dtype=bool), 0.0, (0.1, 0.1, 0))
