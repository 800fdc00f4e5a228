"""Constant against local buffers, executed with the laser localiser (beyond the paper: its §VI).

The paper buffers every obstacle by the localiser's 5 cm (§V-D).  With the laser localiser of
:mod:`rdkbook.robot.localiser` the error depends on where the robot is (σ_loc,
:mod:`rdkbook.planning.localisation_error`): small along feature-rich walls, large in the open middle
of a room.  :func:`compare_buffers` plans the same problems twice — obstacles buffered by the
constant 5 cm, and by ``k·σ_loc`` where the robot would be — with the laser success table, executes
every chosen plan with the laser localiser (``localisation="laser"``), and checks every promise as
:func:`rdkbook.execution.generalisation.validate_maps` does.  Nothing is written into ``data/``.

:func:`room_and_corridor` is a map with both kinds of place: an open room, a feature-rich corridor
leaving it.
"""

from __future__ import annotations

import dataclasses
import math

from ..planning.localisation_error import BUFFER_K, buffered_map, localisation_error_map
from ..planning.maps import Map, map_from_boxes
from .generalisation import GENERATED_MUS, MapValidation, map_example, validate_maps

__all__ = ["room_and_corridor", "ROOM_START", "ROOM_GOAL", "BufferComparison", "compare_buffers"]

#: Start and goal of :func:`room_and_corridor`: across the open room, then down the corridor.
ROOM_START = (0.6, 5.025, 0.0)
ROOM_GOAL = (15.4, 5.025, 0.0)


def room_and_corridor() -> Map:
    """A 16 × 10 m map with both kinds of place: an open 10 × 10 m room (nothing within the laser's
    4 m of its middle), and a 0.7 m corridor with niches every metre leaving it to the right
    (x = 10–16 m, y = 4.65–5.35 m); rocky terrain in the room's lower right."""
    obstacles = [(10.0, 16.0, 0.0, 4.65), (10.0, 16.0, 5.35, 10.0)]
    niches = [(x, x + 0.2, 4.5, 4.65) for x in (11.0, 12.0, 13.0, 14.0)] + \
             [(x, x + 0.2, 5.35, 5.5) for x in (11.5, 12.5, 13.5, 14.5)]
    patches = [("rocky", (6.0, 10.0, 0.0, 3.5))]
    m = map_from_boxes(16.0, 10.0, 0.05, ("carpet", "rocky"), obstacles, patches, name="room_and_corridor")
    cut = map_from_boxes(16.0, 10.0, 0.05, ("carpet",), niches).obstacle
    return Map(m.obstacle & ~cut, m.terrain, m.terrains, m.resolution, m.name)


@dataclasses.dataclass(frozen=True)
class BufferComparison:
    """The two buffers' validations, executed with the laser localiser."""

    constant: MapValidation
    local: MapValidation
    k: float

    def rows(self) -> list[dict]:
        """One row per plan: buffer, map, label, μ, predicted and executed P, interval, verdict."""
        out = []
        for buffer, v in (("constant", self.constant), ("local", self.local)):
            for c in v.plans:
                d = c.to_dict()
                out.append({"buffer": buffer, "map": c.example, **{k: d[k] for k in d if k != "pieces"}})
        return out


def compare_buffers(worlds, *, runs: int = 40, mus=GENERATED_MUS, k: float = BUFFER_K, seed: int = 0,
                    jobs: int | None = None, executor=None) -> BufferComparison:
    """Plan every ``(world, start, goal)`` of ``worlds`` with the constant and the local buffer and
    execute the chosen plans ``runs`` times with the laser localiser (see the module docstring)."""
    found = {}
    for buffer in ("constant", "local"):
        examples = []
        for world, start, goal in worlds:
            planning_map = buffered_map(world, buffer, k=k,
                                        error_map=localisation_error_map(world) if buffer == "local" else None)
            ex = map_example(world, start, goal, name=world.name)   # the same plan draws the same noise
            examples.append(dataclasses.replace(ex, map=planning_map))
        found[buffer] = validate_maps(examples, runs=runs, seed=seed, mus=mus, jobs=jobs, executor=executor,
                                      cache=False, localisation="laser")
    return BufferComparison(found["constant"], found["local"], k)
