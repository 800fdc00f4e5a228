"""Direct contracts of the simulated RDK (paper §II noise, §III-A): where the noise comes from.

Each test names the behaviour it protects; a plausible one-line bug in :mod:`rdkbook.robot.vehicle`
fails one of them by name (``tools/mutate.py`` keeps that true).  Noiseless or a few steps only.
"""

import dataclasses

import numpy as np
import pytest

from rdkbook.robot.gait import SLOW, GaitCommand
from rdkbook.robot.terrain import CARPET, ROCKY, Terrain, TerrainMap
from rdkbook.robot.vehicle import Hexapod


def walk(terrain, seed=0, half_cycles=8, noise=True, start=(0.0, 0.0, 0.0)) -> np.ndarray:
    robot = Hexapod(np.random.default_rng(seed), terrain=terrain, noise=noise, start=start)
    for _ in range(half_cycles):
        robot.half_cycle(GaitCommand(SLOW))
    return robot.trajectory().as_array()


def test_rocky_ground_perturbs_the_feet_with_its_own_noise_and_drift_alone():
    """The footfall noise is the terrain's: rocky ground with its noise and drift set to 0 walks
    exactly the noiseless walk, and with both doubled deviates from it twice as far (the contacts are
    linear) — so with carpet's noise it would deviate less (ROCKY is the noisier ground)."""
    assert ROCKY.noise > CARPET.noise and ROCKY.drift > CARPET.drift
    base = walk(ROCKY, noise=False)
    silent = dataclasses.replace(ROCKY, name="rocky-silent", noise=0.0, drift=0.0)
    assert np.array_equal(walk(silent), base)
    loud = dataclasses.replace(ROCKY, name="rocky-loud", noise=2 * ROCKY.noise, drift=2 * ROCKY.drift)
    ratios = [[np.abs((walk(loud, seed) - base)[:, k]).sum() / np.abs((walk(ROCKY, seed) - base)[:, k]).sum()
               for k in (2, 3)] for seed in range(4)]  # y and θ
    assert np.mean(ratios, axis=0) == pytest.approx([2.0, 2.0], rel=0.2)


def test_footfall_noise_scales_with_the_noise_of_the_terrain_under_the_feet():
    """Each footfall's slip has standard deviation ``terrain.noise × s²``: doubling the terrain's
    noise doubles the sideways deviation from the noiseless walk (the contacts are linear)."""
    quiet = Terrain("q1", 1.0, 1.0, noise=0.2, colour="#fff")
    loud = Terrain("q2", 1.0, 1.0, noise=0.4, colour="#fff")
    ratios = []
    for seed in range(4):
        base = walk(quiet, noise=False)
        dev1 = walk(quiet, seed) - base
        dev2 = walk(loud, seed) - base
        ratios.append([np.abs(dev2[:, k]).sum() / np.abs(dev1[:, k]).sum() for k in (2, 3)])  # y and θ
    assert np.mean(ratios, axis=0) == pytest.approx([2.0, 2.0], rel=0.2)


def test_noise_comes_from_the_terrain_under_each_foot():
    """A robot walking on carpet next to rocky ground is not perturbed by the rocks."""
    half = TerrainMap(np.array([[0, 1]]), 5.0, [CARPET, ROCKY], origin=(0.0, -2.5))  # x < 5 m carpet
    assert np.array_equal(walk(half), walk(CARPET))
    behind = TerrainMap(np.array([[0, 1]]), 5.0, [ROCKY, CARPET], origin=(0.0, -2.5))  # x < 5 m rocky
    shifted = walk(behind, start=(6.0, 0.0, 0.0))[:, 1:] - [6.0, 0.0, 0.0]
    assert np.allclose(shifted, walk(CARPET)[:, 1:], atol=1e-9)
    assert not np.allclose(walk(behind, start=(4.0, 0.0, 0.0))[:, 1:] - [4.0, 0.0, 0.0], walk(CARPET)[:, 1:],
                           atol=1e-6)


def test_without_noise_the_walk_is_the_same_for_every_seed():
    assert np.array_equal(walk(ROCKY, seed=1, noise=False), walk(ROCKY, seed=2, noise=False))
    assert not np.array_equal(walk(ROCKY, seed=1), walk(ROCKY, seed=2))


def test_a_robot_standing_still_stays_put():
    robot = Hexapod(np.random.default_rng(0), terrain=ROCKY)
    robot.stand(1.0)
    assert robot.pose == (0.0, 0.0, 0.0)
