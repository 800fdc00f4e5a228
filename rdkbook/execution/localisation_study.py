"""Constant against local buffers, and P(S̃) conditioned on σ_loc, executed with the laser localiser
(beyond the paper: its §VI).

The paper buffers every obstacle by the localiser's 5 cm (§V-D).  With the laser localiser of
:mod:`rdkbook.robot.localiser` the error depends on where the robot is (σ_loc,
:mod:`rdkbook.planning.localisation_error`): small along feature-rich walls, large in the open middle
of a room.  :func:`compare_buffers` plans the same problems twice — obstacles buffered by the
constant 5 cm, and by ``k·σ_loc`` where the robot would be — with the laser success table, executes
every chosen plan with the laser localiser (``localisation="laser"``), and checks every promise as
:func:`rdkbook.execution.generalisation.validate_maps` does, counting the runs in which the localiser
lost the robot.  Nothing is written into ``data/``: the executions are cached by behaviour
(:func:`rdkbook.execution.results.study_key`, the localiser's included) in
:func:`study_cache_path`, and :func:`buffer_study` writes elsewhere only when told.

:func:`room_and_corridor` is a map with both kinds of place: an open room, a feature-rich corridor
leaving it.  :func:`room_beside` puts the same open room in front of a generated paper-style map
(:func:`rdkbook.planning.generated.generate`): walls with gaps, baffles, obstacles to skim.

:func:`buffer_study` is the comparison with hold-out discipline.  ``k`` (:data:`BUFFER_K` = 2) was
chosen while the local buffer was built, looking at :data:`TUNING_MAPS` (room_and_corridor and
generated map 2000); :data:`HELD_OUT_SEEDS` are development seeds of generated maps
(:data:`rdkbook.execution.generalisation.DEVELOPMENT_SEEDS`) nobody looked at with the laser, each
behind the open room: measured with that ``k``, never tuned on.  Every executed plan is reported.

The third model (:data:`STUDY_MODELS`, :func:`validate_conditioned`) is issue 25's other way: no
buffer, and every segment priced with the success table of trials steered by an estimate as far off
as σ_loc where the segment runs (:class:`rdkbook.planning.localised_planner.LocalisedPlanner`, the
levels of :mod:`rdkbook.risk.localised_success`).  Its levels, bands and interpolation were fixed
before the tuning maps were executed; the one choice made on the tuning maps is the monotone fit across
the levels (the planner's ``monotone``, chosen after the diagnosis of
:mod:`rdkbook.execution.localisation_diagnosis`), and the held-out maps were measured once after it.
The executions of all three are shipped (:data:`LOCALISATION_STUDY_PATH`) so that notebook 10 shows the
study from them.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from ..paths import data_dir
from ..planning.localisation_error import BUFFER_K, buffered_map, localisation_error_map
from ..planning.maps import Map, map_from_boxes
from .generalisation import GENERATED_MUS, MapValidation, map_example, validate_maps

__all__ = ["room_and_corridor", "ROOM_START", "ROOM_GOAL", "BufferComparison", "compare_buffers", "room_beside",
           "ROOM_SIZE", "TUNING_MAPS", "HELD_OUT_SEEDS", "STUDY_RUNS", "study_worlds", "study_cache_path",
           "BufferStudy", "buffer_study", "STUDY_MODELS", "validate_conditioned", "LOCALISATION_STUDY_PATH",
           "ConditionedMap", "conditioned_maps"]

#: Start and goal of :func:`room_and_corridor`: across the open room, then down the corridor.
ROOM_START = (0.6, 5.025, 0.0)
ROOM_GOAL = (15.4, 5.025, 0.0)


def room_and_corridor(*, upper_wall: float = 5.35, pillars=()) -> Map:
    """A 16 × 10 m map with both kinds of place: an open 10 × 10 m room (nothing within the laser's
    4 m of its middle), and a 0.7 m corridor with niches every metre leaving it to the right
    (x = 10–16 m, y = 4.65–5.35 m); rocky terrain in the room's lower right.

    For the chapter's exercises: ``upper_wall`` [m] moves the corridor's upper wall (its face, with its
    niches), ``pillars`` adds boxes ``(x0, x1, y0, y1)`` [m] (in the room, say)."""
    if not (math.isfinite(upper_wall) and 4.65 < upper_wall < 9.85):
        raise ValueError(f"upper_wall={upper_wall!r} m must lie between the lower wall (4.65 m) and 9.85 m")
    obstacles = [(10.0, 16.0, 0.0, 4.65), (10.0, 16.0, upper_wall, 10.0), *(tuple(p) for p in pillars)]
    niches = [(x, x + 0.2, 4.5, 4.65) for x in (11.0, 12.0, 13.0, 14.0)] + \
             [(x, x + 0.2, upper_wall, upper_wall + 0.15) for x in (11.5, 12.5, 13.5, 14.5)]
    patches = [("rocky", (6.0, 10.0, 0.0, 3.5))]
    m = map_from_boxes(16.0, 10.0, 0.05, ("carpet", "rocky"), obstacles, patches, name="room_and_corridor")
    cut = map_from_boxes(16.0, 10.0, 0.05, ("carpet",), niches).obstacle
    return Map(m.obstacle & ~cut, m.terrain, m.terrains, m.resolution, m.name)


#: The open room of :func:`room_beside` [m]: nothing within the laser's 4 m of its middle.
ROOM_SIZE = 10.0


def room_beside(seed: int):
    """The open ``ROOM_SIZE``-metre room of :func:`room_and_corridor` with generated map ``seed``
    (:func:`rdkbook.planning.generated.generate`) beyond its right wall, centred on it and open to
    the room along its whole height (solid above and below); ``(map, start, goal)`` with the start
    in the room at :data:`ROOM_START` and the generated map's goal.  The robot crosses the open room,
    where the laser sees little, then threads the generated map's gaps, where it sees walls."""
    from ..planning.generated import generate
    from ..planning.maps import Map

    g = generate(seed)
    res = g.map.resolution
    room = int(round(ROOM_SIZE / res))
    ny, nx = g.map.shape
    if ny > room:
        raise ValueError(f"generated map {seed} is {ny * res:g} m high; the room is {ROOM_SIZE:g} m")
    row0 = (room - ny) // 2
    obstacle = np.zeros((room, room + nx), dtype=bool)
    terrain = np.zeros((room, room + nx), dtype=np.int64)
    obstacle[:, room:] = True                       # solid beside the generated map …
    obstacle[row0:row0 + ny, room:] = g.map.obstacle   # … which opens onto the room
    terrain[row0:row0 + ny, room:] = g.map.terrain
    world = Map(obstacle, terrain, g.map.terrains, res, f"room + generated {seed}")
    y0 = row0 * res
    goal = (ROOM_SIZE + g.goal[0], y0 + g.goal[1], g.goal[2])
    return world, ROOM_START, goal


#: The maps ``k`` was chosen on (what was looked at while the local buffer was built).
TUNING_MAPS: tuple[str, ...] = ("room_and_corridor", "generated 2000")
#: Development seeds of the generated maps behind the open room (:func:`room_beside`): held out, only measured.
HELD_OUT_SEEDS: tuple[int, ...] = (1005, 1003)
#: Executions per plan in :func:`buffer_study`.
STUDY_RUNS = 50


def study_worlds(names=None) -> dict[str, tuple]:
    """The study's problems ``{name: (world, start, goal)}``: :data:`TUNING_MAPS`, then one
    :func:`room_beside` per :data:`HELD_OUT_SEEDS` (``names``: only these)."""
    from ..planning.generated import generate

    out = {"room_and_corridor": (room_and_corridor(), ROOM_START, ROOM_GOAL)}
    g = generate(2000)
    out["generated 2000"] = (g.map, g.start, g.goal)
    for seed in HELD_OUT_SEEDS:
        out[f"room + generated {seed}"] = room_beside(seed)
    if names is not None:
        unknown = set(names) - set(out)
        if unknown:
            raise ValueError(f"no study map {sorted(unknown)}; expected some of {', '.join(out)}")
        out = {n: out[n] for n in names}
    return out


#: The shipped laser executions of :func:`buffer_study` (every model, :data:`STUDY_RUNS` runs a plan):
#: written only by ``python -m rdkbook.execution.localisation_study --ship`` (an explicit
#: regeneration); the notebook reads them, and the promises beside them are always the live plans'.
LOCALISATION_STUDY_PATH = data_dir() / "executions_localisation_laser.csv"


def study_cache_path() -> Path | None:
    """Where the laser executions of the buffer studies are remembered (keyed by behaviour):
    ``localisation-study/executions_laser.csv`` beside the σ_loc maps'
    (:func:`rdkbook.planning.localisation_error.localisation_cache_dir`), never ``data/``; None
    when the cache is off (``RDKBOOK_CACHE_DIR`` empty)."""
    from ..planning.localisation_error import localisation_cache_dir

    folder = localisation_cache_dir()
    return None if folder is None else folder.parent / "localisation-study" / "executions_laser.csv"


@dataclasses.dataclass(frozen=True)
class BufferComparison:
    """The models' validations, executed with the laser localiser: the constant and the local buffer
    and the σ-conditioned model (:func:`validate_conditioned`); None for a model that was not run."""

    constant: MapValidation | None
    local: MapValidation | None
    k: float
    conditioned: MapValidation | None = None
    #: The conditioned model's planners, plans and executions, map by map (:class:`ConditionedMap`).
    conditioned_maps: tuple = ()

    def validations(self) -> dict[str, MapValidation]:
        """``{model: validation}`` in :data:`STUDY_MODELS` order (those that were run)."""
        found = {"constant": self.constant, "local": self.local, "conditioned": self.conditioned}
        return {m: v for m, v in found.items() if v is not None}

    def rows(self) -> list[dict]:
        """One row per plan: buffer (model), map, label, μ, predicted and executed P, interval, verdict."""
        out = []
        for buffer, v in self.validations().items():
            for c in v.plans:
                d = c.to_dict()
                out.append({"buffer": buffer, "map": c.example, **{k: d[k] for k in d if k != "pieces"}})
        return out


#: The models of the study: the paper's constant buffer, the local buffer ``k·σ_loc``, and P(S̃)
#: conditioned on σ_loc on the unbuffered map (:class:`rdkbook.planning.localised_planner.LocalisedPlanner`).
STUDY_MODELS: tuple[str, ...] = ("constant", "local", "conditioned")


@dataclasses.dataclass(frozen=True, eq=False)
class ConditionedMap:
    """One map of :func:`validate_conditioned`: its planner
    (:class:`~rdkbook.planning.localised_planner.LocalisedPlanner`, which remembers every level's
    promise of the plans it found), the μ sweep's distinct plans, the indices executed and their
    executions' rows."""

    name: str
    world: Map
    planner: object
    plans: object
    chosen: tuple[int, ...]
    table: object


def validate_conditioned(worlds, localised=None, *, runs: int = 40, mus=GENERATED_MUS, seed: int = 0,
                         jobs: int | None = None, executor=None, path: str | Path | None = None,
                         write: bool | None = None) -> MapValidation:
    """:func:`rdkbook.execution.generalisation.validate_maps` for the σ-conditioned model: every
    ``(world, start, goal)`` planned unbuffered by
    :class:`~rdkbook.planning.localised_planner.LocalisedPlanner` with the levels' tables
    (``localised``, default :func:`rdkbook.risk.localised_success.load_localised_success`), its chosen
    plans executed ``runs`` times with the laser localiser (the same streams as the buffers' for the
    same plan), every promise checked plan by plan (not piece by piece: the pieces' checks re-price
    with one table).  ``path``: the executions' table, read where the keys match and, with ``write``
    (default: whenever ``path`` is given), written back keeping the other rows."""
    return conditioned_maps(worlds, localised, runs=runs, mus=mus, seed=seed, jobs=jobs, executor=executor,
                            path=path, write=write)[0]


def conditioned_maps(worlds, localised=None, *, runs: int = 40, mus=GENERATED_MUS, seed: int = 0,
                     jobs: int | None = None, executor=None, path: str | Path | None = None,
                     write: bool | None = None) -> tuple[MapValidation, tuple[ConditionedMap, ...]]:
    """:func:`validate_conditioned`, and every map's :class:`ConditionedMap` beside it (the plans and
    planners, for a look at the promises piece by piece)."""
    import pandas as pd

    from ..io import write_csv_atomic
    from ..planning.localised_planner import LocalisedPlanner
    from ..risk.localised_success import load_localised_success
    from .generalisation import MapCheck, chosen_plans
    from .results import example_plans, execution_study
    from .validation import plan_checks

    localised = load_localised_success() if localised is None else localised
    write = path is not None if write is None else write
    maps, tables, kept = [], [], []
    for world, start, goal in worlds:
        ex = map_example(world, start, goal, name=world.name)
        planner = LocalisedPlanner(world, localisation_error_map(world), localised, ex.footprint, ex.params)
        plans = example_plans(ex, mus, planner=planner)
        if not plans.plans:
            maps.append(MapCheck(ex.name, None, ()))
            continue
        chosen = chosen_plans(len(plans.plans))
        table = execution_study(plans, chosen, runs=runs, seed=seed, executor=executor, jobs=jobs,
                                cache=path is not None, path=path, localisation="laser")
        tables.append(table)
        kept.append(ConditionedMap(ex.name, world, planner, plans, tuple(chosen), table))
        maps.append(MapCheck(ex.name, None, tuple(plan_checks(plans, chosen, [f"({i + 1})" for i in chosen], table,
                                                              pieces=False))))
    if write and path is not None and tables:
        path = Path(path)
        keep = []
        if path.exists():
            old = pd.read_csv(path, dtype={"study_key": str})
            keep = [old[~old["study_key"].isin(set().union(*(set(t["study_key"]) for t in tables)))]]
        write_csv_atomic(pd.concat(keep + tables, ignore_index=True), path, "%.6g")
    return MapValidation(tuple(maps), "conditioned"), tuple(kept)


def compare_buffers(worlds, *, runs: int = 40, mus=GENERATED_MUS, k: float = BUFFER_K, seed: int = 0,
                    jobs: int | None = None, executor=None, path: str | Path | None = None,
                    models=STUDY_MODELS, localised=None, write: bool | None = None,
                    pieces: bool = True) -> BufferComparison:
    """Plan every ``(world, start, goal)`` of ``worlds`` with the constant and the local buffer (and,
    when ``models`` has ``"conditioned"``, with P(S̃) conditioned on σ_loc: :func:`validate_conditioned`)
    and execute the chosen plans ``runs`` times with the laser localiser (see the module docstring).

    ``path``: a table of laser executions to read where the keys match and, with ``write`` (default:
    whenever ``path`` is given), to write back with these (the same plan chosen by two models is
    executed once); None: nothing cached.  ``pieces``: check the buffers' plans piece by piece too
    (:func:`rdkbook.execution.generalisation.validate_maps`)."""
    unknown = [m for m in models if m not in STUDY_MODELS]
    if unknown or not models:
        raise ValueError(f"models {list(models)!r}: expected some of {', '.join(STUDY_MODELS)}")
    write = path is not None if write is None else write
    found = {}
    for buffer in [m for m in ("constant", "local") if m in models]:
        examples = []
        for world, start, goal in worlds:
            planning_map = buffered_map(world, buffer, k=k,
                                        error_map=localisation_error_map(world) if buffer == "local" else None)
            ex = map_example(world, start, goal, name=world.name)   # the same plan draws the same noise
            examples.append(dataclasses.replace(ex, map=planning_map))
        found[buffer] = validate_maps(examples, runs=runs, seed=seed, mus=mus, jobs=jobs, executor=executor,
                                      cache=path is not None, write=write and path is not None, path=path,
                                      localisation="laser", pieces=pieces)
    conditioned, kept = (conditioned_maps(worlds, localised, runs=runs, mus=mus, seed=seed, jobs=jobs,
                                          executor=executor, path=path, write=write)
                         if "conditioned" in models else (None, ()))
    return BufferComparison(found.get("constant"), found.get("local"), k, conditioned, kept)


@dataclasses.dataclass(frozen=True)
class BufferStudy:
    """:func:`buffer_study`'s result: the comparison on the tuning maps and on the held-out maps."""

    tuning: BufferComparison
    held_out: BufferComparison
    runs: int
    seed: int

    def rows(self) -> list[dict]:
        """Every executed plan: ``set`` (tuning / held out) and :meth:`BufferComparison.rows`."""
        return [{"set": name, **r} for name, c in (("tuning", self.tuning), ("held out", self.held_out))
                for r in c.rows()]

    def summary(self) -> dict:
        """Per set and buffer: :meth:`rdkbook.execution.generalisation.MapValidation.summary`'s
        mean and largest ``|ΔP|``, optimistic plans, and the runs in which the localiser lost the robot
        (the models that were run)."""
        keys = ("plans_checked", "mean_abs_dp", "max_abs_dp", "optimistic", "pessimistic", "lost_runs",
                "localised_runs", "lost_fraction")
        out = {"k": self.tuning.k, "runs": self.runs, "seed": self.seed, "tuning_maps": list(TUNING_MAPS),
               "held_out_seeds": list(HELD_OUT_SEEDS)}
        for name, c in (("tuning", self.tuning), ("held_out", self.held_out)):
            out[name] = {b: {key: v.summary().get(key) for key in keys} for b, v in c.validations().items()}
        return out


def buffer_study(*, runs: int = STUDY_RUNS, k: float = BUFFER_K, seed: int = 0, jobs: int | None = None,
                 executor=None, path: str | Path | None = "cache", models=STUDY_MODELS, localised=None,
                 write: bool | None = None, pieces: bool = True) -> BufferStudy:
    """The constant against the local buffer on :data:`TUNING_MAPS` and on the held-out maps
    (:data:`HELD_OUT_SEEDS`), ``runs`` laser executions per chosen plan (module docstring).

    ``path``: the executions' table, read where the keys match and written back — ``"cache"``
    (default) :func:`study_cache_path`, a path of the caller's (the study as a file to keep), or
    None (nothing remembered); ``write`` (default: whenever there is a path) writes it back.
    ``models``: which of :data:`STUDY_MODELS` (all by default); ``pieces``: :func:`compare_buffers`'s.
    About 30 min of one core at 50 runs when nothing is cached; about a minute of planning when the
    executions are (:data:`LOCALISATION_STUDY_PATH`, the shipped study)."""
    if path == "cache":
        path = study_cache_path()
    if path is not None and (write is None or write):
        Path(path).parent.mkdir(parents=True, exist_ok=True)
    worlds = study_worlds()
    tuning = [worlds[n] for n in TUNING_MAPS]
    held = [w for n, w in worlds.items() if n not in TUNING_MAPS]
    common = dict(runs=runs, k=k, seed=seed, jobs=jobs, executor=executor, path=path, models=models,
                  localised=localised, write=write, pieces=pieces)
    return BufferStudy(compare_buffers(tuning, **common), compare_buffers(held, **common), runs, seed)


def main(argv=None) -> int:
    """``python -m rdkbook.execution.localisation_study [--runs N] [--jobs J] [--out FILE | --ship] [--json]``:
    run :func:`buffer_study` and print every executed plan and the summary.  ``--ship`` (the explicit
    regeneration) writes :data:`LOCALISATION_STUDY_PATH`; by default the executions are remembered in
    the cache (:func:`study_cache_path`), never ``data/``."""
    import argparse
    import json
    import sys

    prog = "python -m rdkbook.execution.localisation_study"
    parser = argparse.ArgumentParser(prog=prog, exit_on_error=False,
                                     description="constant against local buffers, executed with the laser localiser")
    parser.add_argument("--runs", type=int, default=STUDY_RUNS, help=f"executions per plan (default {STUDY_RUNS})")
    parser.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    parser.add_argument("--out", default=None, help="the executions' table (default: the cache, never data/)")
    parser.add_argument("--ship", action="store_true",
                        help=f"regenerate the shipped study, data/{LOCALISATION_STUDY_PATH.name}")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    try:
        args, unknown = parser.parse_known_args(argv)
        if unknown:
            raise argparse.ArgumentError(None, f"unrecognised arguments: {' '.join(unknown)}")
        for name in ("runs", "jobs"):
            value = getattr(args, name)
            if value is not None and value < 1:
                raise argparse.ArgumentError(None, f"--{name} {value}: expected a positive integer")
        if args.ship and args.out:
            raise argparse.ArgumentError(None, "--ship writes the shipped study: give it or --out, not both")
    except argparse.ArgumentError as error:
        print(f"{prog}: error: {error}", file=sys.stderr)
        return 2
    path = LOCALISATION_STUDY_PATH if args.ship else args.out if args.out else "cache"
    study = buffer_study(runs=args.runs, jobs=args.jobs, path=path)
    if args.json:
        from .validation import json_safe

        print(json.dumps(json_safe({"plans": study.rows(), "summary": study.summary()}), indent=2))
        return 0
    print(f"{'set':<9} {'buffer':<9} {'map':<22} {'plan':>5} {'μ':>6} {'P planned':>9} {'executed':>8} "
          f"{'95 % interval':>15} {'lost':>5}")
    for r in study.rows():
        lo, hi = r["p_executed_ci"]
        flag = "  optimistic" if r["optimistic"] else "  pessimistic" if r["pessimistic"] else ""
        print(f"{r['set']:<9} {r['buffer']:<9} {r['map']:<22} {r['label']:>5} {r['mu']:>6.3g} {r['p_predicted']:>9.3f} "
              f"{r['p_executed']:>8.3f} {f'[{lo:.3f}, {hi:.3f}]':>15} {r['lost_runs']:>5}{flag}")
    print(json.dumps(study.summary(), indent=2))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
