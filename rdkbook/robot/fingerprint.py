"""What the simulated robot does, as a hash: the key of every cache of simulated results.

A cache of simulated results (gait measurements, execution studies) is valid as long as the robot
behaves as it did when the cache was written.  Hashing the simulator's *source* re-keys every cache
on a cosmetic edit and misses a change made elsewhere (a library, a parameter).  Instead,
:func:`robot_fingerprint` runs a few short, seeded, canonical rollouts — every terrain under every
gait, a line followed with a localisation error, a corner the follower lands on, a turn in place, a
controller handing over to the other, a touch of an obstacle — and hashes their logged poses rounded
to 1e-9, with the versions of pymunk and numpy and the parameters of the vehicle, the terrains and
the controllers.  Any change in how the robot moves re-keys; an edit that changes nothing does not.
"""

from __future__ import annotations

import functools
import hashlib

import numpy as np

from ..seeding import generator
from .controller import CONTROLLERS, Segment, follow_segments
from .gait import FAST, SLOW, TURN_IN_PLACE, GaitCommand, GaitMode
from .terrain import CARPET, ROCKY, TERRAIN_ORDER, TERRAINS
from .vehicle import RDK, Hexapod, Obstacle

__all__ = ["robot_fingerprint", "digest_rollout"]


def digest_rollout(h, robot: Hexapod, *extra) -> None:
    """Feed a rollout into the hash ``h``: its logged poses rounded to 1e-9, its contacts and ``extra``."""
    poses = np.round(robot.trajectory().as_array(), 9) + 0.0  # + 0.0: −0.0 and 0.0 hash alike
    h.update(np.ascontiguousarray(poses).tobytes())
    h.update(repr([(round(c.time, 9), round(c.x, 9), round(c.y, 9), round(c.theta, 9)) for c in robot.contacts]).encode())
    h.update(repr(extra).encode())


def _gaits(h) -> None:
    """Every terrain under the slow, the fast (turning) and the turn-in-place gait, 6 half cycles each."""
    commands = (GaitCommand(SLOW), GaitCommand(FAST, 0.05), GaitCommand(TURN_IN_PLACE, 0.0, GaitMode.TURN))
    for name in TERRAIN_ORDER:
        for k, command in enumerate(commands):
            robot = Hexapod(generator("fingerprint", "gait", name, k), terrain=TERRAINS[name])
            for _ in range(6):
                robot.half_cycle(command)
            digest_rollout(h, robot)


def _lines(h, table) -> None:
    """Lines followed as plans are: with the laser's error, a landed corner, a turn in place, a
    change of controller, and a touch of an obstacle."""
    cases = (
        ("rocks, localisation", ROCKY, (Segment((0.0, 0.0), (1.5, 0.0), "fast"),), 0.05, ()),
        ("corner", CARPET, (Segment((0.0, 0.0), (1.0, 0.0), "slow"), Segment((1.0, 0.0), (1.5, 0.5), "fast")), 0.0, ()),
        ("turn in place", CARPET, (Segment((0.0, 0.0), (0.6, 0.0), "fast"), Segment((0.6, 0.0), (0.6, 0.6), "slow")),
         0.0, ()),
        ("switch", ROCKY, (Segment((0.0, 0.0), (0.8, 0.0), "fast"), Segment((0.8, 0.0), (1.6, 0.0), "slow")), 0.0, ()),
        ("touch", CARPET, (Segment((0.0, 0.0), (1.5, 0.0), "fast"),), 0.0, (Obstacle.box(0.9, -0.1, 1.2, 0.4),)),
    )
    for name, terrain, segments, sigma, obstacles in cases:
        robot = Hexapod(generator("fingerprint", "line", name), terrain=terrain, obstacles=obstacles)
        run = follow_segments(robot, segments, controllers=table, localisation_sigma=sigma,
                              pose_rng=generator("fingerprint", "pose", name) if sigma > 0 else None)
        digest_rollout(h, robot, run.success, run.collided, run.completed,
                       [(s.completed, round(s.turn_time, 9), s.half_cycles) for s in run.segments])


@functools.lru_cache(maxsize=16)
def _fingerprint(table_repr: str, table_items: tuple) -> str:
    import pymunk

    table = dict(table_items)
    h = hashlib.sha256()
    h.update(f"pymunk {pymunk.version} numpy {np.__version__}".encode())
    h.update(repr(RDK).encode())
    h.update(repr([TERRAINS[name] for name in TERRAIN_ORDER]).encode())
    h.update(table_repr.encode())
    _gaits(h)
    _lines(h, table)
    return h.hexdigest()


def robot_fingerprint(controllers=None) -> str:
    """A SHA-256 (hex) of how the simulated robot behaves (see the module docstring).

    Parameters
    ----------
    controllers : dict, optional
        The controllers by name (default :data:`rdkbook.robot.controller.CONTROLLERS`): their
        parameters, and the rollouts, use them.
    """
    table = CONTROLLERS if controllers is None else controllers
    items = tuple(sorted(table.items()))
    return _fingerprint(repr(items), items)
