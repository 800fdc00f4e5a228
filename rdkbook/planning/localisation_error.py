"""σ_loc(x, y): how well the laser localises the robot, cell by cell (beyond the paper: its §VI).

The paper buffers every obstacle by the localiser's accuracy, about 5 cm, everywhere (§V-D), and
names the next step (§VI): "Larger, more open environments will likely introduce significant errors
in the laser localization method. We plan to address this issue by introducing localization errors
which are a function of environment into the process model."  This module computes that function for
a map: the expected error of :mod:`rdkbook.robot.localiser` in every cell.

For every free cell and each of 8 headings, :func:`rdkbook.robot.localiser.expected_errors` follows
the localiser along a straight walk of :data:`LEAD_IN` metres at the slow gait's speed to the cell
(one scan every 3.9 cm): a Kalman recursion with the information bound of each expected scan
(Cramér–Rao, linearised: a beam hitting a wall measures the error along the wall's normal) and the
odometry's noise.  ``σ_loc`` is the root mean square over the headings of the error's standard
deviation per position component — the quantity the paper's 5 cm stands for
(:data:`rdkbook.robot.controller.LOCALISATION_SIGMA`).  :func:`check_against_localiser` runs the
particle filter itself along the same walks to check the bound.

The maps are cached by content — the occupancy grid, the resolution, every setting, and the bound's
value on a small canonical grid (so a change in how it is computed re-keys) — in
:func:`localisation_cache_dir`, never in ``data/``; processes that ask for one map at once (two
notebooks, two test workers) compute it once, the others waiting for it under a lock per map.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..robot.gait import PAPER_TABLE_I
from ..robot.laser import URG_04LX, RangeFinder
from ..robot.localiser import LocaliserParams, expected_errors, measured_errors
from ..seeding import spawn
from .maps import Map

__all__ = ["LEAD_IN", "HEADINGS", "BUFFER_K", "LocalisationErrorMap", "localisation_error_map",
           "localisation_cache_dir", "local_margin", "buffered_map", "BUFFERS", "check_against_localiser",
           "LocaliserCheck"]

#: How far [m] the robot has walked straight to a cell, at most (stopping short at an obstacle behind
#: it), when its error there is taken.
LEAD_IN = 5.0
#: Headings the error is averaged over.
HEADINGS = 8
#: The local buffer is this many σ_loc.
BUFFER_K = 2.0
#: How :func:`buffered_map` buffers a map's obstacles.
BUFFERS = ("constant", "local", "none")


@dataclass(frozen=True, eq=False)
class LocalisationErrorMap:
    """σ_loc of a map (:func:`localisation_error_map`).

    Attributes
    ----------
    sigma : (ny, nx) float array
        [m] per position component, root mean square over the headings; NaN inside obstacles.
    by_heading : (HEADINGS, ny, nx) float array
        [m] per heading ``2π h / HEADINGS``.
    resolution : float
        [m], the map's.
    lead_in, speed : float
        The walks' length [m] and speed [m/s].
    """

    sigma: np.ndarray
    by_heading: np.ndarray
    resolution: float
    lead_in: float
    speed: float

    def at(self, x: float, y: float) -> float:
        """σ_loc [m] of the cell containing ``(x, y)`` (NaN in an obstacle)."""
        ny, nx = self.sigma.shape
        row = min(max(int(math.floor(y / self.resolution)), 0), ny - 1)
        col = min(max(int(math.floor(x / self.resolution)), 0), nx - 1)
        return float(self.sigma[row, col])


def localisation_cache_dir() -> Path | None:
    """Where σ_loc maps are remembered: ``$RDKBOOK_CACHE_DIR/localisation-error`` (empty variable:
    nowhere), else ``$XDG_CACHE_HOME/rdkbook/localisation-error`` or ``~/.cache/rdkbook/…`` — never
    ``data/``."""
    from ..paths import user_cache_dir

    return user_cache_dir("localisation-error")


@functools.lru_cache(maxsize=1)
def _behaviour_probe() -> bytes:
    """The bound on a small canonical grid: a room with a pillar (what keys the cache by behaviour)."""
    grid = np.zeros((24, 30), dtype=bool)
    grid[10:13, 12:15] = True
    return expected_errors(grid, 0.05, lead_in=1.0, speed=0.39, headings=4).tobytes()


def _key(world: Map, lead_in: float, speed: float, params: LocaliserParams, finder: RangeFinder) -> str:
    h = hashlib.sha256(_behaviour_probe())
    h.update(np.ascontiguousarray(world.obstacle).tobytes())
    h.update(repr((world.shape, float(world.resolution), float(lead_in), float(speed), HEADINGS, params, finder)).encode())
    return h.hexdigest()[:24]


def _remembered(path: Path | None, shape: tuple[int, int]) -> np.ndarray | None:
    """The cached ``by_heading`` at ``path`` when it holds one of this map's shape, else None."""
    if path is None or not path.is_file():
        return None
    try:
        by_heading = np.load(path)
    except (OSError, ValueError):
        return None
    return by_heading if by_heading.shape == (HEADINGS, *shape) else None


@contextlib.contextmanager
def _computing(path: Path | None):
    """Hold an advisory lock on ``path``'s ``.lock`` file while the map is computed and written, so
    that processes asking for the same map at once (two notebooks, two test workers) compute it once:
    the others wait and then read it.  Without a cache, a writable one or advisory locks (Windows),
    each computes its own."""
    try:
        import fcntl
    except ImportError:
        fcntl = None
    if path is None or fcntl is None:
        yield
        return
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        lock = open(path.with_suffix(".lock"), "w")
    except OSError:
        yield
        return
    with lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        yield


def localisation_error_map(world: Map, *, lead_in: float = LEAD_IN, speed: float | None = None,
                           params: LocaliserParams = LocaliserParams(), finder: RangeFinder = URG_04LX,
                           cache: bool = True) -> LocalisationErrorMap:
    """σ_loc of ``world`` (see the module docstring), from the cache when it holds this map.

    Parameters
    ----------
    world : Map
        Its obstacles are what the laser sees (terrain does not matter).
    lead_in : float
        [m] (default :data:`LEAD_IN`).
    speed : float, optional
        [m/s] (default the slow gait's, Table I).
    params, finder
        The localiser's settings and its range-finder.
    cache : bool
        Read and write :func:`localisation_cache_dir`.
    """
    speed = float(PAPER_TABLE_I["slow"]["speed"] if speed is None else speed)
    if not (math.isfinite(lead_in) and lead_in > 0 and math.isfinite(speed) and speed > 0):
        raise ValueError(f"lead_in={lead_in!r} m and speed={speed!r} m/s must be positive")
    folder = localisation_cache_dir() if cache else None
    path = folder / f"{_key(world, lead_in, speed, params, finder)}.npy" if folder is not None else None
    by_heading = _remembered(path, world.shape)
    if by_heading is None:
        with _computing(path):  # another process computing this map: wait for it and read what it wrote
            by_heading = _remembered(path, world.shape)
            if by_heading is None:
                variance = expected_errors(world.obstacle, world.resolution, lead_in=lead_in, speed=speed,
                                           headings=HEADINGS, params=params, finder=finder)
                by_heading = np.sqrt(variance)
                if path is not None:
                    try:
                        temporary = path.with_suffix(f".{os.getpid()}.tmp.npy")
                        np.save(temporary, by_heading)
                        os.replace(temporary, path)
                    except OSError:
                        pass  # a read-only cache: computed, not remembered
    sigma = np.sqrt(np.mean(by_heading ** 2, axis=0))
    return LocalisationErrorMap(sigma, by_heading, float(world.resolution), float(lead_in), speed)


def local_margin(error_map: LocalisationErrorMap, k: float = BUFFER_K, reach: float = 0.25) -> np.ndarray:
    """The local buffer ``k·σ_loc`` [m] of every cell: with σ_loc the largest within ``reach`` of
    the cell (where the robot's centre is when its edge is there; the RDK is 0.4 m wide), 0 where no
    free cell is that near.  Obstacles then count as nearer by the error the robot would have beside
    them: little along a feature-rich wall, more in the open."""
    from scipy import ndimage

    if not (math.isfinite(k) and k >= 0):
        raise ValueError(f"k={k!r} must be ≥ 0")
    r = int(math.ceil(reach / error_map.resolution))
    yy, xx = np.mgrid[-r:r + 1, -r:r + 1]
    disc = (xx ** 2 + yy ** 2) * error_map.resolution ** 2 <= reach ** 2 + 1e-12
    sigma = np.nan_to_num(error_map.sigma, nan=0.0)
    return k * ndimage.maximum_filter(sigma, footprint=disc, mode="constant", cval=0.0)


def buffered_map(world: Map, buffer: str = "constant", *, k: float = BUFFER_K, constant: float | None = None,
                 error_map: LocalisationErrorMap | None = None) -> Map:
    """``world`` with its obstacles buffered for planning (:data:`BUFFERS`): by the paper's constant
    (``constant``, default :data:`rdkbook.robot.controller.LOCALISATION_SIGMA`, 5 cm, §V-D), by
    :func:`local_margin` (``k·σ_loc``), or not at all."""
    from ..robot.controller import LOCALISATION_SIGMA

    if buffer not in BUFFERS:
        raise ValueError(f"buffer={buffer!r}; expected one of {', '.join(BUFFERS)}")
    if buffer == "none":
        return world
    if buffer == "constant":
        return world.inflated(LOCALISATION_SIGMA if constant is None else constant)
    return world.inflated(local_margin(error_map if error_map is not None else localisation_error_map(world), k))


@dataclass(frozen=True)
class LocaliserCheck:
    """The bound against the particle filter at sampled poses (:func:`check_against_localiser`).

    Attributes
    ----------
    poses : (n, 3) array
    predicted : (n,) array
        σ_loc at each pose's heading [m] (per component).
    measured : (n,) array
        The localiser's root-mean-square error per component over the repeats [m].
    """

    poses: np.ndarray
    predicted: np.ndarray
    measured: np.ndarray

    @property
    def log_correlation(self) -> float:
        """Pearson correlation of log predicted and log measured."""
        return float(np.corrcoef(np.log(self.predicted), np.log(self.measured))[0, 1])

    @property
    def rms_ratio(self) -> float:
        """Measured over predicted, root mean square over the poses."""
        return float(np.sqrt(np.mean(self.measured ** 2) / np.mean(self.predicted ** 2)))


def check_against_localiser(world: Map, error_map: LocalisationErrorMap, samples: int = 30, repeats: int = 4,
                            seed: int = 0, params: LocaliserParams = LocaliserParams()) -> LocaliserCheck:
    """Run the particle filter along the walks of ``samples`` random free cells and headings,
    ``repeats`` times each, and set its errors beside σ_loc.  Draws come from the ``localisation
    check`` stream of ``(map content, seed)``."""
    digest = hashlib.sha256(np.ascontiguousarray(world.obstacle).tobytes()).hexdigest()[:16]
    from ..seeding import generator

    rng = generator("localisation check", digest, seed)
    free = np.argwhere(~world.obstacle)
    cells = free[rng.choice(len(free), size=samples, replace=False)]
    headings = rng.integers(0, HEADINGS, size=samples)
    poses = np.array([((c + 0.5) * world.resolution, (r + 0.5) * world.resolution, 2 * math.pi * h / HEADINGS)
                      for (r, c), h in zip(cells, headings)])
    predicted = np.array([error_map.by_heading[h, r, c] for (r, c), h in zip(cells, headings)])
    errors = np.array([measured_errors(world.obstacle, world.resolution, [tuple(p) for p in poses],
                                       lambda i, k=k: spawn("localisation check", digest, seed, k, i, n=3),
                                       lead_in=error_map.lead_in, speed=error_map.speed, params=params)
                       for k in range(repeats)])
    measured = np.sqrt(np.mean(errors ** 2, axis=0) / 2)   # per component, as σ_loc
    return LocaliserCheck(poses, predicted, measured)
