"""The (x, y, θ) lattice: headings, motion primitives, configuration space, clearance, edge costs.

The paper discretises the plane at 5 cm and the heading at 22.5° (§IV-A, §V-B) and plans with
"action spaces that obey the constraints" of the robot: the controllers track straight line
segments (§III-C) and the turn-in-place gait changes heading between them (§IV-C).  So a state is
``(θ index k, row, col)`` and its edges are

- **straight segments** along heading ``k`` of ``m`` *steps* for each ``m`` in
  :attr:`LatticeParams.steps`; one step is the direction vector of the heading in cells,
  :data:`HEADING_VECTORS` = (1, 0), (2, 1), (1, 1), (1, 2), … — the vectors that end exactly on a
  cell.  Heading ``k`` therefore points at ``atan2(dy, dx)`` (:data:`HEADING_ANGLES`: 0°, 26.6°,
  45°, 63.4°, …), the usual lattice stand-in for multiples of 22.5°;
- **turns in place** to the two neighbouring headings.

Configuration space and clearance (§IV-B)
-----------------------------------------
The robot is a :class:`Footprint`: a point or a rectangle (the RDK: 0.50 × 0.40 m, §V-B) centred on
its body centre.  At heading ``k`` it collides in cell ``p`` when its rotated rectangle overlaps
(with positive area) an obstacle cell or leaves the map: a dilation of the obstacle grid by the
rectangle rasterised at that angle (:func:`footprint_kernel`, ``scipy.ndimage``).  A point robot
collides in obstacle cells only.  The clearance of a state is, as the paper defines ``δ``, the
distance to the closest collision state — at the same heading, since the robot tracks a line and
its error ``e`` is a displacement.  On the grid: the Euclidean distance from the cell centre to the
centre of the nearest colliding cell of that heading, less half a cell, because the boundary of the
collision region lies between the two centres (for a point robot next to a wall: 2.5 cm at 5 cm
cells, the distance from the cell centre to the wall).  Free states thus have ``δ ≥ r/2 > 0``.

A segment's clearance ``δ_i`` is the minimum over the cells its centre line passes through
(:func:`supercover`, corner touches included); it is collision-free when all of those cells are.
A turn must also keep clear of the area the rectangle sweeps while it rotates
(:func:`swept_kernel`).

Terrain of a segment
--------------------
"If any part of the segment touches rough terrain then that segment is on rough terrain" (§IV-C):
the cells the segment's **centre line** passes through.  (A reading by the whole footprint —
rough as soon as one foot may land on rocks — prices a 0.4 m rocky throat as 0.9 m of rocks: the
trials' rough-terrain tables are measured with all six feet on rocks, so that reading made
Example 1's gap-2 plans 0.25 more pessimistic than their execution; with the centre line, half
the feet are on the rough side when the segment enters it.)  The roughest terrain is the largest
terrain index of the map (:mod:`rdkbook.planning.maps` orders terrains smoothest first).

Costs
-----
An edge's cost is eq. 9's ``J = t − μ log P(S̃)`` with the best controller (:func:`rdkbook.risk.success.segment_costs`).
Edges with the same length, terrain and clearance cost the same for every μ, so the lattice groups
them into *cost classes* once; a new μ re-costs only the classes (a few thousand, vectorised) and the
search looks each edge's cost up through its class (:func:`rdkbook.planning.search.arastar_ids`).  A corner's
turn in place costs the time the turn-in-place gait needs beyond ``θ_max`` (:data:`TURN_IN_PLACE_RATE`)
and its risk, ``−μ log P_turn(ρ, δ_turn)``: ``δ_turn`` is the nearest collision in any direction over
every heading it turns through (the robot strays from the corner in any direction while it lands
and turns) and ``P_turn`` the turn table of :class:`rdkbook.risk.success.SuccessModel` (``corner``
trials).  As in the paper (``LatticeParams(charge_turns=False)``, the ablation) a free turn costs
nothing and carries no risk.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..risk.success import SuccessModel, check_mu, segment_costs
from ..robot.vehicle import RDK, VehicleParams
from .maps import Map

__all__ = [
    "N_HEADINGS",
    "HEADING_VECTORS",
    "HEADING_ANGLES",
    "TURN_IN_PLACE_RATE",
    "TURN_CONTROLLER",
    "STRAIGHT",
    "TURN",
    "CORNER",
    "Footprint",
    "POINT",
    "RDK_FOOTPRINT",
    "footprint_kernel",
    "footprint_kernels",
    "swept_kernel",
    "supercover",
    "ConfigurationSpace",
    "configuration_space",
    "clearance_of",
    "corner_turn_log_p",
    "turn_risk",
    "TURN_CLEARANCE_REACH",
    "turn_d2_cap",
    "turn_d2_cap_of",
    "LatticeParams",
    "Lattice",
    "EdgeCosts",
    "build_lattice",
    "nearest_heading",
    "state_id",
    "state_of",
    "state_pose",
]

N_HEADINGS = 16
#: Direction vector ``(dx, dy)`` in cells of each heading index (one *step*).
HEADING_VECTORS: tuple[tuple[int, int], ...] = (
    (1, 0), (2, 1), (1, 1), (1, 2), (0, 1), (-1, 2), (-1, 1), (-2, 1),
    (-1, 0), (-2, -1), (-1, -1), (-1, -2), (0, -1), (1, -2), (1, -1), (2, -1),
)
#: The angle [rad] of each heading: that of its direction vector, in (−π, π].
HEADING_ANGLES: np.ndarray = np.arctan2([v[1] for v in HEADING_VECTORS], [v[0] for v in HEADING_VECTORS])
HEADING_ANGLES.flags.writeable = False
#: Yaw rate [rad/s] of the turn-in-place gait (Table I) in the simulator, measured by
#: ``rdkbook.robot.calibration.measure_turn_in_place(seed=400)`` (``rdkbook gaits`` prints it): a full
#: turn takes about 30 s, so a 22.5° turn about 1.9 s.
TURN_IN_PLACE_RATE = 0.2096
#: The controller name the plans give turns in place.
TURN_CONTROLLER = "turn_in_place"
#: :attr:`Lattice.class_kind` of a straight segment, a free turn in place, and a corner.
STRAIGHT, TURN, CORNER = 0, 1, 2


def state_id(shape: tuple[int, int], k: int, row: int, col: int) -> int:
    """State id ``(k · ny + row) · nx + col`` of ``(k, row, col)`` on a map of ``shape = (ny, nx)``
    (heading-major; the same ids for the eager and the lazy lattice)."""
    ny, nx = shape
    return (k * ny + row) * nx + col


def state_of(shape: tuple[int, int], s: int) -> tuple[int, int, int]:
    """``(k, row, col)`` of state id ``s`` on a map of ``shape = (ny, nx)``."""
    ny, nx = shape
    k, rest = divmod(int(s), ny * nx)
    row, col = divmod(rest, nx)
    return k, row, col


def model_terrains(m: Map, model: SuccessModel) -> np.ndarray:
    """Index into ``model.terrains`` of each of the map's terrains (``ValueError`` naming the
    terrains the model lacks)."""
    missing = [t for t in m.terrains if t not in model.terrains]
    if missing:
        raise ValueError(f"the success model has no data for terrain(s) {', '.join(missing)} of map "
                         f"{m.name!r}; it covers {', '.join(model.terrains)}")
    return np.array([model.terrains.index(t) for t in m.terrains])


def state_pose(m: Map, s: int) -> tuple[float, float, float]:
    """``(x, y, θ)`` [m, m, rad] of state ``s`` of map ``m``: its cell centre and heading angle."""
    k, row, col = state_of(m.shape, s)
    x, y = m.centre(row, col)
    return (x, y, float(HEADING_ANGLES[k]))


def nearest_heading(theta: float) -> int:
    """Index of the heading whose angle is closest to ``theta`` [rad]."""
    diff = (HEADING_ANGLES - float(theta) + math.pi) % (2 * math.pi) - math.pi
    return int(np.argmin(np.abs(diff)))


def _turn_angle(k0: int, k1: int) -> float:
    """Signed angle [rad] turned from heading ``k0`` to ``k1`` (the short way)."""
    return float((HEADING_ANGLES[k1] - HEADING_ANGLES[k0] + math.pi) % (2 * math.pi) - math.pi)


# ---------------------------------------------------------------------- the robot
@dataclass(frozen=True)
class Footprint:
    """The robot for collision checks: a rectangle centred on its body centre, or a point.

    Parameters
    ----------
    length : float
        Extent along the heading [m]; 0 with ``width = 0`` for a point robot.
    width : float
        Extent across the heading [m].
    """

    length: float = 0.0
    width: float = 0.0

    def __post_init__(self) -> None:
        for name in ("length", "width"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"footprint {name}={value!r} m must be a finite number ≥ 0")

    @classmethod
    def of(cls, params: VehicleParams = RDK) -> "Footprint":
        """The outline including the legs of a :class:`~rdkbook.robot.vehicle.VehicleParams` (§V-B)."""
        return cls(params.footprint_length, params.footprint_width)

    @property
    def is_point(self) -> bool:
        return self.length == 0 and self.width == 0

    def corners(self, x: float, y: float, theta: float) -> np.ndarray:
        """``(4, 2)`` corners [m] of the rectangle at pose ``(x, y, θ)``."""
        c, s = math.cos(theta), math.sin(theta)
        a, b = self.length / 2, self.width / 2
        local = np.array([(-a, -b), (a, -b), (a, b), (-a, b)])
        return np.column_stack([x + c * local[:, 0] - s * local[:, 1], y + s * local[:, 0] + c * local[:, 1]])


POINT = Footprint()
RDK_FOOTPRINT = Footprint.of(RDK)


def footprint_kernel(footprint: Footprint, angle: float, resolution: float) -> np.ndarray:
    """The cells a footprint centred in cell (0, 0) and turned by ``angle`` overlaps.

    Returns a square bool array of odd side ``2R + 1``; entry ``[R + dr, R + dc]`` is True when the
    open rectangle and the cell ``(dr, dc)`` (a square of side ``resolution``) share positive area
    (separating-axis test on the two squares' axes and the rectangle's; touching is not overlap).
    The centre cell is always in (so a point robot's kernel is that cell alone).
    """
    return footprint_kernels(footprint, [angle], resolution)[0]


def footprint_kernels(footprint: Footprint, angles, resolution: float) -> np.ndarray:
    """:func:`footprint_kernel` at each of ``angles``, stacked: ``(len(angles), 2R + 1, 2R + 1)``
    (the side depends on the footprint alone).  One array expression for all the angles: a lattice's
    16 headings and its 16 turns' 9 sampled angles each were 160 calls of a few dozen µs."""
    a, b = footprint.length / 2, footprint.width / 2
    half = resolution / 2
    radius = int(math.ceil(math.hypot(a, b) / resolution)) + 1
    d = np.arange(-radius, radius + 1) * resolution
    dy, dx = np.meshgrid(d, d, indexing="ij")
    cos = np.array([math.cos(angle) for angle in angles], dtype=float)[:, None, None]
    sin = np.array([math.sin(angle) for angle in angles], dtype=float)[:, None, None]
    c, s = np.abs(cos), np.abs(sin)
    tol = 1e-9 * resolution
    u = np.abs(dx * cos + dy * sin)   # centre distance along the heading
    w = np.abs(-dx * sin + dy * cos)  # … across it
    overlap = (
        (np.abs(dx) < half + a * c + b * s - tol)
        & (np.abs(dy) < half + a * s + b * c - tol)
        & (u < a + half * (c + s) - tol)
        & (w < b + half * (c + s) - tol)
    )
    overlap[:, radius, radius] = True
    return overlap


def swept_kernel(footprint: Footprint, angle0: float, angle1: float, resolution: float,
                 samples: int = 8) -> np.ndarray:
    """Cells overlapped while the footprint turns in place from ``angle0`` to ``angle1``.

    The union of :func:`footprint_kernel` at ``samples + 1`` evenly spaced angles; with 8 samples of a
    22.5° turn a corner of the RDK's footprint bulges less than 0.5 mm beyond the sampled outlines.
    """
    delta = (angle1 - angle0 + math.pi) % (2 * math.pi) - math.pi
    return footprint_kernels(footprint, [angle0 + delta * i / samples for i in range(samples + 1)], resolution).any(axis=0)


def supercover(dx: int, dy: int) -> list[tuple[int, int]]:
    """The cells ``(dr, dc)`` that the segment from the centre of cell (0, 0) to that of ``(dy, dx)``
    passes through or touches (a corner touch counts), in order along the segment."""
    cells = []
    n = max(abs(dx), abs(dy))
    for r in range(min(0, dy) - 1, max(0, dy) + 2):
        for c in range(min(0, dx) - 1, max(0, dx) + 2):
            # the segment meets the closed square |x − c| ≤ ½, |y − r| ≤ ½ (separating axes)
            if abs(c * dy - r * dx) > 0.5 * (abs(dx) + abs(dy)) + 1e-12:
                continue
            if min(0, dx) - 0.5 <= c <= max(0, dx) + 0.5 and min(0, dy) - 0.5 <= r <= max(0, dy) + 0.5:
                cells.append((r, c))
    cells.sort(key=lambda rc: rc[0] * dy + rc[1] * dx)
    return cells if n else [(0, 0)]


# ---------------------------------------------------------------------- C-space
def _shift(a: np.ndarray, dr: int, dc: int, fill) -> np.ndarray:
    """``b[r, c] = a[r + dr, c + dc]`` on the last two axes, ``fill`` where that lies off the grid."""
    ny, nx = a.shape[-2:]
    out = np.full(a.shape, fill, dtype=a.dtype)
    r0, r1 = max(0, -dr), min(ny, ny - dr)
    c0, c1 = max(0, -dc), min(nx, nx - dc)
    if r0 < r1 and c0 < c1:
        out[..., r0:r1, c0:c1] = a[..., r0 + dr:r1 + dr, c0 + dc:c1 + dc]
    return out


def _under(grid: np.ndarray, kernel: np.ndarray, outside: int) -> np.ndarray:
    """``out[p] = max over the kernel's cells o of grid[p + o]`` (``outside`` off the map)."""
    from scipy import ndimage

    return ndimage.maximum_filter(grid, footprint=kernel, mode="constant", cval=outside)


def _dilate_max(grid: np.ndarray, kernel: np.ndarray, outside: int) -> np.ndarray:
    """:func:`_under` for small non-negative integer grids (obstacles, terrain indices), fast.

    ``max ≥ v`` under the kernel exactly where some cell ``≥ v`` is, for each level ``v``; each
    kernel row is a few runs of cells, and the count of marked cells in a run of a grid row is a
    difference of row-wise cumulative sums — a few lookups per kernel row instead of one per
    kernel cell (compiled: :func:`rdkbook.planning._kernels.any_in_runs`).
    """
    return _dilate_max_each(grid, [kernel], outside)[0]


def _dilate_max_each(grid: np.ndarray, kernels, outside: int) -> list[np.ndarray]:
    """:func:`_dilate_max` of ``grid`` under each of ``kernels`` (squares of one odd side, as
    :func:`footprint_kernels` makes them): the grid is padded and summed once for all of them."""
    from . import _kernels

    grid = np.asarray(grid)
    ny, nx = grid.shape
    sizes = {kernel.shape for kernel in kernels}
    if len(sizes) != 1 or len({*next(iter(sizes))}) != 1:
        raise ValueError(f"the kernels must be squares of one side, got shapes {sorted(sizes)}")
    radius = next(iter(sizes))[0] // 2
    top = max(int(grid.max(initial=0)), int(outside))
    sums = []  # per level: the row-wise cumulative sums of the cells ≥ level, the grid padded by the radius
    for level in range(1, top + 1):
        marked = np.full((ny + 2 * radius, nx + 2 * radius), outside >= level)
        marked[radius:radius + ny, radius:radius + nx] = grid >= level
        csum = np.zeros((ny + 2 * radius, nx + 2 * radius + 1), dtype=np.int32)
        np.cumsum(marked, axis=1, out=csum[:, 1:])
        sums.append(csum)
    dilated = []
    for kernel in kernels:
        # the runs (kernel row, first column, last column + 1): where each row, padded with False, changes
        # (row by row, left to right: a run's first column, then its end)
        padded = np.zeros((kernel.shape[0], kernel.shape[1] + 2), dtype=np.int8)  # (np.pad: 70 µs, this 4)
        padded[:, 1:-1] = kernel.astype(bool)
        rows, edges = np.nonzero(np.diff(padded, axis=1))
        run_table = np.stack([rows[::2], edges[::2], edges[1::2]], axis=1).astype(np.int64)
        out = np.zeros((ny, nx), dtype=grid.dtype)
        for level, csum in enumerate(sums, start=1):
            out[_kernels.any_in_runs(csum, run_table, ny, nx)] = level
        dilated.append(out)
    return dilated


@dataclass(frozen=True, eq=False)
class ConfigurationSpace:
    """Collision, clearance and footprint terrain of every state ``(k, row, col)``.

    Attributes
    ----------
    map : Map
    footprint : Footprint
    collision : bool array (16, ny, nx)
        The robot at heading ``k`` in that cell overlaps an obstacle or leaves the map.
    distance2 : int32 array (16, ny, nx)
        Squared distance, in cells², from the cell centre to the centre of the nearest colliding
        cell of the same heading (0 in collision).  Exact integers, so equal clearances compare equal.
    terrain : int8 array (16, ny, nx)
        The terrain index under the state's cell centre (the same at every heading; see "Terrain
        of a segment" above).
    """

    map: Map
    footprint: Footprint
    collision: np.ndarray
    distance2: np.ndarray
    terrain: np.ndarray

    @property
    def clearance(self) -> np.ndarray:
        """``δ`` [m] of every state: the distance to the nearest collision state, less half a cell
        (0 in collision)."""
        return clearance_of(self.distance2, self.map.resolution)

    @property
    def fits(self) -> np.ndarray:
        """``(ny, nx)``: cells where the robot fits at some heading (the heuristic's 2-D graph)."""
        return ~self.collision.all(axis=0)


def clearance_of(distance2: np.ndarray, resolution: float) -> np.ndarray:
    """``δ = (√d² − ½) · r`` [m] for squared centre distances ``d²`` in cells² (0 where ``d² = 0``)."""
    distance2 = np.asarray(distance2)
    return np.where(distance2 > 0, (np.sqrt(distance2) - 0.5) * resolution, 0.0)


def configuration_space(m: Map, footprint: Footprint = RDK_FOOTPRINT) -> ConfigurationSpace:
    """Rasterise the footprint at the 16 headings and dilate the obstacles with it (§IV-B)."""
    ny, nx = m.shape
    obstacle = m.obstacle.astype(np.uint8)
    collision = np.empty((N_HEADINGS, ny, nx), dtype=bool)
    distance2 = np.empty((N_HEADINGS, ny, nx), dtype=np.int32)
    terrain = np.empty((N_HEADINGS, ny, nx), dtype=np.int8)
    from . import _kernels

    kernels = footprint_kernels(footprint, HEADING_ANGLES, m.resolution)
    for k, dilated in enumerate(_dilate_max_each(obstacle, kernels, 1)):
        collision[k] = dilated.astype(bool)
        # the nearest collision cell of every cell; the ring just outside the map collides too
        colliding = np.ones((ny + 2, nx + 2), dtype=bool)
        colliding[1:-1, 1:-1] = collision[k]
        distance2[k] = _kernels.squared_edt(colliding)[1:-1, 1:-1]
        terrain[k] = m.terrain  # the terrain under the centre line (see the module docstring)
    for a in (collision, distance2, terrain):
        a.flags.writeable = False
    return ConfigurationSpace(m, footprint, collision, distance2, terrain)


# ---------------------------------------------------------------------- the lattice
@dataclass(frozen=True)
class LatticeParams:
    """Motion primitives and the turn model.

    Parameters
    ----------
    steps : tuple of int
        Lengths of the straight segments in direction-vector steps: ``(1, 2, 4)`` gives 5, 10 and
        20 cm along the axes, 7–28 cm on diagonals and 11–45 cm along (2, 1) at 5 cm.
    turn_rate : float
        Yaw rate ω [rad/s] of the turn-in-place gait (measured: :data:`TURN_IN_PLACE_RATE`).
    charge_turns : bool
        True (default): **corners as the controller executes them** (§III-C).  The hybrid law turns
        in place only while the heading error exceeds ``θ_max`` and absorbs the rest while walking,
        so a change of heading by ``Δθ`` costs ``max(0, |Δθ| − θ_max) / ω``, and the line after it
        starts from rest with a heading error of about ``θ_max``.  The lattice therefore has no
        separate turn edges: a *corner* edge turns by up to :attr:`max_corner` headings and then
        walks an exit segment of about :attr:`exit_length` metres, priced with the success model's
        post-corner table (:attr:`rdkbook.risk.success.SuccessModel.corner_p`).  Corners are thus at
        least one exit length apart, longer than the follower's half-step.
        False: the paper's ablation (§IV-C, "we assign no cost for switching between tracking line
        segments of different angles"): free turns in place to the neighbouring headings, no corner
        risk.
    max_heading_error : float
        ``θ_max`` [rad] of the controllers (§III-C: 15°).
    exit_length : float
        Length [m] of the exit segment after a corner: the post-corner trials score the first
        ``exit_length`` metres after the turn (``rdkbook.risk.trials``).  Rounded per heading to whole steps.
    max_corner : int
        Largest corner, in heading indices (2: 45°, the largest corner the corner trials
        characterise; a larger change of heading takes two corners an exit apart).
    turn_margin : float
        Clearance [m] a turn in place keeps around its sweep: the sweep is that of the footprint
        grown by this much on every side.  0 (default): the paper's check of the sweep at the
        corner itself.  The robot does not turn exactly on the corner (it strays a few centimetres
        from it between the end of the line before and the end of the turn,
        :func:`rdkbook.course.analysis.turn_stray`); the planner prices that risk
        (:meth:`rdkbook.risk.success.SuccessModel.turn_log_p`), and a margin forbids, on top of it,
        the turns whose grown sweep would touch.
    turn_overhead : float
        Extra time [s] per corner: the controller decides only at half-cycle instants, so a turn in
        place ends up to one half cycle (0.5 s for the Table I turn gait) after the heading error
        has fallen below ``θ_max``; on average half of one.
    """

    steps: tuple[int, ...] = (1, 2, 4)
    turn_rate: float = TURN_IN_PLACE_RATE
    charge_turns: bool = True
    max_heading_error: float = math.radians(15.0)
    exit_length: float = 0.5
    max_corner: int = 2
    turn_overhead: float = 0.25
    turn_margin: float = 0.0

    def __post_init__(self) -> None:
        steps = tuple(self.steps)
        positive = all(isinstance(m, (int, np.integer)) and m >= 1 for m in steps)
        if not steps or not positive or len(set(steps)) != len(steps):
            raise ValueError(f"steps={self.steps!r} must be distinct positive integers")
        object.__setattr__(self, "steps", tuple(sorted(int(m) for m in steps)))
        if not (math.isfinite(self.turn_rate) and self.turn_rate > 0):
            raise ValueError(f"turn_rate={self.turn_rate!r} rad/s must be a positive number")
        if not (math.isfinite(self.max_heading_error) and 0 <= self.max_heading_error < math.pi / 2):
            raise ValueError(f"max_heading_error={self.max_heading_error!r} rad must lie in [0, π/2)")
        if not (math.isfinite(self.exit_length) and self.exit_length > 0):
            raise ValueError(f"exit_length={self.exit_length!r} m must be a positive number")
        if not (isinstance(self.turn_margin, (int, float, np.integer, np.floating))
                and not isinstance(self.turn_margin, bool) and math.isfinite(self.turn_margin)
                and self.turn_margin >= 0):
            raise ValueError(f"turn_margin={self.turn_margin!r} m must be a distance ≥ 0")
        if not (math.isfinite(self.turn_overhead) and self.turn_overhead >= 0):
            raise ValueError(f"turn_overhead={self.turn_overhead!r} s must be a number ≥ 0")
        if not (isinstance(self.max_corner, (int, np.integer)) and 1 <= self.max_corner <= N_HEADINGS // 2):
            raise ValueError(f"max_corner={self.max_corner!r} must be an integer from 1 to {N_HEADINGS // 2}")

    @property
    def corner_turns(self) -> tuple[int, ...]:
        """The heading changes ``Δk`` of the corner primitives: +1, −1, +2, −2, … (charged turns),
        or the two turns in place ±1 (free turns)."""
        if not self.charge_turns:
            return (1, -1)
        out: list[int] = []
        for d in range(1, self.max_corner + 1):
            out += [d, -d] if d < N_HEADINGS // 2 else [d]
        return tuple(out)

    @property
    def n_primitives(self) -> int:
        """Straight segments plus the turns (free) or corners (charged)."""
        return len(self.steps) + len(self.corner_turns)

    def exit_steps(self, k: int, resolution: float) -> int:
        """Steps of heading ``k`` closest to :attr:`exit_length` (at least one)."""
        vx, vy = HEADING_VECTORS[k]
        return max(1, int(round(self.exit_length / (math.hypot(vx, vy) * resolution))))

    def turning_footprint(self, footprint: "Footprint") -> "Footprint":
        """The outline whose sweep a turn in place must keep clear: ``footprint`` grown by
        :attr:`turn_margin` on every side (``footprint`` itself when the margin is 0)."""
        if self.turn_margin == 0:
            return footprint
        return Footprint(footprint.length + 2 * self.turn_margin, footprint.width + 2 * self.turn_margin)

    def corner_time(self, turn: np.ndarray) -> np.ndarray:
        """``max(0, |Δθ| − θ_max) / ω`` [s], plus :attr:`turn_overhead` when it turns at all: what
        the hybrid controller spends turning in place at a corner of ``Δθ``."""
        beyond = np.maximum(0.0, np.abs(np.asarray(turn, dtype=float)) - self.max_heading_error)
        return beyond / self.turn_rate + np.where(beyond > 0, self.turn_overhead, 0.0)


@dataclass(frozen=True)
class EdgeCosts:
    """Eq. 9 costs of every cost class of a lattice for one μ.

    Attributes
    ----------
    mu : float
    cost, time, log_p : float arrays (n_classes,)
        ``J``, ``t`` [s] and ``log P(S̃)`` of the best controller (turns: their time, 0; the cost is
        0 for free turns).
    controller : int array (n_classes,)
        Index into ``model.controllers``; −1 for turns in place.
    cost_list : list of float
        ``cost`` as a Python list, for :func:`rdkbook.planning.search.arastar_ids`.
    """

    mu: float
    cost: np.ndarray
    time: np.ndarray
    log_p: np.ndarray
    controller: np.ndarray
    cost_list: list


@dataclass(frozen=True, eq=False)
class Lattice:
    """The state lattice of a map and robot: edges in compressed sparse rows, grouped in cost classes.

    State ``s = (k · ny + row) · nx + col`` (heading-major).  The edges leaving ``s`` are
    ``indptr[s] … indptr[s + 1] − 1``.  Build with :func:`build_lattice`.

    Attributes
    ----------
    cspace : ConfigurationSpace
    params : LatticeParams
    indptr : int64 array (n_states + 1,)
    target : int32 array (n_edges,)
    primitive : int8 array (n_edges,)
        Index ``i < len(steps)``: a straight segment of ``steps[i]`` steps; ``len(steps) + j``: the
        turn (free turns) or corner (charged turns) ``params.corner_turns[j]`` — with free turns
        ``len(steps)`` turns left (to ``k + 1``) and ``len(steps) + 1`` right.
    edge_class : int32 array (n_edges,)
        Cost class of every edge.
    class_length, class_clearance, class_turn : float arrays (n_classes,)
        Segment length [m], clearance ``δ_i`` [m] and size of the turn [rad]: a straight class has
        ``class_turn = 0``; a free turn only its angle (length, clearance and terrain 0; a turn's
        clearance is that of its two states in :attr:`cspace`); a corner its angle and the length,
        clearance and terrain of its exit segment.
    class_terrain : int8 array (n_classes,)
        Terrain index (into ``map.terrains``) of a straight class or a corner's exit.
    class_kind : int8 array (n_classes,)
        :data:`STRAIGHT`, :data:`TURN` (a free turn in place) or :data:`CORNER`.
    class_turn_clearance, class_turn_terrain : arrays (n_classes,)
        A corner's turn in place: its clearance [m] (the nearest collision, in any direction, over
        every heading it turns through; capped by :func:`turn_d2_cap`) and the terrain index under it
        (0 for other classes).
    """

    cspace: ConfigurationSpace
    params: LatticeParams
    indptr: np.ndarray
    target: np.ndarray
    primitive: np.ndarray
    edge_class: np.ndarray
    class_length: np.ndarray
    class_clearance: np.ndarray
    class_terrain: np.ndarray
    class_turn: np.ndarray
    class_kind: np.ndarray
    class_turn_clearance: np.ndarray
    class_turn_terrain: np.ndarray

    def __post_init__(self) -> None:
        for name in ("indptr", "target", "primitive", "edge_class", "class_length", "class_clearance",
                     "class_terrain", "class_turn", "class_kind", "class_turn_clearance", "class_turn_terrain"):
            getattr(self, name).flags.writeable = False
        # the search's containers, converted once (indexing numpy from Python is slow)
        object.__setattr__(self, "_lists", (self.indptr.tolist(), self.target.tolist(), self.edge_class.tolist()))

    # ------------------------------------------------------------------ sizes and ids
    @property
    def map(self) -> Map:
        return self.cspace.map

    @property
    def n_states(self) -> int:
        return len(self.indptr) - 1

    @property
    def n_edges(self) -> int:
        return len(self.target)

    @property
    def n_classes(self) -> int:
        return len(self.class_length)

    @property
    def search_lists(self) -> tuple[list, list, list]:
        """``(indptr, target, edge_class)`` as Python lists for :func:`rdkbook.planning.search.arastar_ids`."""
        return self._lists

    def state_id(self, k: int, row: int, col: int) -> int:
        return state_id(self.map.shape, k, row, col)

    def state_of(self, s: int) -> tuple[int, int, int]:
        """``(k, row, col)`` of state ``s``."""
        return state_of(self.map.shape, s)

    def pose(self, s: int) -> tuple[float, float, float]:
        """``(x, y, θ)`` [m, m, rad] of state ``s``: its cell centre and heading angle."""
        return state_pose(self.map, s)

    def edge(self, s: int, t: int) -> int:
        """Index of the edge ``s → t``; ``ValueError`` if there is none."""
        lo, hi = int(self.indptr[s]), int(self.indptr[s + 1])
        hits = np.flatnonzero(self.target[lo:hi] == t)
        if hits.size == 0:
            raise ValueError(f"the lattice has no edge from state {s} to state {t}")
        return lo + int(hits[0])

    # ------------------------------------------------------------------ costs
    def model_terrains(self, model: SuccessModel) -> np.ndarray:
        """Index into ``model.terrains`` of each of the map's terrains."""
        return model_terrains(self.map, model)

    def costs(self, model: SuccessModel, mu: float) -> EdgeCosts:
        """Eq. 9 for every cost class at once (vectorised; milliseconds, no rebuild).

        Straight classes go through :func:`rdkbook.risk.success.segment_costs` (best controller per
        segment).  A corner costs its turn in place, ``max(0, |Δθ| − θ_max) / ω``
        (:meth:`LatticeParams.corner_time`), plus its exit segment priced with the post-corner
        table (``segment_costs(…, corner=True)``: from rest, heading off by about ``θ_max``).  A
        free turn (``charge_turns=False``) costs 0 and reports ``|Δθ| / ω`` as its time.
        """
        kind = self.class_kind
        straight, turn, corner = kind == STRAIGHT, kind == TURN, kind == CORNER
        terrains = self.model_terrains(model)
        cost = np.empty(self.n_classes)
        time = np.empty(self.n_classes)
        log_p = np.zeros(self.n_classes)
        controller = np.full(self.n_classes, -1, dtype=np.int8)
        for sel, is_corner in ((straight, False), (corner, True)):
            if not sel.any():
                continue
            seg = segment_costs(model, mu, self.class_length[sel], terrains[self.class_terrain[sel]],
                                self.class_clearance[sel], corner=is_corner)
            extra = self.params.corner_time(self.class_turn[sel]) if is_corner else 0.0
            turn_log_p = corner_turn_log_p(model, terrains[self.class_turn_terrain[sel]],
                                           self.class_turn_clearance[sel]) if is_corner else 0.0
            cost[sel], time[sel] = seg.cost + extra + turn_risk(mu, turn_log_p), seg.time + extra
            log_p[sel], controller[sel] = seg.log_p + turn_log_p, seg.controller
        time[turn] = np.abs(self.class_turn[turn]) / self.params.turn_rate
        cost[turn] = 0.0
        return EdgeCosts(check_mu(mu), cost, time, log_p, controller, cost.tolist())

    def edge_costs(self, costs: EdgeCosts) -> np.ndarray:
        """The cost of every edge (``costs.cost`` gathered through the classes)."""
        return costs.cost[self.edge_class]


#: A turn's clearance [m] beyond which every turn is priced alike, at the narrowest such clearance:
#: the widest δ of the shipped success tables (:data:`rdkbook.risk.success.DELTA_GRID`), beyond which
#: they are constant.  It keeps the corner classes few on open maps (a model whose turn table still
#: rises beyond it prices those turns a little low, never high).
TURN_CLEARANCE_REACH = 0.6


def turn_d2_cap(distance2: np.ndarray, resolution: float) -> int:
    """The ``d²`` a turn's clearance is capped at: the smallest ``d²`` of the configuration space
    whose clearance reaches :data:`TURN_CLEARANCE_REACH` (the largest ``d²`` if none does)."""
    return turn_d2_cap_of(np.flatnonzero(np.bincount(np.asarray(distance2).ravel())), resolution)  # linear, unlike np.unique


def turn_d2_cap_of(values: np.ndarray, resolution: float) -> int:
    """:func:`turn_d2_cap` from the distinct ``d²`` of the configuration space, ascending."""
    wide = values[clearance_of(values, resolution) >= TURN_CLEARANCE_REACH]
    return int(wide[0]) if wide.size else int(values[-1])


def corner_turn_log_p(model: SuccessModel, terrain, clearance) -> np.ndarray:
    """``log P`` of the turns in place of corners on terrains ``terrain`` (indices into
    ``model.terrains``) with clearances ``clearance`` [m] (:meth:`SuccessModel.turn_log_p`)."""
    terrain = np.asarray(terrain)
    clearance = np.broadcast_to(np.asarray(clearance, dtype=float), terrain.shape)
    out = np.zeros(terrain.shape)
    for i, name in enumerate(model.terrains):
        here = terrain == i
        if here.any():
            out[here] = model.turn_log_p(name, clearance[here])
    return out


def turn_risk(mu: float, turn_log_p) -> np.ndarray:
    """Eq. 9's risk term ``−μ log P_turn`` of corners' turns in place, for an array of ``log P_turn``.

    The one place the term is computed: the eager lattice's classes, the lazy cost table (whose last
    row the compiled successor generator adds to a corner's exit) and a plan's turn segments all call
    it.  At ``μ = 0`` the term vanishes (eq. 9 weighs the time alone: ``J = t``), also for a turn the
    table says never succeeds (``log P_turn = −∞``, where ``0 · (−∞)`` would be NaN); for ``μ > 0``
    such a turn costs ``+∞``.
    """
    log_p = np.asarray(turn_log_p, dtype=float)
    if mu == 0:
        return np.zeros(log_p.shape)
    return -mu * log_p


def build_lattice(m: Map, footprint: Footprint = RDK_FOOTPRINT, params: LatticeParams = LatticeParams(),
                  cspace: ConfigurationSpace | None = None) -> Lattice:
    """Enumerate every collision-free edge of the lattice with its length, terrain and clearance.

    All arrays are computed per heading and per step with numpy: one step's collision, clearance
    and terrain come from the cells of its :func:`supercover`; an ``m``-step segment combines the
    steps ``0 … m − 1`` along its line.  A corner ``k → k + Δ`` is free when the footprint's sweep
    through every heading in between (:func:`swept_kernel`) and its exit segment are.

    Parameters
    ----------
    m : Map
    footprint : Footprint
        The robot (default: the RDK's 0.50 × 0.40 m).
    params : LatticeParams
    cspace : ConfigurationSpace, optional
        Reuse one already computed for ``m`` and ``footprint``.
    """
    cs = configuration_space(m, footprint) if cspace is None else cspace
    if cs.map is not m or cs.footprint != footprint:
        raise ValueError("cspace was computed for another map or footprint")
    ny, nx = m.shape
    n_cells = ny * nx
    steps = params.steps
    turns_dk = params.corner_turns
    n_prim = params.n_primitives
    corners = params.charge_turns
    shape = (N_HEADINGS, ny, nx, n_prim)
    valid = np.zeros(shape, dtype=bool)
    target = np.zeros(shape, dtype=np.int32)
    exit_n = [params.exit_steps(k, m.resolution) for k in range(N_HEADINGS)] if corners else [0] * N_HEADINGS
    # the cost class key of every edge, an exact integer, kind in the last base-3 digit:
    #   straight: ((d² · n_terrains + terrain) · n_lengths + length code) · 3
    #   turn:     turn code · 3 + 1
    #   corner:   ((((d² · n_terrains + terrain) · n_lengths + length code) · n_turns + turn code) · 3 + 2
    key = np.zeros(shape, dtype=np.int64)
    # and, for a corner, its turn in place's: d² · n_terrains + terrain (0 for other edges)
    turn_key = np.zeros(shape, dtype=np.int64)
    vlen = [math.hypot(vx, vy) for vx, vy in HEADING_VECTORS]
    lengths = sorted({round(j * v, 12) for j in steps for v in vlen}
                     | {round(exit_n[k] * vlen[k], 12) for k in range(N_HEADINGS) if corners})
    n_terrains, n_lengths = len(m.terrains), len(lengths)
    turns = sorted({round(abs(_turn_angle(k, (k + d) % N_HEADINGS)), 12) for k in range(N_HEADINGS) for d in turns_dk})
    n_turns = len(turns)
    cell_id = np.arange(n_cells, dtype=np.int32).reshape(ny, nx)
    obstacle = m.obstacle.astype(np.uint8)
    # the area swept turning between k and k + 1 (the same both ways)
    sweep_up = [_dilate_max(obstacle, swept_kernel(params.turning_footprint(footprint), HEADING_ANGLES[k], HEADING_ANGLES[(k + 1) % N_HEADINGS],
                                              m.resolution), 1).astype(bool) for k in range(N_HEADINGS)]
    exits: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
    turn_cap = turn_d2_cap(cs.distance2, m.resolution)

    for k, (vx, vy) in enumerate(HEADING_VECTORS):
        coll, dist2, terr = cs.collision[k], cs.distance2[k], cs.terrain[k]
        # one step from each cell: all cells of the step's centre line
        cover = supercover(vx, vy)
        step_coll = np.logical_or.reduce([_shift(coll, dr, dc, True) for dr, dc in cover])
        step_d2 = np.minimum.reduce([_shift(dist2, dr, dc, 0) for dr, dc in cover])
        step_terr = np.maximum.reduce([_shift(terr, dr, dc, 0) for dr, dc in cover])
        seg_coll, seg_d2, seg_terr = step_coll, step_d2, step_terr
        for j in range(1, max(steps[-1], exit_n[k]) + 1):
            if j > 1:  # extend the segment by the step that starts j − 1 steps ahead
                dr, dc = (j - 1) * vy, (j - 1) * vx
                seg_coll = seg_coll | _shift(step_coll, dr, dc, True)
                seg_d2 = np.minimum(seg_d2, _shift(step_d2, dr, dc, 0))
                seg_terr = np.maximum(seg_terr, _shift(step_terr, dr, dc, 0))
            if j in steps:
                i = steps.index(j)
                code = _nearest(lengths, j * vlen[k])
                valid[k, :, :, i] = ~seg_coll
                target[k, :, :, i] = k * n_cells + _shift(cell_id, j * vy, j * vx, 0)
                key[k, :, :, i] = ((seg_d2.astype(np.int64) * n_terrains + seg_terr) * n_lengths + code) * 3
            if j == exit_n[k]:
                exits.append((seg_coll, seg_d2, seg_terr))
    for k in range(N_HEADINGS):
        for i, d in enumerate(turns_dk, start=len(steps)):
            k1 = (k + d) % N_HEADINGS
            sign = 1 if d > 0 else -1
            blocked = np.logical_or.reduce([sweep_up[(k + sign * h - (sign < 0)) % N_HEADINGS] for h in range(abs(d))])
            tcode = _nearest(turns, abs(_turn_angle(k, k1)))
            if not corners:  # a free turn in place to the neighbouring heading
                valid[k, :, :, i] = ~blocked
                target[k, :, :, i] = k1 * n_cells + cell_id
                key[k, :, :, i] = tcode * 3 + 1  # its angle alone
                continue
            exit_coll, exit_d2, exit_terr = exits[k1]
            vx, vy = HEADING_VECTORS[k1]
            n = exit_n[k1]
            valid[k, :, :, i] = ~(blocked | exit_coll)
            target[k, :, :, i] = k1 * n_cells + _shift(cell_id, n * vy, n * vx, 0)
            lcode = _nearest(lengths, n * vlen[k1])
            base = (exit_d2.astype(np.int64) * n_terrains + exit_terr) * n_lengths + lcode
            key[k, :, :, i] = (base * n_turns + tcode) * 3 + 2
            # the turn in place: the nearest collision over every heading turned through, the terrain under it
            turn_d2 = np.minimum.reduce([cs.distance2[(k + sign * h) % N_HEADINGS] for h in range(abs(d) + 1)])
            turn_key[k, :, :, i] = np.minimum(turn_d2, turn_cap).astype(np.int64) * n_terrains + cs.terrain[k]

    indptr = np.concatenate([[0], np.cumsum(valid.reshape(-1, n_prim).sum(axis=1))]).astype(np.int64)
    sel = valid.ravel()
    primitive = np.broadcast_to(np.arange(n_prim, dtype=np.int8), shape).ravel()[sel]
    turn_span = int(turn_key.max()) + 1
    pair_key, edge_class = np.unique(key.ravel()[sel] * turn_span + turn_key.ravel()[sel], return_inverse=True)
    class_key, class_turn_key = pair_key // turn_span, pair_key % turn_span
    kind = (class_key % 3).astype(np.int8)
    base = class_key // 3
    tcode = np.where(kind == TURN, base, np.where(kind == CORNER, base % max(n_turns, 1), 0))
    rest = np.where(kind == CORNER, base // max(n_turns, 1), base)
    has_exit = kind != TURN
    class_turn = np.where(kind == STRAIGHT, 0.0, np.asarray(turns)[tcode] if n_turns else 0.0)
    class_length = np.where(has_exit, np.asarray(lengths)[np.where(has_exit, rest % n_lengths, 0)] * m.resolution, 0.0)
    class_terrain = np.where(has_exit, (rest // n_lengths) % n_terrains, 0).astype(np.int8)
    class_d2 = np.where(has_exit, rest // (n_lengths * n_terrains), 0)
    return Lattice(
        cspace=cs,
        params=params,
        indptr=indptr,
        target=target.ravel()[sel],
        primitive=primitive,
        edge_class=edge_class.ravel().astype(np.int32),
        class_length=class_length,
        class_clearance=np.where(has_exit, clearance_of(class_d2, m.resolution), 0.0),
        class_terrain=class_terrain,
        class_turn=class_turn,
        class_kind=kind,
        class_turn_clearance=np.where(kind == CORNER, clearance_of(class_turn_key // n_terrains, m.resolution), 0.0),
        class_turn_terrain=np.where(kind == CORNER, class_turn_key % n_terrains, 0).astype(np.int8),
    )


def _nearest(values: list[float], x: float) -> int:
    """Index of ``x`` in a sorted list of distinct floats (to rounding error)."""
    return int(np.argmin(np.abs(np.asarray(values) - x)))
