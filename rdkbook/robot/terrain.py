"""Terrain types and terrain grids (paper §II: terrain types ρ; §III-D carpet and rocky; §V-C graded).

A terrain changes how the simulated legs meet the ground: ``traction`` scales the stiffness and the
friction limit of every stance contact, ``resistance`` scales the rolling resistance of the body
(energy lost in rough ground), and ``noise`` sets the spread of the random slide each footfall
knocks the foot into: its standard deviation is ``noise × s²`` for a foot speed ``s`` [m/s], so a
still leg perturbs nothing (the paper's ``v(κ, ρ, 0) = 0``) and fast legs perturb much more.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "Terrain",
    "CARPET",
    "ROCKY",
    "EASY",
    "TOUGH",
    "TOUGHER",
    "TOUGHEST",
    "TERRAINS",
    "TERRAIN_ORDER",
    "terrain_by_name",
    "TerrainMap",
]


@dataclass(frozen=True)
class Terrain:
    """Ground properties of one terrain type ``ρ``.

    Parameters
    ----------
    name : str
        Label used in data files and maps (``"carpet"``, ``"rocky"``, …).
    traction : float
        Factor in ``(0, 1]`` on the contact stiffness and friction limit of each stance foot.
    resistance : float
        Factor ``≥ 1`` on the body's rolling resistance.
    noise : float
        Footfall slip spread [1/(m/s)]: each component (fore-aft, lateral) of a foot's random slip
        velocity has standard deviation ``noise × s²`` for foot speed ``s`` [m/s].
    colour : str
        Colour of this terrain in maps and figures (paper Figs. 7–9 legend).
    drift : float
        Spread [1/(m/s)] of the sideways ground drift shared by all feet (uneven ground that
        keeps pushing the robot the same way for a while): a unit-variance AR(1) process over
        footfalls, scaled by ``drift × s²``, added to each foot's sideways slip.
    """

    name: str
    traction: float
    resistance: float
    noise: float
    colour: str
    drift: float = 0.0

    def __post_init__(self) -> None:
        if not (0 < self.traction <= 1):
            raise ValueError(f"terrain {self.name!r}: traction={self.traction} must lie in (0, 1]")
        if not (self.resistance >= 1 and math.isfinite(self.resistance)):
            raise ValueError(f"terrain {self.name!r}: resistance={self.resistance} must be ≥ 1")
        if not (self.noise >= 0 and math.isfinite(self.noise)):
            raise ValueError(f"terrain {self.name!r}: noise={self.noise} must be ≥ 0")
        if not (self.drift >= 0 and math.isfinite(self.drift)):
            raise ValueError(f"terrain {self.name!r}: drift={self.drift} must be ≥ 0")


# Calibrated against Table II (speeds) and Fig. 6 magnitudes; see rdkbook.robot.calibration.
CARPET = Terrain("carpet", traction=1.0, resistance=1.0, noise=0.25, colour="#ffffff", drift=0.05)
ROCKY = Terrain("rocky", traction=0.95, resistance=1.5, noise=0.32, colour="#ffd700", drift=0.38)
# §V-C: four graded terrains, each worse than the one before (Fig. 8 legend colours).
EASY = Terrain("easy", traction=1.0, resistance=1.0, noise=0.2, colour="#ffffff", drift=0.03)
TOUGH = Terrain("tough", traction=0.95, resistance=1.2, noise=0.3, colour="#ffd700", drift=0.15)
TOUGHER = Terrain("tougher", traction=0.9, resistance=1.4, noise=0.4, colour="#3cb44b", drift=0.3)
TOUGHEST = Terrain("toughest", traction=0.8, resistance=1.7, noise=0.5, colour="#00e5ee", drift=0.45)

#: All terrains by name, in a stable order (this order is the integer code in terrain grids).
TERRAIN_ORDER: tuple[str, ...] = ("carpet", "rocky", "easy", "tough", "tougher", "toughest")
TERRAINS: dict[str, Terrain] = {
    t.name: t for t in (CARPET, ROCKY, EASY, TOUGH, TOUGHER, TOUGHEST)
}


def terrain_by_name(name: str) -> Terrain:
    """Return the terrain called ``name``; a clear error lists the known names otherwise."""
    try:
        return TERRAINS[name]
    except KeyError:
        raise ValueError(f"unknown terrain {name!r}; expected one of {', '.join(TERRAIN_ORDER)}") from None


class TerrainMap:
    """A grid of terrain types at a given resolution, queried at each foot.

    Parameters
    ----------
    codes : (ny, nx) int array
        Index into ``terrains`` for every cell; row 0 is the lowest ``y``.
    resolution : float
        Cell size [m].
    terrains : sequence of Terrain
        The terrain each code stands for.
    origin : (float, float)
        World coordinates of the lower-left corner of cell (0, 0).
    outside : Terrain, optional
        Terrain reported off the grid; defaults to ``terrains[codes[0, 0]]``.
    """

    def __init__(self, codes, resolution: float, terrains, origin=(0.0, 0.0), outside: Terrain | None = None):
        codes = np.asarray(codes)
        if codes.ndim != 2 or codes.size == 0:
            raise ValueError(f"terrain codes must be a non-empty 2-D grid, got shape {codes.shape}")
        if not np.issubdtype(codes.dtype, np.integer):
            raise ValueError(f"terrain codes must be integers, got dtype {codes.dtype}")
        terrains = tuple(terrains)
        if codes.min() < 0 or codes.max() >= len(terrains):
            raise ValueError(
                f"terrain codes must lie in [0, {len(terrains) - 1}], found {codes.min()}..{codes.max()}"
            )
        if not (resolution > 0 and math.isfinite(resolution)):
            raise ValueError(f"resolution={resolution} m must be positive")
        self.codes = codes
        self.resolution = float(resolution)
        self.terrains = terrains
        self.origin = (float(origin[0]), float(origin[1]))
        self.outside = outside if outside is not None else terrains[int(codes[0, 0])]

    @classmethod
    def uniform(cls, terrain: Terrain) -> "TerrainMap":
        """The same terrain everywhere (the §III-D characterisation runs)."""
        return cls(np.zeros((1, 1), dtype=int), 1.0, [terrain], outside=terrain)

    def at(self, x: float, y: float) -> Terrain:
        """Terrain under the world point ``(x, y)``."""
        col = math.floor((x - self.origin[0]) / self.resolution)
        row = math.floor((y - self.origin[1]) / self.resolution)
        ny, nx = self.codes.shape
        if 0 <= row < ny and 0 <= col < nx:
            return self.terrains[int(self.codes[row, col])]
        return self.outside
