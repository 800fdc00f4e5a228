"""Generated maps in the paper's style: a test set the model was not tuned on (§V).

Examples 1–3 are where the model's choices were made; a promise that holds there may not hold on a
map nobody looked at.  :func:`generate` draws paper-style maps — walls with gaps, rocky patches in
and beside the gaps, convex obstacles to skim, open rooms, corridors whose gaps make corners,
zig-zags of baffles — each with a start and a goal the robot can reach, from a seed alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ..seeding import generator
from .lattice import HEADING_ANGLES, RDK_FOOTPRINT, LatticeParams, configuration_space, nearest_heading
from .maps import Map, map_from_boxes
from .planner import Planner, synthetic_model

__all__ = ["GeneratedMap", "LAYOUTS", "generate"]

#: The layouts :func:`generate` draws from, in the style of the paper's maps (Figs. 7 and 9).
LAYOUTS: tuple[str, ...] = ("wall", "corridor", "room", "baffles")


@dataclass(frozen=True)
class GeneratedMap:
    """A generated map with its start and goal (:func:`generate`).

    Attributes
    ----------
    map : Map
    start, goal : (x, y, θ)
        [m, m, rad], at lattice headings.
    seed : int
    layout : str
        One of :data:`LAYOUTS`.
    features : tuple of str
        What the map holds, in words (the gaps and their widths, rocky patches, obstacles to skim).
    """

    map: Map
    start: tuple[float, float, float]
    goal: tuple[float, float, float]
    seed: int
    layout: str
    features: tuple[str, ...]


def _gaps_in(rng, y_lo: float, y_hi: float, count: int, widths=(0.5, 1.2)) -> list[tuple[float, float]]:
    """``count`` gaps of widths in ``widths`` [m] spread over ``[y_lo, y_hi]``, kept apart, snapped to 5 cm."""
    span = (y_hi - y_lo) / count
    gaps = []
    for i in range(count):
        w = float(np.round(rng.uniform(*widths) / 0.05) * 0.05)
        w = float(np.floor(min(w, span - 0.3) / 0.05) * 0.05)
        c = y_lo + (i + 0.5) * span + rng.uniform(-0.25, 0.25) * max(0.0, span - w - 0.3)
        a = float(np.round((c - w / 2) / 0.05) * 0.05)
        gaps.append((a, a + w))
    return gaps


def _wall(x0: float, x1: float, height: float, gaps) -> list[tuple[float, float, float, float]]:
    """The boxes of a vertical wall from ``x0`` to ``x1`` with ``gaps`` ``(y0, y1)``."""
    boxes, y = [], 0.0
    for a, b in sorted(gaps):
        if a > y:
            boxes.append((x0, x1, y, a))
        y = b
    if y < height:
        boxes.append((x0, x1, y, height))
    return boxes


def _layout(rng, layout: str, width: float, height: float):
    """Obstacles, rocky patches and features of one layout."""
    snap = lambda v: float(np.round(v / 0.05) * 0.05)  # noqa: E731
    obstacles, patches, features = [], [], []
    if layout == "wall":
        x0 = snap(rng.uniform(0.35, 0.5) * width)
        x1 = snap(x0 + rng.uniform(0.2, 0.6))
        gaps = _gaps_in(rng, 0.2, height - 0.2, int(rng.integers(2, 4)))
        obstacles += _wall(x0, x1, height, gaps)
        for a, b in gaps:
            kind = rng.choice(["none", "through", "throat", "beside"])
            if kind == "through":
                patches.append(("rocky", (x0, x1, a, b)))
            elif kind == "throat":
                patches.append(("rocky", (x0, x1, a + 0.1 * (b - a), b - 0.1 * (b - a))))
            elif kind == "beside":
                patches.append(("rocky", (snap(x0 - rng.uniform(0.4, 1.0)), x0, snap(a - 0.3), snap(b + 0.3))))
            features.append(f"gap {b - a:.2f} m ({kind if kind != 'none' else 'carpet'})")
        if rng.random() < 0.6:  # a block before the wall to skim
            bx = snap(rng.uniform(0.2, 0.3) * width)
            by = snap(rng.uniform(0.3, 0.7) * height)
            s = snap(rng.uniform(0.2, 0.5))
            obstacles.append((bx, bx + s, by, by + s))
            features.append(f"block {s:.2f} m to skim")
    elif layout == "corridor":
        xs = sorted(snap(v) for v in rng.uniform(0.3, 0.7, size=2) * width)
        if xs[1] - xs[0] < 1.0:
            xs[1] = snap(min(width - 1.2, xs[0] + 1.0))
        for i, x in enumerate(xs):
            t = snap(rng.uniform(0.15, 0.3))
            gaps = _gaps_in(rng, 0.2, height - 0.2, int(rng.integers(1, 3)), widths=(0.5, 1.0))
            obstacles += _wall(x, x + t, height, gaps)
            for a, b in gaps:
                rocky = rng.random() < 0.4
                if rocky:
                    patches.append(("rocky", (x, x + t, a, b)))
                features.append(f"wall {i + 1} gap {b - a:.2f} m{' rocky' if rocky else ''}")
        features.append("corners between the walls")
    elif layout == "room":
        band = snap(rng.uniform(0.4, 1.2))
        bx = snap(rng.uniform(0.3, 0.6) * width)
        patches.append(("rocky", (bx, bx + band, 0.0, height)))
        features.append(f"rocky band {band:.2f} m")
        if rng.random() < 0.5:  # one carpet crossing of the band
            gy = snap(rng.uniform(0.25, 0.75) * height)
            gw = snap(rng.uniform(0.55, 0.9))
            patches.append(("carpet", (bx, bx + band, gy, gy + gw)))
            features.append(f"carpet crossing {gw:.2f} m")
        for _ in range(int(rng.integers(2, 5))):
            s, t = snap(rng.uniform(0.2, 0.7)), snap(rng.uniform(0.2, 0.7))
            ox, oy = snap(rng.uniform(1.0, width - 1.0 - s)), snap(rng.uniform(0.2, height - 0.2 - t))
            obstacles.append((ox, ox + s, oy, oy + t))
        features.append(f"{len(obstacles)} convex obstacles")
    elif layout == "baffles":
        n = int(rng.integers(2, 4))
        xs = np.linspace(0.3 * width, 0.7 * width, n)
        for i, x in enumerate(xs):
            x = snap(x)
            t = snap(rng.uniform(0.15, 0.3))
            gap = snap(rng.uniform(0.6, 1.2))
            if i % 2 == 0:
                obstacles.append((x, x + t, 0.0, height - gap))
                features.append(f"baffle from below, {gap:.2f} m free above")
            else:
                obstacles.append((x, x + t, gap, height))
                features.append(f"baffle from above, {gap:.2f} m free below")
            if rng.random() < 0.4:
                y0, y1 = (height - gap, height) if i % 2 == 0 else (0.0, gap)
                patches.append(("rocky", (snap(x - 0.3), snap(x + t + 0.3), y0, y1)))
                features[-1] += ", rocky"
    else:
        raise ValueError(f"layout {layout!r} must be one of {', '.join(LAYOUTS)}")
    return obstacles, patches, features


def generate(seed: int, *, layout: str | None = None, width: float | None = None, height: float | None = None,
             footprint=None, resolution: float = 0.05) -> GeneratedMap:
    """A random map in the paper's style, with a start and a goal the robot can reach.

    Walls with gaps 0.5–1.2 m wide, rocky patches in and beside the gaps, convex obstacles to skim,
    open rooms crossed by a rocky band, corridors whose gaps make corners, and zig-zags of baffles
    (:data:`LAYOUTS`), on carpet, 4–6 m wide and 3–5 m high at 5 cm.  The start lies on the left and
    the goal on the right, each at 0° or ±45°, facing roughly the other (or one corner off it).  Every draw comes from the ``generated map`` stream of
    ``seed`` (:mod:`rdkbook.seeding`): the same seed, the same map.  A draw in which ``footprint``
    (default the RDK's) cannot reach the goal on the default lattice is drawn again (from the next
    attempt's stream).

    Parameters
    ----------
    seed : int
    layout : str, optional
        One of :data:`LAYOUTS` (default: drawn).
    width, height : float, optional
        [m] (default: drawn, 4–6 m by 3–5 m).
    footprint : Footprint, optional
        The robot that must fit (default :data:`rdkbook.planning.lattice.RDK_FOOTPRINT`).
    resolution : float
        [m] (the paper: 5 cm).
    """
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise ValueError(f"seed={seed!r} must be an integer ≥ 0")
    if layout is not None and layout not in LAYOUTS:
        raise ValueError(f"layout {layout!r} must be one of {', '.join(LAYOUTS)}")
    footprint = RDK_FOOTPRINT if footprint is None else footprint
    for attempt in range(50):
        rng = generator("generated map", int(seed), attempt)
        kind = layout if layout is not None else str(rng.choice(LAYOUTS))
        w = float(width) if width is not None else float(np.round(rng.uniform(4.0, 6.0) / 0.5) * 0.5)
        h = float(height) if height is not None else float(np.round(rng.uniform(3.0, 5.0) / 0.5) * 0.5)
        obstacles, patches, features = _layout(rng, kind, w, h)
        y0 = float(np.round(rng.uniform(0.6, h - 0.6) / 0.05) * 0.05 + 0.025)
        y1 = float(np.round(rng.uniform(0.6, h - 0.6) / 0.05) * 0.05 + 0.025)
        # facing roughly the other end (0° or ±45°, as in the paper's examples), sometimes a corner off
        ahead = math.atan2(y1 - y0, w - 1.05)
        def facing(spread: float) -> float:
            angle = max(-math.pi / 4, min(math.pi / 4, round((ahead + spread) / (math.pi / 4)) * math.pi / 4))
            return float(HEADING_ANGLES[nearest_heading(angle)])
        start = (0.525, y0, facing(rng.choice([-1, 0, 0, 1]) * math.pi / 4))
        goal = (w - 0.525, y1, facing(0.0))
        m = map_from_boxes(w, h, resolution, ("carpet", "rocky"), obstacles, patches,
                           name=f"generated {seed}")
        cspace = configuration_space(m, footprint)
        (r0, c0), (r1, c1) = m.cell(*start[:2]), m.cell(*goal[:2])
        k0, k1 = nearest_heading(start[2]), nearest_heading(goal[2])
        if cspace.collision[k0, r0, c0] or cspace.collision[k1, r1, c1]:
            continue
        labels, _ = ndimage.label(cspace.fits, structure=np.ones((3, 3), dtype=bool))
        if labels[r0, c0] == 0 or labels[r0, c0] != labels[r1, c1]:
            continue
        # the lattice must reach it too (corners need their exits; a turn its sweep)
        planner = Planner(m, footprint, synthetic_model(), LatticeParams())
        if not planner.plan(start, goal, 0.0).found:
            continue
        return GeneratedMap(m, start, goal, int(seed), kind, tuple(features))
    raise ValueError(f"no reachable map for seed {seed} in 50 draws")  # pragma: no cover
