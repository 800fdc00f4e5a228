"""The alternating tripod gait on a Buehler clock (paper §III-B, Fig. 2, Table I).

Every leg of the RDK turns a full circle once per gait period ``tc``.  During the *stance* part of
the cycle (duration ``ts``) the leg sweeps the stance angle ``φs`` centred on the leg offset ``φ0``
(``φ = 0`` is straight down); during *flight* (duration ``tc − ts``) it sweeps the remaining
``2π − φs`` quickly to come round again.  The two tripods run half a cycle apart, so one tripod is
at mid-stance (``φ0``) exactly when the other is at mid-flight (``π + φ0``): the paper's half-cycle
instants, the only moments at which a controller may switch gait or change ``Δts``.

Turning while walking lengthens the stance of the left legs and shortens that of the right legs,
``ts(left) = ts + Δts`` and ``ts(right) = ts − Δts``: with the same stance angle the right feet then
move faster over the ground and a positive ``Δts`` turns the robot left.  Turning in place runs the
two sides in opposite directions.

The clock is kept as a phase ``ψ ∈ [0, 1)`` (fraction of the current period) so that a change of
period between half cycles (the turn-in-place gait has ``tc = 1 s``) keeps every leg continuous:
at ``ψ = 0`` and ``ψ = ½`` every leg is at ``φ0`` or ``π + φ0`` whatever the gait.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

__all__ = [
    "GaitParams",
    "GaitMode",
    "GaitCommand",
    "SLOW",
    "FAST",
    "TURN_IN_PLACE",
    "TABLE_I",
    "PAPER_TABLE_I",
    "LEFT_LEGS",
    "TRIPOD_A",
    "leg_angle",
    "leg_rate",
    "in_stance",
    "side_stance_times",
    "half_cycle_schedule",
]

TWO_PI = 2.0 * math.pi

#: Leg order used everywhere: left front, left middle, left rear, right front, right middle, right rear.
LEG_NAMES: tuple[str, ...] = ("LF", "LM", "LR", "RF", "RM", "RR")
#: True for the legs on the left side of the body.
LEFT_LEGS: tuple[bool, ...] = (True, True, True, False, False, False)
#: True for the legs of tripod A (LF, RM, LR); tripod B is (RF, LM, RR), half a cycle later.
TRIPOD_A: tuple[bool, ...] = (True, False, True, False, True, False)


@dataclass(frozen=True)
class GaitParams:
    """The four parameters of a Buehler-clock gait (paper Fig. 2) and its turning limit.

    Parameters
    ----------
    name : str
        A label, e.g. ``"slow"``.
    stance_time : float
        ``ts`` [s], time a leg spends on the ground per cycle; ``0 < ts < tc``.
    period : float
        ``tc`` [s], the gait period; ``> 0``.
    stance_angle : float
        ``φs`` [rad], the angle a leg sweeps during stance; ``0 < φs < 2π``.
    leg_offset : float
        ``φ0`` [rad], leg angle at mid-stance (``0`` is straight down).
    max_delta_ts : float or None
        ``Δts*`` [s], the magnitude up to which ``ω ≈ η Δts`` holds (Table I); ``None`` for the
        turn-in-place gait.
    """

    name: str
    stance_time: float
    period: float
    stance_angle: float
    leg_offset: float
    max_delta_ts: float | None = None

    def __post_init__(self) -> None:
        for attr in ("stance_time", "period", "stance_angle", "leg_offset"):
            value = getattr(self, attr)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"gait {self.name!r}: {attr}={value!r} must be a finite number")
        if self.period <= 0:
            raise ValueError(f"gait {self.name!r}: period tc={self.period} s must be positive")
        if not 0 < self.stance_time < self.period:
            raise ValueError(
                f"gait {self.name!r}: stance time ts={self.stance_time} s must satisfy "
                f"0 < ts < tc={self.period} s"
            )
        if not 0 < self.stance_angle < TWO_PI:
            raise ValueError(
                f"gait {self.name!r}: stance angle φs={self.stance_angle} rad must lie in (0, 2π)"
            )
        if self.max_delta_ts is not None and not (
            0 <= self.max_delta_ts < min(self.stance_time, self.period - self.stance_time)
        ):
            raise ValueError(
                f"gait {self.name!r}: Δts*={self.max_delta_ts} s must satisfy "
                f"0 ≤ Δts* < min(ts, tc − ts) = {min(self.stance_time, self.period - self.stance_time)} s"
            )

    @property
    def duty_factor(self) -> float:
        """Fraction of the cycle a leg is in stance, ``ts / tc``."""
        return self.stance_time / self.period

    @property
    def delta_ts_limit(self) -> float:
        """Largest ``|Δts|`` the clock accepts: both sides keep a stance and a flight phase."""
        return min(self.stance_time, self.period - self.stance_time)

    def stance_rate(self, stance_time: float | None = None) -> float:
        """Leg angular rate during stance, ``φs / ts`` [rad/s]."""
        return self.stance_angle / (self.stance_time if stance_time is None else stance_time)


#: Table I of the paper: the slow, fast and turn-in-place gaits (found by testing on carpet).
SLOW = GaitParams("slow", stance_time=0.3, period=0.5, stance_angle=0.9, leg_offset=-0.2, max_delta_ts=0.1)
FAST = GaitParams("fast", stance_time=0.25, period=0.5, stance_angle=1.3, leg_offset=-0.2, max_delta_ts=0.05)
TURN_IN_PLACE = GaitParams("turn_in_place", stance_time=0.6, period=1.0, stance_angle=0.5, leg_offset=-0.2)
TABLE_I: dict[str, GaitParams] = {g.name: g for g in (SLOW, FAST, TURN_IN_PLACE)}

#: The experimentally determined columns of Table I: speed v [m/s] and turning gain η [rad/s per s].
PAPER_TABLE_I: dict[str, dict[str, float]] = {
    "slow": {"speed": 0.39, "eta": 2.4},
    "fast": {"speed": 0.62, "eta": 6.45},
}


class GaitMode(str, Enum):
    """What the legs do: walk (forward or backward, turning by ``Δts``) or turn in place."""

    WALK = "walk"
    TURN = "turn"


@dataclass(frozen=True)
class GaitCommand:
    """What the controller asks of the legs for one half cycle (paper §III-B, §III-C).

    Parameters
    ----------
    gait : GaitParams
        The base gait.
    delta_ts : float
        ``Δts`` [s] for walking; positive turns left.  Must keep both sides' stance times inside
        ``(0, tc)``.  Ignored (must be 0) when turning in place.
    mode : GaitMode
        ``WALK`` or ``TURN`` (in place).
    direction : int
        ``+1`` or ``−1``.  Walking: forward or backward.  Turning in place: ``+1`` turns left
        (counter-clockwise, left legs run backward, right legs forward), ``−1`` turns right.
    """

    gait: GaitParams
    delta_ts: float = 0.0
    mode: GaitMode = GaitMode.WALK
    direction: int = 1
    _side_times: tuple[float, float] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        mode = GaitMode(self.mode)
        object.__setattr__(self, "mode", mode)
        if self.direction not in (1, -1):
            raise ValueError(f"direction={self.direction!r} must be +1 or -1")
        if not math.isfinite(self.delta_ts):
            raise ValueError(f"delta_ts={self.delta_ts!r} must be finite")
        if mode is GaitMode.TURN and self.delta_ts != 0.0:
            raise ValueError(f"delta_ts={self.delta_ts} must be 0 when turning in place")
        limit = self.gait.delta_ts_limit
        if abs(self.delta_ts) >= limit:
            raise ValueError(
                f"|Δts|={abs(self.delta_ts)} s is too large for gait {self.gait.name!r}: "
                f"both ts ± Δts must stay in (0, tc), i.e. |Δts| < {limit} s"
            )
        object.__setattr__(self, "_side_times", side_stance_times(self.gait, self.delta_ts))

    @property
    def side_stance_times(self) -> tuple[float, float]:
        """``(ts(left), ts(right)) = (ts + Δts, ts − Δts)``."""
        return self._side_times

    def leg_directions(self) -> tuple[int, ...]:
        """Direction of rotation of each leg (+1 forward), in :data:`LEG_NAMES` order."""
        if self.mode is GaitMode.WALK:
            return (self.direction,) * 6
        # turning left (+1): left legs backward, right legs forward
        return tuple(-self.direction if left else self.direction for left in LEFT_LEGS)


def side_stance_times(gait: GaitParams, delta_ts: float) -> tuple[float, float]:
    """Stance times of the left and right legs, ``ts ± Δts`` (paper §III-B)."""
    return gait.stance_time + delta_ts, gait.stance_time - delta_ts


def _centred_phase(phase: np.ndarray | float) -> np.ndarray:
    """Map a phase in cycles to ``[-½, ½)``, 0 being mid-stance."""
    return (np.asarray(phase, dtype=float) + 0.5) % 1.0 - 0.5


def leg_angle(phase, gait: GaitParams, stance_time: float | None = None, direction: int = 1):
    """Leg angle ``φ`` [rad] at clock phase ``phase`` (cycles; 0 = mid-stance), Buehler clock.

    Parameters
    ----------
    phase : float or array
        Phase of this leg's own clock in cycles (tripod B is tripod A + ½).
    gait : GaitParams
        Gives ``φs``, ``φ0`` and ``tc``.
    stance_time : float, optional
        This leg's ``ts`` (``ts ± Δts`` when turning); defaults to ``gait.stance_time``.
    direction : int
        ``+1`` forward rotation, ``−1`` backward (time-reversed clock).

    Returns
    -------
    numpy.ndarray
        Unwrapped angle in ``[φ0 − π, φ0 + π)``: stance is ``|φ − φ0| ≤ φs/2``.
    """
    ts = gait.stance_time if stance_time is None else stance_time
    sigma = _centred_phase(phase) * gait.period * direction  # seconds from mid-stance
    half_ts = ts / 2.0
    flight_rate = (TWO_PI - gait.stance_angle) / (gait.period - ts)
    stance_rate = gait.stance_angle / ts
    half_phi = gait.stance_angle / 2.0
    sigma = np.where(sigma >= gait.period / 2.0, sigma - gait.period, sigma)
    angle = np.where(
        np.abs(sigma) <= half_ts,
        stance_rate * sigma,
        np.sign(sigma) * (half_phi + flight_rate * (np.abs(sigma) - half_ts)),
    )
    return gait.leg_offset + angle


def leg_rate(phase, gait: GaitParams, stance_time: float | None = None, direction: int = 1):
    """Leg angular rate ``dφ/dt`` [rad/s] at clock phase ``phase`` (see :func:`leg_angle`)."""
    ts = gait.stance_time if stance_time is None else stance_time
    stance = in_stance(phase, gait, ts)
    rate = np.where(stance, gait.stance_angle / ts, (TWO_PI - gait.stance_angle) / (gait.period - ts))
    return direction * rate


def in_stance(phase, gait: GaitParams, stance_time: float | None = None):
    """True where a leg with clock phase ``phase`` is on the ground (``|σ| ≤ ts/2``)."""
    ts = gait.stance_time if stance_time is None else stance_time
    return np.abs(_centred_phase(phase) * gait.period) <= ts / 2.0 + 1e-12


@dataclass(frozen=True)
class HalfCycleSchedule:
    """Per-step leg states over one half cycle, computed at once with numpy.

    Arrays have shape ``(n_steps, 6)`` in :data:`LEG_NAMES` order; row ``k`` holds the state at
    the *middle* of simulation step ``k`` (midpoint rule for the foot speed).

    Attributes
    ----------
    angle : numpy.ndarray
        Leg angle ``φ`` [rad].
    rate : numpy.ndarray
        Leg angular rate ``dφ/dt`` [rad/s] (signed: + forward).
    stance : numpy.ndarray of bool
        Leg on the ground.
    touchdown : numpy.ndarray of bool
        Leg touched down during this step (flight → stance).
    end_phase : float
        Clock phase after the half cycle (0 or ½).
    """

    angle: np.ndarray
    rate: np.ndarray
    stance: np.ndarray
    touchdown: np.ndarray
    end_phase: float


def half_cycle_schedule(command: GaitCommand, start_phase: float, dt: float) -> HalfCycleSchedule:
    """Leg angles, rates, stance and touchdown flags for one half cycle of ``command``.

    Parameters
    ----------
    command : GaitCommand
        The gait, ``Δts`` and mode for this half cycle.
    start_phase : float
        Tripod A's clock phase at the start: 0 (A at mid-stance, ``φ0``) or ½ (A at mid-flight).
    dt : float
        Simulation step [s]; ``tc / 2`` must be a whole number of steps.
    """
    gait = command.gait
    n_float = gait.period / 2.0 / dt
    n_steps = int(round(n_float))
    if n_steps < 1 or abs(n_float - n_steps) > 1e-9:
        raise ValueError(
            f"time step dt={dt} s must divide the half period tc/2={gait.period / 2} s of gait "
            f"{gait.name!r} into whole steps"
        )
    ts_left, ts_right = command.side_stance_times
    directions = command.leg_directions()
    # phase at the middle of each step, and of the step before the half cycle
    middle = start_phase + 0.5 * (np.arange(-1, n_steps) + 0.5) / n_steps
    angle = np.empty((n_steps, 6))
    rate = np.empty((n_steps, 6))
    stance = np.empty((n_steps, 6), dtype=bool)
    touchdown = np.empty((n_steps, 6), dtype=bool)
    for leg in range(6):
        offset = 0.0 if TRIPOD_A[leg] else 0.5
        ts = ts_left if LEFT_LEGS[leg] else ts_right
        d = directions[leg]
        angle[:, leg] = leg_angle(middle[1:] + offset, gait, ts, d)
        rate[:, leg] = leg_rate(middle[1:] + offset, gait, ts, d)
        st = in_stance(middle + offset, gait, ts)
        stance[:, leg] = st[1:]
        # a touchdown is the first step in stance after a step in flight
        touchdown[:, leg] = st[1:] & ~st[:-1]
    return HalfCycleSchedule(angle, rate, stance, touchdown, float((start_phase + 0.5) % 1.0))
