"""Executing plans on the simulated RDK, and Monte Carlo over many executions (paper §V-D, Fig. 9).

A plan's straight segments are followed one after the other by their planned controllers (the
hybrid line-following controllers of :mod:`rdkbook.robot.controller`, which turn in place at corners), on
the map's terrain, among the map's obstacles as pymunk shapes, following a position estimate.  A run
**fails** when the robot touches an obstacle.  The estimate comes from one of :data:`LOCALISATIONS`:

- ``"gaussian"`` (default, the paper's assumption): the laser localisation as a wandering error of
  about 5 cm (§V-D; :class:`rdkbook.robot.controller.Localisation`);
- ``"laser"``: the simulated URG-04LX and a Monte Carlo localiser on the map's occupancy grid at
  10 Hz (:mod:`rdkbook.robot.localiser`), whose error depends on where the robot is (§VI); its
  draws come from the ``localisation`` stream of ``(stream, seed, run)``, so the robot's dynamics
  noise is the same as with the Gaussian error;
- ``"none"``: the ground truth.

Monte Carlo takes any :class:`concurrent.futures.Executor` (default: a local process pool).  Every
run's random generators come from the ``execution`` stream of ``(stream, seed, run)`` alone
(:mod:`rdkbook.seeding`; ``stream`` names the use, e.g. one plan of one study, so that no two plans
or studies draw the same noise), so the results depend neither on the executor nor on the number of
workers nor on the order in which runs finish.  To use a cluster, pass
e.g. a Dask distributed client's ``get_executor()``.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from ..planning.lines import plan_segments
from ..planning.maps import Map
from ..robot.controller import LOCALISATION_SIGMA, follow_segments
from ..robot.localiser import LaserLocalisation, LocaliserParams, likelihood_field
from ..robot.vehicle import Hexapod, Trajectory
from ..seeding import spawn

__all__ = [
    "Execution",
    "LOCALISATIONS",
    "execute_segments",
    "execute_plan",
    "execute_batch",
    "monte_carlo",
]


@dataclass(frozen=True)
class Execution:
    """One execution of a plan.

    Attributes
    ----------
    run : int
    success : bool
        Reached the end of the plan without touching an obstacle.
    collided : bool
    completed : bool
        Passed the end of every segment (possibly after a touch, if not stopped).
    time : float
        Execution time [s] (to the end, or to the first touch).
    lines_completed : int
        How many of the executed lines (:func:`rdkbook.planning.lines.plan_lines`) the robot passed the end of: a failed
        run failed on line ``lines_completed`` (counted from 0).
    end_pose : (float, float, float)
        Ground-truth ``(x, y, θ)`` [m, m, rad] at the end of the run: where a failed run touched.
    trajectory : Trajectory or None
        The logged ground-truth poses, when kept.
    localisation_error : float
        With the laser localiser: the largest distance [m] between estimate and truth at a scan
        (NaN otherwise).
    lost : bool
        With the laser localiser: that error exceeded
        :attr:`rdkbook.robot.localiser.LocaliserParams.lost_distance` (the localiser lost the robot).
    localisation_log : LocalisationLog or None
        With the laser localiser and ``keep_trajectory``: its estimate at every scan.
    """

    run: int
    success: bool
    collided: bool
    completed: bool
    time: float
    lines_completed: int = 0
    end_pose: tuple[float, float, float] = (math.nan, math.nan, math.nan)
    trajectory: Trajectory | None = None
    localisation_error: float = math.nan
    lost: bool = False
    localisation_log: object = None


#: The position estimates an execution can follow (see the module docstring).
LOCALISATIONS = ("gaussian", "laser", "none")

_FIELDS: dict[int, tuple[Map, np.ndarray]] = {}


def _likelihood_field(world: Map) -> np.ndarray:
    """The likelihood field of ``world``'s grid, computed once per map object in a process."""
    hit = _FIELDS.get(id(world))
    if hit is None or hit[0] is not world:
        if len(_FIELDS) > 16:
            _FIELDS.clear()
        hit = _FIELDS[id(world)] = (world, likelihood_field(world.obstacle, world.resolution))
    return hit[1]


def _run_rngs(stream: str, seed: int, run: int) -> tuple[np.random.Generator, np.random.Generator]:
    dynamics, pose = spawn("execution", stream, seed, run, n=2)
    return dynamics, pose


def execute_segments(
    segments,
    world: Map,
    start,
    *,
    seed: int = 0,
    run: int = 0,
    stream: str = "",
    localisation_sigma: float = LOCALISATION_SIGMA,
    keep_trajectory: bool = True,
    controllers=None,
    localisation: str = "gaussian",
    localiser: LocaliserParams | None = None,
) -> Execution:
    """Follow ``segments`` on ``world`` from ``start = (x, y, θ)`` once.

    The robot's dynamics noise and its localisation errors come from two generators spawned from
    the ``execution`` stream of ``(stream, seed, run)`` (:mod:`rdkbook.seeding`).  The world ends at the map's edge (:meth:`rdkbook.planning.maps.Map.obstacles`).
    ``controllers``: controllers by name (default :data:`rdkbook.robot.controller.CONTROLLERS`), e.g.
    with another turn-in-place gait.  ``localisation``: one of :data:`LOCALISATIONS`
    (``localisation_sigma`` is the Gaussian's; ``localiser`` the laser localiser's settings).
    """
    if not segments:
        raise ValueError("no segments to execute")
    if not (math.isfinite(localisation_sigma) and localisation_sigma >= 0):
        raise ValueError(f"localisation_sigma={localisation_sigma!r} m must be ≥ 0")
    if localisation not in LOCALISATIONS:
        raise ValueError(f"localisation={localisation!r}; expected one of {', '.join(LOCALISATIONS)}")
    dynamics, pose = _run_rngs(stream, seed, run)
    robot = Hexapod(dynamics, terrain=world.terrain_map(), obstacles=world.obstacles(), start=tuple(start))
    estimator = None
    if localisation == "laser":
        estimator = LaserLocalisation(world.obstacle, world.resolution, tuple(start),
                                      spawn("localisation", stream, seed, run, n=3),
                                      localiser if localiser is not None else LocaliserParams(),
                                      field=_likelihood_field(world))
    sigma = localisation_sigma if localisation == "gaussian" else 0.0
    result = follow_segments(robot, segments, localisation_sigma=sigma, pose_rng=pose,
                             stop_on_contact=True, controllers=controllers, localisation=estimator)
    x, y, theta = robot.pose
    error, lost, log = math.nan, False, None
    if estimator is not None:
        errors = estimator.log.errors()
        error, lost = float(errors.max()), estimator.lost
        log = estimator.log if keep_trajectory else None
    return Execution(run, result.success, result.collided, result.completed, robot.time,
                     sum(s.completed for s in result.segments), (float(x), float(y), float(theta)),
                     result.trajectory if keep_trajectory else None, error, lost, log)


def execute_plan(plan, world: Map, **kwargs) -> Execution:
    """Execute a :class:`rdkbook.planning.planner.Plan` once (see :func:`execute_segments`)."""
    return execute_segments(plan_segments(plan), world, plan.start, **kwargs)


def execute_batch(segments, world: Map, start, runs, *, localisation: str = "gaussian",
                  localiser: LocaliserParams | None = None, **kwargs) -> list[Execution]:
    """Follow ``segments`` once for each run number in ``runs``, every robot in one pymunk ``Space``
    (:func:`rdkbook.execution.batched.rollouts`; ``kwargs`` those of :func:`execute_segments` but
    ``run``): the same :class:`Execution` s as ``[execute_segments(segments, world, start, run=r, …)
    for r in runs]``, to the bit.

    ``localisation`` is ``"gaussian"`` or ``"none"``: the batch has no laser localiser, so
    ``"laser"`` raises ``ValueError`` (execute those runs one robot at a time); ``localiser``, the
    laser's settings, is unused, as in :func:`execute_segments` without the laser."""
    _check_batched_localisation(localisation)
    from .batched import rollouts

    kwargs.setdefault("keep_trajectory", False)
    if localisation == "none":
        kwargs["localisation_sigma"] = 0.0
    return [Execution(*fields) for fields in rollouts(segments, world, start, runs, **kwargs)]


def _check_batched_localisation(localisation: str) -> None:
    """The batched engine's localisations: every one of :data:`LOCALISATIONS` but the laser's."""
    if localisation not in LOCALISATIONS:
        raise ValueError(f"localisation={localisation!r}; expected one of {', '.join(LOCALISATIONS)}")
    if localisation == "laser":
        raise ValueError("engine='batched' cannot execute localisation='laser' (the laser localiser runs one "
                         "robot at a time): use engine='robot', or localisation='gaussian' or 'none'")


def _batch(segments, world, start, stream, seed, runs, localisation_sigma, keep, controllers=None,
           localisation="gaussian", localiser=None, engine: str = "robot") -> list[Execution]:
    if engine == "batched":
        return execute_batch(segments, world, start, runs, seed=seed, stream=stream,
                             localisation_sigma=localisation_sigma, keep_trajectory=keep, controllers=controllers,
                             localisation=localisation, localiser=localiser)
    return [execute_segments(segments, world, start, seed=seed, run=r, stream=stream,
                             localisation_sigma=localisation_sigma, keep_trajectory=keep, controllers=controllers,
                             localisation=localisation, localiser=localiser)
            for r in runs]


def monte_carlo(
    plan,
    world: Map,
    runs: int = 100,
    *,
    seed: int = 0,
    stream: str = "",
    localisation_sigma: float = LOCALISATION_SIGMA,
    executor: Executor | None = None,
    jobs: int | None = None,
    keep_trajectories: bool = False,
    batch: int = 10,
    controllers=None,
    localisation: str = "gaussian",
    localiser: LocaliserParams | None = None,
    engine: str = "robot",
) -> list[Execution]:
    """Execute a plan ``runs`` times with independent noise (paper §V-D; Fig. 9 panel 4).

    Parameters
    ----------
    plan : rdkbook.planning.planner.Plan
    world : Map
        The map the plan runs on (terrain and obstacles).
    runs : int
    seed : int
    stream : str
        Run ``r`` draws from the ``execution`` stream of ``(stream, seed, r)`` only: name the use
        (a study and its plan) so that no two uses share noise.
    localisation_sigma : float
        Position-estimate error [m].
    executor : concurrent.futures.Executor, optional
        Where to run; default a local process pool with ``jobs`` workers (all cores).  ``jobs=1``
        without an executor runs in this process.
    keep_trajectories : bool
        Keep every run's logged poses.
    batch : int
        Runs per submitted task; with ``engine="batched"``, the robots that share one ``Space``.
    controllers : dict, optional
        Controllers by name (default :data:`rdkbook.robot.controller.CONTROLLERS`).
    localisation : str
        One of :data:`LOCALISATIONS` (default ``"gaussian"``, the paper's assumption).
    localiser : LocaliserParams, optional
        The laser localiser's settings.
    engine : {"robot", "batched"}
        ``"robot"`` (the default, the reference): each run its own robot in its own ``Space``
        (:func:`execute_segments`); ``"batched"``: the ``batch`` runs of a task together in one
        ``Space``, their legs' forces computed at once (:mod:`rdkbook.execution.batched`), the same
        executions run for run.  The batch has no laser localiser: ``engine="batched"`` with
        ``localisation="laser"`` raises ``ValueError``.

    Returns
    -------
    list of Execution
        In run order, whatever order they finished in.
    """
    if runs < 1:
        raise ValueError(f"runs={runs} must be at least 1")
    if localisation not in LOCALISATIONS:
        raise ValueError(f"localisation={localisation!r}; expected one of {', '.join(LOCALISATIONS)}")
    if batch < 1:
        raise ValueError(f"batch={batch} must be at least 1")
    if engine not in ("robot", "batched"):
        raise ValueError(f"engine={engine!r} must be 'robot' or 'batched'")
    if engine == "batched":
        _check_batched_localisation(localisation)
    segments = plan_segments(plan)
    groups = [list(range(i, min(i + batch, runs))) for i in range(0, runs, batch)]
    args = (segments, world, tuple(plan.start), stream, seed)
    if executor is None and jobs == 1:
        out = [e for g in groups for e in _batch(*args, g, localisation_sigma, keep_trajectories, controllers,
                                                      localisation, localiser, engine)]
    else:
        own = executor is None
        pool = ProcessPoolExecutor(max_workers=jobs or os.cpu_count() or 1) if own else executor
        try:
            futures = [pool.submit(_batch, *args, g, localisation_sigma, keep_trajectories, controllers,
                                   localisation, localiser, engine) for g in groups]
            out = [e for f in futures for e in f.result()]
        finally:
            if own:
                pool.shutdown()
    return sorted(out, key=lambda e: e.run)
