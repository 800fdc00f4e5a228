"""The planner's lattice for SBPL (issue 24): a motion-primitive file, the edge costs, an environment.

    python benchmarks/sbpl_lattice.py OUT_DIR --map field_20x20     # writes OUT_DIR/rdk.mprim, rdk.costs, field_20x20.cfg

SBPL's ``EnvironmentNAVXYTHETALAT`` reads the primitives of one heading from a ``.mprim`` file; this
module writes the planner's *current* lattice in that form, read from the planner itself: for every
heading ``k`` the successors of a state in the middle of an open all-carpet map
(:meth:`rdkbook.planning.planner.Planner.successors`, eager engine, μ = 0) — the 1, 2 and 4-step
straight segments and the ±1, ±2-heading corners with their exits.  A straight primitive's
intermediate poses follow its line at the heading's true angle (``atan2`` of its direction vector,
so SBPL checks the footprint where the planner does); a corner's first turn in place at the start
cell (nine poses through the turn, as the planner's swept footprint) and then walk the exit.

Edge costs: SBPL prices an action by ``max(linear, angular time)``, which is not the planner's
corner (turn, then walk the exit).  The costs file gives each action's cost exactly: the planner's
time at μ = 0 on carpet (fastest controller, post-corner speed on exits, the corner's turn in place),
in units of :data:`UNIT` seconds; the driver (``sbpl_driver.cpp``) sets them after SBPL has read the
primitives.  SBPL's heuristic is its own (a 2-D search in millimetres divided by ``nominalvel``):
``nominalvel`` is set to the fastest speed of any primitive in those units, so it stays admissible.

Nothing here is SBPL's code: these are the file formats its documentation and examples describe.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: Cost unit [s] of the costs file (SBPL's costs are integers): 10 µs, so rounding moves a plan's
#: cost by less than 10⁻⁴ of an edge.
UNIT = 1e-5
#: Poses per metre along a primitive's line (SBPL checks the footprint at every pose).
POSES_PER_M = 80
#: Poses through a corner's turn in place (the planner samples a turn's sweep the same way).
TURN_POSES = 9


@dataclass(frozen=True)
class Primitive:
    """One action of heading ``k``: to ``(dx, dy)`` cells and heading ``k1``, with its time [s]."""

    k: int
    dx: int
    dy: int
    k1: int
    time_s: float

    @property
    def is_corner(self) -> bool:
        return self.k1 != self.k


def planner_primitives(footprint=None, params=None, model=None) -> list[Primitive]:
    """The planner's primitives and their times at μ = 0 on carpet, read from its successors on an
    open 6 × 6 m carpet map (every primitive of every heading fits there)."""
    from rdkbook.planning import RDK_FOOTPRINT, LatticeParams, Map, Planner, default_model

    footprint = RDK_FOOTPRINT if footprint is None else footprint
    params = LatticeParams() if params is None else params
    model = default_model() if model is None else model
    n = 120
    m = Map(np.zeros((n, n), dtype=bool), np.zeros((n, n), dtype=np.int8), ("carpet",), 0.05, "open carpet")
    planner = Planner(m, footprint, model, params, engine="eager")
    successors = planner.successors(0.0)
    out = []
    for k in range(16):
        s = planner.state_id(k, n // 2, n // 2)
        for t, cost in successors(s):
            k1, row, col = planner.state_of(t)
            out.append(Primitive(k, col - n // 2, row - n // 2, k1, float(cost)))
    counts = {k: sum(p.k == k for p in out) for k in range(16)}
    if len(set(counts.values())) != 1:
        raise RuntimeError(f"headings with different numbers of primitives: {counts}")
    return out


def heading_angle(k: int) -> float:
    from rdkbook.planning import HEADING_VECTORS

    vx, vy = HEADING_VECTORS[k]
    return math.atan2(vy, vx)


def poses(p: Primitive, resolution: float) -> list[tuple[float, float, float]]:
    """The intermediate poses ``(x, y, θ)`` [m, m, rad] of a primitive, from ``(0, 0)``."""
    out = []
    if p.is_corner:
        a0, a1 = heading_angle(p.k), heading_angle(p.k1)
        turn = math.remainder(a1 - a0, 2 * math.pi)
        out += [(0.0, 0.0, a0 + turn * i / (TURN_POSES - 1)) for i in range(TURN_POSES)]
    theta = heading_angle(p.k1)
    x1, y1 = p.dx * resolution, p.dy * resolution
    n = max(2, int(math.ceil(math.hypot(x1, y1) * POSES_PER_M)) + 1)
    out += [(x1 * i / (n - 1), y1 * i / (n - 1), theta) for i in range(1 if p.is_corner else 0, n)]
    return out


def write_mprim(path: Path, prims: list[Primitive], resolution: float) -> Path:
    """SBPL's motion-primitive file: 16 angles, the primitives of each start angle in turn."""
    lines = [f"resolution_m: {resolution:.6f}", "numberofangles: 16", f"totalnumberofprimitives: {len(prims)}"]
    by_k: dict[int, int] = {}
    for p in sorted(prims, key=lambda p: p.k):
        i = by_k[p.k] = by_k.get(p.k, -1) + 1
        ps = poses(p, resolution)
        lines += [f"primID: {i}", f"startangle_c: {p.k}", f"endpose_c: {p.dx} {p.dy} {p.k1}",
                  "additionalactioncostmult: 1", f"intermediateposes: {len(ps)}"]
        lines += [f"{x:.6f} {y:.6f} {th:.6f}" for x, y, th in ps]
    path.write_text("\n".join(lines) + "\n")
    return path


def write_costs(path: Path, prims: list[Primitive]) -> Path:
    """``start angle, dx, dy, end angle, cost`` per line, the cost in :data:`UNIT` s."""
    path.write_text("".join(f"{p.k} {p.dx} {p.dy} {p.k1} {int(round(p.time_s / UNIT))}\n" for p in prims))
    return path


def nominal_velocity(prims: list[Primitive], resolution: float) -> float:
    """``nominalvel`` [SBPL's m/s] for costs in :data:`UNIT` s: the fastest primitive's speed, so
    SBPL's heuristic (millimetres / nominalvel) is a lower bound on the costs in the same units."""
    v = max(math.hypot(p.dx, p.dy) * resolution / p.time_s for p in prims)
    return v * UNIT * 1000 * (1 + 1e-9)


def write_env(path: Path, m, start, goal, nominalvel: float) -> Path:
    """SBPL's environment file: the obstacle grid (1 obstacle, 0 free; every action's footprint is
    checked: ``cost_possibly_circumscribed_thresh`` 0), cell size, start and goal at their cell
    centres (the planner's lattice states)."""
    ny, nx = m.shape

    def centre(pose):
        row, col = m.cell(pose[0], pose[1])
        x, y = m.centre(row, col)
        return f"{x:.6f} {y:.6f} {pose[2]:.6f}"

    rows = [" ".join("1" if v else "0" for v in m.obstacle[r]) for r in range(ny)]
    text = "\n".join([
        f"discretization(cells): {nx} {ny}", "obsthresh: 1", "cost_inscribed_thresh: 1",
        "cost_possibly_circumscribed_thresh: 0", f"cellsize(meters): {m.resolution:.6f}",
        f"nominalvel(mpersecs): {nominalvel:.9f}", "timetoturn45degsinplace(secs): 1.0",
        f"start(meters,rads): {centre(start)}", f"end(meters,rads): {centre(goal)}", "environment:", *rows])
    path.write_text(text + "\n")
    return path


def write_problem(folder: Path, name: str, m, start, goal, prims: list[Primitive] | None = None) -> dict:
    """Every file SBPL needs for one query on map ``m``; returns their paths and ``nominalvel``."""
    folder.mkdir(parents=True, exist_ok=True)
    prims = planner_primitives() if prims is None else prims
    v = nominal_velocity(prims, m.resolution)
    return {"mprim": str(write_mprim(folder / "rdk.mprim", prims, m.resolution)),
            "costs": str(write_costs(folder / "rdk.costs", prims)),
            "env": str(write_env(folder / f"{name}.cfg", m, start, goal, v)), "nominalvel": v, "unit_s": UNIT}


def main() -> None:
    from rdkbook.planning import FIELD_GOAL, FIELD_START, load_map, resolve_map

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("--map", default="field_20x20")
    args = parser.parse_args()
    m = load_map(resolve_map(args.map))
    print(write_problem(args.out, Path(args.map).stem, m, FIELD_START, FIELD_GOAL))


if __name__ == "__main__":
    main()
