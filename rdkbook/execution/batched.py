"""Many executions of a plan at once: a batch of simulated RDKs in one pymunk ``Space`` (§V-D, Fig. 9).

The one-robot rollout (:func:`rdkbook.execution.execute.execute_segments`) builds a fresh
:class:`rdkbook.robot.vehicle.Hexapod` and its own ``Space`` for every run, and computes the six legs'
contact forces one robot at a time in Python.  Here ``B`` robots share one ``Space`` with the map's
obstacles: every robot's shape is in one collision group, so that robots hit the obstacles and pass
through each other, and the legs' forces of every robot are computed together, step by step, by
compiled kernels (:mod:`rdkbook.execution._batch_kernels`, numba: a batch's numpy calls on its small
arrays cost more than the physics), every body's state read and its force written with one
``pymunk.batch`` call each.  Each robot keeps everything that is its own in the one-robot rollout:

- its random generators, the ``execution`` stream of ``(stream, seed, run)`` (:mod:`rdkbook.seeding`),
  drawn in the same order (footfall noise from the dynamics generator, the laser localisation's
  error from the pose generator);
- its decisions: the same controller code (:func:`rdkbook.robot.controller.follow_segments_decisions`),
  each robot taking its next half cycle when its last one ends (robots walk different gaits, so
  their half cycles end at different steps);
- its clock, phase, leg terrains, foot slips and ground drift.

Every force is the one-robot formula with the same floating-point operations in the same order
(the sums over the legs one leg at a time, a saturated leg's ``hypot`` from :func:`math.hypot`; the
angles' cosines and sines from numpy, as the one-robot rollout's), and
pymunk integrates each body on its own, so a run's poses equal the one-robot rollout's
(``tests/execution/test_batched.py`` checks them run for run).  A robot leaves the space when its
run ends.
"""

from __future__ import annotations

import math

import numpy as np

from ..planning.maps import Map
from ..robot.controller import LOCALISATION_SIGMA, follow_segments_decisions
from ..robot.gait import LEFT_LEGS, TRIPOD_A, TWO_PI, GaitCommand, HalfCycleSchedule
from ..seeding import spawn
from ..robot.vehicle import (
    DRIFT_CORRELATION,
    GRAVITY,
    LONGITUDINAL_SLIP_FRACTION,
    OBSTACLE_COLLISION_TYPE,
    RDK,
    ROBOT_COLLISION_TYPE,
    Contact,
    Trajectory,
    VehicleParams,
)

__all__ = ["BatchRobot", "rollouts", "half_cycle_rows", "BATCH_KERNELS", "warm_up_batch"]

#: The module of the batched engine's compiled step.
BATCH_KERNELS = "rdkbook.execution._batch_kernels"

def _batch_fields(batch) -> tuple:
    """What a step reads of every body with ``pymunk.batch`` (angle, velocity, spin: 4 floats per body)
    and writes into it (force, torque: 3 floats), checked against pymunk's layout of them."""
    f = batch.BodyFields
    read, write = f.ANGLE | f.VELOCITY | f.ANGULAR_VELOCITY, f.FORCE | f.TORQUE
    layout_read, layout_write = batch.get_body_layout(read), batch.get_body_layout(write)
    if ([layout_read[k] for k in (f.ANGLE, f.VELOCITY, f.ANGULAR_VELOCITY)] != [(0, 1), (1, 2), (3, 1)]
            or [layout_write[k] for k in (f.FORCE, f.TORQUE)] != [(0, 2), (2, 1)]):
        raise RuntimeError(f"pymunk.batch lays bodies out otherwise: {layout_read.fields}, {layout_write.fields}")
    return read, write


#: The collision group of every robot of a batch: pymunk never collides shapes of one group.
ROBOT_GROUP = 1
#: The rows of a half cycle's schedule a batch keeps per step and leg: foot speed ``ℓ φ̇ cos φ``, lateral
#: grip ``cos φ ** lean_exponent``, reach ``ℓ sin φ``, stance and touchdown (as 0/1).
ROWS = ("foot_speed", "grip", "reach", "stance", "touchdown")
FOOT_SPEED, GRIP, REACH, STANCE, TOUCHDOWN = range(len(ROWS))


class BatchRobot:
    """One robot of a batch, as its controller sees it: pose, clock, contacts and logged poses (the
    :class:`rdkbook.robot.vehicle.Hexapod` attributes :func:`follow_segments_decisions` reads)."""

    def __init__(self, body, rng: np.random.Generator, start, clock: np.ndarray, index: int, log: bool) -> None:
        self.body = body
        self.rng = rng
        self.phase = 0.0
        self.contacts: list[Contact] = []
        self.drift = 0.0
        self._clock = clock
        self._index = index
        self._log = [(0.0, *start)] if log else None
        self.start = tuple(start)

    @property
    def time(self) -> float:
        """Simulation time [s]."""
        return float(self._clock[self._index])

    @property
    def pose(self) -> tuple[float, float, float]:
        p = self.body.position
        return (p.x, p.y, self.body.angle)

    @property
    def collided(self) -> bool:
        return bool(self.contacts)

    def trajectory(self) -> Trajectory:
        arr = np.asarray(self._log if self._log is not None else [(0.0, *self.start)], dtype=float)
        return Trajectory(arr[:, 0].copy(), arr[:, 1].copy(), arr[:, 2].copy(), arr[:, 3].copy())


def rollouts(
    segments,
    world: Map,
    start,
    runs,
    *,
    seed: int = 0,
    stream: str = "",
    localisation_sigma: float = LOCALISATION_SIGMA,
    keep_trajectory: bool = False,
    controllers=None,
    params: VehicleParams = RDK,
) -> list[tuple]:
    """Execute ``segments`` once for each run number in ``runs``, all robots in one ``Space``.

    Returns, for each run in order, the fields of :class:`rdkbook.execution.execute.Execution`
    (``run, success, collided, completed, time, lines_completed, end_pose, trajectory``):
    :func:`rdkbook.execution.execute.execute_batch` makes them Executions, the same as
    ``[execute_segments(segments, world, start, seed=seed, run=r, stream=stream, …) for r in runs]``.
    """
    import pymunk

    if not segments:
        raise ValueError("no segments to execute")
    if not (math.isfinite(localisation_sigma) and localisation_sigma >= 0):
        raise ValueError(f"localisation_sigma={localisation_sigma!r} m must be ≥ 0")
    runs = [int(r) for r in runs]
    start = tuple(float(v) for v in start)
    if len(start) != 3 or not all(math.isfinite(v) for v in start):
        raise ValueError(f"start={start!r} must be a finite pose (x, y, θ)")
    terrain = world.terrain_map()
    p = params
    dt = p.dt
    space = pymunk.Space()
    space.gravity = (0.0, 0.0)
    for obstacle in world.obstacles():
        poly = pymunk.Poly(space.static_body, list(obstacle.vertices))
        poly.collision_type = OBSTACLE_COLLISION_TYPE
        poly.friction = 0.5
        space.add(poly)
    hl, hw = p.footprint_length / 2, p.footprint_width / 2
    moment = p.moment
    hips = p.hips()
    hx = np.array([h[0] for h in hips])
    hy = np.array([h[1] for h in hips])
    n = len(runs)
    robots: list[BatchRobot] = []
    clock = np.zeros(n)
    step_count = np.zeros(n, dtype=np.int64)
    shapes = []
    decisions = []
    robot_of_shape: dict = {}
    # every leg's ground and slip, by robot: traction, resistance, fore-aft and sideways slip
    legs = np.zeros((n, 4, 6))
    traction, resistance, slip_long, slip_lat = (legs[:, q] for q in range(4))
    for i, run in enumerate(runs):
        dynamics, pose = spawn("execution", stream, seed, run, n=2)  # execute_segments' two streams
        body = pymunk.Body(p.mass, moment)
        body.position = (start[0], start[1])
        body.angle = start[2]
        shape = pymunk.Poly(body, [(-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw)])
        shape.collision_type = ROBOT_COLLISION_TYPE
        shape.friction = 0.5
        shape.filter = pymunk.ShapeFilter(group=ROBOT_GROUP)
        space.add(body, shape)
        robot = BatchRobot(body, dynamics, start, clock, i, keep_trajectory)
        robots.append(robot)
        shapes.append(shape)
        robot_of_shape[shape] = robot
        c, s = math.cos(start[2]), math.sin(start[2])
        for leg, (x, y) in enumerate(hips):
            ground = terrain.at(start[0] + c * x - s * y, start[1] + s * x + c * y)
            traction[i, leg], resistance[i, leg] = ground.traction, ground.resistance
        decisions.append(follow_segments_decisions(robot, segments, controllers=controllers,
                                                   localisation_sigma=localisation_sigma, pose_rng=pose,
                                                   stop_on_contact=True))

    def on_contact(arbiter, space, data) -> None:
        robot = robot_of_shape.get(arbiter.shapes[0]) or robot_of_shape.get(arbiter.shapes[1])
        x, y, th = robot.pose
        robot.contacts.append(Contact(robot.time, x, y, th))

    space.on_collision(ROBOT_COLLISION_TYPE, OBSTACLE_COLLISION_TYPE, begin=on_contact)

    # each robot's current half cycle: its schedule's rows (padded to the longest half cycle so
    # far), and how far it has got
    rows_of = np.zeros((n, 0, len(ROWS), 6))  # each robot's half cycle, padded to the longest so far
    end_phase = [0.0] * n
    step = np.zeros(n, dtype=np.int64)
    length = np.zeros(n, dtype=np.int64)
    results: list = [None] * n
    r = p.leg_length
    weight = p.mass * GRAVITY
    log_every = int(round(p.log_interval / dt))
    schedules: dict = {}  # (command, phase) → its rows: a half cycle is a pure function of them

    def begin(i: int, command) -> None:
        nonlocal rows_of
        key = (command, robots[i].phase)
        found = schedules.get(key)
        if found is None:
            schedule = half_cycle_rows(command, robots[i].phase, dt)
            cos_angle = np.cos(schedule.angle)  # as Hexapod.half_cycle computes them, whole rows at once
            sin_angle = np.sin(schedule.angle)
            rows = np.stack([r * schedule.rate * cos_angle, cos_angle**p.lean_exponent, r * sin_angle,
                             schedule.stance, schedule.touchdown], axis=1)  # in ROWS order
            found = schedules[key] = (rows, schedule.end_phase)
        rows, end_phase[i] = found
        k = len(rows)
        if rows_of.shape[1] < k:
            grown = np.zeros((n, k, len(ROWS), 6))
            grown[:, :rows_of.shape[1]] = rows_of
            rows_of = grown
        rows_of[i, :k] = rows
        step[i] = 0
        length[i] = k

    def advance(i: int) -> bool:
        """The next decision of robot ``i``; False when its run has ended."""
        try:
            begin(i, next(decisions[i]))
            return True
        except StopIteration as stop:
            results[i] = stop.value
            space.remove(robots[i].body, shapes[i])
            return False

    from pymunk import batch

    from ._batch_kernels import body_forces, landings, leg_forces, tick

    # every body's angle, velocity and spin read, and its force and torque written, in one call each
    # (pymunk.batch), in the space's own order of its bodies: the robots, then the static body
    read, write = _batch_fields(batch)
    state, push = batch.Buffer(), batch.Buffer()
    friction_weight = p.friction * weight
    f_long, f_lat, cap = np.zeros((n, 6)), np.zeros((n, 6)), np.zeros((n, 6))
    forces = np.zeros((n + 1, 3))  # force x, y and torque of each robot, then the static body's (none)
    push.set_float_buf(forces)
    near = np.zeros((n, 6), dtype=bool)
    ended_buffer, landing_buffer = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
    robot_of_body = {robot.body.id: i for i, robot in enumerate(robots)}

    def in_space_order() -> list[int]:
        """The robots still in the space, in the order pymunk's batch calls visit their bodies."""
        ids = batch.Buffer()
        batch.get_space_bodies(space, batch.BodyFields.BODY_ID, ids)
        order = memoryview(ids.int_buf()).cast("P").tolist()
        if order[-1:] != [space.static_body.id] or not all(b in robot_of_body for b in order[:-1]):
            raise RuntimeError("pymunk's batch calls visit other bodies than the batch's robots and the static body")
        return [robot_of_body[b] for b in order[:-1]]

    for i in range(n):
        advance(i)  # each robot's first half cycle (or its run's end)
    active = in_space_order()
    idx = np.asarray(active, dtype=np.int64)
    while active:
        m = len(active)
        state.clear()
        batch.get_space_bodies(space, read, state)
        record = np.frombuffer(state.float_buf(), dtype=float).reshape(-1, 4)  # angle, velocity x, y, spin
        theta = record[:m, 0].copy()
        c = np.cos(theta)
        s = np.sin(theta)
        for j in landing_buffer[:landings(idx, step, rows_of, landing_buffer)].tolist():  # footfalls: terrain, noise
            i = active[j]
            now = rows_of[i, step[i]]
            _touchdown(robots[i], np.flatnonzero(now[TOUCHDOWN] > 0.5), now[FOOT_SPEED], now[REACH], float(c[j]),
                       float(s[j]), hx, hy, terrain, traction[i], resistance[i], slip_long[i], slip_lat[i])
        # every leg of every robot, with Hexapod.half_cycle's operations in its order (compiled)
        if leg_forces(idx, step, rows_of, legs, c, s, record, hx, hy, p.stiffness_long, p.stiffness_lateral,
                      friction_weight, f_long, f_lat, cap, near):
            # a saturated leg: capped with the one-robot rollout's math.hypot (numpy's and C's differ
            # from it in the last bit now and then), on the legs within a hair of the cap
            at = np.nonzero(near[:m])
            a, b, limit = f_long[at], f_lat[at], cap[at]
            exact = np.array(list(map(math.hypot, a.tolist(), b.tolist())))
            over = exact > limit
            f_long[at] = np.where(over, a * (limit / exact), a)
            f_lat[at] = np.where(over, b * (limit / exact), b)
        body_forces(idx, step, rows_of, legs, c, s, record, hx, hy, f_long, f_lat, p.rolling_resistance,
                    p.yaw_resistance, forces)
        forces[m] = 0.0  # the static body's
        batch.set_space_bodies(space, write, push)
        space.step(dt)
        ended = ended_buffer[:tick(idx, clock, step_count, step, length, dt, ended_buffer)].tolist()
        if keep_trajectory:
            for i in idx[step_count[idx] % log_every == 0].tolist():
                pos = robots[i].body.position
                robots[i]._log.append((float(clock[i]), pos.x, pos.y, robots[i].body.angle))
        if ended:  # those half cycles end: their next decisions
            for i in ended:
                robots[i].phase = end_phase[i]
                clock[i] = round(float(clock[i]) / dt) * dt
            over = {i for i in ended if not advance(i)}
            if over:
                active = in_space_order()
                idx = np.asarray(active, dtype=np.int64)
    out = []
    for i, run in enumerate(runs):
        robot, result = robots[i], results[i]
        x, y, theta = robot.pose
        out.append((run, result.success, result.collided, result.completed, robot.time,
                    sum(seg.completed for seg in result.segments), (float(x), float(y), float(theta)),
                    result.trajectory if keep_trajectory else None))
    return out


def warm_up_batch(ahead: bool = True, force: bool = False) -> dict:
    """Compile the batched engine's step (:mod:`rdkbook.execution._batch_kernels`) once per install, as
    ``rdkbook warmup`` does, so that the first batched Monte Carlo after an install neither compiles
    it nor imports numba: :func:`rdkbook._jit.warm_up` with :func:`_warm_up_work` (numba's cache, then
    with ``ahead`` the ahead-of-time build, kept when it is already there for the kernels' source and
    these library versions unless ``force``).  Returns what :func:`rdkbook._jit.warm_up` returns."""
    from .. import _jit

    return _jit.warm_up(BATCH_KERNELS, "rdkbook.execution.batched:_warm_up_work", ahead=ahead, force=force)


def _warm_up_work() -> None:
    """Call every kernel of the batched step with the argument types a batch gives them: two robots
    along a line and a turn onto another in a small room."""
    from ..planning.maps import map_from_boxes
    from ..robot.controller import Segment

    room = map_from_boxes(2.0, 1.2, 0.05, ("carpet",), name="warm-up")
    lines = (Segment((0.4, 0.5), (0.9, 0.5), "fast"), Segment((0.9, 0.5), (1.3, 0.8), "slow"))
    rollouts(lines, room, (0.4, 0.5, 0.0), (0, 1), stream="warm-up")


def half_cycle_rows(command: GaitCommand, start_phase: float, dt: float) -> HalfCycleSchedule:
    """:func:`rdkbook.robot.gait.half_cycle_schedule` with the six legs at once: the same arrays to
    the bit (every operation of :func:`~rdkbook.robot.gait.leg_angle`, :func:`~rdkbook.robot.gait.leg_rate`
    and :func:`~rdkbook.robot.gait.in_stance` is elementwise, here on a column per leg; checked in
    ``tests/execution/test_batched.py``), five times fewer numpy calls.  The gait is assumed valid
    (``half_cycle_schedule`` checks it)."""
    gait = command.gait
    n_steps = int(round(gait.period / 2.0 / dt))
    ts_left, ts_right = command.side_stance_times
    ts = np.array([ts_left if left else ts_right for left in LEFT_LEGS])
    d = np.array(command.leg_directions(), dtype=float)
    offset = np.array([0.0 if a else 0.5 for a in TRIPOD_A])
    middle = start_phase + 0.5 * (np.arange(-1, n_steps) + 0.5) / n_steps
    phase = middle[:, None] + offset  # (n_steps + 1, 6)
    centred = (phase + 0.5) % 1.0 - 0.5
    st = np.abs(centred * gait.period) <= ts / 2.0 + 1e-12
    sigma = centred[1:] * gait.period * d
    half_ts = ts / 2.0
    flight_rate = (TWO_PI - gait.stance_angle) / (gait.period - ts)
    stance_rate = gait.stance_angle / ts
    half_phi = gait.stance_angle / 2.0
    sigma = np.where(sigma >= gait.period / 2.0, sigma - gait.period, sigma)
    angle = gait.leg_offset + np.where(np.abs(sigma) <= half_ts, stance_rate * sigma,
                                       np.sign(sigma) * (half_phi + flight_rate * (np.abs(sigma) - half_ts)))
    rate = d * np.where(st[1:], gait.stance_angle / ts, (TWO_PI - gait.stance_angle) / (gait.period - ts))
    return HalfCycleSchedule(angle, rate, st[1:], st[1:] & ~st[:-1], float((start_phase + 0.5) % 1.0))


def _touchdown(robot: BatchRobot, legs, speed, reach, c, s, hx, hy, terrain, traction, resistance,
               slip_long, slip_lat) -> None:
    """Feet land: :meth:`rdkbook.robot.vehicle.Hexapod._touchdown` for each leg of ``legs``, in order."""
    pos = robot.body.position
    for leg in legs.tolist():
        x, y, d = float(hx[leg]), float(hy[leg]), float(reach[leg])
        ground = terrain.at(pos.x + c * (x + d) - s * y, pos.y + s * (x + d) + c * y)
        traction[leg], resistance[leg] = ground.traction, ground.resistance
        v = float(speed[leg])
        scale = v * v
        if scale == 0.0 or (ground.noise == 0.0 and ground.drift == 0.0):
            slip_long[leg] = slip_lat[leg] = 0.0
            continue
        z_long, z_lat, z_drift = robot.rng.standard_normal(3)
        a = DRIFT_CORRELATION
        robot.drift = a * robot.drift + math.sqrt(1.0 - a * a) * z_drift
        slip_long[leg] = float(LONGITUDINAL_SLIP_FRACTION * ground.noise * scale * z_long)
        slip_lat[leg] = float(ground.noise * scale * z_lat + ground.drift * scale * robot.drift)
