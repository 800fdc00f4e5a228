"""How the planner plans, as a hash: part of the key of studies that re-plan (§IV).

:func:`planner_fingerprint` plans a small canonical problem — a 2.5 × 2 m room with a wall, a
narrow rocky gap and a wider carpet one, the RDK's footprint, corners charged as the controller
turns them — with a given success model (default the shipped one, with its corner and turn
tables) at several μ with the default engine, keeps the distinct plans of the sweep, and hashes
every plan's segments, cost, P, time and expansions (rounded to 1e-9).  A change in the lattice,
the costs, the heuristic, the search or the sweep re-keys; a cosmetic edit does not.
"""

from __future__ import annotations

import functools
import hashlib

from .examples import distinct_plans, sweep
from .lattice import RDK_FOOTPRINT, LatticeParams
from .maps import map_from_boxes
from .planner import Planner

__all__ = ["planner_fingerprint", "CANONICAL_MUS", "promise_fingerprint"]

#: The μ of the canonical sweep.
CANONICAL_MUS = (0.0, 1.0, 10.0, 100.0)


def _digest_plan(h, mu: float, plan) -> None:
    r = lambda v: round(float(v), 9) + 0.0  # noqa: E731
    h.update(repr((r(mu), plan.found, r(plan.cost), r(plan.p_success), r(plan.time), plan.expansions)).encode())
    for s in plan.segments:
        h.update(repr(([r(v) for v in s.start], [r(v) for v in s.end], s.controller, s.terrain, r(s.clearance),
                       r(s.length), r(s.time), r(s.p), r(s.cost))).encode())


def _fingerprint(model) -> str:
    m = map_from_boxes(2.5, 2.0, 0.05, ("carpet", "rocky"),
                       [(1.1, 1.4, 0.0, 0.7), (1.1, 1.4, 1.15, 1.35)],
                       [("rocky", (1.1, 1.4, 0.7, 1.15))], name="fingerprint")
    planner = Planner(m, RDK_FOOTPRINT, model, LatticeParams())
    results = sweep(planner, (0.4, 0.5, 0.0), (2.1, 0.5, 0.0), CANONICAL_MUS)
    h = hashlib.sha256()
    for mu, plan in results:
        _digest_plan(h, mu, plan)
    for mu, plan in distinct_plans(results):
        _digest_plan(h, mu, plan)
    return h.hexdigest()


@functools.lru_cache(maxsize=1)
def _shipped_fingerprint() -> str:
    from ..risk.success import load_success_model

    return _fingerprint(load_success_model())


def planner_fingerprint(model=None) -> str:
    """A SHA-256 (hex) of how the planner plans (module docstring) with ``model`` (a
    :class:`rdkbook.risk.success.SuccessModel`; default the shipped ``data/success.csv``, remembered
    in this process)."""
    return _shipped_fingerprint() if model is None else _fingerprint(model)


def _canonical_plan(poses, controllers, terrains):
    """A plan through ``poses`` (x, y, θ): a turn in place wherever the heading changes, then a walk."""
    from .lattice import TURN_CONTROLLER
    from .planner import Plan, Segment

    segments = []
    for (a, b), controller, terrain in zip(zip(poses, poses[1:]), controllers, terrains):
        if abs(a[2] - b[2]) > 1e-9 and (a[0], a[1]) == (b[0], b[1]):
            segments.append(Segment(a, b, TURN_CONTROLLER, terrain, 0.3, 0.0, 1.0, 1.0, 1.0))
        else:
            length = ((b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2) ** 0.5
            segments.append(Segment(a, b, controller, terrain, 0.3, length, 1.0, 1.0, 1.0))
    return Plan(True, tuple(segments), float(len(segments)), 1.0, 0.0, 1.0, 1.0, 0, 0.0, 0.0, poses[0], poses[-1])


def _promise_fingerprint(model) -> str:
    import math

    from .lattice import RDK_FOOTPRINT, configuration_space
    from .promise import promise_pieces, promised_segments

    m = map_from_boxes(4.5, 3.0, 0.05, ("carpet", "rocky"),
                       [(1.2, 4.5, 1.5, 1.76), (1.2, 4.5, 2.24, 2.5), (0.8, 3.5, 0.0, 0.22), (2.0, 3.5, 0.0, 0.62)],
                       [("rocky", (1.8, 2.4, 1.5, 2.5)), ("rocky", (1.75, 3.0, 0.0, 1.5))], name="promise fingerprint")
    cs = configuration_space(m, RDK_FOOTPRINT)
    d1, d2 = math.radians(22.5), math.radians(45.0)
    c1, c2 = (1.0, 0.5), (1.0 + 0.75 * math.cos(d1), 0.5 + 0.75 * math.sin(d1))
    c3 = (c2[0] + 0.5 * math.cos(d2), c2[1] + 0.5 * math.sin(d2))
    chain = [(0.5, 0.5, d2), (0.5, 0.5, 0.0), (*c1, 0.0), (*c1, d1), (*c2, d1), (*c2, d2), (*c3, d2), (*c3, d1),
             (c3[0] + 1.0 * math.cos(d1), c3[1] + 1.0 * math.sin(d1), d1)]
    corridor = [(0.3, 2.0, 0.0), (1.8, 2.0, 0.0), (2.4, 2.0, 0.0), (2.9, 2.0, 0.0), (4.2, 2.0, 0.0)]
    plans = [_canonical_plan(chain, ["fast"] * 8, ["carpet"] * 5 + ["rocky"] * 3),
             _canonical_plan(corridor, ["fast", "fast", "fast", "slow"], ["carpet", "rocky", "carpet", "carpet"])]
    # a U-turn of four 45° left turns 0.5 m apart round a pillar, under a wall: its last corner a long arc's
    u_turn = configuration_space(map_from_boxes(2.05, 2.2, 0.05, ("carpet",), [(1.0, 1.35, 0.95, 1.25), (0.0, 1.2, 2.0, 2.2)],
                                                name="promise fingerprint, U-turn"), RDK_FOOTPRINT)
    poses = [(0.3, 0.5, 0.0), (1.3, 0.5, 0.0)]
    for k in range(4):
        x, y, heading = poses[-1]
        walk = 0.5 if k < 3 else 0.6
        poses += [(x, y, heading + d2), (x + walk * math.cos(heading + d2), y + walk * math.sin(heading + d2), heading + d2)]
    h = hashlib.sha256()
    for plan, cs in ((plans[0], cs), (plans[1], cs), (_canonical_plan(poses, ["fast"] * 9, ["carpet"] * 9), u_turn)):
        for q in promise_pieces(plan, cs, model):
            h.update(repr((q.segment, q.kind, round(q.length, 9), round(q.p, 9))).encode())
        h.update(repr([round(s.p, 9) for s in promised_segments(plan, cs, model)]).encode())
    return h.hexdigest()


@functools.lru_cache(maxsize=1)
def _shipped_promise_fingerprint() -> str:
    from ..risk.success import load_success_model

    return _promise_fingerprint(load_success_model())


def promise_fingerprint(model=None) -> str:
    """A SHA-256 (hex) of what plans promise (:mod:`rdkbook.planning.promise`) with ``model`` (default
    the shipped table, remembered in this process): the pieces and segments of two canonical plans —
    a turn from rest, a lone corner, an arc and a zig-zag of corners 0.75 m and 0.5 m apart; a straight
    line onto and off a rocky patch in a corridor, with a switch of controller; a U-turn of four corners
    0.5 m apart, the last a long arc's — so that a change in
    how a found plan is priced re-keys the studies that keep plans' promises, though the canonical
    search of :func:`planner_fingerprint` may not meet it."""
    return _shipped_promise_fingerprint() if model is None else _promise_fingerprint(model)
