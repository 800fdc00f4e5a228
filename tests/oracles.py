"""Independent oracles for the tests: what a plan's segments should say, computed by brute force from
the map's cells and from the closed form of a synthetic success model, without the code under test
(no lattice, no configuration space, no :class:`rdkbook.risk.success.SuccessModel` method).

A point robot's clearance ``δ`` (§IV-B, as :mod:`rdkbook.planning.lattice` defines it): over the cells a
segment's centre line passes through or touches, the least distance from a cell centre to the centre
of an obstacle cell or of a cell just outside the map, less half a cell.  A synthetic model's
``P(S̃(L); δ) = 1 − exp(−(δ/σ)²)`` tabulated on its δ grid, linear in between and to 0 at δ = 0;
eq. 8 ``P(S̃(l)) = P(S̃(L))^(l/L)``; eq. 9 ``J = l/v − μ log P``, the cheapest controller.
"""

from __future__ import annotations

import math

import numpy as np


def _touches(p0, p1, lo, hi, eps: float = 1e-9) -> bool:
    """The segment p0 → p1 meets the closed box [lo, hi] (Liang–Barsky clipping)."""
    t0, t1 = 0.0, 1.0
    for axis in (0, 1):
        d = p1[axis] - p0[axis]
        for p, q in ((-d, p0[axis] - (lo[axis] - eps)), (d, (hi[axis] + eps) - p0[axis])):
            if p == 0:
                if q < 0:
                    return False
            elif p < 0:
                t0 = max(t0, q / p)
            else:
                t1 = min(t1, q / p)
    return t0 <= t1


def cells_under(m, a, b) -> list[tuple[int, int]]:
    """``(row, col)`` of every cell of map ``m`` whose closed square the segment a → b [m] meets."""
    r = m.resolution
    out = []
    x0, x1 = sorted((a[0], b[0]))
    y0, y1 = sorted((a[1], b[1]))
    for row in range(max(0, int(y0 / r) - 1), min(m.shape[0], int(y1 / r) + 2)):
        for col in range(max(0, int(x0 / r) - 1), min(m.shape[1], int(x1 / r) + 2)):
            if _touches(a[:2], b[:2], (col * r, row * r), ((col + 1) * r, (row + 1) * r)):
                out.append((row, col))
    return out


def point_clearance(m, a, b) -> float:
    """A point robot's clearance δ [m] of the segment a → b on map ``m`` (see the module docstring)."""
    ny, nx = m.shape
    rows, cols = np.nonzero(m.obstacle)
    ring = [(-1, c) for c in range(-1, nx + 1)] + [(ny, c) for c in range(-1, nx + 1)]
    ring += [(rr, -1) for rr in range(ny)] + [(rr, nx) for rr in range(ny)]
    blocked = np.array(list(zip(rows, cols)) + ring, dtype=float)
    least = min(float(np.min(np.hypot(blocked[:, 0] - row, blocked[:, 1] - col))) for row, col in cells_under(m, a, b))
    return (least - 0.5) * m.resolution


def roughest_terrain(m, a, b) -> str:
    """The roughest terrain (largest index: maps order terrains smoothest first) under a → b."""
    return m.terrains[max(int(m.terrain[row, col]) for row, col in cells_under(m, a, b))]


def synthetic_p_length(spread: float, delta: float, grid) -> float:
    """``P(S̃(L); δ)`` of a synthetic model with spread σ on its δ grid (linear, 0 at δ = 0)."""
    grid = np.asarray(grid, dtype=float)
    table = 1.0 - np.exp(-((grid / spread) ** 2))
    return float(np.interp(delta, np.concatenate([[0.0], grid]), np.concatenate([[0.0], table])))


def synthetic_segment(spread: dict, speeds: dict, terrain: str, length: float, delta: float, mu: float,
                      grid, characteristic_length: float = 1.0) -> tuple[str, float, float, float]:
    """``(controller, time, P, J)`` of a segment under a synthetic model: eq. 9's cheapest controller
    (the first on ties)."""
    best = None
    for controller in dict.fromkeys(c for c, _ in spread):
        time = length / speeds[(controller, terrain)]
        p = synthetic_p_length(spread[(controller, terrain)], delta, grid) ** (length / characteristic_length)
        cost = time - mu * math.log(p) if mu > 0 else time
        if best is None or cost < best[3]:
            best = (controller, time, p, cost)
    return best


class MeasuredTable:
    """A shipped success table (``data/success*.csv``, schema in ``data/SUCCESS.md``) read with
    pandas alone: ``P`` by section kind (``steady``, ``corner``: the section after a turn in place,
    never safer nor faster than a steady one; ``turn``: the turn in place itself, the least over the
    controllers), linear in δ and 0 at δ = 0, per characteristic length ``L``."""

    def __init__(self, path) -> None:
        import pandas as pd

        self.table = pd.read_csv(path)
        self.length = float(self.table["length_m"].iloc[0])

    def _rows(self, kind: str, controller: str, terrain: str):
        t = self.table
        return t[(t["start"] == kind) & (t["controller"] == controller) & (t["terrain"] == terrain)].sort_values("delta_m")

    def _p(self, kind, controller, terrain, delta) -> float:
        rows = self._rows(kind, controller, terrain)
        grid = np.concatenate([[0.0], rows["delta_m"].to_numpy(float)])
        table = np.concatenate([[0.0], rows["p_model"].to_numpy(float)])
        return float(np.interp(delta, grid, table)) if delta > 0 else 0.0

    def p_length(self, controller: str, terrain: str, delta: float, corner: bool) -> float:
        steady = self._p("steady", controller, terrain, delta)
        return min(steady, self._p("corner", controller, terrain, delta)) if corner else steady

    def p_segment(self, controller: str, terrain: str, delta: float, length: float, corner: bool) -> float:
        return self.p_length(controller, terrain, delta, corner) ** (length / self.length)

    def speed(self, controller: str, terrain: str, corner: bool) -> float:
        steady = float(self._rows("steady", controller, terrain)["speed_m_s"].iloc[0])
        return min(steady, float(self._rows("corner", controller, terrain)["speed_m_s"].iloc[0])) if corner else steady

    def p_turn(self, terrain: str, delta: float) -> float:
        controllers = self.table["controller"].unique()
        return min(self._p("turn", c, terrain, delta) for c in controllers)


def sideways_clearance_scan(cspace, x: float, y: float, heading: float, side: int, reach: float = 0.6,
                            step: float = 0.005) -> float:
    """:func:`rdkbook.execution.validation.sideways_clearance` one push after the other: push the robot
    at ``(x, y)`` (the lattice heading nearest ``heading``) sideways by ``0, step, 2 step, …`` and
    return the first push that leaves the map or lands in a colliding cell (``Map.cell``), else
    ``reach``."""
    from rdkbook.planning.lattice import HEADING_ANGLES, nearest_heading

    k = nearest_heading(heading)
    theta = float(HEADING_ANGLES[k])
    nx, ny = -math.sin(theta) * side, math.cos(theta) * side
    m = cspace.map
    for t in np.arange(0.0, reach, step):
        px, py = x + t * nx, y + t * ny
        if not (0 <= px < m.width and 0 <= py < m.height):
            return float(t)
        row, col = m.cell(px, py)
        if cspace.collision[k, row, col]:
            return float(t)
    return float(reach)
