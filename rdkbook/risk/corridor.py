"""A path past an obstacle: the corridor of paper Fig. 5 (§IV-B), from a real simulated run.

Along a path ``γ(ξ)`` the clearance ``δ(ξ)`` is the distance from the path to the closest obstacle
(for a point robot); the robot's cross-track error ``e(ξ)`` is its distance from the path where it
passes ``ξ``.  The run succeeds in the paper's sense while ``|e(ξ)| < δ(ξ)`` everywhere: the robot
stays inside the corridor and so never touches the obstacle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..robot.controller import Segment, follow_segments, line_errors
from ..robot.terrain import ROCKY
from ..robot.vehicle import Hexapod, Obstacle, Trajectory
from ..seeding import generator

__all__ = ["point_polygon_distance", "CorridorRun", "corridor_example"]


def point_polygon_distance(points, vertices) -> np.ndarray:
    """Distance [m] from each point to a convex polygon (0 inside it).

    Parameters
    ----------
    points : array (n, 2)
    vertices : sequence of (x, y), counter-clockwise or clockwise
    """
    p = np.atleast_2d(np.asarray(points, dtype=float))
    v = np.asarray(vertices, dtype=float)
    a, b = v, np.roll(v, -1, axis=0)
    ab = b - a  # (m, 2)
    ap = p[:, None, :] - a[None]  # (n, m, 2)
    t = np.clip(np.einsum("nmk,mk->nm", ap, ab) / np.einsum("mk,mk->m", ab, ab), 0.0, 1.0)
    nearest = a[None] + t[..., None] * ab[None]
    dist = np.linalg.norm(p[:, None, :] - nearest, axis=2).min(axis=1)
    cross = ab[None, :, 0] * ap[..., 1] - ab[None, :, 1] * ap[..., 0]
    inside = np.all(cross >= 0, axis=1) | np.all(cross <= 0, axis=1)
    return np.where(inside, 0.0, dist)


@dataclass(frozen=True)
class CorridorRun:
    """One run along a path past an obstacle (Fig. 5).

    Attributes
    ----------
    segments : the path γ, as line segments
    obstacle : the obstacle
    xi : path coordinate of the samples, 0 at the start and 1 at the end
    path_xy : (n, 2) points γ(ξ)
    clearance : δ(ξ) [m], distance from γ(ξ) to the obstacle
    normal : (n, 2) unit normals of the path (to its left)
    error : e(ξ) [m], the robot's signed cross-track error where it passed ξ
    trajectory : the logged run
    """

    segments: tuple[Segment, ...]
    obstacle: Obstacle
    xi: np.ndarray
    path_xy: np.ndarray
    clearance: np.ndarray
    normal: np.ndarray
    error: np.ndarray
    trajectory: Trajectory

    @property
    def stayed_in_corridor(self) -> bool:
        """``|e(ξ)| < δ(ξ)`` for every ξ."""
        return bool(np.all(np.abs(self.error) < self.clearance))


def corridor_example(seed: int = 0, controller: str = "fast", samples: int = 200) -> CorridorRun:
    """Follow a two-segment path past a box obstacle on rocky ground and measure e(ξ), δ(ξ).

    The clearance is that of a point robot at the robot's centre (the paper's Fig. 5 setting).
    """
    segments = (Segment((0.0, 0.0), (2.0, 0.0), controller), Segment((2.0, 0.0), (3.2, 1.0), controller))
    obstacle = Obstacle.box(0.9, 0.45, 1.6, 0.9)
    robot = Hexapod(generator("corridor", seed), terrain=ROCKY, obstacles=[obstacle])
    run = follow_segments(robot, segments, stop_on_contact=False)
    traj = run.trajectory
    lengths = np.array([s.length for s in segments])
    total = lengths.sum()
    xi = np.linspace(0.0, 1.0, samples)
    s_path = xi * total
    path = np.zeros((samples, 2))
    normal = np.zeros((samples, 2))
    error = np.full(samples, np.nan)
    offsets = np.concatenate([[0.0], np.cumsum(lengths)])
    for k, (seg, seg_run) in enumerate(zip(segments, run.segments)):
        here = (s_path >= offsets[k]) & (s_path <= offsets[k + 1] + 1e-12)
        h = seg.heading
        local = s_path[here] - offsets[k]
        path[here] = np.column_stack([seg.start[0] + local * math.cos(h), seg.start[1] + local * math.sin(h)])
        normal[here] = (-math.sin(h), math.cos(h))
        during = (traj.t >= seg_run.start_time - 1e-9) & (traj.t <= seg_run.end_time + 1e-9)
        along, e, _ = line_errors(seg, traj.x[during], traj.y[during], traj.theta[during])
        progress = np.maximum.accumulate(along)
        error[here] = np.interp(local, progress, e)
    clearance = point_polygon_distance(path, obstacle.vertices)
    return CorridorRun(segments, obstacle, xi, path, clearance, normal, error, traj)
