"""Characterisation trials (paper §III-D, Fig. 4, Table II): runs, the trial table, CSV I/O.

For each controller κ on each terrain ρ the robot follows a 2 m straight line 38 times; its
ground-truth pose is logged at a fixed rate (the paper's Vicon motion capture).  The protocols
(column ``protocol``), so that every section is scored the way the plan will use it (§V-A):

- ``steady`` — the paper's 38 runs × 2 m, but with a :data:`RUN_UP` of 1 m before the measured
  line, so that the robot enters it walking, with the cross-track and heading errors it has in
  the middle of a plan.  (Started from rest on the line, the first metre is far easier: at
  δ = 5 cm fast/carpet sections succeed 0.92 of the time from rest against 0.63 later on.)  The
  log starts with the last sample before ``along = 0``.
- ``corner`` — 38 more runs that start the way a line after a corner starts in a plan: the robot
  walks a 1 m run-up (with the fastest controller: the worst arrival) that meets the measured line
  at 22.5° or 45° (alternating sides), turns in place at the corner until the heading error is
  below ``θ_max`` (the hybrid law), and walks on with the run's controller.
  The robot arrives walking, and its momentum carries it on through the turn — the main reason
  a line after a corner is harder than one in the middle of a plan.  These runs measure the
  post-corner section (:mod:`rdkbook.risk.success`) and the time the corner takes.
- ``switch`` — 38 more runs that start the way a line starts where a plan changes controller: the
  1 m run-up is walked along the same line by the *other* controller, which hands over at the
  line's start (as :func:`rdkbook.robot.controller.follow_segments` executes a change of controller
  in a plan).  The fast gait's lateral error is larger than the slow one's, and the slow
  controller inherits it: these runs measure the sections after a switch.
- ``arc`` and ``zigzag`` — 38 more runs each whose corner is the third of a chain, each
  :data:`CHAIN_GAP` after the one before (the closest two corners of a plan are), the earlier ones at
  22.5° or 45°: along an arc (every turn the same way) or a zig-zag (the turns alternate).  The robot
  arrives still in the earlier corners' transients: along an arc of short lines it cuts wide,
  outwards.  These runs measure the turn and the section after a corner in a chain.
- ``start`` — 38 more runs that start from rest on the corner, facing 22.5° or 45° off the line, as a
  plan that starts by turning on the spot: the turn carries no momentum.
- ``enter`` — 38 more runs whose 1 m run-up is walked on *other ground* (:func:`entered_from`: carpet,
  or rocks for the carpet runs), the line's terrain starting at the line's start, as a plan's line
  runs onto a rocky patch or off it.  The robot brings the other ground's cross-track error with it
  (entering rocks from carpet it is better centred than in the middle of the rocks, leaving them
  worse than in the middle of the carpet): these runs measure the first ``L`` on new ground.
- ``longarc`` — 38 more runs as ``arc``, whose corner is the fifth of a chain (:data:`EARLIER_CORNERS`):
  four earlier corners :data:`CHAIN_GAP` apart, every one turning the same way, as a plan's U-turn
  round an obstacle in short lines; the robot drifts further out than along a three-corner arc.

The result is a *tidy* table, one row per logged sample, whose schema is written
down in ``data/TRIALS.md`` so that a researcher can bring their own robot's logs instead.

Columns (units are part of the names):

=====================  =====================================================================
``run``                integer id of the run, unique within (controller, terrain)
``controller``         controller name (``slow``, ``fast``, …)
``terrain``            terrain name (``carpet``, ``rocky``, ``easy`` … ``toughest``)
``time_s``             time since the start of the run [s], strictly increasing within a run
``x_m``, ``y_m``       position in the world frame [m]
``theta_rad``          heading in the world frame [rad], unwrapped
``along_m``            distance along the run's line from its start [m]
``cross_track_m``      signed distance from the line [m], positive to the left (``e``, Fig. 3)
``heading_error_rad``  ``θ − θ_des`` wrapped to [−π, π) [rad]
``protocol``           optional: ``steady`` (default when absent), ``corner``, ``switch``, ``arc``,
                       ``zigzag``, ``start``, ``enter`` or ``longarc``
=====================  =====================================================================
"""

from __future__ import annotations

import math
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..io import check_csv_delimiter, data_line_numbers, plain, read_text_file, write_csv_atomic
from ..paths import shipped
from ..robot.controller import (
    CONTROLLERS,
    Localisation,
    Segment,
    controller_by_name,
    follow_line,
    follow_segments,
    line_errors,
)
from ..robot.terrain import TERRAIN_ORDER, TerrainMap, terrain_by_name
from ..robot.vehicle import RDK, Hexapod, VehicleParams
from ..seeding import generator, spawn

__all__ = [
    "COLUMNS",
    "TrialSpec",
    "run_trial",
    "characterize",
    "validate_trials",
    "read_trials",
    "write_trials",
    "summarize_trials",
    "PAPER_TABLE_II",
    "DEFAULT_TRIALS_PATH",
    "MAX_PLAUSIBLE_SPEED",
    "representative_runs",
    "offset_trial",
    "PROTOCOLS",
    "RUN_UP",
    "CORNER_OFFSETS",
    "steady_runs",
    "switched_from",
    "CHAIN_GAP",
    "CORNER_PROTOCOLS",
    "entered_from",
    "ENTER_CELL",
]

COLUMNS: tuple[str, ...] = (
    "run", "controller", "terrain", "time_s", "x_m", "y_m", "theta_rad",
    "along_m", "cross_track_m", "heading_error_rad",
)
_UNITS = {"time_s": "s", "x_m": "m", "y_m": "m", "theta_rad": "rad", "along_m": "m",
          "cross_track_m": "m", "heading_error_rad": "rad"}
#: Table II of the paper: controller speeds [m/s].
PAPER_TABLE_II: dict[str, dict[str, float]] = {
    "slow": {"carpet": 0.391, "rocky": 0.356},
    "fast": {"carpet": 0.623, "rocky": 0.591},
}
DEFAULT_TRIALS_PATH = shipped("trials.csv")
#: Logging interval of the characterisation runs [s] (20 Hz motion capture; divides every half
#: period, so the pose at each decision instant, and at the end of the run, is logged).
LOG_INTERVAL = 0.05
#: The robot starts from rest; its speed is measured after this long [s].
SPEED_SETTLE_TIME = 1.0
#: The trial protocols: runs entering the line walking, runs starting after a corner, runs starting
#: where the other controller hands over, and (for comparison only, not run by default) the paper's
#: runs from rest on the line; runs that come onto the line's terrain from other ground.
PROTOCOLS: tuple[str, ...] = ("steady", "corner", "rest", "switch", "arc", "zigzag", "start", "enter", "longarc")
#: The protocols whose line starts with a corner (the robot turns in place at the line's start).
CORNER_PROTOCOLS: tuple[str, ...] = ("corner", "arc", "zigzag", "start", "longarc")
#: How many corners come before the measured one in a run of each chain protocol (:data:`CHAIN_GAP`
#: apart, every one turning the same way in an arc).
EARLIER_CORNERS: dict[str, int] = {"arc": 2, "zigzag": 2, "longarc": 4}
#: The distance [m] between the corners of an ``arc`` or ``zigzag`` run: the shortest the lattice
#: makes (the exit after a corner, :attr:`rdkbook.planning.lattice.LatticeParams.exit_length`).
CHAIN_GAP = 0.5
#: Length [m] of the run-up before the measured line of a ``steady`` run.
RUN_UP = 1.0
#: The controller decides only at half-cycle instants, so how far the robot overshoots a corner
#: would depend on the gait phase it arrives in, which the distance walked from rest sets.  The
#: follower therefore lands on corners (``TrialSpec.land_on_corners``, on by default, as in plan
#: executions: :func:`rdkbook.robot.controller.follow_segments`), and the corner runs' ``RUN_UP`` = 1 m
#: stands for any distance (``tests/risk/test_trials.py``).
#: Initial heading offsets [rad] of the ``corner`` runs, used in turn (run r takes entry r mod 4).
CORNER_OFFSETS: tuple[float, ...] = (math.radians(22.5), -math.radians(22.5), math.radians(45.0), -math.radians(45.0))


@dataclass(frozen=True)
class TrialSpec:
    """One characterisation run: which controller, terrain and seed, and the line to follow."""

    controller: str
    terrain: str
    run: int
    seed: int
    length: float = 2.0
    protocol: str = "steady"
    heading_offset: float = 0.0
    localisation_sigma: float = 0.0
    turn_gait: "GaitParams | None" = None
    run_up: float | None = None
    land_on_corners: bool = True
    earlier_turn: float = 0.0


def _run_keys(spec: TrialSpec) -> tuple:
    """A run's keys of the ``trial`` stream: (seed, protocol, controller, terrain, run)
    (:mod:`rdkbook.seeding`), whatever the order or the workers.  The treatments of one run — its
    run-up, landing on corners or not, another turn gait, steering by the laser — keep the run's
    stream on purpose: they are paired comparisons of the same run."""
    return (spec.seed, spec.protocol, spec.controller, spec.terrain, spec.run)


def run_trial(spec: TrialSpec, params: VehicleParams = RDK) -> pd.DataFrame:
    """Run one trial and return its rows in the schema of :data:`COLUMNS` (plus ``protocol``).

    ``steady``: start from rest :data:`RUN_UP` metres before the line's start, aligned, and follow
    the line through it; the log keeps the last sample before ``along = 0`` and everything after.
    ``corner``: start from rest ``spec.run_up`` (default :data:`RUN_UP`) metres before the line's
    start on a line that
    meets it at ``spec.heading_offset``, and follow the two as a plan is followed
    (:func:`rdkbook.robot.controller.follow_segments`: turn in place at the corner beyond ``θ_max``);
    the log starts with the last sample before the corner.
    ``rest``: the paper's protocol, from rest on the line's start (for comparison).
    """
    import dataclasses

    if spec.protocol not in PROTOCOLS:
        raise ValueError(f"protocol {spec.protocol!r} must be one of {', '.join(PROTOCOLS)}")
    terrain = terrain_by_name(spec.terrain)
    controller = controller_by_name(spec.controller)
    if spec.turn_gait is not None:
        controller = dataclasses.replace(controller, turn_gait=spec.turn_gait)
    logged = dataclasses.replace(params, log_interval=LOG_INTERVAL)
    keys = _run_keys(spec)
    rng = generator("trial", *keys)
    # the localisation error's own stream (the run's stream's child), independent of the dynamics noise
    pose_rng = spawn("trial", *keys, n=1)[0] if spec.localisation_sigma > 0 else None
    estimate = Localisation(spec.localisation_sigma, pose_rng) if pose_rng is not None else None
    segment = Segment((0.0, 0.0), (spec.length, 0.0), spec.controller)
    if spec.protocol == "rest":
        robot = Hexapod(rng, logged, terrain)
        follow_line(robot, segment, controller, localisation=estimate)
        traj = robot.trajectory()
        along, e, heading_error = line_errors(segment, traj.x, traj.y, traj.theta)
        first = 0
    elif spec.protocol in ("steady", "enter"):
        ground = terrain
        if spec.protocol == "enter":  # the run-up on other ground: the line's terrain starts at its start
            before = terrain_by_name(entered_from(spec.terrain))
            ground = TerrainMap(np.array([[0, 1]]), ENTER_CELL, (before, terrain), origin=(-ENTER_CELL, -ENTER_CELL / 2))
        robot = Hexapod(rng, logged, ground, start=(-RUN_UP, 0.0, 0.0))
        follow_line(robot, Segment((-RUN_UP, 0.0), (spec.length, 0.0), spec.controller), controller,
                    localisation=estimate)
        traj = robot.trajectory()
        along, e, heading_error = line_errors(segment, traj.x, traj.y, traj.theta)
        first = _last_before_the_line(along)
    elif spec.protocol == "switch":
        # the run-up along the same line with the other controller, which hands over at the line's
        # start exactly as a plan's change of controller is executed
        table = {name: (dataclasses.replace(c, turn_gait=spec.turn_gait) if spec.turn_gait is not None else c)
                 for name, c in CONTROLLERS.items()}
        before = switched_from(spec.controller)
        robot = Hexapod(rng, logged, terrain, start=(-RUN_UP, 0.0, 0.0))
        follow_segments(robot, [Segment((-RUN_UP, 0.0), (0.0, 0.0), before), segment], controllers=table,
                        stop_on_contact=False, localisation_sigma=spec.localisation_sigma, pose_rng=pose_rng)
        traj = robot.trajectory()
        along, e, heading_error = line_errors(segment, traj.x, traj.y, traj.theta)
        first = _last_before_the_line(along)
    else:
        # walk RUN_UP metres towards the corner at the line's start, arriving at heading
        # ``heading_offset``, then the corner and the line, exactly as a plan is followed
        # the run-up is walked with the fastest controller, whatever the line after it: a plan
        # may arrive at a corner fast, and the momentum it carries through the turn is the
        # corner's main risk, so the corner table is the worst case over the arrival speed
        phi = spec.heading_offset
        run_up = RUN_UP if spec.run_up is None else spec.run_up
        if not (math.isfinite(run_up) and run_up > 0):
            raise ValueError(f"run_up={run_up!r} m must be a positive distance")
        if spec.protocol in EARLIER_CORNERS:
            # EARLIER_CORNERS[protocol] corners CHAIN_GAP apart before this one, each turning by
            # earlier_turn: the same way as this one (an arc, a long arc of short lines) or, walking
            # back from it, first the other way and then the same (a zig-zag); the robot arrives in
            # their transients.  Built back from the corner, one leg a corner.
            side = math.copysign(1.0, phi)
            ways = [-1.0 if spec.protocol == "zigzag" and k % 2 == 0 else 1.0 for k in range(EARLIER_CORNERS[spec.protocol])]
            corners, heading = [(0.0, 0.0)], phi
            for way in ways:
                x, y = corners[0]
                corners.insert(0, (x - CHAIN_GAP * math.cos(heading), y - CHAIN_GAP * math.sin(heading)))
                heading += way * side * spec.earlier_turn
            before = heading
            origin = (corners[0][0] - run_up * math.cos(before), corners[0][1] - run_up * math.sin(before))
            lines = [Segment(origin, corners[0], "run-up")]
            lines += [Segment(a, b, spec.controller) for a, b in zip(corners[:-1], corners[1:])]
        elif spec.protocol == "start":  # from rest on the corner, facing phi off the line
            before, origin, lines = phi, (0.0, 0.0), []
        else:
            before = phi
            origin = (-run_up * math.cos(phi), -run_up * math.sin(phi))
            lines = [Segment(origin, (0.0, 0.0), "run-up")]
        robot = Hexapod(rng, logged, terrain, start=(origin[0], origin[1], before))
        # every walking controller may step the robot onto the corner (``landing``), as in a plan
        table = {name: (dataclasses.replace(c, turn_gait=spec.turn_gait) if spec.turn_gait is not None else c)
                 for name, c in CONTROLLERS.items()}
        table["run-up"] = max(table.values(), key=lambda c: c.speed)
        run = follow_segments(robot, [*lines, segment],
                              controllers=table, stop_on_contact=False, land_on_corners=spec.land_on_corners,
                              localisation_sigma=spec.localisation_sigma, pose_rng=pose_rng)
        traj = robot.trajectory()
        along, e, heading_error = line_errors(segment, traj.x, traj.y, traj.theta)
        corner_time = run.segments[len(lines)].start_time if len(run.segments) > len(lines) else math.inf
        first = max(0, int(np.searchsorted(traj.t, corner_time - 1e-9)) - 1) if lines else 0
    keep = slice(first, None)
    n = len(traj.t[keep])
    return pd.DataFrame({
        "run": np.full(n, spec.run, dtype=np.int64),
        "controller": spec.controller,
        "terrain": spec.terrain,
        "time_s": traj.t[keep],
        "x_m": traj.x[keep],
        "y_m": traj.y[keep],
        "theta_rad": traj.theta[keep],
        "along_m": along[keep],
        "cross_track_m": e[keep],
        "heading_error_rad": heading_error[keep],
        "protocol": spec.protocol,
    })


def _last_before_the_line(along) -> int:
    """The index of the last sample before a run-up run reaches its line (``along = 0``); the run's
    length when it never does."""
    entered = np.flatnonzero(along >= 0)
    return max(0, int(entered[0]) - 1) if entered.size else len(along)


def _earlier_turn(r: int) -> float:
    """The size [rad] of the earlier corners' turns of chain run ``r``: 22.5° or 45° in turn."""
    return math.radians(22.5) if (r // len(CORNER_OFFSETS)) % 2 == 0 else math.radians(45.0)


#: The side [m] of the two cells of an ``enter`` run's ground: the other ground for ``x < 0``, the
#: line's terrain for ``x ≥ 0`` (far larger than any run strays).
ENTER_CELL = 100.0


def entered_from(terrain: str) -> str:
    """The ground an ``enter`` run's run-up is walked on: carpet (the smoothest of
    :data:`rdkbook.robot.terrain.TERRAIN_ORDER`), or for the carpet runs the rocks (the next)."""
    terrain_by_name(terrain)
    return TERRAIN_ORDER[1] if terrain == TERRAIN_ORDER[0] else TERRAIN_ORDER[0]


def switched_from(controller: str) -> str:
    """The controller a ``switch`` run's run-up is walked with: the other of :data:`CONTROLLERS`."""
    others = [name for name in CONTROLLERS if name != controller]
    if not others:
        raise ValueError(f"a switch run needs a controller other than {controller!r}")
    return others[0]


def _run_many(specs: list[TrialSpec]) -> list[pd.DataFrame]:
    return [run_trial(s) for s in specs]


def _ignore_interrupts() -> None:
    """Worker initialiser: Ctrl-C is the parent's to handle (it cancels the pool), not each worker's."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def characterize(
    runs: int = 38,
    controllers=("slow", "fast"),
    terrains=TERRAIN_ORDER,
    *,
    seed: int = 0,
    length: float = 2.0,
    jobs: int = 1,
    executor: Executor | None = None,
    progress: bool = False,
    localisation_sigma: float = 0.0,
    turn_gait=None,
    protocols=("steady", "corner", "switch", "arc", "zigzag", "start", "enter", "longarc"),
) -> pd.DataFrame:
    """The §III-D experiment: ``runs`` trials per (controller, terrain) and protocol, as one trial table.

    Parameters
    ----------
    runs : int
        Runs per combination and protocol (the paper: 38): ids ``0 … runs − 1`` are ``steady``
        runs (with a run-up), ``runs … 2 runs − 1`` ``corner`` runs, ``2 runs … 3 runs − 1`` ``rest``
        runs, ``3 runs … 4 runs − 1`` ``switch`` runs, then ``arc``, ``zigzag``, ``start``, ``enter`` and
        ``longarc`` runs.
    controllers, terrains : sequence of str
        Which combinations.
    seed : int
        Base seed; each run draws from the ``trial`` stream of ``(seed, protocol, controller,
        terrain, run)`` (:mod:`rdkbook.seeding`), so the table does not depend on ``jobs`` or the
        executor.
    length : float
        Length of the line [m] (the paper: 2 m).
    jobs : int
        Worker processes when no ``executor`` is given (1: in this process).
    executor : concurrent.futures.Executor, optional
        Where to run the trials (e.g. a Dask client's executor).
    progress : bool
        Show a progress bar.
    localisation_sigma : float
        The controllers steer by a position estimate with this error [m] (the laser localisation
        of §V-D, :class:`rdkbook.robot.controller.Localisation`); 0: ground truth, as with the paper's
        Vicon.  The logged poses are always the ground truth.
    turn_gait : GaitParams, optional
        Another turn-in-place gait for the controllers (a sensitivity study).
    protocols : sequence of str
        Which of :data:`PROTOCOLS` to run.
    """
    if not (math.isfinite(localisation_sigma) and localisation_sigma >= 0):
        raise ValueError(f"localisation_sigma={localisation_sigma!r} m must be ≥ 0")
    if runs < 1:
        raise ValueError(f"runs={runs} must be at least 1")
    if jobs < 1:
        raise ValueError(f"jobs={jobs} must be at least 1")
    if not (length > 0 and math.isfinite(length)):
        raise ValueError(f"length={length} m must be positive")
    for t in terrains:
        terrain_by_name(t)
    for c in controllers:
        controller_by_name(c)
    controllers, terrains = tuple(controllers), tuple(terrains)
    bad = [p for p in protocols if p not in PROTOCOLS]
    if bad or not protocols:
        raise ValueError(f"protocols {list(protocols)!r} must be some of {', '.join(PROTOCOLS)}")
    specs = []
    if "steady" in protocols:
        specs += [TrialSpec(c, t, r, seed, length, localisation_sigma=localisation_sigma, turn_gait=turn_gait)
                  for t in terrains for c in controllers for r in range(runs)]
    if "rest" in protocols:
        specs += [TrialSpec(c, t, 2 * runs + r, seed, length, "rest", localisation_sigma=localisation_sigma,
                            turn_gait=turn_gait) for t in terrains for c in controllers for r in range(runs)]
    if "corner" in protocols:
        specs += [TrialSpec(c, t, runs + r, seed, length, "corner", CORNER_OFFSETS[r % len(CORNER_OFFSETS)],
                            localisation_sigma, turn_gait) for t in terrains for c in controllers for r in range(runs)]
    if "switch" in protocols:
        specs += [TrialSpec(c, t, 3 * runs + r, seed, length, "switch", localisation_sigma=localisation_sigma,
                            turn_gait=turn_gait) for t in terrains for c in controllers for r in range(runs)]
    for n, protocol in enumerate(("arc", "zigzag", "start"), start=4):
        if protocol in protocols:
            specs += [TrialSpec(c, t, n * runs + r, seed, length, protocol, CORNER_OFFSETS[r % len(CORNER_OFFSETS)],
                                localisation_sigma, turn_gait, earlier_turn=_earlier_turn(r))
                      for t in terrains for c in controllers for r in range(runs)]
    if "enter" in protocols:
        specs += [TrialSpec(c, t, 7 * runs + r, seed, length, "enter", localisation_sigma=localisation_sigma,
                            turn_gait=turn_gait) for t in terrains for c in controllers for r in range(runs)]
    if "longarc" in protocols:
        specs += [TrialSpec(c, t, 8 * runs + r, seed, length, "longarc", CORNER_OFFSETS[r % len(CORNER_OFFSETS)],
                            localisation_sigma, turn_gait, earlier_turn=_earlier_turn(r))
                  for t in terrains for c in controllers for r in range(runs)]
    specs.sort(key=lambda s: (terrains.index(s.terrain), controllers.index(s.controller), s.run))
    chunk = max(1, runs // 2)
    batches = [specs[i:i + chunk] for i in range(0, len(specs), chunk)]
    from tqdm.auto import tqdm

    bar = tqdm(total=len(specs), desc="characterize", unit="run", disable=not progress)
    frames: list[pd.DataFrame] = []
    try:
        if executor is None and jobs == 1:
            for batch in batches:
                frames += _run_many(batch)
                bar.update(len(batch))
        else:
            own = executor is None
            pool = ProcessPoolExecutor(max_workers=jobs, initializer=_ignore_interrupts) if own else executor
            futures = []
            try:
                futures = [pool.submit(_run_many, b) for b in batches]
                for fut, batch in zip(futures, batches):
                    frames += fut.result()
                    bar.update(len(batch))
            except BaseException:
                for fut in futures:
                    fut.cancel()
                raise
            finally:
                if own:
                    pool.shutdown(cancel_futures=True)
    finally:
        bar.close()
    return pd.concat(frames, ignore_index=True)


# --------------------------------------------------------------------------- validation and I/O
#: The fastest mean speed [m/s] a run of a ground robot may have before the table is suspected of
#: holding centimetres or millimetres under a metre column name (the RDK walks at 0.3–0.7 m/s).
MAX_PLAUSIBLE_SPEED = 5.0


def validate_trials(df: pd.DataFrame, *, source: str = "trial table", lines=None) -> pd.DataFrame:
    """Check a trial table against the schema, as an instrument's log would be; return it with
    canonical dtypes.

    Parameters
    ----------
    df : pandas.DataFrame
    source : str
        Named in the errors (the file's path).
    lines : sequence of int, optional
        The file's line number (1-based, header = line 1) of every row; errors then cite lines
        instead of 0-based row numbers.

    Raises
    ------
    ValueError
        Naming the problem: a missing column (or one with the wrong unit in its name), an empty
        table, non-numeric or non-finite values, non-increasing time within a run, a heading
        error outside [−π, π] (degrees?), speeds above :data:`MAX_PLAUSIBLE_SPEED` or
        cross-track errors larger than the run (centimetres or millimetres under an ``_m`` name),
        duplicate runs.
    """

    def where(i: int) -> str:
        return f"line {lines[i]}" if lines is not None else f"row {i}"

    if not isinstance(df, pd.DataFrame):
        raise ValueError(f"{source}: expected a pandas DataFrame, got {type(df).__name__}")
    missing = [c for c in COLUMNS if c not in df.columns]
    if missing:
        hints = []
        for col in missing:
            stem = col.rsplit("_", 1)[0] if col in _UNITS else col
            other = [c for c in df.columns if c.rsplit("_", 1)[0] == stem and c != col]
            if other:
                hints.append(f"column {other[0]!r} has the wrong unit: expected {col!r} in {_UNITS[col]}")
        detail = "; ".join(hints)
        raise ValueError(
            f"{source}: missing column(s) {', '.join(missing)}" + (f" ({detail})" if detail else "")
            + f"; expected columns {', '.join(COLUMNS)} (see data/TRIALS.md)"
        )
    if len(df) == 0:
        raise ValueError(f"{source}: the table has no rows (no runs)")
    out = df.loc[:, list(COLUMNS)].copy()
    if "protocol" in df.columns:
        protocol = df["protocol"].astype(str)
        bad = ~protocol.isin(PROTOCOLS)
        if bad.any():
            row = int(np.flatnonzero(bad.to_numpy())[0])
            raise ValueError(f"{source}: column 'protocol' has {protocol.iloc[row]!r} at {where(row)}; "
                             f"expected one of {', '.join(PROTOCOLS)}")
        out["protocol"] = protocol.to_numpy()
    else:
        out["protocol"] = "steady"
    for col in _UNITS:
        values = pd.to_numeric(out[col], errors="coerce")
        bad = values.isna() | ~np.isfinite(values.to_numpy(dtype=float, na_value=np.nan))
        if bad.any():
            row = int(np.flatnonzero(bad.to_numpy())[0])
            raise ValueError(f"{source}: column {col!r} has a missing or non-numeric value "
                             f"{plain(df[col].iloc[row])} at {where(row)}")
        out[col] = values.astype(float)
    run = pd.to_numeric(out["run"], errors="coerce")
    bad_run = (run.isna() | (run % 1 != 0)).to_numpy()
    if bad_run.any():
        row = int(np.flatnonzero(bad_run)[0])
        raise ValueError(f"{source}: column 'run' must hold integers, found {plain(df['run'].iloc[row])} "
                         f"at {where(row)}")
    out["run"] = run.astype(np.int64)
    out["controller"] = out["controller"].astype(str)
    out["terrain"] = out["terrain"].astype(str)
    heading = out["heading_error_rad"].abs().to_numpy()
    if heading.max() > math.pi + 1e-6:
        row = int(np.argmax(heading))
        raise ValueError(
            f"{source}: heading_error_rad reaches {heading.max():.3g} at {where(row)}, outside [−π, π]: "
            "is it in degrees? expected radians"
        )
    keys = ["controller", "terrain", "run"]
    dt = out.groupby(keys, sort=False)["time_s"].diff()
    bad_time = dt <= 0
    if bad_time.any():
        i = int(np.flatnonzero(bad_time.to_numpy())[0])
        c, t, r = out.iloc[i][keys]
        raise ValueError(
            f"{source}: time_s is not strictly increasing in run {r} ({c}, {t}) at {where(i)}: "
            f"{plain(out['time_s'].iloc[i - 1])} then {plain(out['time_s'].iloc[i])} "
            "(rows of a run must be consecutive and in time order)"
        )
    blocks = (out[keys] != out[keys].shift()).any(axis=1).cumsum()
    if blocks.nunique() != out.groupby(keys, sort=False).ngroups:
        raise ValueError(f"{source}: the rows of each run must be consecutive (a run appears in two places)")
    _check_magnitudes(out, source, where)
    return out


def _likely_unit(value: float, typical: float) -> str:
    """The unit a metre column probably holds when a quantity derived from it is ``value`` where
    ``typical`` is expected: the one of cm (×100) and mm (×1000) nearer on a log scale."""
    scale = math.log10(max(value / typical, 1e-300))
    return "cm" if abs(scale - 2) <= abs(scale - 3) else "mm"


def _check_magnitudes(out: pd.DataFrame, source: str, where) -> None:
    """Implausible magnitudes for the declared units: a run faster than :data:`MAX_PLAUSIBLE_SPEED`
    (by ``along_m`` or by the path ``x_m, y_m``), or a cross-track error larger than the run."""
    keys = ["controller", "terrain", "run"]
    groups = out.groupby(keys, sort=False)
    first = groups.cumcount().to_numpy() == 0
    first_rows = np.flatnonzero(first)
    t = groups["time_s"]
    duration = (t.max() - t.min()).to_numpy()
    step = np.hypot(out["x_m"].diff().to_numpy(), out["y_m"].diff().to_numpy())
    step[first] = 0.0
    path = pd.Series(step, index=out.index).groupby([out[k] for k in keys], sort=False).sum().to_numpy()
    along = (groups["along_m"].max() - groups["along_m"].min()).to_numpy()
    with np.errstate(divide="ignore", invalid="ignore"):
        speeds = {"along_m": np.where(duration > 0, along / duration, 0.0),
                  "x_m, y_m": np.where(duration > 0, path / duration, 0.0)}
    for column, v in speeds.items():
        if v.max() > MAX_PLAUSIBLE_SPEED:
            g = int(np.argmax(v))
            row = int(first_rows[g])
            c, tr, r = out.iloc[row][keys]
            raise ValueError(
                f"{source}: column(s) {column} give run {r} ({c}, {tr}, from {where(row)}) a speed of "
                f"{v[g]:.3g} m/s, implausible for a robot (> {MAX_PLAUSIBLE_SPEED:g} m/s): is {column} in "
                f"{_likely_unit(v[g], 1.0)}? expected metres")
    extent = np.hypot((groups["x_m"].max() - groups["x_m"].min()).to_numpy(),
                      (groups["y_m"].max() - groups["y_m"].min()).to_numpy())
    length = np.maximum(np.maximum(extent, along), 0.5)
    e = out["cross_track_m"].abs().to_numpy()
    run_of = groups.ngroup().to_numpy()
    excess = e / length[run_of]
    if excess.max() > 1:
        row = int(np.argmax(excess))
        c, tr, r = out.iloc[row][keys]
        raise ValueError(
            f"{source}: cross_track_m reaches {e[row]:.3g} at {where(row)}, more than run {r} ({c}, {tr}) is "
            f"long ({length[run_of[row]]:.3g} m): is it in mm or cm? likely {_likely_unit(excess.max(), 0.05)}; "
            "expected metres")


def write_trials(df: pd.DataFrame, path: str | Path) -> Path:
    """Write a trial table as CSV, atomically (a temporary file renamed into place)."""
    return write_csv_atomic(validate_trials(df), path, "%.4f")


def read_trials(path: str | Path = DEFAULT_TRIALS_PATH) -> pd.DataFrame:
    """Read and validate a trial table (CSV in the schema of :data:`COLUMNS`).

    Errors name the file and cite its own line numbers (1-based, header = line 1).
    """
    import io

    path = Path(path)
    if not path.exists() and not path.is_dir():
        raise FileNotFoundError(f"no trial table at {path}; run `rdkbook characterize` to make one")
    text = read_text_file(path, "trial table (CSV)")
    if not text.strip():
        raise ValueError(f"{path}: the file is empty")
    check_csv_delimiter(text.lstrip().splitlines()[0], str(path), COLUMNS)
    try:
        df = pd.read_csv(io.StringIO(text))
    except pd.errors.EmptyDataError:
        raise ValueError(f"{path}: the file is empty") from None
    except pd.errors.ParserError as exc:
        detail = str(exc).strip().splitlines()[-1]
        raise ValueError(f"{path}: not a well-formed CSV table ({detail})") from None
    lines = data_line_numbers(text)
    return validate_trials(df, source=str(path), lines=lines if len(lines) == len(df) else None)


def steady_runs(df: pd.DataFrame) -> pd.DataFrame:
    """The rows of the ``steady`` runs (all rows of a table without a ``protocol`` column)."""
    if "protocol" not in df.columns:
        return df
    return df[df["protocol"].astype(str) == "steady"]


def summarize_trials(df: pd.DataFrame) -> dict:
    """Table II and the tracking error per (controller, terrain).

    Only the ``steady`` runs count.  The speed of a run is its progress along the line per second
    after the first :data:`SPEED_SETTLE_TIME` seconds of its log (for runs with a run-up, the log
    starts at the line, so this is a steady speed), averaged over runs.  The RMS cross-track error
    is over every logged sample of every run.

    Returns
    -------
    dict
        ``{"runs": int, "speeds": {controller: {terrain: m/s}}, "rms_cross_track":
        {controller: {terrain: m}}, "max_cross_track": {…}}`` (``runs`` is the smallest number of
        runs of any combination).
    """
    df = steady_runs(validate_trials(df))
    speeds: dict = {}
    rms: dict = {}
    worst: dict = {}
    counts = []
    for (c, t), g in df.groupby(["controller", "terrain"], sort=False):
        per_run = []
        for _, r in g.groupby("run", sort=False):
            time = r["time_s"].to_numpy()
            along = r["along_m"].to_numpy()
            k = int(np.searchsorted(time, time[0] + SPEED_SETTLE_TIME))
            if k >= len(time) - 1:
                k = 0
            per_run.append((along[-1] - along[k]) / (time[-1] - time[k]))
        counts.append(len(per_run))
        e = g["cross_track_m"].to_numpy()
        speeds.setdefault(c, {})[t] = float(np.mean(per_run))
        rms.setdefault(c, {})[t] = float(np.sqrt(np.mean(e**2)))
        worst.setdefault(c, {})[t] = float(np.max(np.abs(e)))
    return {"runs": int(min(counts)), "speeds": speeds, "rms_cross_track": rms, "max_cross_track": worst}


def representative_runs(df: pd.DataFrame, controller: str, terrain: str, n: int = 10) -> list[int]:
    """Run ids of ``n`` representative runs of one (controller, terrain) for Fig. 4.

    The runs are ranked by their RMS cross-track error and the ones at the evenly spaced
    quantiles ``(i + ½)/n`` are taken (for ``n = 10``: the 5th, 15th, …, 95th percentile), so the
    ten show the whole spread, from the tidiest runs to the wildest, in proportion.
    """
    df = steady_runs(df)
    g = df[(df["controller"] == controller) & (df["terrain"] == terrain)]
    if g.empty:
        raise ValueError(f"no runs of controller {controller!r} on terrain {terrain!r} in the table")
    rms = g.groupby("run")["cross_track_m"].apply(lambda e: float(np.sqrt(np.mean(e**2)))).sort_values(kind="stable")
    n = min(n, len(rms))
    picks = np.minimum(((np.arange(n) + 0.5) / n * len(rms)).astype(int), len(rms) - 1)
    return [int(r) for r in rms.index[picks]]


def offset_trial(
    controller: str = "slow",
    offset: float = 0.3,
    heading: float = 0.0,
    *,
    length: float = 4.0,
    rise_time: float | None = None,
    max_heading_error: float | None = None,
    terrain: str = "carpet",
    seed: int = 0,
    noise: bool = True,
) -> pd.DataFrame:
    """A step response: start ``offset`` metres to the left of the line at ``heading`` [rad] and
    follow it for ``length`` metres (paper §III-C; notebook 03).

    ``rise_time`` and ``max_heading_error`` override the controller's ``t_r`` and ``θ_max``.
    Returns rows in the trial-table schema (``run`` = 0).
    """
    import dataclasses

    ctrl = controller_by_name(controller)
    changes = {}
    if rise_time is not None:
        changes["rise_time"] = rise_time
    if max_heading_error is not None:
        changes["max_heading_error"] = max_heading_error
    ctrl = dataclasses.replace(ctrl, **changes)
    logged = dataclasses.replace(RDK, log_interval=LOG_INTERVAL)
    robot = Hexapod(generator("step response", seed), logged, terrain_by_name(terrain), start=(0.0, offset, heading),
                    noise=noise)
    segment = Segment((0.0, 0.0), (length, 0.0), controller)
    follow_line(robot, segment, ctrl)
    traj = robot.trajectory()
    along, e, heading_error = line_errors(segment, traj.x, traj.y, traj.theta)
    return pd.DataFrame({
        "run": 0, "controller": controller, "terrain": terrain, "time_s": traj.t, "x_m": traj.x, "y_m": traj.y,
        "theta_rad": traj.theta, "along_m": along, "cross_track_m": e, "heading_error_rad": heading_error,
    })
