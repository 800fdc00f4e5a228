"""How plans execute, as a hash: the key of the execution studies' caches (§V-D).

:func:`executor_fingerprint` extends :func:`rdkbook.robot.fingerprint.robot_fingerprint` with
canonical executions through :func:`rdkbook.execution.execute.execute_segments` on a small world
(a carpet room with a rocky strip and a pillar, its edges walls): a three-line plan with a corner and
a change of controller under the laser localisation's error, a drive into the pillar, and a drive
into each of the world's four edges.  Their outcomes, end poses and logged poses (rounded to 1e-9)
are hashed, so a change in the executor, the world's edges or the random streams re-keys every
study, and a cosmetic edit does not.  :func:`localiser_fingerprint` does the same for the laser
localiser (a canonical execution of the plan with ``localisation="laser"``: its poses and the
localiser's estimate at every scan), which keys the studies executed with it.
"""

from __future__ import annotations

import functools
import hashlib

import numpy as np

from ..planning.maps import map_from_boxes
from ..robot.controller import CONTROLLERS, LOCALISATION_SIGMA, Segment
from ..robot.fingerprint import robot_fingerprint
from .execute import execute_segments

__all__ = ["executor_fingerprint", "localiser_fingerprint"]

#: The canonical world: 3 × 2 m at 5 cm, carpet with a rocky strip and a pillar.
_WORLD = dict(width=3.0, height=2.0, resolution=0.05, terrains=("carpet", "rocky"),
              obstacles=[(2.2, 2.5, 1.4, 1.7)], patches=[("rocky", (1.0, 1.6, 0.0, 2.0))])

#: Canonical executions: (name, start, segments, localisation error).
_CASES = (
    ("plan", (0.4, 0.5, 0.0), (Segment((0.4, 0.5), (1.2, 0.5), "fast"), Segment((1.2, 0.5), (1.8, 0.5), "slow"),
                               Segment((1.8, 0.5), (2.1, 0.8), "slow")), LOCALISATION_SIGMA),
    ("pillar", (1.9, 1.55, 0.0), (Segment((1.9, 1.55), (2.8, 1.55), "fast"),), 0.0),
    ("east edge", (2.3, 0.5, 0.0), (Segment((2.3, 0.5), (3.4, 0.5), "fast"),), 0.0),
    ("west edge", (0.7, 0.5, np.pi), (Segment((0.7, 0.5), (-0.4, 0.5), "fast"),), 0.0),
    ("north edge", (0.6, 1.3, np.pi / 2), (Segment((0.6, 1.3), (0.6, 2.4), "fast"),), 0.0),
    ("south edge", (0.6, 0.7, -np.pi / 2), (Segment((0.6, 0.7), (0.6, -0.4), "fast"),), 0.0),
)


@functools.lru_cache(maxsize=16)
def _fingerprint(robot: str, table_items: tuple) -> str:
    world = map_from_boxes(_WORLD["width"], _WORLD["height"], _WORLD["resolution"], _WORLD["terrains"],
                           _WORLD["obstacles"], _WORLD["patches"], name="fingerprint")
    h = hashlib.sha256(robot.encode())
    for name, start, segments, sigma in _CASES:
        e = execute_segments(segments, world, start, seed=0, run=0, stream=f"fingerprint {name}",
                             localisation_sigma=sigma, controllers=dict(table_items))
        poses = np.round(e.trajectory.as_array(), 9) + 0.0
        h.update(np.ascontiguousarray(poses).tobytes())
        h.update(repr((name, e.success, e.collided, e.completed, round(e.time, 9), e.lines_completed,
                       tuple(round(v, 9) + 0.0 for v in e.end_pose))).encode())
    return h.hexdigest()


def executor_fingerprint(controllers=None) -> str:
    """A SHA-256 (hex) of how plans execute (see the module docstring), for ``controllers`` (default
    :data:`rdkbook.robot.controller.CONTROLLERS`)."""
    table = CONTROLLERS if controllers is None else controllers
    items = tuple(sorted(table.items()))
    return _fingerprint(robot_fingerprint(table), items)


@functools.lru_cache(maxsize=16)
def _localiser_fingerprint(params) -> str:
    world = map_from_boxes(_WORLD["width"], _WORLD["height"], _WORLD["resolution"], _WORLD["terrains"],
                           _WORLD["obstacles"], _WORLD["patches"], name="fingerprint")
    name, start, segments, _ = _CASES[0]
    e = execute_segments(segments, world, start, seed=0, run=0, stream=f"fingerprint laser {name}",
                         localisation="laser", localiser=params)
    h = hashlib.sha256(repr(params).encode())
    h.update(np.ascontiguousarray(np.round(e.trajectory.as_array(), 9) + 0.0).tobytes())
    h.update(np.ascontiguousarray(np.round(np.asarray(e.localisation_log.estimate), 9) + 0.0).tobytes())
    h.update(repr((e.success, e.lines_completed, round(e.localisation_error, 9), e.lost)).encode())
    return h.hexdigest()


def localiser_fingerprint(params=None) -> str:
    """A SHA-256 (hex) of how the laser localiser behaves with ``params`` (default
    :class:`rdkbook.robot.localiser.LocaliserParams`), from a canonical execution (module docstring)."""
    from ..robot.localiser import LocaliserParams

    return _localiser_fingerprint(LocaliserParams() if params is None else params)
