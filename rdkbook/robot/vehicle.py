"""The simulated RDK: a planar (top-down) pymunk hexapod whose legs push the body (paper §II, §III-A).

The body is one rigid pymunk body with the RDK's size and mass.  Six legs sit at their hips in two
tripods and turn on the Buehler clock of :mod:`rdkbook.robot.gait`.  A leg in **stance** drives the body
through a ground-contact force at its hip: the foot moves backwards relative to the hip at the
horizontal foot speed ``s = ℓ φ̇ cos φ`` (leg length ``ℓ``), so the hip slips over the ground at
``u − s`` fore-aft and ``w`` sideways; the ground answers with a viscous-Coulomb slip force

    F = −traction · (c_long (u − s), c_lat w),   capped at  traction · μ · N   (N = m g / n_stance),

A leg in flight exerts nothing.  The body also meets rolling resistance (leg compliance, energy
lost in the ground), larger on rough terrain.  Speed, turning rate and slip all *emerge* from these
forces; the body's velocity is never set.  Skid-steer turning is poor because the stance feet must
slide sideways to let the body yaw: the lateral contact force eats most of the ideal turning rate,
as the paper's measured η (Table I) shows.

Noise (paper §II, ``v(κ, ρ, u)``): every footfall knocks the foot into a random slide on uneven
ground — a slip velocity held for that stance, delivered to the body through the contact force
as an impulse at the foot's hip.  Its two components have standard deviation
``terrain.noise × s²`` (foot speed ``s`` in m/s): it depends on the terrain under that foot, grows
with foot speed, and vanishes when the legs are still.

Obstacles are static pymunk shapes; the first touch of the robot's footprint is recorded through
pymunk 7's ``Space.on_collision``.  Every :class:`Hexapod` builds its own fresh ``Space``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .gait import LEFT_LEGS, GaitCommand, half_cycle_schedule
from .terrain import CARPET, Terrain, TerrainMap

__all__ = ["VehicleParams", "RDK", "Obstacle", "Contact", "Trajectory", "Hexapod"]

GRAVITY = 9.81
ROBOT_COLLISION_TYPE = 1
OBSTACLE_COLLISION_TYPE = 2
#: Fore-aft slips are smaller than sideways ones (the legs are stiff along their plane).
LONGITUDINAL_SLIP_FRACTION = 0.3
#: Footfall-to-footfall correlation of the shared sideways ground drift (≈ 10 footfalls).
DRIFT_CORRELATION = 0.9


@dataclass(frozen=True)
class VehicleParams:
    """Geometry, inertia and ground-contact constants of the simulated RDK.

    Parameters
    ----------
    body_length, body_width : float
        The rigid body [m]; the RDK's body is 35 cm long (paper §V-A).
    footprint_length, footprint_width : float
        Outline including the legs, 0.50 × 0.40 m (paper §V-B); the collision shape.
    mass : float
        Total mass [kg].
    leg_length : float
        Hip-to-foot distance ``ℓ`` [m].
    hip_x : tuple of float
        Fore-aft hip positions of the front, middle and rear legs [m, body frame].
    hip_y : float
        Lateral hip offset of every leg [m]; left legs at ``+hip_y``.
    stiffness_long, stiffness_lateral : float
        Viscous slip coefficients ``c_long``, ``c_lat`` per stance leg [N per m/s].
    lean_exponent : float
        The lateral coefficient of a leg leaning at ``φ`` is ``c_lat cos(φ)**lean_exponent``: a
        compliant C-leg holds sideways best under its hip.
    friction : float
        Coulomb coefficient ``μ`` capping each stance leg's force at ``μ N``.
    rolling_resistance : float
        Linear rolling resistance of the body on carpet [N per m/s].
    yaw_resistance : float
        Rotational resistance on carpet [N·m per rad/s].
    dt : float
        Physics step [s]; must divide every gait's half period.
    log_interval : float
        Interval of the logged ground-truth pose [s] (the paper's motion capture).
    """

    body_length: float = 0.35
    body_width: float = 0.20
    footprint_length: float = 0.50
    footprint_width: float = 0.40
    mass: float = 4.0
    leg_length: float = 0.14
    hip_x: tuple[float, float, float] = (0.11, 0.0, -0.11)
    hip_y: float = 0.17
    stiffness_long: float = 40.0
    stiffness_lateral: float = 340.0
    lean_exponent: float = 6.0
    friction: float = 0.8
    rolling_resistance: float = 6.0
    yaw_resistance: float = 0.1
    dt: float = 0.005
    log_interval: float = 0.02

    def __post_init__(self) -> None:
        positive = (
            "body_length", "body_width", "footprint_length", "footprint_width", "mass",
            "leg_length", "hip_y", "stiffness_long", "stiffness_lateral", "friction", "dt",
            "log_interval",
        )
        for attr in positive:
            value = getattr(self, attr)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"VehicleParams.{attr}={value!r} must be a positive finite number")
        for attr in ("rolling_resistance", "yaw_resistance"):
            value = getattr(self, attr)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"VehicleParams.{attr}={value!r} must be ≥ 0")
        if len(self.hip_x) != 3:
            raise ValueError(f"hip_x={self.hip_x!r} must give front, middle and rear positions")
        reach = max(abs(h) for h in self.hip_x) + self.leg_length
        if reach > self.footprint_length / 2 + 1e-9:
            raise ValueError(
                f"legs reach {reach:.3f} m from the centre, beyond half the footprint length "
                f"{self.footprint_length / 2:.3f} m"
            )
        if self.hip_y > self.footprint_width / 2:
            raise ValueError(f"hip_y={self.hip_y} m lies outside the footprint width {self.footprint_width} m")
        steps = self.log_interval / self.dt
        if abs(steps - round(steps)) > 1e-9:
            raise ValueError(f"log_interval={self.log_interval} s must be a whole number of steps dt={self.dt} s")

    @property
    def moment(self) -> float:
        """Yaw moment of inertia [kg m²]: the body box plus the legs (a box over the footprint)."""
        import pymunk  # here, not at the top: the planner reads the RDK's sizes without the simulator

        body = pymunk.moment_for_box(0.8 * self.mass, (self.body_length, self.body_width))
        legs = pymunk.moment_for_box(0.2 * self.mass, (self.footprint_length, self.footprint_width))
        return body + legs

    def hips(self) -> tuple[tuple[float, float], ...]:
        """Hip positions in :data:`rdkbook.robot.gait.LEG_NAMES` order, body frame (x forward, y left)."""
        front, middle, rear = self.hip_x
        xs = (front, middle, rear, front, middle, rear)
        return tuple((x, self.hip_y if left else -self.hip_y) for x, left in zip(xs, LEFT_LEGS))


#: The calibrated RDK (see :mod:`rdkbook.robot.calibration` for how the constants were found).
RDK = VehicleParams()


@dataclass(frozen=True)
class Obstacle:
    """A static convex polygon obstacle, vertices in world coordinates [m]."""

    vertices: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        verts = tuple((float(x), float(y)) for x, y in self.vertices)
        if len(verts) < 3:
            raise ValueError(f"an obstacle needs at least 3 vertices, got {len(verts)}")
        object.__setattr__(self, "vertices", verts)

    @classmethod
    def box(cls, x0: float, y0: float, x1: float, y1: float) -> "Obstacle":
        """An axis-aligned rectangle from ``(x0, y0)`` to ``(x1, y1)``."""
        if not (x1 > x0 and y1 > y0):
            raise ValueError(f"box corners ({x0}, {y0}) .. ({x1}, {y1}) must satisfy x0 < x1, y0 < y1")
        return cls(((x0, y0), (x1, y0), (x1, y1), (x0, y1)))


@dataclass(frozen=True)
class Contact:
    """A recorded touch of an obstacle: simulation time and robot pose."""

    time: float
    x: float
    y: float
    theta: float


@dataclass(frozen=True)
class Trajectory:
    """Logged ground-truth poses (arrays of equal length)."""

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray

    def as_array(self) -> np.ndarray:
        """``(n, 4)`` array of ``t, x, y, θ``."""
        return np.column_stack([self.t, self.x, self.y, self.theta])


@dataclass
class _LegState:
    terrain: list[Terrain] = field(default_factory=lambda: [CARPET] * 6)
    slip: list[tuple[float, float]] = field(default_factory=lambda: [(0.0, 0.0)] * 6)


class Hexapod:
    """One simulated run of the RDK in its own fresh pymunk ``Space``.

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of every random draw (footfall noise).
    params : VehicleParams
        The robot; defaults to the calibrated :data:`RDK`.
    terrain : TerrainMap or Terrain
        Ground under the feet; a single :class:`~rdkbook.robot.terrain.Terrain` means uniform ground.
    obstacles : sequence of Obstacle
        Static obstacles; touching one is recorded in :attr:`contacts`.
    start : (x, y, θ)
        Initial pose [m, m, rad]; the robot starts at rest with tripod A at mid-stance.
    noise : bool
        Switch the footfall noise off for noiseless experiments.

    Examples
    --------
    >>> from rdkbook.robot.gait import GaitCommand, SLOW
    >>> from rdkbook.seeding import generator
    >>> robot = Hexapod(generator("notebook", "vehicle docstring", 0))
    >>> for _ in range(8):
    ...     robot.half_cycle(GaitCommand(SLOW))
    >>> round(robot.time, 3)
    2.0
    """

    def __init__(
        self,
        rng: np.random.Generator,
        params: VehicleParams = RDK,
        terrain: TerrainMap | Terrain = CARPET,
        obstacles=(),
        start=(0.0, 0.0, 0.0),
        noise: bool = True,
    ) -> None:
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        start = tuple(float(v) for v in start)
        if len(start) != 3 or not all(math.isfinite(v) for v in start):
            raise ValueError(f"start={start!r} must be a finite pose (x, y, θ)")
        self.rng = rng
        self.params = params
        self.terrain = terrain if isinstance(terrain, TerrainMap) else TerrainMap.uniform(terrain)
        self.noise = bool(noise)
        import pymunk

        self.space = pymunk.Space()
        self.space.gravity = (0.0, 0.0)
        self.body = pymunk.Body(params.mass, params.moment)
        self.body.position = (start[0], start[1])
        self.body.angle = start[2]
        hl, hw = params.footprint_length / 2, params.footprint_width / 2
        shape = pymunk.Poly(self.body, [(-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw)])
        shape.collision_type = ROBOT_COLLISION_TYPE
        shape.friction = 0.5
        self.space.add(self.body, shape)
        self.obstacles = tuple(obstacles)
        for obstacle in self.obstacles:
            poly = pymunk.Poly(self.space.static_body, list(obstacle.vertices))
            poly.collision_type = OBSTACLE_COLLISION_TYPE
            poly.friction = 0.5
            self.space.add(poly)
        self.contacts: list[Contact] = []
        self.space.on_collision(ROBOT_COLLISION_TYPE, OBSTACLE_COLLISION_TYPE, begin=self._on_contact)
        self.time = 0.0
        self.phase = 0.0  # tripod A's clock phase: 0 = mid-stance, ½ = mid-flight
        self._hips = params.hips()
        self._legs = _LegState([self.terrain.at(*self._world(h)) for h in self._hips])
        self._log_every = int(round(params.log_interval / params.dt))
        self._step_count = 0
        self._drift = 0.0  # shared sideways ground drift, unit variance AR(1) over footfalls
        self._log: list[tuple[float, float, float, float]] = [(0.0, *start)]

    # ------------------------------------------------------------------ state
    @property
    def pose(self) -> tuple[float, float, float]:
        """Ground-truth pose ``(x, y, θ)`` [m, m, rad]."""
        p = self.body.position
        return (p.x, p.y, self.body.angle)

    @property
    def velocity_body(self) -> tuple[float, float, float]:
        """Body-frame velocity ``(forward, left, yaw rate)`` [m/s, m/s, rad/s]."""
        v = self.body.velocity
        c, s = math.cos(self.body.angle), math.sin(self.body.angle)
        return (c * v.x + s * v.y, -s * v.x + c * v.y, self.body.angular_velocity)

    @property
    def collided(self) -> bool:
        """True once the robot has touched an obstacle."""
        return bool(self.contacts)

    def trajectory(self) -> Trajectory:
        """The logged poses so far (every ``params.log_interval`` seconds)."""
        arr = np.asarray(self._log, dtype=float)
        return Trajectory(arr[:, 0].copy(), arr[:, 1].copy(), arr[:, 2].copy(), arr[:, 3].copy())

    def poses_since(self, time: float) -> list[tuple[float, float, float, float]]:
        """The logged ``(t, x, y, θ)`` with ``t > time``, oldest first (no copy of the whole log)."""
        i = len(self._log)
        while i > 0 and self._log[i - 1][0] > time + 1e-12:
            i -= 1
        return self._log[i:]

    def _world(self, point_body: tuple[float, float]) -> tuple[float, float]:
        x, y, th = self.pose
        c, s = math.cos(th), math.sin(th)
        return (x + c * point_body[0] - s * point_body[1], y + s * point_body[0] + c * point_body[1])

    def _on_contact(self, arbiter, space, data) -> None:
        x, y, th = self.pose
        self.contacts.append(Contact(self.time, x, y, th))

    # ------------------------------------------------------------------ dynamics
    def half_cycle(self, command: GaitCommand) -> None:
        """Advance the simulation by one half gait cycle under ``command``.

        The paper lets a controller switch gait or ``Δts`` only at the half-cycle instants
        (§III-B); this method is the only way to drive the legs, so that rule always holds.
        """
        p = self.params
        schedule = half_cycle_schedule(command, self.phase, p.dt)
        body = self.body
        hips = self._hips
        leg_terrain = self._legs.terrain
        foot_slip = self._legs.slip
        r = p.leg_length
        c_long, c_lat = p.stiffness_long, p.stiffness_lateral
        weight = p.mass * GRAVITY
        dt = p.dt
        cos_angle = np.cos(schedule.angle)
        sin_angle = np.sin(schedule.angle)
        foot_speed = r * schedule.rate * cos_angle  # horizontal foot speed relative to the hip
        lateral_grip = cos_angle**p.lean_exponent  # a leaning compliant leg holds less sideways
        stance_rows = [np.flatnonzero(row).tolist() for row in schedule.stance]
        touch_rows = np.flatnonzero(schedule.touchdown.any(axis=1)).tolist()
        touch_set = set(touch_rows)
        for k, stance_legs in enumerate(stance_rows):
            theta = body.angle
            c, s = math.cos(theta), math.sin(theta)
            if k in touch_set:
                for leg in np.flatnonzero(schedule.touchdown[k]).tolist():
                    self._touchdown(leg, foot_speed[k, leg], r * sin_angle[k, leg], c, s)
            vel = body.velocity
            omega = body.angular_velocity
            u = c * vel.x + s * vel.y
            w = -s * vel.x + c * vel.y
            fx = fy = torque = 0.0
            resistance = 0.0
            n_stance = len(stance_legs)
            if n_stance:
                load = 3.0 / n_stance  # normal load per leg relative to a tripod's share
                cap0 = p.friction * weight / n_stance
                k_long, k_lat = load * c_long, load * c_lat
                speeds = foot_speed[k]
                for leg in stance_legs:
                    hx, hy = hips[leg]
                    ground = leg_terrain[leg]
                    traction = ground.traction
                    slip_long, slip_lat = foot_slip[leg]
                    f_long = -traction * k_long * (u - omega * hy - speeds[leg] - slip_long)
                    grip = lateral_grip[k, leg]
                    f_lat = -traction * k_lat * grip * (w + omega * hx - slip_lat)
                    cap = traction * cap0
                    mag = math.hypot(f_long, f_lat)
                    if mag > cap:
                        f_long *= cap / mag
                        f_lat *= cap / mag
                    fx += f_long
                    fy += f_lat
                    torque += hx * f_lat - hy * f_long
                    resistance += ground.resistance
                resistance /= n_stance
            else:
                resistance = leg_terrain[0].resistance
            fx -= resistance * p.rolling_resistance * u
            fy -= resistance * p.rolling_resistance * w
            torque -= resistance * p.yaw_resistance * omega
            body.force = (c * fx - s * fy, s * fx + c * fy)
            body.torque = torque
            self._advance()
        self.phase = schedule.end_phase
        # keep the clock exact: half periods are whole numbers of steps
        self.time = round(self.time / dt) * dt

    def stand(self, duration: float) -> None:
        """Stand still for ``duration`` seconds: all six legs down and not turning.

        The feet command no motion, so the ground only resists sliding and no footfall noise is
        applied (``v(κ, ρ, 0) = 0``): a robot at rest stays at rest.
        """
        p = self.params
        steps = int(round(duration / p.dt))
        if steps < 0 or abs(steps * p.dt - duration) > 1e-9:
            raise ValueError(f"duration={duration} s must be a non-negative whole number of steps dt={p.dt} s")
        body = self.body
        load = 3.0 / 6.0
        for _ in range(steps):
            theta = body.angle
            c, s = math.cos(theta), math.sin(theta)
            vel = body.velocity
            omega = body.angular_velocity
            u = c * vel.x + s * vel.y
            w = -s * vel.x + c * vel.y
            fx = fy = torque = 0.0
            for (hx, hy), ground in zip(self._hips, self._legs.terrain):
                f_long = -ground.traction * load * p.stiffness_long * (u - omega * hy)
                f_lat = -ground.traction * load * p.stiffness_lateral * (w + omega * hx)
                fx += f_long
                fy += f_lat
                torque += hx * f_lat - hy * f_long
            body.force = (c * fx - s * fy, s * fx + c * fy)
            body.torque = torque
            self._advance()

    def _advance(self) -> None:
        """One physics step and the pose log."""
        self.space.step(self.params.dt)
        self.time += self.params.dt
        self._step_count += 1
        if self._step_count % self._log_every == 0:
            pos = self.body.position
            self._log.append((self.time, pos.x, pos.y, self.body.angle))

    def _touchdown(self, leg: int, speed: float, reach: float, c: float, s: float) -> None:
        """A foot lands: look up its terrain and draw its footfall perturbation (paper §II noise).

        The foot lands on uneven ground and is knocked into a random slide: for the whole of
        this stance its contact force acts as if the ground moved under it at ``(ε_long, ε_lat)``,
        each ``~ N(0, (noise · s²)²)`` for a foot speed ``s`` in m/s: footfalls hit harder the
        faster the leg swings (impact energy grows with ``s²``), and a still leg does nothing.  The impulse this delivers through the contact, at the
        foot's hip, perturbs both the body's velocity and its heading.
        """
        hx, hy = self._hips[leg]
        pos = self.body.position
        foot = (pos.x + c * (hx + reach) - s * hy, pos.y + s * (hx + reach) + c * hy)
        ground = self.terrain.at(*foot)
        self._legs.terrain[leg] = ground
        scale = speed * speed if self.noise else 0.0
        if scale == 0.0 or (ground.noise == 0.0 and ground.drift == 0.0):
            self._legs.slip[leg] = (0.0, 0.0)
            return
        z_long, z_lat, z_drift = self.rng.standard_normal(3)
        a = DRIFT_CORRELATION
        self._drift = a * self._drift + math.sqrt(1.0 - a * a) * z_drift
        e_long = LONGITUDINAL_SLIP_FRACTION * ground.noise * scale * z_long
        e_lat = ground.noise * scale * z_lat + ground.drift * scale * self._drift
        self._legs.slip[leg] = (float(e_long), float(e_lat))
