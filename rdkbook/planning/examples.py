"""The paper's three examples (§V-B, §V-C, §V-D; Figs. 7–9) and the μ sweeps that find their plans.

Each example is a map, a robot, a start and a goal.  Sweeping the risk weight μ of eq. 9 and
keeping the plans whose probability of success differs gives the distinct trade-offs between
time and safety, from fastest to safest; nothing is chosen by hand but the map.

- **Example 1** (Fig. 7): 4 × 4 m at 5 cm, the RDK's 0.50 × 0.40 m footprint, carpet and rocky
  terrain.  A wall with three openings: opening 1 low down, rocky for 1.4 m; opening 2 higher up,
  rocky only in its 0.4 m throat; opening 3 the way round above the wall.
- **Example 2** (Fig. 8): 6.5 × 5 m, a point robot, the four graded terrains; a thick wall with
  three gaps whose terrain gets easier to the right (toughest, tougher, tough); the last is also wider.
- **Example 3** (Fig. 9): 5 × 4 m, the RDK, executed with the 5 cm laser localisation (§V-D); a wall
  with a narrow rocky opening low down and a wide one above it, rocky only in the lower part of its
  throat; three plans of high, medium and low risk, executed on the simulator.

Every example charges corners as the controller executes them (:class:`rdkbook.planning.lattice.LatticeParams`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..risk.success import SuccessModel, load_success_model
from ..robot.controller import LOCALISATION_SIGMA
from .lattice import HEADING_ANGLES, POINT, RDK_FOOTPRINT, TURN_CONTROLLER, Footprint, LatticeParams
from .maps import Map, map_from_boxes
from .planner import Plan, Planner

__all__ = ["Example", "MODELS", "as_model", "example_1", "example_2", "example_3", "EXAMPLES", "MU_SWEEP", "sweep",
           "distinct_plans",
           "motion", "walking_time", "turning_time", "corner_turning_time", "crossing", "slow_length"]

#: The models a planner can promise with: ``"measured"`` prices every section as the trials measured it
#: (after a corner, the turn in place, after a change of controller); ``"paper"`` is the paper's model
#: (§IV-B): every section from steady state, turns without risk, eq. 7.
MODELS: tuple[str, ...] = ("measured", "paper")


def as_model(model: SuccessModel, kind: str) -> SuccessModel:
    """``model`` as ``kind`` of :data:`MODELS` reads it: ``"paper"`` keeps only its steady tables."""
    if kind not in MODELS:
        raise ValueError(f"model {kind!r} must be one of {', '.join(MODELS)}")
    return model.paper() if kind == "paper" else model


#: The μ values of the sweeps (0, then log-spaced up to 300).
MU_SWEEP: tuple[float, ...] = (0.0,) + tuple(float(round(v, 4)) for v in np.geomspace(0.1, 300.0, 60))


@dataclass(frozen=True)
class Example:
    """A planning problem of the paper's §V.

    Attributes
    ----------
    name : str
    map : Map
        The map the robot plans on (obstacles already buffered when ``margin > 0``).
    world : Map
        The map the robot is executed on (unbuffered obstacles).
    start, goal : (x, y, θ)
        [m, m, rad].
    footprint : Footprint
    params : LatticeParams
    margin : float
        Obstacle buffer [m] (§V-D).
    description : str
    localisation_sigma : float
        Position-estimate error [m] when the plans are executed: 0 (ground truth, as in the
        characterisation trials) for Examples 1–2, the laser localisation's 5 cm for Example 3.
    success_table : str
        The success table in ``data/`` the example plans with: ``success.csv`` (trials steered by
        ground truth, the paper's Vicon) or ``success_laser.csv`` (trials steered by the 5 cm
        laser localisation, for Example 3).
    wall : (float, float) or None
        The x-extent [m] of the wall whose openings the paper's story tells apart (Examples 1 and 3;
        :mod:`rdkbook.course.story`), or ``None``.
    """

    name: str
    map: Map
    world: Map
    start: tuple[float, float, float]
    goal: tuple[float, float, float]
    footprint: Footprint
    params: LatticeParams
    margin: float
    description: str
    localisation_sigma: float = 0.0
    success_table: str = "success.csv"
    wall: tuple[float, float] | None = None

    def model(self, kind: str = "measured") -> SuccessModel:
        """The example's success model (:attr:`success_table`, a file of ``data/`` or a path), as
        ``kind`` of :data:`MODELS` reads it."""
        from pathlib import Path

        from ..risk.success import DEFAULT_SUCCESS_PATH

        path = Path(self.success_table)
        model = load_success_model(path if path.is_absolute() or path.exists() else
                                   DEFAULT_SUCCESS_PATH.parent / self.success_table)
        return as_model(model, kind)

    def planner(self, model: SuccessModel | str | None = None, params: LatticeParams | None = None) -> Planner:
        """A :class:`~rdkbook.planning.planner.Planner` for this example: with ``model`` (a
        :class:`~rdkbook.risk.success.SuccessModel`, or a kind of :data:`MODELS` of the example's own
        table; default ``"measured"``)."""
        if model is None or isinstance(model, str):
            model = self.model(model or "measured")
        return Planner(self.map, self.footprint, model, self.params if params is None else params)


def example_1() -> Example:
    """Example 1 (§V-B, Fig. 7): 4 × 4 m, RDK footprint, carpet and rocky, plans from fastest to safest.

    A wall (x = 1.6–2.4 m) with three openings, numbered from the bottom: opening 1 (y = 0.85–1.45 m)
    on the direct route, rocky for 1.4 m (x = 1.3–2.7 m, the wall and 0.3 m either side of it);
    opening 2 (y = 1.6–2.2 m) a little higher, rocky only in its 0.4 m throat; opening 3 the way round
    above the wall (y > 2.8 m), carpet and 1.2 m wide.  Both narrow openings are 0.6 m wide, 10 cm
    more than the robot.  Start and goal face 45° up and 45° down, so every route has corners.

    Planned with the paper's model (``model="paper"``), the μ sweep gives the paper's five plans
    (§V-B): (1) the fastest, through opening 1 2.5 cm from the block below it; (2) through the middle of
    opening 1; (3) the slow controller through opening 1; (4) the slow controller through opening 2,
    whose rocky section is shorter; (5) the way round, far from every obstacle.
    """
    obstacles = [
        (1.6, 2.4, 0.0, 0.85),    # below opening 1: the obstacle the fastest plan grazes
        (1.6, 2.4, 1.45, 1.6),    # between openings 1 and 2
        (1.6, 2.4, 2.2, 2.8),     # above opening 2; the way round (y > 2.8 m) is open
    ]
    patches = [
        ("rocky", (1.3, 2.7, 0.85, 1.45)),  # opening 1: a 1.4 m rocky stretch
        ("rocky", (1.8, 2.2, 1.6, 2.2)),    # opening 2: only its 0.4 m throat is rocky
    ]
    m = map_from_boxes(4.0, 4.0, 0.05, ("carpet", "rocky"), obstacles, patches, name="example_1")
    up, down = float(HEADING_ANGLES[2]), float(HEADING_ANGLES[-2])
    return Example("example_1", m, m, (0.475, 0.725, up), (3.525, 0.725, down), RDK_FOOTPRINT,
                   LatticeParams(), 0.0,
                   "4 × 4 m, 5 cm, 22.5°, RDK footprint; a wall with opening 1 (0.6 m, rocky for 1.4 m), opening 2 "
                   "(0.6 m, rocky in its 0.4 m throat) and the way round above it (opening 3); start and goal at ±45°; "
                   "corners cost what the controller does", wall=(1.6, 2.4))


def example_2() -> Example:
    """Example 2 (§V-C, Fig. 8): 6.5 × 5 m, a point robot, four graded terrains, gaps safer to the right."""
    wall = (2.0, 3.0)
    # gaps (x0, x1) from left to right: the roughest terrain on the left; the last gap also wider
    gaps = [(1.4, 1.55), (3.4, 3.55), (5.3, 5.55)]
    terrains = ("easy", "tough", "tougher", "toughest")
    rough = [("toughest", 0.3), ("tougher", 0.3), ("tough", 0.3)]
    obstacles, patches = [], []
    edges = [0.0] + [x for g in gaps for x in g] + [6.5]
    for x0, x1 in zip(edges[0::2], edges[1::2]):
        if x1 > x0:
            obstacles.append((x0, x1, *wall))
    for (x0, x1), (terrain, reach) in zip(gaps, rough):
        if reach > 0:
            patches.append((terrain, (x0 - 0.3, x1 + 0.3, wall[0] - reach, wall[1] + reach)))
    m = map_from_boxes(6.5, 5.0, 0.05, terrains, obstacles, patches, name="example_2")
    # the goal faces back along the top: every route is a U through one of the gaps
    return Example("example_2", m, m, (0.5, 0.5, 0.0), (0.5, 4.5, math.pi), POINT, LatticeParams(), 0.0,
                   "6.5 × 5 m, point robot, easy < tough < tougher < toughest; a 1 m thick wall with three gaps "
                   "of easier terrain to the right (toughest, tougher, tough), the last one also wider; the success "
                   "table scored for a point (e′ = |e|)", success_table="success_point.csv")


def example_3() -> Example:
    """Example 3 (§V-D, Fig. 9): 5 × 4 m, RDK footprint, executed with the 5 cm laser localisation.

    A 0.3 m wall (x = 2.5–2.8 m) with two openings, numbered from the bottom: opening 1 (y = 1.2–1.8 m,
    0.6 m wide) on the shortest route, rocky for 0.75 m (x = 2.275–3.025 m, the wall and 22.5 cm
    either side); opening 2 (y = 2.0–3.2 m, 1.2 m wide) higher up, rocky only in the lower part of its
    throat (x = 2.5–2.8 m, y = 2.0–2.5 m) and carpet above it.  Start and goal face 45° up and 45°
    down, so every route climbs, crosses the wall and descends through two corners.  Planned on the
    world itself with the success table of trials steered by the same localisation
    (``success_laser.csv``) instead of the paper's 5 cm obstacle buffer and ground-truth trials
    (notebook 08 compares the two).

    Planned with the paper's model (``model="paper"``), the μ sweep gives the paper's three routes
    (§V-D): high risk, the fast controller throughout across the rock of the narrow opening 1;
    medium risk, a longer route through the rocky lower part of opening 2, the slow controller on its
    rock beside the obstacle below; low risk, through the carpet above the rock of opening 2, the
    longest route and no rock at all.  Opening 1 is narrow so that slowing down in it buys less
    safety per second than the detour does.
    """
    obstacles = [
        (2.5, 2.8, 0.0, 1.2),     # below opening 1
        (2.5, 2.8, 1.8, 2.0),     # between openings 1 and 2
        (2.5, 2.8, 3.2, 4.0),     # above opening 2
    ]
    patches = [("rocky", (2.275, 3.025, 1.2, 1.8)),   # opening 1 is rocky for 0.75 m
               ("rocky", (2.5, 2.8, 2.0, 2.5))]       # the lower part of opening 2's throat is rocky
    world = map_from_boxes(5.0, 4.0, 0.05, ("carpet", "rocky"), obstacles, patches, name="example_3")
    up, down = float(HEADING_ANGLES[2]), float(HEADING_ANGLES[-2])
    return Example("example_3", world, world, (0.525, 0.975, up), (4.475, 0.975, down), RDK_FOOTPRINT,
                   LatticeParams(), 0.0,
                   "5 × 4 m, 5 cm, RDK footprint; a wall with opening 1 (0.6 m, rocky for 0.75 m) low down and "
                   "opening 2 (1.2 m, rocky in the lower half of its throat, carpet above) higher up; executed with "
                   "the 5 cm laser localisation and planned with the success table of trials steered by it; corners "
                   "cost what the controller does",
                   localisation_sigma=LOCALISATION_SIGMA, success_table="success_laser.csv", wall=(2.5, 2.8))


EXAMPLES = {"example_1": example_1, "example_2": example_2, "example_3": example_3}


def walking_time(plan: Plan) -> float:
    """Time on straight segments [s] — the ``t`` of eq. 9 when turns are free."""
    return float(sum(s.time for s in plan.segments if s.controller != TURN_CONTROLLER))


def turning_time(plan: Plan) -> float:
    """Time spent turning in place [s]."""
    return float(sum(s.time for s in plan.segments if s.controller == TURN_CONTROLLER))


def corner_turning_time(plan: Plan, params: LatticeParams | None = None) -> float:
    """Time [s] the hybrid controller turns in place when it follows ``plan``'s lines (§III-C).

    The controller turns in place only while its heading error exceeds ``θ_max`` and takes the rest
    of a turn while walking, so each change of heading ``Δθ`` between consecutive lines (and from the
    start pose to the first line) costs :meth:`rdkbook.planning.lattice.LatticeParams.corner_time`.
    For a plan with charged corners this is :func:`turning_time`; for the paper's free turns, which
    :func:`turning_time` counts through their whole angle at the turn-in-place rate, it is what the
    corners the robot actually makes cost.

    Parameters
    ----------
    plan : Plan
        A plan that found a path.
    params : LatticeParams, optional
        ``θ_max``, turn rate and overhead (default ``LatticeParams()``).
    """
    from .lines import plan_segments

    params = params or LatticeParams()
    headings = [plan.start[2]] + [line.heading for line in plan_segments(plan)]
    turns = [abs(math.remainder(b - a, 2 * math.pi)) for a, b in zip(headings, headings[1:])]
    return float(np.sum(params.corner_time(np.array(turns, dtype=float))))


def sweep(planner: Planner, start, goal, mus=MU_SWEEP) -> list[tuple[float, Plan]]:
    """Plan for every μ (ARA* to ε = 1); unreachable goals are kept as plans with ``found=False``."""
    return [(float(mu), planner.plan(start, goal, mu)) for mu in mus]


def motion(plan: Plan) -> tuple:
    """What the robot would do: the plan's merged straight lines and their controllers (rounded to
    a millimetre).  Two plans with the same motion differ only in how the lattice cut the lines into
    edges, which changes how their clearance, and so their P, is accounted for."""
    from .lines import plan_segments

    return tuple((round(s.start[0], 3), round(s.start[1], 3), round(s.end[0], 3), round(s.end[1], 3), s.controller)
                 for s in plan_segments(plan))


def distinct_plans(results, p_tolerance: float = 0.02) -> list[tuple[float, Plan]]:
    """The distinct plans of a μ sweep, from fastest to safest.

    Sweeping μ upwards, an optimal plan's probability of success never falls and its time never
    falls (eq. 9).  A plan is kept when its probability differs from the last kept one by more than
    ``p_tolerance`` and it moves differently (:func:`motion`); a plan with the same motion as the last
    kept one but a better-accounted P (finer edges near an obstacle) replaces it.  Each plan is kept
    with the μ that produced it.
    """
    kept: list[tuple[float, Plan]] = []
    for mu, plan in sorted(results, key=lambda r: r[0]):
        if not plan.found:
            continue
        if kept and motion(plan) == motion(kept[-1][1]):
            if plan.p_success > kept[-1][1].p_success:
                kept[-1] = (mu, plan)
            continue
        if not kept or abs(plan.p_success - kept[-1][1].p_success) > p_tolerance:
            kept.append((mu, plan))
    return kept


def crossing(plan: Plan, x: float) -> float | None:
    """The ``y`` at which the plan first crosses the vertical line at ``x`` (which gap of a vertical
    wall it uses, as in Examples 1 and 3); ``None`` if it never does."""
    for s in plan.segments:
        (x0, y0, _), (x1, y1, _) = s.start, s.end
        if x0 != x1 and (x0 - x) * (x1 - x) <= 0:
            return y0 + (x - x0) * (y1 - y0) / (x1 - x0)
    return None


def slow_length(plan: Plan, x_range=(-math.inf, math.inf)) -> float:
    """Length [m] of the plan's slow-controller segments whose midpoint lies in ``x_range``."""
    total = 0.0
    for s in plan.segments:
        if s.controller == "slow" and x_range[0] <= (s.start[0] + s.end[0]) / 2 <= x_range[1]:
            total += s.length
    return total
