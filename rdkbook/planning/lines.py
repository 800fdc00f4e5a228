"""A plan as the lines its controllers follow (paper §IV-A, §III-C).

The planner's :class:`rdkbook.planning.planner.Plan` is a chain of lattice edges; the robot follows
straight lines, each with one controller (:class:`rdkbook.robot.controller.Segment`).  Collinear
edges with the same controller make one line, and a corner's turn in place is not a line of its own:
the hybrid controller turns in place by itself whenever the next line's heading is more than
``θ_max`` away.
"""

from __future__ import annotations

import math

from ..robot.controller import Segment

__all__ = ["plan_lines", "plan_segments"]


def plan_lines(plan) -> tuple[tuple[Segment, tuple[int, ...]], ...]:
    """The lines a :class:`rdkbook.planning.planner.Plan` is executed as, each with the indices of the plan's
    segments it is made of (a corner's turn in place goes with the line after it).

    Turns in place are not lines of their own (the controller turns in place by itself whenever the
    next segment's heading is more than ``θ_max`` away); consecutive collinear segments with the
    same controller are merged into one line.
    """
    if not getattr(plan, "found", False):
        raise ValueError("this plan found no path: there is nothing to execute")
    merged: list[list] = []
    pending: list[int] = []  # turns in place waiting for the line they start
    for i, s in enumerate(plan.segments):
        if s.length <= 0 or s.controller not in ("slow", "fast"):
            pending.append(i)
            continue
        start, end = (s.start[0], s.start[1]), (s.end[0], s.end[1])
        heading = math.atan2(end[1] - start[1], end[0] - start[0])
        if merged:
            prev_start, prev_end, prev_ctrl, prev_heading, members = merged[-1]
            joined = math.hypot(prev_end[0] - start[0], prev_end[1] - start[1]) < 1e-6
            if joined and prev_ctrl == s.controller and abs(math.remainder(heading - prev_heading, 2 * math.pi)) < 1e-6:
                merged[-1][1] = end
                members.extend(pending + [i])
                pending = []
                continue
        merged.append([start, end, s.controller, heading, pending + [i]])
        pending = []
    if merged and pending:  # a turn in place at the very end stays with the last line
        merged[-1][4].extend(pending)
    return tuple((Segment(a, b, c), tuple(members)) for a, b, c, _, members in merged)


def plan_segments(plan) -> tuple[Segment, ...]:
    """The straight segments of a :class:`rdkbook.planning.planner.Plan` as line-following segments
    (:func:`plan_lines` without the segment indices)."""
    return tuple(line for line, _ in plan_lines(plan))
