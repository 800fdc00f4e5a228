"""What a plan promises: its P with everything the trials measured, along the lines the robot follows.

The search prices each lattice edge on its own (eq. 9): a state does not remember the controller it
came with, nor on which side of the path an obstacle lies, nor how far back the last corner was, so
the edge costs use one clearance δ for both sides (the nearest collision in any direction), the
post-corner table for the exit after every corner and the turn table for every turn.  Once a plan is
found, its **promise** — the ``P`` it reports, eq. 7 over its segments — is computed along the whole
plan, as the robot will execute it (:func:`rdkbook.planning.lines.plan_lines`, :func:`line_starts`):

- **transients are replayed.**  A corner's turn in place, and the first ``L`` after a corner or a
  change of controller, are priced by placing the trials' own runs there — every logged centre and
  heading, in the corner's frame — and counting those whose outline never overlaps an obstacle
  (:func:`replay_turn`, :func:`window_survival`).  The runs are those of the same situation: a lone
  corner, a corner in an **arc** or a **zig-zag** of corners less than ``L`` apart (the robot arrives
  still in the last one's transient, and along an arc of short lines it cuts wide, outwards; a corner
  between 0.5 m and ``L`` after the last mixes the chain runs with the lone corners' by where between
  the two measured gaps it lies, :func:`chain_weight`; from the fourth corner in a row turning the same
  way, the ``longarc`` runs), a turn from rest at the plan's start, a switch from the other controller.
  The walk after a turn replays the runs that came through that turn here (:data:`EXIT_RUNS`): the
  robots that collided in the turn never walk its exit.  Nor do the robots that could not have
  reached the corner: a run whose arrival, moved back :data:`APPROACH` along the way in, overlaps an
  obstacle there prices neither the turn nor the exit (:func:`approach_collisions`; a turn after a
  squeeze had promised 0.44 where 0.94 of the robots that arrived came through).  The first corner after a turn
  from rest is replayed from where the ``start`` runs were that far along (:func:`arrival_offsets`):
  walking off ``θ_max`` short of its line, the robot reaches it off the line;
- **new ground**: where a line runs onto other ground (a rocky patch, or off it) after at least ``L`` of
  the last, its first ``L`` there replays the ``enter`` runs (:func:`_entry_pieces`), whose run-up
  walked the other ground: the robot brings that ground's cross-track error with it, onto rocks
  better centred than in their middle, off them worse than in the middle of the carpet;
- **the rest of a line** is priced with the two-sided steady table
  ``P(S̃(L); δ_left, δ_right)`` (:meth:`rdkbook.risk.success.SuccessModel.sided_p`) :data:`HAZARD_STEP`
  at a time, each step at its own least room on either side (:func:`sideways_room`), and wherever the
  corridor narrows, times the chance of being inside the narrower one
  (:meth:`rdkbook.risk.success.SuccessModel.sided_entry_p`), which eq. 7's conditional factors leave out.

A model without two-sided tables (the paper's, :meth:`rdkbook.risk.success.SuccessModel.paper`)
promises what the search priced.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np

from ..risk.success import CORNER_KINDS
from .lattice import HEADING_ANGLES, TURN_CONTROLLER, nearest_heading
from .lines import plan_lines

__all__ = ["SIDE_REACH", "SIDE_STEP", "HAZARD_STEP", "TURNED", "sideways_room", "replay_turn", "arrival_offsets",
           "window_survival", "CHAIN_TRIALS_GAP", "chain_weight", "CHAINED", "LONG_ARC_AFTER", "ARC_TRIALS_EARLIER",
           "long_arc_weight", "chain_depth_weight", "transient_mixture", "EXIT_RUNS", "turn_collisions",
           "APPROACH", "APPROACH_STEP", "approach_collisions",
           "Piece", "LineStart",
           "line_starts",
           "promise_pieces", "promised_turns", "promised_segments"]

#: The farthest a side's room is measured [m]: the two-sided tables are constant beyond it.
SIDE_REACH = 0.6
#: The step [m] of the points along a segment, and of the sideways scan, at which room is measured.
SIDE_STEP = 0.01


def sideways_room(cspace, points, heading: float, side: int, reach: float = SIDE_REACH,
                  step: float = SIDE_STEP) -> np.ndarray:
    """How far [m] the robot at each of ``points`` (``(n, 2)``, metres) and the lattice heading
    nearest ``heading`` can be pushed sideways — to its left (``side = 1``) or right (``side = −1``),
    perpendicular to the heading — before it collides or leaves the map (scanned every ``step`` up to
    ``reach``).  0 where the point itself collides."""
    if side not in (1, -1):
        raise ValueError(f"side={side!r} must be 1 (left) or -1 (right)")
    k = nearest_heading(heading)
    theta = float(HEADING_ANGLES[k])
    normal = np.array([-math.sin(theta), math.cos(theta)]) * side
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    offsets = np.arange(0.0, reach + step / 2, step)
    xy = points[:, None, :] + offsets[None, :, None] * normal
    m = cspace.map
    cols = np.floor(xy[..., 0] / m.resolution + 1e-9).astype(np.int64)
    rows = np.floor(xy[..., 1] / m.resolution + 1e-9).astype(np.int64)
    off = (rows < 0) | (rows >= m.shape[0]) | (cols < 0) | (cols >= m.shape[1])
    hit = off | cspace.collision[k, _within(rows, m.shape[0]), _within(cols, m.shape[1])]
    first = np.argmax(hit, axis=1)
    return np.where(hit.any(axis=1), offsets[first], reach)


def _within(index: np.ndarray, size: int) -> np.ndarray:
    """Cell indices clipped to ``0 … size − 1`` (``np.clip``'s result, by two ufuncs: ``np.clip`` on
    integers checks their type's limits in Python on every call, a fifth of a promise's time)."""
    return np.minimum(np.maximum(index, 0), size - 1)


def _outline(footprint, step: float = 0.02) -> np.ndarray:
    """Points along a footprint's outline in its own frame (``(1, 2)`` zeros for a point robot; a
    read-only array, made once per footprint and step)."""
    return _outline_of(float(footprint.length), float(footprint.width), float(step))


@functools.lru_cache(maxsize=32)
def _outline_of(length: float, width: float, step: float) -> np.ndarray:
    out = _outline_points(length, width, step)
    out.flags.writeable = False
    return out


def _outline_points(length: float, width: float, step: float) -> np.ndarray:
    a, b = length / 2, width / 2
    if a == 0 and b == 0:
        return np.zeros((1, 2))
    us = np.linspace(-a, a, max(2, int(math.ceil(2 * a / step)) + 1))
    vs = np.linspace(-b, b, max(2, int(math.ceil(2 * b / step)) + 1))
    return np.vstack([np.column_stack([us, np.full_like(us, -b)]), np.column_stack([us, np.full_like(us, b)]),
                      np.column_stack([np.full_like(vs, -a), vs]), np.column_stack([np.full_like(vs, a), vs])])


def _poses_collide(m, footprint, x, y, theta) -> np.ndarray:
    """Whether the footprint at each pose overlaps an obstacle cell or leaves the map (its outline's
    points, at the pose's own heading, in the map's cells): :func:`_outline_collides` for the poses
    whose cell lies near an obstacle or the map's edge (:func:`_near_obstacles`), ``False`` for the
    others, which no outline point can reach (``tests/planning/test_promise.py`` holds the two equal)."""
    outline = _outline(footprint)
    x, y, theta = np.asarray(x, dtype=float), np.asarray(y, dtype=float), np.asarray(theta, dtype=float)
    reach = float(np.sqrt((outline ** 2).sum(axis=1)).max())
    near = _near_obstacles(m, int(math.ceil(reach / m.resolution)) + 1)
    cols = np.floor(x / m.resolution + 1e-9).astype(np.int64)
    rows = np.floor(y / m.resolution + 1e-9).astype(np.int64)
    off = (rows < 0) | (rows >= m.shape[0]) | (cols < 0) | (cols >= m.shape[1])
    maybe = np.flatnonzero(off | near[_within(rows, m.shape[0]), _within(cols, m.shape[1])])
    out = np.zeros(len(x), dtype=bool)
    if maybe.size:
        out[maybe] = _outline_collides(m, outline, x[maybe], y[maybe], theta[maybe])
    return out


#: The maps' near-obstacle masks (:func:`_near_obstacles`), by their obstacle grids (read-only arrays:
#: a map is never changed in place), each entry beside a weak reference that tells a reused id apart.
_NEAR: dict = {}


def _near_obstacles(m, cells: int) -> np.ndarray:
    """Which cells of map ``m`` have an obstacle cell, or the map's edge, within ``cells`` cells in
    either direction (a square box: a pose whose outline reaches no farther than that from its cell
    cannot collide elsewhere).  Box sums of an integral image, remembered per map."""
    key = (id(m.obstacle), cells)
    hit = _NEAR.get(key)
    if hit is not None and hit[0]() is m.obstacle:
        return hit[1]
    import weakref

    blocked = np.pad(m.obstacle, cells + 1, constant_values=True).astype(np.int32)
    integral = blocked.cumsum(axis=0).cumsum(axis=1)
    w = 2 * cells + 1
    box = integral[w:, w:] - integral[:-w, w:] - integral[w:, :-w] + integral[:-w, :-w]
    near = box[: m.shape[0], : m.shape[1]] > 0
    if len(_NEAR) > 64:
        _NEAR.clear()
    _NEAR[key] = (weakref.ref(m.obstacle), near)
    return near


def _outline_collides(m, outline, x, y, theta) -> np.ndarray:
    """Whether the outline's points (``outline``, in the robot's frame) at each pose fall on an obstacle
    cell or off the map: every point of every pose looked up."""
    c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
    px = x[:, None] + outline[None, :, 0] * c - outline[None, :, 1] * s
    py = y[:, None] + outline[None, :, 0] * s + outline[None, :, 1] * c
    cols = np.floor(px / m.resolution + 1e-9).astype(np.int64)
    rows = np.floor(py / m.resolution + 1e-9).astype(np.int64)
    off = (rows < 0) | (rows >= m.shape[0]) | (cols < 0) | (cols >= m.shape[1])
    hit = off | m.obstacle[_within(rows, m.shape[0]), _within(cols, m.shape[1])]
    return hit.any(axis=1)


def replay_turn(cspace, corner, heading_in: float, heading_out: float, paths, arrival=None) -> float:
    """The fraction of the corner runs ``paths`` (:class:`rdkbook.risk.success.TurnPaths`) whose turn,
    replayed at ``corner`` — each logged centre and heading of the run, from arriving to the end of
    its turn, placed in the corner's frame (the new line along ``heading_out``, the outside of the
    turn to its side) — never makes the robot's outline, at the run's own heading, overlap an
    obstacle or leave the map.

    ``arrival`` (optional, ``(k,)`` [m]): where the robot arrives, off the line it came along (to its
    left, positive), when it is still in an earlier transient there (:func:`arrival_offsets`): the
    runs are replayed in ``max(runs, k)`` pairs, run ``i mod runs`` shifted by offset ``i mod k``."""
    if arrival is None or len(arrival) == 0 or not paths.runs:
        collided = turn_collisions(cspace, corner, heading_in, heading_out, paths)
        return float(1.0 - collided.mean()) if paths.runs else 1.0
    mirror, theta, x0, y0 = _placed_at(corner, heading_in, heading_out, paths)
    pairs, shift, of_run = _arrival_shifts(paths.run, paths.runs, x0 - corner[0], y0 - corner[1], arrival, heading_in)
    collided = np.zeros(pairs, dtype=bool)
    for i in range(pairs):
        sel = paths.run == of_run[i]
        collided[i] = _poses_collide(cspace.map, cspace.footprint, x0[sel] + shift[i, 0], y0[sel] + shift[i, 1],
                                     theta + mirror * paths.theta[sel]).any()
    return float(1.0 - collided.mean())


def _placed_at(corner, heading_in: float, heading_out: float, paths):
    """The corner runs' samples placed at ``corner`` in its frame: the mirror image that puts the
    runs' outside on the turn's (``1``: their +y to the new line's left), the new line's lattice
    heading, and the samples' x and y [m]."""
    turn = math.remainder(heading_out - heading_in, 2 * math.pi)
    mirror = 1.0 if turn < 0 else -1.0  # a right turn's outside is the new line's left
    theta = float(HEADING_ANGLES[nearest_heading(heading_out)])
    c, s = math.cos(theta), math.sin(theta)
    return mirror, theta, corner[0] + paths.x * c - mirror * paths.y * s, corner[1] + paths.x * s + mirror * paths.y * c


def turn_collisions(cspace, corner, heading_in: float, heading_out: float, paths) -> np.ndarray:
    """Which of the corner runs ``paths`` collide in their turn replayed at ``corner``
    (:func:`replay_turn` without other arrivals): a bool per run."""
    mirror, theta, x0, y0 = _placed_at(corner, heading_in, heading_out, paths)
    hit = _poses_collide(cspace.map, cspace.footprint, x0, y0, theta + mirror * paths.theta)
    collided = np.zeros(paths.runs, dtype=bool)
    np.logical_or.at(collided, paths.run, hit)
    return collided


#: How far back [m] along the line it came along a corner run's arrival is checked against the map
#: (:func:`approach_collisions`; 0: not at all).
APPROACH = 0.25
#: The step [m] of that check.
APPROACH_STEP = 0.05


def approach_collisions(cspace, corner, heading_in: float, heading_out: float, paths, back: float) -> np.ndarray:
    """Which of the corner runs ``paths`` could not have reached ``corner`` as they arrived: each run's
    first pose, placed as :func:`replay_turn` places it, moved back along the line it came along
    (heading ``heading_in``) up to ``back`` [m], overlaps an obstacle there (a bool per run).  Its
    offset from the line persists over the last stretch of the approach, so such a robot collides
    before the corner, and the executions count it there, not in the turn."""
    mirror, theta, x0, y0 = _placed_at(corner, heading_in, heading_out, paths)
    first = np.full(paths.runs, -1, dtype=np.int64)
    order = np.arange(len(paths.run))[::-1]
    first[paths.run[order]] = order
    have = first >= 0
    d = np.arange(APPROACH_STEP, back + 1e-9, APPROACH_STEP)
    if not d.size or not have.any():
        return np.zeros(paths.runs, dtype=bool)
    f = first[have]
    bx = (x0[f][:, None] - d[None, :] * math.cos(heading_in)).ravel()
    by = (y0[f][:, None] - d[None, :] * math.sin(heading_in)).ravel()
    bt = np.repeat(theta + mirror * paths.theta[f], d.size)
    hit = _poses_collide(cspace.map, cspace.footprint, bx, by, bt).reshape(-1, d.size).any(axis=1)
    out = np.zeros(paths.runs, dtype=bool)
    out[np.flatnonzero(have)] = hit
    return out


def _ways_in(lines, arrivals) -> dict:
    """Each line's way in that :func:`approach_collisions` looks back along: line index → the heading
    of the line before and how far back to look (:data:`APPROACH`, at most that line's length); not
    for the first line, nor for a line reached off its line from an earlier transient (``arrivals``,
    :func:`_arrivals`: those runs are replayed from other arrivals)."""
    if APPROACH <= 0:
        return {}
    return {j: (lines[j - 1][0].heading, min(APPROACH, lines[j - 1][0].length))
            for j in range(1, len(lines)) if j not in arrivals}


def _arrival_shifts(run, runs: int, dx, dy, offsets, heading_in: float):
    """The pairs of a replay from other arrivals (:func:`replay_turn`, :func:`window_survival`):
    their count, each pair's shift ``(pairs, 2)`` [m] and its run.  ``run``: each sample's run (of
    ``runs``).  Pair ``i`` is run ``i mod runs``
    moved across the line it came along (heading ``heading_in``) so that its first sample (``dx``,
    ``dy``: every sample relative to the corner, as replayed) lies ``offsets[i mod k]`` off that line:
    its own arrival replaced by another, not added to it (the runs' own arrivals carry the same
    localisation error)."""
    offsets = np.asarray(offsets, dtype=float)
    pairs = max(runs, len(offsets))
    i = np.arange(pairs)
    of_run = i % runs
    normal = np.array([-math.sin(heading_in), math.cos(heading_in)])  # the incoming line's left
    first = np.full(runs, -1, dtype=np.int64)
    order = np.arange(len(run))[::-1]
    first[run[order]] = order  # each run's first sample (the last write wins)
    own = np.where(first >= 0, dx[first] * normal[0] + dy[first] * normal[1], 0.0)
    shift = (offsets[i % len(offsets)] - own[of_run])[:, None] * normal
    return pairs, shift, of_run


def arrival_offsets(paths, distance: float, turn: float) -> np.ndarray:
    """Where the trials' runs ``paths`` of a transient (the first ``L`` after a turn ``turn`` [rad],
    :class:`rdkbook.risk.success.TurnPaths`, their +y the outside of that turn) were ``distance``
    [m] along their line: each run's offset [m] to the line's left (empty beyond the runs' reach).
    A corner that comes so soon after a turn from rest is reached that far off the line."""
    mirror = 1.0 if turn < 0 else -1.0  # a right turn's outside is its line's left
    out = []
    for r in range(paths.runs):
        sel = paths.run == r
        x = paths.x[sel]
        if x.size == 0 or x.max() < distance:
            continue
        out.append(mirror * float(np.interp(distance, *_increasing(x, paths.y[sel]))))
    return np.array(out)


def _increasing(x, y):
    """``x`` and ``y`` kept where ``x`` first exceeds everything before it (for :func:`numpy.interp`)."""
    keep = x > np.maximum.accumulate(np.concatenate([[-np.inf], x[:-1]]))
    return x[keep], y[keep]


def window_survival(cspace, origin, heading: float, length: float, paths, mirrors=(1.0,),
                    arrival=None) -> tuple[np.ndarray, np.ndarray]:
    """Where along a transient the trials' runs would have collided here: ``paths`` (the first ``L``
    after a corner or a switch, :class:`rdkbook.risk.success.TurnPaths`) replayed along the line from
    ``origin`` at ``heading`` up to ``length`` along it, once per mirror image (``1``: the paths'
    +y to the line's left).  Returns, per replayed run, the distance along the line of its first
    collision (∞ if none), and the runs' count.

    ``arrival`` (optional): ``(offsets, heading_in)``, where the robot reached the corner, off the
    line it came along (to its left, positive; :func:`arrival_offsets`), and that line's heading: the
    runs are replayed in ``max(runs, k)`` pairs, run ``i mod runs`` moved so that it starts offset
    ``i mod k`` off that line (:func:`_arrival_shifts`), and kept moved over the window: in the
    corner trials an offset the robot starts its exit with persists (the fast runs' lateral error
    0.7 m on regresses on their first with a slope of 0.97)."""
    theta = float(HEADING_ANGLES[nearest_heading(heading)])
    c, s = math.cos(theta), math.sin(theta)
    keep = paths.x <= length + 1e-9
    x, y, th, run = paths.x[keep], paths.y[keep], paths.theta[keep], paths.run[keep]
    shifted = arrival is not None and len(arrival[0]) > 0 and paths.runs > 0
    by_run = [np.flatnonzero(run == r) for r in range(paths.runs)] if shifted else None
    pairs, hits = paths.runs, []
    for mirror in mirrors:
        px = origin[0] + x * c - mirror * y * s
        py = origin[1] + x * s + mirror * y * c
        if not shifted:
            first = np.full(pairs, np.inf)
            hit = _poses_collide(cspace.map, cspace.footprint, px, py, theta + mirror * th)
            np.minimum.at(first, run[hit], x[hit])
        else:
            pairs, shift, of_run = _arrival_shifts(run, paths.runs, px - origin[0], py - origin[1], *arrival)
            first = np.full(pairs, np.inf)
            for k in range(pairs):
                sel = by_run[of_run[k]]
                hit = _poses_collide(cspace.map, cspace.footprint, px[sel] + shift[k, 0], py[sel] + shift[k, 1],
                                     theta + mirror * th[sel])
                if hit.any():
                    first[k] = x[sel][hit].min()
        hits.append(first)
    return np.concatenate(hits), np.array(len(mirrors) * pairs)


@dataclass(frozen=True)
class Piece:
    """A stretch of one plan segment priced with one table (:func:`promise_pieces`).

    Attributes
    ----------
    segment : int
        Index into ``plan.segments``.
    kind : str
        ``"steady"``, ``"corner"`` (the first ``L`` after a corner; ``"arc"``, ``"zigzag"``,
        ``"start"`` for the other corner kinds), ``"switch"`` (the first ``L`` after a change of
        controller) or ``"enter"`` (the first ``L`` on new ground, :func:`_entry_pieces`).
    length : float
        [m].
    inside, outside : float
        The free room [m] on the two sides: the inside and the outside of the turn after a corner,
        the left and the right elsewhere.
    left, right : float
        The same by side of the line.
    p : float
        Its promise, ``P(S̃(L); inside, outside)^(length/L)``.
    """

    segment: int
    kind: str
    length: float
    inside: float
    outside: float
    left: float
    right: float
    p: float


#: How a line that starts by turning is priced, by how the robot arrives at its corner: the kind of
#: its first ``L`` and of its turn (:data:`rdkbook.risk.success.CORNER_KINDS`).
TURNED = ("corner", "arc", "zigzag", "start", "longarc")


@dataclass(frozen=True)
class LineStart:
    """How an executed line of a plan starts (:func:`line_starts`).

    Attributes
    ----------
    kind : str
        ``"steady"`` (a line that goes on as the last one did, or the plan's first, from rest),
        ``"switch"`` (a change of controller on a straight line), ``"start"`` (the plan's first line
        when the plan starts by turning on the spot), ``"corner"``, or ``"arc"`` / ``"zigzag"`` (a
        corner less than ``L`` after the one before, which turned the same way / the other: the
        robot arrives still in its transient).
    turn : float
        The turn at the line's start [rad], positive to the left (0 for other lines).
    walked : float
        For an ``"arc"``, a ``"zigzag"`` or a ``"longarc"``: how far [m] the robot walked since the
        corner before (∞ for other lines).
    streak : int
        How many chained corners in a row, turning the same way as this one, came just before it (0
        for a lone corner or a zig-zag's; a ``"longarc"`` from :data:`LONG_ARC_AFTER` on).
    chained : int
        How many corners in a row, either way, came just before it less than ``L`` apart (0 for a lone
        corner; :func:`chain_depth_weight`).
    """

    kind: str
    turn: float
    walked: float = math.inf
    streak: int = 0
    chained: int = 0


#: The line starts of a corner less than ``L`` after the one before (:func:`line_starts`).
CHAINED = ("arc", "zigzag", "longarc")
#: From how many chained corners before it, turning the same way, a corner is priced from the ``longarc``
#: trials (four such corners before the measured one) rather than the ``arc`` trials (two).
LONG_ARC_AFTER = 3

#: The distance [m] between the chain trials' corners, :data:`rdkbook.risk.trials.CHAIN_GAP` (not imported:
#: that module loads pandas and the simulator, which a plan's promise must not; a test holds the two equal).
CHAIN_TRIALS_GAP = 0.5


#: How many same-way corners the ``arc`` and ``longarc`` trials turned before the measured one,
#: :data:`rdkbook.risk.trials.EARLIER_CORNERS` (not imported, as :data:`CHAIN_TRIALS_GAP`; a test holds them equal).
ARC_TRIALS_EARLIER = {"arc": 2, "longarc": 4}


def long_arc_weight(start: LineStart) -> float:
    """How much the ``longarc`` runs count against the ``arc`` runs at a corner of a long arc: by where
    its same-way chained corners before it (:attr:`LineStart.streak`) lie between the two trials' (2
    and 4): 1/2 after three, 1 after four or more; 0 for other line starts."""
    if start.kind != "longarc":
        return 0.0
    arc, long = ARC_TRIALS_EARLIER["arc"], ARC_TRIALS_EARLIER["longarc"]
    return min(max((start.streak - arc) / (long - arc), 0.0), 1.0)


def chain_depth_weight(start: LineStart) -> float:
    """How much the chain runs count at an ``arc`` or a ``zigzag`` corner, against the lone corners',
    by how many corners of its chain came before it: the chain trials turned two
    (:data:`ARC_TRIALS_EARLIER`; for an arc, two the same way, :attr:`LineStart.streak`; for a zig-zag,
    two either way, :attr:`LineStart.chained`), a lone corner none; after one, half of each; 1 for
    other line starts.  (The second corner of a chain, priced as the chain trials' third, promised
    0.43 for a plan that passed 0.83 on the development maps.)"""
    if start.kind not in ("arc", "zigzag"):
        return 1.0
    before = start.streak if start.kind == "arc" else start.chained
    trials = ARC_TRIALS_EARLIER["arc"]
    return min(before, trials) / trials


def transient_mixture(start: LineStart, length: float) -> tuple[tuple[str, float], ...]:
    """The corner kinds whose runs price the transient after a line start, and their weights (which
    add up to 1): a chained corner's chain runs and the lone corners' by :func:`chain_weight` and
    :func:`chain_depth_weight`, a long arc's chain runs split between the ``longarc`` and the ``arc``
    runs by :func:`long_arc_weight`."""
    w = chain_weight(start, length) * chain_depth_weight(start)
    if start.kind == "longarc":
        wl = long_arc_weight(start)
        parts = (("longarc", w * wl), ("arc", w * (1 - wl)), ("corner", 1 - w))
    elif start.kind in CHAINED:
        parts = ((start.kind, w), ("corner", 1 - w))
    else:
        parts = ((start.kind, 1.0),)
    return tuple(p for p in parts if p[1] > 0)


def chain_weight(start: LineStart, length: float) -> float:
    """How much the chain trials' runs count in the transient after a chained corner (an ``arc`` or a
    ``zigzag``), against the lone corners' runs: 1 when the corner comes
    :data:`CHAIN_TRIALS_GAP` (0.5 m) or less after the one before (as in the chain
    trials), 0 at ``length`` (``L``, where a corner is lone: the corner trials' 1 m run-up), linear in
    between — the transient is the mixture of the two measured situations, weighted by where between
    them the corner lies; 1 for every other kind of line start.  (Blending the turns in place by the
    gap too promised one more development plan too much; they keep the chain runs, blended only by
    the chain's depth, :func:`chain_depth_weight`.)"""
    if start.kind not in CHAINED:
        return 1.0
    return float(min(max((length - start.walked) / (length - CHAIN_TRIALS_GAP), 0.0), 1.0))


def line_starts(plan, length: float) -> tuple[LineStart, ...]:
    """How each of ``plan``'s executed lines (:func:`rdkbook.planning.lines.plan_lines`) starts; a
    corner is chained when less than ``length`` was walked since the one before."""
    out: list[LineStart] = []
    previous, walked, last_turn = None, math.inf, 0.0  # walked since the last corner, and its turn
    streak = 0  # the chained corners just before, turning the same way as the last
    chained = 0  # the chained corners just before, either way
    for line, members in plan_lines(plan):
        if previous is None:  # from rest: turning on the spot first, it walks off θ_max short
            turn = math.remainder(line.heading - plan.start[2], 2 * math.pi)
            starts_turning = plan.segments[members[0]].length <= 0
            kind = "start" if starts_turning and abs(turn) > 1e-6 else "steady"
        else:
            turn = math.remainder(line.heading - previous.heading, 2 * math.pi)
            if abs(turn) > 1e-6:
                kind = "corner" if walked >= length - 1e-9 else ("arc" if turn * last_turn > 0 else "zigzag")
                streak = streak + 1 if kind == "arc" else 0
                chained = chained + 1 if kind in ("arc", "zigzag") else 0
                if kind == "arc" and streak >= LONG_ARC_AFTER:
                    kind = "longarc"
            else:
                kind = "switch" if line.controller != previous.controller else "steady"
        since = walked
        if kind in TURNED and kind != "start":  # a turn from rest leaves no momentum to chain
            walked, last_turn = 0.0, turn
        walked += line.length
        out.append(LineStart(kind, turn if kind in TURNED else 0.0, since if kind in CHAINED else math.inf,
                             streak if kind in ("arc", "longarc") else 0, chained if kind in CHAINED else 0))
        previous = line
    return tuple(out)


#: The length [m] of the stretches a piece is priced in: each with its own room on either side.
HAZARD_STEP = 0.05


#: :func:`_room`'s answers, by configuration space (its read-only collision grid, beside a weak
#: reference that tells a reused id apart) and stretch: the same stretches recur across the plans of
#: a μ sweep and across the success models that price one plan (:mod:`rdkbook.planning.localised_planner`).
_ROOMS: dict = {}


def _room(cspace, s, heading: float, b0: float, b1: float, along: float) -> tuple[float, float]:
    """The least room (left, right) [m] of segment ``s`` from ``b0`` to ``b1`` along its line (which
    reaches the segment's start at ``along``); remembered (:data:`_ROOMS`)."""
    import weakref

    grid = cspace.collision
    rooms = _ROOMS.get(id(grid))
    if rooms is None or rooms[0]() is not grid:
        if len(_ROOMS) > 16:
            _ROOMS.clear()
        rooms = _ROOMS[id(grid)] = (weakref.ref(grid), {})
    key = (s.start, s.end, float(heading), float(b0), float(b1), float(along))
    found = rooms[1].get(key)
    if found is None:
        if len(rooms[1]) > 200_000:
            rooms[1].clear()
        found = rooms[1][key] = _room_of(cspace, s, heading, b0, b1, along)
    return found


def _room_of(cspace, s, heading: float, b0: float, b1: float, along: float) -> tuple[float, float]:
    """:func:`_room`, computed."""
    n = max(2, int(math.ceil((b1 - b0) / SIDE_STEP)) + 1)
    frac = (np.linspace(b0, b1, n) - along) / s.length
    pts = np.column_stack([s.start[0] + frac * (s.end[0] - s.start[0]), s.start[1] + frac * (s.end[1] - s.start[1])])
    return float(sideways_room(cspace, pts, heading, 1).min()), float(sideways_room(cspace, pts, heading, -1).min())


#: Whose corner runs a transient replays when the turn and the walk after it lie on different ground:
#: ``"turn"``, the terrain of the turn in place (where the heading error the transient unwinds is
#: made), ``"turn+ground"``, the same runs with what walking rougher ground adds
#: (:func:`_ground_factor`), or ``"roughest"``, the roughest terrain the transient's window crosses.
TRANSIENT_TERRAIN = "turn+ground"


def _transient_terrain(plan, members, parts, order, kind: str, rule: str | None = None) -> str:
    """The terrain whose trials' transients stand for this one (:data:`TRANSIENT_TERRAIN`): after a
    corner, the terrain of its turn in place (or the roughest the window crosses); after a switch,
    where the switch happens."""
    rule = TRANSIENT_TERRAIN if rule is None else rule
    walked = [plan.segments[i].terrain for i, *_ in parts]
    if rule == "roughest":
        return max(walked, key=order.index)
    turns = [plan.segments[i].terrain for i in members if plan.segments[i].controller == TURN_CONTROLLER]
    return turns[-1] if (kind in TURNED and turns) else walked[0]


#: The table of the rougher ground a transient crosses (:func:`_ground_factor`): ``"steady"``, its middle,
#: or ``"enter"``, its first ``L`` walked onto from other ground (the ``enter`` trials).
GROUND_TABLE = "enter"


def _ground_factor(model, controller: str, ground: str, source: str, room, length: float) -> float:
    """What walking ``length`` on rougher ``ground`` adds to a transient replayed from the runs of
    ``source``: the ratio of ``ground``'s two-sided table of :data:`GROUND_TABLE` (walked onto from
    other ground: the robot brings the smoother ground's error with it) to ``source``'s steady one at
    that room (eq. 8 for the length), at most 1 (the replayed runs already walked ``source``); the
    steady table where the model has no ``enter`` table."""
    mine = float(model.sided_log_p(controller, ground, room[0], room[1], length, GROUND_TABLE))
    theirs = float(model.sided_log_p(controller, source, room[0], room[1], length, "steady"))
    if not math.isfinite(mine):
        return 0.0
    return min(1.0, math.exp(mine - theirs)) if math.isfinite(theirs) else 0.0


def promise_pieces(plan, cspace, model, *, window: float | None = None) -> tuple[Piece, ...]:
    """The walked stretches of ``plan`` as :class:`Piece` s, each priced with the two-sided table of
    its kind (module docstring).  ``window`` [m]: how far after a corner or a switch its transient is
    priced (default the tables' length ``L``: the trials measured the first ``L``).

    A transient (the first ``L`` after a corner or a switch) is priced at its least room on either
    side, as its table was measured (the largest reach over the first ``L``).  Beyond it, a line is
    priced :data:`HAZARD_STEP` at a time, each step at its own least room (eq. 8 over its length),
    so that a short narrow spot costs what it is, not a whole segment at its narrowest; and wherever
    the corridor narrows the robot must be inside the narrower one, which eq. 7's conditional factors
    leave out: the factor is the ratio of the trials' chances of starting within the new and the old
    corridor (:meth:`rdkbook.risk.success.SuccessModel.sided_entry_p`).
    """
    window = model.length if window is None else float(window)
    out: list[Piece] = []
    previous_rooms = None  # (left, right) where the robot was last priced
    ground = None  # the terrain the robot last walked, and how far it has walked it [m]
    arrivals = _arrivals(plan, model)
    starts = line_starts(plan, model.length)
    carried = None  # the last corner's transient, when the next line (a switch) starts within it
    lines = plan_lines(plan)
    approach = _ways_in(lines, arrivals)
    for j, ((line, members), start) in enumerate(zip(lines, starts)):
        kind = start.kind
        turned = kind in TURNED
        carrying, carried = carried, None
        flip = turned and start.turn < 0  # a right turn's inside is its right
        orient = (lambda lr: lr[::-1]) if flip else (lambda lr: lr)
        walked = [i for i in members if plan.segments[i].length > 0]
        along = 0.0
        if kind != "steady":  # the transient: every walked stretch within the window, at its least room
            parts = []
            for i in walked:
                s = plan.segments[i]
                if along < window - 1e-9:
                    parts.append((i, along, min(along + s.length, window), along))
                along += s.length
            rooms = [_room(cspace, plan.segments[i], line.heading, a0, a1, a) for i, a0, a1, a in parts]
            least = (min(r[0] for r in rooms), min(r[1] for r in rooms)) if rooms else None
            source = _transient_terrain(plan, members, parts, cspace.map.terrains, kind) if parts else None
            runs = model.transient_runs(line.controller, source, kind) if parts else None
            if runs is not None and runs.runs:  # the trials' transients replayed here
                mirrors = (1.0, -1.0) if kind == "switch" else ((1.0,) if start.turn < 0 else (-1.0,))
                turning = _turn_of(plan, members) if turned and j not in arrivals else None
                walked_here = sum(plan.segments[i].length for i in walked)
                # a switch of controller on the same line within the window: the corner's runs walk on into it
                carries = (CARRY_TRANSIENTS and turned and j + 1 < len(starts) and starts[j + 1].kind == "switch"
                           and walked_here < window - 1e-9)
                reach = window if carries else parts[-1][2]
                weighted, mixture = [], transient_mixture(start, model.length)
                for part, weight in mixture:
                    these = runs if part == kind else model.transient_runs(line.controller, source, part)
                    if these is None or not these.runs:
                        continue
                    survived = None
                    if turning is not None:
                        these, survived = _after_their_turns(cspace, model, turning, part, line.controller, these,
                                                             approach.get(j))
                    first, _ = window_survival(cspace, line.start, line.heading, reach, these, mirrors,
                                               arrivals.get(j) if part == kind else None)
                    weighted.append((first if survived is None else first[survived], weight))
                if len(weighted) < len(mixture):  # a kind the table lacks
                    total = sum(w for _, w in weighted)
                    weighted = [(first, w / total) for first, w in weighted]
                mine = _Transient(_survival(*weighted), kind, source)
                carry = window - carrying.walked if (carrying is not None and kind == "switch") else 0.0
                for (i, a0, a1, _), room in zip(parts, rooms):
                    s = plan.segments[i]
                    stretches = []
                    if a0 < carry - 1e-9:  # still in the last corner's transient: its runs walk on
                        stretches.append((carrying, a0, min(a1, carry)))
                    if a1 > carry + 1e-9:
                        stretches.append((mine, max(a0, carry), a1))
                    for transient, b0, b1 in stretches:
                        factor = _stretch_factor(transient.survive, b0 + transient.walked, b1 + transient.walked)
                        if TRANSIENT_TERRAIN == "turn+ground" and s.terrain != transient.turned_on:
                            factor *= _ground_factor(model, s.controller, s.terrain, transient.turned_on, room, b1 - b0)
                        out.append(Piece(i, transient.kind, b1 - b0, *orient(room), room[0], room[1], factor))
                carried = replace(mine, walked=walked_here) if carries else None
            else:
                for (i, a0, a1, _), room in zip(parts, rooms):
                    s = plan.segments[i]
                    inside, outside = orient(least)
                    log_p = float(model.sided_log_p(s.controller, s.terrain, inside, outside, a1 - a0, kind))
                    out.append(Piece(i, kind, a1 - a0, *orient(room), room[0], room[1],
                                     math.exp(log_p) if log_p > -745 else 0.0))
            previous_rooms = least if least is not None else previous_rooms
            along = 0.0
        entered_until = -math.inf  # along the line: how far an entry onto new ground was replayed
        for n, i in enumerate(walked):  # the rest of the line: the steady table, step by step
            s = plan.segments[i]
            a0 = max(along, window if kind != "steady" else 0.0)
            onto = ground is not None and s.terrain != ground[0]
            # the enter runs arrive from at least L of the other ground: they stand for such arrivals
            if onto and ground[1] >= model.length - 1e-9 and a0 <= along + 1e-9:
                entry = _entry_pieces(plan, cspace, model, line, walked[n:], along)
                if entry:
                    out += entry
                    entered_until = along + sum(q.length for q in entry)
                    previous_rooms = (min(q.left for q in entry), min(q.right for q in entry))
            ground = (s.terrain, s.length) if (ground is None or onto) else (s.terrain, ground[1] + s.length)
            a0 = max(a0, entered_until)
            if a0 >= along + s.length - 1e-9:
                along += s.length
                continue
            steps = max(1, int(math.ceil((along + s.length - a0) / HAZARD_STEP - 1e-9)))
            edges = np.linspace(a0, along + s.length, steps + 1)
            log_p, lefts, rights = 0.0, [], []
            for b0, b1 in zip(edges, edges[1:]):
                left, right = _room(cspace, s, line.heading, b0, b1, along)
                lefts.append(left)
                rights.append(right)
                log_p += float(model.sided_log_p(s.controller, s.terrain, left, right, b1 - b0, "steady"))
                if previous_rooms is not None and (left < previous_rooms[0] or right < previous_rooms[1]):
                    now = float(model.sided_entry_p(s.controller, s.terrain, left, right, "steady"))
                    was = float(model.sided_entry_p(s.controller, s.terrain, *previous_rooms, "steady"))
                    if was > 0 and now < was:
                        log_p += math.log(now / was) if now > 0 else -math.inf
                previous_rooms = (left, right)
            out.append(Piece(i, "steady", along + s.length - a0, min(lefts), min(rights), min(lefts), min(rights),
                             math.exp(log_p) if log_p > -745 else 0.0))
            along += s.length
    return tuple(out)


@dataclass(frozen=True)
class _Transient:
    """A transient replayed along a line (:func:`promise_pieces`): ``survive`` (:func:`_survival`), its
    kind, the terrain whose runs were replayed, and how far [m] along it the line being priced starts
    (0, or what was walked since the corner, when a switch on the same line comes within it)."""

    survive: object
    kind: str
    turned_on: str
    walked: float = 0.0


#: Whether a change of controller less than ``L`` after a corner, on the same line, keeps the corner's
#: transient: its first ``L`` minus what was walked since the corner replays the corner runs walking on
#: (they still swing out there), the switch runs only after it.
CARRY_TRANSIENTS = True

#: Which trial runs price the walk after a corner (:func:`_after_their_turns`): ``"came through"`` (the
#: default), every run of the corner's kind whose own turn, replayed at this corner, did not collide —
#: the first ``L`` priced as executions count it, the walk of the robots that came through the turn; or
#: ``"all"``, every run, whether or not its turn would have collided here, which counts a run that swings
#: out twice, in its turn and its exit (on the development maps, before the long-arc runs, largest error
#: 0.56 against 0.40; taking only the runs of the turn's angle class, conditioned or not, left 17 and 18
#: plans pessimistic against 10).
EXIT_RUNS = "came through"


def _turn_of(plan, members):
    """The turn in place of a line that starts by turning (its last, :func:`_transient_terrain`), or
    ``None``."""
    turns = [plan.segments[i] for i in members if plan.segments[i].controller == TURN_CONTROLLER]
    return turns[-1] if turns else None


def _after_their_turns(cspace, model, turning, kind: str, controller: str, runs, approach=None):
    """The exit runs ``runs`` that price the walk after the turn in place ``turning`` (a segment) by
    :data:`EXIT_RUNS`, and which of them survived their turn replayed here (a bool array, or ``None``:
    all of them count) and, given ``approach`` (the way in's heading and how far back to look), could
    have arrived (:func:`approach_collisions`).  The runs as they are when the model's turn paths do not name their trials, or
    none of them is among the turn's runs."""
    if EXIT_RUNS == "all" or runs.trials is None:
        return runs, None
    turns = model.turn_runs(turning.terrain, None, CORNER_KINDS[kind][1])  # every angle: each run its own
    if turns is None or turns.trials is None:
        return runs, None
    mine = runs.of_trials([t for t in turns.trials if t[0] == controller])
    if not mine.runs:
        return runs, None
    theirs = turns.of_trials(mine.trials)
    hit = turn_collisions(cspace, turning.start, turning.start[2], turning.end[2], theirs)
    if approach is not None:
        hit = hit | approach_collisions(cspace, turning.start, approach[0], turning.end[2], theirs, approach[1])
    collided = dict(zip(theirs.trials, hit.tolist()))
    survived = np.array([not collided.get(t, False) for t in mine.trials], dtype=bool)
    return mine, (survived if survived.any() else None)


def _survival(*weighted):
    """``d ↦`` the share of replayed runs that got past ``d`` [m] along a transient without a
    collision: ``weighted`` pairs of first-collision distances (:func:`window_survival`) and weights
    (a mixture of two kinds of runs, :func:`chain_weight`)."""
    return lambda d: float(sum(w * np.mean(first > d) for first, w in weighted))


def _stretch_factor(survive, a0: float, a1: float) -> float:
    """A stretch ``a0 … a1`` [m] of a transient: the share of the runs that reached ``a0`` that also
    passed ``a1`` (every run reaches the transient's start, ``a0 = 0``)."""
    before = survive(a0) if a0 > 0 else 1.0
    return survive(a1) / before if before > 0 else 0.0


def _entry_pieces(plan, cspace, model, line, walked, along: float) -> list[Piece]:
    """The first ``L`` on new ground, from ``along`` on ``line`` where its walked segments ``walked``
    (the first on the new terrain) begin, as ``"enter"`` pieces: the trials' ``enter`` runs (their
    run-up on other ground, :func:`rdkbook.risk.trials.entered_from`) replayed from there, both ways
    round (:func:`window_survival`), as far as the ground and the controller stay the same.  Empty
    when the model has no such runs (a table without ``enter`` trials: the steady table then)."""
    first = plan.segments[walked[0]]
    runs = model.transient_runs(first.controller, first.terrain, "enter")
    if runs is None or not runs.runs:
        return []
    parts, a = [], along
    for i in walked:
        s = plan.segments[i]
        if s.terrain != first.terrain or s.controller != first.controller or a >= along + model.length - 1e-9:
            break
        parts.append((i, a, min(a + s.length, along + model.length)))
        a += s.length
    hits, _ = window_survival(cspace, first.start[:2], line.heading, parts[-1][2] - along, runs, (1.0, -1.0))
    survive = _survival((hits, 1.0))
    out = []
    for i, a0, a1 in parts:
        left, right = _room(cspace, plan.segments[i], line.heading, a0, a1, a0)
        out.append(Piece(i, "enter", a1 - a0, left, right, left, right, _stretch_factor(survive, a0 - along, a1 - along)))
    return out


def promised_turns(plan, cspace, model) -> dict[int, float]:
    """The promise of each turn in place of ``plan`` (index into ``plan.segments``): the corner runs'
    turns replayed at the corner (:func:`replay_turn`; the runs of the same kind: a lone corner, one in
    an arc or a zig-zag, one from rest), over the runs that could have arrived there
    (:func:`approach_collisions`).  Empty
    without turn paths."""
    out: dict[int, float] = {}
    if not model.turn_paths:
        return out
    arrivals = _arrivals(plan, model)
    lines = plan_lines(plan)
    ways_in = _ways_in(lines, arrivals)
    for j, ((line, members), start) in enumerate(zip(lines, line_starts(plan, model.length))):
        arrival = arrivals[j][0] if j in arrivals else None
        for i in members:
            s = plan.segments[i]
            if s.controller != TURN_CONTROLLER:
                continue
            turn = math.remainder(s.end[2] - s.start[2], 2 * math.pi)
            if start.kind == "longarc":  # the long-arc and the arc runs' turns, by the corners before it
                wl = long_arc_weight(start)
                mixture = [(k, w) for k, w in (("longarc", wl), ("arc", 1 - wl)) if w > 0]
            elif start.kind in ("arc", "zigzag"):  # the chain and the lone corners' turns, by its depth
                wd = chain_depth_weight(start)
                mixture = [(k, w) for k, w in ((start.kind, wd), ("corner", 1 - wd)) if w > 0]
            else:
                mixture = [(start.kind if start.kind in TURNED else None, 1.0)]
            replays = []
            way_in = ways_in.get(j)
            for kind, w in mixture:
                runs = model.turn_runs(s.terrain, turn, CORNER_KINDS[kind][1] if kind is not None else "turn")
                if runs is None:
                    continue
                if way_in is not None and way_in[1] > 0 and runs.runs:
                    came = ~approach_collisions(cspace, s.start, way_in[0], s.end[2], runs, way_in[1])
                    if came.any():
                        hit = turn_collisions(cspace, s.start, s.start[2], s.end[2], runs)[came]
                        replays.append((float(1.0 - hit.mean()), w))
                        continue
                replays.append((replay_turn(cspace, s.start, s.start[2], s.end[2], runs, arrival), w))
            if replays:
                out[i] = sum(p * w for p, w in replays) / sum(w for _, w in replays)
    return out


def _arrivals(plan, model) -> dict:
    """Where each lone corner less than ``L`` after the last turn is reached — the first corner after
    a turn from rest, which chains nothing (no momentum) but leaves the robot walking off
    ``θ_max`` short of its line: line index → ``(offsets, heading_in)``, the offsets of that turn's
    runs (of its kind, controller and terrain) that far along its line (:func:`arrival_offsets`) and
    that line's heading.  (A corner as soon after a walking corner is an arc or a zig-zag, whose
    trials arrive in that transient themselves: replaying lone corners from the offsets instead
    promised 7 of the development maps' 40 plans too much.)"""
    if not model.turn_paths:
        return {}
    lines, starts = plan_lines(plan), line_starts(plan, model.length)
    out = {}
    for j in range(1, len(lines)):
        (line, members), before = lines[j - 1], starts[j - 1]
        if starts[j].kind != "corner" or before.kind not in TURNED or line.length >= model.length:
            continue
        walked = [plan.segments[i] for i in members if plan.segments[i].length > 0]
        runs = model.transient_runs(line.controller, walked[0].terrain, before.kind) if walked else None
        if runs is None or not runs.runs:
            continue
        offsets = arrival_offsets(runs, line.length, before.turn)
        if offsets.size:
            out[j] = (offsets, line.heading)
    return out


def promised_segments(plan, cspace, model) -> tuple:
    """``plan.segments`` with each walked segment's ``p`` its promise (the product of its pieces) and
    its two-sided clearances ``clearance_left`` / ``clearance_right`` (the least room of its pieces),
    and each turn in place's ``p`` from the corner runs' turns replayed (:func:`promised_turns`; the
    turn table's without them).  ``model`` must have two-sided tables."""
    pieces = promise_pieces(plan, cspace, model)
    out = list(plan.segments)
    for i, p in promised_turns(plan, cspace, model).items():
        out[i] = replace(out[i], p=p)
    for i in sorted({q.segment for q in pieces}):
        mine = [q for q in pieces if q.segment == i]
        out[i] = replace(out[i], p=float(math.prod(q.p for q in mine)),
                         clearance_left=min(q.left for q in mine), clearance_right=min(q.right for q in mine))
    return tuple(out)
