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

__all__ = ["planner_fingerprint", "CANONICAL_MUS"]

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
