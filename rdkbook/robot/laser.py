"""The RDK's laser range-finder, simulated: a Hokuyo URG-04LX ray-cast on an occupancy grid (paper §V-D).

The paper's runs localise the robot with a Hokuyo URG-04LX matched against a 2-D occupancy map
(§V-D).  Its published characteristics are :data:`URG_04LX`: a 240° field of view in steps of
360°/1024 ≈ 0.35° (683 beams), ranges 0.02–4 m, ±1 % range noise (taken as a Gaussian of standard
deviation 1 % of the range), 10 scans a second.  A beam that hits nothing within range, or whose
reading would fall below the minimum, returns the maximum range (what a localiser reads as "no
return").

The scan is a ray cast on the grid — the first occupied cell along each beam, found by Amanatides
& Woo's grid traversal (*A fast voxel traversal algorithm for ray tracing*, 1987), compiled with
numba like the planner's kernels (:mod:`rdkbook._jit`; numba is loaded at the first scan, not at
import).  The grid is a plain ``(ny, nx)`` bool array with cell ``(row, col)`` covering
``[col·r, (col+1)·r] × [row·r, (row+1)·r]``, exactly :attr:`rdkbook.planning.maps.Map.obstacle`;
taking the array, not the map, keeps the sensor in the robot wing (``scan(world.obstacle,
world.resolution, pose)``).  As in the simulator (:meth:`rdkbook.planning.maps.Map.obstacles`), the
world ends at the grid's edge unless ``edges=False``.

The module's path is ``rdkbook.robot.laser`` (the robot's sensor belongs to the robot wing, which
cannot import the maps of the planning wing, and a top-level ``rdkbook.laser`` would be a floor
module importing a wing).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["RangeFinder", "URG_04LX", "true_ranges", "scan", "readings", "MISS_FACE"]

#: ``face`` of a beam that hit nothing within range (:func:`true_ranges`).
MISS_FACE = -1


@dataclass(frozen=True)
class RangeFinder:
    """A planar scanning laser range-finder.

    Attributes
    ----------
    beams : int
        Number of beams, centred on the sensor's heading.
    step : float
        Angle between neighbouring beams [rad].
    min_range, max_range : float
        [m]; readings outside ``[min_range, max_range]`` return ``max_range``.
    noise : float
        Standard deviation of a reading as a fraction of the range (±1 % for the URG-04LX).
    rate : float
        Scans per second [Hz].
    """

    beams: int = 683
    step: float = 2 * math.pi / 1024
    min_range: float = 0.02
    max_range: float = 4.0
    noise: float = 0.01
    rate: float = 10.0

    def __post_init__(self) -> None:
        if not (isinstance(self.beams, int) and self.beams >= 1):
            raise ValueError(f"beams={self.beams!r} must be a positive integer")
        for name in ("step", "max_range", "rate"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"RangeFinder.{name}={value!r} must be a positive number")
        if not (math.isfinite(self.min_range) and 0 <= self.min_range < self.max_range):
            raise ValueError(f"min_range={self.min_range!r} m must lie in [0, max_range={self.max_range}) m")
        if not (math.isfinite(self.noise) and self.noise >= 0):
            raise ValueError(f"noise={self.noise!r} must be ≥ 0")

    @property
    def angles(self) -> np.ndarray:
        """Beam angles relative to the sensor's heading [rad], ascending, centred on 0."""
        return (np.arange(self.beams) - (self.beams - 1) / 2) * self.step

    @property
    def field_of_view(self) -> float:
        """From the first beam to the last [rad]."""
        return (self.beams - 1) * self.step

    @property
    def period(self) -> float:
        """Time between scans [s]."""
        return 1.0 / self.rate


#: The Hokuyo URG-04LX of the paper's runs (§V-D), by its data sheet.
URG_04LX = RangeFinder()


def _grid(occupied) -> np.ndarray:
    grid = np.ascontiguousarray(occupied, dtype=np.bool_)
    if grid.ndim != 2 or grid.size == 0:
        raise ValueError(f"the occupancy grid must be a non-empty 2-D array, got shape {grid.shape}")
    return grid


def true_ranges(occupied, resolution: float, pose, finder: RangeFinder = URG_04LX, *, angles=None,
                edges: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """The exact distance along every beam to the first occupied cell, without noise.

    Parameters
    ----------
    occupied : (ny, nx) bool array
        The occupancy grid (e.g. :attr:`rdkbook.planning.maps.Map.obstacle`); row 0 is the lowest y.
    resolution : float
        Cell size [m].
    pose : (x, y, θ)
        The sensor's pose [m, m, rad].
    finder : RangeFinder
    angles : array, optional
        Beam angles relative to θ (default ``finder.angles``).
    edges : bool
        The outside of the grid is a wall.

    Returns
    -------
    ranges : (beams,) float array
        [m]; ``inf`` for a beam that hits nothing within ``finder.max_range``; 0 from inside an
        occupied cell.
    face : (beams,) int8 array
        0 where the beam hit a wall normal to x, 1 normal to y, :data:`MISS_FACE` for a miss.
    """
    from ._laser_kernels import cast_rays

    grid = _grid(occupied)
    x, y, theta = (float(v) for v in pose)
    if not (math.isfinite(resolution) and resolution > 0):
        raise ValueError(f"resolution={resolution!r} m must be a positive number")
    if not all(math.isfinite(v) for v in (x, y, theta)):
        raise ValueError(f"pose={tuple(pose)!r} must be finite")
    beam_angles = np.ascontiguousarray(finder.angles if angles is None else angles, dtype=np.float64)
    ranges = np.empty(beam_angles.shape[0])
    face = np.empty(beam_angles.shape[0], dtype=np.int8)
    cast_rays(grid, float(resolution), x, y, theta, beam_angles, float(finder.max_range), bool(edges), ranges, face)
    return ranges, face


def scan(occupied, resolution: float, pose, rng: np.random.Generator | None = None,
         finder: RangeFinder = URG_04LX, *, edges: bool = True) -> np.ndarray:
    """One scan from ``pose``: the readings of every beam [m] (see the module docstring).

    ``rng`` draws the range noise (``N(0, (noise·r)²)`` per beam); ``None`` gives the noiseless
    readings.  Misses, and readings outside ``[min_range, max_range]``, read ``max_range``.
    """
    ranges, _ = true_ranges(occupied, resolution, pose, finder, edges=edges)
    if rng is not None and not isinstance(rng, np.random.Generator):
        raise ValueError("scan noise needs a numpy.random.Generator (or None for none)")
    return readings(ranges, rng, finder)


def readings(ranges: np.ndarray, rng: np.random.Generator | None, finder: RangeFinder = URG_04LX) -> np.ndarray:
    """What the sensor reports for the exact ranges ``ranges`` (:func:`true_ranges`): each hit
    times ``1 + noise·N(0, 1)`` (one draw per beam, hit or not, so that a scan always draws the same
    count), and ``max_range`` for misses and readings outside ``[min_range, max_range]``."""
    if rng is not None:
        noise = rng.standard_normal(ranges.shape[0])
        ranges = ranges * (1.0 + finder.noise * noise)   # inf stays inf
    return np.where((ranges >= finder.min_range) & (ranges <= finder.max_range), ranges, finder.max_range)
