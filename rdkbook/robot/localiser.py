"""Monte Carlo localisation of the RDK with its laser, matched to the occupancy map (paper §V-D, §VI).

The paper's runs localise the robot by matching the URG-04LX's scans to a 2-D occupancy map
(§V-D, reference [13]), and it names the next step (§VI): "Larger, more open environments will
likely introduce significant errors in the laser localization method."  This module is that
localiser, so that the error can come from where the robot is rather than from a fixed 5 cm:

- **Monte Carlo localisation** (Thrun, Burgard & Fox, *Probabilistic Robotics*, 2005, ch. 8,
  Table 8.2): a cloud of particles ``(x, y, θ)`` moved by the robot's odometry with its noise,
  weighted by each scan, resampled with the low-variance sampler (Table 4.4) when the effective
  sample size falls below half the cloud.
- **The likelihood field** (ch. 6.4, Table 6.3): a reading ending at distance ``d`` from the nearest
  obstacle scores ``z_hit·N(d; 0, σ_hit) + z_rand / r_max``; readings at maximum range are skipped.
  Beams are correlated, so only every ``beam_stride``-th beam is used and the log likelihood is
  tempered by ``1 / temper`` (the usual remedy, ch. 6.3.1, "overconfidence").
- **Odometry** is the robot's dead reckoning, a random walk on the true motion: over a body-frame
  displacement ``(dx, dy, dθ)`` of length ``d`` each of ``dx`` and ``dy`` errs by
  ``N(0, a·d)`` and ``dθ`` by ``N(0, b·d + c·|dθ|)`` (variances growing with the distance walked,
  as for any dead reckoning, ch. 5.4; a legged robot's is poor).  The filter assumes the same model,
  inflated by ``motion_inflation``.

The localiser starts from the known start pose, as the paper's runs did, and it may lose the robot:
in open space, with no wall within 4 m, nothing corrects the drift.  :class:`LaserLocalisation`
runs it at 10 Hz inside an execution (the controller sees only its estimate) and records how far the
estimate strayed; a run whose error ever exceeds :attr:`LocaliserParams.lost_distance` **lost** the
robot.

Every draw comes from three generators handed in (scan noise, odometry noise, the filter's own
draws), so that an execution is deterministic given its seed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from .laser import URG_04LX, RangeFinder, readings

__all__ = ["FIELD_SUBDIVISION", "LocaliserParams", "MonteCarloLocaliser", "LocalisationLog", "LaserLocalisation",
           "likelihood_field", "odometry_increment", "compose", "StraightWalk", "expected_errors", "measured_errors"]


@dataclass(frozen=True)
class LocaliserParams:
    """The localiser's settings (defaults as used in the course).

    Attributes
    ----------
    particles : int
    beam_stride : int
        Use every ``beam_stride``-th beam of a scan in the weights.
    sigma_hit : float
        σ of the likelihood field [m] (of the order of the map's 5 cm cells).
    z_hit, z_rand : float
        Mixture weights of the likelihood field.
    temper : float
        Divide the log likelihood by this (beams are not independent).
    odometry : (a, b, c)
        Dead-reckoning noise: translation variance ``a`` [m²/m], heading variance ``b`` [rad²/m]
        per metre walked and ``c`` [rad²/rad] per radian turned.
    motion_inflation : float
        The filter's motion noise is the odometry's times this (in standard deviation).
    initial_sigma : (float, float)
        Spread of the initial cloud around the known start, in position [m] and heading [rad].
    resample_fraction : float
        Resample when the effective sample size falls below this fraction of the particles.
    lost_distance : float
        A run whose estimate strays further than this [m] from the truth lost the robot.
    """

    particles: int = 200
    beam_stride: int = 12
    sigma_hit: float = 0.05
    z_hit: float = 0.9
    z_rand: float = 0.1
    temper: float = 4.0
    odometry: tuple[float, float, float] = (0.02 ** 2, 0.03 ** 2, 0.05 ** 2)
    motion_inflation: float = 1.5
    initial_sigma: tuple[float, float] = (0.01, 0.01)
    resample_fraction: float = 0.5
    lost_distance: float = 0.25

    def __post_init__(self) -> None:
        if not (isinstance(self.particles, int) and self.particles >= 1):
            raise ValueError(f"particles={self.particles!r} must be a positive integer")
        if not (isinstance(self.beam_stride, int) and self.beam_stride >= 1):
            raise ValueError(f"beam_stride={self.beam_stride!r} must be a positive integer")
        for name in ("sigma_hit", "temper", "motion_inflation", "lost_distance"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"LocaliserParams.{name}={value!r} must be a positive number")
        if not (0 < self.z_hit and 0 < self.z_rand):
            raise ValueError(f"z_hit={self.z_hit!r} and z_rand={self.z_rand!r} must be positive")
        if len(self.odometry) != 3 or not all(math.isfinite(v) and v >= 0 for v in self.odometry):
            raise ValueError(f"odometry={self.odometry!r} must be three variances ≥ 0")
        if not (0 <= self.resample_fraction <= 1):
            raise ValueError(f"resample_fraction={self.resample_fraction!r} must lie in [0, 1]")


#: The likelihood field's cells per map cell, along each axis.
FIELD_SUBDIVISION = 4


def likelihood_field(occupied, resolution: float, edges: bool = True) -> np.ndarray:
    """Table 6.3's precomputed field: the distance [m] from every point to the nearest obstacle
    boundary, on a grid :data:`FIELD_SUBDIVISION` times finer than the map's (cell size
    ``resolution / FIELD_SUBDIVISION``; with ``edges`` the world ends at the grid's edge).

    Each fine cell holds the distance from its centre to the nearest fine cell on the other side of
    an obstacle's boundary, less half a fine cell: outside an obstacle the distance to it, inside
    the distance to free space.  Two choices keep the estimate from leaning on walls: the fine grid
    (on the map's own cells a reading ending on a wall's face would score best half a cell inside
    the wall, pulling the estimate towards every wall by up to 2.5 cm), and the distance inside
    obstacles (with 0 there, as in the textbook's field, every reading that overshoots a wall by its
    noise would score as well as a hit, and the cloud would slide into the wall).
    """
    k = FIELD_SUBDIVISION
    grid = np.kron(np.asarray(occupied, dtype=bool), np.ones((k, k), dtype=bool))
    fine = resolution / k
    outside = ndimage.distance_transform_edt(np.pad(~grid, 1, constant_values=not edges))[1:-1, 1:-1]
    inside = ndimage.distance_transform_edt(np.pad(grid, 1, constant_values=edges))[1:-1, 1:-1]
    distance = np.where(grid, inside, outside) * fine
    return np.ascontiguousarray(np.maximum(distance - 0.5 * fine, 0.0))


def compose(pose, delta) -> tuple[float, float, float]:
    """``pose ⊕ delta``: the pose reached by moving ``delta = (dx, dy, dθ)`` in ``pose``'s frame."""
    x, y, th = pose
    dx, dy, dth = delta
    c, s = math.cos(th), math.sin(th)
    return (x + c * dx - s * dy, y + s * dx + c * dy, th + dth)


def odometry_increment(before, after) -> tuple[float, float, float]:
    """``before ⊖ after``'s inverse: the motion from ``before`` to ``after`` in ``before``'s frame."""
    x0, y0, t0 = before
    x1, y1, t1 = after
    c, s = math.cos(t0), math.sin(t0)
    ddx, ddy = x1 - x0, y1 - y0
    return (c * ddx + s * ddy, -s * ddx + c * ddy, math.remainder(t1 - t0, math.tau))


def _noise_sigmas(delta, odometry) -> tuple[float, float]:
    a, b, c = odometry
    d = math.hypot(delta[0], delta[1])
    return math.sqrt(a * d), math.sqrt(b * d + c * abs(delta[2]))


class MonteCarloLocaliser:
    """A particle filter on an occupancy grid (see the module docstring).

    Parameters
    ----------
    occupied : (ny, nx) bool array
        The map's occupancy grid (:attr:`rdkbook.planning.maps.Map.obstacle`).
    resolution : float
        Cell size [m].
    start : (x, y, θ)
        The known start pose.
    rng : numpy.random.Generator
        The filter's own draws (initial cloud, motion noise, resampling).
    params : LocaliserParams
    finder : RangeFinder
    field : array, optional
        A precomputed :func:`likelihood_field` of the grid (shared between runs on one map).
    """

    def __init__(self, occupied, resolution: float, start, rng: np.random.Generator,
                 params: LocaliserParams = LocaliserParams(), finder: RangeFinder = URG_04LX,
                 field: np.ndarray | None = None) -> None:
        if not isinstance(rng, np.random.Generator):
            raise ValueError("the localiser needs a numpy.random.Generator")
        self.params = params
        self.finder = finder
        self.resolution = float(resolution)
        self.rng = rng
        self.field = likelihood_field(occupied, resolution) if field is None else np.ascontiguousarray(field)
        angles = finder.angles[::params.beam_stride]
        self._cos, self._sin = np.ascontiguousarray(np.cos(angles)), np.ascontiguousarray(np.sin(angles))
        self.log_field = self._log_field()
        self._occupied = np.ascontiguousarray(occupied, dtype=np.bool_)
        n = params.particles
        sp, sh = params.initial_sigma
        self.particles = np.empty((n, 3))
        self.particles[:, :2] = np.asarray(start[:2], dtype=float) + sp * rng.standard_normal((n, 2))
        self.particles[:, 2] = float(start[2]) + sh * rng.standard_normal(n)
        self.weights = np.full(n, 1.0 / n)
        self.updates = 0
        self.resamples = 0

    def _log_field(self) -> np.ndarray:
        """Table 6.3's score per fine cell, ``log(z_hit·N(d; 0, σ_hit) + z_rand / r_max)`` (float32: the
        field of a 16 × 10 m map is 2.6 M cells, and the weights read it at random)."""
        p = self.params
        floor = p.z_rand / self.finder.max_range
        norm = p.z_hit / (math.sqrt(2 * math.pi) * p.sigma_hit)
        return np.ascontiguousarray(np.log(norm * np.exp(-0.5 * (self.field / p.sigma_hit) ** 2) + floor), dtype=np.float32)

    def predict(self, delta) -> None:
        """Move every particle by the odometry reading ``delta = (dx, dy, dθ)`` (body frame), with
        the motion model's noise."""
        n = self.params.particles
        st, sr = _noise_sigmas(delta, self.params.odometry)
        k = self.params.motion_inflation
        z = self.rng.standard_normal((n, 3))
        dx = delta[0] + k * st * z[:, 0]
        dy = delta[1] + k * st * z[:, 1]
        dth = delta[2] + k * sr * z[:, 2]
        th = self.particles[:, 2]
        c, s = np.cos(th), np.sin(th)
        self.particles[:, 0] += c * dx - s * dy
        self.particles[:, 1] += s * dx + c * dy
        self.particles[:, 2] = th + dth

    def correct(self, readings: np.ndarray) -> None:
        """Weight the cloud by one scan's readings (all ``finder.beams`` of them) and resample when
        the effective sample size is low."""
        from ._laser_kernels import log_weights

        p = self.params
        used = np.ascontiguousarray(np.asarray(readings, dtype=float)[::p.beam_stride])
        logw = np.empty(p.particles)
        log_weights(self.particles, self._cos, self._sin, used, self.log_field, self._occupied, self.resolution,
                    FIELD_SUBDIVISION, float(self.finder.max_range), p.sigma_hit, p.z_hit, p.z_rand, logw)
        logw = logw / p.temper + np.log(np.maximum(self.weights, 1e-300))
        logw -= logw.max()
        w = np.exp(logw)
        self.weights = w / w.sum()
        self.updates += 1
        if 1.0 / float(np.sum(self.weights ** 2)) < p.resample_fraction * p.particles:
            self._resample()

    def _resample(self) -> None:
        """The low-variance sampler (*Probabilistic Robotics*, Table 4.4)."""
        n = self.params.particles
        positions = (self.rng.random() + np.arange(n)) / n
        cumulative = np.cumsum(self.weights)
        cumulative[-1] = 1.0
        self.particles = self.particles[np.searchsorted(cumulative, positions)]
        self.weights = np.full(n, 1.0 / n)
        self.resamples += 1

    @property
    def estimate(self) -> tuple[float, float, float]:
        """The weighted mean pose (circular mean of the heading)."""
        w = self.weights
        x = float(w @ self.particles[:, 0])
        y = float(w @ self.particles[:, 1])
        th = math.atan2(float(w @ np.sin(self.particles[:, 2])), float(w @ np.cos(self.particles[:, 2])))
        return x, y, th

    @property
    def spread(self) -> float:
        """The cloud's position standard deviation [m] (root of the trace of its covariance)."""
        w = self.weights
        mean = w @ self.particles[:, :2]
        return float(math.sqrt(w @ np.sum((self.particles[:, :2] - mean) ** 2, axis=1)))


@dataclass
class LocalisationLog:
    """What a :class:`LaserLocalisation` recorded at every scan: time [s], true and estimated pose."""

    t: list = field(default_factory=list)
    truth: list = field(default_factory=list)
    estimate: list = field(default_factory=list)
    spread: list = field(default_factory=list)

    def errors(self) -> np.ndarray:
        """Position error [m] of the estimate at every scan."""
        if not self.t:
            return np.zeros(0)
        return np.hypot(*(np.asarray(self.estimate)[:, :2] - np.asarray(self.truth)[:, :2]).T)


class LaserLocalisation:
    """The laser localiser running inside an execution: a drop-in for
    :class:`rdkbook.robot.controller.Localisation` (``estimator(robot) → (x, y, θ)``).

    At every call it walks the robot's logged ground-truth poses since the last call: the robot's
    dead reckoning integrates each logged motion with its noise, and at every scan time (10 Hz)
    the laser scans from the true pose and the filter predicts with the dead-reckoned motion since
    the last scan and corrects with the scan.  It returns the last scan's estimate moved on by the
    dead reckoning since.

    Parameters
    ----------
    occupied, resolution
        The map's occupancy grid and cell size: what the laser sees and the filter matches to.
    start : (x, y, θ)
        The known start pose.
    rngs : (Generator, Generator, Generator)
        Scan noise, odometry noise, the filter's draws.
    params, finder
        See :class:`LocaliserParams` and :class:`rdkbook.robot.laser.RangeFinder`.
    field : array, optional
        A precomputed :func:`likelihood_field`.
    believed_start : (x, y, θ), optional
        Where the localiser is told the robot starts (default ``start``: the known start of the
        paper's runs; another pose makes a kidnapped robot).
    """

    def __init__(self, occupied, resolution: float, start, rngs, params: LocaliserParams = LocaliserParams(),
                 finder: RangeFinder = URG_04LX, field: np.ndarray | None = None, believed_start=None) -> None:
        scan_rng, odometry_rng, filter_rng = rngs
        for r in (scan_rng, odometry_rng):
            if not isinstance(r, np.random.Generator):
                raise ValueError("the laser localisation needs numpy.random.Generators")
        self.occupied = np.ascontiguousarray(occupied, dtype=bool)
        self.resolution = float(resolution)
        self.params = params
        self.finder = finder
        self.scan_rng = scan_rng
        self.odometry_rng = odometry_rng
        self._angles = np.ascontiguousarray(finder.angles)
        self._ranges = np.empty(finder.beams)
        self._face = np.empty(finder.beams, dtype=np.int8)
        start = tuple(float(v) for v in start)
        believed = start if believed_start is None else tuple(float(v) for v in believed_start)
        self.filter = MonteCarloLocaliser(self.occupied, resolution, believed, filter_rng, params, finder, field)
        self.log = LocalisationLog()
        self._last_time = 0.0
        self._last_truth = start
        self._odometry = believed            # the dead-reckoned pose
        self._odometry_at_scan = believed    # … at the last scan
        self._next_scan = 0.0
        self._step(0.0, start)            # a first scan at the start

    def _step(self, t: float, truth) -> None:
        delta = odometry_increment(self._last_truth, truth)
        if delta != (0.0, 0.0, 0.0):
            st, sr = _noise_sigmas(delta, self.params.odometry)
            z = self.odometry_rng.standard_normal(3)
            self._odometry = compose(self._odometry, (delta[0] + st * z[0], delta[1] + st * z[1], delta[2] + sr * z[2]))
        self._last_time, self._last_truth = t, truth
        if t >= self._next_scan - 1e-9:
            self.filter.predict(odometry_increment(self._odometry_at_scan, self._odometry))
            self._odometry_at_scan = self._odometry
            self.filter.correct(self._scan(truth))
            self.log.t.append(t)
            self.log.truth.append(truth)
            self._estimate = self.filter.estimate
            self.log.estimate.append(self._estimate)
            self.log.spread.append(self.filter.spread)
            while self._next_scan <= t + 1e-9:
                self._next_scan += self.finder.period

    def _scan(self, truth) -> np.ndarray:
        """:func:`rdkbook.robot.laser.scan` from ``truth`` into preallocated arrays (the same readings)."""
        from ._laser_kernels import cast_rays

        cast_rays(self.occupied, self.resolution, float(truth[0]), float(truth[1]), float(truth[2]), self._angles,
                  float(self.finder.max_range), True, self._ranges, self._face)
        return readings(self._ranges, self.scan_rng, self.finder)

    def __call__(self, robot) -> tuple[float, float, float]:
        """The estimated pose of ``robot`` now."""
        for t, x, y, theta in robot.poses_since(self._last_time):
            self._step(t, (x, y, theta))
        if robot.time > self._last_time + 1e-12:
            self._step(robot.time, robot.pose)
        return compose(self._estimate, odometry_increment(self._odometry_at_scan, self._odometry))

    @property
    def lost(self) -> bool:
        """The estimate strayed beyond ``params.lost_distance`` from the truth at some scan."""
        errors = self.log.errors()
        return bool(errors.size and errors.max() > self.params.lost_distance)


class StraightWalk:
    """A robot that walks a straight line at constant speed, logging its pose every 20 ms like
    :class:`rdkbook.robot.vehicle.Hexapod`: what :func:`measured_errors` localises (the laser
    localiser reads only ``time``, ``pose`` and ``poses_since``)."""

    def __init__(self, start, heading: float, speed: float, log_interval: float = 0.02) -> None:
        self.start = (float(start[0]), float(start[1]))
        self.heading = float(heading)
        self.speed = float(speed)
        self.log_interval = float(log_interval)
        self.time = 0.0
        self._log = [(0.0, *self._at(0.0))]

    def _at(self, t: float) -> tuple[float, float, float]:
        d = self.speed * t
        return (self.start[0] + d * math.cos(self.heading), self.start[1] + d * math.sin(self.heading), self.heading)

    @property
    def pose(self) -> tuple[float, float, float]:
        return self._at(self.time)

    def advance(self, duration: float) -> None:
        """Walk on for ``duration`` seconds (whole log intervals)."""
        for _ in range(int(round(duration / self.log_interval))):
            self.time = round(self.time + self.log_interval, 9)
            self._log.append((self.time, *self._at(self.time)))

    def poses_since(self, time: float) -> list[tuple[float, float, float, float]]:
        i = len(self._log)
        while i > 0 and self._log[i - 1][0] > time + 1e-12:
            i -= 1
        return self._log[i:]


def _walk_start(occupied, resolution: float, end, heading: float, lead_in: float, step: float) -> tuple[float, float]:
    """Where a straight walk of at most ``lead_in`` metres at ``heading`` to ``end`` starts: as far
    back as the cells stay free and on the grid, in whole ``step``s (as :func:`expected_errors`)."""
    ny, nx = occupied.shape
    steps = int(round(lead_in / step))
    c, s = math.cos(heading), math.sin(heading)
    first = 0
    for j in range(steps, -1, -1):
        back = (steps - j) * step
        cx, cy = math.floor((end[0] - back * c) / resolution), math.floor((end[1] - back * s) / resolution)
        if not (0 <= cx < nx and 0 <= cy < ny) or occupied[cy, cx]:
            first = j + 1
            break
    back = (steps - first) * step
    return end[0] - back * c, end[1] - back * s


def expected_errors(occupied, resolution: float, *, lead_in: float = 2.0, speed: float = 0.39, headings: int = 8,
                    params: LocaliserParams = LocaliserParams(), finder: RangeFinder = URG_04LX) -> np.ndarray:
    """The expected variance [m²] of each position component of the localiser's estimate, per
    heading and cell, after walking straight at that heading to the cell's centre (paper §VI).

    The information bound of the scan (Cramér–Rao, linearised: each beam that hits a wall measures
    the pose error along the wall's normal) in the localiser's own model — the likelihood field's
    ``σ_hit`` tempered by ``temper``, over every ``beam_stride``-th beam — gives the filter's gains
    along a walk of ``lead_in`` metres at ``speed`` (one scan per ``speed / rate`` metres, from the
    known pose at its start, or from just past the last obstacle behind); the same gains applied to
    the true noise (the odometry's, and the readings' ±1 % normal to the wall plus the fine field's
    quantisation) give the error's covariance, as for any Kalman filter with a mis-stated model.  The
    particle filter is not linear; :func:`measured_errors` runs it along the same walks to check.

    Returns
    -------
    (headings, ny, nx) float array
        NaN inside obstacles; heading ``h`` is ``2π h / headings``.
    """
    from ._laser_kernels import scan_information, walk_errors

    grid = np.ascontiguousarray(occupied, dtype=np.bool_)
    angles = np.ascontiguousarray(finder.angles[::params.beam_stride])
    heading_angles = 2 * np.pi * np.arange(headings) / headings
    ny, nx = grid.shape
    info = np.empty((headings, ny, nx, 6))
    true_info = np.empty((headings, ny, nx, 6))
    fine = resolution / FIELD_SUBDIVISION
    scan_information(grid, float(resolution), angles, float(finder.max_range), float(finder.noise),
                     fine / math.sqrt(12.0), params.temper * params.sigma_hit ** 2, heading_angles, info, true_info)
    step = speed / finder.rate
    out = np.empty((headings, ny, nx))
    a, b, _ = params.odometry
    walk_errors(grid, float(resolution), info, true_info, heading_angles, int(round(lead_in / step)), step, a, b,
                params.motion_inflation, np.array(params.initial_sigma, dtype=float), out)
    return out


def measured_errors(occupied, resolution: float, poses, rngs, *, lead_in: float = 2.0, speed: float = 0.39,
                    params: LocaliserParams = LocaliserParams(), finder: RangeFinder = URG_04LX) -> np.ndarray:
    """The localiser's position error [m] at each of ``poses = [(x, y, θ), …]``, having walked
    straight to it as :func:`expected_errors` assumes; ``rngs(i)`` gives walk ``i``'s three
    generators (scan, odometry, filter)."""
    grid = np.ascontiguousarray(occupied, dtype=np.bool_)
    field = likelihood_field(grid, resolution)
    step = speed / finder.rate
    out = []
    for i, (x, y, heading) in enumerate(poses):
        sx, sy = _walk_start(grid, resolution, (x, y), heading, lead_in, step)
        walk = StraightWalk((sx, sy), heading, speed)
        loc = LaserLocalisation(grid, resolution, walk.pose, rngs(i), params, finder, field)
        duration = math.hypot(x - sx, y - sy) / speed
        while walk.time < duration - 1e-9:
            walk.advance(min(0.2, duration - walk.time))
            loc(walk)
        est = loc.log.estimate[-1]
        out.append(math.hypot(est[0] - x, est[1] - y))
    return np.asarray(out)
