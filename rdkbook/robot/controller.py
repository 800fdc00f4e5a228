"""The hybrid line-following controllers (paper §III-C, eq. 2, Fig. 3 right) and a plan follower.

A controller κ follows a straight line.  From the robot's pose it measures the heading error
``θ_error = θ − θ_des`` and the signed distance ``e`` from the line (positive to the line's left).
While ``|θ_error| > θ_max`` it turns in place towards the line's heading; otherwise it walks with
its base gait and sets ``Δts`` so that the error dynamics obey ``ë = −k_d ė − k_p e``.

Eq. 2 of the paper is garbled in the text; it follows from the small-angle model
``ė ≈ v θ_error``, ``ë ≈ v ω`` and ``ω ≈ η Δts``:

    v η Δts = −k_d v θ_error − k_p e   ⇒   Δts = −(k_d/η) θ_error − (k_p/(η v)) e,

saturated at ``±Δts*``, with ``k_p = (3.3/t_r)²`` and ``k_d = 2√k_p`` (critically damped, rise time
``t_r``).  Decisions are taken only at the half-cycle instants (§III-B): every decision is one
:meth:`rdkbook.robot.vehicle.Hexapod.half_cycle`.

The slow controller (κ = 1) uses the slow gait and the turn-in-place gait, the fast controller
(κ = 2) the fast gait and the turn-in-place gait; both with ``t_r = 3 s`` and ``θ_max = 15°``.
"""

from __future__ import annotations

import math
from collections.abc import Generator
from dataclasses import dataclass

import numpy as np

from .gait import FAST, PAPER_TABLE_I, SLOW, TURN_IN_PLACE, GaitCommand, GaitMode, GaitParams
from .vehicle import Hexapod, Trajectory

__all__ = [
    "LineController",
    "Localisation",
    "LOCALISATION_SIGMA",
    "SLOW_CONTROLLER",
    "FAST_CONTROLLER",
    "CONTROLLERS",
    "controller_by_name",
    "Segment",
    "line_errors",
    "SegmentRun",
    "follow_line",
    "follow_line_decisions",
    "landing_step",
    "LANDING_HORIZON",
    "PlanRun",
    "follow_segments",
    "follow_segments_decisions",
]


def wrap_angle(angle: float) -> float:
    """Wrap an angle to ``[−π, π)``."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


@dataclass(frozen=True)
class LineController:
    """One line-following controller κ (paper §III-C, Table I).

    Parameters
    ----------
    name : str
        ``"slow"`` or ``"fast"`` (or your own).
    walk_gait : GaitParams
        Base gait for turning while walking; its ``max_delta_ts`` is ``Δts*``.
    eta : float
        ``η`` [rad/s per s] of ``ω ≈ η Δts`` (Table I: 2.4 slow, 6.45 fast).
    speed : float
        ``v`` [m/s] of the base gait (Table I: 0.39 slow, 0.62 fast).
    turn_gait : GaitParams
        Gait for turning in place.
    rise_time : float
        ``t_r`` [s]; ``k_p = (3.3/t_r)²``, ``k_d = 2√k_p``.
    max_heading_error : float
        ``θ_max`` [rad] above which the robot turns in place.
    """

    name: str
    walk_gait: GaitParams
    eta: float
    speed: float
    turn_gait: GaitParams = TURN_IN_PLACE
    rise_time: float = 3.0
    max_heading_error: float = math.radians(15.0)

    def __post_init__(self) -> None:
        for attr in ("eta", "speed", "rise_time", "max_heading_error"):
            value = getattr(self, attr)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"controller {self.name!r}: {attr}={value!r} must be a positive number")
        if self.max_heading_error >= math.pi:
            raise ValueError(f"controller {self.name!r}: θ_max={self.max_heading_error} rad must be below π")
        if self.walk_gait.max_delta_ts is None:
            raise ValueError(f"controller {self.name!r}: walking gait {self.walk_gait.name!r} has no Δts*")

    @property
    def kp(self) -> float:
        """``k_p = (3.3 / t_r)²`` [1/s²]."""
        return (3.3 / self.rise_time) ** 2

    @property
    def kd(self) -> float:
        """``k_d = 2 √k_p`` [1/s] (critical damping)."""
        return 2.0 * math.sqrt(self.kp)

    def delta_ts(self, e: float, theta_error: float) -> float:
        """Eq. 2: ``Δts = sat(−(k_d/η) θ_error − (k_p/(η v)) e, ±Δts*)`` [s]."""
        limit = self.walk_gait.max_delta_ts
        raw = -(self.kd / self.eta) * theta_error - (self.kp / (self.eta * self.speed)) * e
        return max(-limit, min(limit, raw))

    def command(self, e: float, theta_error: float) -> GaitCommand:
        """The gait command for the next half cycle (the hybrid law of §III-C).

        Parameters
        ----------
        e : float
            Signed distance from the line [m], positive to its left.
        theta_error : float
            ``θ − θ_des`` [rad], wrapped to ``[−π, π)``.
        """
        if abs(theta_error) > self.max_heading_error:
            # turn towards the line's heading: a positive error (pointing left of it) turns right
            return GaitCommand(self.turn_gait, 0.0, GaitMode.TURN, -1 if theta_error > 0 else 1)
        return GaitCommand(self.walk_gait, self.delta_ts(e, theta_error))


SLOW_CONTROLLER = LineController("slow", SLOW, eta=PAPER_TABLE_I["slow"]["eta"], speed=PAPER_TABLE_I["slow"]["speed"])
FAST_CONTROLLER = LineController("fast", FAST, eta=PAPER_TABLE_I["fast"]["eta"], speed=PAPER_TABLE_I["fast"]["speed"])
CONTROLLERS: dict[str, LineController] = {"slow": SLOW_CONTROLLER, "fast": FAST_CONTROLLER}


def controller_by_name(name: str) -> LineController:
    """The controller called ``name`` (``"slow"`` or ``"fast"``); a clear error otherwise."""
    try:
        return CONTROLLERS[name]
    except KeyError:
        raise ValueError(f"unknown controller {name!r}; expected one of {', '.join(CONTROLLERS)}") from None


@dataclass(frozen=True)
class Segment:
    """A straight line segment to follow, with the controller planned for it.

    Parameters
    ----------
    start, end : (float, float)
        End points [m]; distinct.
    controller : str
        Name of the controller κ for this segment.
    """

    start: tuple[float, float]
    end: tuple[float, float]
    controller: str = "slow"

    def __post_init__(self) -> None:
        start = (float(self.start[0]), float(self.start[1]))
        end = (float(self.end[0]), float(self.end[1]))
        if not all(math.isfinite(v) for v in start + end):
            raise ValueError(f"segment end points {start} → {end} must be finite")
        if math.hypot(end[0] - start[0], end[1] - start[1]) < 1e-9:
            raise ValueError(f"segment {start} → {end} has zero length")
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "end", end)

    @property
    def length(self) -> float:
        return math.hypot(self.end[0] - self.start[0], self.end[1] - self.start[1])

    @property
    def heading(self) -> float:
        """``θ_des`` [rad]."""
        return math.atan2(self.end[1] - self.start[1], self.end[0] - self.start[0])


def line_errors(segment: Segment, x, y, theta):
    """Distance along the line, signed cross-track error ``e`` and heading error (Fig. 3 right).

    Works on scalars or arrays.  ``e`` is positive to the left of the direction of travel;
    ``θ_error = θ − θ_des`` is wrapped to ``[−π, π)``.
    """
    hx, hy = math.cos(segment.heading), math.sin(segment.heading)
    dx = np.asarray(x, dtype=float) - segment.start[0]
    dy = np.asarray(y, dtype=float) - segment.start[1]
    along = dx * hx + dy * hy
    e = -dx * hy + dy * hx
    theta_error = (np.asarray(theta, dtype=float) - segment.heading + math.pi) % (2 * math.pi) - math.pi
    return along, e, theta_error


@dataclass(frozen=True)
class SegmentRun:
    """How one segment was followed.

    Attributes
    ----------
    completed : bool
        The robot passed the segment's end before ``max_time``.
    start_time, end_time : float
        Simulation times [s].
    turn_time : float
        Time spent turning in place [s].
    half_cycles : int
        Decisions taken.
    """

    segment: Segment
    completed: bool
    start_time: float
    end_time: float
    turn_time: float
    half_cycles: int

    @property
    def duration(self) -> float:
        return self.end_time - self.start_time


#: Position error of the laser localisation [m] (paper §V-D: "accurate to approximately 5 cm").
LOCALISATION_SIGMA = 0.05


class Localisation:
    """A position estimate with a slowly wandering error (the laser localisation of paper §V-D).

    The error in x and in y is a stationary AR(1) process with standard deviation ``sigma`` and
    correlation time ``correlation_time``: a scan-matching estimate drifts smoothly rather than
    jumping at every step.  The heading is taken as known.

    Parameters
    ----------
    sigma : float
        Standard deviation of each position component [m] (the paper: about 5 cm).
    rng : numpy.random.Generator
        Source of the errors.
    correlation_time : float
        [s]; 0 gives independent errors at every decision.
    """

    def __init__(self, sigma: float, rng: np.random.Generator, correlation_time: float = 1.0) -> None:
        if not (math.isfinite(sigma) and sigma >= 0):
            raise ValueError(f"localisation sigma={sigma!r} m must be ≥ 0")
        if not (math.isfinite(correlation_time) and correlation_time >= 0):
            raise ValueError(f"correlation_time={correlation_time!r} s must be ≥ 0")
        if not isinstance(rng, np.random.Generator):
            raise ValueError("localisation needs a numpy.random.Generator")
        self.sigma = float(sigma)
        self.rng = rng
        self.correlation_time = float(correlation_time)
        self._error = rng.normal(0.0, self.sigma, 2) if self.sigma > 0 else np.zeros(2)
        self._time: float | None = None

    def __call__(self, robot: Hexapod) -> tuple[float, float, float]:
        """The estimated pose of ``robot`` now."""
        x, y, theta = robot.pose
        if self.sigma == 0:
            return x, y, theta
        if self._time is not None and robot.time > self._time:
            dt = robot.time - self._time
            a = math.exp(-dt / self.correlation_time) if self.correlation_time > 0 else 0.0
            self._error = a * self._error + math.sqrt(1.0 - a * a) * self.rng.normal(0.0, self.sigma, 2)
        self._time = robot.time
        return x + float(self._error[0]), y + float(self._error[1]), theta


def _ground_truth(robot: Hexapod) -> tuple[float, float, float]:
    return robot.pose


def follow_line(
    robot: Hexapod,
    segment: Segment,
    controller: LineController | None = None,
    *,
    max_time: float | None = None,
    localisation_sigma: float = 0.0,
    pose_rng: np.random.Generator | None = None,
    localisation: Localisation | None = None,
    stop_on_contact: bool = False,
    end_tolerance: float = 0.0,
    landing: tuple[LineController, ...] = (),
) -> SegmentRun:
    """Follow ``segment`` with ``controller`` until the robot passes its end.

    Parameters
    ----------
    robot : Hexapod
        The simulated robot (its state carries over from the previous segment).
    segment : Segment
        The line; its ``controller`` name is used when ``controller`` is ``None``.
    controller : LineController, optional
        Overrides the segment's controller.
    max_time : float, optional
        Give up after this long [s]; default ``30 + 3 · length / v``.
    localisation_sigma : float
        Standard deviation [m] of the position estimate's error in x and y (the laser
        localisation of §V-D, see :class:`Localisation`); 0 uses ground truth.
    pose_rng : numpy.random.Generator, optional
        Source of the localisation errors; required when ``localisation_sigma > 0``.
    localisation : Localisation, optional
        An estimator to use instead (its error carries over from segment to segment).
    stop_on_contact : bool
        Stop as soon as the robot touches an obstacle.
    end_tolerance : float
        The segment ends when the robot is within this distance [m] of its end (0: when it
        passes the end).  Decisions come only every half cycle, so a robot that walks until it
        passes a corner overshoots it by up to one step; plan execution ends a segment half a
        step early, which centres the overshoot on the corner.
    landing : tuple of LineController
        Walking controllers whose steps may be mixed to **land on the segment's end** (a corner):
        over the last few half cycles the follower picks, at each decision, the gait of the step
        sequence that ends closest to the corner (:func:`landing_step`), and ends the segment when
        no step brings it closer.  Empty (default): walk with ``controller`` and end within
        ``end_tolerance``.
    """
    return _walk(robot, follow_line_decisions(
        robot, segment, controller, max_time=max_time, localisation_sigma=localisation_sigma, pose_rng=pose_rng,
        localisation=localisation, stop_on_contact=stop_on_contact, end_tolerance=end_tolerance, landing=landing))


def _walk(robot: Hexapod, decisions):
    """Walk every half cycle ``decisions`` yields on ``robot``; what the generator returns."""
    try:
        command = next(decisions)
        while True:
            robot.half_cycle(command)
            command = decisions.send(None)
    except StopIteration as stop:
        return stop.value


def follow_line_decisions(
    robot: Hexapod,
    segment: Segment,
    controller: LineController | None = None,
    *,
    max_time: float | None = None,
    localisation_sigma: float = 0.0,
    pose_rng: np.random.Generator | None = None,
    localisation: Localisation | None = None,
    stop_on_contact: bool = False,
    end_tolerance: float = 0.0,
    landing: tuple[LineController, ...] = (),
) -> Generator[GaitCommand, None, SegmentRun]:
    """:func:`follow_line` as a generator of its decisions: it yields each half cycle's command, for
    the caller to walk (``robot.half_cycle(command)``) before asking for the next, and returns the
    :class:`SegmentRun`.  One robot walks it with :func:`follow_line`; a batch of robots in one
    space (:mod:`rdkbook.execution.batched`) walks many at once, each robot its own decisions.
    """
    ctrl = controller if controller is not None else controller_by_name(segment.controller)
    if localisation is None:
        if localisation_sigma > 0 and not isinstance(pose_rng, np.random.Generator):
            raise ValueError("localisation_sigma > 0 needs a numpy.random.Generator as pose_rng")
        localisation = Localisation(localisation_sigma, pose_rng) if localisation_sigma > 0 else _ground_truth
    limit = max_time if max_time is not None else 30.0 + 3.0 * segment.length / ctrl.speed
    start = robot.time
    turn_time = 0.0
    n = 0
    completed = False
    by_name = {c.name: c for c in (ctrl, *landing)} if landing else {}
    steps = {name: c.speed * c.walk_gait.period / 2 for name, c in by_name.items()}
    last = None  # (controller name, along) of the last walking half cycle, while landing
    while True:
        x, y, theta = localisation(robot)
        along, e, theta_error = line_errors(segment, x, y, theta)
        if last is not None and along > last[1]:
            steps[last[0]] = float(along) - last[1]  # how far this gait really steps here
        last = None
        step_ctrl = ctrl
        if landing:
            name = landing_step(segment.length - float(along), steps, ctrl.name)
            if name is None:
                completed = True
                break
            step_ctrl = by_name[name]
        elif along >= segment.length - end_tolerance:
            completed = True
            break
        if robot.time - start >= limit or (stop_on_contact and robot.collided):
            break
        command = step_ctrl.command(float(e), float(theta_error))
        before = robot.time
        yield command  # the caller walks the half cycle: robot.half_cycle(command)
        if command.mode is GaitMode.TURN:
            turn_time += robot.time - before
        elif landing:
            last = (step_ctrl.name, float(along))
        n += 1
    return SegmentRun(segment, completed, start, robot.time, turn_time, n)


#: Half cycles over which :func:`landing_step` plans the approach to a corner.
LANDING_HORIZON = 4


def landing_step(remaining: float, steps: dict, own: str, horizon: int = LANDING_HORIZON) -> str | None:
    """Which gait's step to take next so that the robot stops as close to a corner as it can.

    The controller decides only at half-cycle instants (§III-B), so a robot walking one gait
    reaches a corner up to half a step early or late, depending on the gait phase it arrives in,
    and that offset becomes a cross-track error on the next line.  Mixing the walking gaits'
    steps over the last ``horizon`` half cycles lands it within a centimetre or two instead.

    Parameters
    ----------
    remaining : float
        Distance [m] still to go along the line to the corner.
    steps : dict[str, float]
        Step [m] per half cycle of each walking controller, by name.
    own : str
        The segment's controller: used while the corner is out of reach, and taken first whenever
        the best sequence contains one of its steps.

    Returns
    -------
    str or None
        The controller for the next half cycle, or ``None`` to stop here (no step sequence ends
        closer to the corner than standing still).
    """
    longest = max(steps.values())
    if remaining > horizon * longest:
        return own
    names = [own] + sorted(n for n in steps if n != own)
    best, best_first = abs(remaining), None
    # every multiset of at most `horizon` steps; the first step taken is one of its members
    def search(i: int, left: int, total: float, first: str | None) -> None:
        nonlocal best, best_first
        if i == len(names):
            err = abs(remaining - total)
            if err < best - 1e-9:
                best, best_first = err, first
            return
        for k in range(left + 1):
            search(i + 1, left - k, total + k * steps[names[i]], first if (first is not None or k == 0) else names[i])
    search(0, horizon, 0.0, None)
    return best_first


@dataclass(frozen=True)
class PlanRun:
    """The execution of a sequence of segments (a plan)."""

    segments: tuple[SegmentRun, ...]
    trajectory: Trajectory
    collided: bool
    first_contact_time: float | None

    @property
    def completed(self) -> bool:
        return all(s.completed for s in self.segments) and len(self.segments) > 0

    @property
    def success(self) -> bool:
        """Reached the end of every segment without touching an obstacle."""
        return self.completed and not self.collided

    @property
    def duration(self) -> float:
        return self.segments[-1].end_time - self.segments[0].start_time if self.segments else 0.0


def follow_segments(
    robot: Hexapod,
    segments,
    *,
    controllers: dict[str, LineController] | None = None,
    localisation_sigma: float = 0.0,
    pose_rng: np.random.Generator | None = None,
    stop_on_contact: bool = True,
    land_on_corners: bool = True,
    localisation=None,
) -> PlanRun:
    """Follow a plan: segment after segment, each with its own controller, turning in place at
    corners (the hybrid law turns whenever the heading error exceeds ``θ_max``).  Each segment
    ends half a step (``½ v tc/2``) before its end point, so that the robot turns at the corner
    on average rather than past it.

    Parameters
    ----------
    robot : Hexapod
    segments : sequence of Segment
    controllers : dict, optional
        Controllers by name; default :data:`CONTROLLERS`.
    localisation_sigma, pose_rng
        See :func:`follow_line`.
    stop_on_contact : bool
        End the run at the first touch of an obstacle (the run has failed).
    land_on_corners : bool
        Mix the walking controllers' steps over the last half cycles before a corner to stop on it
        (:func:`landing_step`) instead of within half a step of it.  On by default, in the shipped
        trials and executions alike: it takes the gait phase out of a corner.  Without it, how far
        the robot overshoots a corner depends on the distance walked to it (slow/carpet, 45°:
        P(largest e′ over the 0.5 m exit < 0.125 m) swings between 0.50 and 0.98 with the run-up,
        period one half step), which no success table indexed by clearance can price
        (``rdkbook.course.analysis.corner_overshoot``).  ``False`` is the ablation.
    localisation : callable, optional
        An estimator ``localisation(robot) → (x, y, θ)`` to follow instead of the Gaussian error of
        ``localisation_sigma`` (e.g. :class:`rdkbook.robot.localiser.LaserLocalisation`); the
        controllers see only its estimate.
    """
    return _walk(robot, follow_segments_decisions(
        robot, segments, controllers=controllers, localisation_sigma=localisation_sigma, pose_rng=pose_rng,
        stop_on_contact=stop_on_contact, land_on_corners=land_on_corners, localisation=localisation))


def follow_segments_decisions(
    robot: Hexapod,
    segments,
    *,
    controllers: dict[str, LineController] | None = None,
    localisation_sigma: float = 0.0,
    pose_rng: np.random.Generator | None = None,
    stop_on_contact: bool = True,
    land_on_corners: bool = True,
    localisation=None,
) -> Generator[GaitCommand, None, PlanRun]:
    """:func:`follow_segments` as a generator of its decisions (see :func:`follow_line_decisions`)."""
    table = CONTROLLERS if controllers is None else controllers
    for segment in segments:
        if segment.controller not in table:
            raise ValueError(f"segment controller {segment.controller!r} is not one of {', '.join(table)}")
    if localisation_sigma > 0 and not isinstance(pose_rng, np.random.Generator):
        raise ValueError("localisation_sigma > 0 needs a numpy.random.Generator as pose_rng")
    if localisation is not None and localisation_sigma > 0:
        raise ValueError("give localisation_sigma or a localisation estimator, not both")
    estimator = localisation if localisation is not None else (
        Localisation(localisation_sigma, pose_rng) if localisation_sigma > 0 else None)
    runs = []
    walking = tuple({c.name: c for c in table.values()}.values())
    for i, segment in enumerate(segments):
        ctrl = table[segment.controller]
        half_step = 0.5 * ctrl.speed * ctrl.walk_gait.period / 2
        corner = i + 1 < len(segments) and abs(wrap_angle(segments[i + 1].heading - segment.heading)) > 1e-6
        landing = tuple(c for c in walking if c.name != ctrl.name) if corner and land_on_corners else ()
        run = yield from follow_line_decisions(robot, segment, ctrl, localisation=estimator,
                                               stop_on_contact=stop_on_contact, end_tolerance=half_step,
                                               landing=landing)
        runs.append(run)
        if not run.completed:
            break
    contact = robot.contacts[0].time if robot.contacts else None
    return PlanRun(tuple(runs), robot.trajectory(), robot.collided, contact)
