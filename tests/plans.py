"""Hand-made plans for the tests of execution."""

from __future__ import annotations

import math

from rdkbook.planning.planner import Plan
from rdkbook.planning.planner import Segment as PlanSegment


def plan_of(*pieces) -> Plan:
    """A hand-made found plan of (start pose, end pose, controller) pieces."""
    segs = []
    for a, b, ctrl in pieces:
        length = math.hypot(b[0] - a[0], b[1] - a[1])
        segs.append(PlanSegment(a, b, ctrl, "carpet", 0.5, length, 1.0, 1.0, 1.0))
    return Plan(True, tuple(segs), float(len(segs)), 1.0, float(len(segs)), 1.0, 1.0, 0, 0.0, 1.0,
                segs[0].start, segs[-1].end)
