"""Maps: an occupancy grid plus a terrain grid at a stated resolution (paper §V-B, Figs. 7–9).

The paper plans on maps discretised at 5 cm: black obstacles, white carpet, yellow rocky terrain
(Fig. 7), or the four graded terrains easy, tough, tougher, toughest (Fig. 8).  A :class:`Map` holds
the two grids; row 0 is the lowest ``y`` and cell ``(row, col)`` covers
``[col·r, (col+1)·r] × [row·r, (row+1)·r]`` for resolution ``r``.

File format (``data/maps/*.map``, plain text, edit it in any editor)
--------------------------------------------------------------------
A header, then the grid as it looks from above (first grid line = top of the map)::

    # rdkbook map: comment lines start with '#' (in the header only)
    resolution 0.05          # the cell size in metres (required)
    legend # obstacle        # one 'legend <char> <meaning>' line per character of the grid
    legend . carpet
    legend r rocky
    grid
    ..........
    ...##rr...

Every character of the grid must appear in the legend; a meaning is ``obstacle`` or a terrain name,
any word (letters, digits, ``_`` or ``-``, starting with a letter): ``carpet`` and ``rocky`` (§III-D),
``easy`` … ``toughest`` (§V-C), or your own (``grass``, ``gravel``…).  The planner needs only that its
success table has every terrain of the map; the simulator only knows the terrains of
:data:`rdkbook.robot.terrain.TERRAINS`.  Naming the terrain (rather than a colour, as a PNG would) says
which terrain set the map uses, which matters because carpet and easy share white, and rocky and
tough share yellow, in the paper's legends.  :func:`format_map` writes ``#`` for obstacles and
:data:`TERRAIN_CHARS` for the built-in terrains; figures colour cells with each terrain's ``colour``.

Which terrain is "rough" when a segment touches several (§IV-C: "if any part of the segment touches
rough terrain then that segment is on rough terrain") is an order of :attr:`Map.terrains`, smoothest
first: the lattice takes the largest terrain index under the footprint.  A parsed map lists the
built-in terrains in :data:`~rdkbook.robot.terrain.TERRAIN_ORDER` order and others after them in legend
order; the planner reorders them from its success model (:func:`rdkbook.planning.planner.terrain_roughness`)
or an order you state (:meth:`Map.with_terrain_order`) before it builds the lattice.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..paths import shipped
from ..robot.terrain import TERRAIN_ORDER, TERRAINS, TerrainMap
from ..robot.vehicle import Obstacle

__all__ = [
    "Map",
    "TERRAIN_CHARS",
    "OBSTACLE_CHAR",
    "MAP_DIR",
    "TERRAIN_NAME",
    "shipped_maps",
    "resolve_map",
    "parse_map",
    "format_map",
    "load_map",
    "save_map",
    "map_from_boxes",
    "example_map",
    "field_map",
    "EXAMPLE_START",
    "EXAMPLE_GOAL",
    "FIELD_START",
    "FIELD_GOAL",
    "write_example_maps",
]

#: The folder of the shipped maps (``data/maps`` at the top of the repository).
MAP_DIR = shipped("maps")
OBSTACLE_CHAR = "#"
#: What a terrain name may be: a word.
TERRAIN_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_-]*\Z")
#: The character :func:`format_map` writes for each terrain.
TERRAIN_CHARS: dict[str, str] = {
    "carpet": ".", "rocky": "r", "easy": ",", "tough": "t", "tougher": "g", "toughest": "c",
}


@dataclass(frozen=True, eq=False)
class Map:
    """An occupancy grid and a terrain grid (immutable; compared by identity).

    Parameters
    ----------
    obstacle : (ny, nx) bool array
        True where a cell is (part of) an obstacle.  Row 0 is the lowest ``y``.
    terrain : (ny, nx) int array
        Index into ``terrains`` of every cell; set to 0 under obstacles, where no footprint of a
        collision-free state can reach.
    terrains : tuple of str
        The terrain names the map uses (words), distinct, smoothest first: a larger index is
        rougher, which the lattice uses for "the roughest terrain a segment touches" (§IV-C).
    resolution : float
        Cell size [m] (the paper: 0.05).
    name : str
        A label for figures.
    """

    obstacle: np.ndarray
    terrain: np.ndarray
    terrains: tuple[str, ...]
    resolution: float
    name: str = ""

    def __post_init__(self) -> None:
        obstacle = np.array(self.obstacle, dtype=bool)
        terrain = np.array(self.terrain)
        if obstacle.ndim != 2 or obstacle.size == 0:
            raise ValueError(f"a map needs a non-empty 2-D obstacle grid, got shape {obstacle.shape}")
        if terrain.shape != obstacle.shape:
            raise ValueError(f"terrain grid shape {terrain.shape} differs from obstacle grid shape {obstacle.shape}")
        if not np.issubdtype(terrain.dtype, np.integer):
            raise ValueError(f"terrain grid must hold integer terrain indices, got dtype {terrain.dtype}")
        terrains = tuple(self.terrains)
        if not terrains:
            raise ValueError("a map needs at least one terrain")
        for t in terrains:
            if not isinstance(t, str) or not TERRAIN_NAME.match(t) or t == "obstacle":
                raise ValueError(f"terrain name {t!r} must be a word (letters, digits, _ or -, starting with a "
                                 "letter) other than 'obstacle'")
        if len(set(terrains)) != len(terrains):
            raise ValueError(f"terrains {terrains} must be distinct")
        if terrain.min() < 0 or terrain.max() >= len(terrains):
            raise ValueError(f"terrain indices must lie in [0, {len(terrains) - 1}], "
                             f"found {terrain.min()}..{terrain.max()}")
        resolution = float(self.resolution)
        if not (math.isfinite(resolution) and resolution > 0):
            raise ValueError(f"resolution={self.resolution!r} m must be a positive number")
        terrain = np.where(obstacle, 0, terrain).astype(np.int8)  # one form per map: 0 under obstacles
        obstacle.flags.writeable = False
        terrain.flags.writeable = False
        object.__setattr__(self, "obstacle", obstacle)
        object.__setattr__(self, "terrain", terrain)
        object.__setattr__(self, "terrains", terrains)
        object.__setattr__(self, "resolution", resolution)

    # ------------------------------------------------------------------ geometry
    @property
    def shape(self) -> tuple[int, int]:
        """``(ny, nx)`` cells."""
        return self.obstacle.shape

    @property
    def width(self) -> float:
        """Extent in ``x`` [m]."""
        return self.shape[1] * self.resolution

    @property
    def height(self) -> float:
        """Extent in ``y`` [m]."""
        return self.shape[0] * self.resolution

    def cell(self, x: float, y: float, what: str = "point") -> tuple[int, int]:
        """``(row, col)`` of the cell containing ``(x, y)``; ``ValueError`` off the map."""
        x, y = float(x), float(y)
        if not (0 <= x < self.width and 0 <= y < self.height):
            raise ValueError(
                f"{what} (x, y) = ({x:g}, {y:g}) m lies off the map, which covers "
                f"[0, {self.width:g}) × [0, {self.height:g}) m"
            )
        # (the tiny nudge keeps 1.2 / 0.05 = 23.999… in cell 24, where a reader expects it)
        row = min(int(math.floor(y / self.resolution + 1e-9)), self.shape[0] - 1)
        col = min(int(math.floor(x / self.resolution + 1e-9)), self.shape[1] - 1)
        return row, col

    def centre(self, row: int, col: int) -> tuple[float, float]:
        """World coordinates [m] of the centre of cell ``(row, col)``."""
        return ((col + 0.5) * self.resolution, (row + 0.5) * self.resolution)

    # ------------------------------------------------------------------ derived maps
    def inflated(self, margin) -> "Map":
        """Buffer the obstacles by ``margin`` metres (§V-D: the localisation accuracy, 5 cm there).

        Every cell whose centre lies within ``margin`` of the centre of an obstacle cell becomes an
        obstacle, and so does every cell within ``margin`` of the map's edge (the world ends there,
        :meth:`obstacles`); ``margin = 0`` returns the map unchanged.  ``margin`` may be an
        ``(ny, nx)`` array, a margin per cell: a **local** buffer, where cell ``c`` becomes an
        obstacle when an obstacle lies within ``margin[c]`` of it (beyond the paper, §VI: the
        localisation error depends on where the robot is, :mod:`rdkbook.planning.localisation_error`).
        """
        local = np.ndim(margin) > 0
        if local:
            margin = np.asarray(margin, dtype=float)
            if margin.shape != self.shape:
                raise ValueError(f"a local obstacle margin must have the map's shape {self.shape}, got {margin.shape}")
            if not (np.all(np.isfinite(margin)) and margin.min() >= 0):
                raise ValueError("a local obstacle margin must be finite and ≥ 0 in every cell")
            if not margin.any():
                return self
        else:
            margin = float(margin)
            if not (math.isfinite(margin) and margin >= 0):
                raise ValueError(f"obstacle margin={margin!r} m must be a finite number ≥ 0")
            if margin == 0:
                return self
        from scipy import ndimage

        # the ring of cells just outside the map counts as obstacle
        free = np.pad(~self.obstacle, 1, constant_values=False)
        distance = ndimage.distance_transform_edt(free)[1:-1, 1:-1] * self.resolution
        return Map(distance <= margin + 1e-9 * self.resolution, self.terrain, self.terrains,
                   self.resolution, self.name)

    def with_terrain_order(self, order) -> "Map":
        """The same map with its terrains re-indexed smoothest first in ``order`` (a sequence of
        names that includes every terrain of the map; names the map lacks are ignored)."""
        order = [t for t in order if t in self.terrains]
        missing = [t for t in self.terrains if t not in order]
        if missing:
            raise ValueError(f"the terrain order {', '.join(order) or '(empty)'} leaves out terrain(s) "
                             f"{', '.join(missing)} of map {self.name!r}")
        if tuple(order) == self.terrains:
            return self
        new_index = np.array([order.index(t) for t in self.terrains], dtype=np.int8)
        return Map(self.obstacle, new_index[self.terrain], tuple(order), self.resolution, self.name)

    def terrain_map(self) -> TerrainMap:
        """The terrain grid for the simulator (:class:`rdkbook.robot.terrain.TerrainMap`).

        Raises ``ValueError`` for a terrain the simulator has no model of (add a
        :class:`~rdkbook.robot.terrain.Terrain` to :data:`~rdkbook.robot.terrain.TERRAINS`)."""
        unknown = [t for t in self.terrains if t not in TERRAINS]
        if unknown:
            raise ValueError(f"the simulator has no model of terrain(s) {', '.join(unknown)}; it knows "
                             f"{', '.join(TERRAIN_ORDER)} (add a rdkbook.robot.terrain.Terrain to TERRAINS)")
        return TerrainMap(self.terrain.astype(int), self.resolution, [TERRAINS[t] for t in self.terrains])

    def obstacles(self, edges: bool = True) -> list[Obstacle]:
        """The obstacle cells as simulator boxes, one per horizontal run of obstacle cells.

        With ``edges`` (default) the world ends where the map ends: four walls, 1 m thick, lie
        just outside it, so that touching or crossing the map's edge is a collision in the
        simulator exactly as it is in the planner's configuration space (:mod:`rdkbook.planning.lattice`).
        """
        boxes = []
        r = self.resolution
        for row in range(self.shape[0]):
            line = np.concatenate([[False], self.obstacle[row], [False]])
            runs = np.flatnonzero(np.diff(line.astype(np.int8)))
            for c0, c1 in zip(runs[::2], runs[1::2]):
                boxes.append(Obstacle.box(c0 * r, row * r, c1 * r, (row + 1) * r))
        if edges:
            w, h = self.width, self.height
            boxes += [Obstacle.box(-1.0, -1.0, w + 1.0, 0.0), Obstacle.box(-1.0, h, w + 1.0, h + 1.0),
                      Obstacle.box(-1.0, 0.0, 0.0, h), Obstacle.box(w, 0.0, w + 1.0, h)]
        return boxes


# ---------------------------------------------------------------------- text format
def parse_map(text: str, source: str = "<map>", name: str = "") -> Map:
    """Read the text format described in the module docstring.

    Raises
    ------
    ValueError
        Naming ``source``, the line (and column) and the problem: an unknown header keyword, a bad or
        missing resolution, a bad legend line, an unknown character, rows of unequal length, an
        empty grid.
    """
    lines = text.splitlines()
    resolution: float | None = None
    legend: dict[str, str] = {}
    grid_start = None
    for number, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        words = line.split("#", 1)[0].split() if not line.startswith("legend") else line.split()
        keyword = words[0]
        if keyword == "grid":
            grid_start = number
            break
        if keyword == "resolution":
            if len(words) != 2:
                raise ValueError(f"{source} line {number}: expected 'resolution <metres>', got {raw!r}")
            try:
                resolution = float(words[1])
            except ValueError:
                resolution = math.nan
            if not (math.isfinite(resolution) and resolution > 0):
                raise ValueError(f"{source} line {number}: resolution {words[1]!r} is not a positive number of metres")
        elif keyword == "legend":
            # 'legend <char> <meaning> [# comment]'; the character itself may be '#'
            if len(words) < 3 or len(words[1]) != 1:
                raise ValueError(f"{source} line {number}: expected 'legend <one character> <meaning>', got {raw!r}")
            char, meaning = words[1], words[2]
            if len(words) > 3 and not words[3].startswith("#"):
                raise ValueError(f"{source} line {number}: unexpected text after the meaning in {raw!r}")
            if meaning != "obstacle" and not TERRAIN_NAME.match(meaning):
                raise ValueError(
                    f"{source} line {number}: legend {char!r} means {meaning!r}, which is neither 'obstacle' "
                    "nor a terrain name (a word: letters, digits, _ or -, starting with a letter)"
                )
            if char in legend:
                raise ValueError(f"{source} line {number}: character {char!r} is already in the legend")
            legend[char] = meaning
        else:
            raise ValueError(f"{source} line {number}: unknown header keyword {keyword!r} "
                             "(expected resolution, legend or grid)")
    if resolution is None:
        raise ValueError(f"{source}: no 'resolution' line (expected e.g. 'resolution 0.05', the cell size in metres)")
    if grid_start is None:
        raise ValueError(f"{source}: no 'grid' line before the rows of the map")
    rows = [raw.rstrip() for raw in lines[grid_start:]]
    while rows and not rows[-1]:
        rows.pop()
    if not rows:
        raise ValueError(f"{source}: the map is empty (no grid rows after line {grid_start})")
    named = list(dict.fromkeys(m for m in legend.values() if m != "obstacle"))
    terrain_names = sorted(named, key=lambda t: (TERRAIN_ORDER.index(t) if t in TERRAIN_ORDER
                                                 else len(TERRAIN_ORDER) + named.index(t)))
    if not terrain_names:
        raise ValueError(f"{source}: the legend names no terrain (add e.g. 'legend . carpet')")
    code = {c: (-1 if m == "obstacle" else terrain_names.index(m)) for c, m in legend.items()}
    width = len(rows[0])
    grid = np.empty((len(rows), width), dtype=np.int8)
    for i, row in enumerate(rows):
        number = grid_start + 1 + i
        if len(row) != width:
            raise ValueError(f"{source} line {number}: row has {len(row)} characters, "
                             f"expected {width} like the first row")
        for col, char in enumerate(row):
            if char not in code:
                known = ", ".join(repr(c) for c in legend)
                raise ValueError(f"{source} line {number}, column {col + 1}: unknown character {char!r}; "
                                 f"the legend defines {known}")
        grid[i] = [code[c] for c in row]
    grid = grid[::-1]  # first line is the top of the map
    return Map(grid < 0, np.maximum(grid, 0), tuple(terrain_names), resolution, name)


def format_map(m: Map, comment: str = "") -> str:
    """The text form of ``m`` (the inverse of :func:`parse_map`)."""
    chars = np.array([_chars(m.terrains)[t] for t in m.terrains])[m.terrain]
    chars[m.obstacle] = OBSTACLE_CHAR
    header = ["# rdkbook map (format: see rdkbook.planning.maps)"]
    header += [f"# {line}" for line in comment.splitlines()]
    header.append(f"resolution {m.resolution:g}")
    if m.obstacle.any():
        header.append(f"legend {OBSTACLE_CHAR} obstacle")
    header += [f"legend {_chars(m.terrains)[t]} {t}" for t in m.terrains]
    header.append("grid")
    return "\n".join(header + ["".join(row) for row in chars[::-1]]) + "\n"


def _chars(terrains: tuple[str, ...]) -> dict[str, str]:
    """The character of each terrain in a written map: :data:`TERRAIN_CHARS` for the built-in
    ones, else the name's first letter (or another free letter)."""
    out = {t: TERRAIN_CHARS[t] for t in terrains if t in TERRAIN_CHARS}
    used = set(out.values()) | {OBSTACLE_CHAR}
    pool = "abdefhijklmnopqsuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
    for t in terrains:
        if t in out:
            continue
        char = next(c for c in (t[0], t[0].swapcase(), *pool) if c not in used)
        out[t] = char
        used.add(char)
    return out


def shipped_maps() -> list[str]:
    """Names of the maps shipped in ``data/maps`` (``rdkbook plan --map NAME``)."""
    return sorted(p.stem for p in MAP_DIR.glob("*.map"))


def resolve_map(name: str | Path) -> Path:
    """The file of a map given as a path or as a shipped map's name (``example_4x4``).

    Raises ``FileNotFoundError`` listing the shipped maps when it is neither.
    """
    path = Path(name)
    if path.exists():
        return path
    candidate = MAP_DIR / f"{name}.map"
    if candidate.is_file():
        return candidate
    raise FileNotFoundError(f"no map file {str(name)!r} and no shipped map of that name; shipped maps: "
                            f"{', '.join(shipped_maps())}")


def load_map(path: str | Path) -> Map:
    """Read a map file (see the module docstring); its name is the file's stem."""
    from ..io import read_text_file

    path = Path(path)
    return parse_map(read_text_file(path, "map file"), source=str(path), name=path.stem)


def save_map(m: Map, path: str | Path, comment: str = "") -> Path:
    """Write ``m`` in the text format; returns the path."""
    path = Path(path)
    path.write_text(format_map(m, comment), encoding="utf-8")
    return path


# ---------------------------------------------------------------------- building maps
def map_from_boxes(width: float, height: float, resolution: float, terrains: tuple[str, ...],
                   obstacles=(), patches=(), name: str = "") -> Map:
    """Build a map from axis-aligned boxes ``(x0, x1, y0, y1)`` in metres.

    ``patches`` is a sequence of ``(terrain name, box)``; later patches paint over earlier ones, and
    cells start as ``terrains[0]``.  A cell belongs to a box when its centre lies inside it.
    """
    nx, ny = round(width / resolution), round(height / resolution)
    xc = (np.arange(nx) + 0.5) * resolution
    yc = (np.arange(ny) + 0.5) * resolution

    def inside(box) -> np.ndarray:
        x0, x1, y0, y1 = box
        return ((yc[:, None] > y0) & (yc[:, None] < y1)) & ((xc[None, :] > x0) & (xc[None, :] < x1))

    obstacle = np.zeros((ny, nx), dtype=bool)
    terrain = np.zeros((ny, nx), dtype=np.int8)
    for name_t, box in patches:
        terrain[inside(box)] = terrains.index(name_t)
    for box in obstacles:
        obstacle |= inside(box)
    return Map(obstacle, terrain, terrains, resolution, name)


#: Start and goal poses ``(x [m], y [m], θ [rad])`` of the shipped example maps.
EXAMPLE_START = (0.4, 0.875, 0.0)
EXAMPLE_GOAL = (3.6, 0.875, 0.0)
FIELD_START = (0.5, 0.5, 0.0)
FIELD_GOAL = (19.5, 19.5, 0.0)


def example_map() -> Map:
    """The 4 × 4 m, 5 cm example in the spirit of the paper's Fig. 7 (Example 1).

    A wall of three blocks across the middle (``x`` = 1.8–2.2 m) leaves three gaps: gap 1, 0.55 m
    wide, in line with start and goal, with a long stretch of rocky terrain; gap 2, 0.65 m, with a
    short rocky stretch; and gap 3 at the top, 0.8 m of carpet.  A small block above the straight
    line to gap 1 leaves the fastest path only a few centimetres.  The RDK (0.40 m wide) fits through
    gap 1 with 7.5 cm to spare on either side.  As μ grows the plans move from gap 1 (fast, then
    slow) to gap 2 and gap 3.
    """
    obstacles = [
        (1.8, 2.2, 0.0, 0.60),    # block A
        (1.8, 2.2, 1.15, 1.90),   # block B
        (1.8, 2.2, 2.55, 3.20),   # block C
        (0.9, 1.2, 1.15, 1.60),   # a small block near the start
    ]
    patches = [
        ("rocky", (1.2, 2.8, 0.60, 1.15)),   # long rocky stretch through gap 1
        ("rocky", (1.8, 2.2, 1.90, 2.55)),   # short rocky stretch in gap 2
    ]
    return map_from_boxes(4.0, 4.0, 0.05, ("carpet", "rocky"), obstacles, patches, name="example_4x4")


def field_map(seed: int = 5) -> Map:
    """A 20 × 20 m, 5 cm field of random blocks and rocky patches, for benchmarks.

    Drawn from the ``field map`` stream of ``seed`` (:func:`rdkbook.seeding.generator`); the corners around :data:`FIELD_START` and
    :data:`FIELD_GOAL` are kept clear.
    """
    from ..seeding import generator

    rng = generator("field map", seed)
    obstacles, patches = [], []
    for _ in range(60):
        x, y = rng.uniform(0, 20, size=2)
        w, h = rng.uniform(0.3, 2.0, size=2)
        box = (x, x + w, y, y + h)
        if all(max(abs(x + w / 2 - px), abs(y + h / 2 - py)) > 2.0 for px, py, _ in (FIELD_START, FIELD_GOAL)):
            obstacles.append(box)
    for _ in range(40):
        x, y = rng.uniform(0, 20, size=2)
        w, h = rng.uniform(0.5, 3.0, size=2)
        patches.append(("rocky", (x, x + w, y, y + h)))
    return map_from_boxes(20.0, 20.0, 0.05, ("carpet", "rocky"), obstacles, patches, name="field_20x20")


def write_example_maps(folder: str | Path = MAP_DIR) -> list[Path]:
    """(Re)write ``example_4x4.map`` and ``field_20x20.map`` into ``folder``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    return [
        save_map(example_map(), folder / "example_4x4.map",
                 f"4 x 4 m example (paper Fig. 7 style), made by rdkbook.planning.maps.example_map()\n"
                 f"start {EXAMPLE_START}, goal {EXAMPLE_GOAL}"),
        save_map(field_map(), folder / "field_20x20.map",
                 f"20 x 20 m benchmark field, made by rdkbook.planning.maps.field_map(seed=5)\n"
                 f"start {FIELD_START}, goal {FIELD_GOAL}"),
    ]


if __name__ == "__main__":  # python -m rdkbook.planning.maps  rewrites data/maps/
    for written in write_example_maps():
        print(written)
