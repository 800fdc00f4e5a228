"""The Monte Carlo localiser: its likelihood field, its tracking near walls and its drift in the open."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rdkbook.robot.laser import scan
from rdkbook.robot.localiser import (FIELD_SUBDIVISION, LaserLocalisation, LocaliserParams, MonteCarloLocaliser,
                                     compose, likelihood_field, odometry_increment)
from rdkbook.seeding import generator, spawn


def corridor(length=8.0, width=1.2, res=0.05):
    """A corridor ``width`` wide, with a niche every metre (features along it)."""
    ny, nx = int(round((width + 0.4) / res)), int(round(length / res))
    occupied = np.zeros((ny, nx), dtype=bool)
    occupied[:4, :] = True
    occupied[-4:, :] = True
    for x in range(10, nx - 10, 20):
        occupied[ny - 4:ny - 1, x:x + 4] = False   # a niche in the upper wall
    return occupied


class Walker:
    """A stand-in for the simulated robot: walks a straight line at 0.2 m/s, logging every 20 ms."""

    def __init__(self, start, heading, speed=0.2):
        self.start, self.heading, self.speed = start, heading, speed
        self.time = 0.0
        self._log = [(0.0, *self._at(0.0))]

    def _at(self, t):
        d = self.speed * t
        # a gentle sway, like the tripod gait's
        sway = 0.01 * math.sin(2 * math.pi * t / 0.5)
        c, s = math.cos(self.heading), math.sin(self.heading)
        return (self.start[0] + c * d - s * sway, self.start[1] + s * d + c * sway, self.heading)

    @property
    def pose(self):
        return self._at(self.time)

    def advance(self, duration):
        end = self.time + duration
        while self.time + 0.02 <= end + 1e-9:
            self.time = round(self.time + 0.02, 9)
            self._log.append((self.time, *self._at(self.time)))

    def poses_since(self, time):
        return [p for p in self._log if p[0] > time + 1e-12]


def track(occupied, start, seconds, key, params=LocaliserParams(), told_start=None):
    walker = Walker(start[:2], start[2])
    loc = LaserLocalisation(occupied, 0.05, start, spawn("notebook", "test_localiser", *key, n=3), params,
                            believed_start=told_start)
    while walker.time < seconds:
        walker.advance(0.25)                           # a decision every half cycle
        loc(walker)
    return loc


def test_likelihood_field_is_the_distance_to_the_boundary():
    occupied = np.zeros((20, 20), dtype=bool)
    occupied[8:12, 8:12] = True                        # a block [0.4, 0.6] m square
    field = likelihood_field(occupied, 0.05, edges=False)
    fine = 0.05 / FIELD_SUBDIVISION
    centres = (np.arange(field.shape[0]) + 0.5) * fine
    x, y = np.meshgrid(centres, centres)
    outside = np.hypot(np.maximum(0, np.maximum(0.4 - x, x - 0.6)), np.maximum(0, np.maximum(0.4 - y, y - 0.6)))
    inside = np.minimum.reduce([x - 0.4, 0.6 - x, y - 0.4, 0.6 - y])
    exact = np.where(outside > 0, outside, np.maximum(inside, 0))
    assert np.abs(field - exact).max() <= 0.5 * fine + 1e-12
    with_edges = likelihood_field(occupied, 0.05)
    assert with_edges[0, 50] == pytest.approx(0.5 * fine)   # a fine cell's centre from the map's edge
    assert with_edges[40, 40] == pytest.approx(field[40, 40])          # far from the edge, the block


def test_odometry_increment_inverts_compose():
    pose, delta = (1.0, 2.0, 0.7), (0.3, -0.1, 0.2)
    np.testing.assert_allclose(odometry_increment(pose, compose(pose, delta)), delta, atol=1e-12)


def test_scans_pull_the_cloud_back_to_the_truth():
    params = LocaliserParams(particles=300, initial_sigma=(0.08, 0.08))
    loc = track(corridor(), (2.0, 0.8, 0.0), 3.0, ("pull",), params, told_start=(2.06, 0.74, 0.05))
    errors = loc.log.errors()
    assert math.dist((2.06, 0.74), (2.0, 0.8)) > 0.08
    assert math.dist(loc._odometry[:2], loc._last_truth[:2]) > 0.05   # dead reckoning keeps an offset
    assert errors[-10:].max() < 0.025
    assert abs(loc.log.estimate[-1][2]) < 0.02


def test_it_tracks_in_a_corridor_far_better_than_dead_reckoning():
    occupied = corridor()
    loc = track(occupied, (0.5, 0.8, 0.0), 30.0, ("corridor",))
    errors = loc.log.errors()
    assert len(errors) == pytest.approx(301, abs=2)    # 10 Hz for 30 s
    dead = math.dist(loc._odometry[:2], loc._last_truth[:2])
    assert errors.max() < 0.08 and np.sqrt(np.mean(errors ** 2)) < 0.04
    assert not loc.lost
    assert dead > 2 * errors[-1]


def test_in_the_open_it_drifts_and_is_deterministic():
    open_room = np.zeros((240, 240), dtype=bool)       # 12 × 12 m: nothing within 4 m of the middle
    a = track(open_room, (5.0, 6.0, 0.0), 15.0, ("open",))
    b = track(open_room, (5.0, 6.0, 0.0), 15.0, ("open",))
    c = track(open_room, (5.0, 6.0, 0.0), 15.0, ("open", 1))
    assert np.asarray(a.log.estimate).tobytes() == np.asarray(b.log.estimate).tobytes()
    assert np.asarray(a.log.estimate).tobytes() != np.asarray(c.log.estimate).tobytes()
    corridor_rms = np.sqrt(np.mean(track(corridor(), (0.5, 0.8, 0.0), 15.0, ("corridor",)).log.errors() ** 2))
    open_rms = np.sqrt(np.mean(np.concatenate([a.log.errors(), c.log.errors()]) ** 2))
    assert open_rms > 1.5 * corridor_rms


def test_a_wrong_start_in_the_open_is_reported_lost():
    open_room = np.zeros((240, 240), dtype=bool)
    loc = track(open_room, (5.0, 6.0, 0.0), 3.0, ("lost",), told_start=(5.4, 6.0, 0.0))
    assert loc.lost
    assert loc.log.errors().min() > LocaliserParams().lost_distance


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match="particles"):
        LocaliserParams(particles=0)
    with pytest.raises(ValueError, match="odometry"):
        LocaliserParams(odometry=(1.0, -1.0, 0.0))
    with pytest.raises(ValueError, match="Generator"):
        MonteCarloLocaliser(corridor(), 0.05, (1, 1, 0), rng=0)
