"""Measuring the simulated gaits against the paper (Table I, Fig. 3 left, Table II).

Each function runs fresh simulations of :class:`rdkbook.robot.vehicle.Hexapod` and measures what the
paper measured on the real RDK: straight-line speed ``v``, the turning gain ``η`` of
``ω ≈ η Δts`` (§III-C), the achievable (v, ω) region of Fig. 3 (left) and its smallest turning
radius, and the yaw rate and centre drift of the turn-in-place gait.

A measurement lets the robot settle for a few half cycles from rest and then averages over
``steps`` half cycles (a *step* is one tripod's stance, the paper's "about 25 steps" per point).
The speed is the mean speed along the travelled path, signed by the direction of walking.

The vehicle constants in :data:`rdkbook.robot.vehicle.RDK` and the terrain constants in
:mod:`rdkbook.robot.terrain` were chosen with these functions (a hand search over the lateral stiffness,
the lean exponent and the rolling resistance, then over each terrain's traction and resistance);
``rdkbook gaits`` re-measures everything afresh.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..seeding import generator
from .gait import FAST, SLOW, TURN_IN_PLACE, GaitCommand, GaitMode, GaitParams
from .terrain import CARPET, Terrain
from .vehicle import RDK, Hexapod, VehicleParams

__all__ = [
    "GaitMeasurement",
    "TurnInPlaceMeasurement",
    "measure_gait",
    "measure_eta",
    "measure_turn_in_place",
    "min_turn_radius",
    "sweep_gait_sets",
    "SWEEP_GAITS",
    "gaits_report",
]

SETTLE_HALF_CYCLES = 4


@dataclass(frozen=True)
class GaitMeasurement:
    """Steady motion under one gait command (one point of Fig. 3 left).

    Attributes
    ----------
    gait : str
        Base gait name.
    delta_ts : float
        ``Δts`` [s].
    direction : int
        ``+1`` forward, ``−1`` backward.
    speed : float
        Mean speed along the path [m/s], negative when walking backward.
    yaw_rate : float
        Mean ``ω`` [rad/s], positive counter-clockwise.
    """

    gait: str
    delta_ts: float
    direction: int
    speed: float
    yaw_rate: float

    @property
    def turn_radius(self) -> float:
        """``|v| / |ω|`` [m]; ``inf`` when not turning."""
        return abs(self.speed) / abs(self.yaw_rate) if self.yaw_rate != 0 else math.inf


def _settled_run(robot: Hexapod, command: GaitCommand, steps: int) -> tuple[float, float, float]:
    """Settle, then run ``steps`` half cycles; return (path length, heading change, duration)."""
    for _ in range(SETTLE_HALF_CYCLES):
        robot.half_cycle(command)
    t0 = robot.time
    theta0 = robot.pose[2]
    for _ in range(steps):
        robot.half_cycle(command)
    traj = robot.trajectory()
    keep = traj.t >= t0 - 1e-9
    path = float(np.hypot(np.diff(traj.x[keep]), np.diff(traj.y[keep])).sum())
    return path, robot.pose[2] - theta0, robot.time - t0


def measure_gait(
    gait: GaitParams,
    delta_ts: float = 0.0,
    *,
    direction: int = 1,
    terrain: Terrain = CARPET,
    steps: int = 25,
    seed: int = 0,
    runs: int = 1,
    params: VehicleParams = RDK,
    noise: bool = True,
) -> GaitMeasurement:
    """Walk with a fixed ``(gait, Δts)`` and measure the steady speed and yaw rate.

    Parameters
    ----------
    gait : GaitParams
        Base gait (Table I or a sweep set).
    delta_ts : float
        Turning parameter ``Δts`` [s] (§III-B); positive turns left.
    direction : int
        ``+1`` forward, ``−1`` backward.
    terrain : Terrain
        Uniform ground.
    steps : int
        Half cycles measured after settling.
    seed : int
        Base seed: run ``i`` draws from the ``gait measurement`` stream of ``(seed, gait, Δts,
        direction, terrain, steps, i)`` (:mod:`rdkbook.seeding`), so that every measurement has
        noise of its own.
    runs : int
        Independent runs averaged.
    params : VehicleParams
        The robot.
    noise : bool
        Footfall noise on or off.
    """
    if steps < 1 or runs < 1:
        raise ValueError(f"steps={steps} and runs={runs} must both be at least 1")
    return _measure_gait(gait, float(delta_ts), int(direction), terrain, int(steps), int(seed), int(runs), params,
                         bool(noise))


def gait_cache_dir() -> Path | None:
    """Where measured gaits are remembered between processes: ``$RDKBOOK_CACHE_DIR`` (empty: nowhere),
    else ``$XDG_CACHE_HOME/rdkbook`` or ``~/.cache/rdkbook`` — never ``data/``."""
    from ..paths import user_cache_dir

    return user_cache_dir("gait-measurements")  # None: remembered in memory only


@functools.lru_cache(maxsize=1)
def _simulator_behaviour_key() -> str:
    """Hash of everything a gait measurement depends on besides its arguments, by behaviour: how the
    robot moves (:func:`rdkbook.robot.fingerprint.robot_fingerprint`, which covers pymunk's and
    numpy's versions) and what a short canonical measurement gives (so that a change in how this
    module measures re-keys too)."""
    from .fingerprint import robot_fingerprint

    probe = _measure_gait_afresh(SLOW, 0.05, 1, CARPET, 4, 0, 1, RDK, True)
    return hashlib.sha256(f"{robot_fingerprint()} {probe!r}".encode()).hexdigest()


@functools.lru_cache(maxsize=4096)
def _measure_gait(gait: GaitParams, delta_ts: float, direction: int, terrain: Terrain, steps: int, seed: int,
                  runs: int, params: VehicleParams, noise: bool) -> GaitMeasurement:
    """:func:`measure_gait`, remembered in this process and in :func:`gait_cache_dir`: its result
    depends only on these arguments (frozen; every draw from the seeded generators) and on the
    simulator's behaviour (:func:`_simulator_behaviour_key`), which key the cache.  Fig. 3's sweep,
    ``gaits_report``, ``rdkbook gaits``, ``rdkbook reproduce`` and notebook 02 measure the same gait sets."""
    args = (gait, delta_ts, direction, terrain, steps, seed, runs, params, noise)
    folder = gait_cache_dir()
    path = None
    if folder is not None:
        key = hashlib.sha256((_simulator_behaviour_key() + repr(args)).encode()).hexdigest()
        path = folder / f"{key}.json"
        try:
            cached = json.loads(path.read_text())
            return GaitMeasurement(gait.name, delta_ts, direction, float(cached["speed"]), float(cached["yaw_rate"]))
        except (OSError, ValueError, KeyError, TypeError):
            pass
    result = _measure_gait_afresh(*args)
    if path is not None:
        from ..io import write_atomic

        text = json.dumps({"speed": result.speed, "yaw_rate": result.yaw_rate})
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            write_atomic(path, lambda tmp: Path(tmp).write_text(text))
        except OSError:
            pass  # a read-only cache only costs time
    return result


def _measure_gait_afresh(gait: GaitParams, delta_ts: float, direction: int, terrain: Terrain, steps: int, seed: int,
                         runs: int, params: VehicleParams, noise: bool) -> GaitMeasurement:
    command = GaitCommand(gait, delta_ts, GaitMode.WALK, direction)
    speeds, rates = [], []
    for i in range(runs):
        stream = generator("gait measurement", seed, gait.name, delta_ts, direction, terrain.name, steps, i)
        robot = Hexapod(stream, params, terrain, noise=noise)
        path, dtheta, duration = _settled_run(robot, command, steps)
        speeds.append(direction * path / duration)
        rates.append(dtheta / duration)
    return GaitMeasurement(gait.name, float(delta_ts), direction, float(np.mean(speeds)), float(np.mean(rates)))


def measure_eta(
    gait: GaitParams,
    *,
    points: int = 5,
    terrain: Terrain = CARPET,
    steps: int = 25,
    seed: int = 0,
    runs: int = 3,
    params: VehicleParams = RDK,
    noise: bool = True,
) -> tuple[float, list[GaitMeasurement]]:
    """Turning gain ``η`` of ``ω ≈ η Δts`` over ``|Δts| ≤ Δts*`` (paper §III-C, Table I).

    ``η`` is the least-squares slope through the origin of the measured yaw rates against
    ``points`` evenly spaced ``Δts`` in ``[−Δts*, Δts*]``, each the mean of ``runs`` noisy runs (a
    single 25-step run's yaw rate scatters by about ±15 % with the footfall noise).

    Returns
    -------
    eta : float
        [rad/s per s].
    measurements : list of GaitMeasurement
        The points the slope was fitted to.
    """
    if gait.max_delta_ts is None:
        raise ValueError(f"gait {gait.name!r} has no Δts* (turn-in-place); η is defined for walking gaits")
    grid = np.linspace(-gait.max_delta_ts, gait.max_delta_ts, points)
    ms = [
        measure_gait(gait, float(d), terrain=terrain, steps=steps, seed=seed, runs=runs, params=params, noise=noise)
        for d in grid
    ]
    dts = np.array([m.delta_ts for m in ms])
    omega = np.array([m.yaw_rate for m in ms])
    return float(dts @ omega / (dts @ dts)), ms


def min_turn_radius(
    gait: GaitParams,
    *,
    fractions=np.linspace(0.1, 0.9, 9),
    steps: int = 25,
    seed: int = 0,
    runs: int = 3,
    params: VehicleParams = RDK,
    noise: bool = True,
) -> tuple[float, list[GaitMeasurement]]:
    """Smallest turning radius while walking forward over ``Δts`` up to (and past) ``Δts*``.

    ``Δts`` runs over ``fractions`` of the largest value the clock accepts (both sides keep a
    stance and a flight phase), well beyond the linear range, as the paper's Fig. 3 sweep did.
    Each point averages ``runs`` noisy runs (each measurement's own streams: :func:`measure_gait`).
    """
    ms = [
        measure_gait(gait, float(f * gait.delta_ts_limit), steps=steps, seed=seed, runs=runs, params=params,
                     noise=noise)
        for f in fractions
    ]
    return min(m.turn_radius for m in ms), ms


#: Base gait sets of the Fig. 3 sweep: Table I's slow and fast gaits and two in between/below.
SWEEP_GAITS: tuple[GaitParams, ...] = (
    GaitParams("creep", stance_time=0.35, period=0.5, stance_angle=0.6, leg_offset=-0.2, max_delta_ts=0.1),
    SLOW,
    GaitParams("medium", stance_time=0.275, period=0.5, stance_angle=1.1, leg_offset=-0.2, max_delta_ts=0.075),
    FAST,
)


def sweep_gait_sets(
    gaits=SWEEP_GAITS,
    *,
    fractions=np.linspace(-0.8, 0.8, 9),
    directions=(1, -1),
    steps: int = 25,
    seed: int = 0,
    runs: int = 3,
    params: VehicleParams = RDK,
) -> list[GaitMeasurement]:
    """The Fig. 3 (left) experiment: (v, ω) for many gait sets, forward and backward.

    Every point is a fresh run of ``steps`` half cycles (≈ 25 steps, as in the paper) with one base
    gait, one ``Δts`` (a fraction of that gait's largest accepted ``|Δts|``) and one direction,
    averaged over ``runs`` seeds (the footfall noise makes single short runs scatter by ±15 %).
    """
    out = []
    i = 0
    for gait in gaits:
        for direction in directions:
            for f in fractions:
                out.append(
                    measure_gait(gait, float(f * gait.delta_ts_limit), direction=direction, steps=steps,
                                 seed=seed + 10 * i, runs=runs, params=params)
                )
                i += 1
    return out


@dataclass(frozen=True)
class TurnInPlaceMeasurement:
    """The turn-in-place gait: yaw rate and how far its centre wanders per full turn."""

    yaw_rate: float
    drift_per_turn: float
    turn_time: float


def measure_turn_in_place(
    gait: GaitParams = TURN_IN_PLACE,
    *,
    direction: int = 1,
    seed: int = 0,
    runs: int = 3,
    params: VehicleParams = RDK,
    noise: bool = True,
) -> TurnInPlaceMeasurement:
    """Turn in place for one full turn (after settling) and measure yaw rate and centre drift.

    The drift is the distance between the body centre at the start and at the end of the first
    whole turn, averaged over ``runs`` runs (streams ``turn measurement``, ``(seed, i)``: :mod:`rdkbook.seeding`).
    """
    command = GaitCommand(gait, 0.0, GaitMode.TURN, direction)
    rates, drifts, times = [], [], []
    for i in range(runs):
        robot = Hexapod(generator("turn measurement", seed, gait.name, direction, i), params, noise=noise)
        for _ in range(SETTLE_HALF_CYCLES):
            robot.half_cycle(command)
        x0, y0, th0 = robot.pose
        t0 = robot.time
        limit = 400
        while abs(robot.pose[2] - th0) < 2 * math.pi:
            robot.half_cycle(command)
            limit -= 1
            if limit == 0:
                raise RuntimeError("the turn-in-place gait did not complete a turn in 100 cycles")
        traj = robot.trajectory()
        keep = traj.t >= t0 - 1e-9
        turned = np.abs(traj.theta[keep] - th0)
        j = int(np.argmax(turned >= 2 * math.pi))  # first logged sample past a full turn
        t_turn = traj.t[keep][j] - t0
        rates.append(direction * 2 * math.pi / t_turn)
        drifts.append(math.hypot(traj.x[keep][j] - x0, traj.y[keep][j] - y0))
        times.append(t_turn)
    return TurnInPlaceMeasurement(float(np.mean(rates)), float(np.mean(drifts)), float(np.mean(times)))


def gaits_report(seed: int = 0, params: VehicleParams = RDK) -> dict:
    """Everything ``rdkbook gaits`` prints, measured afresh (paper Table I, Table II, Fig. 3).

    Returns
    -------
    dict
        ``{"slow": {"speed", "eta", "min_turn_radius", "speed_rocky"}, "fast": {…},
        "turn_in_place": {"yaw_rate", "drift_per_turn", "turn_time"}}`` in SI units.
    """
    from .terrain import ROCKY

    report: dict = {}
    for gait in (SLOW, FAST):
        speed = measure_gait(gait, seed=seed, runs=3, params=params).speed
        rocky = measure_gait(gait, terrain=ROCKY, seed=seed + 100, runs=3, params=params).speed
        eta, _ = measure_eta(gait, seed=seed + 200, params=params)
        radius, _ = min_turn_radius(gait, seed=seed + 300, params=params)
        report[gait.name] = {"speed": speed, "eta": eta, "min_turn_radius": radius, "speed_rocky": rocky}
    tip = measure_turn_in_place(seed=seed + 400, params=params)
    report["turn_in_place"] = {
        "yaw_rate": tip.yaw_rate,
        "drift_per_turn": tip.drift_per_turn,
        "turn_time": tip.turn_time,
    }
    return report
